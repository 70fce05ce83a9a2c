//! The adaptive Dormand-Prince 5(4) integrator.

use super::error::SimError;

/// Options of the adaptive Dormand-Prince 5(4) integrator.
///
/// A step is accepted when the RMS over the components of `err_i / (atol + rtol * max(|y_i|,
/// |y_new_i|))` is at most 1, where `err_i` is the difference between the embedded 5th- and
/// 4th-order solutions: `rtol` and `atol` bound the local error per step, and the global error
/// is typically a modest multiple of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorOptions {
    /// Relative tolerance (default `1e-10`).
    pub rtol: f64,
    /// Absolute tolerance (default `1e-12`).
    pub atol: f64,
    /// Maximum number of step attempts, accepted and rejected (default `1_000_000`); exceeding it
    /// returns [`SimError::MaxSteps`] instead of running on.
    pub max_steps: usize,
    /// First step size; `None` (default) chooses it automatically (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Largest step size (default infinite).
    pub max_step: f64,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: f64::INFINITY,
        }
    }
}

impl IntegratorOptions {
    fn validate(&self) -> Result<(), SimError> {
        let bad = |what, value| Err(SimError::InvalidArgument { what, value });
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return bad("rtol (finite, >= 0)", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return bad("atol (finite, >= 0)", self.atol);
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return bad("tolerances (rtol and atol not both 0)", 0.0);
        }
        if let Some(h) = self.initial_step
            && !(h.is_finite() && h > 0.0)
        {
            return bad("initial_step (finite, > 0)", h);
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad("max_step (> 0)", self.max_step);
        }
        Ok(())
    }
}

/// Work done by an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The 5th-order weights: stage 7 is evaluated at the new point (FSAL).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Integrates `y' = rhs(t, y)` from `(t0, y0)` and calls `observer(t, y)` at each of the sorted
/// `outputs` (times `>= t0`; integration ends at the last one), landing on each exactly.
///
/// The step never crosses a time in `breakpoints` (any order; those outside `(t0, t_last)` are
/// ignored): the integrator stops there and restarts with a fresh derivative, and on each interval
/// between stops it evaluates `rhs` only at times strictly inside (see [`TorqueInput`](super::TorqueInput)), so a
/// right-hand side that jumps at a breakpoint is integrated as two smooth pieces. Errors from
/// `rhs` are passed through; a step whose error estimate is not finite is rejected and retried
/// with a smaller step.
pub fn integrate<F, O>(
    mut rhs: F,
    t0: f64,
    y0: &[f64],
    outputs: &[f64],
    breakpoints: &[f64],
    options: &IntegratorOptions,
    mut observer: O,
) -> Result<Stats, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    O: FnMut(f64, &[f64]),
{
    options.validate()?;
    if !t0.is_finite() {
        return Err(SimError::InvalidArgument {
            what: "initial time (finite)",
            value: t0,
        });
    }
    if outputs.iter().any(|t| !t.is_finite())
        || outputs.windows(2).any(|w| w[1] < w[0])
        || outputs.first().is_some_and(|&t| t < t0)
    {
        return Err(SimError::BadOutputTimes);
    }
    let mut stats = Stats::default();
    let Some(&t_final) = outputs.last() else {
        return Ok(stats);
    };
    let dim = y0.len();
    let mut y = y0.to_vec();
    let mut oi = 0;
    while oi < outputs.len() && outputs[oi] <= t0 {
        observer(t0, &y);
        oi += 1;
    }
    if oi == outputs.len() {
        return Ok(stats);
    }

    // Hard stops: breakpoints strictly inside (t0, t_final), then t_final.
    let mut stops: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| b.is_finite() && b > t0 && b < t_final)
        .collect();
    stops.sort_by(f64::total_cmp);
    stops.push(t_final);
    // Breakpoints closer than a few ulps are one.
    stops.dedup_by(|b, a| *b - *a <= 16.0 * f64::EPSILON * a.abs().max(b.abs()));
    if let Some(last) = stops.last_mut() {
        *last = t_final;
    }

    let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0; dim]);
    let mut ynew = vec![0.0; dim];
    let mut ystage = vec![0.0; dim];
    let mut h = options.initial_step;
    let mut t = t0;
    let mut attempts = 0usize;
    let mut last_rejected = false;

    for &tb in &stops {
        // Evaluate only inside (ta, tb): nudge by one ulp off each breakpoint.
        let lo = if t == t0 { t0 } else { t.next_up() };
        let hi = tb.next_down().max(lo);
        let clamp = |s: f64| s.clamp(lo, hi);
        rhs(clamp(t), &y, &mut k[0])?;
        stats.evaluations += 1;
        let mut hprop = match h {
            Some(h) => h,
            None => {
                stats.evaluations += 1;
                initial_step(&mut rhs, t, tb, clamp, &y, &k[0], options, &mut ystage)?
            }
        };
        while t < tb {
            let target = tb.min(outputs[oi]);
            let remaining = target - t;
            let mut hs = hprop.min(options.max_step);
            let landing = hs * 1.01 >= remaining;
            if landing {
                hs = remaining;
            }
            attempts += 1;
            if attempts > options.max_steps {
                return Err(SimError::MaxSteps {
                    t,
                    steps: attempts - 1,
                });
            }
            // A step shortened to land on a stop may be as short as it likes.
            if !landing
                && (hs <= 4.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE) || t + hs == t)
            {
                return Err(SimError::StepTooSmall { t, h: hs });
            }
            // Stages 2..7.
            for s in 1..7 {
                for i in 0..dim {
                    let mut acc = 0.0;
                    for (j, kj) in k.iter().enumerate().take(s) {
                        acc += A[s][j] * kj[i];
                    }
                    ystage[i] = y[i] + hs * acc;
                }
                if s == 6 {
                    ynew.copy_from_slice(&ystage);
                }
                rhs(clamp(t + C[s] * hs), &ystage, &mut k[s])?;
                stats.evaluations += 1;
            }
            let mut sum = 0.0;
            for i in 0..dim {
                let mut e = 0.0;
                for (ej, kj) in E.iter().zip(&k) {
                    e += ej * kj[i];
                }
                let sc = options.atol + options.rtol * y[i].abs().max(ynew[i].abs());
                // (An exactly zero error estimate is zero even where the scale is 0.)
                let r = if e == 0.0 { 0.0 } else { hs * e / sc };
                sum += r * r;
            }
            let err = if dim == 0 {
                0.0
            } else {
                (sum / dim as f64).sqrt()
            };
            if err.is_finite() && err <= 1.0 {
                stats.accepted += 1;
                let mut fac = if err == 0.0 {
                    FAC_MAX
                } else {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
                };
                if last_rejected {
                    fac = fac.min(1.0);
                }
                last_rejected = false;
                let hnext = hs * fac;
                // A step shortened to land on a stop says little about the right step size.
                hprop = if landing { hnext.max(hprop) } else { hnext };
                t = if landing { target } else { t + hs };
                std::mem::swap(&mut y, &mut ynew);
                k.swap(0, 6);
                while oi < outputs.len() && outputs[oi] <= t {
                    observer(t, &y);
                    oi += 1;
                }
            } else {
                stats.rejected += 1;
                last_rejected = true;
                let fac = if err.is_finite() {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, 1.0)
                } else {
                    FAC_MIN
                };
                hprop = hs * fac;
            }
        }
        h = Some(hprop);
    }
    Ok(stats)
}

/// Hairer's initial step heuristic (Hairer, Norsett, Wanner, Solving ODEs I, II.4).
#[allow(clippy::too_many_arguments)]
fn initial_step<F>(
    rhs: &mut F,
    t: f64,
    tb: f64,
    clamp: impl Fn(f64) -> f64,
    y: &[f64],
    f0: &[f64],
    options: &IntegratorOptions,
    work: &mut [f64],
) -> Result<f64, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
{
    let dim = y.len();
    if dim == 0 {
        return Ok((tb - t).min(options.max_step));
    }
    let sc: Vec<f64> = y
        .iter()
        .map(|v| options.atol + options.rtol * v.abs())
        .collect();
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let s: f64 = v.map(|x| x * x).sum();
        (s / dim as f64).sqrt()
    };
    let d0 = rms(&mut y.iter().zip(&sc).map(|(a, s)| a / s));
    let d1 = rms(&mut f0.iter().zip(&sc).map(|(a, s)| a / s));
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 || !d1.is_finite() {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(tb - t).min(options.max_step);
    for i in 0..dim {
        work[i] = y[i] + h0 * f0[i];
    }
    let mut f1 = vec![0.0; dim];
    rhs(clamp(t + h0), work, &mut f1)?;
    let d2 = rms(&mut f1.iter().zip(f0).zip(&sc).map(|((a, b), s)| (a - b) / s)) / h0;
    let dm = d1.max(d2);
    let h1 = if !dm.is_finite() || dm <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dm).powf(0.2)
    };
    Ok((100.0 * h0).min(h1).min(options.max_step))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::test_util::run_ode;

    #[test]
    fn exponential_growth_and_decay() {
        let outputs: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        for lambda in [1.0, -1.0, -20.0] {
            let (out, stats) = run_ode(
                |_, y, dy| {
                    dy[0] = lambda * y[0];
                    Ok(())
                },
                &[1.0],
                &outputs,
                &[],
                &IntegratorOptions::default(),
            )
            .unwrap();
            assert_eq!(out.len(), outputs.len());
            let mut worst = 0.0_f64;
            for ((t, y), want_t) in out.iter().zip(&outputs) {
                assert_eq!(t, want_t, "output times are exact");
                let exact = (lambda * t).exp();
                worst = worst.max((y[0] - exact).abs() / (exact + 1e-12 / 1e-10));
            }
            assert!(worst < 2e-9, "lambda {lambda}: relative error {worst:e}");
            assert!(stats.accepted > 0 && stats.evaluations > 6 * stats.accepted);
        }
    }

    #[test]
    fn harmonic_oscillator_twenty_periods() {
        let w = 2.0 * std::f64::consts::PI;
        let outputs: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
        let (out, _) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &outputs,
            &[],
            &IntegratorOptions::default(),
        )
        .unwrap();
        let worst = out
            .iter()
            .map(|(t, y)| {
                (y[0] - (w * t).cos())
                    .abs()
                    .max((y[1] / w + (w * t).sin()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "error {worst:e} after 20 periods");
        // Looser tolerance, looser answer, fewer steps: the tolerance is actually in control.
        let loose = IntegratorOptions {
            rtol: 1e-6,
            atol: 1e-8,
            ..Default::default()
        };
        let (out6, s6) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &[20.0],
            &[],
            &loose,
        )
        .unwrap();
        let e6 = (out6[0].1[0] - 1.0).abs();
        assert!(e6 < 1e-4 && e6 > worst, "rtol 1e-6 error {e6:e}");
        assert!(s6.accepted < 2000);
    }

    #[test]
    fn breakpoints_are_not_stepped_across() {
        // y' = step(t - 0.5) + 2 |t - 0.7|: y(1) = 0.5 + (0.49 + 0.09).
        let f = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t >= 0.5 { 1.0 } else { 0.0 } + 2.0 * (t - 0.7).abs();
            Ok(())
        };
        let (out, stats) = run_ode(
            f,
            &[0.0],
            &[0.25, 1.0],
            &[0.7, 0.5, 3.0, -1.0],
            &Default::default(),
        )
        .unwrap();
        assert_eq!(out[0].0, 0.25);
        assert!((out[0].1[0] - 2.0 * (0.7 * 0.25 - 0.25 * 0.25 / 2.0)).abs() < 1e-15);
        assert!((out[1].1[0] - 1.08).abs() < 1e-14, "{}", out[1].1[0]);
        assert_eq!(stats.rejected, 0, "piecewise polynomial: no step rejected");
        // The value exactly at a breakpoint is never used: a spike there changes nothing.
        let spike = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t == 0.5 { 1e9 } else { 1.0 };
            Ok(())
        };
        let (out, _) = run_ode(spike, &[0.0], &[1.0], &[0.5], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.0).abs() < 1e-14);
        // Without the breakpoint the step is still integrated, at the cost of rejections.
        let (out, stats) = run_ode(f, &[0.0], &[1.0], &[], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.08).abs() < 1e-8);
        assert!(stats.rejected > 0);
    }

    #[test]
    fn integrator_errors_instead_of_hanging() {
        let few = IntegratorOptions {
            max_steps: 10,
            ..Default::default()
        };
        let osc = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[100.0], &[], &few),
            Err(SimError::MaxSteps { steps: 10, .. })
        ));
        // Blow-up at t = 1.
        let blow = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[0] * y[0];
            Ok(())
        };
        let e = run_ode(blow, &[1.0], &[2.0], &[], &Default::default()).unwrap_err();
        assert!(
            matches!(e, SimError::StepTooSmall { .. } | SimError::MaxSteps { .. }),
            "{e}"
        );
        let bad = IntegratorOptions {
            rtol: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[1.0], &[], &bad),
            Err(SimError::InvalidArgument { .. })
        ));
        assert_eq!(
            run_ode(osc, &[1.0, 0.0], &[1.0, 0.5], &[], &Default::default()).unwrap_err(),
            SimError::BadOutputTimes
        );
        // rhs errors pass through.
        let failing = |t: f64, _: &[f64], _: &mut [f64]| Err(SimError::NonFinite { t });
        assert!(matches!(
            run_ode(failing, &[1.0], &[1.0], &[], &Default::default()),
            Err(SimError::NonFinite { .. })
        ));
        // No outputs: nothing to do.
        let (out, stats) = run_ode(osc, &[1.0, 0.0], &[], &[], &Default::default()).unwrap();
        assert!(out.is_empty() && stats.evaluations == 0);
    }
}
