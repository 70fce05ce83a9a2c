//! `flatarm plan`: the motor torque profile of a planned motion, as CSV (and, with `--svg`, the
//! end-effector path through the via points).

use super::{load, out};
use crate::args::MotionArgs;
use anyhow::{Context, Result};
use std::path::Path;

/// Plans the motion and writes its torques sampled at `rate` Hz to `csv`, and its path to `svg`.
pub fn run(
    path: &Path,
    args: &MotionArgs,
    rate: f64,
    csv: &Path,
    svg: Option<&Path>,
) -> Result<()> {
    let robot = load(path)?;
    let planned = args.job(&robot)?;
    let job = &planned.job;
    let degree = job.y1_degree(flatarm::FlatRobot::spec(&robot).passive_count());
    let motion = job.motion(&robot)?;
    let profile = motion.sample(rate)?;
    flatarm_cli::io::write_profile(csv, &profile.t, &profile.tau)?;
    if let Some(note) = &planned.note {
        out(&format!("{note}\n"))?;
    }
    let via = match job.via.len() {
        0 => String::new(),
        k => format!(", {k} via points ({})", job.via_kind.name()),
    };
    out(&format!(
        "wrote {}: {} samples at {} Hz, {} law, degree {degree}, {:.4} s{via}\n",
        csv.display(),
        profile.t.len(),
        rate,
        job.law,
        motion.end_time()
    ))?;
    if let Some(svg) = svg {
        let plot = flatarm_cli::via::via_path(&motion, 600);
        let text =
            flatarm_cli::plot::to_svg(&plot, 800, 600).map_err(|e| anyhow::anyhow!("{e}"))?;
        std::fs::write(svg, text).with_context(|| format!("cannot write {}", svg.display()))?;
        out(&format!("wrote {}: the end-effector path\n", svg.display()))?;
    }
    Ok(())
}
