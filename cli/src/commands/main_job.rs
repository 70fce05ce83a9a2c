//! The main job (`flatarm` without a command, `cargo run --release`): for every robot in
//! `robots/`, the check report, then its reference motion planned and simulated under every law,
//! the figures and a datasheet in `out/<robot>/`, the summary table, and the table of the
//! profiles replayed at 2 kHz through the Newton-Euler model. The robots run through
//! the code `flat_robot!` generated for them ([`flatarm_cli::robots`]); a YAML file that is not
//! compiled in (added after the build) runs through its run-time model, and says so.

use super::{load, out};
use anyhow::{Context, Result, anyhow, bail};
use flatarm::FlatRobot;
use flatarm::motion::laws::{self, Motion};
use flatarm::motion::plan::Plan;
use flatarm_cli::render::replay;
use flatarm_cli::report;
use std::path::{Path, PathBuf};

/// Runs the main job from the repository root.
pub fn run() -> Result<()> {
    let files = robot_files(Path::new("robots"))?;
    let mut failures = 0;
    let mut reports = Vec::new();
    let mut replays = Vec::new();
    for f in &files {
        let dynamic = match load(f) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e:#}");
                failures += 1;
                continue;
            }
        };
        let model = dynamic.model();
        out(&(flatarm_cli::render::check::check_text(model) + "\n"))?;
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        let compiled = flatarm_cli::robots::compiled(name);
        let robot: &(dyn FlatRobot + Sync) = match compiled {
            Some(r) => r,
            None => {
                out(&format!(
                    "note: {} is not compiled into this binary; its run-time model is used\n",
                    f.display()
                ))?;
                &dynamic
            }
        };
        if model.robot.motion.is_some() {
            let motion = report::motion_of(&model.robot, robot, 2.0).map_err(|e| anyhow!(e))?;
            let scenarios = report::scenarios_for(&robot.spec());
            reports.push(
                report::report(robot, model, &motion, &scenarios, Path::new("out"))
                    .map_err(|e| anyhow!(e))?,
            );
            for row in replay_rows(robot, &motion).map_err(|e| anyhow!("{}: {e}", f.display()))? {
                replays.push((model.robot.name.clone(), row));
            }
        }
    }
    out(&report::summary(&reports))?;
    out(&report::amplification_warnings(&reports))?;
    out(&format!("\n{}", replay::table(&replays)))?;
    for r in &reports {
        out(&format!(
            "wrote {} and {} SVG plots\n",
            r.html.display(),
            r.svgs.len()
        ))?;
    }
    if failures > 0 {
        bail!("{failures} robot(s) failed their checks");
    }
    Ok(())
}

/// The robot descriptions (`*.yaml`) in `dir`, sorted.
fn robot_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| {
            format!(
                "cannot read {} (run from the repository root)",
                dir.display()
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Each law of the replay table, planned for `motion` and its torques replayed at 2 kHz as a
/// motor drive would (linear interpolation) on the Newton-Euler model.
fn replay_rows(
    robot: &(dyn FlatRobot + Sync),
    motion: &report::MotionSpec,
) -> Result<Vec<replay::ReplayRow>> {
    let job = motion.job(flatarm::motion::laws::Law::Exact);
    let p = robot.spec().passive_count();
    let mut rows = Vec::new();
    for (law, degree) in replay::rows_for(&robot.spec()) {
        let plan = Plan::new(&job.start, &job.end, p, job.time, degree)?;
        let m = if law == flatarm::motion::laws::Law::Coulomb {
            // Its torque steps half-way between the 2 kHz samples, as `plan` writes it.
            let options = flatarm::motion::laws::coulomb::CoulombOptions {
                sample_step: Some(1.0 / 2000.0),
                ..Default::default()
            };
            Motion::coulomb(robot, plan, options, true)?
        } else {
            Motion::new(robot, plan, law)?
        };
        rows.push(replay::ReplayRow {
            law,
            degree,
            replay: laws::replay_sampled(&m, 2000.0, motion.window)?,
        });
    }
    Ok(rows)
}
