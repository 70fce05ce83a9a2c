//! What a user writes to describe a motion on the command line or in a motion file, parsed into
//! flatarm's terms: `--time 0.6` or `--time min`, `--via 'ANGLES@TIME;...'`, per-motor limits
//! (`--max-torque 0.2` or `0.2,0.1`), and a motion file (`--motion FILE`, YAML):
//!
//! ```yaml
//! from: [0, 0]                 # degrees, every joint (passive joints 0)
//! to: [180, 0]
//! time: 1.2                    # s, or `min`
//! kind: pass-through           # or stop-and-go (default pass-through)
//! waypoints:                   # in order of time; each time s from the start
//!   - { angles: [90, 0], time: 0.5 }
//! ```

use flatarm::Law;
use flatarm::experiments::job::Job;
use flatarm::motion::plan::ViaKind;
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// The motion time: a number of seconds, or the shortest within the motor limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeArg {
    /// `t_f`, s.
    Fixed(f64),
    /// `min`: the shortest `t_f` within the motor limits.
    Min,
    /// `best`: the law and the shortest `t_f` that settle within the tolerance for every `k` and
    /// `c` of the uncertainty, within the motor limits and the springs' range.
    Best,
}

impl fmt::Display for TimeArg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeArg::Fixed(t) => write!(f, "{t}"),
            TimeArg::Min => f.write_str("min"),
            TimeArg::Best => f.write_str("best"),
        }
    }
}

/// Where the searches of `--time min` and `--time best` start, s, before they resolve the time.
pub const SEARCH_START: f64 = 1.0;

/// One point-to-point motion as a user gives it, from the flags, a motion file or a robot
/// file's `motion` section: every joint's angles in degrees (passive joints 0), the time, and
/// the via points.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionDeg {
    /// Start angles, degrees.
    pub from: Vec<f64>,
    /// End angles, degrees.
    pub to: Vec<f64>,
    /// The motion time.
    pub time: TimeArg,
    /// The via points, in order of time; empty for a single rest-to-rest motion.
    pub via: Vec<ViaDeg>,
    /// How the via points are passed.
    pub via_kind: ViaKind,
}

impl MotionDeg {
    /// A single rest-to-rest motion.
    pub fn rest_to_rest(from: Vec<f64>, to: Vec<f64>, time: TimeArg) -> Self {
        MotionDeg {
            from,
            to,
            time,
            via: Vec::new(),
            via_kind: ViaKind::PassThrough,
        }
    }

    /// The motion time in seconds: the fixed time, or [`SEARCH_START`] for `min` and `best`,
    /// which the caller resolves.
    pub fn seconds(&self) -> f64 {
        match self.time {
            TimeArg::Fixed(t) => t,
            TimeArg::Min | TimeArg::Best => SEARCH_START,
        }
    }

    /// Checks the motion against an arm of `joints` joints, `motors` of them driven, named
    /// `robot`, in the degrees the user typed: one angle per joint in the start, the end and
    /// every via point, each within range and the passive ones 0 ([`check_degrees`]), and no
    /// via points with `--time min` or `best` (their searches plan one rest-to-rest motion).
    ///
    /// # Errors
    /// A message that names the flag (or via point) and what would be valid.
    pub fn check(&self, robot: &str, joints: usize, motors: usize) -> Result<(), String> {
        for (what, v) in [("--from", &self.from), ("--to", &self.to)] {
            if v.len() != joints {
                return Err(format!(
                    "{what} needs {joints} joint angles in degrees for {robot} (got {})",
                    v.len()
                ));
            }
        }
        for (i, w) in self.via.iter().enumerate() {
            if w.angles.len() != joints {
                return Err(format!(
                    "via point {} has {} angles: give {joints}, in degrees, one per joint \
                     (passive ones 0)",
                    i + 1,
                    w.angles.len()
                ));
            }
        }
        check_degrees("--from", &self.from, motors)?;
        check_degrees("--to", &self.to, motors)?;
        for (i, w) in self.via.iter().enumerate() {
            check_degrees(&format!("via point {}", i + 1), &w.angles, motors)?;
        }
        if !self.via.is_empty() && matches!(self.time, TimeArg::Min | TimeArg::Best) {
            return Err(format!(
                "--time {} plans a single rest-to-rest motion; with via points give the motion \
                 time and the via points' times",
                self.time
            ));
        }
        Ok(())
    }

    /// The job of this motion under `law`: the angles in radians, the time [`Self::seconds`],
    /// the via points; the law's default degree and the job's default watch.
    pub fn job(&self, law: Law) -> Job {
        let mut job = Job::new(radians(&self.from), radians(&self.to), self.seconds(), law);
        job.via = self.via.iter().map(ViaDeg::waypoint).collect();
        job.via_kind = self.via_kind;
        job
    }
}

/// Angles typed in degrees, in radians: the one conversion the command line makes.
pub fn radians(degrees: &[f64]) -> Vec<f64> {
    degrees.iter().map(|d| d.to_radians()).collect()
}

/// Checks joint angles given in degrees (`what` names the flag) before they become radians, so
/// that the message is in the unit the user typed: each within +-100 turns (the plan's
/// `MAX_ANGLE`, a larger one is a unit or typing error), and the passive joints (after the first
/// `motors`) at 0, their springs unloaded.
pub fn check_degrees(what: &str, angles: &[f64], motors: usize) -> Result<(), String> {
    let limit = flatarm::motion::plan::MAX_ANGLE.to_degrees();
    if let Some((j, a)) = angles
        .iter()
        .enumerate()
        .find(|(_, a)| !(-limit..=limit).contains(*a))
    {
        return Err(format!(
            "{what}: joint {} is {} deg; flatarm plans joint angles within +-{limit:.0} deg (100 \
             turns), so this is a unit or typing error",
            j + 1,
            flatarm::fmt::Sig(*a)
        ));
    }
    if let Some((j, a)) = angles
        .iter()
        .enumerate()
        .skip(motors)
        .find(|(_, a)| **a != 0.0)
    {
        return Err(format!(
            "{what}: passive joint {} is {} deg; give it as 0: a rest-to-rest motion starts, \
             passes its via points and ends with the springs unloaded",
            j + 1,
            flatarm::fmt::Sig(*a)
        ));
    }
    Ok(())
}

/// Parses `0.6`, `min` or `best`.
pub fn parse_time(s: &str) -> Result<TimeArg, String> {
    match s.trim() {
        "min" => return Ok(TimeArg::Min),
        "best" => return Ok(TimeArg::Best),
        _ => {}
    }
    s.trim().parse::<f64>().map(TimeArg::Fixed).map_err(|_| {
        format!(
            "invalid time `{s}`: give t_f in seconds (e.g. 0.6), `min` (the shortest within the \
             motor limits) or `best` (the law and the shortest time that settle under the \
             uncertainty, within the limits)"
        )
    })
}

/// Parses a relative half-width: `10%` or `0.1`.
pub fn parse_fraction(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (number, scale) = match t.strip_suffix('%') {
        Some(n) => (n.trim(), 0.01),
        None => (t, 1.0),
    };
    number
        .parse::<f64>()
        .map(|v| v * scale)
        .map_err(|_| format!("invalid fraction `{s}`: give a percentage (10%) or a fraction (0.1)"))
}

/// A via point as given: angles in degrees, time in s.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViaDeg {
    /// Every joint's angle, degrees (passive joints 0).
    pub angles: Vec<f64>,
    /// s from the start of the motion.
    pub time: f64,
}

impl ViaDeg {
    /// The planner's via point: the angles in radians.
    pub fn waypoint(&self) -> flatarm::motion::plan::Waypoint {
        flatarm::motion::plan::Waypoint {
            angles: radians(&self.angles),
            time: self.time,
        }
    }
}

/// The via points of one `--via` argument.
#[derive(Clone, Debug, PartialEq)]
pub struct ViaList(pub Vec<ViaDeg>);

/// Parses `ANGLES@TIME;ANGLES@TIME` (angles in degrees, comma-separated, every joint; times in
/// s from the start), e.g. `90,0@0.5;120,0@0.8`.
pub fn parse_via(s: &str) -> Result<ViaList, String> {
    if s.split(';').all(|p| p.trim().is_empty()) {
        return Err(format!(
            "`{s}` has no via point: write ANGLES@TIME, angles in degrees for every joint \
             (passive ones 0) and the time in s from the start, points separated by `;`, e.g. \
             `90,0@0.5;120,0@0.8` (or leave out --via for a rest-to-rest motion)"
        ));
    }
    s.split(';')
        .filter(|p| !p.trim().is_empty())
        .enumerate()
        .map(|(i, point)| {
            let bad = |why: String| {
                format!(
                    "via point {} `{}`: {why}; write ANGLES@TIME, angles in degrees for every \
                     joint (passive ones 0) and the time in s, points separated by `;`, e.g. \
                     `90,0@0.5;120,0@0.8`",
                    i + 1,
                    point.trim()
                )
            };
            let (angles, time) = point
                .split_once('@')
                .ok_or_else(|| bad("no `@TIME`".into()))?;
            let time = time
                .trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("time `{}` is not a number", time.trim())))?;
            let angles = angles
                .split(',')
                .map(|a| {
                    a.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(format!("angle `{}` is not a number", a.trim())))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(ViaDeg { angles, time })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(ViaList)
}

/// Parses `0.2` (every motor) or `0.2,0.1,0.05` (one per motor) for `motors` motors.
pub fn parse_limits(flag: &str, s: &str, motors: usize) -> Result<Vec<f64>, String> {
    let values = s
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| format!("{flag}: `{}` is not a number", v.trim()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    match values.len() {
        1 => Ok(vec![values[0]; motors]),
        n if n == motors => Ok(values),
        n => Err(format!(
            "{flag} takes one value for every motor or one per motor ({motors}), got {n}"
        )),
    }
}

/// The motion file's text, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionFileText {
    from: Vec<f64>,
    to: Vec<f64>,
    time: serde_yaml::Value,
    #[serde(default)]
    kind: Option<String>,
    #[serde(default)]
    waypoints: Vec<ViaDeg>,
}

/// Parses `pass-through` or `stop-and-go`.
pub fn parse_kind(s: &str) -> Result<ViaKind, String> {
    match s {
        "pass-through" => Ok(ViaKind::PassThrough),
        "stop-and-go" => Ok(ViaKind::StopAndGo),
        _ => Err(format!(
            "invalid via kind `{s}`: pass-through (the flat outputs pass the via points \
             smoothly) or stop-and-go (the arm stops at each)"
        )),
    }
}

/// Reads a motion file (see the module docs).
///
/// # Errors
/// A message naming the file (and the field, where the parser gives one).
pub fn read_motion_file(path: &Path) -> Result<MotionDeg, String> {
    let name = path.display();
    let text = crate::io::read_text(path).map_err(|e| e.to_string())?;
    let raw: MotionFileText = serde_yaml::from_str(&text).map_err(|e| {
        format!(
            "{name}: {e} (a motion file has `from`, `to`, `time` and optionally `kind` and \
             `waypoints: [{{angles, time}}]`)"
        )
    })?;
    let time = match &raw.time {
        serde_yaml::Value::Number(n) => n.as_f64().map(TimeArg::Fixed),
        serde_yaml::Value::String(s) => parse_time(s).ok(),
        _ => None,
    }
    .ok_or_else(|| format!("{name}: time: give t_f in seconds, `min` or `best`"))?;
    let kind = match raw.kind.as_deref() {
        None => ViaKind::PassThrough,
        Some(k) => parse_kind(k).map_err(|e| format!("{name}: kind: {e}"))?,
    };
    Ok(MotionDeg {
        from: raw.from,
        to: raw.to,
        time,
        via: raw.waypoints,
        via_kind: kind,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn via_strings() {
        let v = parse_via("90,0@0.5; 120, 0 @ 0.8;").unwrap().0;
        assert_eq!(v.len(), 2);
        assert_eq!(
            v[1],
            ViaDeg {
                angles: vec![120.0, 0.0],
                time: 0.8
            }
        );
        let e = parse_via("90,0@0.5;120,x@0.8").unwrap_err();
        assert!(
            e.starts_with("via point 2 `120,x@0.8`: angle `x` is not a number"),
            "{e}"
        );
        assert!(parse_via("90,0").unwrap_err().contains("no `@TIME`"));
        for empty in ["", ";", " ; ;"] {
            let e = parse_via(empty).unwrap_err();
            assert!(e.contains("has no via point: write ANGLES@TIME"), "{e}");
        }
    }

    #[test]
    fn times_and_limits() {
        assert_eq!(parse_time("min"), Ok(TimeArg::Min));
        assert_eq!(parse_time("0.6"), Ok(TimeArg::Fixed(0.6)));
        assert!(parse_time("fast").unwrap_err().contains("`min`"));
        assert_eq!(parse_limits("--max-torque", "0.2", 3), Ok(vec![0.2; 3]));
        assert_eq!(parse_limits("--max-torque", "1,2", 2), Ok(vec![1.0, 2.0]));
        let e = parse_limits("--max-speed", "1,2", 3).unwrap_err();
        assert!(e.contains("one per motor (3), got 2"), "{e}");
    }
}
