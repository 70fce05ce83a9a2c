//! The balance check of a robot file: `flatarm-core`'s rules (the derived mass properties, and
//! the flatness conditions with the counterweight that would fix each unbalanced link), reported
//! as diagnostics at the YAML fields.

use flatarm_core::ParamError;
use flatarm_core::balance as rule;
use flatarm_core::mass::{self, LinkMass};

use crate::error::{Diagnostic, Error};
use crate::model::Robot;

pub use flatarm_core::balance::LinkBalance;
pub use flatarm_core::fmt::Sig;

/// The mass properties of `robot`'s links (index 0 is link 1).
pub fn mass_properties(robot: &Robot) -> Vec<LinkMass> {
    let mut out = vec![LinkMass::default(); robot.dof()];
    mass::mass_properties(&robot.links, &mut out);
    out
}

/// Balance of every link (`flatarm-core`'s predicate).
pub fn report(robot: &Robot, props: &[LinkMass]) -> Vec<LinkBalance> {
    rule::link_balances(robot.motors(), props, robot.tolerance).collect()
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
