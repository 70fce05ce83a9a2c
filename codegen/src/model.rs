//! The robot description: the YAML schema as the user writes it, and its validation into a
//! [`Robot`] whose every number is finite and physical.

use crate::error::{Collector, Error};
use serde::Deserialize;

/// Standard gravity, m/s^2: the default for `plane: vertical`.
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// Default balance tolerance: how far (m) a balanced assembly's centre of mass may sit off its
/// joint axis. 0.1 mm is about what a measured (weighed and CAD-located) design can promise.
pub const DEFAULT_BALANCE_TOLERANCE: f64 = 1.0e-4;
/// The most links a description may have: the generated code grows as n^2.
pub const MAX_LINKS: usize = 64;

/// The plane the arm moves in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Horizontal plane: no gravity.
    Horizontal,
    /// Vertical plane: gravity along -y.
    Vertical,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    #[serde(default)]
    description: Option<String>,
    plane: Plane,
    #[serde(default)]
    gravity: Option<f64>,
    #[serde(default)]
    balance_tolerance: Option<f64>,
    #[serde(default)]
    parametric: bool,
    links: Vec<LinkFile>,
    passive_joints: Vec<PassiveFile>,
    #[serde(default)]
    motion: Option<MotionFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionFile {
    from: Vec<f64>,
    to: Vec<f64>,
    time: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkFile {
    mass: f64,
    inertia: f64,
    length: f64,
    com: f64,
    #[serde(default)]
    counterweight: Option<CounterweightFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CounterweightFile {
    mass: f64,
    distance: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PassiveFile {
    joint: usize,
    stiffness: f64,
    damping: f64,
}

/// One validated link (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Mass without counterweight, kg (> 0).
    pub mass: f64,
    /// Barycentric inertia, kg m^2 (>= 0).
    pub inertia: f64,
    /// Length joint to joint (or to the tip), m (> 0).
    pub length: f64,
    /// Centre-of-mass distance from the joint along the link, m (>= 0).
    pub com: f64,
    /// Counterweight mass, kg (0 when absent).
    pub counterweight_mass: f64,
    /// Counterweight distance behind the joint, m (0 when absent, else > 0).
    pub counterweight_distance: f64,
    /// Whether the YAML gave a counterweight (for messages).
    pub has_counterweight: bool,
}

/// One validated passive joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Passive {
    /// 1-based joint number.
    pub joint: usize,
    /// Spring stiffness, N m/rad (> 0).
    pub stiffness: f64,
    /// Viscous damping, N m s/rad (>= 0).
    pub damping: f64,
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
    /// The passive joints, the last `p` joints in order.
    pub passive: Vec<Passive>,
    /// The reference point-to-point motion for reports, if the file gives one.
    pub motion: Option<RefMotion>,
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
    if let Some(line) = too_deep(text) {
        return Err(Error::single(
            file,
            "",
            Some((line, 1)),
            format!(
                "nesting deeper than {MAX_NESTING} levels: a robot description needs at most 4"
            ),
        ));
    }
    let raw: RobotFile = serde_yaml::from_str(text).map_err(|e| yaml_error(file, &e))?;
    validate(raw, file)
}

/// Deeper flow nesting than this is rejected before parsing: the YAML parser's time grows faster
/// than quadratically with the depth, and no valid description comes near it.
pub const MAX_NESTING: usize = 64;

/// The 1-based line where `[`/`{` flow nesting (outside quotes and comments) first exceeds
/// [`MAX_NESTING`], if it does.
fn too_deep(text: &str) -> Option<usize> {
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

fn yaml_error(file: &str, e: &serde_yaml::Error) -> Error {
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
        .replace("expected struct PassiveFile", "expected a passive joint: a mapping with `joint`, `stiffness` and `damping`")
        .replace("expected struct MotionFile", "expected a motion: a mapping with `from`, `to` and `time`")
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a joint number (a positive integer)")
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
        diagnostics: vec![crate::error::Diagnostic {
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

fn check(c: &mut Collector, field: &str, value: f64, ok: bool, want: &str) {
    if !value.is_finite() {
        c.push(
            field,
            format!("must be a finite number {want} (got {value})"),
        );
    } else if !ok {
        c.push(field, format!("must be {want} (got {value})"));
    }
}

/// UpperCamelCase from snake/kebab case: `paper_4dof` -> `Paper4dof`.
fn type_name(name: &str) -> String {
    name.split(['_', '-'])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut cs = w.chars();
            match cs.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + cs.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

fn validate(raw: RobotFile, file: &str) -> Result<Robot, Error> {
    let mut c = Collector::default();
    let name_ok = raw
        .name
        .chars()
        .next()
        .is_some_and(|ch| ch.is_ascii_alphabetic())
        && raw
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
    // The type name must not be a keyword (`self` would give `Self`) nor shadow a type that
    // generated code or its users name unqualified.
    const RESERVED: [&str; 8] = [
        "Self", "Option", "Result", "Vec", "String", "Box", "Some", "None",
    ];
    if name_ok && RESERVED.contains(&type_name(&raw.name).as_str()) {
        c.push(
            "name",
            format!(
                "{:?} would name the generated type `{}`, which is reserved in Rust; choose another name, e.g. \"{}_arm\"",
                raw.name,
                type_name(&raw.name),
                raw.name
            ),
        );
    }
    if !name_ok {
        c.push(
            "name",
            format!(
                "must start with a letter and contain only letters, digits, '_' or '-' (it names the \
                 generated Rust type); got {:?}",
                raw.name
            ),
        );
    }
    let gravity = match (raw.plane, raw.gravity) {
        (Plane::Horizontal, None) => 0.0,
        (Plane::Horizontal, Some(g)) => {
            if g != 0.0 {
                c.push("gravity", format!("does not act in a horizontal plane; remove it or set `plane: vertical` (got {g})"));
            }
            0.0
        }
        (Plane::Vertical, g) => {
            let g = g.unwrap_or(STANDARD_GRAVITY);
            check(&mut c, "gravity", g, g > 0.0, "> 0 m/s^2");
            g
        }
    };
    let tolerance = raw.balance_tolerance.unwrap_or(DEFAULT_BALANCE_TOLERANCE);
    check(
        &mut c,
        "balance_tolerance",
        tolerance,
        tolerance > 0.0,
        "> 0 m (a centre-of-mass offset)",
    );

    let n = raw.links.len();
    if n < 2 {
        c.push(
            "links",
            format!("an under-actuated arm needs at least 2 links (got {n})"),
        );
    } else if n > MAX_LINKS {
        c.push(
            "links",
            format!("at most {MAX_LINKS} links are supported (got {n})"),
        );
    }
    let mut links = Vec::with_capacity(n.min(MAX_LINKS));
    for (i, l) in raw.links.iter().enumerate().take(MAX_LINKS) {
        let f = |s: &str| format!("links[{i}].{s}");
        check(&mut c, &f("mass"), l.mass, l.mass > 0.0, "> 0 kg");
        check(
            &mut c,
            &f("inertia"),
            l.inertia,
            l.inertia >= 0.0,
            ">= 0 kg m^2",
        );
        check(&mut c, &f("length"), l.length, l.length > 0.0, "> 0 m");
        check(
            &mut c,
            &f("com"),
            l.com,
            l.com >= 0.0,
            ">= 0 m (distance from the link's joint)",
        );
        let (cm, cd) = match &l.counterweight {
            Some(cw) => {
                check(
                    &mut c,
                    &f("counterweight.mass"),
                    cw.mass,
                    cw.mass >= 0.0,
                    ">= 0 kg",
                );
                check(
                    &mut c,
                    &f("counterweight.distance"),
                    cw.distance,
                    cw.distance > 0.0,
                    "> 0 m (behind the joint)",
                );
                (cw.mass, cw.distance)
            }
            None => (0.0, 0.0),
        };
        links.push(Link {
            mass: l.mass,
            inertia: l.inertia,
            length: l.length,
            com: l.com,
            counterweight_mass: cm,
            counterweight_distance: cd,
            has_counterweight: l.counterweight.is_some(),
        });
    }

    let p = raw.passive_joints.len();
    let mut passive = Vec::with_capacity(p.min(MAX_LINKS));
    if p == 0 {
        c.push("passive_joints", "at least one passive joint is needed (an arm with a motor on every joint is fully actuated)");
    }
    for (i, pj) in raw.passive_joints.iter().enumerate().take(MAX_LINKS) {
        let f = |s: &str| format!("passive_joints[{i}].{s}");
        check(
            &mut c,
            &f("stiffness"),
            pj.stiffness,
            pj.stiffness > 0.0,
            "> 0 N m/rad",
        );
        check(
            &mut c,
            &f("damping"),
            pj.damping,
            pj.damping >= 0.0,
            ">= 0 N m s/rad",
        );
        passive.push(Passive {
            joint: pj.joint,
            stiffness: pj.stiffness,
            damping: pj.damping,
        });
    }
    if n >= 2 && p >= 1 && n <= MAX_LINKS {
        if p >= n {
            c.push(
                "passive_joints",
                format!(
                    "{p} passive joints leave no motor for {n} links; joint 1 must have a motor"
                ),
            );
        } else {
            let want: Vec<usize> = (n - p + 1..=n).collect();
            let got: Vec<usize> = passive.iter().map(|pj| pj.joint).collect();
            let mut sorted = got.clone();
            sorted.sort_unstable();
            let duplicate = sorted.windows(2).find(|w| w[0] == w[1]).map(|w| w[0]);
            let joints = if p == 1 {
                "joint".to_string()
            } else {
                format!("{p} joints")
            };
            if let Some(j) = duplicate {
                c.push(
                    "passive_joints",
                    format!("joint {j} is listed twice; list each passive joint once"),
                );
            } else if let Some(&j) = got.iter().find(|&&j| j < 1 || j > n) {
                c.push(
                    "passive_joints",
                    format!("joint {j} does not exist: the arm has joints 1..={n}"),
                );
            } else if sorted != want {
                let bad = sorted
                    .iter()
                    .find(|j| !want.contains(j))
                    .copied()
                    .unwrap_or(0);
                c.push(
                    "passive_joints",
                    format!(
                        "joint {bad} of {n} cannot be passive while a later joint has a motor: the passive \
                         joints must end the chain (with {p} passive {joints}: {want:?})"
                    ),
                );
            } else if got != want {
                c.push(
                    "passive_joints",
                    format!(
                        "list the passive joints in order along the chain: {want:?} (got {got:?})"
                    ),
                );
            }
        }
    }
    if let Some(m) = &raw.motion {
        check(&mut c, "motion.time", m.time, m.time > 0.0, "> 0 s");
        for (what, v) in [("from", &m.from), ("to", &m.to)] {
            if v.len() != n {
                c.push(
                    format!("motion.{what}"),
                    format!(
                        "needs {n} joint angles in degrees, one per joint (got {})",
                        v.len()
                    ),
                );
                continue;
            }
            for (j, a) in v.iter().enumerate() {
                let passive_joint = j + p >= n;
                let f = format!("motion.{what}[{j}]");
                if passive_joint {
                    check(
                        &mut c,
                        &f,
                        *a,
                        *a == 0.0,
                        "0: a passive joint is at rest (spring unloaded) at both ends of the motion",
                    );
                } else {
                    check(&mut c, &f, *a, true, "in degrees");
                }
            }
        }
    }
    c.finish(file)?;
    Ok(Robot {
        file: file.to_string(),
        type_name: type_name(&raw.name),
        name: raw.name,
        description: raw.description.unwrap_or_default(),
        plane: raw.plane,
        gravity,
        tolerance,
        links,
        passive,
        parametric: raw.parametric,
        motion: raw.motion.map(|m| RefMotion {
            from_deg: m.from,
            to_deg: m.to,
            time: m.time,
        }),
    })
}
