//! Run-time parameters of a parametric robot (`parametric: true` in its YAML): the mass
//! properties of a chain and the balance check, without `std`, so that a robot whose masses come
//! from identification can be built, and rejected, on a microcontroller.

use crate::{Link, PassiveJoint};
use core::fmt;

/// Per-link mass properties (physics.md, "Two numbers per link"); index 0 is link 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties<const N: usize> {
    /// `D_k`: mass beyond link k, kg.
    pub distal_mass: [f64; N],
    /// `S_k = m_k a_Gk - m_ck a_ck + D_k a_k`, kg m.
    pub static_moment: [f64; N],
    /// `J_k = I_Gk + m_k a_Gk^2 + m_ck a_ck^2 + D_k a_k^2`, kg m^2.
    pub inertia: [f64; N],
    /// Mass of links k..n with counterweights, kg.
    pub assembly_mass: [f64; N],
}

/// Why a set of parameters cannot make a flat robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError {
    /// A value is not finite or out of its physical range.
    Invalid {
        /// 0-based link (or passive-joint) index.
        index: usize,
        /// The field, e.g. `"mass"` or `"stiffness"`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What would be valid.
        valid: &'static str,
    },
    /// A link the flatness conditions require balanced is not.
    Unbalanced {
        /// 0-based link index.
        link: usize,
        /// Offset of the centre of mass of links `link..n` from its joint, m.
        offset: f64,
        /// The allowed offset, m.
        tolerance: f64,
        /// The counterweight mass (at the link's counterweight distance) that would balance it,
        /// kg; `None` when the link has no counterweight distance.
        counterweight: Option<f64>,
    },
    /// The last link has no rotational inertia about its joint.
    NoTailInertia,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Invalid {
                index,
                field,
                value,
                valid,
            } => {
                write!(
                    f,
                    "link/joint {}: {field} must be {valid} (got {value})",
                    index + 1
                )
            }
            ParamError::Unbalanced {
                link,
                offset,
                tolerance,
                counterweight,
            } => {
                write!(
                    f,
                    "link {}: the centre of mass of links {}.. is {:.4} mm off joint {} (tolerance {:.4} mm)",
                    link + 1,
                    link + 1,
                    offset * 1e3,
                    link + 1,
                    tolerance * 1e3
                )?;
                if let Some(m) = counterweight {
                    write!(
                        f,
                        "; a counterweight of {m:.6} kg at its distance would balance it"
                    )?;
                }
                Ok(())
            }
            ParamError::NoTailInertia => {
                write!(f, "the last link has no rotational inertia about its joint")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ParamError {}

fn require(
    ok: bool,
    index: usize,
    field: &'static str,
    value: f64,
    valid: &'static str,
) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            index,
            field,
            value,
            valid,
        })
    }
}

/// The mass properties of a chain.
pub fn mass_properties<const N: usize>(links: &[Link; N]) -> MassProperties<N> {
    let mut p = MassProperties {
        distal_mass: [0.0; N],
        static_moment: [0.0; N],
        inertia: [0.0; N],
        assembly_mass: [0.0; N],
    };
    for k in (0..N.saturating_sub(1)).rev() {
        p.distal_mass[k] =
            p.distal_mass[k + 1] + links[k + 1].mass + links[k + 1].counterweight_mass;
    }
    for (k, l) in links.iter().enumerate() {
        let d = p.distal_mass[k];
        p.static_moment[k] =
            l.mass * l.com - l.counterweight_mass * l.counterweight_distance + d * l.length;
        p.inertia[k] = l.inertia
            + l.mass * l.com * l.com
            + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance
            + d * l.length * l.length;
        p.assembly_mass[k] = l.mass + l.counterweight_mass + d;
    }
    p
}

/// Validates parameters and checks the flatness conditions for `motors` motors: links
/// `motors-1 ..` (0-based), except link 0, must have their assemblies' centres of mass within
/// `tolerance` (m) of their joints.
pub fn check<const N: usize, const P: usize>(
    links: &[Link; N],
    passive: &[PassiveJoint; P],
    gravity: f64,
    tolerance: f64,
) -> Result<MassProperties<N>, ParamError> {
    for (i, l) in links.iter().enumerate() {
        require(l.mass > 0.0, i, "mass", l.mass, "> 0 kg")?;
        require(l.inertia >= 0.0, i, "inertia", l.inertia, ">= 0 kg m^2")?;
        require(l.length > 0.0, i, "length", l.length, "> 0 m")?;
        require(l.com >= 0.0, i, "com", l.com, ">= 0 m")?;
        require(
            l.counterweight_mass >= 0.0,
            i,
            "counterweight_mass",
            l.counterweight_mass,
            ">= 0 kg",
        )?;
        require(
            l.counterweight_distance >= 0.0,
            i,
            "counterweight_distance",
            l.counterweight_distance,
            ">= 0 m",
        )?;
    }
    for (i, pj) in passive.iter().enumerate() {
        require(
            pj.stiffness > 0.0,
            i,
            "stiffness",
            pj.stiffness,
            "> 0 N m/rad",
        )?;
        require(
            pj.damping >= 0.0,
            i,
            "damping",
            pj.damping,
            ">= 0 N m s/rad",
        )?;
    }
    require(gravity >= 0.0, 0, "gravity", gravity, ">= 0 m/s^2")?;
    let props = mass_properties(links);
    let motors = N.saturating_sub(P);
    let first = motors.saturating_sub(1).max(1);
    for (k, l) in links.iter().enumerate().skip(first) {
        let offset = props.static_moment[k] / props.assembly_mass[k];
        if offset.abs() > tolerance || !offset.is_finite() {
            let counterweight = (l.counterweight_distance > 0.0).then(|| {
                (l.mass * l.com + props.distal_mass[k] * l.length) / l.counterweight_distance
            });
            return Err(ParamError::Unbalanced {
                link: k,
                offset,
                tolerance,
                counterweight,
            });
        }
    }
    if props.inertia[N - 1] <= 0.0 {
        return Err(ParamError::NoTailInertia);
    }
    Ok(props)
}
