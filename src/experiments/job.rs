//! A whole point-to-point job, as a user runs it: plan the flat outputs, take a torque law,
//! simulate the full nonlinear model with the motors driven open loop by the law's torques,
//! servoed to the planned joint angles around those torques, or held on them exactly (ideal
//! position control), and measure what is left after the motion (residual vibration,
//! end-effector error, settling, torques, tracking).

use crate::experiments::metrics::{self, MetricsError};
use crate::motion::laws::{Law, LawError, Motion};
use crate::motion::limits::{self, LimitError, MinTime};
use crate::motion::plan::{Plan, PlanError, ViaKind, Waypoint};
use crate::motion::simulate::{
    self, IntegratorOptions, MotorReference, Servo, SimError, SimOptions, TorqueInput, Trajectory,
};
use crate::{FlatRobot, MotorLimit};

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
    /// Degree of the `y1` polynomial; `None`: the least the law accepts ([`Law::default_degree`]).
    pub degree: Option<usize>,
    /// Degree of the other flat outputs (paper: 5).
    pub proximal_degree: usize,
    /// How long to watch after `t_f`, s.
    pub window: f64,
    /// Band for the end-effector settling time, mm.
    pub band_mm: f64,
    /// Output step of the simulation, s.
    pub output_dt: f64,
    /// How the motors are driven.
    pub drive: Drive,
    /// The simulation's integrator tolerances and limits.
    pub integrator: IntegratorOptions,
    /// How the `coulomb` law plans: its stiction margin and whether its reversals fall between
    /// the samples of a profile ([`crate::motion::laws::coulomb::CoulombOptions`]).
    pub coulomb: crate::motion::laws::coulomb::CoulombOptions,
}

/// How the motors are driven in a job.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Drive {
    /// The planned torques, open loop (torque mode).
    #[default]
    OpenLoop,
    /// A PD loop on each motor joint around the planned torques as feedforward:
    /// `tau = tau_ff + KP (q_ref - q) + KD (qd_ref - qd)` ([`Servo`]).
    Servo {
        /// Proportional gain per motor joint, N m/rad.
        kp: Vec<f64>,
        /// Derivative gain per motor joint, N m s/rad.
        kd: Vec<f64>,
    },
    /// Ideal position control: the motor joints on the planned motion exactly (position mode;
    /// [`simulate::simulate_prescribed`]).
    Prescribed,
}

impl std::fmt::Display for Drive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Drive::OpenLoop => f.write_str("open-loop torques"),
            Drive::Servo { kp, kd } => write!(f, "servo KP {kp:?}, KD {kd:?} + feedforward"),
            Drive::Prescribed => f.write_str("ideal position control"),
        }
    }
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
            drive: Drive::OpenLoop,
            integrator: IntegratorOptions::default(),
            coulomb: crate::motion::laws::coulomb::CoulombOptions::default(),
        }
    }
}

/// The peak `|tau|` (at the true extrema) and the RMS of each of an open-loop command's
/// `motors` torques over `[0, end]`: the RMS on a grid of at least 8192 intervals and four per
/// breakpoint (a sampled profile's knots).
fn command_figures(
    input: &dyn TorqueInput,
    motors: usize,
    end: f64,
) -> Result<(Vec<f64>, Vec<f64>), MetricsError> {
    let intervals = limits::extrema::GRID.max(2 * input.breakpoints().len());
    let signal = |t: f64, out: &mut [f64]| {
        out.fill(0.0);
        input.torques(t, out);
        Ok::<(), MetricsError>(())
    };
    let peaks = limits::extrema::peaks(signal, motors, (0.0, end), intervals)?;
    let n = 8192usize.max(4 * input.breakpoints().len());
    let t: Vec<f64> = (0..=n).map(|i| end * i as f64 / n as f64).collect();
    let mut rows = vec![vec![0.0; motors]; t.len()];
    for (ti, row) in t.iter().zip(rows.iter_mut()) {
        input.torques(*ti, row);
    }
    let rms = (0..motors)
        .map(|m| {
            let x: Vec<f64> = rows.iter().map(|r| r[m]).collect();
            metrics::rms(&t, &x, 0.0, end)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((peaks.iter().map(|p| p.value).collect(), rms))
}

/// The smallest passive residual, rad, whose frequency a simulation reports: 1e-9 rad. Below it
/// the residual is the integration's own noise (the exact law's continuous torques leave about
/// 3e-11 rad on the Newton-Euler model of the paper's 2-DOF at the default tolerances), and the
/// "frequency" of that noise is no property of the arm.
pub const RESOLVED_RESIDUAL: f64 = 1e-9;

/// Why a job could not run.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The plan is invalid.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The torque law cannot be set up.
    #[error(transparent)]
    Law(#[from] LawError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(SimError),
    /// A metric could not be computed.
    #[error("metrics: {0}")]
    Metrics(MetricsError),
    /// A parameter of the job itself is invalid.
    #[error("{0}")]
    Invalid(String),
}

// By hand rather than `#[from]`: the message already holds the cause, so it is not also the
// error's source (which `anyhow`'s chain would print a second time).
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
    /// Dominant frequency of `q_j` over the window, Hz (`None`: it does not oscillate, or its
    /// peak-to-peak is below [`RESOLVED_RESIDUAL`], where a frequency would be the noise's).
    pub frequency_hz: Option<f64>,
    /// `q_j` at the end of the simulation, rad: where a joint with dry friction ends stuck.
    pub final_deflection: f64,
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
    /// When the torque profile ends (`t_f` for a law, the last sample of a replayed profile),
    /// s.
    pub torque_end: f64,
    /// How the motors were driven.
    pub drive: Drive,
    /// Per passive joint.
    pub passive: Vec<PassiveResidual>,
    /// End-effector distance from its target at `t_f`, mm.
    pub tip_error_mm: f64,
    /// Largest end-effector distance from its target after `t_f`, mm.
    pub tip_residual_mm: f64,
    /// End-effector distance from its target at the end of the simulation, mm.
    pub tip_final_mm: f64,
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
    /// How closely each motor joint followed its reference; empty when there was no reference
    /// (a replayed torque profile alone).
    pub tracking: Vec<Tracking>,
    /// Each motor joint's distance from its target at the end of the simulation, `q_j - q_end,j`,
    /// rad.
    pub motor_final: Vec<f64>,
}

/// How closely one motor joint followed its reference `q_ref`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracking {
    /// 1-based joint number.
    pub joint: usize,
    /// `max |q_ref - q|` over the motion `[0, t_f]`, rad.
    pub during: f64,
    /// `max |q_ref - q|` after the motion, rad.
    pub after: f64,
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
    /// Where its simulation ends, s: the window after `t_f`, or after the torques end if they
    /// end later (`torque_end`, s).
    pub fn simulated_until(&self, torque_end: f64) -> f64 {
        self.time.max(torque_end) + self.window
    }

    /// The `y1` degree this job uses: the one given, else [`Law::default_degree`].
    pub fn y1_degree(&self, passive: usize) -> usize {
        self.degree
            .unwrap_or_else(|| self.law.default_degree(passive))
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
    pub(crate) fn law_motion<'r, R: FlatRobot + ?Sized>(
        &self,
        robot: &'r R,
    ) -> Result<Motion<'r, R>, LawError> {
        let p = robot.spec().passive_count();
        // The law's own rule first: beyond the planner's degree the plan would only say that
        // its degree is out of range.
        self.law.plannable(p)?;
        let plan = Plan::through(
            &self.start,
            &self.via,
            &self.end,
            self.via_kind,
            p,
            self.time,
            (self.y1_degree(p), self.proximal_degree),
        )?;
        if self.law.normalized() == Law::Coulomb {
            return Motion::coulomb(robot, plan, self.coulomb, true);
        }
        crate::motion::laws::through_via(robot, plan, self.law)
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
        limits::min_time(|tf| self.retimed(tf).law_motion(robot), limits, self.time)
    }

    /// The same job in the motion time `tf`: the via points' times scale with it, so that the
    /// motion keeps its timing's shape.
    pub fn retimed(&self, tf: f64) -> Job {
        let mut job = self.clone();
        job.time = tf;
        for w in &mut job.via {
            w.time *= tf / self.time;
        }
        job
    }
}

/// Plans, simulates and measures `job` on `robot`, with the motors driven as `job.drive`
/// says; the planned motion is the reference of the servo, of ideal position control, and of
/// the tracking errors.
pub fn run<R: FlatRobot + ?Sized>(robot: &R, job: &Job) -> Result<Outcome, JobError> {
    let motion = job.motion(robot)?;
    run_commands(robot, &Commands::planned(&motion, job), job)
}

/// Simulates an arbitrary torque input (e.g. a sampled profile from a CSV file) from rest at
/// `job.start` and measures it against `job.end`, open loop.
pub fn run_input<R: FlatRobot + ?Sized, I: TorqueInput>(
    robot: &R,
    input: &I,
    torque_end: f64,
    job: &Job,
) -> Result<Outcome, JobError> {
    let commands = Commands {
        torques: Some(input),
        reference: None,
        torque_end,
        degree: job.degree.unwrap_or(0),
    };
    let open = Job {
        drive: Drive::OpenLoop,
        ..job.clone()
    };
    run_commands(robot, &commands, &open)
}

/// What drives a job's motors: feedforward torques, a reference for the motor joints, or both.
#[derive(Clone, Copy)]
pub struct Commands<'a> {
    /// The planned torques (open loop, or the servo's feedforward).
    pub torques: Option<&'a dyn TorqueInput>,
    /// The planned motor joints (the servo's reference, the prescribed motion, the tracking).
    pub reference: Option<&'a dyn MotorReference>,
    /// When the torques end, s (at least `t_f`).
    pub torque_end: f64,
    /// The plan's `y1` degree, for the metrics (0: not from a plan).
    pub degree: usize,
}

impl<'a> Commands<'a> {
    /// A job's planned motion as both the torques and the reference: how [`run`] drives it.
    pub fn planned<R: FlatRobot + ?Sized>(motion: &'a Motion<'a, R>, job: &Job) -> Self {
        Commands {
            torques: Some(motion),
            reference: Some(motion),
            torque_end: motion.end_time(),
            degree: job.y1_degree(motion.robot().spec().passive_count()),
        }
    }
}

/// Simulates `commands` from rest at `job.start`, driven as `job.drive` says, and measures the
/// result against `job.end`: open loop needs the torques, a servo the reference and (as
/// feedforward, zero if absent) the torques, ideal position control the reference.
pub fn run_commands<R: FlatRobot + ?Sized>(
    robot: &R,
    commands: &Commands,
    job: &Job,
) -> Result<Outcome, JobError> {
    check_watch(job)?;
    let spec = robot.spec();
    let (n, p) = (spec.dof(), spec.passive_count());
    let t_end = job.simulated_until(commands.torque_end);
    let options = SimOptions {
        integrator: job.integrator,
        output_dt: job.output_dt,
    };
    let missing = |what: &str| JobError::Invalid(format!("{} needs {what}", job.drive));
    let rest = vec![0.0; n];
    let trajectory = match &job.drive {
        Drive::OpenLoop => {
            let torques = commands.torques.ok_or_else(|| missing("torques"))?;
            simulate::simulate(robot, torques, &job.start, &rest, t_end, &options)?
        }
        Drive::Servo { kp, kd } => {
            let reference = commands
                .reference
                .ok_or_else(|| missing("a reference motion"))?;
            let zero = simulate::ZeroTorque;
            let feedforward: &dyn TorqueInput = commands.torques.unwrap_or(&zero);
            let servo = Servo::new(kp, kd, reference, feedforward)?;
            simulate::simulate(robot, &servo, &job.start, &rest, t_end, &options)?
        }
        Drive::Prescribed => {
            let reference = commands
                .reference
                .ok_or_else(|| missing("a reference motion"))?;
            let q0 = &rest[..p];
            simulate::simulate_prescribed(robot, reference, q0, q0, t_end, &options)?
        }
    };
    let metrics = measure(robot, &trajectory, commands, job, t_end)?;
    Ok(Outcome {
        trajectory,
        metrics,
    })
}

fn check_watch(job: &Job) -> Result<(), JobError> {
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
    Ok(())
}

/// `max |q_ref - q|` of each motor joint during `[0, tf]` and after.
fn tracking(
    reference: &dyn MotorReference,
    trajectory: &Trajectory,
    motors: usize,
    tf: f64,
) -> Vec<Tracking> {
    let mut out: Vec<Tracking> = (0..motors)
        .map(|j| Tracking {
            joint: j + 1,
            during: 0.0,
            after: 0.0,
        })
        .collect();
    let (mut q, mut qd, mut qdd) = (vec![0.0; motors], vec![0.0; motors], vec![0.0; motors]);
    for s in &trajectory.samples {
        for v in [&mut q, &mut qd, &mut qdd] {
            v.fill(0.0);
        }
        reference.motor_state(s.t, &mut q, &mut qd, &mut qdd);
        for (tr, (qr, qs)) in out.iter_mut().zip(q.iter().zip(&s.q)) {
            let e = (qr - qs).abs();
            let slot = if s.t <= tf {
                &mut tr.during
            } else {
                &mut tr.after
            };
            *slot = slot.max(e);
        }
    }
    out
}

/// The residual vibration of passive joint `j` (0-based, target `end_j`) after `tf`, to `after`.
fn passive_residual(
    trajectory: &Trajectory,
    t: &[f64],
    (j, end_j): (usize, f64),
    (tf, after): (f64, f64),
) -> Result<PassiveResidual, MetricsError> {
    let x: Vec<f64> = trajectory.samples.iter().map(|s| s.q[j]).collect();
    let r = metrics::residual_vibration(t, &x, end_j, tf, after)?;
    let (tw, xw) = metrics::window(t, &x, tf, after)?;
    Ok(PassiveResidual {
        joint: j + 1,
        peak_to_peak: r.peak_to_peak,
        max_deviation: r.max_deviation,
        frequency_hz: if r.peak_to_peak >= RESOLVED_RESIDUAL {
            metrics::dominant_frequency(tw, xw)?
        } else {
            None
        },
        final_deflection: x.last().copied().unwrap_or(0.0) - end_j,
    })
}

/// Each of the `motors` motors' peak torque (to `after`) and RMS torque (to the end of the
/// torques).
fn torque_figures(
    trajectory: &Trajectory,
    t: &[f64],
    (commands, job): (&Commands, &Job),
    (motors, after): (usize, f64),
) -> Result<(Vec<f64>, Vec<f64>), MetricsError> {
    let tf = job.time;
    let mut peak_torque = vec![0.0; motors];
    let mut rms_torque = vec![0.0; motors];
    for m in 0..motors {
        let x: Vec<f64> = trajectory.samples.iter().map(|s| s.tau[m]).collect();
        peak_torque[m] = metrics::peak_abs(t, &x, 0.0, after)?;
        rms_torque[m] = metrics::rms(t, &x, 0.0, tf.max(commands.torque_end))?;
    }
    if let (Drive::OpenLoop, Some(input)) = (&job.drive, commands.torques) {
        // Open loop the torque is a function of time alone: its true peaks and its RMS on a
        // grid far finer than the output's, so that a short motion is not judged by a few
        // samples.
        let end = tf.max(commands.torque_end);
        let command = command_figures(input, motors, end)?;
        for m in 0..motors {
            peak_torque[m] = peak_torque[m].max(command.0[m]);
            rms_torque[m] = command.1[m];
        }
    }
    Ok((peak_torque, rms_torque))
}

/// The metrics of `trajectory`, simulated to `after` under `commands` for `job`.
fn measure<R: FlatRobot + ?Sized>(
    robot: &R,
    trajectory: &Trajectory,
    commands: &Commands,
    job: &Job,
    after: f64,
) -> Result<Metrics, JobError> {
    let spec = robot.spec();
    let (n, motors) = (spec.dof(), spec.motors());
    let (end, tf) = (&job.end, job.time);
    let t: Vec<f64> = trajectory.samples.iter().map(|s| s.t).collect();
    let target = robot.tip(end);
    let tip: Vec<[f64; 2]> = trajectory.samples.iter().map(|s| robot.tip(&s.q)).collect();
    let passive = (motors..n)
        .map(|j| passive_residual(trajectory, &t, (j, end[j]), (tf, after)))
        .collect::<Result<Vec<_>, MetricsError>>()?;
    let err = metrics::distances_mm(&tip, target);
    let at_tf = t
        .iter()
        .position(|&ti| ti >= tf - 1e-12)
        .unwrap_or(t.len() - 1);
    let tip_residual = metrics::residual_vibration(&t, &err, 0.0, tf, after)?;
    // Already within the band at t_f counts as settled at once.
    let settle_time = metrics::settling_time(&t, &err, 0.0, job.band_mm, tf)?.map(|s| s.max(0.0));
    let (peak_torque, rms_torque) =
        torque_figures(trajectory, &t, (commands, job), (motors, after))?;
    let tracking = commands
        .reference
        .map(|r| tracking(r, trajectory, motors, tf))
        .unwrap_or_default();
    Ok(Metrics {
        law: job.law,
        degree: commands.degree,
        tf,
        torque_end: commands.torque_end,
        drive: job.drive.clone(),
        passive,
        tip_error_mm: err[at_tf],
        tip_residual_mm: tip_residual.max_deviation,
        tip_final_mm: err.last().copied().unwrap_or(0.0),
        tip_residual_pp_mm: tip_residual.peak_to_peak,
        settle_time,
        band_mm: job.band_mm,
        peak_torque,
        rms_torque,
        tracking,
        motor_final: (0..motors)
            .map(|j| trajectory.samples.last().map_or(0.0, |s| s.q[j]) - end[j])
            .collect(),
    })
}
