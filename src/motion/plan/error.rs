//! Why a trajectory or a plan could not be built.

use core::fmt;

use super::{MAX_ANGLE, MAX_DEGREE, MAX_DURATION, MAX_WAYPOINTS, MIN_DURATION, REST_TOLERANCE};

/// Which end of a motion a value belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The start, `t = 0`.
    Start,
    /// The end, `t = t_f`.
    End,
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            End::Start => "start",
            End::End => "end",
        })
    }
}

/// Why a trajectory or a plan could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The motion time is not a positive finite number.
    #[error("motion time t_f = {tf} s is not valid: it must be a finite number greater than 0")]
    BadDuration {
        /// The motion time given, s.
        tf: f64,
    },
    /// The motion time is below [`MIN_DURATION`].
    #[error(
        "motion time t_f = {tf:e} s is too short: flatarm plans motions of at least {MIN_DURATION} \
         s (1 ms; shorter ones need torques and speeds far beyond any arm)"
    )]
    TooShort {
        /// The motion time given, s.
        tf: f64,
    },
    /// The motion time is above [`MAX_DURATION`].
    #[error(
        "motion time t_f = {tf:e} s is too long: flatarm plans motions of at most {MAX_DURATION} \
         s (about 17 min; is it in milliseconds?)"
    )]
    TooLong {
        /// The motion time given, s.
        tf: f64,
    },
    /// A boundary value is NaN or infinite.
    #[error("{what} is {value}: boundary values must be finite numbers")]
    NonFinite {
        /// What the value is (for example "start angle of joint 2").
        what: String,
        /// The value given.
        value: f64,
    },
    /// A joint angle beyond [`MAX_ANGLE`].
    #[error(
        "{what} is {value:e} rad: flatarm plans joint angles within +-{MAX_ANGLE:.0} rad \
         (100 turns); a larger one is a unit or typing error"
    )]
    AngleTooLarge {
        /// What the value is (for example "end angle of joint 1").
        what: String,
        /// The value given, rad.
        value: f64,
    },
    /// The polynomial degree is even, below 3 or above [`MAX_DEGREE`].
    #[error(
        "degree {degree} of the {what} polynomial is not valid: a rest-to-rest polynomial has odd \
         degree 2r+1 between 3 and {MAX_DEGREE} (3, 5, 7, 9, 11, ...)"
    )]
    BadDegree {
        /// Which polynomial (for example "y1").
        what: &'static str,
        /// The degree given.
        degree: usize,
    },
    /// The arm has no motor: `p >= n`, or no joints at all.
    #[error(
        "an arm with {joints} joints and {passive} passive joints has no motor: the number of \
         passive joints must be less than the number of joints"
    )]
    NoMotor {
        /// Number of joints `n`.
        joints: usize,
        /// Number of passive joints `p`.
        passive: usize,
    },
    /// The start and end configurations do not have one angle per joint.
    #[error(
        "the {end} configuration has {found} joint angles, but the arm has {expected} joints: give \
         one angle (rad) per joint"
    )]
    WrongLength {
        /// Which configuration.
        end: End,
        /// The number of joints `n` expected.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A passive joint is not at rest (`q = 0`) at the start or at the end.
    #[error(
        "passive joint {joint} is at {angle} rad at the {end} of the motion: the passive joints \
         must be at rest (q = 0, spring unloaded) at both ends of a rest-to-rest motion \
         (|q| <= {REST_TOLERANCE:e} rad)"
    )]
    PassiveNotAtRest {
        /// Which end of the motion.
        end: End,
        /// The joint, 1-based.
        joint: usize,
        /// Its angle given, rad.
        angle: f64,
    },
    /// A via point is not usable.
    #[error("via point {index}: {reason}")]
    Waypoint {
        /// The via point, 1-based in the order given.
        index: usize,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// More via points than [`MAX_WAYPOINTS`].
    #[error("{count} via points given; at most {MAX_WAYPOINTS} are supported")]
    TooManyWaypoints {
        /// The number given.
        count: usize,
    },
    /// The boundary-condition system could not be solved (should not happen for valid degrees).
    #[error("the boundary-condition system of the degree-{degree} polynomial is singular")]
    Singular {
        /// The degree whose system failed.
        degree: usize,
    },
}
