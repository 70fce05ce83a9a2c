//! [`SampledReference`]: a motor reference sampled at a uniform step (as `flatarm plan
//! --references` writes it), replayed as a [`MotorReference`].

use super::error::{SimError, check_len};
use super::input::MotorReference;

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
        Ok(Self {
            dt,
            motors,
            values,
            knots,
        })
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
}
