//! Whether an open-loop run's error is the law's, or the integrator's own error grown by an
//! unstable open loop.
//!
//! Even torques exact for the model (the exact law's) drive a motion that need not be stable: on a
//! long chain of light links ahead of a heavy tail (the 16-link bench arm, 10 deg per joint in
//! 2 s), the integrator's 1e-10 relative error grows to tens of degrees of tracking error within
//! the motion, and tightening the tolerance only delays it. No torque law can fix that, and on a
//! real arm every model error grows the same way; what it needs is feedback. So a large open-loop
//! error is only reported as the law's after a second run with a looser tolerance agrees with
//! the first: when the two runs differ from each other by a fair part of what they differ from
//! the plan, the error is amplified integration error.

use crate::FlatRobot;
use crate::experiments::job::{self, Commands, Drive, Job, JobError, Outcome};

/// How much looser the check run's tolerances are than the job's.
pub const LOOSER: f64 = 100.0;

/// Below this tracking error (rad) a run is not checked: it is too small to mislead.
pub const FLOOR: f64 = 1e-6;

/// The runs count as disagreeing when they differ from each other by more than this fraction of
/// the first run's error from the plan.
pub const DISAGREEMENT: f64 = 0.1;

/// An open-loop run whose error is amplified integration error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Amplification {
    /// The job's relative tolerance and the check run's.
    pub rtol: [f64; 2],
    /// The job's run: its largest motor-joint distance from the plan, rad.
    pub error: f64,
    /// The largest distance between the two runs' joint angles at the same time, rad.
    pub divergence: f64,
}

/// Checks an open-loop `outcome` of `commands` under `job` (from [`job::run_commands`]) by a
/// second simulation with [`LOOSER`] tolerances. `None` when the run is not open loop, has no
/// reference to measure tracking against, is within [`FLOOR`] of its plan, or the two runs agree
/// (within [`DISAGREEMENT`]).
///
/// # Errors
/// As [`job::run_commands`], for the check run.
pub fn check<R: FlatRobot + ?Sized>(
    robot: &R,
    commands: &Commands,
    job: &Job,
    outcome: &Outcome,
) -> Result<Option<Amplification>, JobError> {
    let error = outcome
        .metrics
        .tracking
        .iter()
        .map(|t| t.during.max(t.after))
        .fold(0.0, f64::max);
    // `f64::max` skips NaN, so `error` is a number.
    if job.drive != Drive::OpenLoop || error <= FLOOR {
        return Ok(None);
    }
    let mut loose = job.clone();
    loose.integrator.rtol *= LOOSER;
    loose.integrator.atol *= LOOSER;
    let other = job::run_commands(robot, commands, &loose)?;
    // Both runs sample the same output grid (the same step and end).
    let divergence = outcome
        .trajectory
        .samples
        .iter()
        .zip(&other.trajectory.samples)
        .flat_map(|(a, b)| a.q.iter().zip(&b.q).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    Ok(
        (divergence > DISAGREEMENT * error).then_some(Amplification {
            rtol: [job.integrator.rtol, loose.integrator.rtol],
            error,
            divergence,
        }),
    )
}

/// [`check`] for an outcome of [`job::run`]: the job's planned motion as the torques and the
/// reference.
///
/// # Errors
/// As [`job::run`], for the check run.
pub fn check_run<R: FlatRobot + ?Sized>(
    robot: &R,
    job: &Job,
    outcome: &Outcome,
) -> Result<Option<Amplification>, JobError> {
    let motion = job.motion(robot)?;
    check(robot, &Commands::planned(&motion, job), job, outcome)
}

impl std::fmt::Display for Amplification {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [tight, loose] = self.rtol;
        write!(
            f,
            "this open-loop motion amplifies small errors: a second simulation with {LOOSER}x \
             looser integrator tolerances (rtol {loose:e}) ends up to {:.4} deg from this one, \
             against {:.4} deg between this one and the plan. The tracking error is the \
             integrator's own error (rtol {tight:e}) grown by an unstable open loop, not the \
             law's; on a real arm any model error grows the same way. Close the loop around the \
             planned torques (a servo on the motor joints, or position control)",
            self.divergence.to_degrees(),
            self.error.to_degrees()
        )
    }
}
