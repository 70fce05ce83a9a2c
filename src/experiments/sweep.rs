//! Sensitivity sweeps: how much residual vibration a motion leaves when the true arm's passive
//! joints are stiffer, softer or more or less damped than planned, measured by many independent
//! simulations of the full nonlinear model, run on every core (rayon).
//!
//! Two levels:
//! - for a planned [`Motion`] under a torque law: [`sensitivity`] (a 2-D map over relative errors
//!   in `k` and `c`) and [`sensitivity_curve`] (residual against the error in one of them);
//! - for any command of the motors (for example an input-shaped rigid motion): a [`Trial`] and
//!   [`map`], [`curve`] and [`residuals`].
//!
//! A relative error `e` multiplies every passive joint's stiffness (or damping) by `1 + e`; the
//! links are unchanged, so the true arm stays balanced and the command stays valid. The true arm
//! is the robot's own `M`, `b`, `g` (which do not depend on `k` and `c`; for a generated robot,
//! its straight-line code) with the scaled springs and dampers. The residual of one run is the
//! largest `|q_j|` over the passive joints from the end of the command to
//! [`SweepOptions::window`] later (rad), with the end effector's largest distance from its target
//! over the same window (mm). The robot must be shareable between threads (`Sync`): generated
//! robots and [`ReferenceRobot`] are; for another robot, sweep its [`ReferenceRobot`].
//!
//! Results are identical whatever the number of threads: every run is independent and
//! deterministic, and the results are collected in input order (no reduction depends on the
//! schedule). Run a sweep inside a `rayon::ThreadPool::install` to choose the threads.

use flatarm_core::WrongLength;
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::experiments::metrics::{self, MetricsError};
#[cfg(doc)]
use crate::model::newton_euler::ReferenceRobot;
use crate::model::newton_euler::{self, ReferenceError};
use crate::motion::laws::{LawError, Motion};
use crate::motion::simulate::{
    self, AfterEnd, IntegratorOptions, MotorReference, SampledProfile, SimError, SimOptions,
    TorqueInput,
};
use crate::{FlatRobot, Mode, PassiveJoint, Spec};

/// A progress callback: `(done, total)` runs, called once with `done = 0` and after every run,
/// from whichever thread finished it (so in no particular order of `done`).
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A progress callback that does nothing.
pub fn no_progress(_done: usize, _total: usize) {}

/// Which parameter of the passive joints an error applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// The stiffnesses `k_j`.
    Stiffness,
    /// The damping coefficients `c_j`.
    Damping,
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Parameter::Stiffness => "k",
            Parameter::Damping => "c",
        })
    }
}

/// Why a sweep could not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A relative error is not finite, or makes a stiffness `<= 0` or a damping `< 0`.
    #[error(
        "relative error {value} in {parameter} is not valid: it must be a finite number {}",
        if *parameter == Parameter::Stiffness { "greater than -1 (k stays > 0)" }
        else { "of at least -1 (c stays >= 0)" }
    )]
    BadError {
        /// The parameter.
        parameter: Parameter,
        /// The relative error given.
        value: f64,
    },
    /// The watch window is not a positive finite number.
    #[error("the watch window after the motion must be a finite number of seconds > 0 (got {0})")]
    BadWindow(f64),
    /// A sampled replay was asked for in position mode.
    #[error(
        "a sampled replay (rate {0} Hz) applies to torques (torque mode); in position mode the \
         motors follow the motion's continuous joint states"
    )]
    RateInPositionMode(f64),
    /// The start or target configuration does not fit the arm.
    #[error(transparent)]
    Length(#[from] WrongLength),
    /// The perturbed arm is not a valid description.
    #[error(transparent)]
    Arm(#[from] ReferenceError),
    /// The law could not be evaluated or sampled.
    #[error(transparent)]
    Law(#[from] LawError),
    /// A simulation failed.
    #[error("simulation: {0}")]
    Sim(SimError),
    /// A residual could not be measured.
    #[error("metrics: {0}")]
    Metrics(MetricsError),
}

// By hand rather than `#[from]`: the message already holds the cause, so it is not also the
// error's source (which `anyhow`'s chain would print a second time).
impl From<SimError> for SweepError {
    fn from(e: SimError) -> Self {
        SweepError::Sim(e)
    }
}

impl From<MetricsError> for SweepError {
    fn from(e: MetricsError) -> Self {
        SweepError::Metrics(e)
    }
}

/// How long to watch after each motion, and how to simulate it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// How long the residual is watched after the command ends, s (default 2).
    pub window: f64,
    /// For [`sensitivity`] and [`sensitivity_curve`] in torque mode: replay the law's torques
    /// sampled at this rate (Hz) with linear interpolation, as a motor drive would replay a
    /// `plan` CSV, the last sample held after the end; `None` (default): the continuous law. Not
    /// used by [`Trial`]s.
    pub rate: Option<f64>,
    /// Integrator tolerances and output step of every simulation (the residual is the largest
    /// of the output samples). Default: rtol `1e-9`, atol `1e-11`, output every 2 ms, looser
    /// than a single simulation's defaults because a map runs thousands: the residuals it
    /// resolves are far above the integrator's error, and the largest of samples 2 ms apart is
    /// within 0.1 % of the peak of a mode below 5 Hz.
    pub sim: SimOptions,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            window: 2.0,
            rate: None,
            sim: SimOptions {
                integrator: IntegratorOptions {
                    rtol: 1e-9,
                    atol: 1e-11,
                    ..IntegratorOptions::default()
                },
                output_dt: 2e-3,
            },
        }
    }
}

/// How the motors are commanded, the same for every true arm of a sweep.
#[derive(Clone, Copy)]
pub enum Command<'a> {
    /// Torque mode: these motor torques, open loop (or any [`TorqueInput`], feedback included).
    Torques(&'a (dyn TorqueInput + Sync)),
    /// Position mode: ideal position control, the motor joints on this reference exactly
    /// ([`simulate::simulate_prescribed`]).
    Positions(&'a (dyn MotorReference + Sync)),
}

impl fmt::Debug for Command<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Command::Torques(_) => "Command::Torques(..)",
            Command::Positions(_) => "Command::Positions(..)",
        })
    }
}

/// One motion to judge against parameter errors: the nominal arm, how it is commanded, where it
/// starts and ends, and when its command ends.
pub struct Trial<'a, R: ?Sized> {
    /// The nominal arm: its dynamics, and the passive joints' `k` and `c` that the errors scale.
    pub robot: &'a R,
    /// The command.
    pub command: Command<'a>,
    /// Start configuration `q_1 ..= q_n`, rad, at rest (passive joints at 0).
    pub start: &'a [f64],
    /// Target configuration, rad (the end effector's residual is measured from its tip).
    pub target: &'a [f64],
    /// When the command ends (`t_f`), s: the residual is watched from here.
    pub end_time: f64,
    /// Window and simulation options.
    pub options: SweepOptions,
}

/// What one run leaves after the motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// Largest `|q_j|` over the passive joints after the command, rad.
    pub passive: f64,
    /// Largest distance of the end effector from its target after the command, mm.
    pub tip_mm: f64,
}

/// Residual against the relative error in one parameter (the other at its nominal value).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The parameter the errors apply to.
    pub parameter: Parameter,
    /// Relative errors, as given.
    pub errors: Vec<f64>,
    /// The residual of each error, in the same order.
    pub residuals: Vec<Residual>,
}

impl Curve {
    /// The passive-joint residuals (rad), in the order of [`Curve::errors`].
    pub fn passive(&self) -> Vec<f64> {
        self.residuals.iter().map(|r| r.passive).collect()
    }

    /// The largest passive-joint residual of the curve, rad.
    pub fn worst(&self) -> f64 {
        self.residuals.iter().map(|r| r.passive).fold(0.0, f64::max)
    }
}

/// Residuals over a grid of relative errors in `k` and `c`.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityMap {
    /// Relative errors in the stiffnesses (rows).
    pub k_errors: Vec<f64>,
    /// Relative errors in the damping (columns).
    pub c_errors: Vec<f64>,
    /// Row-major: `residuals[i * c_errors.len() + j]` is for `(k_errors[i], c_errors[j])`.
    pub residuals: Vec<Residual>,
}

impl SensitivityMap {
    /// The residual at `(k_errors[i], c_errors[j])`, if both exist.
    pub fn at(&self, i: usize, j: usize) -> Option<Residual> {
        if j >= self.c_errors.len() {
            return None;
        }
        self.residuals.get(i * self.c_errors.len() + j).copied()
    }
}

/// Checks one relative error in `parameter`: finite, and above -1 for a stiffness (the spring
/// stays a spring), at least -1 for a damping coefficient (`c` stays `>= 0`).
///
/// # Errors
/// [`SweepError::BadError`].
pub fn check_error(parameter: Parameter, value: f64) -> Result<(), SweepError> {
    let ok = value.is_finite()
        && match parameter {
            Parameter::Stiffness => value > -1.0,
            Parameter::Damping => value >= -1.0,
        };
    if ok {
        Ok(())
    } else {
        Err(SweepError::BadError { parameter, value })
    }
}

/// The residual of `trial` on the arm whose stiffnesses are `1 + k_error` and damping
/// coefficients `1 + c_error` times the nominal ones.
///
/// # Errors
/// [`SweepError::BadError`] for an error out of range, [`SweepError::BadWindow`],
/// [`SweepError::Length`] for a start of the wrong length, and the simulation's and metrics'
/// errors.
pub fn residual<R: FlatRobot + ?Sized>(
    trial: &Trial<R>,
    k_error: f64,
    c_error: f64,
) -> Result<Residual, SweepError> {
    check_error(Parameter::Stiffness, k_error)?;
    check_error(Parameter::Damping, c_error)?;
    let passive: Vec<PassiveJoint> = trial
        .robot
        .spec()
        .passive
        .iter()
        .map(|pj| PassiveJoint {
            stiffness: pj.stiffness * (1.0 + k_error),
            damping: pj.damping * (1.0 + c_error),
            ..*pj
        })
        .collect();
    residual_with(trial, passive)
}

/// The residual of `trial` on the nominal arm with the passive joints `passive` instead of its
/// own (one per passive joint: each may be off by its own amount).
///
/// # Errors
/// As [`residual`]; [`SweepError::Arm`] for passive joints that do not make a valid arm.
pub fn residual_with<R: FlatRobot + ?Sized>(
    trial: &Trial<R>,
    passive: Vec<PassiveJoint>,
) -> Result<Residual, SweepError> {
    let window = trial.options.window;
    if !(window.is_finite() && window > 0.0) {
        return Err(SweepError::BadWindow(window));
    }
    let nominal = trial.robot.spec();
    let n = nominal.dof();
    flatarm_core::check_len("the start configuration", n, trial.start.len())?;
    flatarm_core::check_len("the target configuration", n, trial.target.len())?;
    if passive.len() != nominal.passive_count() {
        return Err(SweepError::Arm(ReferenceError::Length(WrongLength {
            what: "passive joints",
            expected: nominal.passive_count(),
            found: passive.len(),
        })));
    }
    let truth = Perturbed {
        robot: trial.robot,
        passive,
    };
    newton_euler::validate(&truth.spec())?;
    let passive = &truth.passive;
    let t_end = trial.end_time + window;
    let sim = &trial.options.sim;
    let traj = match trial.command {
        Command::Torques(input) => {
            simulate::simulate(&truth, input, trial.start, &vec![0.0; n], t_end, sim)?
        }
        Command::Positions(reference) => {
            let rest = vec![0.0; passive.len()];
            simulate::simulate_prescribed(&truth, reference, &rest, &rest, t_end, sim)?
        }
    };
    let t = traj.times();
    let joints: Vec<Vec<f64>> = (n - passive.len()..n).map(|j| traj.joint(j)).collect();
    let worst = metrics::worst_residual(
        &t,
        joints.iter().map(|q| (&q[..], 0.0)),
        trial.end_time,
        t_end,
    )?
    .max_deviation;
    let tip: Vec<[f64; 2]> = traj.samples.iter().map(|s| truth.tip(&s.q)).collect();
    let tip_mm =
        metrics::max_distance_mm(&t, &tip, truth.tip(trial.target), trial.end_time, t_end)?;
    Ok(Residual {
        passive: worst,
        tip_mm,
    })
}

/// The residuals of `trial` for every `(k_error, c_error)` pair, in parallel, in input order.
///
/// # Errors
/// As [`residual`]; every pair is checked before any simulation runs, and the first failing
/// run in input order is reported.
pub fn residuals<R: FlatRobot + Sync + ?Sized>(
    trial: &Trial<R>,
    errors: &[[f64; 2]],
    progress: Progress,
) -> Result<Vec<Residual>, SweepError> {
    for &[k, c] in errors {
        check_error(Parameter::Stiffness, k)?;
        check_error(Parameter::Damping, c)?;
    }
    let total = errors.len();
    let done = AtomicUsize::new(0);
    progress(0, total);
    let runs: Vec<Result<Residual, SweepError>> = errors
        .par_iter()
        .map(|&[k, c]| {
            let r = residual(trial, k, c);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        })
        .collect();
    runs.into_iter().collect()
}

/// Residual against the relative errors in `parameter` (the other parameter nominal).
///
/// # Errors
/// As [`residuals`].
pub fn curve<R: FlatRobot + Sync + ?Sized>(
    trial: &Trial<R>,
    parameter: Parameter,
    errors: &[f64],
    progress: Progress,
) -> Result<Curve, SweepError> {
    let pairs: Vec<[f64; 2]> = errors
        .iter()
        .map(|&e| match parameter {
            Parameter::Stiffness => [e, 0.0],
            Parameter::Damping => [0.0, e],
        })
        .collect();
    Ok(Curve {
        parameter,
        errors: errors.to_vec(),
        residuals: residuals(trial, &pairs, progress)?,
    })
}

/// Residuals over the grid `k_errors x c_errors` (row-major, `k` the rows).
///
/// # Errors
/// As [`residuals`].
pub fn map<R: FlatRobot + Sync + ?Sized>(
    trial: &Trial<R>,
    k_errors: &[f64],
    c_errors: &[f64],
    progress: Progress,
) -> Result<SensitivityMap, SweepError> {
    let pairs: Vec<[f64; 2]> = k_errors
        .iter()
        .flat_map(|&k| c_errors.iter().map(move |&c| [k, c]))
        .collect();
    Ok(SensitivityMap {
        k_errors: k_errors.to_vec(),
        c_errors: c_errors.to_vec(),
        residuals: residuals(trial, &pairs, progress)?,
    })
}

/// Runs `f` on the trial of `motion` in `mode`: its torques (continuous, or sampled at
/// `options.rate`), or its motor joints' states.
fn with_law_trial<R: FlatRobot + Sync + ?Sized, T>(
    motion: &Motion<'_, R>,
    mode: Mode,
    options: &SweepOptions,
    f: impl FnOnce(&Trial<R>) -> Result<T, SweepError>,
) -> Result<T, SweepError> {
    let sampled = match (mode, options.rate) {
        (Mode::Position, Some(rate)) => return Err(SweepError::RateInPositionMode(rate)),
        (Mode::Torque, Some(rate)) => {
            let p = motion.sample(rate)?;
            // The last sample holds: the torque that keeps the arm at rest (gravity).
            Some(SampledProfile::from_samples(p.dt, &p.tau, AfterEnd::Hold)?)
        }
        _ => None,
    };
    let (command, end_time) = match (&sampled, mode) {
        (Some(p), _) => (
            Command::Torques(p as &(dyn TorqueInput + Sync)),
            p.end_time().max(motion.end_time()),
        ),
        (None, Mode::Torque) => (Command::Torques(motion), motion.end_time()),
        (None, Mode::Position) => (Command::Positions(motion), motion.end_time()),
    };
    f(&Trial {
        robot: motion.robot(),
        command,
        start: motion.plan().start(),
        target: motion.plan().end(),
        end_time,
        options: *options,
    })
}

/// The nominal robot's dynamics with other passive joints.
struct Perturbed<'r, R: ?Sized> {
    robot: &'r R,
    passive: Vec<PassiveJoint>,
}

/// `M`, `b`, `g` and the kinematics do not depend on the springs and dampers; the laws do, so
/// none is forwarded.
impl<R: FlatRobot + ?Sized> FlatRobot for Perturbed<'_, R> {
    fn spec(&self) -> Spec<'_> {
        Spec {
            passive: &self.passive,
            ..self.robot.spec()
        }
    }

    fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
        self.robot.mass_matrix(q, m);
    }

    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
        self.robot.coriolis(q, qd, b);
    }

    fn gravity(&self, q: &[f64], g: &mut [f64]) {
        self.robot.gravity(q, g);
    }

    fn tip(&self, q: &[f64]) -> [f64; 2] {
        self.robot.tip(q)
    }

    fn motor_torques(&self, proximal: &[[f64; 3]], tail: f64, angle: f64, tau: &mut [f64]) {
        self.robot.motor_torques(proximal, tail, angle, tau);
    }
}

/// The residual of a planned motion over the grid of relative errors `k_errors x c_errors` in
/// the passive joints' stiffness and damping, with the motors driven in `mode`: the law's
/// torques open loop (torque mode; sampled at [`SweepOptions::rate`] if given) or ideal position
/// control along its motor joints' planned states (position mode).
///
/// The true arms are `motion`'s robot with scaled springs and dampers (see the module's
/// documentation).
///
/// # Errors
/// As [`residuals`], [`SweepError::RateInPositionMode`], and the law's errors when sampling.
pub fn sensitivity<R: FlatRobot + Sync + ?Sized>(
    motion: &Motion<'_, R>,
    mode: Mode,
    k_errors: &[f64],
    c_errors: &[f64],
    options: &SweepOptions,
    progress: Progress,
) -> Result<SensitivityMap, SweepError> {
    with_law_trial(motion, mode, options, |trial| {
        map(trial, k_errors, c_errors, progress)
    })
}

/// The residual of a planned motion against the relative errors in one parameter (the other
/// nominal), driven as in [`sensitivity`]: the classic sensitivity curve.
///
/// # Errors
/// As [`sensitivity`].
pub fn sensitivity_curve<R: FlatRobot + Sync + ?Sized>(
    motion: &Motion<'_, R>,
    mode: Mode,
    parameter: Parameter,
    errors: &[f64],
    options: &SweepOptions,
    progress: Progress,
) -> Result<Curve, SweepError> {
    with_law_trial(motion, mode, options, |trial| {
        curve(trial, parameter, errors, progress)
    })
}

/// `count` evenly spaced relative errors from `-span` to `span` (for example 41 from -0.3 to
/// 0.3); `[0]` for `count <= 1`.
pub fn symmetric_errors(span: f64, count: usize) -> Vec<f64> {
    if count <= 1 {
        return vec![0.0];
    }
    (0..count)
        .map(|i| -span + 2.0 * span * i as f64 / (count - 1) as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Link;
    use crate::motion::laws::Law;
    use crate::motion::plan::Plan;

    /// The paper's 2-DOF (robots/2dof.yaml).
    use crate::model::newton_euler::ReferenceRobot;

    fn two_dof() -> ReferenceRobot {
        let link = |mass, inertia, length, com| Link {
            mass,
            inertia,
            length,
            com,
            counterweight_mass: 0.0,
            counterweight_distance: 0.0,
        };
        let links = [
            link(0.0255, 4.5e-5, 0.13, 0.071),
            link(0.0174, 3.5e-5, 0.08, 0.0),
        ];
        let passive = [PassiveJoint::new(2.6e-3, 1.87e-5)];
        ReferenceRobot::new(&Spec {
            name: "paper_2dof",
            links: &links,
            passive: &passive,
            gravity: 0.0,
            balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
        })
        .unwrap()
    }

    fn motion(robot: &ReferenceRobot, law: Law, degree: usize) -> Motion<'_, ReferenceRobot> {
        let plan = Plan::new(&[0.0, 0.0], &[std::f64::consts::PI, 0.0], 1, 0.6, degree).unwrap();
        Motion::new(robot, plan, law).unwrap()
    }

    fn options(window: f64) -> SweepOptions {
        SweepOptions {
            window,
            ..SweepOptions::default()
        }
    }

    #[test]
    fn same_results_on_one_and_two_threads() {
        let robot = two_dof();
        let m = motion(&robot, Law::Exact, 11);
        let (k, c) = (symmetric_errors(0.2, 3), symmetric_errors(0.5, 3));
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let calls = AtomicUsize::new(0);
            let progress = |_: usize, total: usize| {
                assert_eq!(total, 9);
                calls.fetch_add(1, Ordering::Relaxed);
            };
            let map = pool
                .install(|| sensitivity(&m, Mode::Torque, &k, &c, &options(0.8), &progress))
                .unwrap();
            assert_eq!(calls.load(Ordering::Relaxed), 10, "once at 0, once per run");
            map
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one, two, "bit for bit, whatever the schedule");
        assert_eq!(one.residuals.len(), 9);
        // The nominal arm (the centre) is left at rest; a stiffness error is not.
        let centre = one.at(1, 1).unwrap().passive;
        assert!(centre < 1e-8, "{centre:e}");
        assert!(one.at(0, 1).unwrap().passive > 1e3 * centre.max(1e-12));
        assert_eq!(one.at(3, 0), None);
        assert_eq!(one.at(0, 3), None);
    }

    #[test]
    fn the_residual_is_of_order_r_in_the_stiffness_error() {
        // docs/physics.md, "Robustness orders": a law robust of order R leaves a residual of order
        // d^R after a relative stiffness error d, so halving d divides it by about 2^R.
        let robot = two_dof();
        for (r, law) in [(1, Law::Exact), (2, Law::robust(2, Mode::Torque).unwrap())] {
            let m = motion(&robot, law, law.min_degree(1) + 2);
            let c = sensitivity_curve(
                &m,
                Mode::Torque,
                Parameter::Stiffness,
                &[0.02, 0.04],
                &options(1.5),
                &no_progress,
            )
            .unwrap();
            let ratio = c.residuals[1].passive / c.residuals[0].passive;
            let want = 2f64.powi(r);
            assert!((ratio / want - 1.0).abs() < 0.1, "R = {r}: ratio {ratio}");
            assert!(c.residuals[1].tip_mm > 0.0);
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        let robot = two_dof();
        let m = motion(&robot, Law::Exact, 11);
        let o = options(0.5);
        for (p, e) in [
            (Parameter::Stiffness, -1.0),
            (Parameter::Stiffness, f64::NAN),
            (Parameter::Damping, -1.5),
            (Parameter::Damping, f64::INFINITY),
        ] {
            let err =
                sensitivity_curve(&m, Mode::Torque, p, &[0.0, e], &o, &no_progress).unwrap_err();
            assert!(matches!(err, SweepError::BadError { .. }), "{err}");
            assert!(err.to_string().contains(&format!("in {p}")), "{err}");
        }
        let err = sensitivity(
            &m,
            Mode::Torque,
            &[0.0],
            &[0.0],
            &options(0.0),
            &no_progress,
        )
        .unwrap_err();
        assert!(matches!(err, SweepError::BadWindow(_)), "{err}");
        let sampled = SweepOptions {
            rate: Some(2000.0),
            ..o
        };
        let err =
            sensitivity(&m, Mode::Position, &[0.0], &[0.0], &sampled, &no_progress).unwrap_err();
        assert!(err.to_string().contains("torque mode"), "{err}");
        let bad_rate = SweepOptions {
            rate: Some(-1.0),
            ..o
        };
        assert!(matches!(
            sensitivity(&m, Mode::Torque, &[0.0], &[0.0], &bad_rate, &no_progress),
            Err(SweepError::Law(LawError::BadRate { .. }))
        ));
        // c error -1 (no damper at all) is a valid arm.
        assert!(
            sensitivity_curve(
                &m,
                Mode::Torque,
                Parameter::Damping,
                &[-1.0],
                &o,
                &no_progress
            )
            .is_ok()
        );
    }

    #[test]
    fn symmetric_errors_span_the_interval() {
        let e = symmetric_errors(0.3, 41);
        assert_eq!(e.len(), 41);
        assert_eq!((e[0], e[20], e[40]), (-0.3, 0.0, 0.3));
        assert_eq!(symmetric_errors(0.3, 1), vec![0.0]);
    }
}
