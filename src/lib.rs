//! # flatarm
//!
//! Verified straight-line dynamics and oscillation-free open-loop motor torques for planar,
//! differentially flat, under-actuated robot arms (Tonan, Doria, Bottin, Rosati, Robotica 2024).
//!
//! `flat_robot!("robots/4dof.yaml")` reads a YAML description at compile time, checks that the
//! design is balanced (differentially flat), and emits a type with its mass matrix, Coriolis and
//! gravity terms, kinematics and motor-torque recursion as straight-line Rust. This crate holds
//! the runtime those types implement ([`FlatRobot`]) and, with the `std` feature, planning,
//! simulation and the numeric reference models that check them.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use flatarm_macros::flat_robot;

pub mod math;
pub mod params;
mod robot;

pub use robot::{BadParameter, FlatRobot, Link, PassiveJoint, Spec};

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod datasheet;
#[cfg(feature = "cli")]
pub mod dynamic;
#[cfg(feature = "cli")]
pub mod figures;
#[cfg(feature = "std")]
pub mod job;
#[cfg(feature = "std")]
pub mod laws;
#[cfg(feature = "std")]
pub mod metrics;
#[cfg(feature = "std")]
pub mod plan;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "std")]
pub mod reference;
#[cfg(feature = "cli")]
pub mod report;
#[cfg(feature = "std")]
pub mod simulate;
