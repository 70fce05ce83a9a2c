//! `flatarm report`: every law's run, the figures and the datasheet for one robot.

use super::{load, out};
use anyhow::{Result, anyhow};
use flatarm::FlatRobot;
use flatarm_cli::dynamic::DynamicRobot;
use flatarm_cli::figures::{self, MotionSpec};
use std::path::Path;

/// The motion to report on: the command line's, else the YAML's `motion` section.
pub fn motion_of(
    robot: &DynamicRobot,
    from: Option<Vec<f64>>,
    to: Option<Vec<f64>>,
    time: Option<f64>,
    window: f64,
) -> Result<MotionSpec> {
    figures::motion_of(&robot.model().robot, from, to, time, window).map_err(|e| anyhow!(e))
}

/// Writes `dir/<robot>/` and prints the summary.
pub fn run(
    path: &Path,
    from: Option<Vec<f64>>,
    to: Option<Vec<f64>>,
    time: Option<f64>,
    window: f64,
    dir: &Path,
) -> Result<()> {
    let robot = load(path)?;
    let motion = motion_of(&robot, from, to, time, window)?;
    let scenarios = figures::default_scenarios(robot.spec().passive_count());
    let rep =
        figures::report(&robot, robot.model(), &motion, &scenarios, dir).map_err(|e| anyhow!(e))?;
    out(&format!(
        "{}\nwrote {} and {} SVG plots\n",
        figures::summary(std::slice::from_ref(&rep)),
        rep.html.display(),
        rep.svgs.len()
    ))
}
