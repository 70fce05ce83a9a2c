//! From the parsed file to a [`Robot`]: the YAML-only rules (names, the plane, the list of
//! passive joints, the motion section) here, every physical rule through `flatarm-core`, and
//! every problem collected so that a user sees all of them at once.

use flatarm_core::law::{Law, Mode};
use flatarm_core::rules::{self, Field, ParamError};
use flatarm_core::{Link, MAX_LINKS, MotorLimit, PassiveJoint, Settle, Uncertainty};

use super::schema::{
    LinkFile, MotionFile, MotorFile, PassiveFile, RobotFile, SettleFile, UncertaintyFile,
};
use super::{DEFAULT_BALANCE_TOLERANCE, Plane, RefMotion, Robot, STANDARD_GRAVITY};
use crate::error::{Collector, Error};

/// Type names that would be a keyword (`self` gives `Self`) or shadow a type that generated code
/// or its users name unqualified.
const RESERVED: [&str; 8] = [
    "Self", "Option", "Result", "Vec", "String", "Box", "Some", "None",
];

/// Whether `name` would name a generated type that is reserved in Rust (`self`, `box`,
/// `option`, ...), which validation rejects.
pub fn is_reserved_name(name: &str) -> bool {
    RESERVED.contains(&type_name(name).as_str())
}

/// UpperCamelCase from snake/kebab case: `paper_4dof` -> `Paper4dof`.
pub(crate) fn type_name(name: &str) -> String {
    name.split(['_', '-'])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut cs = w.chars();
            match cs.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + cs.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// A value checked by one of `flatarm-core`'s rules, reported at the YAML field `path`.
fn check(c: &mut Collector, path: &str, field: Field, value: f64) {
    scaled(c, path, field, value, 1.0);
}

fn check_name(c: &mut Collector, name: &str) {
    let name_ok = name
        .chars()
        .next()
        .is_some_and(|ch| ch.is_ascii_alphabetic())
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
    if !name_ok {
        c.push(
            "name",
            format!(
                "must start with a letter and contain only letters, digits, '_' or '-' (it names the \
                 generated Rust type); got {name:?}"
            ),
        );
    } else if is_reserved_name(name) {
        c.push(
            "name",
            format!(
                "{name:?} would name the generated type `{}`, which is reserved in Rust; choose another name, e.g. \"{name}_arm\"",
                type_name(name),
            ),
        );
    }
}

/// Gravity from the plane: none in a horizontal plane, [`STANDARD_GRAVITY`] by default in a
/// vertical one.
fn gravity(c: &mut Collector, plane: Plane, given: Option<f64>) -> f64 {
    match (plane, given) {
        (Plane::Horizontal, None) => 0.0,
        (Plane::Horizontal, Some(g)) => {
            if g != 0.0 {
                c.push(
                    "gravity",
                    format!("does not act in a horizontal plane; remove it or set `plane: vertical` (got {g})"),
                );
            }
            0.0
        }
        (Plane::Vertical, g) => {
            let g = g.unwrap_or(STANDARD_GRAVITY);
            check(c, "gravity", Field::Gravity, g);
            if g == 0.0 {
                c.push(
                    "gravity",
                    "must be > 0 in a vertical plane; for an arm without gravity set `plane: horizontal`",
                );
            }
            g
        }
    }
}

fn links(c: &mut Collector, raw: &[LinkFile]) -> Vec<Link> {
    let n = raw.len();
    if n < 2 {
        c.push("links", ParamError::TooFewLinks { links: n }.to_string());
    } else if n > MAX_LINKS {
        c.push("links", ParamError::TooManyLinks { links: n }.to_string());
    }
    let links: Vec<Link> = raw
        .iter()
        .take(MAX_LINKS)
        .map(|l| {
            let (cm, cd) = l
                .counterweight
                .as_ref()
                .map_or((0.0, 0.0), |cw| (cw.mass, cw.distance));
            Link {
                mass: l.mass,
                inertia: l.inertia,
                length: l.length,
                com: l.com,
                counterweight_mass: cm,
                counterweight_distance: cd,
            }
        })
        .collect();
    for (i, l) in links.iter().enumerate() {
        for e in rules::link_violations(i + 1, l) {
            if let ParamError::Invalid { field, .. } = e
                && let Some(r) = e.requirement()
            {
                c.push(format!("links[{i}].{}", field.key()), r.to_string());
            } else if let ParamError::ComBeyondLength { .. } = e {
                c.push(format!("links[{i}].com"), e.to_string());
            }
        }
    }
    links
}

fn passive_joints(c: &mut Collector, raw: &[PassiveFile], n: usize) -> Vec<PassiveJoint> {
    let p = raw.len();
    if p == 0 {
        c.push("passive_joints", ParamError::NoPassiveJoint.to_string());
    }
    let passive: Vec<PassiveJoint> = raw
        .iter()
        .take(MAX_LINKS)
        .map(|pj| {
            let coulomb = pj.coulomb.unwrap_or(0.0);
            PassiveJoint::new(pj.stiffness, pj.damping)
                .with_friction(coulomb, pj.stiction.unwrap_or(coulomb))
        })
        .collect();
    for (i, pj) in passive.iter().enumerate() {
        for e in rules::passive_violations(i + 1, pj) {
            match e {
                ParamError::Invalid { field, .. } => {
                    if let Some(r) = e.requirement() {
                        c.push(
                            format!("passive_joints[{i}].{}", field.key()),
                            r.to_string(),
                        );
                    }
                }
                ParamError::StictionBelowCoulomb {
                    coulomb, stiction, ..
                } => c.push(
                    format!("passive_joints[{i}].stiction"),
                    format!(
                        "must be >= coulomb ({coulomb} N m): static friction is at least the \
                         kinetic level; leave `stiction` out for F_s = F (got {stiction})"
                    ),
                ),
                _ => {}
            }
        }
    }
    if (2..=MAX_LINKS).contains(&n) && p >= 1 {
        let joints: Vec<usize> = raw.iter().take(MAX_LINKS).map(|pj| pj.joint).collect();
        joint_order(c, &joints, n);
    }
    passive
}

/// The passive joints must be the last `p` joints, each listed once, in order.
fn joint_order(c: &mut Collector, got: &[usize], n: usize) {
    let p = got.len();
    if p >= n {
        c.push(
            "passive_joints",
            ParamError::NoMotor {
                links: n,
                passive: p,
            }
            .to_string(),
        );
        return;
    }
    let want: Vec<usize> = (n - p + 1..=n).collect();
    let mut sorted = got.to_vec();
    sorted.sort_unstable();
    let duplicate = sorted.windows(2).find(|w| w[0] == w[1]).map(|w| w[0]);
    let joints = if p == 1 {
        "joint".to_string()
    } else {
        format!("{p} joints")
    };
    let message = if let Some(j) = duplicate {
        format!("joint {j} is listed twice; list each passive joint once")
    } else if let Some(&j) = got.iter().find(|&&j| j < 1 || j > n) {
        format!("joint {j} does not exist: the arm has joints 1..={n}")
    } else if sorted != want {
        let bad = sorted
            .iter()
            .find(|j| !want.contains(j))
            .copied()
            .unwrap_or(0);
        format!(
            "joint {bad} of {n} cannot be passive while a later joint has a motor: the passive \
             joints must end the chain (with {p} passive {joints}: {want:?})"
        )
    } else if got != want {
        format!("list the passive joints in order along the chain: {want:?} (got {got:?})")
    } else {
        return;
    };
    c.push("passive_joints", message);
}

fn motion(c: &mut Collector, m: &MotionFile, n: usize, p: usize) {
    if !(m.time.is_finite() && m.time > 0.0) {
        let finite = if m.time.is_finite() {
            ""
        } else {
            "a finite number "
        };
        c.push(
            "motion.time",
            format!("must be {finite}> 0 s (got {})", m.time),
        );
    }
    for (what, v) in [("from", &m.from), ("to", &m.to)] {
        if v.len() != n {
            c.push(
                format!("motion.{what}"),
                format!(
                    "needs {n} joint angles in degrees, one per joint (got {})",
                    v.len()
                ),
            );
            continue;
        }
        for (j, a) in v.iter().enumerate() {
            let f = format!("motion.{what}[{j}]");
            if !a.is_finite() {
                c.push(f, format!("must be a finite number in degrees (got {a})"));
            } else if j + p >= n && *a != 0.0 {
                c.push(
                    f,
                    format!(
                        "must be 0: a passive joint is at rest (spring unloaded) at both ends of the motion (got {a})"
                    ),
                );
            }
        }
    }
}

/// The `motors` section: one entry per motor (joints `1 ..= n-p`), each limit `> 0` by the rules
/// of `flatarm-core`. Without the section every motor is unlimited.
fn motors(c: &mut Collector, raw: Option<&[MotorFile]>, motors: usize) -> Vec<MotorLimit> {
    let Some(raw) = raw else {
        return vec![MotorLimit::NONE; motors];
    };
    if raw.len() != motors {
        c.push(
            "motors",
            format!(
                "needs one entry per motor, {motors} for joints 1..={motors} (the passive joints \
                 have no motor; got {})",
                raw.len()
            ),
        );
    }
    let limits: Vec<MotorLimit> = raw
        .iter()
        .take(MAX_LINKS)
        .map(|m| MotorLimit {
            max_torque: m.max_torque,
            max_speed: m.max_speed,
        })
        .collect();
    for (i, l) in limits.iter().enumerate() {
        for e in rules::motor_violations(i + 1, l) {
            if let ParamError::Invalid { field, .. } = e
                && let Some(r) = e.requirement()
            {
                c.push(format!("motors[{i}].{}", field.key()), r.to_string());
            }
        }
    }
    limits
}

/// A value of the YAML in its own units (`scale` turns it into flatarm's: degrees to rad, mm to
/// m), checked by `field`'s rule, reported at `path`.
fn scaled(c: &mut Collector, path: &str, field: Field, value: f64, scale: f64) -> f64 {
    if let Err(e) = field.check(flatarm_core::Item::Arm, value)
        && let Some(r) = e.requirement()
    {
        c.push(path, r.to_string());
    }
    value * scale
}

/// Each passive joint's `max_deflection` (deg in the file, rad here).
fn deflections(c: &mut Collector, raw: &[PassiveFile]) -> Vec<Option<f64>> {
    raw.iter()
        .take(MAX_LINKS)
        .enumerate()
        .map(|(i, pj)| {
            let path = format!("passive_joints[{i}].max_deflection");
            pj.max_deflection
                .map(|d| scaled(c, &path, Field::MaxDeflection, d, 1f64.to_radians()))
        })
        .collect()
}

/// The `uncertainty` section, with each passive joint's own override field by field.
fn uncertainties(
    c: &mut Collector,
    arm: Option<&UncertaintyFile>,
    raw: &[PassiveFile],
) -> Vec<Uncertainty> {
    let read = |c: &mut Collector, path: &str, u: Option<&UncertaintyFile>, base: Uncertainty| {
        let Some(u) = u else { return base };
        let mut out = base;
        for (given, field, slot) in [
            (u.stiffness, Field::StiffnessUncertainty, &mut out.stiffness),
            (u.damping, Field::DampingUncertainty, &mut out.damping),
        ] {
            if let Some(v) = given {
                let at = match path {
                    "" => field.key().to_string(),
                    _ => format!("{path}.{}", field.key()),
                };
                *slot = scaled(c, &at, field, v, 1.0);
            }
        }
        out
    };
    let base = read(c, "", arm, Uncertainty::NONE);
    raw.iter()
        .take(MAX_LINKS)
        .enumerate()
        .map(|(i, pj)| {
            read(
                c,
                &format!("passive_joints[{i}]"),
                pj.uncertainty.as_ref(),
                base,
            )
        })
        .collect()
}

/// The `settle` section: exactly one of `residual` (deg) and `tip` (mm).
fn settle(c: &mut Collector, raw: Option<&SettleFile>) -> Option<Settle> {
    let raw = raw?;
    match (raw.residual, raw.tip) {
        (Some(r), None) => Some(Settle::Passive(scaled(
            c,
            "settle.residual",
            Field::SettleResidual,
            r,
            1f64.to_radians(),
        ))),
        (None, Some(t)) => Some(Settle::Tip(scaled(
            c,
            "settle.tip",
            Field::SettleTip,
            t,
            1e-3,
        ))),
        _ => {
            c.push(
                "settle",
                "give one of `residual` (deg, the largest |q| of every passive joint after the \
                 motion) and `tip` (mm, the end effector's largest distance from its target)",
            );
            None
        }
    }
}

fn robust_orders(c: &mut Collector, orders: &[usize], passive: usize) {
    // The range is Law::robust's, the degree Law::plannable's; R = 1 is a valid law but not a
    // list entry here.
    for (i, &r) in orders.iter().enumerate() {
        let why = match Law::robust(r, Mode::Torque) {
            Ok(Law::Exact) => "R = 1 is the exact law, always emitted".to_string(),
            Ok(law) => match law.plannable(passive) {
                Ok(()) => continue,
                Err(e) => e.to_string(),
            },
            Err(e) => e.to_string(),
        };
        c.push(format!("robust_orders[{i}]"), why);
    }
    let mut sorted = orders.to_vec();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        c.push("robust_orders", format!("order {} is listed twice", w[0]));
    }
}

/// Validates a parsed robot file: every problem is collected before any is reported.
pub(crate) fn validate(raw: RobotFile, file: &str) -> Result<Robot, Error> {
    let mut c = Collector::default();
    check_name(&mut c, &raw.name);
    let gravity = gravity(&mut c, raw.plane, raw.gravity);
    let tolerance = raw.balance_tolerance.unwrap_or(DEFAULT_BALANCE_TOLERANCE);
    check(
        &mut c,
        "balance_tolerance",
        Field::BalanceTolerance,
        tolerance,
    );
    let links = links(&mut c, &raw.links);
    let passive = passive_joints(&mut c, &raw.passive_joints, raw.links.len());
    if let Some(m) = &raw.motion {
        motion(&mut c, m, raw.links.len(), raw.passive_joints.len());
    }
    robust_orders(&mut c, &raw.robust_orders, raw.passive_joints.len());
    let motor_count = raw.links.len().saturating_sub(raw.passive_joints.len());
    let motor_limits = motors(&mut c, raw.motors.as_deref(), motor_count);
    let max_deflection = deflections(&mut c, &raw.passive_joints);
    let uncertainty = uncertainties(&mut c, raw.uncertainty.as_ref(), &raw.passive_joints);
    let settle = settle(&mut c, raw.settle.as_ref());
    c.finish(file)?;
    Ok(Robot {
        file: file.to_string(),
        type_name: type_name(&raw.name),
        name: raw.name,
        description: raw.description.unwrap_or_default(),
        plane: raw.plane,
        gravity,
        tolerance,
        links,
        passive,
        parametric: raw.parametric,
        robust_orders: raw.robust_orders,
        motor_limits,
        max_deflection,
        uncertainty,
        settle,
        motion: raw.motion.map(|m| RefMotion {
            from_deg: m.from,
            to_deg: m.to,
            time: m.time,
        }),
    })
}

#[cfg(test)]
mod tests {
    /// The shipped two-spring arm, with its `robust_orders` replaced.
    fn two_springs(orders: &str) -> Result<super::Robot, crate::error::Error> {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../robots/3dof_two_springs.yaml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains("robust_orders: [2]"));
        let text = text.replace("robust_orders: [2]", &format!("robust_orders: {orders}"));
        super::super::parse(&text, "3dof_two_springs.yaml")
    }

    #[test]
    fn robust_orders_follow_the_laws_rules() {
        // R = 2 on two passive joints needs degree 4 * 2 * 2 + 5 = 21: plannable.
        assert!(two_springs("[2]").is_ok());
        // R = 3 needs 29, beyond the planner's 25: refused at its entry, with Law::plannable's
        // message; R = 6 is beyond Law::robust's range; R = 1 is the exact law.
        for (orders, words) in [
            ("[3]", "degree at least 29"),
            ("[6]", "at most 5"),
            ("[1]", "the exact law, always emitted"),
        ] {
            let e = two_springs(orders).unwrap_err().to_string();
            assert!(
                e.contains("robust_orders[0]") && e.contains(words),
                "{orders}: {e}"
            );
        }
    }
}

#[cfg(test)]
mod friction_tests {
    use crate::model::parse;

    fn robot(friction: &str) -> String {
        format!(
            "name: arm\nplane: horizontal\nlinks:\n  - {{ mass: 0.03, inertia: 4.0e-5, length: 0.13, com: 0.07 }}\n  - {{ mass: 0.02, inertia: 3.5e-5, length: 0.08, com: 0.0 }}\npassive_joints:\n  - {{ joint: 2, stiffness: 2.6e-3, damping: 1.87e-5{friction} }}\n"
        )
    }

    #[test]
    fn coulomb_and_stiction_are_read_with_their_defaults() {
        let r = parse(&robot(""), "arm.yaml").unwrap();
        assert_eq!((r.passive[0].coulomb, r.passive[0].stiction), (0.0, 0.0));
        let r = parse(&robot(", coulomb: 2.0e-4"), "arm.yaml").unwrap();
        assert_eq!((r.passive[0].coulomb, r.passive[0].stiction), (2e-4, 2e-4));
        let r = parse(&robot(", coulomb: 2.0e-4, stiction: 2.6e-4"), "arm.yaml").unwrap();
        assert_eq!(
            (r.passive[0].coulomb, r.passive[0].stiction),
            (2e-4, 2.6e-4)
        );
    }

    #[test]
    fn bad_friction_names_the_field_and_what_is_valid() {
        let e = parse(&robot(", coulomb: -2.0e-4"), "arm.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("passive_joints[0].coulomb: must be >= 0 N m") && e.contains("-0.0002"),
            "{e}"
        );
        let e = parse(&robot(", coulomb: 2.0e-4, stiction: 1.0e-4"), "arm.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("passive_joints[0].stiction: must be >= coulomb (0.0002 N m)")
                && e.contains("got 0.0001"),
            "{e}"
        );
        let e = parse(&robot(", stiction: .nan"), "arm.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("passive_joints[0].stiction: must be a finite number"),
            "{e}"
        );
        // The same rule at run time, through flatarm-core.
        let pj = flatarm_core::PassiveJoint::new(1.0, 0.0).with_friction(2e-4, 1e-4);
        let e = flatarm_core::rules::passive_violations(2, &pj)
            .next()
            .unwrap();
        assert!(
            e.to_string()
                .starts_with("joint 2 stiction: must be >= its coulomb friction"),
            "{e}"
        );
    }
}
