//! The runtime's values rendered for a user, as text and SVG. Each is computed in the runtime
//! crate; these only lay it out.

pub mod check;
pub mod choice;
pub mod compare;
pub mod replay;
