//! Why a simulation fails, and what is wrong with a mass matrix.

use core::fmt;
use flatarm_core::WrongLength;

/// What is wrong with a mass matrix.
///
/// Its message completes "the mass matrix ..." (see [`SimError::MassMatrix`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MassMatrixProblem {
    /// An entry is NaN or infinite.
    #[error("has a non-finite entry")]
    NotFinite,
    /// `M[row][col]` and `M[col][row]` differ by more than `1e-9` of the largest entry.
    #[error("is not symmetric (entries ({row}, {col}) and ({col}, {row}))")]
    NotSymmetric {
        /// Row of the offending entry (0-based).
        row: usize,
        /// Column of the offending entry (0-based).
        col: usize,
    },
    /// The Cholesky factorisation failed: `M` is not (numerically) positive definite, i.e. a
    /// pivot is not positive or below `1e-12` of its diagonal entry.
    #[error("is not positive definite")]
    NotPositiveDefinite,
}

/// Why a simulation or integration failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A slice has the wrong length for the robot.
    #[error(transparent)]
    Length(#[from] WrongLength),
    /// The robot's spec has more passive joints than joints.
    #[error("{passive} passive joints but only {joints} joints")]
    TooManyPassive {
        /// Number of passive joints.
        passive: usize,
        /// Number of joints.
        joints: usize,
    },
    /// An argument or option is out of range.
    #[error("invalid {what}: {value}")]
    InvalidArgument {
        /// Which argument and what it must be, e.g. `"rtol (finite, >= 0)"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A sampled reference whose columns do not describe one motion: a `qd` that is not the
    /// rate of its `q`, or a `qdd` that is not the rate of its `qd`.
    #[error(
        "the reference's {column} of motor {motor} does not agree with its {of} between samples \
         {sample} and {next}: the step changes {of} by {} where the samples' {column} give {}; \
         give each column as the rate of the one before it",
        flatarm_core::fmt::Sig(*found),
        flatarm_core::fmt::Sig(*expected)
    )]
    InconsistentReference {
        /// `qd` or `qdd`.
        column: &'static str,
        /// `q` or `qd`.
        of: &'static str,
        /// 1-based motor.
        motor: usize,
        /// 0-based sample where the disagreement is largest.
        sample: usize,
        /// The next sample.
        next: usize,
        /// The step's change of `of`.
        found: f64,
        /// The change the column implies.
        expected: f64,
    },
    /// A reference angle beyond what a plan accepts.
    #[error(
        "the reference's angle {value:e} rad of motor {motor} (sample {sample}) is beyond \
         +-{limit:.0} rad (100 turns): a unit or typing error"
    )]
    ReferenceAngle {
        /// 1-based motor.
        motor: usize,
        /// 0-based sample.
        sample: usize,
        /// The angle, rad.
        value: f64,
        /// The bound, rad.
        limit: f64,
    },
    /// More output samples than [`super::MAX_SAMPLES`].
    #[error(
        "simulating to {} s with a sample every {} s gives more than {} samples: shorten the \
         run (the watch window after t_f, for one) or sample less often",
        flatarm_core::fmt::Sig(*t_end),
        flatarm_core::fmt::Sig(*dt),
        super::MAX_SAMPLES
    )]
    TooManyOutputs {
        /// The end of the run, s.
        t_end: f64,
        /// The output step, s.
        dt: f64,
    },
    /// A gain of a [`Servo`](super::Servo) is not finite or is negative.
    #[error("servo gain {gain} of joint {joint} is {value}; it must be finite and >= 0")]
    ServoGain {
        /// `"KP"` or `"KD"`.
        gain: &'static str,
        /// 1-based number of the motor joint.
        joint: usize,
        /// The gain.
        value: f64,
    },
    /// Output times are not finite, not sorted, or start before the initial time.
    #[error("output times must be finite, sorted, and not before the initial time")]
    BadOutputTimes,
    /// The mass matrix is unusable.
    #[error("the mass matrix{} {problem}", At(*.t))]
    MassMatrix {
        /// Time at which it happened, when known (`None` from
        /// [`forward_dynamics`](super::forward_dynamics)).
        t: Option<f64>,
        /// What is wrong with it.
        problem: MassMatrixProblem,
    },
    /// The state derivative (or the input) became NaN or infinite.
    #[error("the state derivative is not finite at t = {t} s")]
    NonFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// More step attempts than
    /// [`IntegratorOptions::max_steps`](super::IntegratorOptions::max_steps).
    #[error(
        "gave up after {steps} step attempts at t = {t} s: the motion is too fast or too long \
         for the integrator at its tolerances (give more motion time or a shorter window; in \
         Rust, IntegratorOptions::max_steps)"
    )]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Number of step attempts (accepted and rejected).
        steps: usize,
    },
    /// The step size fell below what floating point can resolve at `t` (a singularity or an
    /// unattainable tolerance).
    #[error("step size {h} s too small at t = {t} s (singularity or unattainable tolerance)")]
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
}

/// [`flatarm_core::check_len`], as a simulation error.
pub(super) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    Ok(flatarm_core::check_len(what, expected, got)?)
}

/// " at t = ... s" when the time is known, nothing otherwise.
struct At(Option<f64>);

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(t) => write!(f, " at t = {t} s"),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages are part of the interface (users and the command line read them).
    #[test]
    fn messages_read_as_before() {
        let cases = [
            (
                SimError::Length(WrongLength {
                    what: "q0",
                    expected: 3,
                    found: 2,
                }),
                "q0: expected 3 values, got 2",
            ),
            (
                SimError::TooManyPassive {
                    passive: 3,
                    joints: 2,
                },
                "3 passive joints but only 2 joints",
            ),
            (
                SimError::InvalidArgument {
                    what: "rtol (finite, >= 0)",
                    value: -1.0,
                },
                "invalid rtol (finite, >= 0): -1",
            ),
            (
                SimError::ServoGain {
                    gain: "KD",
                    joint: 2,
                    value: -0.5,
                },
                "servo gain KD of joint 2 is -0.5; it must be finite and >= 0",
            ),
            (
                SimError::BadOutputTimes,
                "output times must be finite, sorted, and not before the initial time",
            ),
            (
                SimError::MassMatrix {
                    t: Some(0.5),
                    problem: MassMatrixProblem::NotSymmetric { row: 0, col: 1 },
                },
                "the mass matrix at t = 0.5 s is not symmetric (entries (0, 1) and (1, 0))",
            ),
            (
                SimError::MassMatrix {
                    t: None,
                    problem: MassMatrixProblem::NotFinite,
                },
                "the mass matrix has a non-finite entry",
            ),
            (
                SimError::MassMatrix {
                    t: None,
                    problem: MassMatrixProblem::NotPositiveDefinite,
                },
                "the mass matrix is not positive definite",
            ),
            (
                SimError::NonFinite { t: 2.0 },
                "the state derivative is not finite at t = 2 s",
            ),
            (
                SimError::MaxSteps { t: 1.5, steps: 10 },
                "gave up after 10 step attempts at t = 1.5 s: the motion is too fast or too long \
                 for the integrator at its tolerances (give more motion time or a shorter window; \
                 in Rust, IntegratorOptions::max_steps)",
            ),
            (
                SimError::StepTooSmall { t: 1.0, h: 1e-20 },
                "step size 0.00000000000000000001 s too small at t = 1 s (singularity or \
                 unattainable tolerance)",
            ),
        ];
        for (e, want) in cases {
            assert_eq!(e.to_string(), want);
        }
        let boxed: Box<dyn std::error::Error> = Box::new(SimError::BadOutputTimes);
        assert!(boxed.source().is_none());
    }
}
