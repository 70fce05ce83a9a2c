//! The one set of parameter rules: what values a physical arm can have, and the error that says
//! which value breaks which rule. The generator (for YAML fields), the parametric robots'
//! `new()`, the runtime's laws and the command line all check through here.

use core::fmt;

use crate::balance::Unbalanced;
use crate::fmt::Sig;
use crate::spec::{Link, MAX_LINKS, MotorLimit, PassiveJoint, Settle, Spec, Uncertainty};

/// What a parameter belongs to (1-based numbers, as a user counts links and joints).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    /// Link `k`.
    Link(usize),
    /// Joint `j` (a passive joint's spring and damper, or a motor's limits).
    Joint(usize),
    /// The arm as a whole (gravity, balance tolerance).
    Arm,
}

impl fmt::Display for Item {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Item::Link(k) => write!(f, "link {k}"),
            Item::Joint(j) => write!(f, "joint {j}"),
            Item::Arm => f.write_str("the arm's"),
        }
    }
}

/// A parameter with a physical range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Link mass without counterweight, kg: `> 0`.
    Mass,
    /// Barycentric inertia, kg m^2: `>= 0`.
    Inertia,
    /// Joint-to-joint length, m: `> 0`.
    Length,
    /// Centre-of-mass distance from the link's joint along the link, m: `>= 0`.
    Com,
    /// Counterweight mass, kg: `>= 0`.
    CounterweightMass,
    /// Counterweight distance behind the joint, m: `>= 0`.
    CounterweightDistance,
    /// Passive-joint stiffness, N m/rad: `> 0` (a passive joint without a spring has no rest).
    Stiffness,
    /// Passive-joint viscous damping, N m s/rad: `>= 0`.
    Damping,
    /// Passive-joint kinetic Coulomb friction `F`, N m: `>= 0`.
    Coulomb,
    /// Passive-joint static friction `F_s`, N m: `>= 0` and `>= F` (checked with the joint,
    /// [`ParamError::StictionBelowCoulomb`]).
    Stiction,
    /// Gravitational acceleration along -y, m/s^2: `>= 0`.
    Gravity,
    /// Balance tolerance, m: `> 0`.
    BalanceTolerance,
    /// A motor's torque limit, N m: `> 0`.
    MaxTorque,
    /// A motor's speed limit, rad/s: `> 0`.
    MaxSpeed,
    /// A passive joint's range, the largest `|q_j|` its spring allows, rad (deg in a YAML
    /// file): `> 0`.
    MaxDeflection,
    /// Relative half-width of a stiffness band: `0 <= . < 1`.
    StiffnessUncertainty,
    /// Relative half-width of a damping band: `0 <= . <= 1`.
    DampingUncertainty,
    /// The largest residual `|q_j|` of a settled passive joint, rad (deg in a YAML file): `> 0`.
    SettleResidual,
    /// The largest residual distance of a settled end effector, m (mm in a YAML file): `> 0`.
    SettleTip,
}

impl Field {
    /// The field as messages name it: `mass`, `counterweight mass`, ...
    pub fn name(self) -> &'static str {
        match self {
            Field::Mass => "mass",
            Field::Inertia => "inertia",
            Field::Length => "length",
            Field::Com => "com",
            Field::CounterweightMass => "counterweight mass",
            Field::CounterweightDistance => "counterweight distance",
            Field::Stiffness => "stiffness",
            Field::Damping => "damping",
            Field::Coulomb => "coulomb",
            Field::Stiction => "stiction",
            Field::Gravity => "gravity",
            Field::BalanceTolerance => "balance tolerance",
            Field::MaxTorque => "max_torque",
            Field::MaxSpeed => "max_speed",
            Field::MaxDeflection => "max_deflection",
            Field::StiffnessUncertainty => "stiffness uncertainty",
            Field::DampingUncertainty => "damping uncertainty",
            Field::SettleResidual => "settle residual",
            Field::SettleTip => "settle tip",
        }
    }

    /// The field's key in a robot YAML file, below its item: `mass`, `counterweight.mass`, ...
    pub fn key(self) -> &'static str {
        match self {
            Field::CounterweightMass => "counterweight.mass",
            Field::CounterweightDistance => "counterweight.distance",
            Field::BalanceTolerance => "balance_tolerance",
            Field::StiffnessUncertainty => "uncertainty.stiffness",
            Field::DampingUncertainty => "uncertainty.damping",
            Field::SettleResidual => "settle.residual",
            Field::SettleTip => "settle.tip",
            other => other.name(),
        }
    }

    /// What a valid value is, with its unit.
    pub fn requirement(self) -> &'static str {
        match self {
            Field::Mass => "> 0 kg",
            Field::Inertia => ">= 0 kg m^2",
            Field::Length => "> 0 m",
            Field::Com => ">= 0 m (distance from the link's joint)",
            Field::CounterweightMass => ">= 0 kg",
            Field::CounterweightDistance => ">= 0 m (behind the joint)",
            Field::Stiffness => "> 0 N m/rad",
            Field::Damping => ">= 0 N m s/rad",
            Field::Coulomb => ">= 0 N m (the kinetic friction torque; 0 for none)",
            Field::Stiction => ">= 0 N m (the static friction torque, at least `coulomb`)",
            Field::Gravity => ">= 0 m/s^2",
            Field::BalanceTolerance => "> 0 m (a centre-of-mass offset)",
            Field::MaxTorque => "> 0 N m",
            Field::MaxSpeed => "> 0 rad/s",
            Field::MaxDeflection => "> 0 (the spring's range, deg in a robot file)",
            Field::StiffnessUncertainty => {
                "a fraction >= 0 and < 1 (0.1 for +-10 %; at 1 the true stiffness could be 0)"
            }
            Field::DampingUncertainty => "a fraction from 0 to 1 (0.3 for +-30 %)",
            Field::SettleResidual => "> 0 (deg in a robot file): a residual of 0 takes forever",
            Field::SettleTip => "> 0 (mm in a robot file): a residual of 0 takes forever",
        }
    }

    /// The largest value a description may hold, in SI units, for the fields where a larger one
    /// can only be a typing error (`stiffness: 1e308` passes every sign rule, and then the
    /// tail's modes come out as nonsense). Far above what the generator warns about as a likely
    /// unit slip (a length over 10 m, a frequency over 1 kHz: values in mm or N mm still build,
    /// with a warning): a 1000 t link 10 km long, a spring of 1e12 N m/rad. The motor limits
    /// have none: a huge limit means none.
    pub fn ceiling(self) -> Option<f64> {
        match self {
            Field::Mass | Field::CounterweightMass => Some(1e6),
            Field::Inertia => Some(1e9),
            Field::Length | Field::Com | Field::CounterweightDistance => Some(1e4),
            Field::Stiffness | Field::Damping => Some(1e12),
            Field::Gravity => Some(1e3),
            Field::BalanceTolerance => Some(1.0),
            _ => None,
        }
    }

    /// Whether `value` is valid: finite and in the field's range.
    pub fn accepts(self, value: f64) -> bool {
        let strictly_positive = matches!(
            self,
            Field::Mass
                | Field::Length
                | Field::Stiffness
                | Field::BalanceTolerance
                | Field::MaxTorque
                | Field::MaxSpeed
                | Field::MaxDeflection
                | Field::SettleResidual
                | Field::SettleTip
        );
        let below = match self {
            Field::StiffnessUncertainty => value < 1.0,
            Field::DampingUncertainty => value <= 1.0,
            _ => true,
        };
        value.is_finite()
            && below
            && self.ceiling().is_none_or(|c| value <= c)
            && if strictly_positive {
                value > 0.0
            } else {
                value >= 0.0
            }
    }

    /// `Ok` if `value` is valid, else the error for `item`.
    pub fn check(self, item: Item, value: f64) -> Result<(), ParamError> {
        if self.accepts(value) {
            Ok(())
        } else {
            Err(ParamError::Invalid {
                item,
                field: self,
                value,
            })
        }
    }
}

/// `must be > 0 kg (got -1)`: what a field's rule asks of a value, as every message says it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Requirement {
    /// The field.
    pub field: Field,
    /// The value given.
    pub value: f64,
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let finite = if self.value.is_finite() {
            ""
        } else {
            "a finite number "
        };
        let ceiling = match self.field.ceiling() {
            Some(c) if self.value.is_finite() && self.value > c => {
                return write!(
                    f,
                    "must be {} and at most {c:e} (got {:e}): flatarm expects SI units of a \
                     physical arm, and more is a unit or typing error",
                    self.field.requirement(),
                    self.value
                );
            }
            _ => "",
        };
        write!(
            f,
            "must be {finite}{}{ceiling} (got {})",
            self.field.requirement(),
            self.value
        )
    }
}

/// A derived quantity that must stay finite (and, for the last link's inertia, positive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derived {
    /// `D_k`, kg.
    DistalMass,
    /// `S_k`, kg m.
    StaticMoment,
    /// `J_k`, kg m^2.
    Inertia,
}

impl fmt::Display for Derived {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Derived::DistalMass => "D",
            Derived::StaticMoment => "S",
            Derived::Inertia => "J",
        })
    }
}

/// Why a set of parameters cannot make a flat arm. One type for every check of flatarm.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A value is not finite or outside its physical range.
    #[error("{item} {}: {}", field.name(), Requirement { field: *field, value: *value })]
    Invalid {
        /// Where the value is.
        item: Item,
        /// Which value.
        field: Field,
        /// The value given.
        value: f64,
    },
    /// Fewer than two links.
    #[error("an under-actuated arm needs at least 2 links (got {links})")]
    TooFewLinks {
        /// Links given.
        links: usize,
    },
    /// More than [`MAX_LINKS`] links.
    #[error("at most {MAX_LINKS} links are supported (got {links})")]
    TooManyLinks {
        /// Links given.
        links: usize,
    },
    /// No passive joint: nothing to compensate.
    #[error(
        "at least one passive joint is needed (an arm with a motor on every joint is fully actuated)"
    )]
    NoPassiveJoint,
    /// As many passive joints as links: no motor.
    #[error("{passive} passive joints leave no motor for {links} links; joint 1 must have a motor")]
    NoMotor {
        /// Links.
        links: usize,
        /// Passive joints.
        passive: usize,
    },
    /// A slice's length does not fit the arm (a parametric robot's or the runtime's input).
    #[error(transparent)]
    WrongLength(#[from] WrongLength),
    /// The last link has no rotational inertia about its joint.
    #[error(
        "the last link has no rotational inertia about its joint (J_{link} = 0: inertia, com and \
         counterweight are all zero), so its passive joint has no dynamics; give it inertia > 0"
    )]
    NoTailInertia {
        /// The last link, 1-based.
        link: usize,
    },
    /// A link's centre of mass beyond its length.
    #[error(
        "link {link}: com {com} m is beyond the link's length {length} m; com is measured from \
         the link's own joint, and a link's centre of mass lies on it (a mass beyond the next \
         joint belongs to the next link)"
    )]
    ComBeyondLength {
        /// The link, 1-based.
        link: usize,
        /// Its `com`, m.
        com: f64,
        /// Its length, m.
        length: f64,
    },
    /// Values that pass one by one overflow or underflow double precision when combined.
    #[error(
        "{quantity}_{link} = {value}: the description's numbers overflow or underflow double \
         precision when combined; flatarm expects SI units (kg, m, kg m^2, N m/rad, N m s/rad) of \
         a physical arm"
    )]
    NotFinite {
        /// Which derived quantity.
        quantity: Derived,
        /// Its link, 1-based.
        link: usize,
        /// Its value.
        value: f64,
    },
    /// A link that flatness needs balanced is not.
    #[error("link {link}: {0}", link = .0.link)]
    Unbalanced(Unbalanced),
    /// A passive joint's static friction is below its kinetic friction.
    #[error(
        "joint {joint} stiction: must be >= its coulomb friction {} N m (static friction is \
         at least the kinetic level; leave `stiction` out for F_s = F; got {stiction})",
        Sig(*coulomb)
    )]
    StictionBelowCoulomb {
        /// The joint, 1-based.
        joint: usize,
        /// Its kinetic friction `F`, N m.
        coulomb: f64,
        /// Its static friction `F_s`, N m.
        stiction: f64,
    },
}

impl ParamError {
    /// What the rule asks, for an [`ParamError::Invalid`] value (`must be > 0 kg (got 0)`); the
    /// generator puts it behind the YAML field's path.
    pub fn requirement(&self) -> Option<Requirement> {
        match *self {
            ParamError::Invalid { field, value, .. } => Some(Requirement { field, value }),
            _ => None,
        }
    }
}

/// A slice whose length does not fit the robot it is given to: the one error for every such
/// check of flatarm (the runtime's errors wrap it, [`ParamError::WrongLength`] is it as a
/// parameter error). Displays as `q: expected 4 values, got 3`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what}: expected {expected} values, got {found}")]
pub struct WrongLength {
    /// What the slice holds, as the caller names it (`"q"`, `"passive joints"`).
    pub what: &'static str,
    /// The length the robot needs.
    pub expected: usize,
    /// The length given.
    pub found: usize,
}

/// `Ok` when `found == expected`, else [`WrongLength`] naming `what` the slice holds:
/// `check_len("q", robot.dof(), q.len())?`.
pub fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), WrongLength> {
    if found == expected {
        Ok(())
    } else {
        Err(WrongLength {
            what,
            expected,
            found,
        })
    }
}

/// The structural rules: 2 to [`MAX_LINKS`] links, at least one passive joint and at least one
/// motor.
pub fn check_structure(links: usize, passive: usize) -> Result<(), ParamError> {
    if links < 2 {
        return Err(ParamError::TooFewLinks { links });
    }
    if links > MAX_LINKS {
        return Err(ParamError::TooManyLinks { links });
    }
    if passive == 0 {
        return Err(ParamError::NoPassiveJoint);
    }
    if passive >= links {
        return Err(ParamError::NoMotor { links, passive });
    }
    Ok(())
}

/// Every value rule broken by link `k` (1-based), in field order.
pub fn link_violations(k: usize, l: &Link) -> impl Iterator<Item = ParamError> + '_ {
    [
        (Field::Mass, l.mass),
        (Field::Inertia, l.inertia),
        (Field::Length, l.length),
        (Field::Com, l.com),
        (Field::CounterweightMass, l.counterweight_mass),
        (Field::CounterweightDistance, l.counterweight_distance),
    ]
    .into_iter()
    .filter_map(move |(field, value)| field.check(Item::Link(k), value).err())
    .chain(
        (l.com > l.length && l.length > 0.0).then_some(ParamError::ComBeyondLength {
            link: k,
            com: l.com,
            length: l.length,
        }),
    )
}

/// Every value rule broken by passive joint `j` (1-based joint number).
pub fn passive_violations(j: usize, pj: &PassiveJoint) -> impl Iterator<Item = ParamError> + '_ {
    let below = (Field::Coulomb.accepts(pj.coulomb)
        && Field::Stiction.accepts(pj.stiction)
        && pj.stiction < pj.coulomb)
        .then_some(ParamError::StictionBelowCoulomb {
            joint: j,
            coulomb: pj.coulomb,
            stiction: pj.stiction,
        });
    [
        (Field::Stiffness, pj.stiffness),
        (Field::Damping, pj.damping),
        (Field::Coulomb, pj.coulomb),
        (Field::Stiction, pj.stiction),
    ]
    .into_iter()
    .filter_map(move |(field, value)| field.check(Item::Joint(j), value).err())
    .chain(below)
}

/// Every value rule broken by the limits of the motor of joint `j` (1-based): each limit given
/// must be `> 0` (a limit of 0 would forbid any motion).
pub fn motor_violations(j: usize, limit: &MotorLimit) -> impl Iterator<Item = ParamError> + '_ {
    [
        (Field::MaxTorque, limit.max_torque),
        (Field::MaxSpeed, limit.max_speed),
    ]
    .into_iter()
    .filter_map(move |(field, value)| field.check(Item::Joint(j), value?).err())
}

/// Every value rule broken by the uncertainty of passive joint `j` (1-based joint number).
pub fn uncertainty_violations(j: usize, u: &Uncertainty) -> impl Iterator<Item = ParamError> + '_ {
    [
        (Field::StiffnessUncertainty, u.stiffness),
        (Field::DampingUncertainty, u.damping),
    ]
    .into_iter()
    .filter_map(move |(field, value)| field.check(Item::Joint(j), value).err())
}

/// The rule broken by a settling requirement, if any (in the units of [`Settle`]).
pub fn settle_violation(settle: &Settle) -> Option<ParamError> {
    let (field, value) = match *settle {
        Settle::Passive(v) => (Field::SettleResidual, v),
        Settle::Tip(v) => (Field::SettleTip, v),
    };
    field.check(Item::Arm, value).err()
}

/// Every value rule broken by `spec`: its links, its passive joints, gravity and the balance
/// tolerance (at most [`MAX_LINKS`] links are looked at).
pub fn violations<'a>(spec: &'a Spec<'a>) -> impl Iterator<Item = ParamError> + 'a {
    let motors = spec.motors();
    let links = spec
        .links
        .iter()
        .take(MAX_LINKS)
        .enumerate()
        .flat_map(|(i, l)| link_violations(i + 1, l));
    let passive = spec
        .passive
        .iter()
        .take(MAX_LINKS)
        .enumerate()
        .flat_map(move |(i, pj)| passive_violations(motors + i + 1, pj));
    let arm = [
        (Field::Gravity, spec.gravity),
        (Field::BalanceTolerance, spec.balance_tolerance),
    ]
    .into_iter()
    .filter_map(|(field, value)| field.check(Item::Arm, value).err());
    links.chain(passive).chain(arm)
}

/// Checks everything flatarm asks of an arm, and stops at the first problem: the structure, every
/// value, the derived mass properties (finite; the last link's inertia about its joint `> 0`) and
/// the balance of the tail ([`crate::balance::imbalances`]; the tip-most unbalanced link is
/// reported, with the counterweight that balances it).
pub fn check(spec: &Spec) -> Result<(), ParamError> {
    check_structure(spec.dof(), spec.passive_count())?;
    if let Some(e) = violations(spec).next() {
        return Err(e);
    }
    crate::mass::check_derived(spec.links)?;
    match crate::balance::imbalances(spec).next() {
        Some(u) => Err(ParamError::Unbalanced(u)),
        None => Ok(()),
    }
}

/// `4` significant digits of a design value, as messages print them (re-exported for callers
/// that format their own messages in the same style).
pub fn sig(x: f64) -> Sig {
    Sig(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_length_names_the_slice_and_both_lengths() {
        extern crate std;
        use std::string::ToString;
        assert_eq!(check_len("q", 4, 4), Ok(()));
        let e = check_len("q", 4, 3).unwrap_err();
        assert_eq!(
            e,
            WrongLength {
                what: "q",
                expected: 4,
                found: 3
            }
        );
        assert_eq!(e.to_string(), "q: expected 4 values, got 3");
        assert_eq!(
            ParamError::from(e).to_string(),
            "q: expected 4 values, got 3"
        );
    }

    #[test]
    fn absurd_values_and_a_com_off_the_link_are_refused() {
        let link = |com: f64| Link {
            mass: 0.028,
            inertia: 3.9e-5,
            length: 0.13,
            com,
            counterweight_mass: 0.0,
            counterweight_distance: 0.0,
        };
        assert_eq!(link_violations(1, &link(0.071)).count(), 0);
        let far = link_violations(1, &link(0.5)).next();
        assert!(
            matches!(far, Some(ParamError::ComBeyondLength { link: 1, .. })),
            "{far:?}"
        );
        // Sign rules pass 1e308; the ceiling does not.
        assert!(Field::Stiffness.accepts(1e12) && !Field::Stiffness.accepts(1e308));
        assert!(!Field::BalanceTolerance.accepts(1e308));
        // Far above the generator's unit warnings: lengths in mm still build.
        assert!(Field::Length.accepts(130.0));
        // The motor limits have no ceiling: a huge limit means none.
        assert!(Field::MaxTorque.accepts(1e300));
    }
}
