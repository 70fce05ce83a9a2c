//! # flatarm
//!
//! Verified straight-line dynamics and oscillation-free open-loop motor torques for planar,
//! differentially flat, under-actuated robot arms (Tonan, Doria, Bottin, Rosati, Robotica 2024).
//!
//! `flat_robot!("robots/4dof.yaml")` reads a YAML description at compile time, checks that the
//! design is balanced (differentially flat), and emits a type with its mass matrix, Coriolis and
//! gravity terms, kinematics and motor-torque recursion as straight-line Rust. This crate holds
//! the runtime those types implement ([`FlatRobot`]) in three groups:
//! - [`model`]: the trait and, with `std`, the independent Newton-Euler model that checks every
//!   generated robot ([`model::newton_euler`]);
//! - [`motion`]: planning ([`motion::plan`]), the torque laws ([`motion::laws`]), the motor limits
//!   ([`motion::limits`]), simulation ([`motion::simulate`]) and online replanning
//!   ([`motion::online`], also without `std`);
//! - [`experiments`], with `std`: whole jobs, metrics, parallel sensitivity sweeps, input
//!   shaping, the methods side by side, and the fastest motion that settles
//!   ([`experiments::best`]).
//!
//! The rules (parameter ranges, mass
//! properties, balance, the laws' derivation) are `flatarm-core`'s, re-exported here.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use flatarm_macros::flat_robot;

// The generated code names this crate `::flatarm`; the unit tests that generate robots need
// that name for the crate itself.
#[cfg(test)]
extern crate self as flatarm;

#[doc(hidden)]
pub mod math;

pub use model::{FlatRobot, LANES};

// The one copy of the description types and the rules (the `flatarm-core` crate), re-exported so
// that generated code and users name them through `flatarm`.
#[cfg(feature = "std")]
#[doc(inline)]
pub use flatarm_core::algebra;
#[cfg(feature = "std")]
#[doc(inline)]
pub use flatarm_core::tail;
pub use flatarm_core::{
    DEFAULT_BALANCE_TOLERANCE, Law, Link, Mode, MotorLimit, ParamError, PassiveJoint, Settle, Spec,
    Uncertainty, check,
};
#[doc(inline)]
pub use flatarm_core::{balance, fmt, law, mass, rules, spec};

pub mod experiments;
pub mod model;
pub mod motion;
