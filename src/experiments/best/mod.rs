//! The fastest motion that settles on the real arm: which law, and which motion time, for the
//! motors' limits, the springs' range and how well the springs and dampers are known.
//!
//! A [`Requirement`] says what the arm allows and what "settled" means; [`choose`] tries every
//! candidate law in the actuation mode (the exact law, and the robust laws of order 2 to
//! [`MAX_ROBUSTNESS`]), each at its minimum degree, and gives for each the shortest motion time
//! that
//! - the limits allow: every motor's torque and speed within its limits at their true extrema,
//!   as [`Job::min_time`] finds it;
//! - the deflection allows: every passive joint's planned `|q_j|` within its `max_deflection`;
//! - robustness allows: for every `k` and `c` in the uncertainty box, the residual after `t_f` is
//!   at most the tolerance;
//!
//! and the shortest time that meets all three. The fastest of those is the [`Choice`].
//!
//! How the robustness is judged:
//! - **Screen on the linear tail** ([`linear`]): the balanced tail is a linear system driven by
//!   the last motor alone, so the residual of any true `k`, `c` is that of the tail's linear
//!   model under the planned input. It is cheap: the input is sampled once per motion time and
//!   shared by every point of the box.
//! - **The worst case over the box** is found on a grid (corners first: a time that fails is
//!   usually rejected by the first), then refined around the worst grid point by golden-section
//!   searches along `k` and along `c`.
//! - **The residual is not monotone in `t_f`** (a motion time can fall between the zeros of the
//!   residual of one stiffness and not another), so the times are scanned upward in small
//!   geometric steps until one passes, and only then bisected against the last that failed.
//! - **Confirmed on the full nonlinear model**: the chosen time of every law is simulated on a
//!   finer grid of the box plus the worst point of the screen ([`sweep::residual_with`]). If the
//!   confirmation exceeds the tolerance, the time grows by [`CONFIRM_STEP`] until it does not.

#[cfg(feature = "optimise")]
pub mod limit;
pub mod linear;
pub mod race;

use flatarm_core::WrongLength;
use std::fmt;

use rayon::prelude::*;

use crate::experiments::job::{Drive, Job};
use crate::experiments::sweep::{self, Command, Progress, SweepError, SweepOptions, Trial};
use crate::motion::laws::{self, Law, LawError, Mode};
use crate::motion::limits::{LimitError, Usage};
use crate::motion::plan::MAX_DURATION;
#[cfg(feature = "optimise")]
use crate::motion::simulate::{AfterEnd, SampledProfile};
use crate::{FlatRobot, MotorLimit, PassiveJoint, Settle, Uncertainty};
use flatarm_core::law::MAX_ROBUSTNESS;
use flatarm_core::rules::{self, ParamError};

pub use linear::BoxPoint;
use linear::{LinearTail, TailInput};

/// The ratio between two motion times of the robustness scan (3 %).
pub const SCAN_STEP: f64 = 1.03;

/// Bisection stops when the bracket is narrower than this, relative (0.05 %).
pub const TIME_TOLERANCE: f64 = 5e-4;

/// The ratio by which a time grows when its nonlinear confirmation fails (0.5 %).
pub const CONFIRM_STEP: f64 = 1.005;

/// How many times a candidate's time may grow before the confirmation gives up.
const CONFIRM_TRIES: usize = 40;

/// The race's scans of a shaped motion go up to this many times their start.
const SCAN_SPAN_RACE: f64 = 20.0;

/// The robustness scan goes up to this many times its starting time (and never beyond
/// [`MAX_DURATION`]).
const SCAN_SPAN: f64 = 60.0;

/// What the arm allows and what "settled" means.
#[derive(Clone, Debug, PartialEq)]
pub struct Requirement {
    /// Each motor's limits (joints `1 ..= n-p`).
    pub limits: Vec<MotorLimit>,
    /// Each passive joint's range, rad (`None`: no bound).
    pub max_deflection: Vec<Option<f64>>,
    /// Each passive joint's bands of `k` and `c`.
    pub uncertainty: Vec<Uncertainty>,
    /// The largest deviation allowed after `t_f`.
    pub settle: Settle,
    /// How the motors are driven: the planned torques (torque mode) or ideal position control
    /// along the planned motor angles (position mode).
    pub mode: Mode,
}

/// Why no motion could be chosen.
#[derive(Debug, thiserror::Error)]
pub enum BestError {
    /// A value of the requirement breaks flatarm's rules.
    #[error("{0}")]
    Param(#[from] ParamError),
    /// The requirement's lists do not fit the arm.
    #[error(transparent)]
    Length(#[from] WrongLength),
    /// The motion itself cannot be planned.
    #[error(transparent)]
    Law(#[from] LawError),
    /// The motor limits could not be checked.
    #[error(transparent)]
    Limits(#[from] LimitError),
    /// A shaper or a rigid motion could not be built.
    #[error(transparent)]
    Shaping(#[from] crate::experiments::shaping::ShapingError),
    /// A computation does not apply to this arm or requirement.
    #[error("{0}")]
    NotApplicable(String),
    /// A confirmation run failed.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// No law meets the requirement.
    #[error("no law meets the requirement: {reasons}; closest: {closest}")]
    CannotMeet {
        /// Each candidate's reason.
        reasons: String,
        /// What comes closest.
        closest: String,
        /// Every candidate, for the decision table.
        candidates: Vec<Candidate>,
    },
}

/// The shortest time one requirement allows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// The requirement does not bound the time (no limit, no range given).
    Free,
    /// The shortest time, s.
    At(f64),
    /// No time up to the given one (s) meets it.
    Never(f64),
}

impl Bound {
    /// The time, where there is one.
    pub fn time(self) -> Option<f64> {
        match self {
            Bound::At(t) => Some(t),
            _ => None,
        }
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Bound::Free => f.write_str("-"),
            Bound::At(t) => write!(f, "{t:.4} s"),
            Bound::Never(t) => write!(f, "none up to {t:.4} s"),
        }
    }
}

/// The largest residual over the box and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Worst {
    /// rad of the worst passive joint, or m of the end effector, as the requirement's
    /// [`Settle`] says.
    pub residual: f64,
    /// Where in the box.
    pub at: BoxPoint,
}

/// One candidate law and what it can do.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The law.
    pub law: Law,
    /// Its flat output's degree (the law's minimum).
    pub degree: usize,
    /// The shortest time the motor limits allow.
    pub limits: Bound,
    /// The shortest time the passive joints' ranges allow.
    pub deflection: Bound,
    /// The shortest time the robustness allows (the first that the scan finds).
    pub robustness: Bound,
    /// The shortest time that meets all three; `None` when there is none.
    pub tf: Option<f64>,
    /// The motors' peaks at `tf`.
    pub usage: Option<Usage>,
    /// Each passive joint's largest planned `|q_j|` at `tf`, rad.
    pub peak_deflection: Vec<f64>,
    /// The worst residual over the box at `tf` on the linear tail (the screen).
    pub screened: Option<Worst>,
    /// The worst residual over the box at `tf` on the full nonlinear model (the confirmation).
    pub confirmed: Option<Worst>,
}

/// Every candidate, and the fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The requirement.
    pub requirement: Requirement,
    /// The candidates, in order of robustness.
    pub candidates: Vec<Candidate>,
    /// The index of the fastest law in [`Choice::candidates`].
    pub chosen: usize,
    /// The job of the chosen law.
    pub job: Job,
    /// A continuous torque, optimised beyond the laws' minimum-degree polynomials, that meets
    /// the requirement sooner than the fastest law (see `optimise`, with the `optimise`
    /// feature); `None` where it is not computed (an arm whose tail and torques are not linear,
    /// or without the feature) or not faster.
    #[cfg(feature = "optimise")]
    pub optimised: Option<Optimised>,
}

/// The optimised torque of a choice, and how it did on the full nonlinear model.
#[cfg(feature = "optimise")]
#[derive(Clone, Debug, PartialEq)]
pub struct Optimised {
    /// The torque, linear between knots (a drive replays its knots exactly).
    pub command: limit::Limit,
    /// Its worst residual over the box on the full nonlinear model.
    pub confirmed: Worst,
}

impl Choice {
    /// The chosen candidate.
    pub fn best(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }
}

impl Requirement {
    /// Checks the requirement against the arm `spec` by flatarm's rules.
    ///
    /// # Errors
    /// [`BestError::Length`] for lists that do not fit the arm, [`BestError::Param`] for a value
    /// out of range.
    pub fn check(&self, spec: &crate::Spec) -> Result<(), BestError> {
        let (m, p) = (spec.motors(), spec.passive_count());
        for (what, expected, found) in [
            ("the motor limits", m, self.limits.len()),
            ("max_deflection", p, self.max_deflection.len()),
            ("the uncertainty", p, self.uncertainty.len()),
        ] {
            flatarm_core::check_len(what, expected, found)?;
        }
        for (i, l) in self.limits.iter().enumerate() {
            if let Some(e) = rules::motor_violations(i + 1, l).next() {
                return Err(e.into());
            }
        }
        for (i, (d, u)) in self
            .max_deflection
            .iter()
            .zip(&self.uncertainty)
            .enumerate()
        {
            let joint = m + i + 1;
            if let Some(d) = d {
                rules::Field::MaxDeflection.check(rules::Item::Joint(joint), *d)?;
            }
            if let Some(e) = rules::uncertainty_violations(joint, u).next() {
                return Err(e.into());
            }
        }
        match rules::settle_violation(&self.settle) {
            Some(e) => Err(e.into()),
            None => Ok(()),
        }
    }

    /// The tolerance, in the unit of [`Settle`].
    pub fn tolerance(&self) -> f64 {
        match self.settle {
            Settle::Passive(t) | Settle::Tip(t) => t,
        }
    }

    /// The candidate laws in the mode: the exact law and the robust ones.
    pub fn laws(&self) -> Vec<Law> {
        std::iter::once(Law::Exact)
            .chain((2..=MAX_ROBUSTNESS).filter_map(|r| Law::robust(r, self.mode).ok()))
            .collect()
    }

    /// The points of the box on a grid of `nk` stiffnesses and `nc` dampings (one where no joint
    /// has a band), the corners first.
    fn grid(&self, nk: usize, nc: usize) -> Vec<BoxPoint> {
        let any = |f: fn(&Uncertainty) -> f64| self.uncertainty.iter().any(|u| f(u) > 0.0);
        let axis = |n: usize, used: bool| -> Vec<f64> {
            if !used || n < 2 {
                return vec![0.0];
            }
            let mut v: Vec<f64> = (0..n)
                .map(|i| -1.0 + 2.0 * i as f64 / (n - 1) as f64)
                .collect();
            // The ends first.
            v.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
            v
        };
        let ks = axis(nk, any(|u| u.stiffness));
        let cs = axis(nc, any(|u| u.damping));
        let mut points: Vec<BoxPoint> = ks
            .iter()
            .flat_map(|&k| cs.iter().map(move |&c| BoxPoint { k, c }))
            .collect();
        points.sort_by(|a, b| (b.k.abs() + b.c.abs()).total_cmp(&(a.k.abs() + a.c.abs())));
        points
    }

    /// The arm's passive joints at `point` of the box.
    fn passive_at(&self, nominal: &[PassiveJoint], point: BoxPoint) -> Vec<PassiveJoint> {
        nominal
            .iter()
            .zip(&self.uncertainty)
            .map(|(pj, u)| {
                let (ek, ec) = point.errors(u);
                PassiveJoint {
                    stiffness: pj.stiffness * (1.0 + ek),
                    damping: pj.damping * (1.0 + ec),
                    ..*pj
                }
            })
            .collect()
    }
}

/// One motion time of one law, evaluated.
struct Evaluation {
    input: TailInput,
    /// Whether the deflection is within every range.
    deflection_ok: bool,
}

/// One law's search (and the race's judge of any other command).
pub(crate) struct Search<'a, R: ?Sized> {
    pub(crate) robot: &'a R,
    pub(crate) job: Job,
    pub(crate) requirement: &'a Requirement,
    pub(crate) tail: LinearTail,
}

impl<R: FlatRobot + Sync + ?Sized> Search<'_, R> {
    fn eval(&self, tf: f64) -> Result<Evaluation, LawError> {
        let motion = self.job.retimed(tf).law_motion(self.robot)?;
        let input = TailInput::of(&motion, self.requirement.mode);
        let deflection_ok = input
            .deflection
            .iter()
            .zip(&self.requirement.max_deflection)
            .all(|(d, max)| max.is_none_or(|m| *d <= m));
        Ok(Evaluation {
            input,
            deflection_ok,
        })
    }

    /// Whether every point of the coarse grid is within the tolerance (stops at the first that
    /// is not).
    fn robust(&self, e: &Evaluation) -> bool {
        self.robust_input(&e.input)
    }

    /// As [`Search::robust`], for any tail input.
    pub(crate) fn robust_input(&self, input: &TailInput) -> bool {
        let tol = self.requirement.tolerance();
        self.requirement
            .grid(5, 3)
            .into_iter()
            .all(|p| self.tail.residual(input, p) <= tol)
    }

    fn limits_ok(&self, tf: f64) -> Result<bool, BestError> {
        if !self.requirement.limits.iter().any(MotorLimit::is_limited) {
            return Ok(true);
        }
        let motion = self.job.retimed(tf).law_motion(self.robot)?;
        let usage = Usage::of(&motion)?;
        Ok(usage
            .binding(&self.requirement.limits)
            .is_none_or(|b| b.ratio() <= 1.0))
    }

    /// The shortest time the motor limits allow.
    fn limits_bound(&self) -> Result<Bound, BestError> {
        if !self.requirement.limits.iter().any(MotorLimit::is_limited) {
            return Ok(Bound::Free);
        }
        match self.job.min_time(self.robot, &self.requirement.limits) {
            Ok(m) => Ok(Bound::At(m.tf)),
            Err(LimitError::Infeasible(_)) => Ok(Bound::Never(MAX_DURATION)),
            Err(e) => Err(e.into()),
        }
    }

    /// The shortest time the ranges allow: the deflection falls as the motion slows (as
    /// `1/t_f^2` for the exact law), so a bracket and a bisection find it.
    fn deflection_bound(&self, from: f64) -> Result<Bound, BestError> {
        if self.requirement.max_deflection.iter().all(Option::is_none) {
            return Ok(Bound::Free);
        }
        let ok = |t: f64| -> Result<bool, LawError> { Ok(self.eval(t)?.deflection_ok) };
        let (lo, hi) = if ok(from)? {
            let mut hi = from;
            loop {
                let lo = (hi / 2.0).max(crate::motion::plan::MIN_DURATION);
                if lo == hi || !ok(lo)? {
                    break (lo, hi);
                }
                hi = lo;
            }
        } else {
            let mut lo = from;
            loop {
                if lo >= MAX_DURATION {
                    return Ok(Bound::Never(MAX_DURATION));
                }
                let hi = (lo * 2.0).min(MAX_DURATION);
                if ok(hi)? {
                    break (lo, hi);
                }
                lo = hi;
            }
        };
        bisect(lo, hi, |t| Ok(ok(t)?))
    }

    /// The shortest time from `from` up that `pass` accepts: scanned in steps of [`SCAN_STEP`]
    /// up to `until`, then bisected against the last time that failed.
    pub(crate) fn scan(
        &self,
        from: f64,
        until: f64,
        pass: impl Fn(f64) -> Result<bool, BestError>,
    ) -> Result<Bound, BestError> {
        if pass(from)? {
            return Ok(Bound::At(from));
        }
        let mut lo = from;
        let hi = loop {
            if lo >= until {
                return Ok(Bound::Never(until));
            }
            let next = (lo * SCAN_STEP).min(until);
            if pass(next)? {
                break next;
            }
            lo = next;
        };
        bisect(lo, hi, pass)
    }

    /// The worst point of the box on the linear tail: a 9 x 5 grid, then golden-section searches
    /// along `k` and `c` around the worst grid point.
    pub(crate) fn refined_worst(&self, input: &TailInput) -> Worst {
        let f = |p: BoxPoint| self.tail.residual(input, p);
        let mut worst = self
            .requirement
            .grid(9, 5)
            .into_iter()
            .map(|p| Worst {
                residual: f(p),
                at: p,
            })
            .fold(None, |w: Option<Worst>, x| match w {
                Some(w) if w.residual >= x.residual => Some(w),
                _ => Some(x),
            })
            .expect("the grid has at least the nominal point");
        let golden = |worst: &mut Worst, along_k: bool, step: f64| {
            let centre = if along_k { worst.at.k } else { worst.at.c };
            let (mut a, mut b) = ((centre - step).max(-1.0), (centre + step).min(1.0));
            let at = |x: f64| {
                if along_k {
                    BoxPoint { k: x, ..worst.at }
                } else {
                    BoxPoint { c: x, ..worst.at }
                }
            };
            let r = 0.618_033_988_749_895;
            for _ in 0..12 {
                let (x1, x2) = (b - r * (b - a), a + r * (b - a));
                if f(at(x1)) > f(at(x2)) {
                    b = x2;
                } else {
                    a = x1;
                }
            }
            let x = 0.5 * (a + b);
            let v = f(at(x));
            if v > worst.residual {
                *worst = Worst {
                    residual: v,
                    at: at(x),
                };
            }
        };
        if self
            .requirement
            .uncertainty
            .iter()
            .any(|u| u.stiffness > 0.0)
        {
            golden(&mut worst, true, 0.25);
        }
        if self.requirement.uncertainty.iter().any(|u| u.damping > 0.0) {
            golden(&mut worst, false, 0.5);
        }
        worst
    }

    /// The worst residual over a 5 x 3 grid of the box and `extra`, on the full nonlinear model.
    fn confirm(&self, tf: f64, extra: BoxPoint) -> Result<Worst, BestError> {
        let motion = self.job.retimed(tf).law_motion(self.robot)?;
        let command = match self.requirement.mode {
            Mode::Torque => Command::Torques(&motion),
            Mode::Position => Command::Positions(&motion),
        };
        self.confirm_command(command, tf, extra)
    }

    /// As [`Search::confirm`], for any command of the motors ending at `end_time`.
    pub(crate) fn confirm_command(
        &self,
        command: Command,
        end_time: f64,
        extra: BoxPoint,
    ) -> Result<Worst, BestError> {
        let trial = Trial {
            robot: self.robot,
            command,
            start: &self.job.start,
            target: &self.job.end,
            end_time,
            options: SweepOptions::default(),
        };
        let mut points = self.requirement.grid(5, 3);
        points.push(extra);
        let nominal = self.robot.spec().passive.to_vec();
        let runs: Vec<Result<f64, SweepError>> = points
            .par_iter()
            .map(|&p| {
                let r = sweep::residual_with(&trial, self.requirement.passive_at(&nominal, p))?;
                Ok(match self.requirement.settle {
                    Settle::Passive(_) => r.passive,
                    Settle::Tip(_) => r.tip_mm * 1e-3,
                })
            })
            .collect();
        let mut worst = Worst {
            residual: 0.0,
            at: BoxPoint::NOMINAL,
        };
        for (p, r) in points.into_iter().zip(runs) {
            let r = r?;
            if r > worst.residual {
                worst = Worst { residual: r, at: p };
            }
        }
        Ok(worst)
    }

    /// The whole search for this law.
    fn candidate(&self) -> Result<Candidate, BestError> {
        let law = self.job.law;
        let mut c = Candidate {
            law,
            degree: self.job.y1_degree(self.robot.spec().passive_count()),
            limits: self.limits_bound()?,
            deflection: Bound::Free,
            robustness: Bound::Free,
            tf: None,
            usage: None,
            peak_deflection: Vec::new(),
            screened: None,
            confirmed: None,
        };
        let guess = c.limits.time().unwrap_or(self.job.time);
        c.deflection = self.deflection_bound(guess)?;
        // Robustness alone, scanned from a quarter of the slowest mode's period.
        let from = (0.25 * self.tail.slowest_period()).max(crate::motion::plan::MIN_DURATION);
        let robust = |t: f64| Ok(self.robust(&self.eval(t)?));
        c.robustness = self.scan(from, (from * SCAN_SPAN).min(MAX_DURATION), robust)?;
        let bounds = [c.limits, c.deflection, c.robustness];
        if bounds.iter().any(|b| matches!(b, Bound::Never(_))) {
            return Ok(c);
        }
        let start = bounds
            .iter()
            .filter_map(|b| b.time())
            .fold(crate::motion::plan::MIN_DURATION, f64::max);
        let all = |t: f64| -> Result<bool, BestError> {
            let e = self.eval(t)?;
            Ok(e.deflection_ok && self.robust(&e) && self.limits_ok(t)?)
        };
        let Bound::At(mut tf) = self.scan(start, (start * SCAN_SPAN).min(MAX_DURATION), all)?
        else {
            return Ok(c);
        };
        let tol = self.requirement.tolerance();
        for _ in 0..CONFIRM_TRIES {
            let e = self.eval(tf)?;
            let screened = self.refined_worst(&e.input);
            if screened.residual <= tol && e.deflection_ok && self.limits_ok(tf)? {
                let confirmed = self.confirm(tf, screened.at)?;
                if confirmed.residual <= tol {
                    let motion = self.job.retimed(tf).law_motion(self.robot)?;
                    c.usage = Some(Usage::of(&motion)?);
                    c.peak_deflection = e.input.deflection.clone();
                    c.screened = Some(screened);
                    c.confirmed = Some(confirmed);
                    c.tf = Some(tf);
                    return Ok(c);
                }
            }
            tf *= CONFIRM_STEP;
        }
        Ok(c)
    }
}

/// The fastest motion of `job` (its start, end, via points and proximal degree; its law and time
/// are chosen) on `robot` that meets `requirement` (see the module's documentation). `progress`
/// is called with `(candidates done, candidates)`.
///
/// # Errors
/// [`BestError::Length`] and [`BestError::Param`] for a requirement that does not fit the arm or
/// breaks a rule, [`BestError::CannotMeet`] when no law meets it (with what comes closest), and
/// the errors of planning and simulation.
pub fn choose<R: FlatRobot + Sync + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    progress: Progress,
) -> Result<Choice, BestError> {
    let laws = requirement.laws();
    let candidates = candidates(robot, job, requirement, &laws, progress)?;
    let chosen = candidates
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.tf.map(|t| (i, t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i);
    let Some(chosen) = chosen else {
        return Err(cannot_meet(requirement, candidates));
    };
    let c = &candidates[chosen];
    let tf = c.tf.expect("the chosen candidate has a time");
    #[cfg(feature = "optimise")]
    let optimised = optimise(robot, job, requirement, tf)?;
    let job = Job {
        law: c.law,
        degree: Some(c.degree),
        drive: drive(requirement.mode),
        ..job.retimed(tf)
    };
    Ok(Choice {
        #[cfg(feature = "optimise")]
        optimised,
        requirement: requirement.clone(),
        candidates,
        chosen,
        job,
    })
}

/// The fastest continuous torque (linear between [`limit::OPTIMISED_INTERVALS`] knots) that meets the
/// requirement, when it is faster than `fastest` (s, the fastest law's time) and the arm's tail
/// and torques are linear ([`limit`]): beyond the minimum-degree polynomial, the free shape is
/// chosen by the conic program of the limit. Confirmed on the full nonlinear model over the box
/// (`None` if the confirmation exceeds the tolerance).
///
/// # Errors
/// The errors of the program's setup and of the confirmation runs.
#[cfg(feature = "optimise")]
pub fn optimise<R: FlatRobot + Sync + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    fastest: f64,
) -> Result<Option<Optimised>, BestError> {
    let shape = (limit::OPTIMISED_INTERVALS, limit::Shape::Ramps);
    let command = match limit::shortest(robot, job, requirement, shape, fastest) {
        Ok(c) => c,
        Err(BestError::NotApplicable(_)) => return Ok(None),
        Err(e) => return Err(e),
    };
    let modes = laws::modes(&robot.spec(), requirement.mode)?;
    let search = Search {
        robot,
        job: job.clone(),
        requirement,
        tail: LinearTail::new(robot, &requirement.uncertainty, requirement.settle, &modes)?,
    };
    if command.tf >= fastest {
        return Ok(None);
    }
    let Some((t, tau)) = command.knots() else {
        return Ok(None);
    };
    // The program sees a grid of the box: the linear screen finds the worst point between, and
    // the nonlinear confirmation runs there too.
    let p = robot.spec().passive_count();
    let screen = TailInput::sampled(requirement.mode, command.tf, p, &t, |s| {
        [command.torque(s), 0.0, 0.0]
    });
    let screened = search.refined_worst(&screen);
    if screened.residual > requirement.tolerance() {
        return Ok(None);
    }
    let input = SampledProfile::from_samples(t[1], &tau, AfterEnd::Zero)
        .map_err(|e| BestError::Sweep(SweepError::Sim(e)))?;
    let confirmed = search.confirm_command(Command::Torques(&input), command.tf, screened.at)?;
    // The program bounds the free oscillation's amplitude, which the residual never exceeds;
    // a confirmation above the tolerance would be the integration's, and then no claim is made.
    Ok((confirmed.residual <= requirement.tolerance()).then_some(Optimised { command, confirmed }))
}

/// How a job drives the motors in `mode`.
fn drive(mode: Mode) -> Drive {
    match mode {
        Mode::Torque => Drive::OpenLoop,
        Mode::Position => Drive::Prescribed,
    }
}

/// Every law of `laws` searched as [`choose`] searches its candidates (each at its minimum
/// degree), in parallel, in the order given.
///
/// # Errors
/// As [`choose`], but no law meeting the requirement is not an error here.
pub fn candidates<R: FlatRobot + Sync + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    laws: &[Law],
    progress: Progress,
) -> Result<Vec<Candidate>, BestError> {
    let spec = robot.spec();
    requirement.check(&spec)?;
    let modes = laws::modes(&spec, requirement.mode)?;
    let total = laws.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    progress(0, total);
    laws.par_iter()
        .map(|&law| {
            let job = Job {
                law,
                degree: Some(law.min_degree(spec.passive_count())),
                drive: drive(requirement.mode),
                ..job.clone()
            };
            let search = Search {
                robot,
                job,
                requirement,
                tail: LinearTail::new(robot, &requirement.uncertainty, requirement.settle, &modes)?,
            };
            let c = search.candidate();
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                total,
            );
            c
        })
        .collect()
}

/// The shortest time in `[lo, hi]` that `pass` accepts, `lo` failing and `hi` passing, by
/// geometric bisection to [`TIME_TOLERANCE`].
fn bisect(
    mut lo: f64,
    mut hi: f64,
    pass: impl Fn(f64) -> Result<bool, BestError>,
) -> Result<Bound, BestError> {
    while hi / lo - 1.0 > TIME_TOLERANCE {
        let mid = (lo * hi).sqrt();
        if pass(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Bound::At(hi))
}

/// The error when no candidate has a time: what each could not meet, and what comes closest.
fn cannot_meet(requirement: &Requirement, candidates: Vec<Candidate>) -> BestError {
    let reasons = candidates
        .iter()
        .map(|c| {
            let why = [
                ("the motor limits", c.limits),
                ("the deflection range", c.deflection),
                ("the settling tolerance over the uncertainty", c.robustness),
            ]
            .iter()
            .find_map(|(what, b)| match b {
                Bound::Never(t) => Some(format!("{what}: no motion time up to {t:.4} s")),
                _ => None,
            })
            .unwrap_or_else(|| "not all at once within the times scanned".into());
            format!("{}: {why}", c.law)
        })
        .collect::<Vec<_>>()
        .join("; ");
    let closest = candidates
        .iter()
        .filter_map(|c| c.robustness.time().map(|t| (c, t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or_else(
            || {
                format!(
                    "no law settles within {} over the uncertainty within the times scanned; \
                     allow a larger residual or a narrower uncertainty",
                    settle_text(requirement.settle)
                )
            },
            |(c, t)| {
                format!(
                    "{} settles within {} from {t:.4} s, but not within the limits and ranges \
                     at any time; relax the limit or range that its row names",
                    c.law,
                    settle_text(requirement.settle)
                )
            },
        );
    BestError::CannotMeet {
        reasons,
        closest,
        candidates,
    }
}

/// `0.1 deg` or `0.5 mm`.
pub fn settle_text(s: Settle) -> String {
    match s {
        Settle::Passive(r) => format!("{} deg", flatarm_core::rules::sig(r.to_degrees())),
        Settle::Tip(t) => format!("{} mm", flatarm_core::rules::sig(t * 1e3)),
    }
}

/// A motion time the arm can make: within the motor limits and the springs' ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Executable {
    /// The motion time, s.
    pub tf: f64,
    /// Whether the time asked for was too short, and this is the law's own shortest time within
    /// the limits and ranges instead.
    pub slowed: bool,
}

/// The time `job` (its law, its degree) can run at on `robot` within `limits` and the passive
/// joints' ranges `max_deflection` (rad): its own time where that fits, else the shortest time
/// that does (the longer of the shortest the limits allow and the shortest the ranges allow,
/// scanned upward where the two together need more).
///
/// # Errors
/// [`BestError::CannotMeet`] when no time up to [`MAX_DURATION`] fits, and the errors of
/// planning.
pub fn executable<R: FlatRobot + Sync + ?Sized>(
    robot: &R,
    job: &Job,
    limits: &[MotorLimit],
    max_deflection: &[Option<f64>],
) -> Result<Executable, BestError> {
    let p = robot.spec().passive_count();
    let requirement = Requirement {
        limits: limits.to_vec(),
        max_deflection: max_deflection.to_vec(),
        uncertainty: vec![Uncertainty::NONE; p],
        // Not used: only the limits and the ranges are asked of this motion.
        settle: Settle::Passive(f64::INFINITY),
        mode: Mode::Torque,
    };
    let modes = laws::modes(&robot.spec(), Mode::Torque)?;
    let search = Search {
        robot,
        job: job.clone(),
        requirement: &requirement,
        tail: LinearTail::new(robot, &requirement.uncertainty, requirement.settle, &modes)?,
    };
    let fits = |t: f64| -> Result<bool, BestError> {
        Ok(search.eval(t)?.deflection_ok && search.limits_ok(t)?)
    };
    if fits(job.time)? {
        return Ok(Executable {
            tf: job.time,
            slowed: false,
        });
    }
    let bounds = [search.limits_bound()?, search.deflection_bound(job.time)?];
    let never = |what: &str, b: &Bound| match b {
        Bound::Never(t) => Some(format!("{what}: no motion time up to {t:.4} s")),
        _ => None,
    };
    if let Some(why) =
        never("the motor limits", &bounds[0]).or_else(|| never("the deflection range", &bounds[1]))
    {
        return Err(BestError::CannotMeet {
            reasons: format!("{}: {why}", job.law),
            closest: "none".into(),
            candidates: Vec::new(),
        });
    }
    let start = bounds
        .iter()
        .filter_map(|b| b.time())
        .fold(job.time, f64::max);
    match search.scan(start, (start * SCAN_SPAN).min(MAX_DURATION), fits)? {
        Bound::At(tf) => Ok(Executable { tf, slowed: true }),
        _ => Err(BestError::CannotMeet {
            reasons: format!(
                "{}: the motor limits and the deflection range, not at once up to {:.4} s",
                job.law,
                start * SCAN_SPAN
            ),
            closest: "none".into(),
            candidates: Vec::new(),
        }),
    }
}
