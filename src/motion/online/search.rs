//! The motor limits of a replanned motion at their true extrema, and the shortest time within
//! them: a grid brackets every local maximum of each torque and speed, Brent's method refines the
//! candidates (as `flatarm::motion::limits::extrema`), and the time is bracketed and then found by
//! regula falsi on the logarithm of the peak-to-limit ratio against the logarithm of the time
//! (where a motion from rest is a straight line: torques go as `1 / t_f^2`, speeds as `1 / t_f`).

use super::segment::{Segment, Table};
use super::{CAP, MAX_DURATION, MIN_DURATION, Online, OnlineError, Sample};
use crate::FlatRobot;
use crate::math::brent_max;
use flatarm_core::MotorLimit;

/// Grid intervals over a replanned motion: its torques are polynomials of degree at most 21 in
/// normalised time (smooth functions of them on a proximal chain), whose extrema are farther
/// apart than `1 / GRID`.
pub const GRID: usize = 64;

/// The search stops when the bracket `[lo, hi]` has `hi / lo - 1` below this (0.01 %, as
/// `limits::TIME_TOLERANCE`); the time returned is `hi`, which is within the limits.
pub const TIME_TOLERANCE: f64 = 1e-4;

/// Grid values below this share of a channel's largest cannot hold its maximum (as
/// `limits::extrema`).
const CANDIDATE_SHARE: f64 = 0.8;

/// Most candidate maxima refined per channel: the highest on the grid.
const CANDIDATES: usize = 4;

/// How exactly [`Online::usage_of`] finds the peaks.
#[derive(Clone, Copy, Debug)]
pub(super) struct Accuracy {
    /// Grid intervals.
    grid: usize,
    /// Channels whose grid peak is below this share of their limit are not refined (0: all
    /// are): between grid points a smooth signal rises by far less than the remaining tenth.
    decide: f64,
    /// Brent's tolerance, as a share of the bracket.
    tol: f64,
}

impl Accuracy {
    /// A search's last check: every channel that may reach its limit refined to rounding.
    const CONFIRM: Accuracy = Accuracy {
        grid: GRID,
        decide: 0.9,
        tol: 1e-8,
    };
    /// The exact usage: every candidate refined to rounding.
    pub(super) const EXACT: Accuracy = Accuracy {
        grid: GRID,
        decide: 0.0,
        tol: 1e-10,
    };
    /// While searching: what decides feasibility near the limits. Half the grid, and the
    /// peaks to 1e-4 of their bracket in time, which puts their value within about 1e-8 (the
    /// time's tolerance moves the ratio by 2e-4).
    const DECIDE: Accuracy = Accuracy {
        grid: GRID / 2,
        decide: 0.9,
        tol: 1e-4,
    };
}

/// A peak of `|f|` and when, s since the replan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    /// `max |f|`.
    pub value: f64,
    /// Where.
    pub t: f64,
}

/// A plan's peaks against the limits, per motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Usage<const M: usize> {
    /// Largest `|tau|` of each motor, N m.
    pub torque: [Peak; M],
    /// Largest `|qd|` of each motor's joint, rad/s.
    pub speed: [Peak; M],
    /// The largest peak-to-limit ratio (at most 1 within the limits).
    pub ratio: f64,
    /// The motor it belongs to, 0-based.
    pub motor: usize,
}

/// At least one limit, every limit finite and `> 0`.
pub(super) fn check_limits<const M: usize>(limits: &[MotorLimit; M]) -> Result<(), OnlineError> {
    let mut any = false;
    for (i, l) in limits.iter().enumerate() {
        for v in [l.max_torque, l.max_speed].into_iter().flatten() {
            if !(v.is_finite() && v > 0.0) {
                return Err(OnlineError::BadLimits { motor: i + 1 });
            }
            any = true;
        }
    }
    if any {
        Ok(())
    } else {
        Err(OnlineError::BadLimits { motor: 0 })
    }
}

/// `1 / limit`, 0 without a limit.
fn inverse(l: Option<f64>) -> f64 {
    l.map_or(0.0, |v| 1.0 / v)
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'_, R, N, M> {
    /// The peaks of `segs` against `limits`: every channel on the grid, then the candidate local
    /// maxima refined as `acc` says.
    pub(super) fn usage_of(
        &self,
        segs: &[Segment; M],
        limits: &[MotorLimit; M],
        acc: Accuracy,
        tabs: &mut [Table; M],
    ) -> Usage<M> {
        let tf = segs[0].tf;
        self.fill_tables(segs, tabs);
        let tabs = &*tabs;
        let inv_t: [f64; M] = core::array::from_fn(|i| inverse(limits[i].max_torque));
        let inv_s: [f64; M] = core::array::from_fn(|i| inverse(limits[i].max_speed));
        let grid_n = acc.grid.clamp(2, GRID);
        let mut grid_t = [[0.0; M]; GRID + 1];
        let mut grid_s = [[0.0; M]; GRID + 1];
        let mut bad = false;
        for i in 0..=grid_n {
            let t = tf * i as f64 / grid_n as f64;
            let (mut tau, mut speed) = ([0.0; M], [0.0; M]);
            self.limited_into(tabs, t, &mut tau, &mut speed);
            grid_t[i] = tau;
            grid_s[i] = speed;
            for k in 0..M {
                bad |= !(tau[k].is_finite() && speed[k].is_finite());
            }
        }
        let mut usage = Usage {
            torque: [Peak::default(); M],
            speed: [Peak::default(); M],
            ratio: 0.0,
            motor: 0,
        };
        if bad {
            usage.ratio = f64::INFINITY;
            return usage;
        }
        for k in 0..M {
            for (kind, grid, inv) in [(0, &grid_t, inv_t[k]), (1, &grid_s, inv_s[k])] {
                let peak = self.channel_peak(tabs, tf, &grid[..=grid_n], k, kind, inv, acc);
                let ratio = peak.value * inv;
                if kind == 0 {
                    usage.torque[k] = peak;
                } else {
                    usage.speed[k] = peak;
                }
                if ratio > usage.ratio {
                    usage.ratio = ratio;
                    usage.motor = k;
                }
            }
        }
        usage
    }

    /// One channel's peak: the grid's largest `|value|`, and each candidate local maximum
    /// refined by Brent's method when it may matter.
    #[allow(clippy::too_many_arguments)]
    fn channel_peak(
        &self,
        tabs: &[Table; M],
        tf: f64,
        grid: &[[f64; M]],
        k: usize,
        kind: usize,
        inv: f64,
        acc: Accuracy,
    ) -> Peak {
        let last = grid.len() - 1;
        let g = |i: usize| grid[i][k].abs();
        let (mut best, mut top) = (0, 0.0);
        for i in 0..=last {
            if g(i) > top {
                (best, top) = (i, g(i));
            }
        }
        let dt = tf / last as f64;
        let mut peak = Peak {
            value: top,
            t: best as f64 * dt,
        };
        if acc.decide > 0.0 && (inv == 0.0 || top * inv < acc.decide) {
            return peak;
        }
        // Interior local maxima of the grid, and an end that is higher than its neighbour (the
        // start of a replan from a moving state often is: its torque keeps rising from the
        // state's), each bracketed by its grid neighbours: the [`CANDIDATES`] highest of them
        // (a motion that swings many times has many about as high; a lower one cannot beat the
        // highest by more than the grid's error).
        let mut cands = [(0.0f64, usize::MAX); CANDIDATES];
        for i in 0..=last {
            let left = if i == 0 { 0.0 } else { g(i - 1) };
            let right = if i == last { 0.0 } else { g(i + 1) };
            if !(g(i) >= left && g(i) >= right && g(i) >= CANDIDATE_SHARE * top) {
                continue;
            }
            // Keep the highest: replace the lowest kept if this one is higher.
            let (slot, low) =
                cands
                    .iter()
                    .enumerate()
                    .fold((0, f64::INFINITY), |(si, sv), (j, c)| {
                        let v = if c.1 == usize::MAX { -1.0 } else { c.0 };
                        if v < sv { (j, v) } else { (si, sv) }
                    });
            if g(i) > low {
                cands[slot] = (g(i), i);
            }
        }
        for &(_, i) in &cands {
            if i == usize::MAX {
                continue;
            }
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(last));
            if acc.decide > 0.0 && i > 0 && i < last {
                // The parabola through the three grid values: when it is clearly on one side
                // of the limit, the decision needs no more.
                let (a, b, c) = (g(i - 1), g(i), g(i + 1));
                let den = a - 2.0 * b + c;
                let v = if den < 0.0 {
                    b - 0.125 * (a - c) * (a - c) / den
                } else {
                    b
                };
                let r = v * inv;
                if !(0.99..=1.01).contains(&r) {
                    if v > peak.value {
                        let shift = if den < 0.0 { 0.5 * (a - c) / den } else { 0.0 };
                        peak = Peak {
                            value: v,
                            t: (i as f64 + shift) * dt,
                        };
                    }
                    continue;
                }
            }
            let sign = grid[i][k].signum();
            let (t, v) = brent_max(
                |t| {
                    let (mut tau, mut speed) = ([0.0; M], [0.0; M]);
                    self.limited_into(tabs, t, &mut tau, &mut speed);
                    let v = if kind == 0 { tau[k] } else { speed[k] };
                    if v.is_finite() {
                        sign * v
                    } else {
                        f64::NEG_INFINITY
                    }
                },
                lo as f64 * dt,
                hi as f64 * dt,
                acc.tol,
            );
            if v > peak.value {
                peak = Peak { value: v, t };
            }
        }
        peak
    }

    /// The shortest motion from `starts` (to `ends`, or a stop) within `limits`; the planner
    /// keeps it.
    ///
    /// The peak-to-limit ratio against `t_f` falls steeply for short motions (torques as
    /// `t_f^-2`) and, from a moving state, rises again for long ones (the state's acceleration
    /// carried over a long time swings the arm far): the feasible times are an interval, and the
    /// search finds its lower end. In `x = ln t_f`, `f = ln ratio`: a feasible point first
    /// (marching downhill from the first guess, the last shortest time; a golden-section search
    /// for the least ratio when the march passes it), then the crossing to its left, bracketed
    /// and found by regula falsi (Illinois) to [`TIME_TOLERANCE`].
    pub(super) fn shortest(
        &mut self,
        starts: &[[f64; CAP]; M],
        ends: Option<&[f64; M]>,
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        check_limits(limits)?;
        // The state's own torque and speed are the motion's at t = 0, whatever t_f: beyond a
        // limit, no motion is within it.
        let mut now = Sample::<N, M>::default();
        let mut tabs = [Table::EMPTY; M];
        let segs = self.segments(starts, ends, 1.0);
        self.fill_tables(&segs, &mut tabs);
        self.sample_into(&tabs, 0.0, &mut now);
        for k in 0..M {
            let r = (now.tau[k].abs() * inverse(limits[k].max_torque))
                .max(now.qd[k].abs() * inverse(limits[k].max_speed));
            if r > 1.0 {
                return Err(OnlineError::Infeasible {
                    motor: k + 1,
                    ratio: r,
                });
            }
        }
        let (x_min, x_max) = (libm::log(MIN_DURATION), libm::log(MAX_DURATION));
        let mut worst = (0usize, 0.0f64);
        let mut f = |this: &Self, x: f64| -> f64 {
            let segs = this.segments(starts, ends, libm::exp(x));
            let u = this.usage_of(&segs, limits, Accuracy::DECIDE, &mut tabs);
            worst = (u.motor, u.ratio);
            if u.ratio > 0.0 {
                libm::log(u.ratio)
            } else {
                -700.0
            }
        };
        let infeasible = |worst: (usize, f64)| OnlineError::Infeasible {
            motor: worst.0 + 1,
            ratio: worst.1,
        };
        // 1. A feasible point.
        let x0 = libm::log(self.guess).max(x_min).min(x_max);
        let f0 = f(self, x0);
        let (mut xh, mut fh) = (x0, f0);
        // A point to its left, if the march passed one on the way (infeasible, f > 0).
        let mut left: Option<(f64, f64)> = None;
        if f0 > 0.0 {
            let step0 = 0.1;
            let x1 = (x0 + step0).min(x_max);
            let f1 = f(self, x1);
            let dir = if f1 < f0 { 1.0 } else { -1.0 };
            let (mut xa, mut fa) = if dir > 0.0 { (x1, f1) } else { (x0, f0) };
            let (mut xp, mut fp) = if dir > 0.0 { (x0, f0) } else { (x1, f1) };
            if fa <= 0.0 {
                left = Some((xp, fp));
                (xh, fh) = (xa, fa);
            } else {
                // The least step grows, so that a flat ratio is crossed in a few steps.
                let mut least = 0.05;
                loop {
                    // Aim at the crossing by the local slope, within [least, 2] in ln t_f.
                    let slope = (fa - fp) / (xa - xp);
                    let step = if slope * dir < 0.0 {
                        (fa / -(slope * dir)).clamp(least, 2.0_f64.max(least))
                    } else {
                        0.5_f64.max(least)
                    };
                    least *= 1.6;
                    let xn = (xa + dir * step * 1.05).max(x_min).min(x_max);
                    if xn == xa {
                        return Err(infeasible(worst));
                    }
                    let fnew = f(self, xn);
                    if fnew <= 0.0 {
                        if dir > 0.0 {
                            left = Some((xa, fa));
                        }
                        (xh, fh) = (xn, fnew);
                        break;
                    }
                    if fnew >= fa {
                        // Past the least ratio: find it between xp and xn.
                        let (mut a, mut b) = if dir > 0.0 { (xp, xn) } else { (xn, xp) };
                        let g = 0.381_966_011_250_105;
                        let mut c = a + g * (b - a);
                        let mut d = b - g * (b - a);
                        let (mut fc, mut fd) = (f(self, c), f(self, d));
                        let mut found = None;
                        for _ in 0..40 {
                            if fc <= 0.0 {
                                found = Some((c, fc));
                                break;
                            }
                            if fd <= 0.0 {
                                found = Some((d, fd));
                                break;
                            }
                            if b - a < 1e-2 {
                                break;
                            }
                            if fc < fd {
                                (b, d, fd) = (d, c, fc);
                                c = a + g * (b - a);
                                fc = f(self, c);
                            } else {
                                (a, c, fc) = (c, d, fd);
                                d = b - g * (b - a);
                                fd = f(self, d);
                            }
                        }
                        let Some(p) = found else {
                            return Err(infeasible(worst));
                        };
                        (xh, fh) = p;
                        break;
                    }
                    (xp, fp, xa, fa) = (xa, fa, xn, fnew);
                }
            }
        }
        // 2. An infeasible point to the left of the feasible one.
        let (mut xl, mut fl) = match left {
            Some(p) if p.0 < xh => p,
            _ => {
                let (mut xa, mut fa) = (xh, fh);
                let mut least = 0.02;
                loop {
                    // Torques fall as t_f^-2: the crossing by that slope, a little beyond (the
                    // least step growing, so that a flat ratio is crossed in a few steps).
                    let step = (-fa / 2.0).clamp(least, 2.0_f64.max(least)) * 1.1;
                    least *= 1.6;
                    let xn = (xa - step).max(x_min);
                    if xn >= xa {
                        // Feasible at the shortest time a replan makes.
                        let segs = self.segments(starts, ends, MIN_DURATION);
                        return self.keep(segs, MIN_DURATION);
                    }
                    let fnew = f(self, xn);
                    if fnew > 0.0 {
                        (xh, fh) = (xa, fa);
                        break (xn, fnew);
                    }
                    (xa, fa) = (xn, fnew);
                }
            }
        };
        // 3. The secant (regula falsi) on the bracket, each point nudged by a little under half
        // the tolerance towards the end that did not move last, so that, the function being
        // nearly straight in these coordinates, the bracket closes from both sides.
        let tol = libm::log(1.0 + TIME_TOLERANCE);
        let mut side = 0i8;
        // The widths of the last two brackets: where the secant does not halve the bracket
        // in two steps (the ratio jumps where the binding peak changes), bisection does.
        let mut widths = [f64::INFINITY; 2];
        for _ in 0..60 {
            let width = xh - xl;
            if width < tol {
                break;
            }
            let mut x = xh - fh * width / (fh - fl);
            x += match side {
                1 => -0.4 * tol,
                -1 => 0.4 * tol,
                _ => 0.0,
            };
            if !(x > xl + 0.05 * tol && x < xh - 0.05 * tol) || width > 0.5 * widths[0] {
                x = 0.5 * (xl + xh);
            }
            widths = [widths[1], width];
            let fx = f(self, x);
            if fx <= 0.0 {
                (xh, fh) = (x, fx);
                side = 1;
            } else {
                (xl, fl) = (x, fx);
                side = -1;
            }
        }
        let mut tf = libm::exp(xh);
        // Confirmed with every candidate refined to rounding; where the search's coarser look
        // was a little optimistic, a little longer (doubling steps from the tolerance).
        let mut step = TIME_TOLERANCE;
        for _ in 0..24 {
            let segs = self.segments(starts, ends, tf);
            let u = self.usage_of(&segs, limits, Accuracy::CONFIRM, &mut tabs);
            if u.ratio <= 1.0 {
                self.guess = tf;
                return self.keep(segs, tf);
            }
            worst = (u.motor, u.ratio);
            tf *= 1.0 + step;
            step *= 2.0;
            if tf > MAX_DURATION {
                break;
            }
        }
        Err(infeasible(worst))
    }

    fn keep(&mut self, segs: [Segment; M], tf: f64) -> Result<f64, OnlineError> {
        self.segs = segs;
        self.planned = true;
        Ok(tf)
    }
}
