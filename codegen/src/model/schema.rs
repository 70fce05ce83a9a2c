//! The robot YAML schema as a user writes it, and the parser's errors in the user's terms.

use serde::Deserialize;

use crate::error::{Diagnostic, Error};

use super::Plane;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) description: Option<String>,
    pub(crate) plane: Plane,
    #[serde(default)]
    pub(crate) gravity: Option<f64>,
    #[serde(default)]
    pub(crate) balance_tolerance: Option<f64>,
    #[serde(default)]
    pub(crate) parametric: bool,
    pub(crate) links: Vec<LinkFile>,
    pub(crate) passive_joints: Vec<PassiveFile>,
    #[serde(default)]
    pub(crate) motion: Option<MotionFile>,
    #[serde(default)]
    pub(crate) robust_orders: Vec<usize>,
    #[serde(default)]
    pub(crate) motors: Option<Vec<MotorFile>>,
    #[serde(default)]
    pub(crate) uncertainty: Option<UncertaintyFile>,
    #[serde(default)]
    pub(crate) settle: Option<SettleFile>,
}

/// Relative half-widths of the bands `k` and `c` are known to (`0.1`: +-10 %).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UncertaintyFile {
    #[serde(default)]
    pub(crate) stiffness: Option<f64>,
    #[serde(default)]
    pub(crate) damping: Option<f64>,
}

/// What settled means: `residual` (deg, every passive joint) or `tip` (mm, the end effector).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SettleFile {
    #[serde(default)]
    pub(crate) residual: Option<f64>,
    #[serde(default)]
    pub(crate) tip: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotorFile {
    #[serde(default)]
    pub(crate) max_torque: Option<f64>,
    #[serde(default)]
    pub(crate) max_speed: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotionFile {
    pub(crate) from: Vec<f64>,
    pub(crate) to: Vec<f64>,
    pub(crate) time: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LinkFile {
    pub(crate) mass: f64,
    pub(crate) inertia: f64,
    pub(crate) length: f64,
    pub(crate) com: f64,
    #[serde(default)]
    pub(crate) counterweight: Option<CounterweightFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CounterweightFile {
    pub(crate) mass: f64,
    pub(crate) distance: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PassiveFile {
    pub(crate) joint: usize,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
    /// Kinetic Coulomb friction `F`, N m.
    #[serde(default)]
    pub(crate) coulomb: Option<f64>,
    /// Static friction `F_s >= F`, N m (`coulomb` when not given).
    #[serde(default)]
    pub(crate) stiction: Option<f64>,
    /// The spring's range, deg.
    #[serde(default)]
    pub(crate) max_deflection: Option<f64>,
    /// This joint's own bands, over the file's `uncertainty`.
    #[serde(default)]
    pub(crate) uncertainty: Option<UncertaintyFile>,
}

/// Deeper flow nesting than this is rejected before parsing: the YAML parser's time grows faster
/// than quadratically with the depth, and no valid description comes near it.
pub const MAX_NESTING: usize = 64;

/// The 1-based line where `[`/`{` flow nesting (outside quotes and comments) first exceeds
/// [`MAX_NESTING`], if it does.
pub(crate) fn too_deep(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut line = 1;
    let mut quote: Option<char> = None;
    let mut comment = false;
    for c in text.chars() {
        match (quote, c) {
            (_, '\n') => {
                line += 1;
                comment = false;
            }
            _ if comment => {}
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '#') => comment = true,
            (None, '[' | '{') => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(line);
                }
            }
            (None, ']' | '}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

pub(crate) fn yaml_error(file: &str, e: &serde_yaml::Error) -> Error {
    let location = e.location().map(|l| (l.line(), l.column()));
    // The parser's message carries the field path ("links[1].mass: ...") and, at its end, the
    // location, which we report in the file:line:column prefix instead.
    let mut msg = e.to_string();
    if let Some(i) = msg.find(" at line ") {
        msg.truncate(i);
    }
    let (field, message) = match msg.split_once(": ") {
        Some((f, m)) if !f.contains(' ') => (f.to_string(), m.to_string()),
        _ => (String::new(), msg),
    };
    // Say it in the user's terms: no internal type names, no Rust jargon, no long quotes.
    let message = message
        .replace("expected struct RobotFile", "expected a robot description: a YAML mapping with `name`, `plane`, `links` and `passive_joints`")
        .replace("expected struct LinkFile", "expected a link: a mapping with `mass`, `inertia`, `length`, `com` and optionally `counterweight`")
        .replace("expected struct CounterweightFile", "expected a counterweight: a mapping with `mass` and `distance`")
        .replace("expected struct PassiveFile", "expected a passive joint: a mapping with `joint`, `stiffness`, `damping` and optionally `coulomb`, `stiction`, `max_deflection`, `uncertainty`")
        .replace("expected struct MotorFile", "expected a motor: a mapping with `max_torque` (N m) and/or `max_speed` (rad/s)")
        .replace("expected struct UncertaintyFile", "expected an uncertainty: a mapping with `stiffness` and/or `damping`, relative half-widths (0.1 for +-10 %)")
        .replace("expected struct SettleFile", "expected a settling requirement: a mapping with `residual` (deg) or `tip` (mm)")
        .replace("expected struct MotionFile", "expected a motion: a mapping with `from`, `to` and `time`")
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a positive whole number")
        .replace("unknown field `<<`", "unknown field `<<` (YAML merge keys are not supported: write the fields out)");
    let message = shorten_quotes(&message);
    let message = if message.contains("expected")
        || message.contains("unknown")
        || message.contains("missing")
    {
        format!("{message} (see docs/robot-format.md for the schema)")
    } else {
        message
    };
    Error {
        file: file.to_string(),
        diagnostics: vec![Diagnostic {
            field,
            location,
            message,
        }],
    }
}

/// Cuts quoted input longer than 60 characters in a parser message (`"..."` and `` `...` ``).
fn shorten_quotes(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(400));
    let mut quoted: Option<(char, String)> = None;
    for c in msg.chars() {
        match &mut quoted {
            None if c == '"' || c == '`' => {
                out.push(c);
                quoted = Some((c, String::new()));
            }
            None => out.push(c),
            Some((q, body)) if c == *q => {
                if body.chars().count() > 60 {
                    out.extend(body.chars().take(57));
                    out.push_str("...");
                } else {
                    out.push_str(body);
                }
                out.push(c);
                quoted = None;
            }
            Some((_, body)) => body.push(c),
        }
    }
    if let Some((_, body)) = quoted {
        out.extend(body.chars().take(60));
    }
    out
}
