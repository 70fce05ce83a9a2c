//! Online replanning from any state: new targets mid-motion, stops without ringing, and the
//! replans of a feedback loop (docs/online.md).
//!
//! A replan is two steps (docs/physics.md, "From a measured state to the flat outputs"):
//!
//! 1. the measured state (angles, velocities, the torques applied now) mapped to the flat
//!    outputs' derivatives, by the robot's generated straight-line code
//!    ([`FlatRobot::law_flat_from_state`], [`FlatRobot::proximal_from_state`]);
//! 2. one polynomial per flat output from those derivatives to the target at rest, from a basis
//!    precomputed in normalised time ([`Online::new`]): a handful of multiply-adds per output.
//!
//! The new plan continues the state and the torque without a jump, and its torques end at rest
//! at the new `t_f` exactly as a plan from rest does: no residual on the model. Derivatives that
//! the state does not determine (above the law's, and a robust law's pre-filter state) start at
//! zero.
//!
//! Everything here is `no_std` and allocation-free: the planner is fixed-size
//! ([`Online<R, N, M>`] for `N` joints and `M` motors), its arrays bounded by [`MAX_DEGREE`].
//! [`Online::replan_min_time`] and [`Online::stop`] search the shortest time within the motor
//! limits at the limits' true extrema (a grid of [`GRID`] intervals brackets every local maximum,
//! Brent's method refines it, as `flatarm::motion::limits` does for planned motions).

// The kernels index fixed-size arrays as the equations do (joint k, derivative i), and the
// negated comparisons are NaN guards that must fail on NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod hermite;
#[cfg(feature = "std")]
pub mod run;
mod search;
mod segment;

use crate::FlatRobot;
use flatarm_core::{Law, MotorLimit};
use hermite::Basis;
use segment::{Segment, Table};

pub use search::{GRID, Peak, TIME_TOLERANCE, Usage};

/// Highest polynomial degree the planner takes (the planner's `plan::MAX_DEGREE`).
pub const MAX_DEGREE: usize = 25;

/// Coefficients of a polynomial of [`MAX_DEGREE`].
const CAP: usize = MAX_DEGREE + 1;
/// `r + 1` for the highest degree `2r + 1`.
const RCAP: usize = MAX_DEGREE.div_ceil(2);

/// Largest joint angle a state or target may have, rad: 100 turns (`plan::MAX_ANGLE`).
pub const MAX_ANGLE: f64 = 200.0 * core::f64::consts::PI;

/// Largest passive deflection a state may have, rad: one full turn. No spring joint turns that
/// far; a state beyond it is outside the model's range (a spring that slipped, an encoder that
/// lost count), and gets [`OnlineError::OutOfRange`].
pub const MAX_DEFLECTION: f64 = 2.0 * core::f64::consts::PI;

/// Largest joint speed a state may have, rad/s.
pub const MAX_SPEED: f64 = 1.0e4;

/// Shortest motion a replan makes, s (`plan::MIN_DURATION`).
pub const MIN_DURATION: f64 = 1e-3;

/// Longest motion a replan makes, s (`plan::MAX_DURATION`).
pub const MAX_DURATION: f64 = 1000.0;

/// A measured state of an arm with `N` joints and `M` motors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const N: usize, const M: usize> {
    /// Joint angles `q_1 ..= q_n`, rad (relative, as everywhere in flatarm).
    pub q: [f64; N],
    /// Joint velocities, rad/s.
    pub qd: [f64; N],
    /// The motor torques applied now, N m: what keeps the new plan's torque continuous. In
    /// position mode, the torques that realise the motor joints' present accelerations
    /// ([`Online::torques_for`]).
    pub tau: [f64; M],
}

impl<const N: usize, const M: usize> State<N, M> {
    /// At rest at `q`, holding it with `tau`.
    pub fn rest(q: [f64; N], tau: [f64; M]) -> Self {
        State {
            q,
            qd: [0.0; N],
            tau,
        }
    }
}

/// Where a replan starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start<'a, const N: usize, const M: usize> {
    /// A measured state, with nothing known beyond it: the derivatives that the state does not
    /// determine start at zero (the torque is continuous, its rate may jump).
    State(&'a State<N, M>),
    /// The current plan at `t` seconds since its replan, every derivative continued: a new
    /// target for a running motion (the torque and as many of its derivatives as the degree
    /// allows are continuous).
    Plan(f64),
}

impl<'a, const N: usize, const M: usize> From<&'a State<N, M>> for Start<'a, N, M> {
    fn from(s: &'a State<N, M>) -> Self {
        Start::State(s)
    }
}

/// The plan at one instant: the motor torques and every joint's planned state (the servo
/// references are the first `M` joints').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const M: usize> {
    /// Motor torques `tau_1 ..= tau_m`, N m.
    pub tau: [f64; M],
    /// Planned `q`, rad.
    pub q: [f64; N],
    /// Planned `qd`, rad/s.
    pub qd: [f64; N],
    /// Planned `qdd`, rad/s^2.
    pub qdd: [f64; N],
}

impl<const N: usize, const M: usize> Default for Sample<N, M> {
    fn default() -> Self {
        Sample {
            tau: [0.0; M],
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }
}

impl<const N: usize, const M: usize> Sample<N, M> {
    /// The planned state as a [`State`] (to replan from the plan itself).
    pub fn state(&self) -> State<N, M> {
        State {
            q: self.q,
            qd: self.qd,
            tau: self.tau,
        }
    }
}

/// Why a replan (or a sample) could not be made. Every failure is one of these: the planner never
/// panics and never returns a non-finite number.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// The planner's sizes are not the robot's.
    #[error("the planner is for {n} joints and {m} motors, but the robot has {dof} and {motors}")]
    WrongRobot {
        /// `N`.
        n: usize,
        /// `M`.
        m: usize,
        /// The robot's joints.
        dof: usize,
        /// The robot's motors.
        motors: usize,
    },
    /// The robot has no generated inverse for the law (the paper's truncated laws have none, and
    /// a robot emits robust laws only for its `robust_orders`).
    #[error(
        "the robot has no generated flat_from_state for the {law} law: online replanning needs \
         the exact law or an emitted robust law"
    )]
    LawNotSupported {
        /// The law.
        law: Law,
    },
    /// A degree that is even, too low for the law or above [`MAX_DEGREE`].
    #[error(
        "degree {degree} is not valid here: it must be odd, at least {minimum} and at most \
         {MAX_DEGREE}"
    )]
    BadDegree {
        /// The degree asked for.
        degree: usize,
        /// The least the law (or, for the proximal outputs, their accelerations) needs.
        minimum: usize,
    },
    /// A NaN or infinite number in the state, the target, a time or a limit.
    #[error("{what} is {value}, not a finite number")]
    NonFinite {
        /// Which value.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A state or target outside the model's range.
    #[error(
        "{what} of joint {joint} is {value:e}, beyond the model's range ({limit:e}; a passive \
         deflection beyond one turn, an angle beyond 100 turns, or a speed beyond 1e4 rad/s)"
    )]
    OutOfRange {
        /// Which value: "angle", "deflection" or "speed".
        what: &'static str,
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A target with a passive joint not at 0 (targets are at rest, springs unloaded).
    #[error("the target's passive joint {joint} is {value} rad: a target is at rest, give it as 0")]
    PassiveTarget {
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
    },
    /// A motion time outside [`MIN_DURATION`] ..= [`MAX_DURATION`].
    #[error("motion time {tf} s is outside {MIN_DURATION} ..= {MAX_DURATION} s")]
    BadDuration {
        /// The time given.
        tf: f64,
    },
    /// No motor has a limit (or a limit is not `> 0`).
    #[error(
        "the limits do not bound anything: give each motor's max_torque or max_speed, > 0 \
         (motor {motor})"
    )]
    BadLimits {
        /// The first motor at fault (1-based; 0: none has a limit).
        motor: usize,
    },
    /// Even the longest motion exceeds a limit: the state itself does (its torque or speed is
    /// beyond the limit now), or a static load needs more than the motor gives.
    #[error(
        "no motion within {MAX_DURATION} s keeps the motors within their limits: motor {motor} \
         needs {ratio:.3} times its limit (the present state itself may exceed it)"
    )]
    Infeasible {
        /// The motor, 1-based.
        motor: usize,
        /// Its peak over its limit at the longest time tried.
        ratio: f64,
    },
    /// The planned torques or states are not finite numbers (a state the straight-line code
    /// cannot map, far outside any arm's range).
    #[error("the plan is not finite at t = {t} s: the state is beyond double precision")]
    NonFiniteOutput {
        /// Time since the replan, s.
        t: f64,
    },
    /// `sample` before any plan.
    #[error("no plan yet: call replan, replan_min_time or stop first")]
    NoPlan,
}

/// The online planner of a robot with `N` joints and `M` motors under one law: holds the
/// current plan (one polynomial per flat output) and replans it from any state.
///
/// ```
/// flatarm::flat_robot!("robots/2dof.yaml");
/// use flatarm::motion::online::{Online, Start, State};
///
/// let mut online = Online::<_, 2, 1>::new(&Paper2dof, flatarm::Law::Exact, 11, 5).unwrap();
/// let start = State::rest([0.0, 0.0], [0.0]);
/// online.replan(&start, &[std::f64::consts::PI, 0.0], 1.0).unwrap();
/// let s = online.sample(0.5).unwrap();          // torques and references at t = 0.5 s
/// // A new target at 0.5 s, continuing the plan there:
/// online.replan(Start::Plan(0.5), &[2.0, 0.0], 0.8).unwrap();
/// // A stop from a measured state (here the plan's, 0.3 s into the new motion):
/// let measured = online.sample(0.3).unwrap().state();
/// let stop = online.stop(&measured, &Paper2dof::MOTOR_LIMITS).unwrap();
/// assert!(stop > 0.0);
/// ```
pub struct Online<'r, R: FlatRobot + ?Sized, const N: usize, const M: usize> {
    robot: &'r R,
    law: Law,
    /// `law.derivatives(p)`.
    d: usize,
    /// Of which the last `free` are the pre-filter's (robust laws).
    free: usize,
    basis: Basis,
    proximal_basis: Basis,
    /// The current plan: output 0 the law's planned signal, 1.. the proximal joints.
    segs: [Segment; M],
    planned: bool,
    /// The last shortest time found, the next search's first guess.
    guess: f64,
    /// The last motor link's absolute angle as a polynomial in the planned signal,
    /// `th_m0 = sum_i speed[i] z^(i)` (the law's, probed from its generated joints): its speed
    /// without the other joints' states, for the limits' many samples.
    th_m0: [f64; CAP],
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Clone for Online<'_, R, N, M> {
    fn clone(&self) -> Self {
        Online { ..*self }
    }
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> core::fmt::Debug
    for Online<'_, R, N, M>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Online")
            .field("robot", &self.robot.spec().name)
            .field("law", &self.law)
            .field("degree", &(2 * self.basis.r + 1))
            .field("t_f", &self.duration())
            .finish_non_exhaustive()
    }
}

fn finite(what: &'static str, value: f64) -> Result<(), OnlineError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(OnlineError::NonFinite { what, value })
    }
}

impl<'r, R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'r, R, N, M> {
    /// A planner for `robot` under `law` with polynomials of `degree` for the law's planned
    /// signal and `proximal_degree` for the proximal joints (odd; at least the law's
    /// [`Law::min_degree`] and 5).
    ///
    /// # Errors
    /// [`OnlineError::WrongRobot`], [`OnlineError::LawNotSupported`], [`OnlineError::BadDegree`].
    pub fn new(
        robot: &'r R,
        law: Law,
        degree: usize,
        proximal_degree: usize,
    ) -> Result<Self, OnlineError> {
        let spec = robot.spec();
        let (dof, motors, p) = (spec.dof(), spec.motors(), spec.passive_count());
        if dof != N || motors != M || M == 0 || M >= N {
            return Err(OnlineError::WrongRobot {
                n: N,
                m: M,
                dof,
                motors,
            });
        }
        let law = law.normalized();
        let Some(free) = law.free_derivatives(p) else {
            return Err(OnlineError::LawNotSupported { law });
        };
        let d = law.derivatives(p);
        let minimum = law.min_degree(p);
        if degree.is_multiple_of(2) || degree < minimum || degree > MAX_DEGREE {
            return Err(OnlineError::BadDegree { degree, minimum });
        }
        if proximal_degree.is_multiple_of(2) || !(5..=MAX_DEGREE).contains(&proximal_degree) {
            return Err(OnlineError::BadDegree {
                degree: proximal_degree,
                minimum: 5,
            });
        }
        // The robot must have the law's generated inverse.
        let mut z = [0.0; CAP];
        let zeros = [0.0; CAP];
        if !robot.law_flat_from_state(
            law,
            &zeros[..N],
            &zeros[..N],
            &zeros[..M],
            &zeros[..free],
            &mut z[..=d],
        ) {
            return Err(OnlineError::LawNotSupported { law });
        }
        // th_m0 = q_1 + ... + q_m0 from the law's joints at unit derivatives (a linear map).
        let mut th_m0 = [0.0; CAP];
        for (i, c) in th_m0.iter_mut().enumerate().take(d + 1) {
            let mut unit = [0.0; CAP];
            unit[i] = 1.0;
            let mut joints = [[0.0; 3]; N];
            robot.law_joints(law, &unit[..=d], &[[0.0; 3]; M][..M - 1], &mut joints);
            *c = joints[..M].iter().map(|j| j[0]).sum();
        }
        Ok(Online {
            robot,
            law,
            d,
            free,
            th_m0,
            basis: Basis::new((degree - 1) / 2),
            proximal_basis: Basis::new((proximal_degree - 1) / 2),
            segs: [Segment::rest(0.0); M],
            planned: false,
            guess: 1.0,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &'r R {
        self.robot
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The current plan's motion time, s (0 before any plan).
    pub fn duration(&self) -> f64 {
        if self.planned { self.segs[0].tf } else { 0.0 }
    }

    /// Where the current plan comes to rest: every joint's angle (passive joints 0).
    pub fn end(&self) -> [f64; N] {
        let mut q = [0.0; N];
        let mut before = 0.0;
        for k in 0..M - 1 {
            q[k] = self.segs[k + 1].end;
            before += q[k];
        }
        q[M - 1] = self.segs[0].end - before;
        q
    }

    /// Checks a state: finite, angles within [`MAX_ANGLE`], deflections within
    /// [`MAX_DEFLECTION`], speeds within [`MAX_SPEED`].
    fn check_state(state: &State<N, M>) -> Result<(), OnlineError> {
        for j in 0..N {
            finite("a joint angle of the state", state.q[j])?;
            finite("a joint velocity of the state", state.qd[j])?;
            let (what, limit) = if j >= M {
                ("deflection", MAX_DEFLECTION)
            } else {
                ("angle", MAX_ANGLE)
            };
            if state.q[j].abs() > limit {
                return Err(OnlineError::OutOfRange {
                    what,
                    joint: j + 1,
                    value: state.q[j],
                    limit,
                });
            }
            if state.qd[j].abs() > MAX_SPEED {
                return Err(OnlineError::OutOfRange {
                    what: "speed",
                    joint: j + 1,
                    value: state.qd[j],
                    limit: MAX_SPEED,
                });
            }
        }
        for &t in &state.tau {
            finite("a motor torque of the state", t)?;
        }
        Ok(())
    }

    fn check_target(target: &[f64; N]) -> Result<(), OnlineError> {
        for (j, &v) in target.iter().enumerate() {
            finite("a target angle", v)?;
            if j >= M && v != 0.0 {
                return Err(OnlineError::PassiveTarget {
                    joint: j + 1,
                    value: v,
                });
            }
            if v.abs() > MAX_ANGLE {
                return Err(OnlineError::OutOfRange {
                    what: "angle",
                    joint: j + 1,
                    value: v,
                    limit: MAX_ANGLE,
                });
            }
        }
        Ok(())
    }

    /// Output `k`'s derivatives `0 ..= r` of the current plan at `t` (zeros before any plan).
    fn plan_derivatives(&self, t: f64) -> [[f64; CAP]; M] {
        let mut out = [[0.0; CAP]; M];
        if self.planned {
            for (k, o) in out.iter_mut().enumerate() {
                let r = self.basis(k).r;
                self.segs[k].eval(t, &mut o[..=r]);
            }
        }
        out
    }

    /// The flat outputs' derivatives at the start, in seconds: `starts[0]` the law's planned
    /// signal, `starts[k]` proximal joint `k`.
    fn starts(&self, start: Start<'_, N, M>) -> Result<[[f64; CAP]; M], OnlineError> {
        let state = match start {
            Start::State(s) => s,
            Start::Plan(t) => {
                finite("the time in the plan", t)?;
                if !self.planned {
                    return Err(OnlineError::NoPlan);
                }
                return Ok(self.plan_derivatives(t));
            }
        };
        Self::check_state(state)?;
        let mut starts = [[0.0; CAP]; M];
        // The state's own: z^(0..=d) (a robust law's free derivatives zero), proximal 0..=2.
        let free = [0.0; CAP];
        self.robot.law_flat_from_state(
            self.law,
            &state.q,
            &state.qd,
            &state.tau,
            &free[..self.free],
            &mut starts[0][..=self.d],
        );
        let mut prox = [[0.0; 3]; M];
        self.robot
            .proximal_from_state(&state.q, &state.qd, &state.tau, &mut prox[..M - 1]);
        for k in 0..M - 1 {
            starts[k + 1][..3].copy_from_slice(&prox[k]);
        }
        for row in &starts {
            for &v in row {
                if !v.is_finite() {
                    return Err(OnlineError::NonFiniteOutput { t: 0.0 });
                }
            }
        }
        Ok(starts)
    }

    /// The flat outputs' rest values at `target`.
    fn ends(target: &[f64; N]) -> [f64; M] {
        let mut ends = [0.0; M];
        ends[0] = target.iter().sum();
        ends[1..].copy_from_slice(&target[..M - 1]);
        ends
    }

    /// Output `k`'s basis.
    fn basis(&self, k: usize) -> &Basis {
        if k == 0 {
            &self.basis
        } else {
            &self.proximal_basis
        }
    }

    /// The normalised start derivatives of output `k` over `tf`.
    fn normalised(&self, k: usize, start: &[f64; CAP], tf: f64) -> [f64; CAP] {
        let r = self.basis(k).r;
        let mut a = [0.0; CAP];
        let mut s = 1.0;
        for j in 0..=r {
            a[j] = start[j] * s;
            s *= tf;
        }
        a
    }

    /// The segments from `starts` over `tf`, to `ends` (or, with `None`, to the end of least
    /// `int y''^2` of each output: a stop).
    fn segments(&self, starts: &[[f64; CAP]; M], ends: Option<&[f64; M]>, tf: f64) -> [Segment; M] {
        core::array::from_fn(|k| {
            let basis = self.basis(k);
            let a = self.normalised(k, &starts[k], tf);
            let end = match ends {
                Some(e) => e[k],
                None => (0..=basis.r).map(|j| a[j] * basis.stop[j]).sum(),
            };
            Segment::new(basis, &a[..=basis.r], end, tf)
        })
    }

    /// Replans from `start` (a measured [`State`], or the current plan at a time: [`Start`]) to
    /// rest at `target` (every joint's angle, passive joints 0) in `tf` seconds. Time restarts at
    /// 0: [`Online::sample`] takes the time since this call.
    ///
    /// # Errors
    /// [`OnlineError::NonFinite`], [`OnlineError::OutOfRange`] and
    /// [`OnlineError::PassiveTarget`] for the state and target, [`OnlineError::BadDuration`],
    /// [`OnlineError::NonFiniteOutput`].
    pub fn replan<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        target: &[f64; N],
        tf: f64,
    ) -> Result<(), OnlineError> {
        finite("the motion time", tf)?;
        if !(MIN_DURATION..=MAX_DURATION).contains(&tf) {
            return Err(OnlineError::BadDuration { tf });
        }
        Self::check_target(target)?;
        let starts = self.starts(start.into())?;
        self.segs = self.segments(&starts, Some(&Self::ends(target)), tf);
        self.planned = true;
        Ok(())
    }

    /// Replans from `start` to rest at `target` in the shortest time that keeps every motor
    /// within `limits` at the true extrema of its torque and speed (to [`TIME_TOLERANCE`]);
    /// returns that time.
    ///
    /// # Errors
    /// As [`Online::replan`], [`OnlineError::BadLimits`], [`OnlineError::Infeasible`].
    pub fn replan_min_time<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        target: &[f64; N],
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        Self::check_target(target)?;
        let starts = self.starts(start.into())?;
        let ends = Self::ends(target);
        self.shortest(&starts, Some(&ends), limits)
    }

    /// Brings the arm from `start` to rest, wherever that is, in the shortest time within
    /// `limits` (each flat output comes to rest where its `int y''^2` over the motion is least,
    /// so the stop is smooth and takes the way it was going); returns that time. The passive
    /// joints end at rest too: no residual.
    ///
    /// # Errors
    /// As [`Online::replan_min_time`].
    pub fn stop<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        let starts = self.starts(start.into())?;
        self.shortest(&starts, None, limits)
    }

    /// The plan at `t` seconds since the last replan: the motor torques and every joint's
    /// planned state. After the plan's end, at rest at its end.
    ///
    /// # Errors
    /// [`OnlineError::NoPlan`], [`OnlineError::NonFinite`] for a NaN time,
    /// [`OnlineError::NonFiniteOutput`].
    pub fn sample(&self, t: f64) -> Result<Sample<N, M>, OnlineError> {
        if !self.planned {
            return Err(OnlineError::NoPlan);
        }
        finite("the sample time", t)?;
        let mut s = Sample::default();
        // One sample: the direct evaluation (a table pays off over many).
        let mut z = [0.0; CAP];
        self.segs[0].eval(t, &mut z[..=self.d]);
        let mut prox = [[0.0; 3]; M];
        for k in 0..M - 1 {
            self.segs[k + 1].eval(t, &mut prox[k]);
        }
        self.robot
            .law_motor_torques(self.law, &z[..=self.d], &prox[..M - 1], &mut s.tau);
        let mut joints = [[0.0; 3]; N];
        self.robot
            .law_joints(self.law, &z[..=self.d], &prox[..M - 1], &mut joints);
        for j in 0..N {
            s.q[j] = joints[j][0];
            s.qd[j] = joints[j][1];
            s.qdd[j] = joints[j][2];
        }
        let all = s.tau.iter().chain(&s.q).chain(&s.qd).chain(&s.qdd);
        if all.into_iter().all(|v| v.is_finite()) {
            Ok(s)
        } else {
            Err(OnlineError::NonFiniteOutput { t })
        }
    }

    /// The evaluation tables of `segs` into `tabs`: the law's signal to derivative `d`, the
    /// proximal outputs to 2.
    #[inline]
    fn fill_tables(&self, segs: &[Segment; M], tabs: &mut [Table; M]) {
        for (k, (s, t)) in segs.iter().zip(tabs.iter_mut()).enumerate() {
            s.fill(if k == 0 { self.d + 1 } else { 3 }, t);
        }
    }

    /// The motor torques and the motor joints' speeds of `tabs` at `t`: what the limits look
    /// at, without the joints' full states.
    #[inline]
    fn limited_into(&self, tabs: &[Table; M], t: f64, tau: &mut [f64; M], speed: &mut [f64; M]) {
        let z = tabs[0].eval_all(t);
        let mut prox = [[0.0; 3]; M];
        let mut before = 0.0;
        for k in 0..M - 1 {
            let v = tabs[k + 1].eval_all(t);
            prox[k] = [v[0], v[1], v[2]];
            speed[k] = v[1];
            before += v[1];
        }
        let mut thd = 0.0;
        for i in 0..self.d {
            thd += self.th_m0[i] * z[i + 1];
        }
        speed[M - 1] = thd - before;
        self.robot
            .law_motor_torques(self.law, &z[..=self.d], &prox[..M - 1], tau);
    }

    /// The plan of `tabs` at `t` into `out`.
    #[inline]
    fn sample_into(&self, tabs: &[Table; M], t: f64, out: &mut Sample<N, M>) {
        let z = tabs[0].eval_all(t);
        let mut prox = [[0.0; 3]; M];
        for k in 0..M - 1 {
            let v = tabs[k + 1].eval_all(t);
            prox[k] = [v[0], v[1], v[2]];
        }
        self.robot
            .law_motor_torques(self.law, &z[..=self.d], &prox[..M - 1], &mut out.tau);
        let mut joints = [[0.0; 3]; N];
        self.robot
            .law_joints(self.law, &z[..=self.d], &prox[..M - 1], &mut joints);
        for j in 0..N {
            out.q[j] = joints[j][0];
            out.qd[j] = joints[j][1];
            out.qdd[j] = joints[j][2];
        }
    }

    /// The current plan's peaks at their true extrema, against `limits`.
    ///
    /// # Errors
    /// [`OnlineError::NoPlan`], [`OnlineError::BadLimits`].
    pub fn usage(&self, limits: &[MotorLimit; M]) -> Result<Usage<M>, OnlineError> {
        if !self.planned {
            return Err(OnlineError::NoPlan);
        }
        search::check_limits(limits)?;
        let mut tabs = [Table::EMPTY; M];
        Ok(self.usage_of(&self.segs, limits, search::Accuracy::EXACT, &mut tabs))
    }

    /// The motor torques that realise the motor joints' accelerations `qdd_motor` at `(q, qd)`
    /// on the model (the inverse dynamics of the motor rows with the passive joints free): the
    /// `tau` of a [`State`] in position mode, where the servo imposes accelerations.
    pub fn torques_for(&self, q: &[f64; N], qd: &[f64; N], qdd_motor: &[f64; M]) -> [f64; M] {
        tail_torques(self.robot, q, qd, qdd_motor)
    }
}

/// The motor torques that give the motor joints the accelerations `qdd_motor` at `(q, qd)`:
/// `tau_m = M_mm qdd_m + M_mp qdd_p + b_m + g_m` with the passive accelerations from
/// `M_pp qdd_p = -K q_p - C qd_p - b_p - g_p - M_pm qdd_m` (no allocation; NaN where `M_pp` is
/// not positive definite).
fn tail_torques<R: FlatRobot + ?Sized, const N: usize, const M: usize>(
    robot: &R,
    q: &[f64; N],
    qd: &[f64; N],
    qdd_motor: &[f64; M],
) -> [f64; M] {
    const MAXP: usize = 8;
    let mut mm = [[0.0; N]; N];
    robot.mass_matrix(q, mm.as_flattened_mut());
    let (mut b, mut g) = ([0.0; N], [0.0; N]);
    robot.coriolis(q, qd, &mut b);
    robot.gravity(q, &mut g);
    let spec = robot.spec();
    let p = N - M;
    let mut qdd = [0.0; N];
    qdd[..M].copy_from_slice(qdd_motor);
    if p > MAXP {
        return [f64::NAN; M];
    }
    let mut a = [[0.0; MAXP]; MAXP];
    let mut rhs = [0.0; MAXP];
    for r in 0..p {
        let i = M + r;
        let pj = &spec.passive[r];
        let coupling: f64 = (0..M).map(|c| mm[i][c] * qdd[c]).sum();
        rhs[r] = -pj.stiffness * q[i] - pj.damping * qd[i] - b[i] - g[i] - coupling;
        for c in 0..p {
            a[r][c] = mm[i][M + c];
        }
    }
    // Gaussian elimination on the small passive block (positive definite).
    for c in 0..p {
        let piv = a[c][c];
        if !(piv > 0.0) {
            return [f64::NAN; M];
        }
        for r in c + 1..p {
            let f = a[r][c] / piv;
            for k in c..p {
                a[r][k] -= f * a[c][k];
            }
            rhs[r] -= f * rhs[c];
        }
    }
    for c in (0..p).rev() {
        let mut v = rhs[c];
        for k in c + 1..p {
            v -= a[c][k] * rhs[k];
        }
        rhs[c] = v / a[c][c];
    }
    qdd[M..].copy_from_slice(&rhs[..p]);
    core::array::from_fn(|i| (0..N).map(|j| mm[i][j] * qdd[j]).sum::<f64>() + b[i] + g[i])
}
