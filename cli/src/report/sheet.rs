//! The datasheet of a report, assembled from the model, the runs and the sensitivity.

use super::MotionSpec;
use super::runs::Run;
use super::sensitivity::{Sensitivity, degrees};
use crate::datasheet::{
    BalanceRow, Constant, Datasheet, Figure, LinkRow, ModeRow, PassiveRow, SensitivityRow,
    VibrationRow,
};
use crate::render::check::is_rounding_zero;
use flatarm::FlatRobot;
use flatarm::motion::laws::{self, Mode};
use flatarm_codegen::Model;
use flatarm_codegen::model::Plane;

/// The datasheet of `model` for `motion`, with the runs, the sensitivity and the figures.
pub(super) fn sheet(
    robot: &(dyn FlatRobot + Sync),
    model: &Model,
    motion: &MotionSpec,
    runs: &[Run],
    sensitivity: Option<&Sensitivity>,
    plots: Vec<Figure>,
) -> Datasheet {
    let r = &model.robot;
    let spec = robot.spec();
    let plane = match r.plane {
        Plane::Horizontal => "horizontal plane".to_string(),
        Plane::Vertical => format!("vertical plane, g = {} m/s^2", r.gravity),
    };
    Datasheet {
        name: r.name.clone(),
        file: r.file.clone(),
        description: r.description.clone(),
        plane,
        links: link_rows(&spec),
        passive: passive_rows(r),
        balance: balance_rows(model),
        constants: constants(robot, model),
        modes: modes(robot),
        equations: crate::render::check::equations(model),
        motion: motion_text(motion),
        vibration: runs.iter().map(vibration_row).collect(),
        // `report::report` adds it: the choice is computed once, with the runs.
        recommended: None,
        // `report::report` adds the amplification check's, which needs the runs again.
        warnings: Vec::new(),
        sensitivity: sensitivity.map(sensitivity_rows).unwrap_or_default(),
        sensitivity_note: sensitivity.map(sensitivity_note).unwrap_or_default(),
        plots,
    }
}

fn link_rows(spec: &flatarm::Spec) -> Vec<LinkRow> {
    (spec.links.iter().enumerate())
        .map(|(i, l)| LinkRow {
            index: i + 1,
            mass: l.mass,
            inertia: l.inertia,
            length: l.length,
            com: l.com,
            counterweight_mass: l.counterweight_mass,
            counterweight_distance: l.counterweight_distance,
        })
        .collect()
}

fn passive_rows(r: &flatarm_codegen::model::Robot) -> Vec<PassiveRow> {
    (r.passive.iter().enumerate())
        .map(|(i, p)| PassiveRow {
            joint: r.passive_joint(i),
            stiffness: p.stiffness,
            damping: p.damping,
            coulomb: p.coulomb,
            stiction: p.stiction,
        })
        .collect()
}

fn balance_rows(model: &Model) -> Vec<BalanceRow> {
    (model.balance.iter())
        .map(|b| {
            let (static_moment, offset_mm) = if is_rounding_zero(model, b.link) {
                (0.0, 0.0)
            } else {
                (b.static_moment, b.offset * 1e3)
            };
            BalanceRow {
                link: b.link + 1,
                static_moment,
                offset_mm,
                required: b.required,
                balanced: b.balanced,
            }
        })
        .collect()
}

/// What the report's runs are: the motion, and how each law's torques are applied and watched.
fn motion_text(motion: &MotionSpec) -> String {
    format!(
        "Rest to rest from q = {:?} deg to q = {:?} deg in t_f = {} s; each law's torques \
         applied open loop to a simulation of the full nonlinear model (adaptive \
         Dormand-Prince, rtol 1e-10) with the spring and the viscous damper, watched for {} s \
         after t_f. Residuals are measured from t_f on.",
        motion.motion.from,
        motion.motion.to,
        motion.time(),
        motion.window
    )
}

fn constants(robot: &(dyn FlatRobot + Sync), model: &Model) -> Vec<Constant> {
    let spec = robot.spec();
    let m0 = spec.motors();
    let mut constants: Vec<Constant> = model
        .tail_inertias
        .iter()
        .enumerate()
        .map(|(i, v)| Constant {
            name: format!("I*_{}", m0 + i),
            value: *v,
            unit: "kg m^2".into(),
            note: "tail inertia (paper eq. 2)".into(),
        })
        .collect();
    if let Some(w) = model.natural_frequency {
        constants.push(Constant {
            name: "w_n".into(),
            value: w / std::f64::consts::TAU,
            unit: "Hz".into(),
            note: format!("natural frequency, paper eq. 19 ({w:.6} rad/s)"),
        });
    }
    if let Ok(ws) = laws::tail_natural_frequencies(&spec) {
        for (i, w) in ws.iter().enumerate() {
            constants.push(Constant {
                name: format!("f_{}", i + 1),
                value: w / std::f64::consts::TAU,
                unit: "Hz".into(),
                note: "tail natural frequency, from its linear model (eigenvalues)".into(),
            });
        }
    }
    for (k, j) in model.props.iter().map(|p| p.inertia).enumerate() {
        constants.push(Constant {
            name: format!("J_{}", k + 1),
            value: j,
            unit: "kg m^2".into(),
            note: "link inertia about its joint, distal mass lumped".into(),
        });
    }
    // The motor limits that `--time min` and the planners' checks use.
    for (i, l) in robot.motor_limits().iter().enumerate() {
        let rows = [
            (l.max_torque, "tau_max", "N m", "largest |torque| of motor"),
            (
                l.max_speed,
                "qd_max",
                "rad/s",
                "largest |speed| of the joint of motor",
            ),
        ];
        for (value, name, unit, what) in rows {
            if let Some(value) = value {
                constants.push(Constant {
                    name: format!("{name}_{}", i + 1),
                    value,
                    unit: unit.into(),
                    note: format!("{what} {} (the YAML's motors list)", i + 1),
                });
            }
        }
    }
    constants
}

/// The tail's modes in both actuation modes, with damping.
fn modes(robot: &(dyn FlatRobot + Sync)) -> Vec<ModeRow> {
    let spec = robot.spec();
    let mut rows = Vec::new();
    for mode in [Mode::Torque, Mode::Position] {
        let polynomial = match mode {
            Mode::Torque => "D_T: the motors apply the planned torques",
            Mode::Position => "D_P: the motors hold the planned angles",
        };
        for (i, m) in laws::modes(&spec, mode)
            .unwrap_or_default()
            .iter()
            .enumerate()
        {
            rows.push(ModeRow {
                mode: mode.name().into(),
                polynomial: polynomial.into(),
                index: i + 1,
                natural_hz: m.natural_hz(),
                damping_ratio: m.damping_ratio,
            });
        }
    }
    rows
}

fn vibration_row((s, o): &Run) -> VibrationRow {
    let mt = &o.metrics;
    let p0 = mt.passive.first();
    VibrationRow {
        law: s.label(),
        tf_s: mt.tf,
        slowed: s.slowed_to.is_some(),
        passive_pp_deg: p0.map_or(0.0, |p| p.peak_to_peak.to_degrees()),
        passive_max_deg: p0.map_or(0.0, |p| p.max_deviation.to_degrees()),
        frequency_hz: p0.and_then(|p| p.frequency_hz),
        tip_error_mm: mt.tip_error_mm,
        tip_residual_mm: mt.tip_residual_mm,
        settle_time_s: mt.settle_time,
        peak_torque: mt.peak_torque.iter().copied().fold(0.0, f64::max),
        rms_torque: mt.rms_torque.iter().copied().fold(0.0, f64::max),
    }
}

fn sensitivity_rows(s: &Sensitivity) -> Vec<SensitivityRow> {
    let e = &s.options.curve_errors;
    let at = |v: &[f64], want: f64| e.iter().position(|x| (x - want).abs() < 1e-9).map(|i| v[i]);
    s.curves
        .iter()
        .map(|c| {
            let k = degrees(&c.k.residuals);
            SensitivityRow {
                law: c.label.clone(),
                nominal_deg: at(&k, 0.0),
                k_minus_10_deg: at(&k, -0.1),
                k_plus_10_deg: at(&k, 0.1),
                c_extremes_deg: (!c.c.residuals.is_empty()).then(|| c.c.worst().to_degrees()),
                k_tolerance_pct: c.k_tolerance.map(|t| 100.0 * t),
            }
        })
        .collect()
}

fn sensitivity_note(s: &Sensitivity) -> String {
    let e = &s.options.curve_errors;
    let (lo, hi) = (
        e.first().copied().unwrap_or(0.0) * 100.0,
        e.last().copied().unwrap_or(0.0) * 100.0,
    );
    format!(
        "Each law's torques are planned on the model and applied to an arm whose every stiffness \
         (or every damping coefficient) is the model's times (1 + error), for errors from {lo:.0} % \
         to {hi:.0} %. The k tolerance is the largest error e such that every stiffness error in \
         ±e leaves a residual of at most {} deg (linear between the simulated errors).",
        s.options.tolerance_deg
    )
}
