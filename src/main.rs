//! The `flatarm` command line: checks, plans and simulates any robot YAML at run time, from the
//! same derived model that `flat_robot!` emits.

use clap::{Parser, Subcommand};
use flatarm::dynamic::DynamicRobot;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "flatarm", version, about = "Oscillation-free point-to-point motions for planar differentially flat under-actuated arms")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The balance report and derived constants of a robot.
    Check {
        /// The robot description.
        robot: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => main_job(),
        Some(Command::Check { robot }) => check(&robot),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn load(path: &Path) -> Result<DynamicRobot, String> {
    DynamicRobot::load(path, &path.display().to_string()).map_err(|e| e.to_string())
}

fn check(path: &Path) -> Result<(), String> {
    let robot = load(path)?;
    print!("{}", flatarm::report::check_report(robot.model()));
    Ok(())
}

/// The main job: check every robot in robots/ and print each one's report.
fn main_job() -> Result<(), String> {
    let dir = Path::new("robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("cannot read {}: {e} (run from the repository root)", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    let mut failures = 0;
    for f in &files {
        match load(f) {
            Ok(robot) => println!("{}", flatarm::report::check_report(robot.model())),
            Err(e) => {
                eprintln!("error: {e}");
                failures += 1;
            }
        }
    }
    if failures > 0 { Err(format!("{failures} robot(s) failed their checks")) } else { Ok(()) }
}
