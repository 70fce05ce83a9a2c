//! What a user runs on a motion and reads the answer of: a whole point-to-point job ([`job`]),
//! the metrics of a run ([`metrics`]), sensitivity sweeps over the springs and dampers
//! ([`sweep`]), input shaping, the practitioners' baseline ([`shaping`]), the methods side by side
//! ([`compare`]), whether an open-loop error is the integrator's ([`amplification`]), and the
//! fastest motion that settles under the limits and the uncertainty ([`best`]).

#![cfg(feature = "std")]

pub mod amplification;
pub mod best;
pub mod compare;
pub mod job;
pub mod metrics;
pub mod shaping;
pub mod sweep;
