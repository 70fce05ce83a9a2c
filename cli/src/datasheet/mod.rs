//! A self-contained HTML datasheet of one robot: its parameters, the balance check, the derived
//! constants, the tail's modes, the equations, the planned motion, the residual vibration of
//! each torque law, its sensitivity to errors in the springs and dampers, and the plots,
//! rendered with `askama` from `templates/datasheet.html`.
//!
//! The data are plain values, filled in by the caller; [`render`] formats the numbers (see
//! [`fmt_sig`]), escapes every text and inlines the SVG of each figure (the output of
//! [`crate::plot::to_svg`] or [`crate::plot::heatmap_svg`]) and the MathML of each equation
//! (from `flatarm_codegen::formula`), both trusted once checked and therefore not escaped. The
//! page has inline CSS only: no script, no external style sheet, font or image.
//!
//! Its sections have the ids `parameters`, `balance`, `constants`, `modes`, `equations`,
//! `motion`, `vibration`, `sensitivity` and `plots`; figure `k` (1-based) has the id `fig-k`,
//! equation `k` the id `eq-k`.

mod markup;
mod numbers;
mod views;

pub use numbers::fmt_sig;

use askama::Template;

/// The data of a datasheet.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Datasheet {
    /// The robot's name (the page title).
    pub name: String,
    /// The description file it was read from.
    pub file: String,
    /// A paragraph describing the robot (may be empty).
    pub description: String,
    /// The plane of motion, e.g. `"horizontal plane"` or `"vertical plane, g = 9.81 m/s^2"`.
    pub plane: String,
    /// The links, base to tip.
    pub links: Vec<LinkRow>,
    /// The passive (spring and damper) joints.
    pub passive: Vec<PassiveRow>,
    /// The balance check of each link.
    pub balance: Vec<BalanceRow>,
    /// The derived constants.
    pub constants: Vec<Constant>,
    /// The tail's modes in torque and in position mode.
    pub modes: Vec<ModeRow>,
    /// The equations of the model.
    pub equations: Vec<Equation>,
    /// A sentence describing the planned motion.
    pub motion: String,
    /// The residual vibration of each torque law.
    pub vibration: Vec<VibrationRow>,
    /// The fastest motion that settles under the robot file's uncertainty, within its limits
    /// (`None`: the file gives no `settle` tolerance).
    pub recommended: Option<Recommended>,
    /// Warnings about the simulated runs (an open-loop error that is amplified integration
    /// error), shown under the vibration table.
    pub warnings: Vec<String>,
    /// How the residual of each law on the damped flat output grows with errors in the springs
    /// and dampers.
    pub sensitivity: Vec<SensitivityRow>,
    /// A paragraph explaining the sensitivity table (may be empty).
    pub sensitivity_note: String,
    /// The plots, in order.
    pub plots: Vec<Figure>,
}

/// The choice of `--time best` as the datasheet shows it: the requirement, one row per
/// candidate law, and the choice (or why there is none).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recommended {
    /// The requirement in a sentence.
    pub requirement: String,
    /// Per candidate law: its name, then the shortest times the limits, the deflection range
    /// and the robustness allow, its `t_f`, peak torque, peak deflection and worst residual.
    pub rows: Vec<(String, Vec<String>)>,
    /// The choice, or why no law meets the requirement.
    pub verdict: String,
    /// The race of every method to the same requirement: the method and its total time,
    /// fastest first (empty when it was not run).
    pub race: Vec<(String, Vec<String>)>,
}

/// The parameters of one link.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkRow {
    /// The link number, 1-based from the base.
    pub index: usize,
    /// The mass without counterweight (kg).
    pub mass: f64,
    /// The inertia about the centre of mass (kg m^2).
    pub inertia: f64,
    /// The length, joint to joint (m).
    pub length: f64,
    /// The distance of the centre of mass from the proximal joint (m).
    pub com: f64,
    /// The counterweight mass (kg).
    pub counterweight_mass: f64,
    /// The counterweight's distance behind the proximal joint (m).
    pub counterweight_distance: f64,
}

/// A passive joint: a torsional spring, a viscous damper and, optionally, dry friction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PassiveRow {
    /// The joint number, 1-based.
    pub joint: usize,
    /// The spring stiffness (N m/rad).
    pub stiffness: f64,
    /// The damping coefficient (N m s/rad).
    pub damping: f64,
    /// The kinetic Coulomb friction F (N m; 0: none).
    pub coulomb: f64,
    /// The static friction F_s (N m).
    pub stiction: f64,
}

/// The balance check of one link.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BalanceRow {
    /// The link number, 1-based.
    pub link: usize,
    /// The residual static moment about its joint of the link and everything distal (kg m).
    pub static_moment: f64,
    /// The offset of their centre of mass from the joint (mm).
    pub offset_mm: f64,
    /// Flatness needs this link balanced.
    pub required: bool,
    /// The link is balanced within the tolerance.
    pub balanced: bool,
}

/// A derived constant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Constant {
    /// Its symbol, e.g. `"I*_3"`.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Its unit, e.g. `"kg m^2"` (may be empty).
    pub unit: String,
    /// What it is, e.g. `"natural frequency (eq. 19)"`.
    pub note: String,
}

/// An equation `lhs = rhs`, in plain text and in MathML.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Equation {
    /// The left-hand side in plain text, e.g. `"mass_matrix[1][1]"`.
    pub lhs: String,
    /// The right-hand side in plain text, e.g. `"J_1 + J_2 + 2 H_1_2 cos(q2)"`.
    pub rhs: String,
    /// What the equation gives, e.g. `"mass matrix"` (may be empty).
    pub note: String,
    /// The left-hand side as one `<math>` element, inlined as it is; empty: the plain text.
    pub lhs_mathml: String,
    /// The right-hand side as one `<math>` element, inlined as it is; empty: the plain text.
    pub rhs_mathml: String,
}

/// One mode of the tail in one actuation mode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModeRow {
    /// `"torque"` or `"position"`.
    pub mode: String,
    /// The mode polynomial and what it means, e.g. `"D_T: the motors apply the planned torques"`.
    pub polynomial: String,
    /// The mode's number, 1-based, in ascending frequency.
    pub index: usize,
    /// The undamped natural frequency (Hz).
    pub natural_hz: f64,
    /// The damping ratio.
    pub damping_ratio: f64,
}

/// The sensitivity of one law to errors in the springs and dampers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensitivityRow {
    /// The torque law.
    pub law: String,
    /// The largest passive-joint residual with the model's parameters (deg).
    pub nominal_deg: Option<f64>,
    /// The same with every stiffness 10 % too low (deg).
    pub k_minus_10_deg: Option<f64>,
    /// The same with every stiffness 10 % too high (deg).
    pub k_plus_10_deg: Option<f64>,
    /// The largest residual over the damping errors simulated (deg).
    pub c_extremes_deg: Option<f64>,
    /// The stiffness error (%) within which the residual stays acceptable (`None`: not even at
    /// no error).
    pub k_tolerance_pct: Option<f64>,
}

/// The residual vibration and torque of one torque law.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VibrationRow {
    /// The torque law, e.g. `"11th-degree polynomial, c2 compensated"`.
    pub law: String,
    /// Its motion time (s): the report's, or the law's own shortest within the arm's limits.
    pub tf_s: f64,
    /// Whether the law runs slower than the report's motion, to fit the arm's limits.
    pub slowed: bool,
    /// The peak-to-peak rotation of the passive joint after the motion (deg).
    pub passive_pp_deg: f64,
    /// The largest rotation of the passive joint after the motion (deg).
    pub passive_max_deg: f64,
    /// The frequency of the residual oscillation (Hz), `None` where there is none to measure.
    pub frequency_hz: Option<f64>,
    /// The end-effector's distance from its target at the end of the motion (mm).
    pub tip_error_mm: f64,
    /// The end-effector's residual vibration amplitude after the motion (mm).
    pub tip_residual_mm: f64,
    /// The time to settle after the motion (s), `None` if it does not settle in the simulation.
    pub settle_time_s: Option<f64>,
    /// The largest motor torque (N m).
    pub peak_torque: f64,
    /// The RMS motor torque (N m).
    pub rms_torque: f64,
}

/// A plot with its caption.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// The heading above the plot.
    pub title: String,
    /// The caption below it.
    pub caption: String,
    /// The SVG document from [`crate::plot::to_svg`], inlined as it is.
    pub svg: String,
}

/// Why a datasheet could not be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DatasheetError {
    /// A figure's `svg` is not an SVG document of the kind [`crate::plot::to_svg`] writes, so
    /// it cannot be inlined without escaping.
    #[error("figure {figure} cannot be inlined: {reason}")]
    Svg {
        /// The figure number, 1-based.
        figure: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An equation's MathML is not one `<math>` element of the kind flatarm writes.
    #[error("equation {equation} cannot be inlined: {reason}")]
    MathMl {
        /// The equation number, 1-based.
        equation: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The template failed.
    #[error("rendering the datasheet failed: {0}")]
    Render(String),
}

/// Renders `sheet` as a self-contained HTML page.
pub fn render(sheet: &Datasheet) -> Result<String, DatasheetError> {
    views::Page::of(sheet)?
        .render()
        .map_err(|e| DatasheetError::Render(e.to_string()))
}

#[cfg(test)]
mod tests;
