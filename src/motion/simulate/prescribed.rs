//! [`simulate_prescribed`]: ideal position control. The motor joints follow a given motion
//! exactly; the passive joints respond through the full nonlinear model.

use std::cell::RefCell;

use super::dynamics::{Contact, Dynamics};
use super::error::{SimError, check_len};
use super::friction::{Contacts, DryEvents};
use super::input::MotorReference;
use super::integrator::integrate_with_events;
use super::run::{
    Sample, SimOptions, Trajectory, initial_state, ledger_rates, mass_matrix_at, output_times,
};
use crate::FlatRobot;

/// The full joint state of a prescribed motion at one time, and the model that completes it.
struct Prescribed<'a, R: FlatRobot + ?Sized, M: MotorReference + ?Sized> {
    model: Dynamics<'a, R>,
    motion: &'a M,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
}

impl<'a, R: FlatRobot + ?Sized, M: MotorReference + ?Sized> Prescribed<'a, R, M> {
    fn new(robot: &'a R, motion: &'a M) -> Result<Self, SimError> {
        let model = Dynamics::new(robot)?;
        let (n, m) = (model.n, model.motors);
        Ok(Self {
            model,
            motion,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            tau: vec![0.0; m],
        })
    }

    /// Fills `q`, `qd`, `qdd` and `tau` at time `t` from the motion and the passive state
    /// `y = [q_p, qd_p, ..]`, with the dry friction of `contacts` (one per [`Dynamics::dry`]
    /// joint; none without dry friction) and the torques that hold the stuck joints into `hold`.
    fn evaluate_dry(
        &mut self,
        t: f64,
        y: &[f64],
        contacts: &[Contact],
        hold: &mut [f64],
    ) -> Result<(), SimError> {
        let (n, m) = (self.model.n, self.model.motors);
        let p = n - m;
        self.q[..m].fill(0.0);
        self.qd[..m].fill(0.0);
        self.qdd.fill(0.0);
        self.motion
            .motor_state(t, &mut self.q[..m], &mut self.qd[..m], &mut self.qdd[..m]);
        self.q[m..].copy_from_slice(&y[..p]);
        self.qd[m..].copy_from_slice(&y[p..2 * p]);
        if self.model.dry.is_empty() {
            self.model
                .accel_prescribed(&self.q, &self.qd, &mut self.qdd, &mut self.tau)
                .map_err(mass_matrix_at(t))?;
        } else {
            self.model
                .accel_prescribed_dry(
                    (&self.q, &self.qd),
                    contacts,
                    (&mut self.qdd, &mut self.tau),
                    hold,
                )
                .map_err(mass_matrix_at(t))?;
        }
        let all = [&self.q, &self.qd, &self.qdd, &self.tau];
        if all.iter().all(|v| v.iter().all(|x| x.is_finite())) {
            Ok(())
        } else {
            Err(SimError::NonFinite { t })
        }
    }

    /// The derivative of the integrated state `y = [q_p, qd_p, ledger]` at `t` into `dy`, with
    /// the dry friction of `contacts` (the torques that hold the stuck joints into `hold`).
    #[inline]
    fn derivative(
        &mut self,
        (t, y): (f64, &[f64]),
        contacts: &[Contact],
        hold: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), SimError> {
        let m = self.model.motors;
        let p = self.model.n - m;
        self.evaluate_dry(t, y, contacts, hold)?;
        dy[..p].copy_from_slice(&self.qd[m..]);
        dy[p..2 * p].copy_from_slice(&self.qdd[m..]);
        let rates = ledger_rates(&self.tau, &self.qd, &self.model.c, &self.model.g);
        dy[2 * p..2 * p + 3].copy_from_slice(&rates);
        if !self.model.dry.is_empty() {
            dy[2 * p + 3] = self.model.friction_power(&self.qd, contacts);
        }
        if dy.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SimError::NonFinite { t })
        }
    }

    /// The sample at `t` of the integrated state `y`, with the dry friction of `contacts`.
    fn sample(&mut self, t: f64, y: &[f64], contacts: &[Contact]) -> Result<Sample, SimError> {
        let p = self.model.n - self.model.motors;
        let dry = !self.model.dry.is_empty();
        let mut hold = vec![0.0; self.model.dry.len()];
        self.evaluate_dry(t, y, contacts, &mut hold)?;
        Ok(Sample {
            t,
            q: self.q.clone(),
            qd: self.qd.clone(),
            tau: self.tau.clone(),
            motor_work: y[2 * p],
            damper_dissipation: y[2 * p + 1],
            gravity_work: y[2 * p + 2],
            friction_dissipation: if dry { y[2 * p + 3] } else { 0.0 },
        })
    }
}

/// Simulates ideal position control of `robot`: the motor joints `1..=n-p` follow `motion`
/// (`q`, `qd`, `qdd` of time) exactly, and the passive joints start from `(passive_q0,
/// passive_qd0)` (length `p` each) at `t = 0` and move as the full nonlinear model makes them,
/// to `t_end`, with samples every `options.output_dt` (and at `t_end`).
///
/// With `M` partitioned into motor (`m`) and passive (`p`) blocks, the passive accelerations
/// solve `M_pp qdd_p = -b_p - g_p - K q_p - C qd_p - M_pm qdd_m` (see
/// [`hybrid_dynamics`](super::hybrid_dynamics)); only the passive state and the energy ledger are
/// integrated. Each [`Sample`] holds the full state (the motor part from `motion`) and, in `tau`,
/// the motor torques that realise the motion, `tau_m = M_mm qdd_m + M_mp qdd_p + b_m + g_m`, so
/// the trajectory is read exactly like one from [`simulate`](super::simulate) and its energy
/// ledger balances the same way. The breakpoints of `motion` are honoured as for a torque input.
pub fn simulate_prescribed<R: FlatRobot + ?Sized, M: MotorReference + ?Sized>(
    robot: &R,
    motion: &M,
    passive_q0: &[f64],
    passive_qd0: &[f64],
    t_end: f64,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    // Two workspaces: the integrator holds the right-hand side and the observer at once.
    let mut rhs_work = Prescribed::new(robot, motion)?;
    let mut out_work = Prescribed::new(robot, motion)?;
    let (n, m) = (rhs_work.model.n, rhs_work.model.motors);
    let p = n - m;
    check_len("passive_q0", p, passive_q0.len())?;
    check_len("passive_qd0", p, passive_qd0.len())?;
    if let Some(k) = motion.motors() {
        check_len("reference motors", m, k)?;
    }
    let times = output_times(t_end, options.output_dt)?;
    let mut y0 = initial_state(&[passive_q0, passive_qd0])?;
    let joints = rhs_work.model.dry.clone();
    if !joints.is_empty() {
        y0.push(0.0);
    }
    let contacts = RefCell::new(Contacts::initial(&joints, |j| passive_qd0[j - m]));
    let mut hold_all = vec![0.0; joints.len()];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), SimError> {
        rhs_work.derivative((t, y), &contacts.borrow().0, &mut hold_all, dy)
    };
    let mut samples = Vec::with_capacity(times.len());
    // The observer cannot fail; the first error at a sample is returned afterwards.
    let mut sample_error = None;
    let observer = |t: f64, y: &[f64]| {
        if sample_error.is_some() {
            return;
        }
        match out_work.sample(t, y, &contacts.borrow().0) {
            Ok(sample) => samples.push(sample),
            Err(e) => sample_error = Some(e),
        }
    };
    let hold_work = RefCell::new(Prescribed::new(robot, motion)?);
    let hold = |t: f64, y: &[f64], contacts: &[Contact], out: &mut [f64]| {
        hold_work.borrow_mut().evaluate_dry(t, y, contacts, out)
    };
    let velocity = joints.iter().map(|d| p + d.joint - m).collect();
    let mut events = DryEvents::new(&contacts, &joints, velocity, hold);
    let stats = integrate_with_events(
        rhs,
        (0.0, &y0),
        (&times, motion.breakpoints()),
        &options.integrator,
        observer,
        &mut events,
    )?;
    match sample_error {
        Some(e) => Err(e),
        None => Ok(Trajectory { samples, stats }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::newton_euler;
    use crate::motion::simulate::test_util::{Cubic, linear_arm, rk4, three_link_vertical};
    use crate::motion::simulate::{MotorReference, forward_dynamics};

    #[test]
    fn balanced_arm_passive_row_decouples() {
        // Link 2 balanced on joint 2, horizontal plane: the passive row is
        // J2 (thdd_1 + qdd_2) = -k q_2 - c qd_2, a scalar ODE driven by the prescribed thdd_1.
        let c = 4e-3;
        let (r, _, j2, k) = linear_arm(c);
        let tf = 0.6;
        let motion = Cubic::new(&[0.0], &[1.2], tf);
        let t_end = 2.0;
        let traj = simulate_prescribed(&r, &motion, &[0.0], &[0.0], t_end, &SimOptions::default())
            .unwrap();
        assert_eq!(traj.samples.len(), 2001);
        // Independent truth: RK4 on the scalar ODE, restarted at the jump of thdd_1 at t_f.
        let h = 1e-4;
        let passive = |thdd1: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = (-k * y[0] - c * y[1]) / j2 - thdd1;
        };
        let first = rk4(
            |t, y, dy| passive(motion.joint(0, t)[2], y, dy),
            0.0,
            &[0.0; 2],
            h,
            6000,
        );
        let second = rk4(|_, y, dy| passive(0.0, y, dy), tf, &first[6000], h, 14000);
        let mut worst = 0.0_f64;
        for (i, s) in traj.samples.iter().enumerate() {
            let truth = if i <= 600 {
                &first[10 * i]
            } else {
                &second[10 * (i - 600)]
            };
            worst = worst
                .max((s.q[1] - truth[0]).abs())
                .max((s.qd[1] - truth[1]).abs() / 20.0);
            // The motor joint is on its motion exactly.
            let [q1, qd1, qdd1] = motion.joint(0, s.t);
            assert_eq!((s.q[0], s.qd[0]), (q1, qd1));
            // The recorded motor torque is the Newton-Euler torque at the simulated state, and
            // the passive row holds there too.
            let qdd2 = (-k * s.q[1] - c * s.qd[1]) / j2 - qdd1;
            let id = newton_euler::inverse_dynamics_checked(&r.spec(), &s.q, &s.qd, &[qdd1, qdd2])
                .unwrap();
            assert!(
                (id[0] - s.tau[0]).abs() < 1e-12 * (1.0 + id[0].abs()),
                "t {}",
                s.t
            );
            assert!((id[1] + k * s.q[1] + c * s.qd[1]).abs() < 1e-12);
        }
        assert!(worst < 2e-10, "passive joint vs the scalar ODE: {worst:e}");
        // The passive joint was excited (about 5 cm at the tip of a 0.2 m link), and rings on.
        let amp = traj
            .samples
            .iter()
            .map(|s| s.q[1].abs())
            .fold(0.0, f64::max);
        assert!(amp > 0.01, "{amp}");
        assert!(traj.energy_balance(&r).relative() < 1e-9);
    }

    #[test]
    fn recorded_torques_drive_the_full_model_along_the_motion() {
        // Nonlinear, vertical, coupled: the torques that realise the motion, applied to the
        // full model (Cholesky of all of M, not the passive block), give the prescribed
        // accelerations back; Newton-Euler agrees; the energy ledger closes.
        let r = three_link_vertical();
        let motion = Cubic::new(&[-1.2, 0.4], &[0.3, -0.2], 0.8);
        let traj =
            simulate_prescribed(&r, &motion, &[0.1], &[0.0], 2.0, &SimOptions::default()).unwrap();
        let spec = r.spec();
        let mut checked = 0;
        for s in traj.samples.iter().step_by(37) {
            let mut qdd = [0.0; 3];
            forward_dynamics(&r, &s.q, &s.qd, &s.tau, &mut qdd).unwrap();
            let (mut q_m, mut qd_m, mut qdd_m) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            motion.motor_state(s.t, &mut q_m, &mut qd_m, &mut qdd_m);
            for j in 0..2 {
                assert!(
                    (qdd[j] - qdd_m[j]).abs() < 1e-9 * (1.0 + qdd_m[j].abs()),
                    "t {}",
                    s.t
                );
            }
            let id = newton_euler::inverse_dynamics_checked(&spec, &s.q, &s.qd, &qdd).unwrap();
            let want = [s.tau[0], s.tau[1], -3.0 * s.q[2] - 0.02 * s.qd[2]];
            for (a, b) in id.iter().zip(want) {
                assert!(
                    (a - b).abs() < 1e-9 * (1.0 + b.abs()),
                    "t {}: {a} vs {b}",
                    s.t
                );
            }
            checked += 1;
        }
        assert!(checked > 50);
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
        assert!(bal.gravity_mismatch < 1e-9 * bal.scale, "{bal:?}");
        // The sample at the breakpoint t_f is there, on the end of the motion.
        let at_tf = traj.samples.iter().find(|s| s.t == 0.8).unwrap();
        assert!((at_tf.q[0] - 0.3).abs() < 1e-15 && at_tf.qd[0].abs() < 1e-15);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let r = three_link_vertical();
        let o = SimOptions::default();
        let motion = Cubic::new(&[0.0, 0.0], &[1.0, 1.0], 0.5);
        assert!(matches!(
            simulate_prescribed(&r, &motion, &[0.0; 2], &[0.0], 1.0, &o),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "passive_q0",
                ..
            }))
        ));
        assert!(matches!(
            simulate_prescribed(&r, &motion, &[0.0], &[f64::NAN], 1.0, &o),
            Err(SimError::InvalidArgument { .. })
        ));
        let three = Cubic::new(&[0.0; 3], &[1.0; 3], 0.5);
        assert!(matches!(
            simulate_prescribed(&r, &three, &[0.0], &[0.0], 1.0, &o),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "reference motors",
                expected: 2,
                found: 3,
            }))
        ));
        let nan = |t: f64, q: &mut [f64], _: &mut [f64], qdd: &mut [f64]| {
            q[0] = t;
            qdd[1] = if t > 0.3 { f64::NAN } else { 0.0 };
        };
        assert!(matches!(
            simulate_prescribed(&r, &nan, &[0.0], &[0.0], 1.0, &o),
            Err(SimError::NonFinite { .. })
        ));
        assert!(simulate_prescribed(&r, &motion, &[0.0], &[0.0], -1.0, &o).is_err());
    }
}
