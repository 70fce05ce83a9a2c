//! The largest `|f(t)|` of smooth signals over an interval, at their true extrema: a fine grid
//! brackets every local maximum of `|f|`, and Brent's parabolic search refines each candidate
//! inside its bracket, so the peak is exact to rounding (not a sample's value).

use crate::math::brent_max;

/// A peak of `|f|`: its value and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// `max |f|`.
    pub value: f64,
    /// Where it is reached, s.
    pub t: f64,
}

/// Grid intervals over a motion: a law's torque is a polynomial of degree at most 25 in the
/// flat outputs' derivatives, with far fewer extrema than this.
pub const GRID: usize = 400;

/// Candidates whose grid value is below this share of the grid's largest cannot hold the
/// maximum: between samples a smooth signal rises by far less.
const CANDIDATE_SHARE: f64 = 0.8;

/// The peak of `|f_c|` over `[t0, t1]` for every channel `c` of `f` (which writes all channels
/// at `t` into its slice), from `intervals` grid intervals and a refinement of every candidate
/// local maximum.
///
/// # Errors
/// The first error of `f`.
pub fn peaks<E>(
    mut f: impl FnMut(f64, &mut [f64]) -> Result<(), E>,
    channels: usize,
    (t0, t1): (f64, f64),
    intervals: usize,
) -> Result<Vec<Peak>, E> {
    let intervals = intervals.max(2);
    let ts: Vec<f64> = (0..=intervals)
        .map(|i| t0 + (t1 - t0) * i as f64 / intervals as f64)
        .collect();
    let mut grid = vec![vec![0.0; channels]; ts.len()];
    for (t, row) in ts.iter().zip(grid.iter_mut()) {
        f(*t, row)?;
    }
    let mut buf = vec![0.0; channels];
    let mut out = Vec::with_capacity(channels);
    for c in 0..channels {
        let g: Vec<f64> = grid.iter().map(|row| row[c].abs()).collect();
        let (best, top) =
            g.iter().enumerate().fold(
                (0, 0.0),
                |(bi, bv), (i, &v)| if v > bv { (i, v) } else { (bi, bv) },
            );
        let mut peak = Peak {
            value: top,
            t: ts[best],
        };
        for i in 1..intervals {
            if !(g[i] >= g[i - 1] && g[i] >= g[i + 1] && g[i] >= CANDIDATE_SHARE * top) {
                continue;
            }
            let sign = grid[i][c].signum();
            let mut err = None;
            let (t, v) = brent_max(
                |t| match f(t, &mut buf) {
                    Ok(()) => sign * buf[c],
                    Err(e) => {
                        err.get_or_insert(e);
                        f64::NEG_INFINITY
                    }
                },
                ts[i - 1],
                ts[i + 1],
                1e-10,
            );
            if let Some(e) = err {
                return Err(e);
            }
            if v > peak.value {
                peak = Peak { value: v, t };
            }
        }
        out.push(peak);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_between_samples_are_found_exactly() {
        // sin(w t) on [0, 1] with w chosen so that no grid point hits a crest: the peaks are 1
        // (and |-1|) at t = (2k+1) pi / (2w).
        let w = 37.3;
        let p = peaks(
            |t, out: &mut [f64]| {
                out[0] = (w * t).sin();
                out[1] = 3.0 - (t - 0.123_456).powi(2);
                Ok::<(), ()>(())
            },
            2,
            (0.0, 1.0),
            40,
        )
        .unwrap();
        assert!((p[0].value - 1.0).abs() < 1e-15, "{:?}", p[0]);
        let k = (p[0].t * w / std::f64::consts::PI - 0.5).round();
        assert!((p[0].t - (k + 0.5) * std::f64::consts::PI / w).abs() < 1e-7);
        assert!((p[1].value - 3.0).abs() < 1e-15 && (p[1].t - 0.123_456).abs() < 1e-7);
        // At an end point.
        let p = peaks(
            |t, o: &mut [f64]| {
                o[0] = t * t;
                Ok::<(), ()>(())
            },
            1,
            (-1.0, 2.0),
            7,
        )
        .unwrap();
        assert_eq!(p[0], Peak { value: 4.0, t: 2.0 });
    }

    #[test]
    fn polynomial_extrema_match_the_roots_of_the_derivative() {
        // f = (t - 0.2)(t - 0.5)(t - 0.9) on [0.15, 0.95]: f' = 3t^2 - 3.2t + 0.73; the largest
        // |f| is at its root near 0.74, inside.
        let f = |t: f64| (t - 0.2) * (t - 0.5) * (t - 0.9);
        let disc = (3.2f64 * 3.2 - 4.0 * 3.0 * 0.73).sqrt();
        let roots = [(3.2 - disc) / 6.0, (3.2 + disc) / 6.0];
        let want = roots.iter().map(|&t| f(t).abs()).fold(0.0, f64::max);
        assert!(want > f(0.15).abs() && want > f(0.95).abs());
        let p = peaks(
            |t, o: &mut [f64]| {
                o[0] = f(t);
                Ok::<(), ()>(())
            },
            1,
            (0.15, 0.95),
            13,
        )
        .unwrap();
        assert!(
            (p[0].value - want).abs() < 1e-16,
            "{} vs {want}",
            p[0].value
        );
    }
}
