//! `flatarm simulate`: the full nonlinear model with the motors driven open loop by a law's
//! torques (or a CSV profile), servoed around them, or held on the planned joints (ideal
//! position control), and what is left after the motion.

use super::out;
use crate::args::{ModeArg, MotionArgs, SimulateArgs};
use anyhow::{Context, Result, bail};
use flatarm::experiments::best::limit::Limit;
use flatarm::experiments::job::{self, Commands, Drive, Job, Outcome};
use flatarm::motion::limits::Usage;
use flatarm::motion::simulate::{
    AfterEnd, MotorReference, SampledProfile, SampledReference, TorqueInput,
};
use flatarm::{FlatRobot, MotorLimit};
use flatarm_cli::progress::SimulationBar;
use flatarm_cli::tape_robot::TapeRobot;
use std::path::Path;

/// Simulates and prints the metrics (a table, or JSON).
pub fn run(path: &Path, args: &MotionArgs, sim: &SimulateArgs) -> Result<()> {
    if sim.hold && sim.profile.is_none() {
        bail!(
            "--hold holds the last torques of a replayed profile after it ends: it applies with \
             --profile only (the law's torques are defined after t_f)"
        );
    }
    let robot = args.robot(path)?;
    let (job, optimised) = job_of(&robot, args, sim)?;
    let motors = robot.spec().motors();
    let motion = job.motion(&robot)?;
    let end = (motion.end_time(), args.motion.is_some());
    let profile = match &optimised {
        // --time best chose the optimised torque: its knots, replayed by linear interpolation.
        Some(o) => {
            let (t, tau) = o
                .knots()
                .ok_or_else(|| anyhow::anyhow!("the optimised torque has no knots"))?;
            Some(SampledProfile::from_samples(t[1], &tau, AfterEnd::Zero)?)
        }
        None => read_profile(sim, motors, &motion, end)?,
    };
    let references = read_references(sim, motors)?;
    let torques: &dyn TorqueInput = match &profile {
        Some(p) => p,
        None => &motion,
    };
    let reference: &dyn MotorReference = match &references {
        Some(r) => r,
        None => &motion,
    };
    let torque_end = profile
        .as_ref()
        .map_or(motion.end_time(), |p| p.end_time().max(motion.end_time()));
    let degree = if profile.is_some() {
        0
    } else {
        job.y1_degree(robot.spec().passive_count())
    };
    let commands = Commands {
        torques: None,
        // The optimised torque has no planned joint path to track.
        reference: optimised.is_none().then_some(reference),
        torque_end,
        degree,
    };
    let result = simulate_and_check(&robot, torques, commands, &job, sim.json)?;
    if let Some(p) = profile.as_ref().filter(|_| optimised.is_none()) {
        let limits = args.limits.resolve(&robot)?;
        let usage = flatarm::motion::limits::Usage::of_run(p, &result.trajectory);
        profile_usage_note(&usage, &limits, sim.json)?;
    }
    if profile.is_none()
        && let Some(line) = flatarm_cli::render::check::friction_plan(&motion)
    {
        note(&line, sim.json)?;
    }
    print_metrics(&robot, &result, sim)
}

/// The job `simulate` runs, with its watch and drive, and the optimised torque `--time best`
/// chose, if it did (then the job is retimed to its end); the planning note is printed.
fn job_of(
    robot: &TapeRobot,
    args: &MotionArgs,
    sim: &SimulateArgs,
) -> Result<(Job, Option<Limit>)> {
    let motors = robot.spec().motors();
    let planned = if sim.profile.is_some() {
        // The profile is what runs: the law at this time need not fit the limits; the profile
        // is checked against them after the run.
        crate::args::Planned {
            job: args.frame(robot)?,
            note: None,
            optimised: None,
        }
    } else {
        args.job(robot)?
    };
    if let Some(line) = &planned.note {
        note(&format!("{line}\n"), sim.json)?;
    }
    let mut job = planned.job;
    if let Some(o) = &planned.optimised {
        if sim.profile.is_some() || sim.servo.gains(motors)?.is_some() {
            bail!(
                "--time best chose its optimised torque, an open-loop torque-mode command: drop \
                 --profile and the servo gains, or give --mode position for a flat law"
            );
        }
        // Its residual is measured from its own end.
        job = job.retimed(o.tf);
    }
    job.window = sim.window;
    job.band_mm = sim.band;
    job.drive = match (sim.servo.gains(motors)?, args.mode) {
        (Some((kp, kd)), _) => Drive::Servo { kp, kd },
        (None, ModeArg::Position) => Drive::Prescribed,
        (None, ModeArg::Torque) => Drive::OpenLoop,
    };
    if job.drive == Drive::Prescribed && sim.profile.is_some() {
        bail!(
            "--profile gives torques, but --mode position without servo gains holds the motors \
             on their planned angles (ideal position control): drop --profile, or give \
             --servo KP,KD to use it as the servo's feedforward"
        );
    }
    if job.drive == Drive::OpenLoop && sim.servo.references.is_some() {
        bail!(
            "--references is a servo reference: give --servo KP,KD (or --kp and --kd), or \
             --mode position for ideal position control"
        );
    }
    Ok((job, planned.optimised))
}

/// Runs `commands` on `robot` with `torques` behind a progress bar, then checks whether an
/// open-loop error is the integrator's grown by the open loop, and warns when it is.
fn simulate_and_check(
    robot: &TapeRobot,
    torques: &dyn TorqueInput,
    commands: Commands<'_>,
    job: &Job,
    json: bool,
) -> Result<Outcome> {
    // A long simulation (a large arm, a motion the integrator has to chase) shows its progress.
    let bar = SimulationBar::new(torques, job.simulated_until(commands.torque_end));
    let commands = Commands {
        torques: Some(&bar),
        ..commands
    };
    let result = job::run_commands(robot, &commands, job);
    let amplified = match &result {
        Ok(outcome) => {
            bar.set_message("checking with looser tolerances");
            flatarm::experiments::amplification::check(robot, &commands, job, outcome)
        }
        Err(_) => Ok(None),
    };
    // Cleared before anything is printed.
    bar.finish();
    let result = result?;
    // The run itself succeeded: a check run that fails only costs the verdict.
    let amplified = amplified.unwrap_or_else(|e| {
        eprintln!("note: the open-loop check with looser tolerances did not run: {e}");
        None
    });
    if let Some(amplified) = amplified {
        // Before the table (or on stderr beside the JSON): the table's errors need it.
        note(
            &format!("warning: {amplified}: --servo KP,KD or --mode position\n"),
            json,
        )?;
    }
    Ok(result)
}

/// How close a replayed profile came to the motor limits, or that it exceeded them (a warning,
/// on stderr).
fn profile_usage_note(usage: &Usage, limits: &[MotorLimit], json: bool) -> Result<()> {
    let line = match usage.binding(limits) {
        Some(b) if b.ratio() > 1.0 => format!(
            "warning: the profile exceeds the motor limits: {b}, {:.1} % of it; a real motor \
             saturates there\n",
            100.0 * b.ratio()
        ),
        Some(b) => format!(
            "the profile is within the motor limits; closest: {b}, {:.1} % of it\n",
            100.0 * b.ratio()
        ),
        None => return Ok(()),
    };
    if line.starts_with("warning") {
        eprint!("{line}");
        Ok(())
    } else {
        note(&line, json)
    }
}

/// A line before the metrics: on standard output before the table, on stderr beside JSON (which
/// stays one document).
fn note(line: &str, json: bool) -> Result<()> {
    if json {
        eprint!("{line}");
        Ok(())
    } else {
        out(line)
    }
}

/// The run's metrics, as a table or as JSON.
fn print_metrics(robot: &TapeRobot, result: &Outcome, sim: &SimulateArgs) -> Result<()> {
    let t_end = result.trajectory.samples.last().map_or(0.0, |s| s.t);
    let name = &robot.model().robot.name;
    let source = sim.profile.as_ref().map(|p| p.display().to_string());
    if sim.json {
        let value = flatarm_cli::render::metrics::json(name, &result.metrics, source.as_deref());
        out(&(serde_json::to_string_pretty(&value)? + "\n"))
    } else {
        out(&flatarm_cli::render::metrics::table(
            name,
            &result.metrics,
            t_end,
            source.as_deref(),
        ))
    }
}

/// The torque profile of `--profile`, if any; a warning on stderr when it does not end at the
/// `motion`'s `t_f` (given by a motion file, `from_file`, or by `--time`).
fn read_profile(
    sim: &SimulateArgs,
    motors: usize,
    motion: &dyn TorqueInput,
    (tf, from_file): (f64, bool),
) -> Result<Option<SampledProfile>> {
    Ok(match &sim.profile {
        None => None,
        Some(csv) => {
            let p = flatarm_cli::io::read_profile(csv, motors)?;
            let mut rest = vec![0.0; motors];
            motion.torques(tf, &mut rest);
            let source = if from_file {
                "the --motion file's time"
            } else {
                "--time"
            };
            let file = csv.display().to_string();
            if let Some(w) = p.end_warning(&file, (tf, source), &rest) {
                eprintln!("warning: {w}");
            }
            let after = if sim.hold {
                AfterEnd::Hold
            } else {
                AfterEnd::Zero
            };
            let input = SampledProfile::from_samples(p.dt, &p.tau, after)
                .with_context(|| csv.display().to_string())?;
            Some(input)
        }
    })
}

/// The servo references of `--references`, if any.
fn read_references(sim: &SimulateArgs, motors: usize) -> Result<Option<SampledReference>> {
    Ok(match &sim.servo.references {
        None => None,
        Some(csv) => {
            let r = flatarm_cli::io::read_references(csv, motors)?;
            let rows: Vec<[&[f64]; 3]> = r
                .rows
                .iter()
                .map(|x| [&x[0][..], &x[1][..], &x[2][..]])
                .collect();
            Some(SampledReference::new(r.dt, &rows).with_context(|| csv.display().to_string())?)
        }
    })
}
