//! One module per command.

pub mod check;
pub mod compare;
pub mod identify;
pub mod main_job;
pub mod online;
pub mod plan;
pub mod report;
pub mod simulate;

use anyhow::{Context, Result};
use flatarm_cli::tape_robot::TapeRobot;
use std::path::Path;

/// Writes to stdout; a closed pipe (`flatarm ... | head`) ends the output quietly, not a panic.
pub fn out(text: &str) -> Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("cannot write the output")
        }
        _ => Ok(()),
    }
}

/// The run-time model of the robot YAML at `path`.
pub fn load(path: &Path) -> Result<TapeRobot> {
    Ok(TapeRobot::load(path, &path.display().to_string())?)
}
