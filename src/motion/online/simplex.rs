//! A stop's last resort: a simplex search (Nelder and Mead) over everything a stop from a state
//! may choose at once (its time, where each flat output comes to rest, and the first derivative
//! the state leaves free) for a stop within the limits, where every one-parameter family of
//! [`Online::stop`] had none.
//!
//! A state that a motion within the limits passes through has a stop within them: the rest of
//! that motion. From the state alone that stop is one point of this family (the state's
//! derivatives, the motion's own free derivative and end, its remaining time), which the fixed
//! families (one chosen end, one chosen derivative, the time alone) need not contain. The
//! search minimises the largest peak-to-limit ratio over the family and stops at the first
//! member within the limits; the shortest time of that member then follows as for any stop.

use super::search::{Accuracy, Grid, Look, SCAN_FROM, SCAN_POINTS, SCAN_TO, Trial};
use super::{CAP, End, MAX_DURATION, MIN_DURATION, Online};
use crate::FlatRobot;
use flatarm_core::MotorLimit;

/// The most peak-to-limit evaluations the simplex search makes (each one the motion's limits on
/// the searches' grid): it bounds the time a stop of last resort takes.
pub const SIMPLEX_EVALUATIONS: usize = 400;

/// The most flat outputs whose end the search moves (the planned signal's first, then the
/// proximal joints'); the others come to rest where their `int y''^2` is least.
const ENDS: usize = 6;
/// Parameters: `ln t_f`, the ends, and the free derivative.
const DIM: usize = 2 + ENDS;

/// The simplex's first steps: `ln t_f`, the free derivative (in units of the state's highest
/// derivative, 1/s) and each end (rad).
const STEPS: [f64; 3] = [0.4, 30.0, 0.3];

/// One member of the family and the scratch to evaluate it.
struct Family<'s, const N: usize, const M: usize> {
    starts: &'s [[f64; CAP]; M],
    limits: &'s [MotorLimit; M],
    /// The ends the offsets are taken from.
    base: [f64; M],
    /// Index of the free derivative in `starts[0]` and its unit (`None`: nothing free).
    free: Option<(usize, f64)>,
    /// Parameters in use.
    dim: usize,
    trial: Trial<M>,
    grid: Grid<N, M>,
    evaluations: usize,
}

impl<const N: usize, const M: usize> Family<'_, N, M> {
    /// The member at `v`: its start derivatives and ends.
    fn member(&self, v: &[f64; DIM]) -> ([[f64; CAP]; M], [f64; M]) {
        let mut s = *self.starts;
        let mut e = self.base;
        for k in 0..M.min(ENDS) {
            e[k] += v[1 + k];
        }
        if let Some((i, unit)) = self.free {
            s[0][i] += v[1 + M.min(ENDS)] * unit;
        }
        (s, e)
    }
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'_, R, N, M> {
    /// `ln` of the largest peak-to-limit ratio of the member at `v` (the searches' accuracy).
    fn family_ratio(&self, f: &mut Family<'_, N, M>, v: &[f64; DIM]) -> f64 {
        f.evaluations += 1;
        if !self.charge() {
            return f64::INFINITY;
        }
        let x = v[0];
        if !(libm::log(MIN_DURATION)..=libm::log(MAX_DURATION)).contains(&x) {
            return f64::INFINITY;
        }
        let (s, e) = f.member(v);
        self.set_trial(&s, End::At(&e), libm::exp(x), &mut f.trial);
        let u = self.usage_in(&mut f.trial, f.limits, Accuracy::DECIDE, &mut f.grid, false);
        if u.ratio.is_nan() {
            f64::INFINITY
        } else if u.ratio > 0.0 {
            libm::log(u.ratio)
        } else {
            -700.0
        }
    }

    /// The shortest stop from `starts` within `limits` that the simplex search finds over the
    /// stop's time, ends and free derivative; the planner keeps it.
    pub(super) fn simplex_stop(
        &mut self,
        starts: &[[f64; CAP]; M],
        limits: &[MotorLimit; M],
    ) -> Option<f64> {
        let free = (self.basis.r > self.d).then(|| {
            let unit = starts[0][self.d].abs();
            (self.d + 1, if unit > 0.0 { unit } else { 1.0 })
        });
        let mut f = Family {
            starts,
            limits,
            base: [0.0; M],
            free,
            dim: 1 + M.min(ENDS) + usize::from(free.is_some()),
            trial: Trial::EMPTY,
            grid: Grid::ZERO,
            evaluations: 0,
        };
        // A first time: the least ratio of the stop of least bending on the searches' scan of
        // times, its ends the base the search moves from.
        let mut best = (f64::INFINITY, 1.0, [0.0; M]);
        for i in 0..SCAN_POINTS {
            if !self.charge() {
                return None;
            }
            let tf =
                SCAN_FROM * libm::pow(SCAN_TO / SCAN_FROM, i as f64 / (SCAN_POINTS - 1) as f64);
            self.set_trial(starts, End::Stop, tf, &mut f.trial);
            let u = self.usage_in(&mut f.trial, limits, Accuracy::DECIDE, &mut f.grid, false);
            f.evaluations += 1;
            if u.ratio < best.0 {
                best = (u.ratio, tf, f.trial.ends());
            }
        }
        f.base = best.2;
        let mut v0 = [0.0; DIM];
        v0[0] = libm::log(best.1);
        let found = self.nelder_mead(&mut f, v0)?;
        let (s, e) = f.member(&found);
        // The member is within the limits at `found[0]`: the shortest time of it from there.
        self.guess[self.slot] = libm::exp(found[0]);
        self.shortest(&s, End::At(&e), limits, Look::Both).ok()
    }

    /// Nelder and Mead's simplex from `v0`, restarted about its best point when it shrinks
    /// without reaching the limits: the first point within the limits, or `None` within
    /// [`SIMPLEX_EVALUATIONS`].
    fn nelder_mead(&self, f: &mut Family<'_, N, M>, v0: [f64; DIM]) -> Option<[f64; DIM]> {
        let n = f.dim;
        let ends = M.min(ENDS);
        let step = |i: usize| match i {
            0 => STEPS[0],
            i if i <= ends => STEPS[2],
            _ => STEPS[1],
        };
        let mut start = v0;
        let mut scale = 1.0;
        while f.evaluations < SIMPLEX_EVALUATIONS {
            let mut pts = [[0.0; DIM]; DIM + 1];
            let mut val = [0.0; DIM + 1];
            pts[0] = start;
            val[0] = self.family_ratio(f, &start);
            for i in 0..n {
                pts[i + 1] = start;
                pts[i + 1][i] += step(i) * scale;
                val[i + 1] = self.family_ratio(f, &pts[i + 1]);
            }
            loop {
                if let Some(i) = (0..=n).find(|&i| val[i] <= 0.0) {
                    return Some(pts[i]);
                }
                if f.evaluations >= SIMPLEX_EVALUATIONS || self.over_budget() {
                    return None;
                }
                // Order: best first.
                let mut idx: [usize; DIM + 1] = core::array::from_fn(|i| i);
                idx[..=n].sort_unstable_by(|&a, &b| val[a].total_cmp(&val[b]));
                let (b, w, sw) = (idx[0], idx[n], idx[n - 1]);
                let spread =
                    (0..n).all(|j| (0..=n).all(|i| (pts[i][j] - pts[b][j]).abs() < 1e-3 * step(j)));
                if spread {
                    start = pts[b];
                    scale *= 0.5;
                    break;
                }
                let mut c = [0.0; DIM];
                for &i in &idx[..n] {
                    for j in 0..n {
                        c[j] += pts[i][j] / n as f64;
                    }
                }
                let at = |t: f64| -> [f64; DIM] {
                    core::array::from_fn(|j| c[j] + t * (pts[w][j] - c[j]))
                };
                let r = at(-1.0);
                let fr = self.family_ratio(f, &r);
                if fr < val[b] {
                    let e = at(-2.0);
                    let fe = self.family_ratio(f, &e);
                    (pts[w], val[w]) = if fe < fr { (e, fe) } else { (r, fr) };
                } else if fr < val[sw] {
                    (pts[w], val[w]) = (r, fr);
                } else {
                    let k = if fr < val[w] { at(-0.5) } else { at(0.5) };
                    let fk = self.family_ratio(f, &k);
                    if fk < val[w].min(fr) {
                        (pts[w], val[w]) = (k, fk);
                    } else {
                        for &i in &idx[1..=n] {
                            for j in 0..n {
                                pts[i][j] = pts[b][j] + 0.5 * (pts[i][j] - pts[b][j]);
                            }
                            val[i] = self.family_ratio(f, &pts[i]);
                        }
                    }
                }
            }
        }
        None
    }
}
