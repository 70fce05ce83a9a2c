//! Online replanning at run time (std): the planner behind an object for arms whose size is
//! known only at run time (the command line's), a timeline of replans (new targets and stops
//! while a motion runs, open loop), and feedback by replanning: a plant whose parameters differ
//! from the model's, measured and replanned at a fixed rate.

use super::{MAX_DURATION, MIN_DURATION, Online, OnlineError, Start, State};
use crate::FlatRobot;
use crate::model::newton_euler::ReferenceRobot;
use crate::motion::simulate::{
    MotorReference, SimError, SimOptions, TorqueInput, simulate, simulate_prescribed,
};
use flatarm_core::{Law, Mode, MotorLimit, PassiveJoint};

/// Where a replan starts, for [`Planner`]: a measured state (slices of the arm's lengths) or the
/// current plan at a time.
#[derive(Clone, Copy, Debug)]
pub enum DynStart<'a> {
    /// A measured state: angles, velocities (`n`), the torques now (`n - p`).
    State {
        /// Angles, rad.
        q: &'a [f64],
        /// Velocities, rad/s.
        qd: &'a [f64],
        /// Motor torques, N m.
        tau: &'a [f64],
    },
    /// The current plan at `t` s since its replan, continued.
    Plan(f64),
    /// A measured state, what it leaves free taken from the current plan at `t` s since its
    /// replan ([`Start::Measured`]).
    Measured {
        /// Angles, rad.
        q: &'a [f64],
        /// Velocities, rad/s.
        qd: &'a [f64],
        /// Motor torques, N m.
        tau: &'a [f64],
        /// Time in the current plan, s.
        t: f64,
    },
}

/// [`Online`] for an arm of any size, through slices (what the command line, which loads any
/// robot at run time, uses). Made by [`planner`].
pub trait Planner<'r> {
    /// [`Online::replan`].
    ///
    /// # Errors
    /// As [`Online::replan`], and [`OnlineError::WrongRobot`] for slices of the wrong length.
    fn replan(&mut self, start: DynStart<'_>, target: &[f64], tf: f64) -> Result<(), OnlineError>;
    /// [`Online::replan_min_time`].
    ///
    /// # Errors
    /// As [`Online::replan_min_time`].
    fn replan_min_time(
        &mut self,
        start: DynStart<'_>,
        target: &[f64],
        limits: &[MotorLimit],
    ) -> Result<f64, OnlineError>;
    /// [`Online::stop`].
    ///
    /// # Errors
    /// As [`Online::stop`].
    fn stop(&mut self, start: DynStart<'_>, limits: &[MotorLimit]) -> Result<f64, OnlineError>;
    /// [`Online::sample`] into slices: the torques and every joint's `q`, `qd`, `qdd`.
    ///
    /// # Errors
    /// As [`Online::sample`].
    fn sample(
        &self,
        t: f64,
        tau: &mut [f64],
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), OnlineError>;
    /// [`Online::duration`].
    fn duration(&self) -> f64;
    /// [`Online::second_stage`].
    fn second_stage(&self) -> Option<f64>;
    /// [`Online::end`].
    fn end(&self) -> Vec<f64>;
    /// [`Online::torques_for`].
    fn torques_for(&self, q: &[f64], qd: &[f64], qdd_motor: &[f64]) -> Vec<f64>;
    /// [`Online::usage`]: the current plan's largest peak-to-limit ratio and its motor
    /// (0-based), and every motor's peak torque.
    ///
    /// # Errors
    /// As [`Online::usage`].
    fn usage(&self, limits: &[MotorLimit]) -> Result<(f64, usize, Vec<f64>), OnlineError>;
    /// [`Online::set_max_deflection`].
    ///
    /// # Errors
    /// As [`Online::set_max_deflection`].
    fn set_max_deflection(&mut self, max: &[Option<f64>]) -> Result<(), OnlineError>;
    /// A copy, with its plan.
    fn boxed_clone(&self) -> Box<dyn Planner<'r> + 'r>;
    /// `n` and `n - p`.
    fn sizes(&self) -> (usize, usize);
}

fn fixed<const K: usize>(v: &[f64], n: usize, m: usize) -> Result<[f64; K], OnlineError> {
    v.try_into().map_err(|_| OnlineError::WrongRobot {
        n: v.len(),
        m,
        dof: n,
        motors: m,
    })
}

fn limits_of<const M: usize>(l: &[MotorLimit]) -> Result<[MotorLimit; M], OnlineError> {
    l.try_into()
        .map_err(|_| OnlineError::BadLimits { motor: l.len() + 1 })
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'_, R, N, M> {
    fn dyn_state(start: DynStart<'_>) -> Result<Option<State<N, M>>, OnlineError> {
        Ok(match start {
            DynStart::State { q, qd, tau } | DynStart::Measured { q, qd, tau, .. } => Some(State {
                q: fixed(q, N, M)?,
                qd: fixed(qd, N, M)?,
                tau: fixed(tau, N, M)?,
            }),
            DynStart::Plan(_) => None,
        })
    }
}

macro_rules! with_start {
    ($start:expr, |$s:ident| $body:expr) => {{
        let state = Self::dyn_state($start)?;
        let $s: Start<'_, N, M> = match (&state, $start) {
            (Some(st), DynStart::Measured { t, .. }) => Start::Measured(st, t),
            (Some(st), _) => Start::State(st),
            (None, DynStart::Plan(t)) => Start::Plan(t),
            (None, _) => unreachable!("a state is converted above"),
        };
        $body
    }};
}

impl<'r, R: FlatRobot + ?Sized, const N: usize, const M: usize> Planner<'r>
    for Online<'r, R, N, M>
{
    fn replan(&mut self, start: DynStart<'_>, target: &[f64], tf: f64) -> Result<(), OnlineError> {
        let target: [f64; N] = fixed(target, N, M)?;
        with_start!(start, |s| Online::replan(self, s, &target, tf))
    }

    fn replan_min_time(
        &mut self,
        start: DynStart<'_>,
        target: &[f64],
        limits: &[MotorLimit],
    ) -> Result<f64, OnlineError> {
        let target: [f64; N] = fixed(target, N, M)?;
        let limits = limits_of::<M>(limits)?;
        with_start!(start, |s| Online::replan_min_time(
            self, s, &target, &limits
        ))
    }

    fn stop(&mut self, start: DynStart<'_>, limits: &[MotorLimit]) -> Result<f64, OnlineError> {
        let limits = limits_of::<M>(limits)?;
        with_start!(start, |s| Online::stop(self, s, &limits))
    }

    fn sample(
        &self,
        t: f64,
        tau: &mut [f64],
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), OnlineError> {
        let s = Online::sample(self, t)?;
        crate::math::copy_into(tau, &s.tau);
        crate::math::copy_into(q, &s.q);
        crate::math::copy_into(qd, &s.qd);
        crate::math::copy_into(qdd, &s.qdd);
        Ok(())
    }

    fn duration(&self) -> f64 {
        Online::duration(self)
    }

    fn second_stage(&self) -> Option<f64> {
        Online::second_stage(self)
    }

    fn end(&self) -> Vec<f64> {
        Online::end(self).to_vec()
    }

    fn torques_for(&self, q: &[f64], qd: &[f64], qdd_motor: &[f64]) -> Vec<f64> {
        let (Ok(q), Ok(qd), Ok(a)) = (
            fixed::<N>(q, N, M),
            fixed::<N>(qd, N, M),
            fixed::<M>(qdd_motor, N, M),
        ) else {
            return vec![f64::NAN; M];
        };
        Online::torques_for(self, &q, &qd, &a).to_vec()
    }

    fn usage(&self, limits: &[MotorLimit]) -> Result<(f64, usize, Vec<f64>), OnlineError> {
        let limits = limits_of::<M>(limits)?;
        let u = Online::usage(self, &limits)?;
        Ok((u.ratio, u.motor, u.torque.iter().map(|p| p.value).collect()))
    }

    fn set_max_deflection(&mut self, max: &[Option<f64>]) -> Result<(), OnlineError> {
        Online::set_max_deflection(self, max)
    }

    fn boxed_clone(&self) -> Box<dyn Planner<'r> + 'r> {
        Box::new(self.clone())
    }

    fn sizes(&self) -> (usize, usize) {
        (N, M)
    }
}

/// The most joints [`planner`] makes a planner for (the fixed-size planner is compiled for each
/// size `n <= MAX_JOINTS`, `1 <= m < n`).
pub const MAX_JOINTS: usize = 6;

/// The planner of `robot` (any arm of up to [`MAX_JOINTS`] joints) under `law`, degrees as
/// [`Online::new`].
///
/// # Errors
/// As [`Online::new`]; [`OnlineError::WrongRobot`] for an arm beyond [`MAX_JOINTS`].
pub fn planner<'r, R: FlatRobot + ?Sized>(
    robot: &'r R,
    law: Law,
    degree: usize,
    proximal_degree: usize,
) -> Result<Box<dyn Planner<'r> + 'r>, OnlineError> {
    let spec = robot.spec();
    macro_rules! sizes {
        ($(($n:literal, $m:literal)),*) => {
            match (spec.dof(), spec.motors()) {
                $(($n, $m) => Ok(Box::new(Online::<R, $n, $m>::new(robot, law, degree, proximal_degree)?)),)*
                (dof, motors) => Err(OnlineError::WrongRobot { n: MAX_JOINTS, m: MAX_JOINTS - 1, dof, motors }),
            }
        };
    }
    sizes!(
        (2, 1),
        (3, 1),
        (3, 2),
        (4, 1),
        (4, 2),
        (4, 3),
        (5, 1),
        (5, 2),
        (5, 3),
        (5, 4),
        (6, 1),
        (6, 2),
        (6, 3),
        (6, 4),
        (6, 5)
    )
}

/// When a replan's motion ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Timing {
    /// In this many seconds.
    Fixed(f64),
    /// In the shortest time within the limits.
    Min,
}

/// What happens at a time of a timeline.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// A new target (every joint's angle, rad; passive joints 0) at `at` s.
    Retarget {
        /// When, s from the start.
        at: f64,
        /// The new target.
        target: Vec<f64>,
    },
    /// Stop (to rest wherever, in the shortest time within the limits) at `at` s.
    Stop {
        /// When, s from the start.
        at: f64,
    },
}

impl Event {
    /// When.
    pub fn at(&self) -> f64 {
        match self {
            Event::Retarget { at, .. } | Event::Stop { at } => *at,
        }
    }
}

/// Why a timeline or a feedback run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A replan failed.
    #[error("the replan at t = {t} s: {error}")]
    Online {
        /// When, s from the start.
        t: f64,
        /// Why.
        error: OnlineError,
    },
    /// An event is not in order, or outside the motion.
    #[error("{0}")]
    Event(String),
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A stop needs limits.
    #[error(
        "a stop goes to rest in the shortest time within the motor limits: the robot file has \
         none (give --max-torque or --max-speed)"
    )]
    NoLimits,
}

/// A motion as a sequence of plans, each from the previous one's state at its start: what the
/// motors apply open loop, and what a servo tracks.
pub struct Timeline<'r> {
    pieces: Vec<(f64, Box<dyn Planner<'r> + 'r>)>,
    breakpoints: Vec<f64>,
    n: usize,
    m: usize,
}

impl std::fmt::Debug for Timeline<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Timeline")
            .field("starts", &self.starts())
            .field("end", &self.end_time())
            .finish()
    }
}

impl<'r> Timeline<'r> {
    /// The motion of `planner` from rest at `start` to `target` (`timing`), then each event in
    /// order, each replan continuing the plan it replaces (`Start::Plan`): new targets take
    /// `timing` again from their time, stops the shortest time within `limits`.
    ///
    /// # Errors
    /// [`RunError::Event`] for events out of order or at or after the motion's end,
    /// [`RunError::NoLimits`] for a stop or `Timing::Min` without limits, [`RunError::Online`].
    pub fn open_loop(
        mut planner: Box<dyn Planner<'r> + 'r>,
        start: &[f64],
        target: &[f64],
        timing: Timing,
        events: &[Event],
        limits: &[MotorLimit],
    ) -> Result<Self, RunError> {
        let (n, m) = planner.sizes();
        let limited = limits.iter().any(MotorLimit::is_limited);
        let needs =
            matches!(timing, Timing::Min) || events.iter().any(|e| matches!(e, Event::Stop { .. }));
        if needs && !limited {
            return Err(RunError::NoLimits);
        }
        let rest = DynStart::State {
            q: start,
            qd: &vec![0.0; n],
            tau: &planner_rest_torques(planner.as_ref(), start),
        };
        let go = |p: &mut Box<dyn Planner<'r> + 'r>, s: DynStart<'_>, target: &[f64], t: f64| {
            match timing {
                Timing::Fixed(tf) => p.replan(s, target, tf).map(|_| ()),
                Timing::Min => p.replan_min_time(s, target, limits).map(|_| ()),
            }
            .map_err(|error| RunError::Online { t, error })
        };
        go(&mut planner, rest, target, 0.0)?;
        let mut pieces: Vec<(f64, Box<dyn Planner<'r> + 'r>)> = vec![(0.0, planner)];
        let mut last = 0.0;
        for e in events {
            let at = e.at();
            if let Event::Retarget { target, .. } = e
                && target.len() != n
            {
                return Err(RunError::Event(format!(
                    "the target at {at} s has {} joint angles, but the arm has {n} joints",
                    target.len()
                )));
            }
            let (t0, current) = pieces.last().expect("a first piece");
            let end = t0 + current.duration();
            if !(at > last && at.is_finite()) {
                return Err(RunError::Event(format!(
                    "events must come in order of their times, after 0 (got {at} s after {last} s)"
                )));
            }
            if at >= end {
                return Err(RunError::Event(format!(
                    "the event at {at} s comes after the motion has ended ({end:.4} s): the arm \
                     is at rest there; give an earlier time"
                )));
            }
            let mut next = current.boxed_clone();
            let s = DynStart::Plan(at - t0);
            match e {
                Event::Retarget { target, .. } => go(&mut next, s, target, at)?,
                Event::Stop { .. } => {
                    next.stop(s, limits)
                        .map_err(|error| RunError::Online { t: at, error })?;
                }
            }
            pieces.push((at, next));
            last = at;
        }
        // Where a piece starts, where one that stops first starts its second stage, and the end.
        let mut breakpoints = Vec::new();
        for (i, (t0, p)) in pieces.iter().enumerate() {
            if i > 0 {
                breakpoints.push(*t0);
            }
            let next = pieces.get(i + 1).map_or(f64::INFINITY, |q| q.0);
            if let Some(ts) = p.second_stage().map(|ts| t0 + ts)
                && ts < next
            {
                breakpoints.push(ts);
            }
        }
        let (t0, lastp) = pieces.last().expect("a piece");
        breakpoints.push(t0 + lastp.duration());
        Ok(Timeline {
            pieces,
            breakpoints,
            n,
            m,
        })
    }

    /// When each plan starts, s.
    pub fn starts(&self) -> Vec<f64> {
        self.pieces.iter().map(|p| p.0).collect()
    }

    /// When the last plan ends, s.
    pub fn end_time(&self) -> f64 {
        self.pieces.last().map_or(0.0, |(t0, p)| t0 + p.duration())
    }

    /// Where the motion comes to rest.
    pub fn end(&self) -> Vec<f64> {
        self.pieces.last().map_or_else(Vec::new, |(_, p)| p.end())
    }

    /// The torques and every joint's planned `q`, `qd`, `qdd` at `t`.
    ///
    /// # Errors
    /// As [`Online::sample`].
    pub fn sample(
        &self,
        t: f64,
        tau: &mut [f64],
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), OnlineError> {
        let i = self.pieces.partition_point(|p| p.0 <= t).max(1) - 1;
        let (t0, p) = &self.pieces[i];
        p.sample(t - t0, tau, q, qd, qdd)
    }
}

/// A timeline sampled at a uniform rate: what `plan` writes.
#[derive(Clone, Debug, PartialEq)]
pub struct TimelineProfile {
    /// The step, s.
    pub dt: f64,
    /// Sample times `0, dt, ...` to the first at or after the end.
    pub t: Vec<f64>,
    /// Motor torques at each time.
    pub tau: Vec<Vec<f64>>,
    /// The motor joints' planned `[q, qd, qdd]` at each time (the servo references).
    pub references: Vec<[Vec<f64>; 3]>,
}

impl Timeline<'_> {
    /// The torques and the motor joints' references at `rate` Hz from 0 to the end.
    ///
    /// # Errors
    /// [`OnlineError::NonFinite`] for a rate that is not positive and finite (or too many
    /// samples), and [`Online::sample`]'s.
    pub fn profile(&self, rate: f64) -> Result<TimelineProfile, OnlineError> {
        let steps = (self.end_time() * rate - 1e-9).ceil();
        if !(rate.is_finite() && rate > 0.0 && steps.is_finite() && steps < 1e8) {
            return Err(OnlineError::NonFinite {
                what: "the sample rate (or the number of samples)",
                value: rate,
            });
        }
        let dt = 1.0 / rate;
        let count = steps.max(0.0) as usize + 1;
        let (n, m) = (self.n, self.m);
        let mut out = TimelineProfile {
            dt,
            t: Vec::with_capacity(count),
            tau: Vec::with_capacity(count),
            references: Vec::with_capacity(count),
        };
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..count {
            let t = i as f64 * dt;
            let mut tau = vec![0.0; m];
            self.sample(t, &mut tau, &mut q, &mut qd, &mut qdd)?;
            out.t.push(t);
            out.tau.push(tau);
            out.references
                .push([q[..m].to_vec(), qd[..m].to_vec(), qdd[..m].to_vec()]);
        }
        Ok(out)
    }
}

/// The torques that hold `planner`'s arm at rest at `q` (gravity's).
fn planner_rest_torques(planner: &dyn Planner<'_>, q: &[f64]) -> Vec<f64> {
    let (n, m) = planner.sizes();
    planner.torques_for(q, &vec![0.0; n], &vec![0.0; m])
}

impl TorqueInput for Timeline<'_> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        let (mut q, mut qd, mut qdd) = (vec![0.0; self.n], vec![0.0; self.n], vec![0.0; self.n]);
        if self.sample(t, tau, &mut q, &mut qd, &mut qdd).is_err() {
            tau.fill(f64::NAN);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.m)
    }
}

impl MotorReference for Timeline<'_> {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let mut tau = vec![0.0; self.m];
        let (mut a, mut b, mut c) = (vec![0.0; self.n], vec![0.0; self.n], vec![0.0; self.n]);
        if self.sample(t, &mut tau, &mut a, &mut b, &mut c).is_err() {
            a.fill(f64::NAN);
        }
        crate::math::copy_into(q, &a[..self.m]);
        crate::math::copy_into(qd, &b[..self.m]);
        crate::math::copy_into(qdd, &c[..self.m]);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.m)
    }
}

/// A closed loop of replans: what [`feedback`] runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Feedback {
    /// The motion: start and target (rad, every joint), and its time t_f, s.
    pub start: Vec<f64>,
    /// The target.
    pub target: Vec<f64>,
    /// t_f, s.
    pub tf: f64,
    /// Replan every this many seconds from the measured state.
    pub every: f64,
    /// Each replan's horizon: `max(t_f - t, horizon)`, s (so that after t_f the replans hold
    /// the target and damp what is left).
    pub horizon: f64,
    /// Each plant stiffness is the model's times `1 + k_error`.
    pub k_error: f64,
    /// The standard deviation of the noise on every measured angle, rad (the velocities are
    /// measured exactly; in position mode the motor joints are the servo's reference, and only
    /// the passive joints are measured).
    pub noise: f64,
    /// The noise's seed.
    pub seed: u64,
    /// Torque mode (the plans' torques applied) or position mode (the motor joints held on the
    /// plans' angles).
    pub mode: Mode,
    /// Simulate until this long after t_f, s.
    pub watch: f64,
    /// Hold every replan within these motor torques (N m, per motor), at their true extrema: a
    /// replan whose horizon would need more is stretched to the shortest time within them.
    /// [`open_loop_peaks`] gives the open-loop law's.
    pub torque_cap: Option<Vec<f64>>,
    /// Replan from the bare measured state ([`Start::State`]: the derivatives it leaves free
    /// restart at zero on every replan) instead of continuing them from the plan being followed
    /// ([`Start::Measured`]); above the law's least degree the loop then diverges (for
    /// comparison).
    pub restart_free: bool,
}

/// What a feedback run did.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackRun {
    /// Sample times, s (the plant's, every 1 ms).
    pub t: Vec<f64>,
    /// The plant's joint angles at those times.
    pub q: Vec<Vec<f64>>,
    /// The motor torques applied (in position mode, the ones the plant needed).
    pub tau: Vec<Vec<f64>>,
    /// Replans made.
    pub replans: usize,
}

impl FeedbackRun {
    /// The largest passive deflection (rad) from `from` s on, and the largest distance of the
    /// motor joints from `target` (rad).
    pub fn residual(&self, from: f64, target: &[f64]) -> (f64, f64) {
        let m = self.tau.first().map_or(0, Vec::len);
        let mut passive: f64 = 0.0;
        let mut motor: f64 = 0.0;
        for (t, q) in self.t.iter().zip(&self.q) {
            if *t < from {
                continue;
            }
            for (j, v) in q.iter().enumerate() {
                if j >= m {
                    passive = passive.max(v.abs());
                } else {
                    motor = motor.max((v - target[j]).abs());
                }
            }
        }
        (passive, motor)
    }

    /// The largest |motor torque|, N m.
    pub fn peak_torque(&self) -> f64 {
        self.tau
            .iter()
            .flatten()
            .fold(0.0, |a: f64, x| a.max(x.abs()))
    }
}

/// The open-loop law's peak torque of each motor (N m, at the true extrema) from rest at `start`
/// to `target` in `tf`: the budget [`Feedback::torque_cap`] holds the replans to.
///
/// # Errors
/// [`RunError::Online`].
pub fn open_loop_peaks(
    planner: &mut dyn Planner<'_>,
    start: &[f64],
    target: &[f64],
    tf: f64,
) -> Result<Vec<f64>, RunError> {
    let (n, m) = planner.sizes();
    let tau = planner.torques_for(start, &vec![0.0; n], &vec![0.0; m]);
    let s = DynStart::State {
        q: start,
        qd: &vec![0.0; n],
        tau: &tau,
    };
    let e = |error| RunError::Online { t: 0.0, error };
    planner.replan(s, target, tf).map_err(e)?;
    let loose: Vec<MotorLimit> = (0..m)
        .map(|_| MotorLimit {
            max_torque: Some(f64::MAX),
            max_speed: None,
        })
        .collect();
    Ok(planner.usage(&loose).map_err(e)?.2)
}

/// A small deterministic normal generator (splitmix64 and Box-Muller).
struct Noise(u64);

impl Noise {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (a, b) = (self.unit(), self.unit());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// The plant of a feedback run: the independent Newton-Euler model of `robot`'s arm, each
/// stiffness times `1 + k_error`.
fn perturbed_plant<R: FlatRobot + ?Sized>(
    robot: &R,
    k_error: f64,
) -> Result<ReferenceRobot, RunError> {
    let spec = robot.spec();
    let passive: Vec<PassiveJoint> = spec
        .passive
        .iter()
        .map(|pj| PassiveJoint {
            stiffness: pj.stiffness * (1.0 + k_error),
            ..*pj
        })
        .collect();
    ReferenceRobot::new(&crate::Spec {
        passive: &passive,
        ..spec
    })
    .map_err(|e| RunError::Event(format!("the plant: {e}")))
}

/// The angles the loop reads: with noise; in position mode the motor joints are where the
/// servo holds them, on the reference, and only the passive encoders are read.
fn measure(q: &[f64], run: &Feedback, m: usize, noise: &mut Noise) -> Vec<f64> {
    q.iter()
        .enumerate()
        .map(|(j, v)| {
            let e = run.noise * noise.normal();
            if run.mode == Mode::Position && j < m {
                *v
            } else {
                v + e
            }
        })
        .collect()
}

/// One replan of the loop at `t` from the measured `q`, `qd` and the torque now, `since` s into
/// the running plan (`None` before the first): over `max(t_f - t, horizon)`, held within the
/// torque cap (stretched to the shortest time within it; where the state itself is beyond it,
/// the horizon).
#[allow(clippy::too_many_arguments)]
fn replan_step(
    planner: &mut dyn Planner<'_>,
    run: &Feedback,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    since: Option<f64>,
    t: f64,
) -> Result<(), RunError> {
    let e = |error| RunError::Online { t, error };
    let state = match since {
        Some(s) if !run.restart_free => DynStart::Measured { q, qd, tau, t: s },
        _ => DynStart::State { q, qd, tau },
    };
    let horizon = (run.tf - t).max(run.horizon);
    let Some(cap) = &run.torque_cap else {
        return planner.replan(state, &run.target, horizon).map_err(e);
    };
    let limits: Vec<MotorLimit> = cap
        .iter()
        .map(|&c| MotorLimit {
            max_torque: Some(c),
            max_speed: None,
        })
        .collect();
    // Tried on a copy: the stretched replan must continue the same running plan.
    let mut trial = planner.boxed_clone();
    trial.replan(state, &run.target, horizon).map_err(e)?;
    let (ratio, _, _) = trial.usage(&limits).map_err(e)?;
    if ratio > 1.0 && planner.replan_min_time(state, &run.target, &limits).is_ok() {
        return Ok(());
    }
    planner.replan(state, &run.target, horizon).map_err(e)
}

/// Feedback by replanning: the plant (the independent Newton-Euler model of `robot`'s arm, each
/// stiffness times `1 + k_error`) is measured every `every` seconds (angles with noise), and the
/// planner (the model's) replans from that state to the target over `max(t_f - t, horizon)`
/// (what the state leaves free continued from the plan it follows, unless
/// [`Feedback::restart_free`]); between replans the plant gets the latest plan's torques (torque
/// mode) or follows its motor joints exactly (position mode, ideal position control).
///
/// # Errors
/// [`RunError::Online`] when a replan fails, [`RunError::Sim`].
pub fn feedback<R: FlatRobot + ?Sized>(
    robot: &R,
    planner: &mut dyn Planner<'_>,
    run: &Feedback,
) -> Result<FeedbackRun, RunError> {
    let (n, m) = (robot.spec().dof(), robot.spec().motors());
    let plant = perturbed_plant(robot, run.k_error)?;
    let end = run.tf + run.watch;
    let every = run.every.clamp(MIN_DURATION, MAX_DURATION);
    let mut noise = Noise(run.seed);
    let (mut q, mut qd) = (run.start.clone(), vec![0.0; n]);
    let mut tau_now = planner.torques_for(&q, &qd, &vec![0.0; m]);
    let mut out = FeedbackRun {
        t: Vec::new(),
        q: Vec::new(),
        tau: Vec::new(),
        replans: 0,
    };
    let (mut t, mut since) = (0.0, None);
    while t < end - 1e-12 {
        let measured = measure(&q, run, m, &mut noise);
        replan_step(planner, run, &measured, &qd, &tau_now, since, t)?;
        out.replans += 1;
        let step = every.min(end - t);
        let last = follow(
            &plant,
            planner,
            run.mode,
            (&q, &qd),
            step,
            t + step < end - 1e-12,
        )?;
        for (s, (qs, taus)) in last.record {
            out.t.push(t + s);
            out.q.push(qs);
            out.tau.push(taus);
        }
        (q, qd) = (last.q, last.qd);
        tau_now = torque_now(planner, run.mode, &q, &qd, step, n, m);
        since = Some(step);
        t += step;
    }
    Ok(out)
}

/// One recorded sample: its time in the chunk, the plant's angles and the torques applied.
type Recorded = (f64, (Vec<f64>, Vec<f64>));

/// What [`follow`] gives: the samples to record, and the state at the chunk's end.
struct Chunk {
    record: Vec<Recorded>,
    q: Vec<f64>,
    qd: Vec<f64>,
}

/// The plant from `(q, qd)` over `step` s of the planner's plan: its torques (torque mode) or
/// its motor joints (position mode). The chunk's last sample is recorded only at the run's end
/// (`more`: the next chunk records it).
fn follow(
    plant: &ReferenceRobot,
    planner: &dyn Planner<'_>,
    mode: Mode,
    (q, qd): (&[f64], &[f64]),
    step: f64,
    more: bool,
) -> Result<Chunk, RunError> {
    let (n, m) = planner.sizes();
    let options = SimOptions::default();
    let local = |s: f64, tau: &mut [f64], a: &mut [f64], b: &mut [f64], c: &mut [f64]| {
        if planner.sample(s, tau, a, b, c).is_err() {
            tau.fill(f64::NAN);
            a.fill(f64::NAN);
        }
    };
    let traj = match mode {
        Mode::Torque => {
            let input = |s: f64, tau: &mut [f64]| {
                let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                local(s, tau, &mut a, &mut b, &mut c);
            };
            simulate(plant, &input, q, qd, step, &options)?
        }
        Mode::Position => {
            let reference = |s: f64, qm: &mut [f64], qdm: &mut [f64], qddm: &mut [f64]| {
                let mut tau = vec![0.0; m];
                let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                local(s, &mut tau, &mut a, &mut b, &mut c);
                qm.copy_from_slice(&a[..m]);
                qdm.copy_from_slice(&b[..m]);
                qddm.copy_from_slice(&c[..m]);
            };
            simulate_prescribed(plant, &reference, &q[m..], &qd[m..], step, &options)?
        }
    };
    let record = traj
        .samples
        .iter()
        .take_while(|s| !(s.t >= step - 1e-12 && more))
        .map(|s| (s.t, (s.q.clone(), s.tau.clone())))
        .collect();
    let last = traj.samples.last().expect("a sample at the chunk's end");
    Ok(Chunk {
        record,
        q: last.q.clone(),
        qd: last.qd.clone(),
    })
}

/// The torque now, `step` s into the plan: the plan's (torque mode), or what realises its
/// acceleration (position mode), as the model sees it.
fn torque_now(
    planner: &dyn Planner<'_>,
    mode: Mode,
    q: &[f64],
    qd: &[f64],
    step: f64,
    n: usize,
    m: usize,
) -> Vec<f64> {
    let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut tau = vec![0.0; m];
    if planner
        .sample(step, &mut tau, &mut a, &mut b, &mut c)
        .is_err()
    {
        tau.fill(f64::NAN);
    }
    match mode {
        Mode::Torque => tau,
        Mode::Position => planner.torques_for(q, qd, &c[..m]),
    }
}

/// One feedback run's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackFigures {
    /// The plant's stiffness error.
    pub k_error: f64,
    /// Replan interval, s.
    pub every: f64,
    /// Encoder noise, rad.
    pub noise: f64,
    /// The mode.
    pub mode: Mode,
    /// The largest passive deflection from t_f + 1 s on, rad (`None`: a replan failed, the loop
    /// diverged beyond the model's range).
    pub residual: Option<f64>,
    /// The largest motor torque, N m.
    pub peak_torque: f64,
}

/// The figures of feedback by replanning on one motion (docs/results.md, "Feedback by
/// replanning"): the cases of docs/results.md, the rate it needs, where it stops converging.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackStudy {
    /// The open-loop law's peak torque per motor, N m (the replans are held within it).
    pub open_loop_peak: Vec<f64>,
    /// Open loop (one plan at 0, no replans), for each of the stiffness errors studied, in
    /// torque and in position mode (whose torques are the plant's, so they depend on its
    /// stiffness).
    pub open_loop: Vec<FeedbackFigures>,
    /// The cases: k +10 %, -10 %, +20 %, without and with the noise, in torque and in
    /// position mode, at the base rate.
    pub cases: Vec<FeedbackFigures>,
    /// The three stiffness errors at each replan interval (torque mode, no noise).
    pub rates: Vec<FeedbackFigures>,
    /// Stiffness errors from -60 % to +100 % at the base rate (torque mode, no noise).
    pub k_errors: Vec<FeedbackFigures>,
}

impl FeedbackStudy {
    /// The slowest replan interval at which all three of the cases of docs/results.md leave at most
    /// `tolerance` (rad) within the open-loop law's peak torque, s.
    pub fn slowest_rate(&self, tolerance: f64) -> Option<f64> {
        let peak = self.open_loop_peak.iter().fold(0.0f64, |a, x| a.max(*x));
        let mut everies: Vec<f64> = self.rates.iter().map(|f| f.every).collect();
        everies.dedup();
        everies
            .into_iter()
            .filter(|&e| {
                self.rates
                    .iter()
                    .filter(|f| f.every == e)
                    .all(|f| f.residual.is_some_and(|r| r <= tolerance) && f.peak_torque <= peak)
            })
            .fold(None, |a: Option<f64>, e| Some(a.map_or(e, |x| x.max(e))))
    }

    /// The largest stiffness errors, below and above the model's, within which every error of
    /// the sweep leaves at most `tolerance` (rad).
    pub fn k_range(&self, tolerance: f64) -> (f64, f64) {
        let ok = |f: &FeedbackFigures| f.residual.is_some_and(|r| r <= tolerance);
        let mut low = 0.0f64;
        let mut high = 0.0f64;
        let mut sorted = self.k_errors.clone();
        sorted.sort_by(|a, b| a.k_error.total_cmp(&b.k_error));
        for f in sorted.iter().filter(|f| f.k_error >= 0.0) {
            if !ok(f) {
                break;
            }
            high = f.k_error;
        }
        for f in sorted.iter().rev().filter(|f| f.k_error <= 0.0) {
            if !ok(f) {
                break;
            }
            low = f.k_error;
        }
        (low, high)
    }
}

/// The [`FeedbackStudy`] of `base`'s motion on `robot` with `planner` (the studied one: the 2-DOF,
/// 0 -> 180 deg in 1 s, every 20 ms, 0.01 deg of noise).
///
/// # Errors
/// [`RunError::Online`] when the open-loop plan cannot be made.
pub fn study<R: FlatRobot + ?Sized>(
    robot: &R,
    planner: &mut dyn Planner<'_>,
    base: &Feedback,
    noise: f64,
) -> Result<FeedbackStudy, RunError> {
    let peaks = open_loop_peaks(planner, &base.start, &base.target, base.tf)?;
    let mut one = |k_error: f64, every: f64, noise: f64, mode: Mode, cap: bool| {
        let run = Feedback {
            k_error,
            every,
            noise,
            mode,
            torque_cap: cap.then(|| peaks.clone()),
            ..base.clone()
        };
        let r = feedback(robot, planner, &run);
        FeedbackFigures {
            k_error,
            every,
            noise,
            mode,
            residual: r
                .as_ref()
                .ok()
                .map(|r| r.residual(base.tf + 1.0, &base.target).0),
            peak_torque: r.as_ref().map_or(f64::NAN, FeedbackRun::peak_torque),
        }
    };
    let errors = [0.1, -0.1, 0.2];
    let mut open_loop = Vec::new();
    for mode in [Mode::Torque, Mode::Position] {
        for &e in &errors {
            open_loop.push(one(e, base.tf + base.watch, 0.0, mode, false));
        }
    }
    let mut cases = Vec::new();
    for mode in [Mode::Torque, Mode::Position] {
        for n in [0.0, noise] {
            for &e in &errors {
                cases.push(one(e, base.every, n, mode, true));
            }
        }
    }
    let mut rates = Vec::new();
    for every in [0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5] {
        for &e in &errors {
            rates.push(one(e, every, 0.0, Mode::Torque, true));
        }
    }
    let k_errors = (-6..=10)
        .map(|i| one(f64::from(i) * 0.1, base.every, 0.0, Mode::Torque, true))
        .collect();
    Ok(FeedbackStudy {
        open_loop_peak: peaks,
        open_loop,
        cases,
        rates,
        k_errors,
    })
}
