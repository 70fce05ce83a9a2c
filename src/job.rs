//! A whole point-to-point job, as a user runs it: plan the flat outputs, take a torque law,
//! simulate the full nonlinear model with those open-loop torques, and measure what is left
//! after the motion (residual vibration, end-effector error, settling, torques).

use crate::laws::{Law, LawError, Motion};
use crate::limits::{self, LimitError, MinTime};
use crate::metrics::{self, MetricsError};
use crate::plan::{Plan, PlanError, ViaKind, Waypoint};
use crate::simulate::{self, SimError, SimOptions, TorqueInput, Trajectory};
use crate::{FlatRobot, MotorLimit};
use std::fmt;

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Start joint angles, rad (passive joints at 0).
    pub start: Vec<f64>,
    /// End joint angles, rad (passive joints at 0).
    pub end: Vec<f64>,
    /// Motion time `t_f`, s.
    pub time: f64,
    /// Via points between the start and the end (rad, s), in order; empty for a single
    /// rest-to-rest motion.
    pub via: Vec<Waypoint>,
    /// How the via points are passed.
    pub via_kind: ViaKind,
    /// The torque law.
    pub law: Law,
    /// Degree of the `y1` polynomial; `None`: the least the law accepts ([`default_degree`]).
    pub degree: Option<usize>,
    /// Degree of the other flat outputs (paper: 5).
    pub proximal_degree: usize,
    /// How long to watch after `t_f`, s.
    pub window: f64,
    /// Band for the end-effector settling time, mm.
    pub band_mm: f64,
    /// Output step of the simulation, s.
    pub output_dt: f64,
}

impl Job {
    /// A job with the paper's defaults: proximal degree 5, 2 s watched after `t_f`, 0.1 mm band,
    /// 1 ms output step.
    pub fn new(start: Vec<f64>, end: Vec<f64>, time: f64, law: Law) -> Self {
        Job {
            start,
            end,
            time,
            via: Vec::new(),
            via_kind: ViaKind::PassThrough,
            law,
            degree: None,
            proximal_degree: 5,
            window: 2.0,
            band_mm: 0.1,
            output_dt: 1e-3,
        }
    }
}

/// The planned polynomial's degree when none is given: the least the law accepts for the paper's
/// laws (the paper's own choices, 9 and 11), two more for the laws on the damped flat output, so
/// that the torque's first derivative also starts and ends at zero and a sampled profile replays
/// without exciting the tail (motions.md §1: 0.0017 deg at degree 9 against 6e-9 deg at 11 for a
/// 2 kHz profile of the paper's 2-DOF).
pub fn default_degree(law: Law, passive: usize) -> usize {
    let min = law.min_degree(passive);
    if law.plans_y1() { min } else { min + 2 }
}

/// Why a job could not run.
#[derive(Debug)]
pub enum JobError {
    /// The plan is invalid.
    Plan(PlanError),
    /// The torque law cannot be set up.
    Law(LawError),
    /// The simulation failed.
    Sim(SimError),
    /// A metric could not be computed.
    Metrics(MetricsError),
    /// A parameter of the job itself is invalid.
    Invalid(String),
}

impl fmt::Display for JobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JobError::Plan(e) => write!(f, "{e}"),
            JobError::Law(e) => write!(f, "{e}"),
            JobError::Sim(e) => write!(f, "simulation: {e}"),
            JobError::Metrics(e) => write!(f, "metrics: {e}"),
            JobError::Invalid(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for JobError {}

impl From<PlanError> for JobError {
    fn from(e: PlanError) -> Self {
        JobError::Plan(e)
    }
}
impl From<LawError> for JobError {
    fn from(e: LawError) -> Self {
        JobError::Law(e)
    }
}
impl From<SimError> for JobError {
    fn from(e: SimError) -> Self {
        JobError::Sim(e)
    }
}
impl From<MetricsError> for JobError {
    fn from(e: MetricsError) -> Self {
        JobError::Metrics(e)
    }
}

/// Residual motion of one passive joint after `t_f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassiveResidual {
    /// 1-based joint number.
    pub joint: usize,
    /// Peak-to-peak of `q_j` over the window, rad.
    pub peak_to_peak: f64,
    /// `max |q_j - 0|` over the window (the planned final value is rest, 0), rad.
    pub max_deviation: f64,
    /// Dominant frequency of `q_j` over the window, Hz (`None`: it does not oscillate).
    pub frequency_hz: Option<f64>,
}

/// What a user reads after a job.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// The law.
    pub law: Law,
    /// Degree of `y1` used.
    pub degree: usize,
    /// `t_f`, s.
    pub tf: f64,
    /// When the torque profile ends (later than `t_f` for the exact law), s.
    pub torque_end: f64,
    /// Per passive joint.
    pub passive: Vec<PassiveResidual>,
    /// End-effector distance from its target at `t_f`, mm.
    pub tip_error_mm: f64,
    /// Largest end-effector distance from its target after `t_f`, mm.
    pub tip_residual_mm: f64,
    /// Peak-to-peak of the end-effector's distance from its target after `t_f`, mm.
    pub tip_residual_pp_mm: f64,
    /// Time after `t_f` until the end effector stays within the band, s (`None`: not within the
    /// watched window).
    pub settle_time: Option<f64>,
    /// The band, mm.
    pub band_mm: f64,
    /// Peak `|tau|` per motor, N m.
    pub peak_torque: Vec<f64>,
    /// RMS torque per motor over the motion, N m.
    pub rms_torque: Vec<f64>,
}

/// A job's result: the simulated trajectory and its metrics.
#[derive(Debug)]
pub struct Outcome {
    /// The simulation.
    pub trajectory: Trajectory,
    /// The metrics.
    pub metrics: Metrics,
}

impl Job {
    /// The `y1` degree this job uses: the one given, else [`default_degree`].
    pub fn y1_degree(&self, passive: usize) -> usize {
        self.degree
            .unwrap_or_else(|| default_degree(self.law, passive))
    }

    /// The planned motion of `robot` under the job's law: the flat outputs' polynomials and the
    /// torque law, ready to sample or to drive a simulation.
    pub fn motion<'r, R: FlatRobot + ?Sized>(
        &self,
        robot: &'r R,
    ) -> Result<Motion<'r, R>, JobError> {
        Ok(self.law_motion(robot)?)
    }

    /// As [`Job::motion`], with the plan's errors as [`LawError::Plan`].
    fn law_motion<'r, R: FlatRobot + ?Sized>(
        &self,
        robot: &'r R,
    ) -> Result<Motion<'r, R>, LawError> {
        let p = robot.spec().passive_count();
        let plan = Plan::through(
            &self.start,
            &self.via,
            &self.end,
            self.via_kind,
            p,
            self.time,
            (self.y1_degree(p), self.proximal_degree),
        )?;
        crate::laws::through_via(robot, plan, self.law)
    }

    /// The shortest motion time for which this job's motion keeps every motor within `limits`
    /// ([`limits::min_time`]); the via points' times scale with it, so the motion keeps its
    /// timing's shape. The search starts at the job's time.
    ///
    /// # Errors
    /// As [`limits::min_time`].
    pub fn min_time<R: FlatRobot + ?Sized>(
        &self,
        robot: &R,
        limits: &[MotorLimit],
    ) -> Result<MinTime, LimitError> {
        let nominal = self.time;
        limits::min_time(
            |tf| {
                let mut job = self.clone();
                job.time = tf;
                for w in &mut job.via {
                    w.time *= tf / nominal;
                }
                job.law_motion(robot)
            },
            limits,
            nominal,
        )
    }
}

/// Plans, simulates and measures `job` on `robot`.
pub fn run<R: FlatRobot + ?Sized>(robot: &R, job: &Job) -> Result<Outcome, JobError> {
    let motion = job.motion(robot)?;
    let degree = job.y1_degree(robot.spec().passive_count());
    measure(
        robot,
        &motion,
        &job.start,
        &job.end,
        job.time,
        motion.end_time(),
        degree,
        job,
    )
}

/// Simulates an arbitrary torque input (e.g. a sampled profile from a CSV file) from rest at
/// `job.start` and measures it against `job.end`.
pub fn run_input<R: FlatRobot + ?Sized, I: TorqueInput + ?Sized>(
    robot: &R,
    input: &I,
    torque_end: f64,
    job: &Job,
) -> Result<Outcome, JobError> {
    measure(
        robot,
        input,
        &job.start,
        &job.end,
        job.time,
        torque_end,
        job.degree.unwrap_or(0),
        job,
    )
}

#[allow(clippy::too_many_arguments)]
fn measure<R: FlatRobot + ?Sized, I: TorqueInput + ?Sized>(
    robot: &R,
    input: &I,
    start: &[f64],
    end: &[f64],
    tf: f64,
    torque_end: f64,
    degree: usize,
    job: &Job,
) -> Result<Outcome, JobError> {
    if !(job.window.is_finite() && job.window > 0.0) {
        return Err(JobError::Invalid(format!(
            "the watch window after t_f must be > 0 s (got {})",
            job.window
        )));
    }
    if !(job.band_mm.is_finite() && job.band_mm > 0.0) {
        return Err(JobError::Invalid(format!(
            "the settling band must be > 0 mm (got {})",
            job.band_mm
        )));
    }
    let spec = robot.spec();
    let n = spec.dof();
    let motors = spec.motors();
    let t_end = tf.max(torque_end) + job.window;
    let options = SimOptions {
        output_dt: job.output_dt,
        ..SimOptions::default()
    };
    let qd0 = vec![0.0; n];
    let trajectory = simulate::simulate(robot, input, start, &qd0, t_end, &options)?;
    let t: Vec<f64> = trajectory.samples.iter().map(|s| s.t).collect();
    let target = robot.tip(end);
    let tip: Vec<[f64; 2]> = trajectory.samples.iter().map(|s| robot.tip(&s.q)).collect();
    let after = t_end;
    let passive = (motors..n)
        .map(|j| {
            let x: Vec<f64> = trajectory.samples.iter().map(|s| s.q[j]).collect();
            let r = metrics::residual_vibration(&t, &x, end[j], tf, after)?;
            let (tw, xw) = metrics::window(&t, &x, tf, after)?;
            Ok(PassiveResidual {
                joint: j + 1,
                peak_to_peak: r.peak_to_peak,
                max_deviation: r.max_deviation,
                frequency_hz: metrics::dominant_frequency(tw, xw)?,
            })
        })
        .collect::<Result<Vec<_>, MetricsError>>()?;
    let err = metrics::distances_mm(&tip, target);
    let at_tf = t
        .iter()
        .position(|&ti| ti >= tf - 1e-12)
        .unwrap_or(t.len() - 1);
    let tip_residual = metrics::residual_vibration(&t, &err, 0.0, tf, after)?;
    // Already within the band at t_f counts as settled at once.
    let settle_time = metrics::settling_time(&t, &err, 0.0, job.band_mm, tf)?.map(|s| s.max(0.0));
    let mut peak_torque = vec![0.0; motors];
    let mut rms_torque = vec![0.0; motors];
    for m in 0..motors {
        let x: Vec<f64> = trajectory.samples.iter().map(|s| s.tau[m]).collect();
        peak_torque[m] = metrics::peak_abs(&t, &x, 0.0, after)?;
        rms_torque[m] = metrics::rms(&t, &x, 0.0, tf.max(torque_end))?;
    }
    let metrics = Metrics {
        law: job.law,
        degree,
        tf,
        torque_end,
        passive,
        tip_error_mm: err[at_tf],
        tip_residual_mm: tip_residual.max_deviation,
        tip_residual_pp_mm: tip_residual.peak_to_peak,
        settle_time,
        band_mm: job.band_mm,
        peak_torque,
        rms_torque,
    };
    Ok(Outcome {
        trajectory,
        metrics,
    })
}
