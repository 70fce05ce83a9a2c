//! The deflection screen: whether the springs' ranges alone rule out every time a search could
//! take, decided from the planned signal's polynomial without the torques.
//!
//! Near a spring's range with the deflection still growing, every motion to a new target
//! overshoots the range, for every `t_f`. The search learns that only by ruling out each time
//! with a full probe (the torques of every motor on a grid, their peaks refined): about eleven
//! probes. The passive deflections are a fixed linear combination of the planned signal's
//! derivatives (the exact law's is `-J_n y''`), and the planned signal is the Hermite basis
//! weighted by the normalised start derivatives, so on the search's grid a deflection is a
//! small matrix product of those weights with the basis's derivatives there, tabulated once per
//! planner. Its largest grid value is a lower bound of the probe's deflection peak (the probe
//! looks at the same times, and refines), so where it is above the range at every time the
//! screen tries, no time of the search is within it.

use super::hermite::Basis;
use super::search::{DECIDE_GRID, march, scan, x_range};
use super::segment::Segment;
use super::{CAP, End, Online, RCAP};
use crate::FlatRobot;

/// The times the screen scans after its march from the search's first guess, evenly in
/// `ln t_f` over the whole range a search covers (about three to a factor of ten).
pub const SCREEN_POINTS: usize = 40;

/// Most derivative orders of the planned signal the passive deflections may use for the
/// screen to run (the exact law's use one, a robust law of order `R` `R`); with more, the
/// searches run without it.
const SCREEN_ORDERS: usize = 4;

/// The screen's grid points.
const POINTS: usize = DECIDE_GRID + 1;

/// The grid's even points (`i = 0, 2, ..`), which the screen looks at first, and its odd ones.
const EVEN: usize = DECIDE_GRID / 2 + 1;
const ODD: usize = DECIDE_GRID / 2;

/// One half of the screen's table: `[o][j][m]`, derivative `orders[o]` of basis function `j`
/// at the half's `m`-th point.
type Half<const P: usize> = [[[f64; P]; RCAP]; SCREEN_ORDERS];

/// The planned signal's basis tabulated on the search's grid for the deflection screen.
#[derive(Clone, Copy, Debug)]
pub(super) struct Screen {
    /// The derivative orders the passive deflections use, `count` of them (0: no screen).
    orders: [usize; SCREEN_ORDERS],
    count: usize,
    /// Derivative `orders[o]` of basis function `j` (in normalised time) at `tau = i /
    /// DECIDE_GRID`: `even[o][j][i / 2]` for even `i`, `odd[o][j][i / 2]` for odd `i`.
    even: Half<EVEN>,
    odd: Half<ODD>,
}

impl Screen {
    /// The screen of `basis` for deflections `defl[j][k]` (the planned signal's derivative `k`
    /// in passive joint `j`, joints `m..`); none where they are not linear (`linear`) or use
    /// more than [`SCREEN_ORDERS`] orders.
    pub(super) fn new<const N: usize>(
        basis: &Basis,
        defl: &[[f64; CAP]; N],
        m: usize,
        linear: bool,
    ) -> Self {
        let mut screen = Screen {
            orders: [0; SCREEN_ORDERS],
            count: 0,
            even: [[[0.0; EVEN]; RCAP]; SCREEN_ORDERS],
            odd: [[[0.0; ODD]; RCAP]; SCREEN_ORDERS],
        };
        if !linear {
            return screen;
        }
        for k in 0..CAP {
            if !defl[m..].iter().any(|row| row[k] != 0.0) {
                continue;
            }
            // The deflections use derivatives the basis does not match at its start (a degree
            // below the law's): nothing to screen with.
            if k > basis.r || screen.count == SCREEN_ORDERS {
                screen.count = 0;
                return screen;
            }
            screen.orders[screen.count] = k;
            screen.count += 1;
        }
        let mut d = [0.0; CAP];
        for j in 0..=basis.r {
            let mut unit = [0.0; CAP];
            unit[j] = 1.0;
            let s = Segment::new(basis, &unit[..=basis.r], 0.0, 1.0);
            for i in 0..POINTS {
                s.eval(i as f64 / DECIDE_GRID as f64, &mut d);
                for o in 0..screen.count {
                    let v = d[screen.orders[o]];
                    if i % 2 == 0 {
                        screen.even[o][j][i / 2] = v;
                    } else {
                        screen.odd[o][j][i / 2] = v;
                    }
                }
            }
        }
        screen
    }
}

impl Screen {
    /// A deflection `sum_k defl[k] y^(k)` on the grid, for the planned signal with normalised
    /// start derivatives `a` (`a[j] = y^(j)(0) t_f^j`, `j = 0 ..= r`) at rest at `e` from `tf`.
    #[cfg(test)]
    fn values(&self, a: &[f64], e: f64, tf: f64, defl: &[f64; CAP]) -> [f64; POINTS] {
        let (even, odd) = (
            self.half(&self.even, a, e, tf, defl),
            self.half(&self.odd, a, e, tf, defl),
        );
        core::array::from_fn(|i| if i % 2 == 0 { even[i / 2] } else { odd[i / 2] })
    }

    /// A deflection `sum_k defl[k] y^(k)` at the points of one half of the grid (`table`), for
    /// the planned signal with normalised start derivatives `a` at rest at `e` from `tf`.
    fn half<const P: usize>(
        &self,
        table: &Half<P>,
        a: &[f64],
        e: f64,
        tf: f64,
        defl: &[f64; CAP],
    ) -> [f64; P] {
        let inv = 1.0 / tf;
        let mut q = [0.0; P];
        for o in 0..self.count {
            let k = self.orders[o];
            // Derivative k in seconds: t_f^-k.
            let mut c = defl[k];
            for _ in 0..k {
                c *= inv;
            }
            if c == 0.0 {
                continue;
            }
            // y = e + (a_0 - e) A_0 + sum_(j >= 1) a_j A_j.
            if k == 0 {
                for qi in &mut q {
                    *qi += c * e;
                }
            }
            for (j, (aj, row)) in a.iter().zip(&table[o]).enumerate() {
                let f = c * if j == 0 { aj - e } else { *aj };
                for (qi, b) in q.iter_mut().zip(row) {
                    *qi += f * b;
                }
            }
        }
        q
    }
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'_, R, N, M> {
    /// `ln` of the passive deflections' largest value on the search's grid over their ranges
    /// for the motion from `start` (the planned signal's) to `end` over `exp(x)`, and that
    /// joint (0-based). Where the grid's even points already go beyond a range, their largest
    /// (a lower bound of the grid's, which is all the screen needs there) without the odd.
    fn deflection_bound(&self, start: &[f64; CAP], end: End<'_, M>, x: f64) -> (f64, usize) {
        let sc = &self.screen;
        let tf = libm::exp(x);
        let mut a = [0.0; CAP];
        let e = self.normalised_to(0, start, end, tf, &mut a);
        let a = &a[..=self.basis.r];
        let (mut top, mut joint) = (0.0f64, M);
        for odd in [false, true] {
            for j in M..N {
                let inv_range = 1.0 / self.max_deflection[j];
                if inv_range == 0.0 {
                    continue;
                }
                let most = if odd {
                    largest(&sc.half(&sc.odd, a, e, tf, &self.defl[j]))
                } else {
                    largest(&sc.half(&sc.even, a, e, tf, &self.defl[j]))
                };
                // A value that is not finite rules nothing out.
                if !most.is_finite() {
                    return (-700.0, j);
                }
                if most * inv_range > top {
                    (top, joint) = (most * inv_range, j);
                }
            }
            if top > 1.0 {
                break;
            }
        }
        (if top > 0.0 { libm::log(top) } else { -700.0 }, joint)
    }

    /// Whether the springs' ranges alone rule out every time of a search from `starts` to
    /// `end`: `Some((ratio, joint))`, the least deflection-to-range ratio the screen found and
    /// its joint (0-based), where its march from `x0` (the search's first guess, as the search
    /// marches) and then a scan of [`SCREEN_POINTS`] times over the whole range find none
    /// within the range. A point costs a small share of a probe.
    pub(super) fn screen(
        &self,
        starts: &[[f64; CAP]; M],
        end: End<'_, M>,
        x0: f64,
    ) -> Option<(f64, usize)> {
        if self.screen.count == 0 || !self.bounds_deflection() {
            return None;
        }
        let mut least = (f64::INFINITY, M);
        let mut g = |x| {
            let (v, j) = self.deflection_bound(&starts[0], end, x);
            if v < least.0 {
                least = (v, j);
            }
            v
        };
        let (x_min, x_max) = x_range();
        if march(&mut g, x0).is_some() || scan::<SCREEN_POINTS>(&mut g, x_min, x_max).is_some() {
            return None;
        }
        Some((libm::exp(least.0), least.1))
    }
}

/// The largest `|v|`; NaN where a value is not finite (`f64::max` would pass over a NaN). Four
/// lanes, each a running maximum and a running sum of `0 x` (0 for a finite `x`, NaN else), which
/// the compiler keeps in vector registers (a fold of `f64::max` it cannot reorder).
fn largest(v: &[f64]) -> f64 {
    let (mut most, mut spread) = ([0.0f64; 4], [0.0f64; 4]);
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            let a = c[l].abs();
            most[l] = if a > most[l] { a } else { most[l] };
            spread[l] += c[l] * 0.0;
        }
    }
    let (mut top, mut bad) = (0.0f64, spread.iter().sum::<f64>());
    for x in chunks.remainder() {
        top = top.max(x.abs());
        bad += x * 0.0;
    }
    if bad.is_nan() {
        return f64::NAN;
    }
    most.iter().fold(top, |m, x| m.max(*x))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lanes' maximum is the plain one, whatever the length; a NaN or an infinity anywhere
    /// gives NaN.
    #[test]
    fn the_largest_value_is_the_plain_maximum_and_sees_nan() {
        for n in 0..12 {
            let v: Vec<f64> = (0..n).map(|i| ((i * 7 % 5) as f64 - 2.2) * 1.5).collect();
            let plain = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert_eq!(largest(&v), plain, "{v:?}");
            for at in 0..n {
                let mut w = v.clone();
                w[at] = f64::NAN;
                assert!(largest(&w).is_nan(), "NaN at {at} of {n}");
                w[at] = f64::NEG_INFINITY;
                assert!(largest(&w).is_nan(), "infinity at {at} of {n}");
            }
        }
    }

    #[test]
    fn a_deflection_on_the_grid_is_the_segments_derivatives_combined() {
        let basis = Basis::new(5);
        let tf = 0.8;
        let phys = [0.3, -2.0, 15.0, 40.0, -300.0, 1000.0];
        let a: [f64; 6] = core::array::from_fn(|j| phys[j] * libm::pow(tf, j as f64));
        let e = 1.2;
        // Two passive joints, the second using derivatives 0, 2 and 3 (a robust law's kind).
        let mut defl = [[0.0; CAP]; 3];
        defl[2][0] = 0.4;
        defl[2][2] = -7e-3;
        defl[2][3] = 2e-4;
        let screen = Screen::new(&basis, &defl, 1, true);
        assert_eq!(&screen.orders[..screen.count], &[0, 2, 3]);
        let q = screen.values(&a, e, tf, &defl[2]);
        let s = Segment::new(&basis, &a, e, tf);
        for (i, qi) in q.iter().enumerate() {
            let mut d = [0.0; 4];
            s.eval(tf * i as f64 / DECIDE_GRID as f64, &mut d);
            let want = defl[2][0] * d[0] + defl[2][2] * d[2] + defl[2][3] * d[3];
            let size =
                (defl[2][0] * d[0]).abs() + (defl[2][2] * d[2]).abs() + (defl[2][3] * d[3]).abs();
            assert!(
                (qi - want).abs() <= 1e-12 * size.max(1.0),
                "point {i}: {qi} against {want}"
            );
        }
        // Deflections that are not linear, or use derivatives the basis does not match at its
        // start, are not screened.
        assert_eq!(Screen::new(&basis, &defl, 1, false).count, 0);
        defl[1][6] = 1.0;
        assert_eq!(Screen::new(&basis, &defl, 1, true).count, 0);
    }
}
