//! The geometry of the data: extents and padded ranges, equal aspect, clipping to a window,
//! thinning and simplifying long polylines.

use super::Pt;

/// The smallest and largest of `values`, `None` for none.
pub(super) fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// A data extent with a 4 % margin each side; a degenerate one widened around its value.
pub(super) fn padded(extent: Option<(f64, f64)>) -> (f64, f64) {
    let Some((lo, hi)) = extent else {
        return (0.0, 1.0);
    };
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-10 * scale || span <= f64::MIN_POSITIVE {
        let c = 0.5 * (lo + hi);
        let half = if scale > 0.0 { 0.05 * scale } else { 1.0 };
        return (c - half, c + half);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

/// Widens one of the ranges about its centre so that a data unit has the same length in pixels
/// on both axes of a `pw` x `ph` plotting area.
pub(super) fn equalize(x: (f64, f64), y: (f64, f64), pw: f64, ph: f64) -> ((f64, f64), (f64, f64)) {
    let per_px = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let widen = |r: (f64, f64), px: f64| {
        let (c, half) = (0.5 * (r.0 + r.1), 0.5 * per_px * px);
        (
            c - half.max(0.5 * (r.1 - r.0)),
            c + half.max(0.5 * (r.1 - r.0)),
        )
    };
    (widen(x, pw), widen(y, ph))
}

/// Clips a polyline to `window` (bounds may be infinite): the visible pieces, in order. A single
/// point is one piece of one point if it is inside.
pub(super) fn clip_polyline(points: &[Pt], window: ((f64, f64), (f64, f64))) -> Vec<Vec<Pt>> {
    let inside =
        |p: Pt| p.0 >= window.0.0 && p.0 <= window.0.1 && p.1 >= window.1.0 && p.1 <= window.1.1;
    let mut pieces = Vec::new();
    if points.len() == 1 {
        if inside(points[0]) {
            pieces.push(vec![points[0]]);
        }
        return pieces;
    }
    let mut current: Vec<Pt> = Vec::new();
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], window) {
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
            Some((a, b, a_cut, b_cut)) => {
                if a_cut || current.is_empty() {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
                if b_cut {
                    pieces.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// Liang-Barsky clipping of the segment `a`-`b`: the visible part and whether each end was cut.
pub(super) fn clip_segment(
    a: Pt,
    b: Pt,
    window: ((f64, f64), (f64, f64)),
) -> Option<(Pt, Pt, bool, bool)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - window.0.0),
        (dx, window.0.1 - a.0),
        (-dy, a.1 - window.1.0),
        (dy, window.1.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    let pa = if t0 > 0.0 { at(t0) } else { a };
    let pb = if t1 < 1.0 { at(t1) } else { b };
    Some((pa, pb, t0 > 0.0, t1 < 1.0))
}

/// Thins a polyline to about `budget` points: in each of `budget / 4` buckets of consecutive
/// points it keeps those with the smallest and largest x and y, in their order, so that the
/// envelope of oscillations and the turning points of paths survive. Ends are kept.
pub(super) fn thin(points: &[Pt], budget: usize) -> Vec<Pt> {
    let buckets = (budget / 4).max(1);
    if points.len() <= budget.max(4) {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * buckets + 2);
    out.push(points[0]);
    let n = points.len();
    for b in 0..buckets {
        let (s, e) = (b * n / buckets, ((b + 1) * n / buckets).min(n));
        if s >= e {
            continue;
        }
        let chunk = &points[s..e];
        let arg = |key: &dyn Fn(&Pt) -> f64, max: bool| {
            let mut best = 0;
            for (i, p) in chunk.iter().enumerate() {
                let (k, kb) = (key(p), key(&chunk[best]));
                if (max && k > kb) || (!max && k < kb) {
                    best = i;
                }
            }
            best
        };
        let mut idx = [
            arg(&|p| p.0, false),
            arg(&|p| p.0, true),
            arg(&|p| p.1, false),
            arg(&|p| p.1, true),
        ];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last && s + i != 0 && s + i != n - 1 {
                out.push(chunk[i]);
            }
            last = i;
        }
    }
    out.push(points[n - 1]);
    out
}

/// Drops every point closer than `min_px` pixels (at `scale` pixels per data unit on x and y) to
/// the last point kept; the ends are kept. Lines move by less than `min_px` from where the data
/// put them, and spikes survive since a point far from its predecessor is always kept.
pub(super) fn simplify(points: &[Pt], scale: (f64, f64), min_px: f64) -> Vec<Pt> {
    let Some((&first, rest)) = points.split_first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut last = first;
    for (i, &p) in rest.iter().enumerate() {
        let far = ((p.0 - last.0) * scale.0).hypot((p.1 - last.1) * scale.1) >= min_px;
        if far || i + 1 == rest.len() {
            out.push(p);
            last = p;
        }
    }
    out
}
