//! The profiles as a motor drive replays them: each law's torques sampled at a rate (as `flatarm
//! plan` writes them), linearly interpolated, through the numeric Newton-Euler model of the
//! description (not the code that produced them), with the estimate of what the sampling adds.
//! The main job prints this table after its summary. After the last sample its torque holds,
//! which keeps an arm in a vertical plane up.

use flatarm::FlatRobot;
use flatarm::laws::{self, Law, Motion};
use flatarm::metrics;
use flatarm::plan::Plan;
use flatarm::reference::ReferenceRobot;
use flatarm::simulate::{AfterEnd, SampledProfile, SimOptions, simulate};
use std::fmt::Write as _;

/// One law at one degree, replayed.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// The law.
    pub law: Law,
    /// The degree of its planned polynomial.
    pub degree: usize,
    /// The rate, Hz.
    pub rate: f64,
    /// Largest peak-to-peak of the passive joints after `t_f`, rad.
    pub peak_to_peak: f64,
    /// Largest `|q_j|` of the passive joints after `t_f`, rad.
    pub max: f64,
    /// The replay residual estimated from the torque's curvature, rad
    /// ([`laws::replay_residual`]).
    pub estimate: f64,
    /// Peak `|tau|` over the motors and samples, N m.
    pub peak_torque: f64,
}

/// Replays `law` at `degree` for the motion `start -> end` in `tf` seconds at `rate` Hz, watching
/// `window` seconds after the profile ends.
///
/// # Errors
/// A message naming what failed (plan, law, sampling, simulation).
pub fn replay(
    robot: &dyn FlatRobot,
    (start, end, tf): (&[f64], &[f64], f64),
    law: Law,
    degree: usize,
    rate: f64,
    window: f64,
) -> Result<ReplayRow, String> {
    let spec = robot.spec();
    let p = spec.passive_count();
    let plan = Plan::new(start, end, p, tf, degree).map_err(|e| e.to_string())?;
    let motion = Motion::new(robot, plan, law).map_err(|e| e.to_string())?;
    let profile = motion.sample(rate).map_err(|e| e.to_string())?;
    // The last sample is the torque that holds the arm at rest (gravity in a vertical plane).
    let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold)
        .map_err(|e| e.to_string())?;
    let truth = ReferenceRobot::new(&spec).map_err(|e| e.to_string())?;
    let n = spec.dof();
    let t_end = input.end_time() + window;
    let traj = simulate(
        &truth,
        &input,
        start,
        &vec![0.0; n],
        t_end,
        &SimOptions::default(),
    )
    .map_err(|e| format!("simulation: {e}"))?;
    let t = traj.times();
    let (mut peak_to_peak, mut max) = (0.0f64, 0.0f64);
    for j in n - p..n {
        let r = metrics::residual_vibration(&t, &traj.joint(j), 0.0, tf, t_end)
            .map_err(|e| e.to_string())?;
        peak_to_peak = peak_to_peak.max(r.peak_to_peak);
        max = max.max(r.max_deviation);
    }
    let peak_torque = profile
        .tau
        .iter()
        .flatten()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    Ok(ReplayRow {
        law,
        degree,
        rate,
        peak_to_peak,
        max,
        estimate: laws::replay_residual(&motion, rate).map_err(|e| e.to_string())?,
        peak_torque,
    })
}

/// The rows the main job prints for a robot with `p` passive joints: the first-order law at its
/// least degree and the exact law at its least degree and two more, at 2 kHz.
pub fn default_rows(p: usize) -> Vec<(Law, usize)> {
    vec![
        (Law::FirstOrder, Law::FirstOrder.min_degree(p)),
        (Law::Exact, Law::Exact.min_degree(p)),
        (Law::Exact, Law::Exact.min_degree(p) + 2),
    ]
}

/// The table of replays, per robot name.
pub fn table(rows: &[(String, ReplayRow)]) -> String {
    let mut s = String::from(
        "Profiles replayed by linear interpolation through the Newton-Euler model (not the code \
         that sampled them):\n",
    );
    let _ = writeln!(
        s,
        "{:<20} {:<44} {:>8} {:>14} {:>14} {:>15} {:>11}",
        "robot", "law", "rate", "p-p (deg)", "max (deg)", "estimate (deg)", "peak (N m)"
    );
    for (name, r) in rows {
        let _ = writeln!(
            s,
            "{:<20} {:<44} {:>8} {:>14.3e} {:>14.3e} {:>15.3e} {:>11.5}",
            name,
            format!("{}, degree {}", r.law, r.degree),
            format!("{} Hz", r.rate),
            r.peak_to_peak.to_degrees(),
            r.max.to_degrees(),
            r.estimate.to_degrees(),
            r.peak_torque
        );
    }
    s.push_str(
        "(max: the largest |q| of the passive joints after t_f; estimate: what the sampling adds \
         to it, from the torque's curvature; the last sample holds after the profile.)\n",
    );
    s
}
