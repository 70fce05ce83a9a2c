//! The race to a specification: every way of moving the arm, each stretched until it meets the
//! same [`Requirement`] under the same limits, and the total time it then takes.
//!
//! - **The flat laws** (exact, robust of order 2 to 5 in the mode) and **the paper's laws**
//!   (frictionless, first-order compensation), each at its minimum degree, searched as
//!   [`super::choose`] searches them; a law that meets the requirement at no time is "never".
//! - **The input shapers** ([`ShaperKind::ALL`], designed for the tail's nominal modes in the
//!   mode) applied to two rigid motions:
//!   - the time-optimal bang-coast-bang motion, whose acceleration is raised until the shaped
//!     rigid torque reaches a motor's torque limit (the speed is the motor's limit), and then
//!     lowered until the residual over the box is within the tolerance;
//!   - the smooth rest-to-rest polynomial of degree 7, stretched until its shaped torque is
//!     within the limits and its residual within the tolerance.
//!
//! - **The limit** where the arm's tail and torques are linear (one motor, one passive joint,
//!   torque mode): the shortest torque command of any shape (`super::limit`, with the
//!   `optimise` feature).
//!
//! A shaped motion is judged as the flat laws are: its limits on the rigid arm's inverse
//! dynamics (the torques that its command applies in torque mode), its residual on the tail's
//! linear model over the box, its final time confirmed on the full nonlinear model. The springs'
//! ranges are not asked of the shaped motions (a rigid plan has no planned deflection); the race
//! leaves them out for every method.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::linear::{LinearTail, TailInput};
use super::{BestError, CONFIRM_STEP, Candidate, Requirement, Search, Worst, candidates};
use crate::experiments::job::Job;
use crate::experiments::shaping::{RigidMotion, RigidTorques, Shaper, ShaperKind, ShapingError};
use crate::experiments::sweep::{Command, Progress};
use crate::motion::laws::{self, Law, Mode};
use crate::motion::simulate::{MotorReference, TorqueInput};
use crate::{FlatRobot, MotorLimit, Spec};

/// The degree of the smooth rigid polynomial (jerk zero at both ends, as industrial S-curves).
pub const RIGID_DEGREE: usize = 7;

/// Samples of a rigid command's torques and speeds for its limits.
const LIMIT_SAMPLES: usize = 2000;

/// The rigid motion a shaper is applied to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// Accelerate, coast, brake: the time-optimal rigid motion.
    BangCoastBang,
    /// The rest-to-rest polynomial of degree [`RIGID_DEGREE`].
    Polynomial,
}

/// One way of moving the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Entrant {
    /// A torque law on the flat outputs.
    Flat(Law),
    /// A rigid motion, shaped.
    Shaped(ShaperKind, Base),
}

impl std::fmt::Display for Entrant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Entrant::Flat(law) => write!(f, "{law}"),
            Entrant::Shaped(k, Base::BangCoastBang) => write!(f, "{k}, bang-coast-bang"),
            Entrant::Shaped(k, Base::Polynomial) => write!(f, "{k}, degree-7 polynomial"),
        }
    }
}

/// How one entrant did.
#[derive(Clone, Debug, PartialEq)]
pub struct Lap {
    /// The entrant.
    pub entrant: Entrant,
    /// Its shortest total time that meets the requirement, s (`None`: never).
    pub total: Option<f64>,
    /// Its largest motor torque at that time, N m.
    pub peak_torque: Option<f64>,
    /// Its worst residual over the box at that time, on the full nonlinear model.
    pub worst: Option<Worst>,
    /// A shaped motion's parameter at that time: the lead joint's acceleration of a
    /// bang-coast-bang (rad/s^2), the total time of a polynomial (s).
    pub parameter: Option<f64>,
    /// Why it never meets the requirement, if so.
    pub note: Option<String>,
}

/// Every entrant's lap.
#[derive(Clone, Debug, PartialEq)]
pub struct Race {
    /// The requirement every entrant meets.
    pub requirement: Requirement,
    /// The laps: the flat laws, then the paper's, then the shapers on each base.
    pub laps: Vec<Lap>,
    /// The shortest torque command of any shape that meets the requirement, where the arm's
    /// tail and torques are linear (one motor, one passive joint, torque mode; else `None`).
    #[cfg(feature = "optimise")]
    pub limit: Option<super::limit::Limit>,
}

impl Race {
    /// The fastest lap among those `keep` accepts.
    pub fn fastest(&self, keep: impl Fn(&Entrant) -> bool) -> Option<&Lap> {
        self.laps
            .iter()
            .filter(|l| keep(&l.entrant) && l.total.is_some())
            .min_by(|a, b| {
                a.total
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&b.total.unwrap_or(f64::INFINITY))
            })
    }

    /// The fastest flat law on the damped flat output (exact or robust).
    pub fn fastest_flat(&self) -> Option<&Lap> {
        self.fastest(|e| matches!(e, Entrant::Flat(l) if !l.plans_y1()))
    }

    /// The fastest shaped motion.
    pub fn fastest_shaped(&self) -> Option<&Lap> {
        self.fastest(|e| matches!(e, Entrant::Shaped(..)))
    }
}

/// The laws of the race in the mode: the exact and robust ones, then the paper's.
fn race_laws(requirement: &Requirement) -> Vec<Law> {
    let mut laws = requirement.laws();
    laws.extend([Law::Frictionless, Law::FirstOrder]);
    laws
}

/// Runs the race for `job`'s motion (its start and end; the race has no via points) on `robot`
/// under `requirement` (its ranges are not used; see the module's documentation). `progress` is
/// called with `(entrants done, entrants)`.
///
/// # Errors
/// As [`super::choose`]; [`BestError::Shaping`] for a mode that cannot be shaped.
pub fn race<R: FlatRobot + Sync + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    progress: Progress,
) -> Result<Race, BestError> {
    let requirement = Requirement {
        max_deflection: vec![None; requirement.max_deflection.len()],
        ..requirement.clone()
    };
    let job = Job {
        via: Vec::new(),
        ..job.clone()
    };
    let laws = race_laws(&requirement);
    let shaped = shaped_entrants();
    let total = laws.len() + shaped.len();
    let done = AtomicUsize::new(0);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    progress(0, total);
    let flat: Vec<Candidate> = candidates(robot, &job, &requirement, &laws, &|d, _| {
        if d > 0 {
            tick();
        }
    })?;
    let spec = robot.spec();
    let modes = laws::modes(&spec, requirement.mode)?;
    let search = Search {
        robot,
        job: job.clone(),
        requirement: &requirement,
        tail: LinearTail::new(robot, &requirement.uncertainty, requirement.settle, &modes)?,
    };
    let shaped_laps: Vec<Lap> = shaped
        .par_iter()
        .map(|&(kind, base)| {
            let lap = shaped_lap(&search, Shaper::for_modes(kind, &modes)?, kind, base);
            tick();
            lap
        })
        .collect::<Result<_, _>>()?;
    let mut laps: Vec<Lap> = flat.into_iter().map(flat_lap).collect();
    laps.extend(shaped_laps);
    #[cfg(feature = "optimise")]
    let limit = race_limit(robot, &job, &requirement, &laps)?;
    Ok(Race {
        requirement,
        laps,
        #[cfg(feature = "optimise")]
        limit,
    })
}

/// The shaped entrants: every shaper on each base.
fn shaped_entrants() -> Vec<(ShaperKind, Base)> {
    ShaperKind::ALL
        .iter()
        .flat_map(|&k| [(k, Base::BangCoastBang), (k, Base::Polynomial)])
        .collect()
}

/// A flat law's lap from its search.
fn flat_lap(c: Candidate) -> Lap {
    Lap {
        entrant: Entrant::Flat(c.law),
        total: c.tf,
        peak_torque: c
            .usage
            .as_ref()
            .map(|u| u.motors.iter().map(|m| m.torque.value).fold(0.0, f64::max)),
        worst: c.confirmed,
        parameter: None,
        note: c
            .tf
            .is_none()
            .then(|| format!("never (robustness allows {})", c.robustness)),
    }
}

/// The limit, searched below the fastest of `laps` (`None` when no lap finishes or the arm is
/// not of the kind the limit is computed for).
#[cfg(feature = "optimise")]
fn race_limit<R: FlatRobot + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    laps: &[Lap],
) -> Result<Option<super::limit::Limit>, BestError> {
    let fastest = laps
        .iter()
        .filter_map(|l| l.total)
        .fold(f64::INFINITY, f64::min);
    if !fastest.is_finite() {
        return Ok(None);
    }
    match super::limit::limit(robot, job, requirement, super::limit::INTERVALS, fastest) {
        Ok(l) => Ok(Some(l)),
        Err(BestError::NotApplicable(_)) => Ok(None),
        Err(e) => Err(e),
    }
}

/// The largest torque of each motor and the largest speed of each motor joint over `motion`,
/// sampled.
fn peaks(torques: &dyn TorqueInput, motion: &RigidMotion, motors: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut tau_peak, mut speed_peak) = (vec![0.0f64; motors], vec![0.0f64; motors]);
    let mut tau = vec![0.0; motors];
    for i in 0..=LIMIT_SAMPLES {
        let t = motion.total() * i as f64 / LIMIT_SAMPLES as f64;
        torques.torques(t, &mut tau);
        for j in 0..motors {
            tau_peak[j] = tau_peak[j].max(tau[j].abs());
            speed_peak[j] = speed_peak[j].max(motion.joint(j, t)[1].abs());
        }
    }
    (tau_peak, speed_peak)
}

fn within(limits: &[MotorLimit], (tau, speed): &(Vec<f64>, Vec<f64>)) -> bool {
    limits.iter().zip(tau.iter().zip(speed)).all(|(l, (t, s))| {
        l.max_torque.is_none_or(|m| *t <= m) && l.max_speed.is_none_or(|m| *s <= m * (1.0 + 1e-9))
    })
}

/// A shaped command at one value of its parameter, judged.
struct Judged {
    /// Within every motor's limits.
    within: bool,
    /// Its largest motor torque, N m.
    peak: f64,
    /// What drives the tail.
    input: TailInput,
    /// Its total time, s.
    total: f64,
}

/// The fastest shaped motion of `kind` on `base` that meets the search's requirement.
fn shaped_lap<R: FlatRobot + Sync + ?Sized>(
    search: &Search<'_, R>,
    shaper: Shaper,
    kind: ShaperKind,
    base: Base,
) -> Result<Lap, BestError> {
    let run = ShapedRun::new(search, shaper, kind, base);
    let Some((first, param)) = run.scan_start()? else {
        return Ok(
            run.never("the bang-coast-bang needs a torque limit to set its acceleration".into())
        );
    };
    let pass = |x: f64| -> Result<bool, BestError> { Ok(run.robust(&run.judge(param.at(x))?)) };
    let super::Bound::At(x) = search.scan(first, first * super::SCAN_SPAN_RACE, pass)? else {
        return Ok(run.never(format!(
            "never within {} times its shortest",
            super::SCAN_SPAN_RACE
        )));
    };
    run.confirm(x, param)
}

/// How the scan's increasing variable maps to a shaped motion's parameter.
#[derive(Clone, Copy)]
enum Parameter {
    /// The polynomial's total time: the variable itself.
    Time,
    /// The bang-coast-bang's acceleration `a_lim / x`: lowering it lengthens the motion.
    Acceleration(f64),
}

impl Parameter {
    fn at(self, x: f64) -> f64 {
        match self {
            Parameter::Time => x,
            Parameter::Acceleration(a_lim) => a_lim / x,
        }
    }
}

/// One shaped entrant's search: its rigid motion at any value of its parameter (the total time
/// of the polynomial, the lead joint's acceleration of the bang-coast-bang), judged.
struct ShapedRun<'a, R: ?Sized> {
    search: &'a Search<'a, R>,
    spec: Spec<'a>,
    shaper: Shaper,
    base: Base,
    entrant: Entrant,
    /// The speed of a bang-coast-bang's coast: its lead joint's motor's limit.
    speed: f64,
}

impl<'a, R: FlatRobot + Sync + ?Sized> ShapedRun<'a, R> {
    fn new(search: &'a Search<'a, R>, shaper: Shaper, kind: ShaperKind, base: Base) -> Self {
        let spec = search.robot.spec();
        let m = spec.motors();
        let (start, end) = (&search.job.start[..m], &search.job.end[..m]);
        // The joint that moves furthest leads a bang-coast-bang, at its motor's speed limit.
        let lead = (0..m)
            .max_by(|&a, &b| {
                (end[a] - start[a])
                    .abs()
                    .total_cmp(&(end[b] - start[b]).abs())
            })
            .unwrap_or(0);
        let speed = search
            .requirement
            .limits
            .get(lead)
            .and_then(|l| l.max_speed)
            .unwrap_or(f64::INFINITY);
        ShapedRun {
            search,
            spec,
            shaper,
            base,
            entrant: Entrant::Shaped(kind, base),
            speed,
        }
    }

    /// The lap of an entrant that never meets the requirement, for `why`.
    fn never(&self, why: String) -> Lap {
        Lap {
            entrant: self.entrant,
            total: None,
            peak_torque: None,
            worst: None,
            parameter: None,
            note: Some(why),
        }
    }

    /// The shaped rigid motion at parameter `x`.
    fn motion_at(&self, x: f64) -> Result<RigidMotion, ShapingError> {
        let m = self.spec.motors();
        let (start, end) = (&self.search.job.start[..m], &self.search.job.end[..m]);
        let shaper = Some(self.shaper.clone());
        match self.base {
            Base::Polynomial => RigidMotion::new(start, end, x, RIGID_DEGREE, shaper),
            Base::BangCoastBang => RigidMotion::bang_coast_bang(start, end, x, self.speed, shaper),
        }
    }

    /// The command at parameter `x`, judged.
    fn judge(&self, x: f64) -> Result<Judged, BestError> {
        let (m, p) = (self.spec.motors(), self.spec.passive_count());
        let motion = self.motion_at(x)?;
        let torques = RigidTorques::new(&self.spec, &motion)?;
        let pk = peaks(&torques, &motion, m);
        let mode = self.search.requirement.mode;
        let input = TailInput::sampled(mode, motion.total(), p, motion.breakpoints(), |t| {
            let mut tau = vec![0.0; m];
            torques.torques(t, &mut tau);
            let (mut q, mut qd, mut qdd) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
            motion.motor_state(t, &mut q, &mut qd, &mut qdd);
            [tau[m - 1], q.iter().sum(), qd.iter().sum()]
        });
        Ok(Judged {
            within: within(&self.search.requirement.limits, &pk),
            peak: pk.0.iter().copied().fold(0.0, f64::max),
            input,
            total: motion.total(),
        })
    }

    /// Within the limits, and robust on the linear tail's coarse grid.
    fn robust(&self, j: &Judged) -> bool {
        j.within && self.search.robust_input(&j.input)
    }

    /// The first parameter the scan tries and how it maps the scan's variable (`None`: a
    /// bang-coast-bang without a torque limit to set its acceleration).
    fn scan_start(&self) -> Result<Option<(f64, Parameter)>, BestError> {
        Ok(match self.base {
            Base::Polynomial => Some((self.shaper.duration() * 1.05 + 1e-3, Parameter::Time)),
            Base::BangCoastBang => max_acceleration(&|a| Ok(self.judge(a)?.within))?
                .map(|a_lim| (1.0, Parameter::Acceleration(a_lim))),
        })
    }

    /// The lap from the scan's first pass `x` on: screened on the box and confirmed on the
    /// nonlinear model, lengthening by [`CONFIRM_STEP`] until it is.
    fn confirm(&self, mut x: f64, param: Parameter) -> Result<Lap, BestError> {
        for _ in 0..super::CONFIRM_TRIES {
            if let Some(lap) = self.confirmed(param.at(x))? {
                return Ok(lap);
            }
            x *= CONFIRM_STEP;
        }
        Ok(self.never("not confirmed on the nonlinear model".into()))
    }

    /// The lap at parameter `x` if it meets the requirement on the box and on the nonlinear model.
    fn confirmed(&self, x: f64) -> Result<Option<Lap>, BestError> {
        let search = self.search;
        let tol = search.requirement.tolerance();
        let j = self.judge(x)?;
        let screened = search.refined_worst(&j.input);
        if !(j.within && screened.residual <= tol) {
            return Ok(None);
        }
        let motion = self.motion_at(x)?;
        let torques = RigidTorques::new(&self.spec, &motion)?;
        let command = match search.requirement.mode {
            Mode::Torque => Command::Torques(&torques),
            Mode::Position => Command::Positions(&motion),
        };
        let confirmed = search.confirm_command(command, motion.total(), screened.at)?;
        Ok((confirmed.residual <= tol).then_some(Lap {
            entrant: self.entrant,
            total: Some(j.total),
            peak_torque: Some(j.peak),
            worst: Some(confirmed),
            parameter: Some(x),
            note: None,
        }))
    }
}

/// The largest acceleration whose command `within` accepts, by doubling or halving then
/// bisection (`None` when every acceleration is accepted: no torque limit binds).
fn max_acceleration(
    within: &dyn Fn(f64) -> Result<bool, BestError>,
) -> Result<Option<f64>, BestError> {
    let (mut lo, mut hi) = (1.0, 1.0);
    if within(1.0)? {
        loop {
            hi *= 2.0;
            if hi > 1e9 {
                return Ok(None);
            }
            if !within(hi)? {
                break;
            }
            lo = hi;
        }
    } else {
        loop {
            lo /= 2.0;
            if lo < 1e-9 {
                return Ok(None);
            }
            if within(lo)? {
                break;
            }
            hi = lo;
        }
    }
    while hi / lo - 1.0 > 1e-4 {
        let mid = (lo * hi).sqrt();
        if within(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}
