//! The `flatarm` command line: checks, plans and simulates any robot YAML at run time, from the
//! same derived model that `flat_robot!` emits (no recompilation).

use clap::{Args, Parser, Subcommand};
use flatarm::FlatRobot;
use flatarm::job::{self, Job};
use flatarm::laws::Law;
use flatarm::simulate::{AfterEnd, SampledProfile};
use flatarm_cli::dynamic::DynamicRobot;
use flatarm_cli::figures::{self, MotionSpec};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flatarm",
    version,
    about = "Oscillation-free point-to-point motions for planar differentially flat under-actuated arms",
    long_about = "Without a command: check every robot in robots/ and print each one's report."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The balance report and derived constants of a robot.
    Check {
        /// The robot description (YAML).
        robot: PathBuf,
    },
    /// Plan a rest-to-rest motion and write its motor torque profile as CSV.
    Plan {
        /// The robot description (YAML).
        robot: PathBuf,
        #[command(flatten)]
        motion: MotionArgs,
        /// Sample rate of the profile, Hz.
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Output file: header `t,tau_1,...,tau_m` (s, N m), one row per sample, uniform step.
        #[arg(long)]
        csv: PathBuf,
    },
    /// Simulate the full nonlinear model under a planned motion's torques (or a CSV profile) and
    /// print what is left after the motion.
    Simulate {
        /// The robot description (YAML).
        robot: PathBuf,
        #[command(flatten)]
        motion: MotionArgs,
        /// Apply this CSV torque profile (as `plan` writes it) instead of the law's torques,
        /// linearly interpolated; `--law` and `--degree` then only describe the plan it came from.
        #[arg(long)]
        profile: Option<PathBuf>,
        /// With --profile: hold the last torques after the profile ends (default: zero).
        #[arg(long)]
        hold: bool,
        /// How long to watch after t_f, s.
        #[arg(long, default_value_t = 2.0)]
        window: f64,
        /// End-effector settling band, mm.
        #[arg(long, default_value_t = 0.1)]
        band: f64,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Plan and simulate a motion under every torque law and write SVG plots and an HTML
    /// datasheet to OUT/<robot>/ (the motion defaults to the one in the YAML's `motion` section).
    Report {
        /// The robot description (YAML).
        robot: PathBuf,
        /// Start joint angles, degrees, comma-separated (passive joints 0).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        from: Option<Vec<f64>>,
        /// End joint angles, degrees, comma-separated (passive joints 0).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        to: Option<Vec<f64>>,
        /// Motion time t_f, s.
        #[arg(long, allow_hyphen_values = true)]
        time: Option<f64>,
        /// How long to watch after t_f, s.
        #[arg(long, default_value_t = 2.0)]
        window: f64,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

#[derive(Args)]
struct MotionArgs {
    /// Start joint angles, degrees, comma-separated (passive joints 0).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    from: Vec<f64>,
    /// End joint angles, degrees, comma-separated (passive joints 0).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    to: Vec<f64>,
    /// Motion time t_f, s.
    #[arg(long, allow_hyphen_values = true)]
    time: f64,
    /// Torque law: frictionless, first-order, order:M or exact.
    #[arg(long, default_value = "first-order", value_parser = flatarm_cli::io::parse_law)]
    law: Law,
    /// Degree of the y1 polynomial (default: the least the law accepts; 13 for exact).
    #[arg(long)]
    degree: Option<usize>,
}

impl MotionArgs {
    fn job(&self, robot: &DynamicRobot) -> Result<Job, String> {
        let n = robot.spec().dof();
        for (what, v) in [("--from", &self.from), ("--to", &self.to)] {
            if v.len() != n {
                return Err(format!(
                    "{what} needs {n} joint angles in degrees for {} (got {})",
                    robot.spec().name,
                    v.len()
                ));
            }
        }
        let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<_>>();
        let mut job = Job::new(rad(&self.from), rad(&self.to), self.time, self.law);
        job.degree = self.degree;
        Ok(job)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => main_job(),
        Some(Command::Check { robot }) => check(&robot),
        Some(Command::Plan {
            robot,
            motion,
            rate,
            csv,
        }) => plan(&robot, &motion, rate, &csv),
        Some(Command::Simulate {
            robot,
            motion,
            profile,
            hold,
            window,
            band,
            json,
        }) => simulate(
            &robot,
            &motion,
            profile.as_deref(),
            hold,
            window,
            band,
            json,
        ),
        Some(Command::Report {
            robot,
            from,
            to,
            time,
            window,
            out: dir,
        }) => report(&robot, from, to, time, window, &dir),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Writes to stdout; a closed pipe (`flatarm ... | head`) ends the output quietly, not a panic.
fn out(text: &str) -> Result<(), String> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write the output: {e}"))
        }
        _ => Ok(()),
    }
}

fn load(path: &Path) -> Result<DynamicRobot, String> {
    DynamicRobot::load(path, &path.display().to_string()).map_err(|e| e.to_string())
}

fn check(path: &Path) -> Result<(), String> {
    let robot = load(path)?;
    out(&flatarm_cli::report::check_report(robot.model()))
}

fn plan(path: &Path, args: &MotionArgs, rate: f64, csv: &Path) -> Result<(), String> {
    let robot = load(path)?;
    let job = args.job(&robot)?;
    let degree = job.y1_degree(robot.spec().passive_count());
    let motion = job.motion(&robot).map_err(|e| e.to_string())?;
    let profile = motion.sample(rate).map_err(|e| e.to_string())?;
    flatarm_cli::io::write_profile(csv, &profile.t, &profile.tau)?;
    out(&format!(
        "wrote {}: {} samples at {} Hz, {} law, y1 degree {degree}, {:.4} s\n",
        csv.display(),
        profile.t.len(),
        rate,
        job.law,
        motion.end_time()
    ))
}

fn simulate(
    path: &Path,
    args: &MotionArgs,
    profile: Option<&Path>,
    hold: bool,
    window: f64,
    band: f64,
    json: bool,
) -> Result<(), String> {
    let robot = load(path)?;
    let mut job = args.job(&robot)?;
    job.window = window;
    job.band_mm = band;
    let result = match profile {
        None => job::run(&robot, &job).map_err(|e| e.to_string())?,
        Some(csv) => {
            let p = flatarm_cli::io::read_profile(csv, robot.spec().motors())?;
            let after = if hold { AfterEnd::Hold } else { AfterEnd::Zero };
            let input = SampledProfile::from_samples(p.dt, &p.tau, after)
                .map_err(|e| format!("{}: {e}", csv.display()))?;
            let end = input.end_time();
            job.degree = None;
            job::run_input(&robot, &input, end, &job).map_err(|e| e.to_string())?
        }
    };
    let t_end = result.trajectory.samples.last().map_or(0.0, |s| s.t);
    let name = &robot.model().robot.name;
    if json {
        let text =
            serde_json::to_string_pretty(&flatarm_cli::io::metrics_json(name, &result.metrics))
                .map_err(|e| e.to_string())?;
        out(&(text + "\n"))
    } else {
        out(&flatarm_cli::io::metrics_table(
            name,
            &result.metrics,
            t_end,
        ))
    }
}

/// The motion to report on: the command line's, else the YAML's `motion` section.
fn motion_of(
    robot: &DynamicRobot,
    from: Option<Vec<f64>>,
    to: Option<Vec<f64>>,
    time: Option<f64>,
    window: f64,
) -> Result<MotionSpec, String> {
    let r = &robot.model().robot;
    let given = r.motion.as_ref();
    let missing = |what: &str| {
        format!(
            "{}: give --{what} (or a `motion` section in the YAML, see docs/robot-format.md)",
            r.file
        )
    };
    Ok(MotionSpec {
        from_deg: from
            .or_else(|| given.map(|m| m.from_deg.clone()))
            .ok_or_else(|| missing("from"))?,
        to_deg: to
            .or_else(|| given.map(|m| m.to_deg.clone()))
            .ok_or_else(|| missing("to"))?,
        time: time
            .or_else(|| given.map(|m| m.time))
            .ok_or_else(|| missing("time"))?,
        window,
    })
}

fn report(
    path: &Path,
    from: Option<Vec<f64>>,
    to: Option<Vec<f64>>,
    time: Option<f64>,
    window: f64,
    dir: &Path,
) -> Result<(), String> {
    let robot = load(path)?;
    let motion = motion_of(&robot, from, to, time, window)?;
    let scenarios = figures::default_scenarios(robot.spec().passive_count());
    let rep = figures::report(&robot, &motion, &scenarios, dir)?;
    out(&format!(
        "{}\nwrote {} and {} SVG plots\n",
        figures::summary(std::slice::from_ref(&rep)),
        rep.html.display(),
        rep.svgs.len()
    ))
}

/// The main job: check every robot in robots/ and print its report; then plan and simulate each
/// robot's reference motion under every torque law, write the paper's figures and a datasheet per
/// robot to out/, and print the summary table.
fn main_job() -> Result<(), String> {
    let dir = Path::new("robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| {
            format!(
                "cannot read {}: {e} (run from the repository root)",
                dir.display()
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    let mut failures = 0;
    let mut reports = Vec::new();
    for f in &files {
        match load(f) {
            Ok(robot) => {
                out(&(flatarm_cli::report::check_report(robot.model()) + "\n"))?;
                if robot.model().robot.motion.is_some() {
                    let motion = motion_of(&robot, None, None, None, 2.0)?;
                    let scenarios = figures::default_scenarios(robot.spec().passive_count());
                    reports.push(figures::report(
                        &robot,
                        &motion,
                        &scenarios,
                        Path::new("out"),
                    )?);
                }
            }
            Err(e) => {
                eprintln!("error: {e}");
                failures += 1;
            }
        }
    }
    out(&figures::summary(&reports))?;
    for r in &reports {
        out(&format!(
            "wrote {} and {} SVG plots\n",
            r.html.display(),
            r.svgs.len()
        ))?;
    }
    if failures > 0 {
        Err(format!("{failures} robot(s) failed their checks"))
    } else {
        Ok(())
    }
}
