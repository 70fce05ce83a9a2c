//! The motion layer: flat outputs planned between rest states ([`plan`]), the torque laws that
//! turn them into motor commands ([`laws`]), the motors' limits and the shortest time within
//! them ([`limits`]), the full nonlinear model driven by those commands ([`simulate`]), and,
//! without `std` too, replanning from any measured state ([`online`]).

#[cfg(feature = "std")]
pub mod laws;
#[cfg(feature = "std")]
pub mod limits;
pub mod online;
#[cfg(feature = "std")]
pub mod plan;
#[cfg(feature = "std")]
pub mod simulate;
