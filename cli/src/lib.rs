//! # flatarm-cli
//!
//! The `flatarm` command line and what it shows a user:
//! - [`tape_robot`]: a run-time model of any robot YAML, the derived model evaluated on
//!   expression tapes; [`robots`]: the robots of `robots/` compiled in through `flat_robot!`,
//!   which the main job runs;
//! - [`motion`]: motions as a user writes them; [`io`]: the files the commands read and write;
//! - [`identify`]: a passive joint's `k` and `c` from a free decay;
//! - [`render`]: the runtime's values as text and SVG: the check, the decision of `--time best`
//!   and the race, `compare`'s table and curves, the replayed profiles;
//! - [`report`]: every law's run, the paper's figures, the sensitivity and the HTML
//!   [`datasheet`]; [`plot`]: the SVG plots; [`via`]: the path of a motion through via points;
//!   [`progress`]: the progress bar of long sweeps.
#![warn(missing_docs)]

pub mod datasheet;
pub mod identify;
pub mod io;
pub mod motion;
pub mod plot;
pub mod progress;
pub mod render;
pub mod report;
pub mod robots;
pub mod tape_robot;
pub mod via;
