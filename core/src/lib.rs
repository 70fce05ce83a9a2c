//! # flatarm-core
//!
//! The one copy of flatarm's rules, shared by the generator (and so by the code it emits), the
//! parametric robots, the runtime and the command line:
//!
//! - [`spec`]: the robot description types ([`Link`], [`PassiveJoint`], [`MotorLimit`], [`Spec`]);
//! - [`rules`]: what values a physical arm can have, and the one error type, [`ParamError`]
//!   (with [`WrongLength`], the error of a slice whose length does not fit the robot);
//! - [`mass`]: the mass properties `D_k`, `S_k`, `J_k`, the tail inertias `I*_k` and eq. 19
//!   (docs/physics.md, "The equations flatarm derives");
//! - [`balance`]: the flatness (balance) check and the counterweight that would fix a link;
//! - [`law`]: the torque laws by name, their derivative counts and least degrees;
//! - [`fmt`]: the one significant-digit formatter ([`fmt::Sig`], [`fmt::Significant`]);
//! - with the `alloc` feature, [`tail`]: every law's derivation, written once over an
//!   [`algebra::Algebra`] so that the runtime evaluates it on numbers and the generator emits it
//!   from its expression graph ([`poly`] holds the polynomial arithmetic).
//!
//! Everything here is `no_std`; only [`tail`], [`poly`] and [`algebra`] need an allocator.
#![no_std]
#![warn(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod balance;
pub mod fmt;
pub mod law;
pub mod mass;
pub mod rules;
pub mod spec;

#[cfg(feature = "alloc")]
pub mod algebra;
#[cfg(feature = "alloc")]
pub mod poly;
#[cfg(feature = "alloc")]
pub mod tail;

pub use balance::{Fix, LinkBalance, Unbalanced};
pub use law::{Law, LawChoiceError, LawNameError, Mode};
pub use mass::LinkMass;
pub use rules::{Field, Item, ParamError, WrongLength, check, check_len};
pub use spec::{
    DEFAULT_BALANCE_TOLERANCE, Link, MAX_LINKS, MotorLimit, PassiveJoint, STANDARD_GRAVITY, Settle,
    Spec, Uncertainty,
};
