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
            Law::Exact | Law::Robust { .. } => None,
        }
    }

    /// The robustness order `R` of the laws on `W` (1 for [`Law::Exact`]); `None` for the
    /// paper's laws.
    pub fn robustness(self) -> Option<usize> {
        match self.normalized() {
            Law::Exact => Some(1),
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
        self.derivatives(p).saturating_mul(2).saturating_add(1)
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
}
