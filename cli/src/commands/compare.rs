//! `flatarm compare`: the rigid motion unshaped and shaped (ZV, ZVD, EI), the paper's laws, the
//! exact law and the robust ones, side by side on the full nonlinear model: sensitivity to
//! errors in k and c, and the price. Prints a table and writes two SVG plots.

use super::{load, out};
use crate::args::{LimitArgs, ModeArg, MotionFlags, SettleArgs};
use anyhow::{Context, Result, bail};
use clap::Args;
use flatarm::FlatRobot;
use flatarm::experiments::compare::{self, Setup};
use flatarm::experiments::sweep::{self, SweepOptions};
use flatarm::motion::laws::Mode;
use flatarm_cli::io::{Output, check_folder, check_outputs};
use flatarm_cli::motion::{MotionDeg, TimeArg};
use flatarm_cli::progress::SweepBar;
use flatarm_cli::render::compare as render;
use flatarm_cli::tape_robot::TapeRobot;
use std::path::{Path, PathBuf};

/// The arguments of `compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The motion: --from and --to, and --time, the total time every method takes, s (a shaper
    /// longer than this is reported as not fitting), or `best`: the race, each method's shortest
    /// total time that settles within --residual (or --tip) for every k and c within --k-error
    /// and --c-error, within the motor limits. No via points: the shapers shape one rest-to-rest
    /// motion.
    #[command(flatten)]
    pub motion: MotionFlags,
    /// torque: every method's torques applied open loop (shapers on the roots of D_T);
    /// position: ideal position control along every method's motor angles (shapers on D_P).
    #[arg(long, value_enum, default_value_t = ModeArg::Position)]
    pub mode: ModeArg,
    /// Largest relative error in k and in c swept (0.3: -30 % .. +30 %).
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub span: f64,
    /// Errors per curve, evenly spaced over [-span, span] (odd, so that 0 is one of them;
    /// 13 with the default span steps by 5 %).
    #[arg(long, default_value_t = 13)]
    pub points: usize,
    /// Degree of the rigid rest-to-rest polynomials (odd, >= 3; 7: jerk-limited).
    #[arg(long, default_value_t = 7)]
    pub rigid_degree: usize,
    /// How long the residual is watched after the motion, s.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub window: f64,
    /// Output folder: writes `OUT/<robot>/compare_<mode>_k.svg` and `compare_<mode>_c.svg`
    /// (with --time best: `race_<mode>.svg`).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub limits: LimitArgs,
    #[command(flatten)]
    pub settle: SettleArgs,
}

/// Runs the comparison and prints and plots it.
pub fn run(path: &Path, args: &CompareArgs) -> Result<()> {
    check_folder("--out", &args.out).map_err(anyhow::Error::msg)?;
    let robot = load(path)?;
    let mode: Mode = args.mode.into();
    let dir = args.out.join(&robot.model().robot.name);
    check_folder("--out", &dir).map_err(anyhow::Error::msg)?;
    let files = ["k", "c"].map(|which| dir.join(format!("compare_{mode}_{which}.svg")));
    let outputs = files.each_ref().map(|f| ("--out", Output::File(f)));
    check_outputs(&[("ROBOT", path)], &outputs).map_err(anyhow::Error::msg)?;
    let spec = robot.spec();
    let motion = checked_motion(&spec, args)?;
    let time = match motion.time {
        TimeArg::Fixed(t) if t.is_finite() && t > 0.0 => t,
        TimeArg::Fixed(t) => bail!("--time must be a finite number of seconds > 0 (got {t})"),
        TimeArg::Min => bail!(
            "compare runs every method in one time: give it in seconds, or `best` for each \
             method's shortest time to the same specification"
        ),
        TimeArg::Best => return race(&robot, args, &motion, (&dir, path)),
    };
    let errors = sweep::symmetric_errors(args.span, args.points);
    // The exact law at this time against the motor limits first: a time no law can make is
    // refused before every method is swept.
    let limits = args.limits.resolve(&robot)?;
    let mut job = motion.job(flatarm::Law::Exact);
    crate::args::within_limits(&robot, &mut job, &limits, TimeArg::Fixed(time))?;
    let setup = Setup {
        start: job.start.clone(),
        end: job.end.clone(),
        time,
        mode,
        k_errors: errors.clone(),
        c_errors: errors,
        rigid_degree: args.rigid_degree,
        options: SweepOptions {
            window: args.window,
            ..SweepOptions::default()
        },
    };
    let methods = methods_for(mode, spec.passive_count());
    let total = (methods.len() * 2 * args.points) as u64;
    let bar = SweepBar::new("compare", total);
    let update = |done: usize, all: usize| bar.update(done, all);
    let rows = compare::compare(&spec, &setup, &methods, &update);
    bar.finish();
    let rows = rows?;
    let name = &robot.model().robot.name;
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for ((stiffness, which), file) in [(true, "k"), (false, "c")].into_iter().zip(&files) {
        let title = format!("{name}: residual against the error in {which}, {mode} mode, {time} s");
        let svg = render::curves_svg(&rows, stiffness, &title)?;
        flatarm_cli::io::write_atomic(file, svg.as_bytes())?;
        written.push(file.display().to_string());
    }
    out(&format!(
        "{name}: {}\nwrote {}\n",
        render::table(&rows, mode, time, args.span),
        written.join(" and ")
    ))
}

/// The motion of `args` checked against the arm (one rest-to-rest motion), and the sweep's span
/// and points.
fn checked_motion(spec: &flatarm::Spec, args: &CompareArgs) -> Result<MotionDeg> {
    let motion = args.motion.motion(None, "")?;
    motion
        .check(spec.name, spec.dof(), spec.motors())
        .map_err(anyhow::Error::msg)?;
    if !motion.via.is_empty() {
        bail!(
            "compare runs one rest-to-rest motion (the shapers shape it whole): drop --via, or \
             see the via points' motion with `simulate` or `report`"
        );
    }
    if !(args.span.is_finite() && args.span > 0.0 && args.span < 1.0) {
        bail!("--span must be a number in (0, 1) (got {})", args.span);
    }
    if args.points < 3 || args.points.is_multiple_of(2) {
        bail!(
            "--points must be odd and at least 3, so that 0 is swept (got {})",
            args.points
        );
    }
    Ok(motion)
}

/// The methods compared in `mode` on an arm with `passive` passive joints; a note on stderr
/// names those left out because their polynomials would need too high a degree.
fn methods_for(mode: Mode, passive: usize) -> Vec<compare::Method> {
    let methods = compare::default_methods(mode, passive);
    let dropped: Vec<String> = compare::default_methods(mode, 0)
        .iter()
        .filter(|m| !methods.contains(m))
        .map(ToString::to_string)
        .collect();
    if !dropped.is_empty() {
        eprintln!(
            "note: {} left out: with {passive} passive joints their polynomials need a degree \
             above {}",
            dropped.join(", "),
            flatarm::motion::plan::MAX_DEGREE
        );
    }
    methods
}

/// `compare --time best`: the race to one specification, as a table and a bar chart.
fn race(
    robot: &TapeRobot,
    args: &CompareArgs,
    motion: &MotionDeg,
    (dir, path): (&Path, &Path),
) -> Result<()> {
    let file = dir.join(format!("race_{}.svg", Mode::from(args.mode)));
    check_outputs(&[("ROBOT", path)], &[("--out", Output::File(&file))])
        .map_err(anyhow::Error::msg)?;
    let limits = args.limits.resolve(robot)?;
    let requirement = args.settle.requirement(robot, limits, args.mode.into())?;
    let job = motion.job(flatarm::Law::Exact);
    let entrants =
        requirement.laws().len() + 2 + 2 * flatarm::experiments::shaping::ShaperKind::ALL.len();
    let bar = SweepBar::new("racing every method to the specification", entrants as u64);
    let update = |done: usize, all: usize| bar.update(done, all);
    let result = flatarm::experiments::best::race::race(robot, &job, &requirement, &update);
    bar.finish();
    let race = result
        .map_err(|e| anyhow::anyhow!(flatarm_cli::render::choice::error_text(&requirement, &e)))?;
    let name = &robot.model().robot.name;
    let title = format!(
        "{name}: time to settle within spec, {} mode",
        Mode::from(args.mode)
    );
    let svg = flatarm_cli::plot::bars_svg(
        &flatarm_cli::render::choice::race_bars(&race, &title),
        900,
        700,
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    flatarm_cli::io::write_atomic(&file, svg.as_bytes())?;
    out(&format!(
        "{name}: {}wrote {}\n",
        flatarm_cli::render::choice::race_table(&race),
        file.display()
    ))
}
