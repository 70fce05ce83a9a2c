//! The main job's table of profiles as a motor drive replays them (computed by
//! [`flatarm::motion::laws::replay_sampled`]): each law's torques sampled at a rate, linearly
//! interpolated, through the Newton-Euler model of the description.

use flatarm::motion::laws::{Law, SampledReplay};
use std::fmt::Write as _;

/// One law at one degree, replayed.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// The law.
    pub law: Law,
    /// The degree of its planned polynomial.
    pub degree: usize,
    /// The replay.
    pub replay: SampledReplay,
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

/// The rows for the arm `spec`: [`default_rows`], and for one passive joint with Coulomb friction
/// the `coulomb` law at degree 9 with its torque steps half-way between the samples (what `plan`
/// writes for it).
pub fn rows_for(spec: &flatarm::Spec) -> Vec<(Law, usize)> {
    let p = spec.passive_count();
    let mut rows = default_rows(p);
    if p == 1 && spec.passive[0].has_friction() {
        rows.push((Law::Coulomb, 9));
    }
    rows
}

/// The table of replays, per robot name.
pub fn table(rows: &[(String, ReplayRow)]) -> String {
    let mut s = String::from(
        "Profiles replayed by linear interpolation through the Newton-Euler model (not the code \
         that sampled them):\n",
    );
    let _ = writeln!(
        s,
        "{:<20} {:<48} {:>8} {:>14} {:>14} {:>15} {:>11}",
        "robot", "law", "rate", "p-p (deg)", "max (deg)", "computed (deg)", "peak (N m)"
    );
    for (name, row) in rows {
        let r = &row.replay;
        let _ = writeln!(
            s,
            "{:<20} {:<48} {:>8} {:>14.3e} {:>14.3e} {:>15.3e} {:>11.5}",
            name,
            format!("{}, degree {}", row.law, row.degree),
            format!("{} Hz", r.rate),
            r.peak_to_peak.to_degrees(),
            r.max.to_degrees(),
            r.computed.to_degrees(),
            r.peak_torque
        );
    }
    s.push_str(
        "(max: the largest |q| of the passive joints after t_f; computed: what the sampling adds \
         to it, on the tail's linear model; the last sample holds after the profile.)\n",
    );
    s
}
