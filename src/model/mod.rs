//! The arm itself: the trait generated robots implement ([`FlatRobot`]) and, with `std`, the
//! independent numeric model that checks them ([`newton_euler`]).

mod robot;

pub use robot::{FlatRobot, LANES};

#[cfg(feature = "std")]
pub mod newton_euler;
