//! The torque laws for the balanced tail, by name: which flat output each one plans, how many
//! of its derivatives it needs, and the least polynomial degree that brings the arm to rest.
//! Their derivation is [`crate::tail`].

use core::fmt;

/// How the motors are driven, which sets the modes a robust law protects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Mode {
    /// The motors apply the planned torques: the tail's free modes are the roots of
    /// `D_T(s) = T_m0 / (s^2 W)` (for `p = 1` the paper's eq. 19).
    #[default]
    Torque,
    /// Each motor is servoed to its planned angle: the modes are the roots of
    /// `D_P(s) = TH_m0 / W`, the passive links with link `m0` clamped.
    Position,
}

impl Mode {
    /// `torque` or `position`, as function names and the command line spell it.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Torque => "torque",
            Mode::Position => "position",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Most robustness order a law may have: beyond it the rest-to-rest polynomial needs a degree
/// over the planner's 25 for one passive joint, and the peak torque grows out of reach.
pub const MAX_ROBUSTNESS: usize = 5;

/// Most truncation order of [`Law::Order`].
pub const MAX_TRUNCATION: usize = 8;

/// Highest degree of a planned polynomial. The condition number of the rest-to-rest
/// boundary-condition system grows about a thousandfold every 4 degrees (1.6e14 at degree 21,
/// 1.3e17 at degree 25); with compensated iterative refinement the coefficients are still
/// correctly rounded at 25, beyond that `f64` cannot resolve the system. With the law's least
/// degree `2 d + 1` ([`Law::min_degree`]) this bounds what can be planned: for the exact law
/// `4p + 5 <= 25`, so at most 5 passive joints; for a robust law `4pR + 5 <= 25`.
pub const MAX_DEGREE: usize = 25;

/// A torque law for the passive tail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Law {
    /// The paper's law without friction (eqs. 4-6): `Order(0)`.
    Frictionless,
    /// The paper's first-order friction compensation (eqs. 14-15): `Order(1)`.
    FirstOrder,
    /// The paper's series in the damping, kept to total order `M` in the `c_j`, on `y1 = th_n`.
    Order(usize),
    /// Exact for any damping: the damped flat output `W`, `TH_n = prod_j (k_j + c_j s) W`
    /// (docs/physics.md, "The damped flat output"); every torque and angle is a polynomial in `W`'s
    /// derivatives.
    Exact,
    /// Robust of order `R >= 2` to errors in the tail's parameters: `W = (D(s)/D(0))^(R-1) V`,
    /// with `D` the mode polynomial of `mode` (docs/physics.md, "Robustness orders"), so the
    /// residual after a relative error `d` in a stiffness is of order `d^R`.
    Robust {
        /// `R`.
        order: usize,
        /// The actuation mode whose modes get the zeros.
        mode: Mode,
    },
    /// Exact compensation of Coulomb friction at the one passive joint (docs/physics.md,
    /// "Coulomb friction at the passive joint"): the deflection `q_n` is planned as a polynomial
    /// of degree `2m + 1 >= 7`, the rest-to-rest conditions solved by Newton's method on its free
    /// coefficients; the torque steps where `q_n'` reverses.
    Coulomb,
    /// The paper's equivalent viscous damper: the exact law with `c_eq = c + 4 F / (pi w A)`, `w`
    /// the tail's natural frequency (torque mode) and `A` the exact law's planned peak deflection.
    EquivalentViscous,
}

/// A law that cannot be planned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LawChoiceError {
    /// `R = 0`.
    #[error("the robustness order R must be at least 1 (R = 1 is the exact law; got 0)")]
    ZeroRobustness,
    /// `R` beyond [`MAX_ROBUSTNESS`].
    #[error(
        "robustness order {order} is too high: at most {MAX_ROBUSTNESS} (the polynomial's degree \
         grows as 4pR + 5 and the peak torque steeply with R)"
    )]
    RobustnessTooHigh {
        /// The order asked for.
        order: usize,
    },
    /// The law's least degree with this many passive joints is beyond [`MAX_DEGREE`].
    #[error(
        "the {law} law with {passive} passive joint(s) needs a polynomial of degree at least \
         {degree}, and the planner goes to {MAX_DEGREE} (its boundary conditions cannot be \
         resolved in f64 beyond){hint}",
        hint = if law.robustness().is_some_and(|r| r > 1) {
            "; use a lower robustness order or the exact law"
        } else if law.robustness().is_none() {
            "; use a lower truncation order or the exact law"
        } else {
            ": the exact law plans up to 5 passive joints"
        }
    )]
    DegreeTooHigh {
        /// The law.
        law: Law,
        /// Passive joints.
        passive: usize,
        /// Its least degree.
        degree: usize,
    },
    /// A truncation order beyond [`MAX_TRUNCATION`].
    #[error("truncation order {order} is too high: at most {MAX_TRUNCATION}; use the exact law")]
    TruncationTooHigh {
        /// The order asked for.
        order: usize,
    },
}

impl Law {
    /// The robust law of order `order` in `mode`: [`Law::Exact`] for `R = 1`.
    pub fn robust(order: usize, mode: Mode) -> Result<Law, LawChoiceError> {
        match order {
            0 => Err(LawChoiceError::ZeroRobustness),
            1 => Ok(Law::Exact),
            r if r > MAX_ROBUSTNESS => Err(LawChoiceError::RobustnessTooHigh { order: r }),
            r => Ok(Law::Robust { order: r, mode }),
        }
    }

    /// The truncated law of order `m`: [`Law::Frictionless`] for 0, [`Law::FirstOrder`] for 1.
    pub fn order(m: usize) -> Result<Law, LawChoiceError> {
        match m {
            0 => Ok(Law::Frictionless),
            1 => Ok(Law::FirstOrder),
            m if m > MAX_TRUNCATION => Err(LawChoiceError::TruncationTooHigh { order: m }),
            m => Ok(Law::Order(m)),
        }
    }

    /// One spelling per law: `Order(0)` is `Frictionless`, `Order(1)` `FirstOrder`, a robust
    /// law of order 1 `Exact` (the mode then does not matter).
    pub fn normalized(self) -> Law {
        match self {
            Law::Order(0) => Law::Frictionless,
            Law::Order(1) => Law::FirstOrder,
            Law::Robust { order: 0 | 1, .. } => Law::Exact,
            other => other,
        }
    }

    /// The truncation order `M` of the paper's laws; `None` for the laws on `W`.
    pub fn truncation_order(self) -> Option<usize> {
        match self.normalized() {
            Law::Frictionless => Some(0),
            Law::FirstOrder => Some(1),
            Law::Order(m) => Some(m),
            Law::Exact | Law::Robust { .. } | Law::Coulomb | Law::EquivalentViscous => None,
        }
    }

    /// Whether the law is for a passive joint with Coulomb friction ([`Law::Coulomb`],
    /// [`Law::EquivalentViscous`]): it reads the joint's `F` and plans differently.
    pub fn is_friction(self) -> bool {
        matches!(self, Law::Coulomb | Law::EquivalentViscous)
    }

    /// The robustness order `R` of the laws on `W` (1 for [`Law::Exact`]); `None` for the
    /// paper's laws.
    pub fn robustness(self) -> Option<usize> {
        match self.normalized() {
            Law::Exact | Law::EquivalentViscous => Some(1),
            Law::Robust { order, .. } => Some(order),
            _ => None,
        }
    }

    /// The mode a robust law protects (torque for the others).
    pub fn mode(self) -> Mode {
        match self.normalized() {
            Law::Robust { mode, .. } => mode,
            _ => Mode::Torque,
        }
    }

    /// The highest derivative of the planned flat output that the law's torque uses with `p`
    /// passive joints: `2p + 2 + M` for the paper's laws, `2pR + 2` on `W`.
    pub fn derivatives(self, p: usize) -> usize {
        if self == Law::Coulomb {
            // The deflection q_n, its velocity and its acceleration.
            return 2;
        }
        let base = p.saturating_mul(2).saturating_add(2);
        match (self.truncation_order(), self.robustness()) {
            (Some(m), _) => base.saturating_add(m),
            (None, r) => base.saturating_add(
                p.saturating_mul(2)
                    .saturating_mul(r.unwrap_or(1).saturating_sub(1)),
            ),
        }
    }

    /// The least degree of the rest-to-rest polynomial that the law accepts with `p` passive
    /// joints: `2d + 1` for `d` = [`Law::derivatives`], so that the torque is continuous and
    /// starts and ends at zero. `p = 1`: 9 (frictionless), 11 (first order), 9 (exact),
    /// 13 and 17 (R = 2, 3).
    pub fn min_degree(self, p: usize) -> usize {
        if self == Law::Coulomb {
            // q_n, q_n' and q_n'' zero at both ends, and two coefficients for rest-to-rest.
            return 7;
        }
        self.derivatives(p).saturating_mul(2).saturating_add(1)
    }

    /// Whether the law can be planned with `p` passive joints: its least degree within
    /// [`MAX_DEGREE`]. The one rule every entry point (the robot file's `robust_orders`, the
    /// command line, the planner, `compare`) applies.
    pub fn plannable(self, p: usize) -> Result<(), LawChoiceError> {
        let degree = self.min_degree(p);
        if degree > MAX_DEGREE {
            return Err(LawChoiceError::DegreeTooHigh {
                law: self.normalized(),
                passive: p,
                degree,
            });
        }
        Ok(())
    }

    /// The planned polynomial's degree when none is given: the least the law accepts for the
    /// paper's laws (the paper's own choices, 9 and 11), two more (up to [`MAX_DEGREE`]) for the
    /// laws on the damped flat output, so that the torque's first derivative also starts and ends
    /// at zero and a sampled profile replays without exciting the tail (docs/results.md, "The
    /// exact law as a motor drive replays it": 0.0017 deg at degree 9 against 3.5e-9 deg at 11 for a 2 kHz profile of
    /// the paper's 2-DOF).
    pub fn default_degree(self, p: usize) -> usize {
        let min = self.min_degree(p);
        // The coulomb law's deflection at its least degree, 7: its peak torque is then within the
        // exact law's plus the friction's share (at 9 it is not, at 0.6 s on the paper's 2-DOF);
        // a profile sampled for a drive is better at 9 (docs/friction.md).
        if self.plans_y1() || self == Law::Coulomb || min >= MAX_DEGREE {
            min
        } else {
            (min + 2).min(MAX_DEGREE)
        }
    }

    /// How many derivatives of the law's planned signal a state of the arm leaves free:
    /// `2p (R - 1)` for the robust laws (the pre-filter's own state), 0 for the exact law;
    /// `None` for the paper's truncated laws, whose relations between `y1` and the joints do not
    /// hold on the damped arm, so that a measured state has no exact preimage under them
    /// (docs/physics.md, "From a measured state to the flat outputs").
    pub fn free_derivatives(self, p: usize) -> Option<usize> {
        match self.normalized() {
            Law::Exact => Some(0),
            Law::Robust { order, .. } => Some(2 * p * (order - 1)),
            _ => None,
        }
    }

    /// Whether the planned flat output is the paper's `y1 = th_n` (the truncated laws) rather
    /// than the damped flat output `W`, scaled to `y1`'s rest values.
    pub fn plans_y1(self) -> bool {
        self.truncation_order().is_some()
    }

    /// The law's part of a generated function's name (`motor_torques_{suffix}`).
    pub fn suffix(self) -> Suffix {
        Suffix(self.normalized())
    }
}

/// The snake_case name of a law in generated function names: `frictionless`, `first_order`,
/// `order3`, `exact`, `robust2_torque`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Suffix(Law);

impl fmt::Display for Suffix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Law::Frictionless => f.write_str("frictionless"),
            Law::FirstOrder => f.write_str("first_order"),
            Law::Order(m) => write!(f, "order{m}"),
            Law::Exact => f.write_str("exact"),
            Law::Robust { order, mode } => write!(f, "robust{order}_{mode}"),
            Law::Coulomb => f.write_str("coulomb"),
            Law::EquivalentViscous => f.write_str("equivalent_viscous"),
        }
    }
}

/// A law name that [`Law`]'s `FromStr` refuses. The name itself is the caller's to show (the
/// command line prints it beside the message), which keeps this `no_std` without an allocator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LawNameError {
    /// Not one of the names.
    #[error(
        "unknown law; valid: exact, frictionless, first-order, order:M (M = 0..={MAX_TRUNCATION}), \
         robust:R (R = 1..={MAX_ROBUSTNESS}, torque mode), robust:R:position, and for a passive \
         joint with Coulomb friction coulomb or equivalent-viscous"
    )]
    Unknown,
    /// A known form whose number is not a whole number.
    #[error("{form} takes a whole number, e.g. `{example}`")]
    NotANumber {
        /// The form, `order:M` or `robust:R`.
        form: &'static str,
        /// A valid name of that form.
        example: &'static str,
    },
    /// A known form whose number is out of range.
    #[error(transparent)]
    Choice(#[from] LawChoiceError),
}

/// Parses the names the command line uses: `exact`, `frictionless`, `first-order`, `order:M`,
/// `robust:R` and `robust:R:position` (or `:torque`), `coulomb` and `equivalent-viscous`, through [`Law::order`] and
/// [`Law::robust`], so that the ranges are theirs.
impl core::str::FromStr for Law {
    type Err = LawNameError;

    fn from_str(s: &str) -> Result<Law, LawNameError> {
        let number = |t: &str, form: &'static str, example: &'static str| {
            t.parse::<usize>()
                .map_err(|_| LawNameError::NotANumber { form, example })
        };
        match s {
            "frictionless" => Ok(Law::Frictionless),
            "first-order" => Ok(Law::FirstOrder),
            "exact" => Ok(Law::Exact),
            "coulomb" => Ok(Law::Coulomb),
            "equivalent-viscous" => Ok(Law::EquivalentViscous),
            _ => {
                if let Some(m) = s.strip_prefix("order:") {
                    return Ok(Law::order(number(m, "order:M", "order:3")?)?);
                }
                let rest = s.strip_prefix("robust:").ok_or(LawNameError::Unknown)?;
                let (r, mode) = match rest.split_once(':') {
                    None => (rest, Mode::Torque),
                    Some((r, "torque")) => (r, Mode::Torque),
                    Some((r, "position")) => (r, Mode::Position),
                    Some(_) => return Err(LawNameError::Unknown),
                };
                Ok(Law::robust(number(r, "robust:R", "robust:2")?, mode)?)
            }
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.normalized() {
            Law::Frictionless => f.write_str("frictionless"),
            Law::FirstOrder => f.write_str("first-order friction compensation"),
            Law::Order(m) => write!(f, "order-{m} friction compensation"),
            Law::Exact => f.write_str("exact (damped flat output)"),
            Law::Robust { order, mode } => write!(f, "robust R = {order} ({mode} mode)"),
            Law::Coulomb => f.write_str("coulomb (exact Coulomb compensation)"),
            Law::EquivalentViscous => f.write_str("equivalent viscous damper"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_follow_the_derivative_counts() {
        // docs/physics.md, "The damped flat output" and "Robustness orders": exact 4p + 5; robust
        // 4pR + 5; the paper: 9 and 11 for p = 1.
        assert_eq!(Law::Frictionless.min_degree(1), 9);
        assert_eq!(Law::FirstOrder.min_degree(1), 11);
        assert_eq!(Law::Order(3).min_degree(1), 15);
        for p in 1..4 {
            assert_eq!(Law::Exact.min_degree(p), 4 * p + 5);
            for r in 2..=3 {
                let law = Law::robust(r, Mode::Torque).unwrap();
                assert_eq!(law.min_degree(p), 4 * p * r + 5);
            }
        }
    }

    #[test]
    fn one_spelling_per_law() {
        assert_eq!(Law::order(0), Ok(Law::Frictionless));
        assert_eq!(Law::Order(1).normalized(), Law::FirstOrder);
        assert_eq!(Law::robust(1, Mode::Position), Ok(Law::Exact));
        assert_eq!(
            Law::robust(0, Mode::Torque),
            Err(LawChoiceError::ZeroRobustness)
        );
        assert!(Law::robust(6, Mode::Torque).is_err());
    }

    #[test]
    fn what_can_be_planned_is_the_least_degree_within_the_cap() {
        // Exact: 4p + 5 <= 25 up to p = 5; R = 5 on one joint is 25 exactly, R = 3 on two 29.
        assert!(Law::Exact.plannable(5).is_ok());
        assert_eq!(
            Law::Exact.plannable(6),
            Err(LawChoiceError::DegreeTooHigh {
                law: Law::Exact,
                passive: 6,
                degree: 29
            })
        );
        let r = |order| Law::robust(order, Mode::Torque).unwrap();
        assert!(r(5).plannable(1).is_ok());
        assert!(r(2).plannable(2).is_ok());
        assert!(r(3).plannable(2).is_err());
        // Order 8 of the paper's series on one joint: 2 (4 + 8) + 1 = 25.
        assert!(Law::Order(8).plannable(1).is_ok());
        // The default degree stays within the cap: R = 5 on one joint plans at 25, not 27.
        assert_eq!(r(5).default_degree(1), 25);
        assert_eq!(Law::Exact.default_degree(1), 11);
        assert_eq!(Law::Exact.default_degree(5), 25);
    }

    #[test]
    fn names_parse_through_the_same_ranges() {
        let parse = |s: &str| s.parse::<Law>();
        assert_eq!(parse("exact"), Ok(Law::Exact));
        assert_eq!(parse("order:0"), Ok(Law::Frictionless));
        assert_eq!(parse("order:3"), Ok(Law::Order(3)));
        assert_eq!(
            parse("robust:3:position"),
            Ok(Law::Robust {
                order: 3,
                mode: Mode::Position
            })
        );
        assert_eq!(parse("robust:1"), Ok(Law::Exact));
        // The caps are Law::order's and Law::robust's: one past each is refused with their error.
        assert_eq!(MAX_TRUNCATION, 8);
        assert_eq!(
            parse("order:9"),
            Err(LawNameError::Choice(LawChoiceError::TruncationTooHigh {
                order: 9
            }))
        );
        assert_eq!(
            parse("robust:0"),
            Err(LawNameError::Choice(LawChoiceError::ZeroRobustness))
        );
        assert!(matches!(
            parse("order:x"),
            Err(LawNameError::NotANumber { .. })
        ));
        assert_eq!(parse("robust:2:sideways"), Err(LawNameError::Unknown));
        assert_eq!(parse("Exact"), Err(LawNameError::Unknown));
    }
}
