//! `plan` and `simulate` with online replanning (`flatarm::motion::online`): new targets while the arm
//! moves (`--retarget`), a stop (`--stop-at`), and feedback by replanning from the simulated,
//! measured state at a fixed rate against a plant whose stiffness differs from the model's
//! (`--replan-every`, `--encoder-noise`, `--plant-k-error`). The logic is the runtime's
//! (`flatarm::motion::online::run`); this file parses and renders.

use super::{load, out};
use crate::args::{ModeArg, MotionArgs, SimulateArgs};
use anyhow::{Context, Result, bail};
use clap::Args;
use flatarm::experiments::job::{self, Commands, Drive};
use flatarm::motion::online::run::{self, Event, Feedback, Timeline, Timing};
use flatarm::{FlatRobot, Law};
use flatarm_cli::io::{Output, check_outputs};
use flatarm_cli::motion::TimeArg;
use std::fmt::Write as _;
use std::path::Path;

/// The online flags of `plan` and `simulate`.
#[derive(Args, Default)]
pub struct OnlineArgs {
    /// A new target while the arm moves, `ANGLES@TIME`: degrees for every joint (passive ones
    /// 0), comma-separated, and the time in s from the start (repeatable, in order). From that
    /// time the running plan is continued to the new target, in --time again (`min`: the
    /// shortest time within the motor limits).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_retarget)]
    pub retarget: Vec<(Vec<f64>, f64)>,
    /// Stop at this time (s from the start): to rest wherever, in the shortest time within the
    /// motor limits, with no residual.
    #[arg(long)]
    pub stop_at: Option<f64>,
    /// Feedback by replanning (simulate only): replan every DT seconds from the simulated,
    /// measured state over max(t_f - t, --horizon) to the target (held after t_f), against the
    /// plant of --plant-k-error.
    #[arg(long)]
    pub replan_every: Option<f64>,
    /// With --replan-every: the standard deviation of the noise on every measured angle, deg
    /// (the velocities are measured exactly).
    #[arg(long, requires = "replan_every")]
    pub encoder_noise: Option<f64>,
    /// With --replan-every: the plant's stiffness is the model's times 1 + this (`10%` or
    /// `0.1`); the replans use the model's.
    #[arg(long, requires = "replan_every", allow_hyphen_values = true, value_parser = flatarm_cli::motion::parse_fraction)]
    pub plant_k_error: Option<f64>,
    /// With --replan-every: each replan's shortest horizon, s.
    #[arg(long, requires = "replan_every", default_value_t = 0.4)]
    pub horizon: f64,
    /// With --replan-every: the noise's seed.
    #[arg(long, requires = "replan_every", default_value_t = 1)]
    pub seed: u64,
    /// With --replan-every: let the replans exceed the open-loop law's peak torques (by default
    /// a replan that would is stretched to the shortest time within them).
    #[arg(long, requires = "replan_every")]
    pub no_torque_cap: bool,
}

impl OnlineArgs {
    /// Whether any online flag is given.
    pub fn any(&self) -> bool {
        !self.retarget.is_empty() || self.stop_at.is_some() || self.replan_every.is_some()
    }

    /// The events, in the order given (the runtime checks their order).
    fn events(&self) -> Vec<Event> {
        let mut events: Vec<Event> = self
            .retarget
            .iter()
            .map(|(deg, at)| Event::Retarget {
                at: *at,
                target: flatarm_cli::motion::radians(deg),
            })
            .collect();
        if let Some(at) = self.stop_at {
            events.push(Event::Stop { at });
        }
        events.sort_by(|a, b| a.at().total_cmp(&b.at()));
        events
    }
}

/// `ANGLES@TIME`.
fn parse_retarget(s: &str) -> Result<(Vec<f64>, f64), String> {
    let list = flatarm_cli::motion::parse_via(s)?;
    match list.0.as_slice() {
        [one] => Ok((one.angles.clone(), one.time)),
        _ => Err(format!(
            "`{s}`: give one target per --retarget, ANGLES@TIME (repeat the flag for more)"
        )),
    }
}

/// The robot, the motion and its timeline.
struct Setup {
    robot: flatarm_cli::tape_robot::TapeRobot,
    job: flatarm::experiments::job::Job,
    limits: Vec<flatarm::MotorLimit>,
    timing: Timing,
}

/// The robot and the motion; `json`: the planner's note goes to stderr (the output stays one
/// JSON document).
fn setup(path: &Path, args: &MotionArgs, json: bool) -> Result<Setup> {
    if args.flags.via.is_some() || args.motion.is_some() {
        bail!(
            "--retarget, --stop-at and --replan-every replan a single motion: give --from, --to \
             and --time (no --via or --motion)"
        );
    }
    if args.flags.time == Some(TimeArg::Best) {
        bail!(
            "--time best chooses a law for the uncertainty; online replanning takes a fixed time or min"
        );
    }
    let robot = load(path)?;
    let planned = args.job(&robot)?;
    if let Some(note) = &planned.note {
        if json {
            eprintln!("{note}");
        } else {
            out(&format!("{note}\n"))?;
        }
    }
    let limits = args.limits.resolve(&robot)?;
    let timing = match args.flags.time {
        Some(TimeArg::Min) => Timing::Min,
        _ => Timing::Fixed(planned.job.time),
    };
    Ok(Setup {
        robot,
        job: planned.job,
        limits,
        timing,
    })
}

fn timeline<'r>(s: &'r Setup, events: &[Event]) -> Result<Timeline<'r>> {
    let p = s.robot.spec().passive_count();
    let mut planner = run::planner(
        &s.robot,
        s.job.law,
        s.job.y1_degree(p),
        s.job.proximal_degree,
    )?;
    // The shortest replans and the stops keep the springs within the file's ranges.
    planner.set_max_deflection(&s.robot.model().robot.max_deflection)?;
    Ok(Timeline::open_loop(
        planner,
        &s.job.start,
        &s.job.end,
        s.timing,
        events,
        &s.limits,
    )?)
}

fn describe(t: &Timeline<'_>, events: &[Event]) -> String {
    let mut s = String::new();
    let starts = t.starts();
    for (e, t0) in events.iter().zip(starts.iter().skip(1)) {
        let _ = match e {
            Event::Retarget { target, .. } => writeln!(
                s,
                "at {t0:.4} s: retarget to {} deg",
                target
                    .iter()
                    .map(|r| format!("{:.2}", r.to_degrees()))
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            Event::Stop { .. } => writeln!(s, "at {t0:.4} s: stop"),
        };
    }
    let _ = writeln!(
        s,
        "at rest from {:.4} s at {} deg",
        t.end_time(),
        t.end()
            .iter()
            .map(|r| format!("{:.3}", r.to_degrees()))
            .collect::<Vec<_>>()
            .join(",")
    );
    s
}

/// `plan` with --retarget / --stop-at: the whole torque profile and the references.
pub fn plan(
    path: &Path,
    args: &MotionArgs,
    online: &OnlineArgs,
    output: &super::plan::PlanOutput,
) -> Result<()> {
    if online.replan_every.is_some() {
        bail!(
            "--replan-every replans from a simulated, measured state: it applies to simulate \
             (plan writes the open-loop profile of --retarget and --stop-at)"
        );
    }
    let mut outputs = vec![("--csv", Output::File(output.csv))];
    outputs.extend(output.references.map(|p| ("--references", Output::File(p))));
    if output.svg.is_some() {
        bail!(
            "--svg draws a planned path through via points; it does not apply to --retarget or --stop-at"
        );
    }
    check_outputs(&args.inputs(path), &outputs).map_err(anyhow::Error::msg)?;
    let s = setup(path, args, false)?;
    let events = online.events();
    let t = timeline(&s, &events)?;
    let rate = output.rate.unwrap_or(2000.0);
    let profile = t.profile(rate)?;
    flatarm_cli::io::write_profile(output.csv, &profile.t, &profile.tau)?;
    let mut text = format!(
        "wrote {}: {} samples at {rate} Hz, {} law, degree {}, {} replan(s), {:.4} s\n",
        output.csv.display(),
        profile.t.len(),
        s.job.law,
        s.job.y1_degree(s.robot.spec().passive_count()),
        events.len(),
        t.end_time()
    );
    if let Some(refs) = output.references {
        flatarm_cli::io::write_references(refs, &profile.t, &profile.references)?;
        let _ = writeln!(
            text,
            "wrote {}: q, qd, qdd of the {} motor joint(s) at the same times",
            refs.display(),
            s.robot.spec().motors()
        );
    }
    text += &describe(&t, &events);
    let m = s.robot.spec().motors();
    for i in 0..m {
        let peak = profile.tau.iter().fold(0.0f64, |a, r| a.max(r[i].abs()));
        let _ = writeln!(text, "motor {}: peak {peak:.4} N m", i + 1);
    }
    out(&text)
}

/// `simulate` with --retarget / --stop-at (the timeline on the model, open loop, servoed or
/// held) or --replan-every (feedback by replanning).
pub fn simulate(
    path: &Path,
    args: &MotionArgs,
    sim: &SimulateArgs,
    online: &OnlineArgs,
) -> Result<()> {
    if sim.profile.is_some() || sim.servo.references.is_some() {
        bail!(
            "--retarget, --stop-at and --replan-every plan the torques and references themselves: drop --profile and --references"
        );
    }
    if online.replan_every.is_some() {
        return feedback(path, args, sim, online);
    }
    let s = setup(path, args, sim.json)?;
    let events = online.events();
    let t = timeline(&s, &events)?;
    let motors = s.robot.spec().motors();
    let mut job = s.job.clone();
    job.end = t.end();
    job.time = t.end_time();
    job.window = sim.window;
    job.band_mm = sim.band;
    job.drive = match (sim.servo.gains(motors)?, args.mode) {
        (Some((kp, kd)), _) => Drive::Servo { kp, kd },
        (None, ModeArg::Position) => Drive::Prescribed,
        (None, ModeArg::Torque) => Drive::OpenLoop,
    };
    let commands = Commands {
        torques: Some(&t),
        reference: Some(&t),
        torque_end: t.end_time(),
        degree: s.job.y1_degree(s.robot.spec().passive_count()),
    };
    let result = job::run_commands(&s.robot, &commands, &job)?;
    let name = &s.robot.model().robot.name;
    if sim.json {
        let value = flatarm_cli::render::metrics::json(name, &result.metrics, None);
        return out(&(serde_json::to_string_pretty(&value)? + "\n"));
    }
    let t_end = result.trajectory.samples.last().map_or(0.0, |x| x.t);
    let mut text = describe(&t, &events);
    text += &flatarm_cli::render::metrics::table(name, &result.metrics, t_end, None);
    out(&text)
}

fn feedback(path: &Path, args: &MotionArgs, sim: &SimulateArgs, online: &OnlineArgs) -> Result<()> {
    if !online.retarget.is_empty() || online.stop_at.is_some() {
        bail!("--replan-every replans to the one target of --to: drop --retarget and --stop-at");
    }
    let s = setup(path, args, sim.json)?;
    if sim.servo.gains(s.robot.spec().motors())?.is_some() {
        bail!("--replan-every is the feedback: drop the servo gains");
    }
    let p = s.robot.spec().passive_count();
    // The least degree by default (the figures of docs/online.md); above it the derivatives a
    // measured state leaves free are continued from the plan being followed.
    let degree = args.degree.unwrap_or_else(|| s.job.law.min_degree(p));
    if let Law::Robust { order, .. } = s.job.law {
        // Not an error: the figures of docs/online.md are reproduced with it.
        eprintln!(
            "warning: feedback by replanning under the robust law R = {order} has been seen to \
             diverge for stiffness errors of a few percent (its pre-filter state is the plan's, \
             not the arm's; docs/online.md); --law exact converges"
        );
    }
    let mut planner = run::planner(&s.robot, s.job.law, degree, s.job.proximal_degree)?;
    planner.set_max_deflection(&s.robot.model().robot.max_deflection)?;
    let every = online.replan_every.unwrap_or(0.02);
    let open_loop = run::open_loop_peaks(planner.as_mut(), &s.job.start, &s.job.end, s.job.time)?;
    let f = Feedback {
        start: s.job.start.clone(),
        target: s.job.end.clone(),
        tf: s.job.time,
        every,
        horizon: online.horizon,
        k_error: online.plant_k_error.unwrap_or(0.0),
        noise: online.encoder_noise.unwrap_or(0.0).to_radians(),
        seed: online.seed,
        mode: args.mode.into(),
        watch: sim.window.max(1.0),
        torque_cap: (!online.no_torque_cap).then(|| open_loop.clone()),
        restart_free: false,
    };
    let r = run::feedback(&s.robot, planner.as_mut(), &f).context("feedback by replanning")?;
    let (passive, motor) = r.residual(f.tf + 1.0, &f.target);
    let value = serde_json::json!({
        "robot": s.robot.model().robot.name,
        "mode": args.mode.into_name(),
        "replan_every_s": every,
        "horizon_s": f.horizon,
        "degree": degree,
        "plant_k_error": f.k_error,
        "encoder_noise_deg": online.encoder_noise.unwrap_or(0.0),
        "replans": r.replans,
        "passive_residual_deg": passive.to_degrees(),
        "motor_error_deg": motor.to_degrees(),
        "peak_torque_nm": r.peak_torque(),
        "open_loop_peak_torque_nm": open_loop.iter().fold(0.0f64, |a, x| a.max(*x)),
        "torque_cap": f.torque_cap.is_some(),
    });
    if sim.json {
        return out(&(serde_json::to_string_pretty(&value)? + "\n"));
    }
    out(&format!(
        "{}: feedback by replanning every {} s ({} replans, degree {degree}, horizon max(t_f - t, {} s)), {} mode, plant k {:+.1} %, encoder noise {} deg\n\
         from t_f + 1 s ({:.3} s on): passive joints within {:.4} deg, motor joints within {:.4} deg of the target\n\
         peak motor torque {:.5} N m (the open-loop law's {:.5} N m{})\n",
        s.robot.model().robot.name,
        every,
        r.replans,
        f.horizon,
        args.mode.into_name(),
        f.k_error * 100.0,
        online.encoder_noise.unwrap_or(0.0),
        f.tf + 1.0,
        passive.to_degrees(),
        motor.to_degrees(),
        r.peak_torque(),
        open_loop.iter().fold(0.0f64, |a, x| a.max(*x)),
        if f.torque_cap.is_some() {
            ", the replans held within it"
        } else {
            ""
        }
    ))
}

impl ModeArg {
    fn into_name(self) -> &'static str {
        flatarm::motion::laws::Mode::from(self).name()
    }
}
