//! The robot description: the YAML schema as the user writes it (`schema`) and its validation
//! (`validate`) into a [`Robot`] whose every number is finite and physical by the rules of
//! `flatarm-core`.

mod schema;
mod validate;

use flatarm_core::{Link, MotorLimit, PassiveJoint, Settle, Spec, Uncertainty};
use serde::Deserialize;

use crate::error::Error;

pub use flatarm_core::{DEFAULT_BALANCE_TOLERANCE, MAX_LINKS, STANDARD_GRAVITY};
pub use schema::MAX_NESTING;
pub use validate::is_reserved_name;

/// The plane the arm moves in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Horizontal plane: no gravity.
    Horizontal,
    /// Vertical plane: gravity along -y.
    Vertical,
}

/// A reference rest-to-rest motion (the `motion` section), used by reports and the main job.
#[derive(Clone, Debug, PartialEq)]
pub struct RefMotion {
    /// Start joint angles, degrees (passive joints 0).
    pub from_deg: Vec<f64>,
    /// End joint angles, degrees (passive joints 0).
    pub to_deg: Vec<f64>,
    /// Motion time, s.
    pub time: f64,
}

/// A validated robot description.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The file it came from, as the user named it.
    pub file: String,
    /// The `name` field (snake or kebab case).
    pub name: String,
    /// The Rust type name derived from `name` (UpperCamelCase).
    pub type_name: String,
    /// Free text from `description`.
    pub description: String,
    /// The plane of motion.
    pub plane: Plane,
    /// Gravity along -y, m/s^2 (0 in a horizontal plane).
    pub gravity: f64,
    /// Balance tolerance, m.
    pub tolerance: f64,
    /// Links from the base out.
    pub links: Vec<Link>,
    /// The passive joints `n-p+1 ..= n`, in order.
    pub passive: Vec<PassiveJoint>,
    /// The reference point-to-point motion for reports, if the file gives one.
    pub motion: Option<RefMotion>,
    /// The limits of the motors of joints `1 ..= n-p` (the `motors` section; [`MotorLimit::NONE`]
    /// for every motor when the file has none).
    pub motor_limits: Vec<MotorLimit>,
    /// Each passive joint's range, the largest `|q_j|` its spring allows, rad (`None`: not
    /// given, no bound).
    pub max_deflection: Vec<Option<f64>>,
    /// How well each passive joint's `k` and `c` are known (the `uncertainty` section, with each
    /// joint's own override; [`Uncertainty::NONE`] where the file says nothing).
    pub uncertainty: Vec<Uncertainty>,
    /// What settled means for the motions planned with `--time best` (the `settle` section).
    pub settle: Option<Settle>,
    /// Robustness orders `R >= 2` whose laws are emitted as straight-line code (both modes).
    pub robust_orders: Vec<usize>,
    /// Emit a parametric robot: geometry and masses are run-time values (the YAML's are the
    /// nominal ones), and the balance conditions are checked when the robot is built.
    pub parametric: bool,
}

impl Robot {
    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.links.len()
    }
    /// Number of passive joints `p`.
    pub fn passive_count(&self) -> usize {
        self.passive.len()
    }
    /// Number of motors `n - p`; also the 1-based index of the last motor joint.
    pub fn motors(&self) -> usize {
        self.links.len() - self.passive.len()
    }
    /// The 1-based joint number of passive joint `i` (0-based among the passive joints).
    pub fn passive_joint(&self, i: usize) -> usize {
        self.motors() + i + 1
    }
    /// The physical description, as the runtime and the rules of `flatarm-core` see it.
    pub fn spec(&self) -> Spec<'_> {
        Spec {
            name: &self.name,
            links: &self.links,
            passive: &self.passive,
            gravity: self.gravity,
            balance_tolerance: self.tolerance,
        }
    }
}

/// Reads and validates a robot file. `display` is the name used in messages (keep it relative).
pub fn load(path: &std::path::Path, display: &str) -> Result<Robot, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Error::single(
            display,
            "",
            None,
            format!("cannot read the robot description: {e}"),
        )
    })?;
    parse(&text, display)
}

/// Parses and validates the text of a robot file.
pub fn parse(text: &str, file: &str) -> Result<Robot, Error> {
    if text.trim().is_empty() {
        return Err(Error::single(
            file,
            "",
            None,
            "the file is empty: a robot needs `name`, `plane`, `links` and `passive_joints`".into(),
        ));
    }
    if let Some(line) = schema::too_deep(text) {
        return Err(Error::single(
            file,
            "",
            Some((line, 1)),
            format!(
                "nesting deeper than {MAX_NESTING} levels: a robot description needs at most 4"
            ),
        ));
    }
    let raw: schema::RobotFile =
        serde_yaml::from_str(text).map_err(|e| schema::yaml_error(file, &e))?;
    validate::validate(raw, file)
}
