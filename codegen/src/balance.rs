//! The balance check of a robot file: `flatarm-core`'s rules (the derived mass properties, and
//! the flatness conditions with the counterweight that would fix each unbalanced link), reported
//! as diagnostics at the YAML fields.

use flatarm_core::ParamError;
use flatarm_core::balance::{self as rule, must_balance};
use flatarm_core::mass::{self, LinkMass};

use crate::error::{Diagnostic, Error};
use crate::model::Robot;

pub use flatarm_core::fmt::Sig;

/// The outcome of the balance check for one link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkBalance {
    /// 0-based link index.
    pub link: usize,
    /// Whether flatness requires `S_k = 0` for this link.
    pub required: bool,
    /// `S_k`, kg m.
    pub static_moment: f64,
    /// Centre-of-mass offset of links k..n from joint k, m.
    pub offset: f64,
    /// Whether `|offset| <= tolerance`.
    pub balanced: bool,
}

/// The mass properties of `robot`'s links (index 0 is link 1).
pub fn mass_properties(robot: &Robot) -> Vec<LinkMass> {
    let mut out = vec![LinkMass::default(); robot.dof()];
    mass::mass_properties(&robot.links, &mut out);
    out
}

/// Balance of every link.
pub fn report(robot: &Robot, props: &[LinkMass]) -> Vec<LinkBalance> {
    let motors = robot.motors();
    props
        .iter()
        .enumerate()
        .map(|(k, p)| LinkBalance {
            link: k,
            required: must_balance(motors, k),
            static_moment: p.static_moment,
            offset: p.offset(),
            balanced: p.offset().abs() <= robot.tolerance,
        })
        .collect()
}

/// Checks the derived mass properties and the flatness conditions; an unbalanced design is an
/// error that says, for each link, how far its assembly's centre of mass is off the joint and
/// what counterweight would balance it.
pub fn check(robot: &Robot) -> Result<Vec<LinkMass>, Error> {
    let spec = robot.spec();
    if let Err(e) = mass::check_derived(&robot.links) {
        let field = match e {
            ParamError::NotFinite { link, .. } | ParamError::NoTailInertia { link } => {
                format!("links[{}]", link - 1)
            }
            _ => String::new(),
        };
        return Err(Error::single(&robot.file, &field, None, e.to_string()));
    }
    let mut diagnostics: Vec<Diagnostic> = rule::imbalances(&spec)
        .map(|u| Diagnostic {
            field: format!("links[{}]", u.link - 1),
            location: None,
            message: u.to_string(),
        })
        .collect();
    if diagnostics.is_empty() {
        Ok(mass_properties(robot))
    } else {
        // Found from the tip inward; reported from the base out.
        diagnostics.reverse();
        Err(Error {
            file: robot.file.clone(),
            diagnostics,
        })
    }
}

/// Four significant digits, as a human reads a design value.
pub fn fmt_num(x: f64) -> String {
    Sig(x).to_string()
}
