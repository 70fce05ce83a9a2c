//! `flatarm simulate`: the full nonlinear model under a law's torques or a CSV profile, and what
//! is left after the motion.

use super::{load, out};
use crate::args::{MotionArgs, SimulateArgs};
use anyhow::{Context, Result};
use flatarm::FlatRobot;
use flatarm::job;
use flatarm::simulate::{AfterEnd, SampledProfile};
use std::path::Path;

/// Simulates and prints the metrics (a table, or JSON).
pub fn run(path: &Path, args: &MotionArgs, sim: &SimulateArgs) -> Result<()> {
    let robot = load(path)?;
    if sim.profile.is_some() && args.time == Some(flatarm_cli::motion::TimeArg::Min) {
        anyhow::bail!(
            "--time min plans the law's torques; with --profile give the profile's motion time"
        );
    }
    let planned = args.job(&robot)?;
    if let Some(note) = &planned.note {
        // JSON output stays one document; the note then goes to stderr.
        if sim.json {
            eprintln!("{note}");
        } else {
            out(&format!("{note}\n"))?;
        }
    }
    let mut job = planned.job;
    job.window = sim.window;
    job.band_mm = sim.band;
    let (result, source) = match &sim.profile {
        None => (job::run(&robot, &job)?, None),
        Some(csv) => {
            let p = flatarm_cli::io::read_profile(csv, robot.spec().motors())?;
            let after = if sim.hold {
                AfterEnd::Hold
            } else {
                AfterEnd::Zero
            };
            let input = SampledProfile::from_samples(p.dt, &p.tau, after)
                .with_context(|| csv.display().to_string())?;
            let end = input.end_time();
            job.degree = None;
            let r = job::run_input(&robot, &input, end, &job)?;
            (r, Some(csv.display().to_string()))
        }
    };
    let t_end = result.trajectory.samples.last().map_or(0.0, |s| s.t);
    let name = &robot.model().robot.name;
    if sim.json {
        let value = flatarm_cli::io::metrics_json(name, &result.metrics, source.as_deref());
        out(&(serde_json::to_string_pretty(&value)? + "\n"))
    } else {
        out(&flatarm_cli::io::metrics_table(
            name,
            &result.metrics,
            t_end,
            source.as_deref(),
        ))
    }
}
