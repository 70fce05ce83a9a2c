//! `flatarm report`: every law's run, the figures and the datasheet for one robot.

use super::{load, out};
use anyhow::{Result, anyhow};
use flatarm::FlatRobot;
use flatarm_cli::figures;
use std::path::Path;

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
    let motion =
        figures::motion_of(&robot.model().robot, from, to, time, window).map_err(|e| anyhow!(e))?;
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
