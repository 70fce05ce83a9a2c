//! `flatarm plan`: the motor torque profile of a planned motion, as CSV.

use super::{load, out};
use crate::args::MotionArgs;
use anyhow::Result;
use std::path::Path;

/// Plans the motion and writes its torques sampled at `rate` Hz to `csv`.
pub fn run(path: &Path, args: &MotionArgs, rate: f64, csv: &Path) -> Result<()> {
    let robot = load(path)?;
    let job = args.job(&robot)?;
    let degree = job.y1_degree(flatarm::FlatRobot::spec(&robot).passive_count());
    let motion = job.motion(&robot)?;
    let profile = motion.sample(rate)?;
    flatarm_cli::io::write_profile(csv, &profile.t, &profile.tau)?;
    out(&format!(
        "wrote {}: {} samples at {} Hz, {} law, degree {degree}, {:.4} s\n",
        csv.display(),
        profile.t.len(),
        rate,
        job.law,
        motion.end_time()
    ))
}
