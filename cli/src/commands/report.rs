//! `flatarm report`: every law's run, the figures and the datasheet for one robot.

use super::{load, out};
use crate::args::{LimitArgs, SettleArgs, within_limits};
use anyhow::{Result, anyhow, bail};
use flatarm::FlatRobot;
use flatarm::motion::laws::Law;
use flatarm::motion::plan::ViaKind;
use flatarm_cli::dynamic::DynamicRobot;
use flatarm_cli::figures::{self, MotionSpec};
use flatarm_cli::io::{Output, check_folder, check_outputs};
use flatarm_cli::motion::{TimeArg, ViaDeg};
use std::path::Path;

/// The report's motion time: `--time min` resolved under the exact law (the law a user would
/// run), and any time checked against the motor limits (through the via points, if any); with a
/// note to print.
fn resolve_time(
    robot: &DynamicRobot,
    spec: &MotionSpec,
    time: Option<TimeArg>,
    limits: &LimitArgs,
) -> Result<(f64, Option<String>)> {
    let limits = limits.resolve(robot)?;
    let mut job = spec.job(Law::Exact);
    let time = time.unwrap_or(TimeArg::Fixed(spec.time));
    let note = within_limits(robot, &mut job, &limits, time)?;
    Ok((job.time, note))
}

/// The motion as given on the command line; what is missing comes from the YAML's `motion`.
pub struct Given {
    /// `--from`, degrees.
    pub from: Option<Vec<f64>>,
    /// `--to`, degrees.
    pub to: Option<Vec<f64>>,
    /// `--via` and `--via-kind`.
    pub via: Option<(Vec<ViaDeg>, ViaKind)>,
}

/// Writes `dir/<robot>/` and prints the summary.
pub fn run(
    path: &Path,
    Given { from, to, via }: Given,
    (time, limits, settle): (Option<TimeArg>, &LimitArgs, &SettleArgs),
    window: f64,
    (dir, quick): (&Path, bool),
) -> Result<()> {
    check_folder("--out", dir).map_err(anyhow::Error::msg)?;
    let robot = load(path)?;
    let folder = dir.join(&robot.model().robot.name);
    check_folder("--out", &folder).map_err(anyhow::Error::msg)?;
    let written = Output::Files {
        dir: &folder,
        extensions: &["svg", "html"],
    };
    check_outputs(&[("ROBOT", path)], &[("--out", written)]).map_err(anyhow::Error::msg)?;
    let fixed = match time {
        Some(TimeArg::Fixed(t)) => Some(t),
        // A placeholder the search starts from: the YAML's time, else 1 s.
        Some(TimeArg::Min | TimeArg::Best) => {
            Some(robot.model().robot.motion.as_ref().map_or(1.0, |m| m.time))
        }
        None => None,
    };
    let mut motion = figures::motion_of(&robot.model().robot, from, to, fixed, window)
        .map_err(|e| anyhow!(e))?;
    if let Some((points, kind)) = via {
        if matches!(time, Some(TimeArg::Min | TimeArg::Best)) {
            bail!(
                "--time min and --time best plan a single rest-to-rest motion; with via points \
                 give the motion time and the via points' times"
            );
        }
        motion.via = points;
        motion.via_kind = kind;
    }
    let (tf, note) = if time == Some(TimeArg::Best) {
        // The chosen motion's time: each law then runs at it, or at its own shortest time
        // within the arm's limits.
        let limits = limits.resolve(&robot)?;
        let mode = flatarm::motion::laws::Mode::Torque;
        let requirement = settle.requirement(&robot, limits, mode)?;
        let choice = crate::args::choose_best(&robot, &motion.job(Law::Exact), &requirement)?;
        (
            choice.job.time,
            Some(flatarm_cli::choice::decision(&choice)),
        )
    } else {
        resolve_time(&robot, &motion, time, limits)?
    };
    motion.time = tf;
    if let Some(note) = note {
        let law = if time == Some(TimeArg::Best) {
            ""
        } else {
            " (exact law)"
        };
        out(&format!("{note}{law}\n"))?;
    }
    let scenarios = figures::scenarios_for(&robot.spec());
    let options = figures::ReportOptions {
        recommend: !quick,
        race: !quick,
        ..figures::ReportOptions::default()
    };
    let rep = figures::report_with(&robot, robot.model(), &motion, &scenarios, &options, dir)
        .map_err(|e| anyhow!(e))?;
    let reports = std::slice::from_ref(&rep);
    out(&format!(
        "{}{}\nwrote {} and {} SVG plots\n",
        figures::summary(reports),
        figures::amplification_warnings(reports),
        rep.html.display(),
        rep.svgs.len()
    ))
}
