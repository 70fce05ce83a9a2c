//! The tail of a [`Spec`] on numbers: its parameters after flatarm's checks, any law's
//! polynomials, and the tail's state at an instant.

use flatarm_core::algebra::Numeric;
use flatarm_core::law::{MAX_ROBUSTNESS, MAX_TRUNCATION};
use flatarm_core::mass::{LinkMass, mass_properties};
use flatarm_core::poly::apply;
use flatarm_core::tail::{TailLaw, TailSymbols};
use flatarm_core::{Law, LawChoiceError};

use super::LawError;
use crate::Spec;

/// The tail's parameters `J_m0 ..= J_n`, `k`, `c` of `spec`, after [`flatarm_core::check`]
/// (structure, values, derived values and the balance within the spec's tolerance).
///
/// # Errors
/// [`LawError::Param`] for anything the rules reject.
pub fn tail_symbols(spec: &Spec) -> Result<TailSymbols<f64>, LawError> {
    flatarm_core::check(spec)?;
    let mut props = vec![LinkMass::default(); spec.dof()];
    mass_properties(spec.links, &mut props);
    let m0 = spec.motors() - 1;
    Ok(TailSymbols {
        j: props[m0..].iter().map(|p| p.inertia).collect(),
        k: spec.passive.iter().map(|pj| pj.stiffness).collect(),
        c: spec.passive.iter().map(|pj| Some(pj.damping)).collect(),
    })
}

/// The inertias `J_m0 ..= J_n` of the tail links, each about its own joint (with the distal mass
/// lumped at the next joint), kg m^2: not the paper's tail inertias `I*_k = J_k + ... + J_n`
/// (the generated `TAIL_INERTIAS`), though for `p = 1` `I*_n = J_n`.
///
/// # Errors
/// As [`tail_symbols`].
pub fn tail_link_inertias(spec: &Spec) -> Result<Vec<f64>, LawError> {
    Ok(tail_symbols(spec)?.j)
}

/// `law`'s tail for `spec`, on numbers: the same derivation the generator emits.
///
/// # Errors
/// As [`tail_symbols`], and [`LawError::Choice`] for a robustness or truncation order out of
/// range.
pub fn tail_law(spec: &Spec, law: Law) -> Result<TailLaw<f64>, LawError> {
    let law = law.normalized();
    match law {
        Law::Robust { order, .. } if order > MAX_ROBUSTNESS => {
            return Err(LawChoiceError::RobustnessTooHigh { order }.into());
        }
        Law::Order(m) if m > MAX_TRUNCATION => {
            return Err(LawChoiceError::TruncationTooHigh { order: m }.into());
        }
        _ => {}
    }
    let sym = tail_symbols(spec)?;
    Ok(flatarm_core::tail::tail_law(&mut Numeric, &sym, law))
}

/// The tail at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct TailState {
    /// The torque `T_m0` the last motor passes to the tail (without gravity), N m.
    pub torque: f64,
    /// `[th, thd, thdd]` of the absolute angles `th_m0 ..= th_n`.
    pub theta: Vec<[f64; 3]>,
    /// `[q, qd, qdd]` of the passive joints `m0+1 ..= n`.
    pub passive: Vec<[f64; 3]>,
}

impl TailState {
    /// The state of `tail` for `z[d]` the `d`-th derivative of its planned flat output.
    pub fn of(tail: &TailLaw<f64>, z: &[f64]) -> Self {
        let theta: Vec<[f64; 3]> = tail
            .angles
            .iter()
            .map(|a| [apply(a, z, 0), apply(a, z, 1), apply(a, z, 2)])
            .collect();
        let passive = theta
            .windows(2)
            .map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]])
            .collect();
        TailState {
            torque: apply(&tail.torque, z, 0),
            theta,
            passive,
        }
    }
}
