//! `flatarm report`: every law's run, the figures and the datasheet for one robot.

use super::{load, out};
use crate::args::{LimitArgs, MotionFlags, SettleArgs, within_limits};
use anyhow::{Result, anyhow};
use clap::Args;
use flatarm::FlatRobot;
use flatarm::motion::laws::Law;
use flatarm_cli::io::{Output, check_folder, check_outputs};
use flatarm_cli::motion::{MotionDeg, TimeArg};
use flatarm_cli::report::{self, MotionSpec};
use flatarm_cli::tape_robot::TapeRobot;
use std::path::{Path, PathBuf};

/// The arguments of `report`.
#[derive(Args)]
pub struct ReportArgs {
    /// The motion (with --via, the report also draws the end-effector path through the via
    /// points); each flag left out comes from the YAML's `motion` section. `--time min` is the
    /// shortest within the motor limits under the exact law; `--time best` the chosen motion's
    /// time (`plan --time best`), with its decision printed.
    #[command(flatten)]
    pub motion: MotionFlags,
    #[command(flatten)]
    pub limits: LimitArgs,
    #[command(flatten)]
    pub settle: SettleArgs,
    /// How long to watch after t_f, s.
    #[arg(long, default_value_t = 2.0)]
    pub window: f64,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Leave out the recommended motion and the race to the robot file's `settle`
    /// tolerance (a few seconds per robot in a release build, minutes unoptimised).
    #[arg(long)]
    pub quick: bool,
}

/// The report's motion time: `--time min` resolved under the exact law (the law a user would
/// run), and any time checked against the motor limits (through the via points, if any); with a
/// note to print.
fn resolve_time(
    robot: &TapeRobot,
    motion: &MotionDeg,
    limits: &LimitArgs,
) -> Result<(f64, Option<String>)> {
    let limits = limits.resolve(robot)?;
    let mut job = motion.job(Law::Exact);
    let note = within_limits(robot, &mut job, &limits, motion.time)?;
    Ok((job.time, note))
}

/// Writes `OUT/<robot>/` and prints the summary.
pub fn run(path: &Path, args: &ReportArgs) -> Result<()> {
    let dir = &args.out;
    check_folder("--out", dir).map_err(anyhow::Error::msg)?;
    let robot = load(path)?;
    let folder = dir.join(&robot.model().robot.name);
    check_folder("--out", &folder).map_err(anyhow::Error::msg)?;
    let written = Output::Files {
        dir: &folder,
        extensions: &["svg", "html"],
    };
    check_outputs(&[("ROBOT", path)], &[("--out", written)]).map_err(anyhow::Error::msg)?;
    let section = report::motion_section(&robot.model().robot);
    let mut motion = (args.motion).motion(
        section.as_ref(),
        " (or a `motion` section in the YAML, see docs/robot-format.md)",
    )?;
    let spec = robot.spec();
    (motion.check(spec.name, spec.dof(), spec.motors())).map_err(anyhow::Error::msg)?;
    let best = motion.time == TimeArg::Best;
    let (tf, note) = if best {
        // The chosen motion's time: each law then runs at it, or at its own shortest time
        // within the arm's limits.
        let limits = args.limits.resolve(&robot)?;
        let mode = flatarm::motion::laws::Mode::Torque;
        let requirement = args.settle.requirement(&robot, limits, mode)?;
        let choice = crate::args::choose_best(&robot, &motion.job(Law::Exact), &requirement)?;
        (
            choice.job.time,
            Some(flatarm_cli::render::choice::decision(&choice)),
        )
    } else {
        resolve_time(&robot, &motion, &args.limits)?
    };
    motion.time = TimeArg::Fixed(tf);
    if let Some(note) = note {
        let law = if best { "" } else { " (exact law)" };
        out(&format!("{note}{law}\n"))?;
    }
    let scenarios = report::scenarios_for(&spec);
    let options = report::ReportOptions {
        recommend: !args.quick,
        race: !args.quick,
        ..report::ReportOptions::default()
    };
    let motion = MotionSpec::checked(motion, &robot, args.window).map_err(|e| anyhow!(e))?;
    let rep = report::report_with(&robot, robot.model(), &motion, &scenarios, &options, dir)
        .map_err(|e| anyhow!(e))?;
    let reports = std::slice::from_ref(&rep);
    out(&format!(
        "{}{}\nwrote {} and {} SVG plots\n",
        report::summary(reports),
        report::amplification_warnings(reports),
        rep.html.display(),
        rep.svgs.len()
    ))
}
