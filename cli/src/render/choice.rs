//! The decision of `--time best` as text (every candidate law's row, then the choice) and the
//! race of `compare --time best` as text and as a bar chart. The decision and the race are the
//! runtime's ([`flatarm::experiments::best::choose`], [`flatarm::experiments::best::race::race`]); this only renders them.

use crate::plot::Bars;
use flatarm::Settle;
use flatarm::experiments::best::race::{Lap, Race};
use flatarm::experiments::best::{
    BestError, BoxPoint, Candidate, Choice, Requirement, settle_text,
};
use flatarm::rules::sig;
use std::fmt::Write as _;

/// `k +10 %, c -30 %` for a point of the box, with the first passive joint's bands.
pub fn box_point(p: BoxPoint, r: &Requirement) -> String {
    let u = r.uncertainty.first().copied().unwrap_or_default();
    let (k, c) = p.errors(&u);
    format!("k {:+.1} %, c {:+.1} %", 100.0 * k, 100.0 * c)
}

/// A residual in the requirement's unit: deg of a passive joint, or mm of the end effector.
pub fn residual_text(r: &Requirement, value: f64) -> String {
    match r.settle {
        Settle::Passive(_) => format!("{} deg", sig(value.to_degrees())),
        Settle::Tip(_) => format!("{} mm", sig(value * 1e3)),
    }
}

/// The requirement in a sentence.
pub fn requirement_text(r: &Requirement) -> String {
    let u = r.uncertainty.first().copied().unwrap_or_default();
    format!(
        "settles within {} for every k within +-{} % and c within +-{} % ({} mode)",
        settle_text(r.settle),
        sig(100.0 * u.stiffness),
        sig(100.0 * u.damping),
        r.mode.name()
    )
}

/// Each candidate's row: its law, then its degree, the shortest times the limits, the
/// deflection range and the robustness allow, its `t_f`, peak torque, peak deflection, and the
/// worst residual of the nonlinear confirmation with where in the box it is.
pub fn rows(r: &Requirement, candidates: &[Candidate]) -> Vec<(String, Vec<String>)> {
    candidates
        .iter()
        .map(|c| {
            let tf = c.tf.map_or("none".to_string(), |t| format!("{t:.4} s"));
            let peak = c.usage.as_ref().map_or("-".to_string(), |u| {
                let p = u.motors.iter().map(|m| m.torque.value).fold(0.0, f64::max);
                format!("{} N m", sig(p))
            });
            let deflection = c
                .peak_deflection
                .iter()
                .copied()
                .reduce(f64::max)
                .map_or("-".to_string(), |d| format!("{} deg", sig(d.to_degrees())));
            let worst = c.confirmed.map_or("-".to_string(), |w| {
                format!(
                    "{}, at {}",
                    residual_text(r, w.residual),
                    box_point(w.at, r)
                )
            });
            let cells = vec![
                c.degree.to_string(),
                c.limits.to_string(),
                c.deflection.to_string(),
                c.robustness.to_string(),
                tf,
                peak,
                deflection,
                worst,
            ];
            (c.law.to_string(), cells)
        })
        .collect()
}

/// The decision table as text: one row per candidate law.
pub fn table(r: &Requirement, candidates: &[Candidate]) -> String {
    let mut s = String::new();
    let line = |s: &mut String, law: &str, c: &[&str]| {
        let _ = writeln!(
            s,
            "{law:<28} {:>6} {:>20} {:>20} {:>20} {:>10} {:>12} {:>12}  {}",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
        );
    };
    line(
        &mut s,
        "law",
        &[
            "degree",
            "limits allow",
            "deflection allows",
            "robustness allows",
            "t_f",
            "peak torque",
            "deflection",
            "worst residual (nonlinear), where",
        ],
    );
    for (law, cells) in rows(r, candidates) {
        let c: Vec<&str> = cells.iter().map(String::as_str).collect();
        line(&mut s, &law, &c);
    }
    s
}

/// The choice in a sentence.
pub fn verdict(choice: &Choice) -> String {
    let best = choice.best();
    format!(
        "chosen: the {} law at degree {}, t_f = {:.4} s (the shortest of the candidates)",
        best.law,
        best.degree,
        best.tf.unwrap_or(f64::NAN)
    )
}

/// The whole decision: the requirement, the table, and the choice.
pub fn decision(choice: &Choice) -> String {
    let optimised = choice.optimised.as_ref().map_or(String::new(), |o| {
        format!(
            "\nfaster still: an optimised continuous torque ({} knots, linear between them), \
             beyond the laws' minimum-degree polynomials, settles in t_f = {:.4} s (worst \
             {}, at {}, on the nonlinear model): it is the motion planned\n",
            o.command.torques.len(),
            o.command.tf,
            residual_text(&choice.requirement, o.confirmed.residual),
            box_point(o.confirmed.at, &choice.requirement)
        )
    });
    format!(
        "the fastest motion that {}:\n{}{}{optimised}\n",
        requirement_text(&choice.requirement),
        table(&choice.requirement, &choice.candidates),
        verdict(choice)
    )
}

/// An error of the choice, with the decision table when there is one.
pub fn error_text(r: &Requirement, e: &BestError) -> String {
    match e {
        BestError::CannotMeet { candidates, .. } => {
            format!("{e}\n{}", table(r, candidates))
        }
        other => other.to_string(),
    }
}

/// The race as text: each entrant's total time to the requirement, its peak torque and its
/// worst residual, fastest first.
pub fn race_table(race: &Race) -> String {
    let r = &race.requirement;
    let mut laps: Vec<&Lap> = race.laps.iter().collect();
    laps.sort_by(|a, b| {
        let t = |l: &Lap| l.total.unwrap_or(f64::INFINITY);
        t(a).total_cmp(&t(b))
    });
    let mut s = format!(
        "the time each method takes when it {}, under the same limits:\n",
        requirement_text(r)
    );
    let _ = writeln!(
        s,
        "{:<44} {:>11} {:>12}  worst residual (nonlinear), where",
        "method", "total", "peak torque"
    );
    for l in laps {
        let total = l.total.map_or("never".to_string(), |t| format!("{t:.4} s"));
        let peak = l
            .peak_torque
            .map_or("-".to_string(), |p| format!("{} N m", sig(p)));
        let worst = match (l.worst, &l.note) {
            (Some(w), _) => format!(
                "{}, at {}",
                residual_text(r, w.residual),
                box_point(w.at, r)
            ),
            (None, Some(note)) => note.clone(),
            (None, None) => "-".into(),
        };
        let _ = writeln!(
            s,
            "{:<44} {total:>11} {peak:>12}  {worst}",
            l.entrant.to_string()
        );
    }
    if let Some(l) = &race.limit {
        let _ = writeln!(
            s,
            "{:<44} {:>11} {:>12}  the shortest torque command of any shape ({} intervals)",
            "the limit",
            format!("{:.4} s", l.tf),
            format!(
                "{} N m",
                sig(l.torques.iter().fold(0.0f64, |m, t| m.max(t.abs())))
            ),
            l.torques.len()
        );
    }
    if let (Some(f), Some(sh)) = (race.fastest_flat(), race.fastest_shaped()) {
        let (tf, ts) = (f.total.unwrap_or(f64::NAN), sh.total.unwrap_or(f64::NAN));
        let limit = race.limit.as_ref().map_or(String::new(), |l| {
            format!(", {:.3} times the limit", tf / l.tf)
        });
        let _ = writeln!(
            s,
            "fastest flat motion: {} in {tf:.4} s, {:.3} times the best shaper ({}, {ts:.4} s){limit}",
            f.entrant,
            tf / ts,
            sh.entrant
        );
    }
    s
}

/// The race as a bar chart: "time to settle within spec", fastest at the top, the fastest flat
/// motion and the fastest shaped one highlighted.
pub fn race_bars(race: &Race, title: &str) -> Bars {
    let mut laps: Vec<&Lap> = race.laps.iter().collect();
    laps.sort_by(|a, b| {
        let t = |l: &Lap| l.total.unwrap_or(f64::INFINITY);
        t(a).total_cmp(&t(b))
    });
    let best = [race.fastest_flat(), race.fastest_shaped()];
    Bars {
        title: title.to_string(),
        x_label: "time to settle within spec (s)".into(),
        highlight: laps
            .iter()
            .enumerate()
            .filter(|(_, l)| best.iter().flatten().any(|b| std::ptr::eq(*b, **l)))
            .map(|(i, _)| i)
            .collect(),
        bars: laps
            .iter()
            .map(|l| (l.entrant.to_string(), l.total))
            .chain(
                race.limit
                    .iter()
                    .map(|l| ("the limit (any torque shape)".to_string(), Some(l.tf))),
            )
            .collect(),
    }
}
