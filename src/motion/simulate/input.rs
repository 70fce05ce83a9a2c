//! What drives a simulation: motor torques ([`TorqueInput`] and the inputs it ships with), or a
//! prescribed motion of the motor joints ([`MotorReference`]).

use super::error::{SimError, check_len};

/// Motor torques as a function of time, and optionally of the state (feedback).
///
/// Closures `Fn(f64, &mut [f64])` implement it with no breakpoints. The simulator asks for the
/// torques through [`TorqueInput::torques_with_state`], which by default ignores the state and
/// calls [`TorqueInput::torques`]; a feedback law such as [`Servo`](super::Servo) overrides it.
/// The integrator evaluates the input on each interval between consecutive breakpoints only at
/// times strictly inside it (a time within one ulp of a breakpoint is moved inside), so an input
/// may jump at a breakpoint and the value it returns exactly there does not matter to the
/// integration; it only appears in the recorded samples. Between breakpoints the torques should
/// be smooth in time and state: the integrator's accuracy rests on it.
pub trait TorqueInput {
    /// Writes the motor torques at time `t` into `tau` (length `n - p`; it arrives zeroed).
    fn torques(&self, t: f64, tau: &mut [f64]);

    /// Writes the motor torques at time `t` and joint state `(q, qd)` (each of length `n`, all
    /// joints) into `tau` (length `n - p`; it arrives zeroed). This is what the simulator calls.
    /// Default: [`TorqueInput::torques`], independent of the state.
    fn torques_with_state(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        let _ = (q, qd);
        self.torques(t, tau);
    }

    /// Sorted times at which the torques may be discontinuous or have a kink (for example the
    /// end of the motion `t_f`, or the knots of a sampled profile); the integrator restarts at
    /// each of them instead of stepping across. Default: none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }

    /// Number of torques the input provides, if it knows; [`simulate`](super::simulate) then
    /// checks it against the robot's number of motors. Default: `None`.
    fn motors(&self) -> Option<usize> {
        None
    }
}

impl<F: Fn(f64, &mut [f64])> TorqueInput for F {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self(t, tau)
    }
}

/// No motor torque at all (the motor joints are free).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZeroTorque;

impl TorqueInput for ZeroTorque {
    fn torques(&self, _t: f64, tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

/// Any input with extra breakpoints (for example a closure that switches off at `t_f`).
#[derive(Clone, Debug, PartialEq)]
pub struct WithBreakpoints<I> {
    input: I,
    breakpoints: Vec<f64>,
}

impl<I: TorqueInput> WithBreakpoints<I> {
    /// `input` with `extra` breakpoints added to its own (non-finite ones are dropped).
    pub fn new(input: I, extra: &[f64]) -> Self {
        let breakpoints = merge_breakpoints(input.breakpoints(), extra);
        Self { input, breakpoints }
    }

    /// The wrapped input.
    pub fn input(&self) -> &I {
        &self.input
    }
}

impl<I: TorqueInput> TorqueInput for WithBreakpoints<I> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self.input.torques(t, tau);
    }

    fn torques_with_state(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        self.input.torques_with_state(t, q, qd, tau);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        self.input.motors()
    }
}

/// The finite times of `a` and `b`, sorted, without duplicates.
pub(super) fn merge_breakpoints(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = a
        .iter()
        .chain(b)
        .copied()
        .filter(|t| t.is_finite())
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// A prescribed motion of the motor joints `1..=n-p`: their angles, velocities and
/// accelerations as functions of time.
///
/// It is the reference of a [`Servo`](super::Servo) (which reads `q` and `qd`) and the motion
/// that [`simulate_prescribed`](super::simulate_prescribed) imposes exactly (which also reads
/// `qdd`). Closures `Fn(f64, &mut [f64], &mut [f64], &mut [f64])` (`t, q, qd, qdd`) implement
/// it with no breakpoints. Breakpoints have the meaning they have for a [`TorqueInput`]: the
/// integrator stops there, so `qdd` may jump at one.
pub trait MotorReference {
    /// Writes `q`, `qd` and `qdd` of the motor joints at time `t` (each of length `n - p`; they
    /// arrive zeroed).
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]);

    /// Sorted times at which the motion may be non-smooth (for example where `qdd` jumps).
    /// Default: none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }

    /// Number of motor joints the motion describes, if it knows; it is checked against the
    /// robot. Default: `None`.
    fn motors(&self) -> Option<usize> {
        None
    }
}

impl<F: Fn(f64, &mut [f64], &mut [f64], &mut [f64])> MotorReference for F {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        self(t, q, qd, qdd)
    }
}

/// What a [`SampledProfile`] gives after its last sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AfterEnd {
    /// Zero torque (the motors switch off).
    Zero,
    /// The last sample's value, held.
    Hold,
}

/// Motor torques sampled at a uniform time step from `t = 0`, linearly interpolated between
/// samples.
///
/// Sample `i` is the torque at `t = i * dt`. Before `t = 0` the first sample holds; after the
/// last sample at `t_end = (len - 1) * dt` the profile is zero or holds the last sample
/// ([`AfterEnd`]); at `t_end` itself it is the last sample. Every sample time is a breakpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledProfile {
    dt: f64,
    motors: usize,
    values: Vec<f64>,
    after_end: AfterEnd,
    knots: Vec<f64>,
}

impl SampledProfile {
    /// A profile of `values.len() / motors` samples, row-major (`values[i * motors + j]` is motor
    /// `j` at `t = i * dt`). Errors: `dt` not finite and positive, `motors == 0`, no samples, a
    /// length that is not a multiple of `motors`, or a non-finite value.
    pub fn new(
        dt: f64,
        motors: usize,
        values: Vec<f64>,
        after_end: AfterEnd,
    ) -> Result<Self, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidArgument {
                what: "sample step dt (finite, > 0)",
                value: dt,
            });
        }
        if motors == 0 {
            return Err(SimError::InvalidArgument {
                what: "number of motors of a sampled profile (>= 1)",
                value: 0.0,
            });
        }
        if values.is_empty() || !values.len().is_multiple_of(motors) {
            return Err(SimError::Length(flatarm_core::WrongLength {
                what: "values (a non-zero multiple of motors)",
                expected: motors * values.len().div_ceil(motors).max(1),
                found: values.len(),
            }));
        }
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(SimError::InvalidArgument {
                what: "sampled torque (finite)",
                value: *bad,
            });
        }
        let len = values.len() / motors;
        let knots = (1..len).map(|i| i as f64 * dt).collect();
        Ok(Self {
            dt,
            motors,
            values,
            after_end,
            knots,
        })
    }

    /// A profile from one slice per sample; every sample must have the same non-zero length.
    pub fn from_samples<S: AsRef<[f64]>>(
        dt: f64,
        samples: &[S],
        after_end: AfterEnd,
    ) -> Result<Self, SimError> {
        let motors = samples.first().map_or(0, |s| s.as_ref().len());
        let mut values = Vec::with_capacity(motors * samples.len());
        for s in samples {
            check_len("sample", motors, s.as_ref().len())?;
            values.extend_from_slice(s.as_ref());
        }
        Self::new(dt, motors, values, after_end)
    }

    /// The sample step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / self.motors
    }

    /// Whether there are no samples (never true for a constructed profile).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Time of the last sample, `(len - 1) * dt`.
    pub fn end_time(&self) -> f64 {
        (self.len() - 1) as f64 * self.dt
    }

    /// Sample `i` (the torques at `t = i * dt`), if it exists.
    pub fn sample(&self, i: usize) -> Option<&[f64]> {
        self.values.get(i * self.motors..(i + 1) * self.motors)
    }
}

impl TorqueInput for SampledProfile {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        let m = self.motors;
        let last = self.len() - 1;
        let row = |i: usize| &self.values[i * m..(i + 1) * m];
        if t > self.end_time() {
            match self.after_end {
                AfterEnd::Zero => tau.iter_mut().take(m).for_each(|x| *x = 0.0),
                AfterEnd::Hold => crate::math::copy_into(tau, row(last)),
            }
            return;
        }
        if t.is_nan() || t <= 0.0 || last == 0 {
            // Before the start (or NaN): the first sample.
            crate::math::copy_into(tau, row(0));
            return;
        }
        let s = t / self.dt;
        let i = (s.floor() as usize).min(last - 1);
        let f = (s - i as f64).clamp(0.0, 1.0);
        let (a, b) = (row(i), row(i + 1));
        for ((x, a), b) in tau.iter_mut().zip(a).zip(b) {
            *x = a + f * (b - a);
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
    use crate::motion::simulate::test_util::run_ode;

    #[test]
    fn sampled_profile_interpolates_and_ends() {
        let p = SampledProfile::from_samples(
            0.5,
            &[[0.0, 1.0], [2.0, 1.0], [4.0, -1.0]],
            AfterEnd::Zero,
        )
        .unwrap();
        assert_eq!(p.len(), 3);
        assert_eq!(p.end_time(), 1.0);
        assert_eq!(p.breakpoints(), &[0.5, 1.0]);
        assert_eq!(p.motors(), Some(2));
        let at = |p: &SampledProfile, t: f64| {
            let mut tau = [9.0; 2];
            p.torques(t, &mut tau);
            tau
        };
        assert_eq!(at(&p, -1.0), [0.0, 1.0]);
        assert_eq!(at(&p, 0.25), [1.0, 1.0]);
        assert_eq!(at(&p, 0.75), [3.0, 0.0]);
        assert_eq!(at(&p, 1.0), [4.0, -1.0]);
        assert_eq!(at(&p, 1.0f64.next_up()), [0.0, 0.0]);
        let h = SampledProfile::new(0.5, 2, p.values.clone(), AfterEnd::Hold).unwrap();
        assert_eq!(at(&h, 7.0), [4.0, -1.0]);
        assert_eq!(h.sample(1), Some(&[2.0, 1.0][..]));
        assert_eq!(h.sample(3), None);
        assert!(SampledProfile::new(0.0, 1, vec![1.0], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 0, vec![], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 2, vec![1.0; 3], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 1, vec![], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 1, vec![f64::NAN], AfterEnd::Zero).is_err());
        assert!(
            SampledProfile::from_samples(0.1, &[vec![1.0], vec![1.0, 2.0]], AfterEnd::Zero)
                .is_err()
        );
        let one = SampledProfile::new(0.1, 1, vec![3.0], AfterEnd::Zero).unwrap();
        assert_eq!(one.breakpoints(), &[] as &[f64]);
        let mut tau = [0.0];
        one.torques(0.0, &mut tau);
        assert_eq!(tau, [3.0]);
        one.torques(0.05, &mut tau);
        assert_eq!(tau, [0.0]);
        // Integrating the profile itself: exact trapezoid of the samples, then zero.
        let q = SampledProfile::new(
            0.1,
            1,
            (0..11).map(|i| (i * i) as f64).collect(),
            AfterEnd::Zero,
        )
        .unwrap();
        let (out, stats) = run_ode(
            |t, _, dy| {
                q.torques(t, dy);
                Ok(())
            },
            &[0.0],
            &[2.0],
            q.breakpoints(),
            &Default::default(),
        )
        .unwrap();
        let trapezoid: f64 = (0..10)
            .map(|i| 0.05 * ((i * i + (i + 1) * (i + 1)) as f64))
            .sum();
        assert!(
            (out[0].1[0] - trapezoid).abs() < 1e-12,
            "{} vs {trapezoid}",
            out[0].1[0]
        );
        assert_eq!(stats.rejected, 0);
    }

    #[test]
    fn with_breakpoints_merges() {
        let f = |t: f64, tau: &mut [f64]| tau[0] = if t < 0.3 { 1.0 } else { 0.0 };
        let w = WithBreakpoints::new(f, &[0.3, f64::NAN, 0.1, 0.3]);
        assert_eq!(w.breakpoints(), &[0.1, 0.3]);
        let p = SampledProfile::new(0.2, 1, vec![0.0, 1.0, 2.0], AfterEnd::Zero).unwrap();
        let wp = WithBreakpoints::new(p, &[0.3]);
        assert_eq!(wp.breakpoints(), &[0.2, 0.3, 0.4]);
        assert_eq!(wp.motors(), Some(1));
        let mut tau = [0.0];
        wp.torques(0.1, &mut tau);
        assert!((tau[0] - 0.5).abs() < 1e-15);
        w.input()(0.0, &mut tau);
        assert_eq!(tau[0], 1.0);
    }
}
