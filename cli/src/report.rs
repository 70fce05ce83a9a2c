//! The text report of a derived model: the balance check with every link's residual, the derived
//! constants and the laws' smoothness needs, as the `check` command and the main job print it.

use flatarm::laws::{self, Mode};
use flatarm_codegen::Model;
use flatarm_codegen::balance::fmt_num;
use std::fmt::Write;

/// The balance report and derived constants of `model`, as plain text.
pub fn check_report(model: &Model) -> String {
    let r = &model.robot;
    let n = r.dof();
    let p = r.passive_count();
    let mut s = String::new();
    let plane = match r.plane {
        flatarm_codegen::model::Plane::Horizontal => "horizontal plane".to_string(),
        flatarm_codegen::model::Plane::Vertical => {
            format!("vertical plane, g = {} m/s^2", fmt_num(r.gravity))
        }
    };
    let _ = writeln!(
        s,
        "{} ({}): {n} links, {} motor(s), {p} passive joint(s), {plane}",
        r.name,
        r.file,
        r.motors()
    );
    let _ = writeln!(
        s,
        "  balance (tolerance {} mm):",
        fmt_num(r.tolerance * 1e3)
    );
    let _ = writeln!(
        s,
        "    link  S_k [kg m]      CoM offset [mm]  J_k [kg m^2]   check"
    );
    for b in &model.balance {
        let k = b.link;
        let status = match (b.required, b.balanced) {
            (true, true) => "balanced (required)",
            (true, false) => "NOT BALANCED (required)",
            (false, true) => "balanced",
            (false, false) => "not required",
        };
        let _ = writeln!(
            s,
            "    {:>4}  {:<14}  {:<15}  {:<13}  {status}",
            k + 1,
            format!("{:.4e}", b.static_moment),
            format!("{:+.4}", b.offset * 1e3),
            format!("{:.4e}", model.props[k].inertia),
        );
    }
    let m0 = r.motors();
    let stars: Vec<String> = model
        .tail_inertias
        .iter()
        .enumerate()
        .map(|(i, v)| format!("I*_{} = {:.6e}", m0 + i, v))
        .collect();
    let _ = writeln!(s, "  tail inertias (kg m^2): {}", stars.join(", "));
    if let Some(w) = model.natural_frequency {
        let _ = writeln!(
            s,
            "  natural frequency (eq. 19): {:.4} rad/s = {:.4} Hz",
            w,
            w / std::f64::consts::TAU
        );
    }
    for w in &model.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    for mode in [Mode::Torque, Mode::Position] {
        let polynomial = match mode {
            Mode::Torque => "D_T, the motors apply the planned torques",
            Mode::Position => "D_P, the motors hold the planned angles",
        };
        if let Ok(modes) = laws::modes(&model.robot.spec(), mode) {
            let list: Vec<String> = modes
                .iter()
                .map(|m| format!("{:.4} Hz (zeta {:.3e})", m.natural_hz(), m.damping_ratio))
                .collect();
            let _ = writeln!(s, "  {mode}-mode modes ({polynomial}): {}", list.join(", "));
        }
    }
    for t in &model.tail {
        let _ = writeln!(
            s,
            "  emitted law `{}`: planned flat output up to derivative {} (rest-to-rest degree >= {})",
            t.law.suffix(),
            t.derivatives,
            2 * t.derivatives + 1
        );
    }
    s
}

/// The derived expressions as formulas: M, b, g, tip and the tail torques.
pub fn formulas(model: &Model) -> Vec<(String, String)> {
    let g = &model.graph;
    let mut out = Vec::new();
    let n = model.robot.dof();
    for f in &model.functions {
        let label = |i: usize| match f.result {
            flatarm_codegen::derive::Shape::Matrix(_, c) => {
                format!("{}[{}][{}]", f.name, i / c + 1, i % c + 1)
            }
            flatarm_codegen::derive::Shape::Vector(_) => format!("{}[{}]", f.name, i + 1),
            flatarm_codegen::derive::Shape::Scalar => f.name.clone(),
        };
        if !matches!(
            f.name.as_str(),
            "mass_matrix" | "coriolis" | "gravity" | "tip"
        ) && !f.name.starts_with("tail_torque")
        {
            continue;
        }
        for (i, &o) in f.outputs.iter().enumerate() {
            if f.name == "mass_matrix" && i % n < i / n {
                continue; // symmetric: the upper triangle says it all
            }
            out.push((label(i), flatarm_codegen::formula::formula(g, o)));
        }
    }
    out
}
