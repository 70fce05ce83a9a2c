//! The runtime's values rendered for a user, as text and SVG (the check, the choice and the
//! race, `compare`, a run's metrics, the replayed profiles). Each is computed in the runtime
//! crate; these only lay it out.

pub mod check;
pub mod choice;
pub mod compare;
pub mod metrics;
pub mod replay;
