//! Why a simulation fails, and what is wrong with a mass matrix.

use std::fmt;

/// What is wrong with a mass matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassMatrixProblem {
    /// An entry is NaN or infinite.
    NotFinite,
    /// `M[row][col]` and `M[col][row]` differ by more than `1e-9` of the largest entry.
    NotSymmetric {
        /// Row of the offending entry (0-based).
        row: usize,
        /// Column of the offending entry (0-based).
        col: usize,
    },
    /// The Cholesky factorisation failed: `M` is not (numerically) positive definite, i.e. a
    /// pivot is not positive or below `1e-12` of its diagonal entry.
    NotPositiveDefinite,
}

impl fmt::Display for MassMatrixProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => write!(f, "has a non-finite entry"),
            Self::NotSymmetric { row, col } => {
                write!(
                    f,
                    "is not symmetric (entries ({row}, {col}) and ({col}, {row}))"
                )
            }
            Self::NotPositiveDefinite => write!(f, "is not positive definite"),
        }
    }
}

/// Why a simulation or integration failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A slice has the wrong length.
    Length {
        /// Which argument, e.g. `"q0"`.
        what: &'static str,
        /// The length the robot implies.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// The robot's spec has more passive joints than joints.
    TooManyPassive {
        /// Number of passive joints.
        passive: usize,
        /// Number of joints.
        joints: usize,
    },
    /// An argument or option is out of range.
    InvalidArgument {
        /// Which argument and what it must be, e.g. `"rtol (finite, >= 0)"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Output times are not finite, not sorted, or start before the initial time.
    BadOutputTimes,
    /// The mass matrix is unusable.
    MassMatrix {
        /// Time at which it happened, when known (`None` from [`forward_dynamics`](super::forward_dynamics)).
        t: Option<f64>,
        /// What is wrong with it.
        problem: MassMatrixProblem,
    },
    /// The state derivative (or the input) became NaN or infinite.
    NonFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// More step attempts than [`IntegratorOptions::max_steps`](super::IntegratorOptions::max_steps).
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Number of step attempts (accepted and rejected).
        steps: usize,
    },
    /// The step size fell below what floating point can resolve at `t` (a singularity or an
    /// unattainable tolerance).
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length {
                what,
                expected,
                got,
            } => write!(f, "`{what}` has length {got}, expected {expected}"),
            Self::TooManyPassive { passive, joints } => {
                write!(f, "{passive} passive joints but only {joints} joints")
            }
            Self::InvalidArgument { what, value } => write!(f, "invalid {what}: {value}"),
            Self::BadOutputTimes => write!(
                f,
                "output times must be finite, sorted, and not before the initial time"
            ),
            Self::MassMatrix {
                t: Some(t),
                problem,
            } => {
                write!(f, "the mass matrix at t = {t} s {problem}")
            }
            Self::MassMatrix { t: None, problem } => write!(f, "the mass matrix {problem}"),
            Self::NonFinite { t } => {
                write!(f, "the state derivative is not finite at t = {t} s")
            }
            Self::MaxSteps { t, steps } => write!(
                f,
                "gave up after {steps} step attempts at t = {t} s (raise max_steps or loosen the \
                 tolerances)"
            ),
            Self::StepTooSmall { t, h } => write!(
                f,
                "step size {h} s too small at t = {t} s (singularity or unattainable tolerance)"
            ),
        }
    }
}

impl std::error::Error for SimError {}

pub(super) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    if expected == got {
        Ok(())
    } else {
        Err(SimError::Length {
            what,
            expected,
            got,
        })
    }
}
