//! # flatarm
//!
//! Verified straight-line dynamics and oscillation-free open-loop motor torques for planar,
//! differentially flat, under-actuated robot arms (Tonan, Doria, Bottin, Rosati, Robotica 2024).
//!
//! `flat_robot!("robots/4dof.yaml")` reads a YAML description at compile time, checks that the
//! design is balanced (differentially flat), and emits a type with its mass matrix, Coriolis and
//! gravity terms, kinematics and motor-torque recursion as straight-line Rust. This crate holds
//! the runtime those types implement ([`FlatRobot`]) and, with the `std` feature, planning
//! ([`plan`]), the torque laws ([`laws`]), simulation ([`simulate`]), metrics, whole jobs, parallel
//! sensitivity sweeps ([`sweep`]), input shaping ([`shaping`]) and the methods side by side
//! ([`compare`]), and the numeric reference model that checks them
//! ([`reference`](mod@reference)). The rules (parameter ranges, mass
//! properties, balance, the laws' derivation) are `flatarm-core`'s, re-exported here.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use flatarm_macros::flat_robot;

#[doc(hidden)]
pub mod math;
mod robot;

pub use robot::FlatRobot;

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

#[cfg(feature = "std")]
pub mod amplification;
#[cfg(feature = "std")]
pub mod best;
#[cfg(feature = "std")]
pub mod compare;
#[cfg(feature = "std")]
pub mod job;
#[cfg(feature = "std")]
pub mod laws;
#[cfg(feature = "std")]
pub mod limits;
#[cfg(feature = "std")]
pub mod metrics;
pub mod online;
#[cfg(feature = "std")]
pub mod plan;
#[cfg(feature = "std")]
pub mod reference;
#[cfg(feature = "std")]
pub mod shaping;
#[cfg(feature = "std")]
pub mod simulate;
#[cfg(feature = "std")]
pub mod sweep;
