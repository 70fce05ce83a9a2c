//! # flatarm-cli
//!
//! The `flatarm` command line and what it shows a user: run-time models of any robot YAML
//! ([`dynamic`]), the decision of `--time best` ([`choice`]), the check report ([`report`]), SVG plots ([`plot`]), the paper's figures and
//! the summary of a run ([`figures`]), the HTML datasheet ([`datasheet`]), the CSV files the
//! commands read and write ([`io`]), motions as a user writes them ([`motion`]), the path of a
//! motion through via points ([`via`]), the identification of a passive joint from a free decay
//! ([`identify`]), the methods side by side of `compare` ([`comparison`]), the progress bar of
//! long sweeps ([`progress`]), sampled profiles replayed ([`replay`]), and the robots of
//! `robots/` compiled in through `flat_robot!` ([`robots`]), which the main job runs.
#![warn(missing_docs)]

pub mod choice;
pub mod comparison;
pub mod datasheet;
pub mod dynamic;
pub mod figures;
pub mod identify;
pub mod io;
pub mod motion;
pub mod plot;
pub mod progress;
pub mod replay;
pub mod report;
pub mod robots;
pub mod via;
