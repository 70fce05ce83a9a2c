//! Every scenario of a report planned and simulated: one job per scenario, run as the `simulate`
//! command would run it.

use super::{MotionSpec, ReportError, Scenario};
use flatarm::FlatRobot;
use flatarm::experiments::job::{self, Job, Outcome};

/// A scenario and what its job gave.
pub(super) type Run = (Scenario, Outcome);

/// The job of `scenario` for `motion`, at the scenario's own time where it has one.
pub(super) fn job_of(motion: &MotionSpec, scenario: &Scenario) -> Job {
    let mut j = motion.job(scenario.law);
    j.degree = Some(scenario.degree);
    match scenario.slowed_to {
        Some(tf) => j.retimed(tf),
        None => j,
    }
}

/// Checks the motion against the robot and runs every scenario.
pub(super) fn run(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    scenarios: &[Scenario],
) -> Result<Vec<Run>, ReportError> {
    let spec = robot.spec();
    (motion.motion)
        .check(name, spec.dof(), spec.motors())
        .map_err(ReportError::Angles)?;
    scenarios
        .iter()
        .map(|s| {
            let o = job::run(robot, &job_of(motion, s)).map_err(|source| ReportError::Job {
                robot: name.to_string(),
                scenario: s.label(),
                source: Box::new(source),
            })?;
            Ok((s.clone(), o))
        })
        .collect()
}
