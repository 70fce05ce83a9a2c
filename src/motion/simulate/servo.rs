//! [`Servo`]: a PD position loop around a feedforward torque, as a [`TorqueInput`].

use core::fmt;

use super::error::{SimError, check_len};
use super::input::{MotorReference, TorqueInput, ZeroTorque, merge_breakpoints};

/// Motor torques `tau = tau_ff(t) + KP (q_ref(t) - q) + KD (qd_ref(t) - qd)` on the motor joints
/// `1..=n-p`, with per-joint gains: a servo that follows `reference` on top of the feedforward
/// torques of `feedforward`.
///
/// It borrows its reference and feedforward, like [`simulate`](super::simulate) borrows its
/// input, so any of them (closures, trait objects, a motion that is also used elsewhere) can be
/// plugged in. Its breakpoints are those of the reference and of the feedforward together.
/// Without a state ([`TorqueInput::torques`]) it gives the feedforward torques, the torques when
/// the arm is exactly on its reference.
pub struct Servo<'a, Rf: ?Sized, Ff: ?Sized = ZeroTorque> {
    kp: Vec<f64>,
    kd: Vec<f64>,
    reference: &'a Rf,
    feedforward: &'a Ff,
    breakpoints: Vec<f64>,
}

impl<Rf: ?Sized, Ff: ?Sized> Clone for Servo<'_, Rf, Ff> {
    fn clone(&self) -> Self {
        Self {
            kp: self.kp.clone(),
            kd: self.kd.clone(),
            reference: self.reference,
            feedforward: self.feedforward,
            breakpoints: self.breakpoints.clone(),
        }
    }
}

impl<Rf: ?Sized, Ff: ?Sized> fmt::Debug for Servo<'_, Rf, Ff> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Servo")
            .field("kp", &self.kp)
            .field("kd", &self.kd)
            .field("breakpoints", &self.breakpoints)
            .finish_non_exhaustive()
    }
}

impl<'a, Rf: MotorReference + ?Sized, Ff: TorqueInput + ?Sized> Servo<'a, Rf, Ff> {
    /// A servo with gains `kp`, `kd` (one per motor joint, N m/rad and N m s/rad, finite and
    /// `>= 0`), following `reference`, on top of `feedforward`.
    ///
    /// Errors: a gain that is not finite or negative ([`SimError::ServoGain`], naming the joint),
    /// `kd` not as long as `kp`, or a reference or feedforward that reports a number of motors
    /// other than `kp.len()` ([`SimError::Length`]).
    pub fn new(
        kp: &[f64],
        kd: &[f64],
        reference: &'a Rf,
        feedforward: &'a Ff,
    ) -> Result<Self, SimError> {
        let motors = kp.len();
        check_len("KD (one gain per motor, as KP)", motors, kd.len())?;
        for (gain, values) in [("KP", kp), ("KD", kd)] {
            if let Some((j, &value)) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(SimError::ServoGain {
                    gain,
                    joint: j + 1,
                    value,
                });
            }
        }
        if let Some(m) = reference.motors() {
            check_len("servo reference motors", motors, m)?;
        }
        if let Some(m) = feedforward.motors() {
            check_len("servo feedforward torques", motors, m)?;
        }
        let breakpoints = merge_breakpoints(reference.breakpoints(), feedforward.breakpoints());
        Ok(Self {
            kp: kp.to_vec(),
            kd: kd.to_vec(),
            reference,
            feedforward,
            breakpoints,
        })
    }

    /// Proportional gains, N m/rad.
    pub fn kp(&self) -> &[f64] {
        &self.kp
    }

    /// Derivative gains, N m s/rad.
    pub fn kd(&self) -> &[f64] {
        &self.kd
    }

    /// The reference motion.
    pub fn reference(&self) -> &'a Rf {
        self.reference
    }

    /// The feedforward torques.
    pub fn feedforward(&self) -> &'a Ff {
        self.feedforward
    }

    /// Adds the PD terms to `tau`; `buf` holds `3 * motors` scratch values.
    fn add_feedback(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64], buf: &mut [f64]) {
        let m = self.kp.len();
        let (q_ref, rest) = buf.split_at_mut(m);
        let (qd_ref, qdd_ref) = rest.split_at_mut(m);
        self.reference.motor_state(t, q_ref, qd_ref, qdd_ref);
        // Zips stop at the shortest slice: a wrong length gives fewer terms, never a panic.
        let gains = self.kp.iter().zip(&self.kd);
        let refs = q_ref.iter().zip(qd_ref.iter());
        let state = q.iter().zip(qd);
        for ((x, (kp, kd)), ((qr, qdr), (q, qd))) in tau.iter_mut().zip(gains).zip(refs.zip(state))
        {
            *x += kp * (qr - q) + kd * (qdr - qd);
        }
    }
}

impl<Rf: MotorReference + ?Sized, Ff: TorqueInput + ?Sized> TorqueInput for Servo<'_, Rf, Ff> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self.feedforward.torques(t, tau);
    }

    fn torques_with_state(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        self.feedforward.torques_with_state(t, q, qd, tau);
        // This runs at every stage of every step: no allocation for the usual few motors.
        const STACK: usize = 8;
        let m = self.kp.len();
        if m <= STACK {
            let mut buf = [0.0; 3 * STACK];
            self.add_feedback(t, q, qd, tau, &mut buf[..3 * m]);
        } else {
            self.add_feedback(t, q, qd, tau, &mut vec![0.0; 3 * m]);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.kp.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::simulate::test_util::{Cubic, linear_arm, rk4, three_link_vertical};
    use crate::motion::simulate::{
        AfterEnd, SampledProfile, SimOptions, WithBreakpoints, simulate, simulate_prescribed,
    };

    #[test]
    fn gains_are_validated() {
        let reference = Cubic::new(&[0.0, 0.0], &[1.0, 1.0], 0.5);
        let new = |kp: &[f64], kd: &[f64]| Servo::new(kp, kd, &reference, &ZeroTorque);
        let e = new(&[1.0, f64::NAN], &[0.0, 0.0]).unwrap_err();
        assert!(matches!(
            e,
            SimError::ServoGain {
                gain: "KP",
                joint: 2,
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            "servo gain KP of joint 2 is NaN; it must be finite and >= 0"
        );
        let e = new(&[1.0, 1.0], &[-0.1, 0.0]).unwrap_err();
        assert!(e.to_string().contains("KD of joint 1 is -0.1"), "{e}");
        assert!(matches!(
            new(&[f64::INFINITY, 1.0], &[0.0, 0.0]),
            Err(SimError::ServoGain { joint: 1, .. })
        ));
        assert!(matches!(
            new(&[1.0, 1.0], &[0.0]),
            Err(SimError::Length(flatarm_core::WrongLength {
                expected: 2,
                found: 1,
                ..
            }))
        ));
        // The reference and the feedforward must drive as many motors as there are gains.
        assert!(matches!(
            new(&[1.0], &[0.0]),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "servo reference motors",
                ..
            }))
        ));
        let ff = SampledProfile::new(0.1, 3, vec![0.0; 3], AfterEnd::Zero).unwrap();
        assert!(matches!(
            Servo::new(&[1.0, 1.0], &[0.0, 0.0], &reference, &ff),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "servo feedforward torques",
                ..
            }))
        ));
        let ok = new(&[0.0, 2.0], &[0.0, 0.5]).unwrap();
        assert_eq!((ok.kp(), ok.kd()), (&[0.0, 2.0][..], &[0.0, 0.5][..]));
        assert_eq!(ok.motors(), Some(2));
    }

    #[test]
    fn breakpoints_and_torques_without_state_come_from_the_parts() {
        let reference = Cubic::new(&[0.0], &[1.0], 0.5);
        let ff = WithBreakpoints::new(|t: f64, tau: &mut [f64]| tau[0] = t, &[0.25, 0.5]);
        let servo = Servo::new(&[3.0], &[0.5], &reference, &ff).unwrap();
        assert_eq!(servo.breakpoints(), &[0.25, 0.5]);
        // Without a state: the feedforward alone (the torque on the reference).
        let mut tau = [0.0];
        servo.torques(0.2, &mut tau);
        assert_eq!(tau, [0.2]);
        // With a state: the PD terms on top, computed here from the reference by hand.
        let [qr, qdr, _] = servo.reference().joint(0, 0.2);
        let mut tau = [0.0];
        servo.torques_with_state(0.2, &[0.1, 9.0], &[0.3, 9.0], &mut tau);
        let want = 0.2 + 3.0 * (qr - 0.1) + 0.5 * (qdr - 0.3);
        assert!((tau[0] - want).abs() < 1e-15, "{} vs {want}", tau[0]);
        // Short slices give fewer terms, not a panic.
        servo.torques_with_state(0.2, &[], &[], &mut tau);
    }

    #[test]
    fn servo_on_the_linear_arm_matches_an_independent_integration() {
        // Linear arm (constant M, b = g = 0): M qdd = [tau_1, -k q2 - c qd2] with
        // tau_1 = ff(t) + KP (q_ref - q1) + KD (qd_ref - qd1); truth by RK4 with M inverted by
        // hand.
        let c = 4e-3;
        let (r, j1, j2, k) = linear_arm(c);
        let (kp, kd) = (2.0, 0.1);
        let (a, w) = (0.5, 3.0);
        let reference = move |t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]| {
            q[0] = a * (w * t).sin();
            qd[0] = a * w * (w * t).cos();
            qdd[0] = -a * w * w * (w * t).sin();
        };
        let ff = |t: f64, tau: &mut [f64]| tau[0] = 0.02 * (5.0 * t).cos();
        let servo = Servo::new(&[kp], &[kd], &reference, &ff).unwrap();
        let traj = simulate(
            &r,
            &servo,
            &[0.1, 0.0],
            &[0.0; 2],
            2.0,
            &SimOptions::default(),
        )
        .unwrap();
        let det = j1 * j2;
        let truth = rk4(
            |t, y, dy| {
                let tau = 0.02 * (5.0 * t).cos()
                    + kp * (a * (w * t).sin() - y[0])
                    + kd * (a * w * (w * t).cos() - y[2]);
                let f2 = -k * y[1] - c * y[3];
                dy[0] = y[2];
                dy[1] = y[3];
                dy[2] = (j2 * tau - j2 * f2) / det;
                dy[3] = (-j2 * tau + (j1 + j2) * f2) / det;
            },
            0.0,
            &[0.1, 0.0, 0.0, 0.0],
            1e-4,
            20_000,
        );
        let mut worst = 0.0_f64;
        for (i, s) in traj.samples.iter().enumerate() {
            let y = &truth[10 * i];
            for (got, want) in s.q.iter().chain(&s.qd).zip(y) {
                worst = worst.max((got - want).abs());
            }
            let tau = 0.02 * (5.0 * s.t).cos()
                + kp * (a * (w * s.t).sin() - s.q[0])
                + kd * (a * w * (w * s.t).cos() - s.qd[0]);
            assert!(
                (s.tau[0] - tau).abs() < 1e-14,
                "recorded torque at t {}",
                s.t
            );
        }
        assert!(worst < 1e-9, "servo vs RK4: {worst:e}");
        // The loop does track: after the start-up transient link 1 is near its reference.
        let late = traj.samples.iter().filter(|s| s.t > 1.5);
        let err = late
            .map(|s| (s.q[0] - a * (w * s.t).sin()).abs())
            .fold(0.0, f64::max);
        assert!(err < 0.2 * a, "tracking error {err}");
        assert!(traj.energy_balance(&r).relative() < 1e-9);
    }

    #[test]
    fn servo_energy_ledger_closes_on_a_vertical_arm() {
        let r = three_link_vertical();
        let reference = Cubic::new(&[-1.2, 0.4], &[0.3, -0.2], 0.8);
        // Gravity feedforward at the final pose only: the loop does the rest.
        let ff = |_: f64, tau: &mut [f64]| {
            tau[0] = 2.0;
            tau[1] = 0.3;
        };
        let servo = Servo::new(&[200.0, 80.0], &[20.0, 6.0], &reference, &ff).unwrap();
        let traj = simulate(
            &r,
            &servo,
            &[-1.2, 0.4, 0.0],
            &[0.0; 3],
            2.0,
            &SimOptions::default(),
        )
        .unwrap();
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
        assert!(bal.gravity_mismatch < 1e-9 * bal.scale);
        let last = traj.samples.last().unwrap();
        assert!(last.motor_work.abs() > 0.1);
        assert!((last.q[0] - 0.3).abs() < 0.05 && (last.q[1] + 0.2).abs() < 0.05);
    }

    #[test]
    fn stiff_servo_approaches_prescribed_motion() {
        // Ideal position control is the limit of an infinitely stiff servo: the passive joint
        // under a PD loop with gains KP converges to the prescribed-motion one like 1 / KP.
        let (r, j1, j2, _) = linear_arm(4e-3);
        let reference = Cubic::new(&[0.0], &[1.2], 0.6);
        let o = SimOptions::default();
        let ideal = simulate_prescribed(&r, &reference, &[0.0], &[0.0], 1.5, &o).unwrap();
        let gap = |kp: f64| {
            // Critically damped on the joint-1 inertia.
            let kd = 2.0 * (kp * (j1 + j2)).sqrt();
            let servo = Servo::new(&[kp], &[kd], &reference, &ZeroTorque).unwrap();
            let traj = simulate(&r, &servo, &[0.0; 2], &[0.0; 2], 1.5, &o).unwrap();
            traj.samples
                .iter()
                .zip(&ideal.samples)
                .map(|(a, b)| (a.q[1] - b.q[1]).abs())
                .fold(0.0, f64::max)
        };
        let (soft, stiff) = (gap(1e2), gap(1e4));
        assert!(stiff * 30.0 < soft, "KP 1e2: {soft:e}, KP 1e4: {stiff:e}");
        assert!(stiff < 1e-3);
    }
}
