//! [`SampledReference`]: a motor reference sampled at a uniform step (as `flatarm plan
//! --references` writes it), replayed as a [`MotorReference`].

use super::error::{SimError, check_len};
use super::input::MotorReference;

/// How far a step's change of `q` (or `qd`) may be from what the samples' `qd` (or `qdd`) give,
/// as a share of the largest step. A smooth motion sampled coarsely stays inside it: a quintic
/// rest-to-rest move over 12 steps is off by `h^3 q''''/12`, 3.6 % of its largest `qd` step. A
/// column left at zero, or in other units, is off by 100 % or more.
pub const CONSISTENCY: f64 = 0.25;

/// `q`, `qd` and `qdd` of the motor joints sampled at a uniform step from `t = 0`, interpolated
/// between samples: `q` and `qd` by cubic Hermite interpolation (each with its sampled
/// derivative, `qd` and `qdd`), `qdd` linearly, so the reference is continuously differentiable
/// and its interpolation error is of order `h^4` in `q`.
///
/// Before `t = 0` the first sample holds; after the last sample the last `q` holds at rest
/// (`qd = qdd = 0`). Every sample time is a breakpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledReference {
    dt: f64,
    motors: usize,
    /// Per sample: `q`, then `qd`, then `qdd` of every motor.
    values: Vec<f64>,
    knots: Vec<f64>,
}

impl SampledReference {
    /// A reference from one `(q, qd, qdd)` triple of slices per sample (each of length
    /// `motors`).
    ///
    /// Errors: `dt` not finite and positive, no samples or no motors, rows of different lengths,
    /// or a value that is not finite.
    pub fn new(dt: f64, samples: &[[&[f64]; 3]]) -> Result<Self, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidArgument {
                what: "sample step dt (finite, > 0)",
                value: dt,
            });
        }
        let motors = samples.first().map_or(0, |s| s[0].len());
        if motors == 0 {
            return Err(SimError::InvalidArgument {
                what: "number of samples and of motors of a sampled reference (>= 1)",
                value: 0.0,
            });
        }
        let mut values = Vec::with_capacity(3 * motors * samples.len());
        for s in samples {
            for part in s {
                check_len("reference sample", motors, part.len())?;
                if let Some(bad) = part.iter().find(|v| !v.is_finite()) {
                    return Err(SimError::InvalidArgument {
                        what: "sampled reference value (finite)",
                        value: *bad,
                    });
                }
                values.extend_from_slice(part);
            }
        }
        let knots = (1..samples.len()).map(|i| i as f64 * dt).collect();
        let reference = Self {
            dt,
            motors,
            values,
            knots,
        };
        reference.check()?;
        Ok(reference)
    }

    /// That the angles are within [`crate::motion::plan::MAX_ANGLE`] and that each column is the
    /// rate of the one before it over every step, to [`CONSISTENCY`] of the column's largest step:
    /// by the trapezoidal rule with its end correction, `q_(i+1) - q_i = h (qd_i + qd_(i+1))/2 +
    /// h^2 (qdd_i - qdd_(i+1))/12` (exact for a quartic), and `qd_(i+1) - qd_i = h (qdd_i +
    /// qdd_(i+1))/2` (exact for a cubic `q`).
    fn check(&self) -> Result<(), SimError> {
        let h = self.dt;
        let limit = crate::motion::plan::MAX_ANGLE;
        for j in 0..self.motors {
            for i in 0..self.len() {
                let q = self.at(i, j)[0];
                if q.abs() > limit {
                    return Err(SimError::ReferenceAngle {
                        motor: j + 1,
                        sample: i,
                        value: q,
                        limit,
                    });
                }
            }
            let steps = |k: usize| {
                (0..self.len().saturating_sub(1)).map(move |i| {
                    let (a, b) = (self.at(i, j), self.at(i + 1, j));
                    let found = b[k] - a[k];
                    let mut expected = 0.5 * h * (a[k + 1] + b[k + 1]);
                    if k == 0 {
                        expected += h * h * (a[2] - b[2]) / 12.0;
                    }
                    (i, found, expected)
                })
            };
            for (k, column, of) in [(0, "qd", "q"), (1, "qdd", "qd")] {
                let scale = steps(k).fold(0.0f64, |m, (_, f, e)| m.max(f.abs()).max(e.abs()));
                let worst = steps(k).max_by(|x, y| (x.1 - x.2).abs().total_cmp(&(y.1 - y.2).abs()));
                if let Some((i, found, expected)) = worst
                    && (found - expected).abs() > CONSISTENCY * scale
                {
                    return Err(SimError::InconsistentReference {
                        column,
                        of,
                        motor: j + 1,
                        sample: i,
                        next: i + 1,
                        found,
                        expected,
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / (3 * self.motors)
    }

    /// Whether there are no samples (never true for a constructed reference).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Time of the last sample, s.
    pub fn end_time(&self) -> f64 {
        (self.len() - 1) as f64 * self.dt
    }

    /// `[q, qd, qdd]` of sample `i`, motor `j`.
    fn at(&self, i: usize, j: usize) -> [f64; 3] {
        let base = 3 * self.motors * i;
        let m = self.motors;
        [
            self.values[base + j],
            self.values[base + m + j],
            self.values[base + 2 * m + j],
        ]
    }
}

/// Cubic Hermite interpolation of `(y0, d0)` and `(y1, d1)` over a step `h` at fraction `f`:
/// the value and the derivative.
fn hermite(y0: f64, d0: f64, y1: f64, d1: f64, h: f64, f: f64) -> (f64, f64) {
    let (f2, f3) = (f * f, f * f * f);
    let value = (2.0 * f3 - 3.0 * f2 + 1.0) * y0
        + (f3 - 2.0 * f2 + f) * h * d0
        + (-2.0 * f3 + 3.0 * f2) * y1
        + (f3 - f2) * h * d1;
    let slope = ((6.0 * f2 - 6.0 * f) * y0 + (-6.0 * f2 + 6.0 * f) * y1) / h
        + (3.0 * f2 - 4.0 * f + 1.0) * d0
        + (3.0 * f2 - 2.0 * f) * d1;
    (value, slope)
}

impl MotorReference for SampledReference {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let last = self.len() - 1;
        let outputs = q.iter_mut().zip(qd.iter_mut()).zip(qdd.iter_mut());
        if t > self.end_time() || t.is_nan() || t <= 0.0 || last == 0 {
            let (i, rest) = if t > self.end_time() {
                (last, true)
            } else {
                (0, false)
            };
            for (j, ((q, qd), qdd)) in outputs.take(self.motors).enumerate() {
                let [a, b, c] = self.at(i, j);
                (*q, *qd, *qdd) = if rest { (a, 0.0, 0.0) } else { (a, b, c) };
            }
            return;
        }
        let s = t / self.dt;
        let i = (s.floor() as usize).min(last - 1);
        let f = (s - i as f64).clamp(0.0, 1.0);
        for (j, ((q, qd), qdd)) in outputs.take(self.motors).enumerate() {
            let ([q0, v0, a0], [q1, v1, a1]) = (self.at(i, j), self.at(i + 1, j));
            *q = hermite(q0, v0, q1, v1, self.dt, f).0;
            *qd = hermite(v0, a0, v1, a1, self.dt, f).0;
            *qdd = a0 + f * (a1 - a0);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.knots
    }

    fn motors(&self) -> Option<usize> {
        Some(self.motors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_replays_a_cubic_exactly_and_a_sine_to_h4() {
        // A cubic is reproduced exactly by Hermite interpolation of its values and slopes; its
        // second derivative is linear, so qdd is exact too.
        let cubic = |t: f64| [t * t * t - t, 3.0 * t * t - 1.0, 6.0 * t];
        let rows: Vec<[f64; 3]> = (0..=10).map(|i| cubic(i as f64 * 0.1)).collect();
        let parts: Vec<[Vec<f64>; 3]> = rows
            .iter()
            .map(|r| [vec![r[0]], vec![r[1]], vec![r[2]]])
            .collect();
        let samples: Vec<[&[f64]; 3]> = parts
            .iter()
            .map(|p| [&p[0][..], &p[1][..], &p[2][..]])
            .collect();
        let r = SampledReference::new(0.1, &samples).unwrap();
        assert_eq!(
            (r.len(), r.motors(), r.breakpoints().len()),
            (11, Some(1), 10)
        );
        let (mut q, mut qd, mut qdd) = ([0.0], [0.0], [0.0]);
        for t in [0.03, 0.37, 0.5, 0.99] {
            r.motor_state(t, &mut q, &mut qd, &mut qdd);
            let want = cubic(t);
            assert!((q[0] - want[0]).abs() < 1e-14, "q at {t}");
            // qd from (qd, qdd) is exact only up to the cubic term of qd (a quadratic): exact.
            assert!((qd[0] - want[1]).abs() < 1e-13, "qd at {t}");
            assert!((qdd[0] - want[2]).abs() < 1e-13, "qdd at {t}");
        }
        // After the end: the last angle, at rest; before the start: the first sample.
        r.motor_state(2.0, &mut q, &mut qd, &mut qdd);
        assert_eq!((q[0], qd[0], qdd[0]), (cubic(1.0)[0], 0.0, 0.0));
        r.motor_state(-1.0, &mut q, &mut qd, &mut qdd);
        assert_eq!([q[0], qd[0], qdd[0]], cubic(0.0));
        // A sine: halving the step divides the error in q by about 16.
        let err = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let rows: Vec<[Vec<f64>; 3]> = (0..=n)
                .map(|i| {
                    let t = i as f64 * h;
                    [vec![t.sin()], vec![t.cos()], vec![-t.sin()]]
                })
                .collect();
            let s: Vec<[&[f64]; 3]> = rows
                .iter()
                .map(|p| [&p[0][..], &p[1][..], &p[2][..]])
                .collect();
            let r = SampledReference::new(h, &s).unwrap();
            (0..1000)
                .map(|k| {
                    let t = k as f64 * 1e-3 + 1e-4;
                    let (mut q, mut qd, mut qdd) = ([0.0], [0.0], [0.0]);
                    r.motor_state(t, &mut q, &mut qd, &mut qdd);
                    (q[0] - t.sin()).abs()
                })
                .fold(0.0, f64::max)
        };
        let ratio = err(0.1) / err(0.05);
        assert!((12.0..20.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn bad_references_are_errors() {
        let one: [&[f64]; 3] = [&[1.0], &[0.0], &[0.0]];
        assert!(SampledReference::new(0.0, &[one]).is_err());
        assert!(SampledReference::new(0.1, &[]).is_err());
        let short: [&[f64]; 3] = [&[1.0], &[0.0], &[]];
        assert!(matches!(
            SampledReference::new(0.1, &[one, short]),
            Err(SimError::Length { .. })
        ));
        let nan: [&[f64]; 3] = [&[f64::NAN], &[0.0], &[0.0]];
        assert!(SampledReference::new(0.1, &[one, nan]).is_err());
    }

    /// The rows of `f(t) = [q, qd, qdd]` at `i h` up to `tf`, then `edit` applied to each.
    fn rows(f: impl Fn(f64) -> [f64; 3], h: f64, tf: f64) -> Vec<[Vec<f64>; 3]> {
        let n = (tf / h).round() as usize;
        (0..=n).map(|i| f(i as f64 * h).map(|v| vec![v])).collect()
    }

    fn build(rows: &[[Vec<f64>; 3]], h: f64) -> Result<SampledReference, SimError> {
        let s: Vec<[&[f64]; 3]> = rows
            .iter()
            .map(|p| [&p[0][..], &p[1][..], &p[2][..]])
            .collect();
        SampledReference::new(h, &s)
    }

    #[test]
    fn columns_that_do_not_describe_one_motion_are_refused() {
        // A quintic rest-to-rest 0 -> pi in 0.6 s, sampled coarsely (20 Hz) and finely (1 kHz):
        // consistent, and the worst step's mismatch is far inside the tolerance.
        let (a, tf) = (core::f64::consts::PI, 0.6);
        let quintic = |t: f64| {
            let s = t / tf;
            let p = a * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            let v = a * (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / tf;
            let acc = a * (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (tf * tf);
            [p, v, acc]
        };
        for h in [0.05, 1e-3] {
            assert!(build(&rows(quintic, h, tf), h).is_ok(), "h = {h}");
        }
        // The cubic 0 -> pi in 0.6 s with its qdd column left at zero.
        let cubic = |t: f64| {
            let s = t / tf;
            [
                a * (3.0 * s * s - 2.0 * s.powi(3)),
                a * (6.0 * s - 6.0 * s * s) / tf,
                0.0,
            ]
        };
        assert!(matches!(
            build(&rows(cubic, 1e-3, tf), 1e-3),
            Err(SimError::InconsistentReference { column: "qdd", .. })
        ));
        // qd in deg/s beside q in rad.
        let degrees = |t: f64| {
            let [p, v, acc] = quintic(t);
            [p, v.to_degrees(), acc]
        };
        let e = build(&rows(degrees, 1e-3, tf), 1e-3).unwrap_err();
        assert!(
            matches!(e, SimError::InconsistentReference { column: "qd", .. }),
            "{e}"
        );
        // An angle of 1e4 rad: beyond 100 turns.
        let far = |t: f64| [1e4 + t, 1.0, 0.0];
        assert!(matches!(
            build(&rows(far, 1e-3, tf), 1e-3),
            Err(SimError::ReferenceAngle { .. })
        ));
    }
}
