//! `flatarm plan`: the motor torque profile of a planned motion as CSV (and, on request, the
//! motor joints' references and the end-effector path through the via points), with its price and
//! what replaying it at its rate costs.

use super::out;
use crate::args::MotionArgs;
use anyhow::{Result, bail};
use flatarm::FlatRobot;
use flatarm::experiments::job::Job;
use flatarm::experiments::metrics;
use flatarm::motion::laws::{self, Motion};
use flatarm_cli::io::{MAX_FILE_BYTES, Output, check_outputs};
use flatarm_cli::tape_robot::TapeRobot;
use std::fmt::Write as _;
use std::path::Path;

/// Where `plan` writes and at what rate.
pub struct PlanOutput<'a> {
    /// Sample rate, Hz; `None`: [`laws::default_rate`].
    pub rate: Option<f64>,
    /// The torque profile.
    pub csv: &'a Path,
    /// The motor joints' references, if asked for.
    pub references: Option<&'a Path>,
    /// The planned end-effector path with the via points marked, as SVG, if asked for.
    pub svg: Option<&'a Path>,
}

/// Plans the motion and writes its torques (and references) sampled at the rate to the files.
pub fn run(path: &Path, args: &MotionArgs, output: &PlanOutput) -> Result<()> {
    // A bad rate is refused before any planning is printed.
    if let Some(rate) = output.rate.filter(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(laws::LawError::BadRate { rate }.into());
    }
    let mut outputs = vec![("--csv", Output::File(output.csv))];
    outputs.extend(output.references.map(|p| ("--references", Output::File(p))));
    outputs.extend(output.svg.map(|p| ("--svg", Output::File(p))));
    check_outputs(&args.inputs(path), &outputs).map_err(anyhow::Error::msg)?;
    let robot = args.robot(path)?;
    let planned = args.job_for_profile(&robot)?;
    let job = &planned.job;
    if let Some(note) = &planned.note {
        out(&format!("{note}\n"))?;
    }
    if let Some(optimised) = &planned.optimised {
        return write_optimised(optimised, output);
    }
    let mut job = job.clone();
    let degree = job.y1_degree(robot.spec().passive_count());
    let (motion, rate, chosen) = motion_at_rate(&robot, &mut job, output.rate)?;
    let job = &job;
    let profile = motion.sample(rate)?;
    flatarm_cli::io::write_profile(output.csv, &profile.t, &profile.tau)?;
    let via = match job.via.len() {
        0 => String::new(),
        k => format!(", {k} via points ({})", job.via_kind.name()),
    };
    let mut s = format!(
        "wrote {}: {} samples at {} Hz{}, {} law, degree {degree}, {:.4} s{via}\n",
        output.csv.display(),
        profile.t.len(),
        rate,
        if chosen { " (default rate)" } else { "" },
        job.law,
        motion.end_time()
    );
    if let Some(refs) = output.references {
        s += &write_references(&motion, &profile.t, refs)?;
    }
    if let Some(svg) = output.svg {
        let plot = flatarm_cli::via::via_path(&motion, 600);
        let text =
            flatarm_cli::plot::to_svg(&plot, 800, 600).map_err(|e| anyhow::anyhow!("{e}"))?;
        flatarm_cli::io::write_atomic(svg, text.as_bytes())?;
        let _ = writeln!(s, "wrote {}: the end-effector path", svg.display());
    }
    s += &price(&profile.t, &profile.tau, motion.end_time())?;
    if let Some(line) = flatarm_cli::render::check::friction_plan(&motion) {
        s += &line;
    }
    let (line, deflection_warning) = deflection(&motion, &profile.t);
    s += &line;
    let (line, warning) = replay_note(&motion, rate)?;
    s += &line;
    out(&s)?;
    let too_large = [Some(output.csv), output.references]
        .into_iter()
        .flatten()
        .find_map(unreadable);
    for w in [deflection_warning, warning, too_large]
        .into_iter()
        .flatten()
    {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// The job's motion and the profile's rate: `rate` if given, else the law's default rate
/// (`true`: chosen); the coulomb law is planned for the rate.
fn motion_at_rate<'r>(
    robot: &'r TapeRobot,
    job: &mut Job,
    rate: Option<f64>,
) -> Result<(Motion<'r, TapeRobot>, f64, bool)> {
    if job.law == laws::Law::Coulomb {
        // The coulomb law's torque steps go half-way between the samples of the profile, so the
        // plan depends on the rate.
        return coulomb_at_rate(robot, job, rate);
    }
    let motion = job.motion(robot)?;
    Ok(match rate {
        Some(r) => (motion, r, false),
        None => {
            let rate = laws::default_rate(&motion)?.rate;
            (motion, rate, true)
        }
    })
}

/// Writes the motor joints' planned angle, velocity and acceleration at the profile's times
/// `t` to `path`; the line that says so.
fn write_references(motion: &Motion<'_, TapeRobot>, t: &[f64], path: &Path) -> Result<String> {
    let m = motion.robot().spec().motors();
    let rows: Vec<[Vec<f64>; 3]> = t
        .iter()
        .map(|&t| {
            let js = motion.joint_state(t);
            [
                js.q[..m].to_vec(),
                js.qd[..m].to_vec(),
                js.qdd[..m].to_vec(),
            ]
        })
        .collect();
    flatarm_cli::io::write_references(path, t, &rows)?;
    Ok(format!(
        "wrote {}: q, qd, qdd of the {m} motor joint(s) at the same times\n",
        path.display()
    ))
}

/// The coulomb law planned for a profile at `rate` (its torque steps half-way between samples),
/// or at the lowest standard rate whose replay on the stick-slip simulation
/// ([`laws::replay_sampled`]) leaves less than [`laws::REPLAY_THRESHOLD`].
fn coulomb_at_rate<'r>(
    robot: &'r TapeRobot,
    job: &mut Job,
    rate: Option<f64>,
) -> Result<(Motion<'r, TapeRobot>, f64, bool)> {
    let candidates: Vec<f64> = match rate {
        Some(r) => vec![r],
        None => laws::STANDARD_RATES.to_vec(),
    };
    let mut last = None;
    for &r in &candidates {
        job.coulomb.sample_step = Some(1.0 / r);
        let motion = job.motion(robot)?;
        // Judged by replaying the profile on the stick-slip simulation of the Newton-Euler
        // model (the linear model of the tail, without the friction, misses the switching).
        if rate.is_some() || laws::replay_sampled(&motion, r, 2.0)?.max < laws::REPLAY_THRESHOLD {
            return Ok((motion, r, rate.is_none()));
        }
        last = Some((motion, r));
    }
    let (motion, r) = last.ok_or_else(|| anyhow::anyhow!("no sampling rate to try"))?;
    Ok((motion, r, true))
}

/// A warning when the CSV written at `path` is larger than `simulate` reads back
/// ([`MAX_FILE_BYTES`]).
fn unreadable(path: &Path) -> Option<String> {
    let bytes = std::fs::metadata(path).ok()?.len();
    (bytes > MAX_FILE_BYTES as u64).then(|| {
        format!(
            "{} is {} MiB, more than the {} MiB that flatarm reads from one file: simulate \
             cannot replay it; lower --rate",
            path.display(),
            bytes >> 20,
            MAX_FILE_BYTES >> 20
        )
    })
}

/// A passive joint planned to turn further than this, rad (a full turn), gets a warning: no
/// spring joint does. (The paper's own 4-DOF motion deflects its passive joint 182 deg, so the
/// bound cannot be much tighter without the spring's range in the YAML.)
const SANE_DEFLECTION: f64 = std::f64::consts::TAU;

/// The largest planned angle of each passive joint over the profile's times, and a warning
/// when one exceeds [`SANE_DEFLECTION`].
fn deflection<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    t: &[f64],
) -> (String, Option<String>) {
    let spec = motion.robot().spec();
    let (n, m) = (spec.dof(), spec.motors());
    let mut peak = vec![0.0f64; n - m];
    for &ti in t {
        let q = motion.joint_state(ti).q;
        for (p, qj) in peak.iter_mut().zip(&q[m..]) {
            *p = p.max(qj.abs());
        }
    }
    let mut line = String::new();
    let mut worst: Option<(usize, f64)> = None;
    for (i, p) in peak.iter().enumerate() {
        let _ = writeln!(
            line,
            "  passive joint {}: planned deflection up to {:.2} deg",
            m + i + 1,
            p.to_degrees()
        );
        if *p > SANE_DEFLECTION && worst.is_none_or(|(_, w)| *p > w) {
            worst = Some((m + i + 1, *p));
        }
    }
    let warning = worst.map(|(j, p)| {
        format!(
            "passive joint {j} is planned to deflect up to {:.0} deg during the motion, more than \
             a full turn: no spring joint turns that far, and the plan holds only for the YAML's \
             linear spring; give more time (--time), or a lower robustness order",
            p.to_degrees()
        )
    });
    (line, warning)
}

/// Peak and RMS torque of every motor over the profile (RMS over `[0, t_f]`).
fn price(t: &[f64], tau: &[Vec<f64>], tf: f64) -> Result<String> {
    let mut s = String::new();
    let motors = tau.first().map_or(0, Vec::len);
    for j in 0..motors {
        let x: Vec<f64> = tau.iter().map(|row| row[j]).collect();
        let peak = metrics::peak_abs(t, &x, 0.0, f64::INFINITY)?;
        let rms = metrics::rms(t, &x, 0.0, tf)?;
        let _ = writeln!(s, "  motor {}: peak {peak:.5} N m, RMS {rms:.5} N m", j + 1);
    }
    Ok(s)
}

/// The replay residual at `rate` ([`laws::replay_residual`]), and a warning when it exceeds both the law's own residual and
/// [`laws::REPLAY_THRESHOLD`].
fn replay_note<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    rate: f64,
) -> Result<(String, Option<String>)> {
    // The coulomb law's replay is judged on the stick-slip simulation: the tail's linear model
    // has no friction to switch.
    let (replay, model) = if motion.coulomb_tail().is_some() {
        (
            laws::replay_sampled(motion, rate, 2.0)?.max,
            "on the stick-slip simulation of the Newton-Euler model",
        )
    } else {
        (
            laws::replay_residual(motion, rate)?,
            "on the tail's linear model",
        )
    };
    let own = laws::law_residual(motion)?;
    let line = format!(
        "  replayed with linear interpolation at {rate} Hz: {:.2e} deg of residual vibration \
         from the sampling ({model}), against {:.2e} deg from the law itself\n",
        replay.to_degrees(),
        own.to_degrees()
    );
    let warning = (replay > own.max(laws::REPLAY_THRESHOLD)).then(|| {
        let better = laws::default_rate(motion).map_or(String::new(), |c| {
            format!(
                "; --rate {} brings it to about {:.2e} deg",
                c.rate,
                c.replay_residual.to_degrees()
            )
        });
        format!(
            "at {rate} Hz the sampling alone leaves about {:.3} deg of residual vibration, more \
             than the law's own {:.2e} deg and than {} deg{better}",
            replay.to_degrees(),
            own.to_degrees(),
            laws::REPLAY_THRESHOLD.to_degrees()
        )
    });
    Ok((line, warning))
}

/// Writes the optimised torque of `--time best` (its knots: linear interpolation replays them
/// exactly) and its price.
fn write_optimised(
    optimised: &flatarm::experiments::best::limit::Limit,
    output: &PlanOutput,
) -> Result<()> {
    if output.references.is_some() || output.svg.is_some() {
        bail!(
            "the optimised torque of --time best is a torque-mode command with no planned joint \
             path: drop --references and --svg, or give --mode position for a flat law"
        );
    }
    if output.rate.is_some() {
        bail!("the optimised torque is written at its knots, which set its rate: drop --rate");
    }
    let (t, tau) = optimised
        .knots()
        .ok_or_else(|| anyhow::anyhow!("the optimised torque has no knots"))?;
    flatarm_cli::io::write_profile(output.csv, &t, &tau)?;
    let mut s = format!(
        "wrote {}: {} samples at {:.6} Hz, the optimised torque (replay it by linear \
         interpolation, as the samples are its knots), {:.4} s\n",
        output.csv.display(),
        t.len(),
        1.0 / t[1],
        optimised.tf
    );
    s += &price(&t, &tau, optimised.tf)?;
    out(&s)
}
