//! The text report of a derived model: the balance check with every link's residual, the derived
//! constants and the laws' smoothness needs, as the `check` command and the main job print it.

use crate::datasheet::Equation;
use flatarm::Law;
use flatarm::fmt::Sig;
use flatarm::motion::laws::{self, Mode};
use flatarm_codegen::Model;
use flatarm_codegen::derive::{Derived, Shape};
use flatarm_codegen::formula::{Formula, name_mathml};
use flatarm_codegen::model::Robot;
use std::fmt::Write;

/// One passive joint's dry friction and its stick band, as `check` prints it: a joint that comes
/// to rest within `+-F/k` of its spring's rest stays there.
pub fn friction_line(joint: usize, pj: &flatarm::PassiveJoint) -> String {
    let band = |f: f64| (f / pj.stiffness).to_degrees();
    let stiction = if pj.stiction > pj.coulomb {
        format!(
            ", stiction F_s = {} N m (breakaway band F_s/k = +-{:.4} deg)",
            Sig(pj.stiction),
            band(pj.stiction)
        )
    } else {
        " (F_s = F)".to_string()
    };
    format!(
        "passive joint {joint}: Coulomb friction F = {} N m{stiction}; stick band F/k = +-{:.4} deg \
         (+-{:.4e} rad)",
        Sig(pj.coulomb),
        band(pj.coulomb),
        pj.coulomb / pj.stiffness
    )
}

/// What a friction law planned, for `plan` and `simulate`: the `coulomb` law's reversals (and the
/// force that turns the joint at each, against the static friction), the `equivalent-viscous`
/// law's damper; `None` for the other laws.
pub fn friction_plan<R: flatarm::FlatRobot + ?Sized>(
    motion: &flatarm::motion::laws::Motion<'_, R>,
) -> Option<String> {
    let mut s = String::new();
    if let Some(tail) = motion.coulomb_tail() {
        let all = tail.reversals();
        let mut reversals: Vec<String> = all
            .iter()
            .take(6)
            .map(|r| {
                format!(
                    "t = {:.4} s at {:.2} deg (turned by {:.3e} N m)",
                    r.t,
                    r.q.to_degrees(),
                    r.force
                )
            })
            .collect();
        if all.len() > 6 {
            reversals.push(format!("... ({} more)", all.len() - 6));
        }
        let _ = writeln!(
            s,
            "  coulomb law: deflection of degree {} (Newton: {} steps), F = {} N m, breakaway at \
             {:.3e} N m; {} reversal(s): {}",
            tail.degree(),
            tail.newton_steps(),
            Sig(tail.friction()),
            tail.breakaway(),
            tail.reversals().len(),
            reversals.join("; ")
        );
        if let Some(r) = tail
            .reversals()
            .iter()
            .find(|r| r.force <= tail.stiction() && tail.stiction() > tail.friction())
        {
            let _ = writeln!(
                s,
                "  warning: at t = {:.4} s only {:.3e} N m turns the joint, not above its static \
                 friction {} N m: it may stick there; give the motion less time",
                r.t,
                r.force,
                Sig(tail.stiction())
            );
        }
    }
    if let Some(e) = motion.equivalent_damping() {
        let _ = writeln!(
            s,
            "  equivalent viscous damper: c_eq = c + 4 F / (pi w A) = {:.4e} N m s/rad (c = {}, F = \
             {} N m, w = {:.4} rad/s the tail's natural frequency, A = {:.2} deg the exact law's \
             planned peak deflection)",
            e.equivalent,
            Sig(e.damping),
            Sig(e.coulomb),
            e.frequency,
            e.amplitude.to_degrees()
        );
    }
    (!s.is_empty()).then_some(s)
}

/// The balance report and derived constants of `model`, as plain text.
pub fn check_text(model: &Model) -> String {
    let mut s = String::new();
    balance_table(&mut s, model);
    derived_lines(&mut s, model);
    range_lines(&mut s, &model.robot);
    let p = model.robot.spec().passive_count();
    for t in &model.tail {
        let _ = writeln!(
            s,
            "  emitted law `{}`: planned flat output up to derivative {} (rest-to-rest degree >= {})",
            t.law.suffix(),
            t.derivatives,
            t.law.min_degree(p)
        );
    }
    s
}

/// Whether link `k`'s static moment is zero but for the rounding of its terms: it then reads as
/// 0, in the check and in the datasheet.
pub fn is_rounding_zero(model: &Model, k: usize) -> bool {
    (model.robot.links.get(k)).is_some_and(|l| model.props[k].static_moment_is_rounding(l))
}

/// The robot's line, and each link's static moment, centre-of-mass offset, inertia and balance.
fn balance_table(s: &mut String, model: &Model) {
    let r = &model.robot;
    let plane = match r.plane {
        flatarm_codegen::model::Plane::Horizontal => "horizontal plane".to_string(),
        flatarm_codegen::model::Plane::Vertical => {
            format!("vertical plane, g = {} m/s^2", Sig(r.gravity))
        }
    };
    let _ = writeln!(
        s,
        "{} ({}): {} links, {} motor(s), {} passive joint(s), {plane}",
        r.name,
        r.file,
        r.dof(),
        r.motors(),
        r.passive_count()
    );
    let _ = writeln!(s, "  balance (tolerance {} mm):", Sig(r.tolerance * 1e3));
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
        let (moment, offset) = if is_rounding_zero(model, k) {
            ("0".to_string(), "0".to_string())
        } else {
            (
                format!("{:.4e}", b.static_moment),
                format!("{:+.4}", b.offset * 1e3),
            )
        };
        let _ = writeln!(
            s,
            "    {:>4}  {:<14}  {:<15}  {:<13}  {status}",
            k + 1,
            moment,
            offset,
            format!("{:.4e}", model.props[k].inertia),
        );
    }
}

/// The tail inertias, the natural frequency, the generator's warnings and the tail's modes in
/// both actuation modes.
fn derived_lines(s: &mut String, model: &Model) {
    let m0 = model.robot.motors();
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
}

/// What the arm allows and how well it is known: the motor limits, each passive joint's range,
/// uncertainty and dry friction, and what "settled" means.
fn range_lines(s: &mut String, r: &Robot) {
    let limits: Vec<String> = (r.motor_limits.iter().enumerate())
        .filter(|(_, l)| l.max_torque.is_some() || l.max_speed.is_some())
        .map(|(i, l)| {
            let torque = l.max_torque.map(|t| format!("{} N m", Sig(t)));
            let speed = l.max_speed.map(|w| format!("{} rad/s", Sig(w)));
            let both: Vec<String> = [torque, speed].into_iter().flatten().collect();
            format!("motor {}: {}", i + 1, both.join(", "))
        })
        .collect();
    if !limits.is_empty() {
        let _ = writeln!(s, "  motor limits: {}", limits.join("; "));
    }
    for (i, (d, u)) in r.max_deflection.iter().zip(&r.uncertainty).enumerate() {
        let range = d.map_or("no range given".to_string(), |d| {
            format!("range +-{} deg", Sig(d.to_degrees()))
        });
        let _ = writeln!(
            s,
            "  passive joint {}: {range}; k known to +-{} %, c to +-{} %",
            r.passive_joint(i),
            Sig(100.0 * u.stiffness),
            Sig(100.0 * u.damping)
        );
    }
    for (i, pj) in r.passive.iter().enumerate() {
        if pj.has_friction() {
            let _ = writeln!(s, "  {}", friction_line(r.passive_joint(i), pj));
        }
    }
    if let Some(settle) = r.settle {
        let _ = writeln!(
            s,
            "  settled (for --time best): within {}",
            flatarm::experiments::best::settle_text(settle)
        );
    }
}

/// Characters of plain text per line of a long formula in the datasheet.
const LINE_WIDTH: usize = 90;

/// The derived expressions as equations, in plain text and in MathML: the mass matrix (upper
/// triangle), `b`, `g`, the end effector's position and each emitted law's tail torque, every
/// sum's like terms collected.
pub fn equations(model: &Model) -> Vec<Equation> {
    let g = &model.graph;
    let n = model.robot.dof();
    let m0 = model.robot.motors();
    let laws = model.laws().chain(model.coulomb.then_some(Law::Coulomb));
    let shown = [
        Derived::MassMatrix,
        Derived::Coriolis,
        Derived::Gravity,
        Derived::Tip,
    ]
    .into_iter()
    .chain(laws.map(Derived::TailTorque));
    let mut out = Vec::new();
    for which in shown {
        let Some(f) = model.derived(which) else {
            continue;
        };
        for (i, &o) in f.outputs.iter().enumerate() {
            let (row, col) = match f.result {
                Shape::Matrix(_, c) => (i / c + 1, i % c + 1),
                _ => (i + 1, 0),
            };
            if which == Derived::MassMatrix && i % n < i / n {
                continue; // symmetric: the upper triangle says it all
            }
            let lhs = match f.result {
                Shape::Matrix(..) => format!("{}[{row}][{col}]", f.name),
                Shape::Vector(_) => format!("{}[{row}]", f.name),
                Shape::Scalar => f.name.clone(),
            };
            let (name, note) = match which {
                Derived::MassMatrix => (format!("M_{row}_{col}"), "mass matrix".to_string()),
                Derived::Coriolis => (format!("b_{row}"), "Coriolis and centrifugal".into()),
                Derived::Gravity => (format!("g_{row}"), "gravity".into()),
                Derived::Tip => (
                    format!("{}_tip", if row == 1 { "x" } else { "y" }),
                    "end effector".into(),
                ),
                Derived::TailTorque(l) => (
                    format!("T_{m0}"),
                    format!("torque into the tail, law {}", l.suffix()),
                ),
                _ => (f.name.clone(), String::new()),
            };
            let rhs = Formula::of(g, o);
            out.push(Equation {
                lhs,
                rhs: rhs.to_string(),
                note,
                lhs_mathml: name_mathml(&name),
                rhs_mathml: rhs.mathml_lines(LINE_WIDTH),
            });
        }
    }
    out
}

/// The derived expressions as plain-text formulas `(lhs, rhs)`: [`equations`] without the
/// MathML.
pub fn formulas(model: &Model) -> Vec<(String, String)> {
    equations(model)
        .into_iter()
        .map(|e| (e.lhs, e.rhs))
        .collect()
}
