//! A run's metrics as the `simulate` command prints them: a table, or JSON.

use flatarm::experiments::job::{self, Metrics};
use flatarm::fmt::Sig;
use std::fmt::Write as _;

/// What drove a run, for titles: the CSV profile replayed, or the law and its degree.
fn driver(m: &Metrics, profile: Option<&str>) -> String {
    match profile {
        Some(file) => format!("torque profile {file}"),
        None if m.degree > 0 => format!("{} law, degree {}", m.law, m.degree),
        None => format!("{} law", m.law),
    }
}

/// The metrics as the table `simulate` prints; `profile` names the CSV profile that was replayed,
/// if one was.
pub fn table(name: &str, m: &Metrics, t_end: f64, profile: Option<&str>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{name}: {}, {}, t_f = {} s, simulated to {:.3} s",
        driver(m, profile),
        m.drive,
        m.tf,
        t_end
    );
    for p in &m.passive {
        let freq = match p.frequency_hz {
            Some(f) => format!("{} Hz", Sig(f)),
            None if p.peak_to_peak < job::RESOLVED_RESIDUAL => format!(
                "below the simulation's resolution ({} deg) for a frequency",
                Sig(job::RESOLVED_RESIDUAL.to_degrees())
            ),
            None => "no oscillation".to_string(),
        };
        let _ = writeln!(
            s,
            "  passive joint {}: residual {} deg max, {} deg peak-to-peak, {freq}, {} deg at the \
             end",
            p.joint,
            Sig(p.max_deviation.to_degrees()),
            Sig(p.peak_to_peak.to_degrees()),
            Sig(p.final_deflection.to_degrees())
        );
    }
    let settle = m
        .settle_time
        .map_or(format!("not within {} mm in the window", m.band_mm), |t| {
            format!("within {} mm {} s after t_f", m.band_mm, Sig(t))
        });
    let _ = writeln!(
        s,
        "  end effector: error at t_f {} mm, residual {} mm max ({} mm peak-to-peak), {settle}, {} mm from the target at the end",
        Sig(m.tip_error_mm),
        Sig(m.tip_residual_mm),
        Sig(m.tip_residual_pp_mm),
        Sig(m.tip_final_mm)
    );
    for tr in &m.tracking {
        let _ = writeln!(
            s,
            "  motor joint {}: tracking error max {} deg during the motion, {} deg after",
            tr.joint,
            Sig(tr.during.to_degrees()),
            Sig(tr.after.to_degrees())
        );
    }
    let finals: Vec<String> = (m.motor_final.iter().enumerate())
        .map(|(j, e)| format!("joint {} {} deg", j + 1, Sig(e.to_degrees())))
        .collect();
    if !finals.is_empty() {
        let _ = writeln!(
            s,
            "  motor joints from their targets at the end: {}",
            finals.join(", ")
        );
    }
    for (i, (pk, rms)) in m.peak_torque.iter().zip(&m.rms_torque).enumerate() {
        let _ = writeln!(
            s,
            "  motor {}: peak {} N m, RMS {} N m",
            i + 1,
            Sig(*pk),
            Sig(*rms)
        );
    }
    s
}

/// The metrics as JSON; `law` and `degree` are null for a replayed CSV `profile`.
pub fn json(name: &str, m: &Metrics, profile: Option<&str>) -> serde_json::Value {
    let (law, degree) = match profile {
        Some(_) => (None, None),
        None => (Some(m.law.to_string()), Some(m.degree)),
    };
    serde_json::json!({
        "robot": name,
        "profile": profile,
        "law": law,
        "degree": degree,
        "tf_s": m.tf,
        "torque_end_s": m.torque_end,
        "passive": m.passive.iter().map(|p| serde_json::json!({
            "joint": p.joint,
            "residual_max_rad": p.max_deviation,
            "residual_peak_to_peak_rad": p.peak_to_peak,
            "frequency_hz": p.frequency_hz,
            "final_rad": p.final_deflection,
        })).collect::<Vec<_>>(),
        "motor_final_rad": m.motor_final,
        "tip_error_at_tf_mm": m.tip_error_mm,
        "tip_residual_max_mm": m.tip_residual_mm,
        "tip_residual_peak_to_peak_mm": m.tip_residual_pp_mm,
        "settle_time_s": m.settle_time,
        "band_mm": m.band_mm,
        "peak_torque_nm": m.peak_torque,
        "rms_torque_nm": m.rms_torque,
        "drive": m.drive.to_string(),
        "tip_final_mm": m.tip_final_mm,
        "tracking": m.tracking.iter().map(|t| serde_json::json!({
            "joint": t.joint,
            "during_rad": t.during,
            "after_rad": t.after,
        })).collect::<Vec<_>>(),
    })
}
