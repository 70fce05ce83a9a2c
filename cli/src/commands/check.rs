//! `flatarm check ROBOT.yaml`: the balance report, derived constants and tail modes.

use super::{load, out};
use anyhow::Result;
use std::path::Path;

/// Prints the check report of the robot at `path`.
pub fn run(path: &Path) -> Result<()> {
    let robot = load(path)?;
    out(&flatarm_cli::render::check::check_text(robot.model()))
}
