//! The torque laws at run time: every law's tail derived by `flatarm-core`'s one derivation
//! ([`flatarm_core::tail`]) on numbers, the mode polynomials' frequencies and damping ratios, and
//! a planned [`Motion`] that evaluates a law at any time, through the robot's generated code when
//! the robot emits the law ([`crate::FlatRobot::law_motor_torques`]) and through the numeric
//! derivation otherwise.
//!
//! The laws (see [`Law`]): the paper's frictionless and first-order laws and its damping series
//! of any order on `y1 = th_n`; the exact law on the damped flat output `W`, polynomial for any
//! damping (docs/physics.md, "The damped flat output"); and the laws robust of order `R` to
//! errors in the tail's parameters, in torque or position mode (docs/physics.md, "Robustness
//! orders"). Each plans one signal `z` with a rest-to-rest
//! polynomial of degree at least [`Law::min_degree`], which starts and ends where `y1` does.

pub mod coulomb;
mod modes;
mod motion;
mod replay;
mod sampled_replay;
mod tail;
mod via;

pub use flatarm_core::tail::TailLaw;
pub use flatarm_core::{Law, LawChoiceError, Mode};
pub use modes::{ModeInfo, modes, tail_natural_frequencies};
pub use motion::{JointState, MAX_SAMPLES, Motion, Profile};
pub use replay::{
    REPLAY_THRESHOLD, RateChoice, STANDARD_RATES, default_rate, law_residual, replay_residual,
};
pub use sampled_replay::{ReplayError, SampledReplay, replay_sampled};
pub use tail::{TailState, tail_law, tail_link_inertias, tail_symbols};
pub use via::through_via;

use crate::motion::plan::PlanError;
use crate::motion::simulate::SimError;
use flatarm_core::ParamError;
use flatarm_core::WrongLength;

/// Why a torque law could not be set up or evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LawError {
    /// The arm breaks one of flatarm's rules (structure, values, balance).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The law cannot be chosen (a robustness order of 0 or too high).
    #[error(transparent)]
    Choice(#[from] LawChoiceError),
    /// The plan is for another arm.
    #[error(
        "the plan is for {plan_joints} joints with {plan_passive} passive, but the robot has \
         {robot_joints} joints with {robot_passive} passive"
    )]
    PlanMismatch {
        /// Joints of the plan.
        plan_joints: usize,
        /// Passive joints of the plan.
        plan_passive: usize,
        /// Joints of the robot.
        robot_joints: usize,
        /// Passive joints of the robot.
        robot_passive: usize,
    },
    /// The planned polynomial is not smooth enough for the law.
    #[error(
        "the planned polynomial has degree {degree}, too low for the {law} law: it needs degree \
         {minimum} or more (odd), so that every derivative the torque uses is continuous and zero \
         at both ends"
    )]
    DegreeTooLow {
        /// The law.
        law: Law,
        /// The degree of the plan's polynomial for the law's flat output.
        degree: usize,
        /// The lowest degree the law accepts.
        minimum: usize,
    },
    /// The plan could not be built.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The sampling rate is not a positive finite number.
    #[error("sampling rate {rate} Hz is not valid: it must be a finite number greater than 0")]
    BadRate {
        /// The rate given, Hz.
        rate: f64,
    },
    /// Sampling would produce too many samples.
    #[error(
        "sampling would produce {} samples, more than the {MAX_SAMPLES} allowed: lower the rate",
        flatarm_core::fmt::Sig(*samples)
    )]
    TooManySamples {
        /// Samples requested.
        samples: f64,
    },
    /// A time is NaN or infinite.
    #[error("time {t} s is not a finite number")]
    BadTime {
        /// The time given, s.
        t: f64,
    },
    /// A torque came out NaN or infinite.
    #[error(
        "the motor torques are not finite at t = {t} s: the motion is beyond double precision \
         (angles or speeds far outside what an arm can do)"
    )]
    NonFinite {
        /// The time, s.
        t: f64,
    },
    /// The linear model of the tail (for a replay estimate) could not be integrated.
    #[error("the linear model of the tail could not be integrated: {0}")]
    Tail(SimError),
    /// The `coulomb` law cannot be planned.
    #[error(transparent)]
    Coulomb(#[from] coulomb::CoulombError),
    /// A slice has the wrong length for the robot.
    #[error(transparent)]
    WrongLength(#[from] WrongLength),
}

#[cfg(test)]
mod tests;
