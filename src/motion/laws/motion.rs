//! A planned motion under a torque law: motor torques and joint states at any time, sampled
//! profiles, and the simulator's input.

use std::fmt;

use flatarm_core::Law;
use flatarm_core::tail::TailLaw;

use super::LawError;
use super::coulomb::{CoulombOptions, CoulombState, CoulombTail};
use super::tail::{TailState, tail_law};
use crate::motion::plan::Plan;
use crate::{FlatRobot, PassiveJoint, Spec};

/// Most samples [`Motion::sample`] produces.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The state of every joint at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// `q_1 ..= q_n`, rad.
    pub q: Vec<f64>,
    /// `qd_1 ..= qd_n`, rad/s.
    pub qd: Vec<f64>,
    /// `qdd_1 ..= qdd_n`, rad/s^2.
    pub qdd: Vec<f64>,
}

/// Motor torques sampled at a uniform step from `t = 0` to the end of the motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The sample step, s.
    pub dt: f64,
    /// Sample times `0, dt, 2 dt, ...` up to the first one at or after [`Motion::end_time`].
    pub t: Vec<f64>,
    /// `tau[i]` is the vector of the `n - p` motor torques at `t[i]`, N m.
    pub tau: Vec<Vec<f64>>,
}

/// A planned motion of a robot under a torque law: motor torques and joint states at any time.
///
/// The plan's polynomial for `y1` is the law's planned flat output `z` ([`Law::plans_y1`]: `y1`
/// itself for the paper's laws, the damped flat output scaled to `y1`'s rest values for the
/// others). The torques come from the robot's generated code when it emits the law, else from
/// the numeric derivation of the same law ([`Motion::numeric`] forces the latter).
pub struct Motion<'r, R: FlatRobot + ?Sized> {
    robot: &'r R,
    plan: Plan,
    law: Law,
    tail: TailLaw<f64>,
    coulomb: Option<CoulombTail>,
    equivalent_damping: Option<EquivalentDamping>,
    generated: bool,
    breakpoints: Vec<f64>,
}

/// The equivalent viscous damper of [`Law::EquivalentViscous`]: `c_eq = c + 4 F / (pi w A)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquivalentDamping {
    /// The joint's own viscous damping `c`, N m s/rad.
    pub damping: f64,
    /// The Coulomb friction `F`, N m.
    pub coulomb: f64,
    /// `w`, the tail's natural frequency in torque mode (paper eq. 19), rad/s.
    pub frequency: f64,
    /// `A`, the exact law's planned peak deflection for this motion, rad.
    pub amplitude: f64,
    /// `c_eq`, N m s/rad.
    pub equivalent: f64,
}

impl<R: FlatRobot + ?Sized> Clone for Motion<'_, R> {
    fn clone(&self) -> Self {
        Motion {
            robot: self.robot,
            plan: self.plan.clone(),
            law: self.law,
            tail: self.tail.clone(),
            coulomb: self.coulomb.clone(),
            equivalent_damping: self.equivalent_damping,
            generated: self.generated,
            breakpoints: self.breakpoints.clone(),
        }
    }
}

impl<R: FlatRobot + ?Sized> fmt::Debug for Motion<'_, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Motion")
            .field("robot", &self.robot.spec().name)
            .field("plan", &self.plan)
            .field("law", &self.law)
            .field("generated", &self.generated)
            .finish_non_exhaustive()
    }
}

impl<'r, R: FlatRobot + ?Sized> Motion<'r, R> {
    /// The motion of `robot` along `plan` under `law`, through the robot's generated code if it
    /// emits the law.
    ///
    /// # Errors
    /// [`LawError::PlanMismatch`] if the plan is for another number of joints or passive joints,
    /// [`LawError::DegreeTooLow`] if the plan's degree is below [`Law::min_degree`], and the
    /// errors of [`super::tail_law`] (the robot's parameters, unbalanced tail, law choice).
    pub fn new(robot: &'r R, plan: Plan, law: Law) -> Result<Self, LawError> {
        let law = law.normalized();
        let generated = robot.emitted_laws().contains(&law);
        match law {
            Law::Coulomb => Self::coulomb(robot, plan, CoulombOptions::default(), generated),
            Law::EquivalentViscous => Self::equivalent_viscous(robot, plan),
            _ => Self::build(robot, plan, law, generated),
        }
    }

    /// The `coulomb` law along `plan` (a single rest-to-rest motion; its `y1` degree is the
    /// deflection's), planned with `options`, through the robot's generated
    /// `motor_torques_coulomb` when `generated` and the robot emits it.
    ///
    /// # Errors
    /// [`LawError::PlanMismatch`], the errors of [`CoulombTail::plan`], and
    /// [`super::coulomb::CoulombError::ViaPoints`] for a plan with via points.
    pub fn coulomb(
        robot: &'r R,
        plan: Plan,
        options: CoulombOptions,
        generated: bool,
    ) -> Result<Self, LawError> {
        let spec = robot.spec();
        check_plan(&spec, &plan)?;
        if !plan.waypoints().is_empty() {
            return Err(super::coulomb::CoulombError::ViaPoints.into());
        }
        let tf = plan.duration();
        let (th0, th1) = (plan.y1_at(0.0, 0)[0], plan.y1_at(tf, 0)[0]);
        // For a sampled profile the tail comes to rest half a sample before the last sample at or
        // before t_f, so that the interpolation's ramp is centred on that step too.
        let tail_time = match options.sample_step {
            Some(h) if h > 0.0 && h < tf => ((tf / h - 0.5 + 1e-9).floor() + 0.5) * h,
            _ => tf,
        };
        let tail = CoulombTail::plan(
            &spec,
            (th0, th1 - th0, tail_time),
            plan.y1().degree(),
            options,
        )?;
        let mut breakpoints = tail.steps();
        breakpoints.push(tf);
        breakpoints.retain(|&t| t > 0.0);
        breakpoints.dedup();
        Ok(Motion {
            robot,
            plan,
            law: Law::Coulomb,
            tail: tail_law(&spec, Law::Exact)?,
            coulomb: Some(tail),
            equivalent_damping: None,
            generated: generated && robot.emitted_laws().contains(&Law::Coulomb),
            breakpoints,
        })
    }

    /// The paper's equivalent viscous damper along `plan`: the exact law for
    /// `c_eq = c + 4 F / (pi w A)` at every passive joint with Coulomb friction, with `w` the
    /// tail's lowest natural frequency in torque mode and `A` the joint's peak deflection that
    /// the exact law plans for this motion (the others keep their `c`). Evaluated by the run-time
    /// derivation.
    ///
    /// # Errors
    /// As [`Motion::new`] for the exact law.
    pub fn equivalent_viscous(robot: &'r R, plan: Plan) -> Result<Self, LawError> {
        let spec = robot.spec();
        let exact = Self::build(robot, plan.clone(), Law::Exact, false)?;
        let p = spec.passive_count();
        let m0 = spec.motors() - 1;
        let tf = plan.duration();
        // Each passive joint's planned peak deflection under the exact law.
        let mut amplitudes = vec![0.0f64; p];
        for i in 0..=2000 {
            let js = exact.joint_state(tf * i as f64 / 2000.0);
            for (a, q) in amplitudes.iter_mut().zip(&js.q[m0 + 1..]) {
                *a = a.max(q.abs());
            }
        }
        let frequency = super::modes(&spec, flatarm_core::Mode::Torque)?
            .first()
            .map_or(0.0, |m| m.natural);
        let mut passive: Vec<PassiveJoint> = spec.passive.to_vec();
        let mut reported = None;
        for (pj, &amplitude) in passive.iter_mut().zip(&amplitudes) {
            if pj.coulomb > 0.0 && amplitude > 0.0 && frequency > 0.0 {
                let equivalent =
                    pj.damping + 4.0 * pj.coulomb / (std::f64::consts::PI * frequency * amplitude);
                reported = Some(EquivalentDamping {
                    damping: pj.damping,
                    coulomb: pj.coulomb,
                    frequency,
                    amplitude,
                    equivalent,
                });
                pj.damping = equivalent;
            }
        }
        let eq_spec = Spec {
            passive: &passive,
            ..spec
        };
        let mut motion = Self::build(robot, plan, Law::Exact, false)?;
        motion.tail = tail_law(&eq_spec, Law::Exact)?;
        motion.law = Law::EquivalentViscous;
        motion.equivalent_damping = reported;
        Ok(motion)
    }

    /// The `coulomb` law's planned tail (`None` for the other laws).
    pub fn coulomb_tail(&self) -> Option<&CoulombTail> {
        self.coulomb.as_ref()
    }

    /// The equivalent damper of [`Law::EquivalentViscous`] at the last passive joint with
    /// Coulomb friction (`None` for the other laws, or without friction).
    pub fn equivalent_damping(&self) -> Option<EquivalentDamping> {
        self.equivalent_damping
    }

    /// As [`Motion::new`], but always through the numeric derivation, even for a law the robot
    /// emits: the run-time path that tests compare the generated code with.
    ///
    /// # Errors
    /// As [`Motion::new`].
    pub fn numeric(robot: &'r R, plan: Plan, law: Law) -> Result<Self, LawError> {
        match law.normalized() {
            Law::Coulomb => Self::coulomb(robot, plan, CoulombOptions::default(), false),
            Law::EquivalentViscous => Self::equivalent_viscous(robot, plan),
            law => Self::build(robot, plan, law, false),
        }
    }

    fn build(robot: &'r R, plan: Plan, law: Law, generated: bool) -> Result<Self, LawError> {
        let spec = robot.spec();
        check_plan(&spec, &plan)?;
        let tail = tail_law(&spec, law)?;
        let minimum = law.min_degree(spec.passive_count());
        let degree = plan.y1().degree();
        if degree < minimum {
            return Err(LawError::DegreeTooLow {
                law,
                degree,
                minimum,
            });
        }
        // The via points, then t_f: where the torque's higher derivatives may jump.
        let mut breakpoints = plan.y1().interior_knots().to_vec();
        breakpoints.push(plan.duration());
        Ok(Motion {
            robot,
            plan,
            law,
            tail,
            coulomb: None,
            equivalent_damping: None,
            generated,
            breakpoints,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &'r R {
        self.robot
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The torque law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The law's tail polynomials (numeric): for [`Law::EquivalentViscous`] the exact law's with
    /// `c_eq`, for [`Law::Coulomb`] the exact law's (its viscous part; the law itself is
    /// [`Motion::coulomb_tail`]).
    pub fn tail_law(&self) -> &TailLaw<f64> {
        &self.tail
    }

    /// Whether the torques and joint states come from the robot's generated code.
    pub fn uses_generated_code(&self) -> bool {
        self.generated
    }

    /// When the motor torques end: `t_f`, for every law (each is a polynomial in the planned
    /// flat output's derivatives, which all vanish at rest).
    pub fn end_time(&self) -> f64 {
        self.plan.duration()
    }

    /// The planned flat output's derivatives `0 ..= law.derivatives(p)` at `t`.
    fn z(&self, t: f64) -> Vec<f64> {
        self.plan.y1_at(t, self.tail.derivatives)
    }

    /// The tail at time `t` (from the numeric derivation).
    pub fn tail_state(&self, t: f64) -> TailState {
        TailState::of(&self.tail, &self.z(t))
    }

    /// The motor torques `tau_1 ..= tau_{n-p}` at time `t` into `tau`: the law's tail torque,
    /// then the proximal recursion.
    ///
    /// # Errors
    /// [`LawError::WrongLength`] if `tau.len() != n - p`, [`LawError::BadTime`] if `t` is not
    /// finite, [`LawError::NonFinite`] if a torque is not.
    pub fn motor_torques(&self, t: f64, tau: &mut [f64]) -> Result<(), LawError> {
        let motors = self.plan.motors();
        if tau.len() != motors {
            return Err(LawError::WrongLength(flatarm_core::WrongLength {
                what: "motor torque slice",
                expected: motors,
                found: tau.len(),
            }));
        }
        if !t.is_finite() {
            return Err(LawError::BadTime { t });
        }
        if let Some(c) = &self.coulomb {
            let proximal = self.plan.proximal_at(t);
            let st = c.state(t);
            tau.fill(0.0);
            if !(self.generated
                && self
                    .robot
                    .law_motor_torques(Law::Coulomb, &coulomb_inputs(&st), &proximal, tau))
            {
                self.robot
                    .motor_torques(&proximal, st.torque, st.th_prev[0], tau);
            }
            return if tau.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(LawError::NonFinite { t })
            };
        }
        let z = self.z(t);
        let proximal = self.plan.proximal_at(t);
        tau.fill(0.0);
        if !(self.generated
            && self
                .robot
                .law_motor_torques(self.tail.law, &z, &proximal, tau))
        {
            let tail = TailState::of(&self.tail, &z);
            let angle = tail.theta.first().map_or(0.0, |th| th[0]);
            self.robot.motor_torques(&proximal, tail.torque, angle, tau);
        }
        if tau.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(LawError::NonFinite { t })
        }
    }

    /// The motor torques at time `t` as a new vector (NaN where they cannot be computed).
    pub fn torques(&self, t: f64) -> Vec<f64> {
        let mut tau = vec![0.0; self.plan.motors()];
        if self.motor_torques(t, &mut tau).is_err() {
            tau.fill(f64::NAN);
        }
        tau
    }

    /// `q`, `qd`, `qdd` of every joint at time `t`: the proximal joints from the plan, the last
    /// motor joint and the passive joints from the law's tail relations (for a truncated law the
    /// truncated ones, which the passive joints follow only approximately when damped).
    pub fn joint_state(&self, t: f64) -> JointState {
        let n = self.plan.dof();
        let proximal = self.plan.proximal_at(t);
        let mut rows = vec![[0.0; 3]; n];
        if let Some(c) = &self.coulomb {
            let st = c.state(t);
            let m0 = proximal.len();
            let mut before = [0.0; 3];
            for (row, pr) in rows.iter_mut().zip(&proximal) {
                *row = *pr;
                for (b, v) in before.iter_mut().zip(pr) {
                    *b += v;
                }
            }
            rows[m0] = std::array::from_fn(|d| st.th_prev[d] - before[d]);
            rows[m0 + 1] = st.q;
            return JointState {
                q: rows.iter().map(|r| r[0]).collect(),
                qd: rows.iter().map(|r| r[1]).collect(),
                qdd: rows.iter().map(|r| r[2]).collect(),
            };
        }
        let z = self.z(t);
        if !(self.generated
            && self
                .robot
                .law_joints(self.tail.law, &z, &proximal, &mut rows))
        {
            let tail = TailState::of(&self.tail, &z);
            let m0 = proximal.len();
            let mut before = [0.0; 3];
            for (row, pr) in rows.iter_mut().zip(&proximal) {
                *row = *pr;
                for (b, v) in before.iter_mut().zip(pr) {
                    *b += v;
                }
            }
            if let Some(th) = tail.theta.first() {
                rows[m0] = [th[0] - before[0], th[1] - before[1], th[2] - before[2]];
            }
            for (i, q) in tail.passive.iter().enumerate() {
                rows[m0 + 1 + i] = *q;
            }
        }
        JointState {
            q: rows.iter().map(|r| r[0]).collect(),
            qd: rows.iter().map(|r| r[1]).collect(),
            qdd: rows.iter().map(|r| r[2]).collect(),
        }
    }

    /// The motor torques sampled at `rate_hz` from `t = 0` to the first sample at or after
    /// [`Motion::end_time`].
    ///
    /// # Errors
    /// [`LawError::BadRate`] if the rate is not positive and finite,
    /// [`LawError::TooManySamples`] above [`MAX_SAMPLES`], [`LawError::NonFinite`] for torques
    /// that are not finite.
    pub fn sample(&self, rate_hz: f64) -> Result<Profile, LawError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(LawError::BadRate { rate: rate_hz });
        }
        let dt = 1.0 / rate_hz;
        let steps = (self.end_time() * rate_hz - 1e-9).ceil().max(0.0);
        if steps.is_nan() || steps >= MAX_SAMPLES as f64 {
            return Err(LawError::TooManySamples {
                samples: steps + 1.0,
            });
        }
        let count = steps as usize + 1;
        // i / rate rather than i * dt: the times then print as they read (0.0006, not
        // 0.0006000000000000001).
        let t: Vec<f64> = (0..count).map(|i| i as f64 / rate_hz).collect();
        let mut tau = Vec::with_capacity(count);
        for &ti in &t {
            let mut row = vec![0.0; self.plan.motors()];
            self.motor_torques(ti, &mut row)?;
            tau.push(row);
        }
        Ok(Profile { dt, t, tau })
    }
}

/// The inputs of a generated `motor_torques_coulomb` (through
/// [`FlatRobot::law_motor_torques`] with [`Law::Coulomb`]): `[q_n, qd_n, qdd_n, slip, th_(n-1)]`,
/// the planned deflection, the direction the joint slips in (`+1`, `-1`, 0 at rest) and the last
/// motor link's absolute angle.
pub fn coulomb_inputs(st: &CoulombState) -> [f64; 5] {
    [st.q[0], st.q[1], st.q[2], st.slip, st.th_prev[0]]
}

/// The plan must be for the robot's numbers of joints and passive joints.
fn check_plan(spec: &Spec, plan: &Plan) -> Result<(), LawError> {
    if plan.dof() != spec.dof() || plan.passive_count() != spec.passive_count() {
        return Err(LawError::PlanMismatch {
            plan_joints: plan.dof(),
            plan_passive: plan.passive_count(),
            robot_joints: spec.dof(),
            robot_passive: spec.passive_count(),
        });
    }
    Ok(())
}

/// A motion drives the simulator directly; the via points and `t_f` are breakpoints (the
/// torque's higher derivatives may jump there). On a slice of the wrong length the torques are NaN.
impl<R: FlatRobot + ?Sized> crate::motion::simulate::TorqueInput for Motion<'_, R> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        if self.motor_torques(t, tau).is_err() {
            tau.fill(f64::NAN);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.plan.motors())
    }
}

/// A motion is also a servo reference: its motor joints `1..=n-p` at their planned angles,
/// velocities and accelerations ([`Motion::joint_state`]), in either actuation mode. Ideal
/// position control along it ([`crate::motion::simulate::simulate_prescribed`]) is the position-mode
/// counterpart of applying its torques. `t_f` is a breakpoint (the accelerations' higher
/// derivatives jump there); after `t_f` the joints rest at the end of the plan.
impl<R: FlatRobot + ?Sized> crate::motion::simulate::MotorReference for Motion<'_, R> {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let js = self.joint_state(t);
        let m = self.plan.motors();
        crate::math::copy_into(q, &js.q[..m]);
        crate::math::copy_into(qd, &js.qd[..m]);
        crate::math::copy_into(qdd, &js.qdd[..m]);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.plan.motors())
    }
}
