//! Reports: for one robot and one rest-to-rest motion, every torque law planned and simulated,
//! the paper's kinds of figures as SVG (end-effector paths with the rigid reference and a zoom on
//! the end of the motion, joint rotations, motor torques, the passive joint's residual
//! oscillation), the sensitivity of the residual to errors in the springs and dampers (curves
//! and a heat map), and a self-contained HTML datasheet.
//!
//! The steps have a file each: `runs` plans and simulates the scenarios, `paper` draws the
//! paper's figures, `sensitivity` the sensitivity figures, and `sheet` assembles the
//! datasheet. Every law keeps its colour (its scenario's index) in every plot.

mod paper;
mod runs;
pub mod sensitivity;
mod sheet;

pub use sensitivity::SensitivityOptions;

use crate::datasheet::{self, DatasheetError, Figure};
use crate::motion::{MotionDeg, TimeArg};
use crate::plot::{self, Plot, PlotError};
use flatarm::FlatRobot;
use flatarm::experiments::job::{self, JobError, Metrics};
use flatarm::motion::laws::{Law, Mode};
use flatarm::motion::plan::{MAX_DEGREE, PlanError};
use flatarm_codegen::Model;
use flatarm_codegen::model::Robot;
use std::path::{Path, PathBuf};

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The description has no `motion` section to report on.
    #[error("{file}: has no `motion` section to report on (see docs/robot-format.md)")]
    MissingMotion {
        /// The description file.
        file: String,
    },
    /// A start, end or via configuration with the wrong number of angles, one out of range,
    /// or a passive joint not at 0.
    #[error("{0}")]
    Angles(String),
    /// A scenario's job failed.
    #[error("{robot}, {scenario}: {source}")]
    Job {
        /// The robot's name.
        robot: String,
        /// The scenario's label.
        scenario: String,
        /// Why.
        source: Box<JobError>,
    },
    /// A scenario fits the arm's limits at no motion time.
    #[error("{robot}, {scenario}: {source}")]
    Executable {
        /// The robot's name.
        robot: String,
        /// The scenario's label.
        scenario: String,
        /// Why.
        source: Box<flatarm::experiments::best::BestError>,
    },
    /// A sensitivity sweep failed.
    #[error("{robot}, {scenario}: {source}")]
    Sweep {
        /// The robot's name.
        robot: String,
        /// The scenario's label.
        scenario: String,
        /// Why.
        source: Box<flatarm::experiments::sweep::SweepError>,
    },
    /// A grid of relative errors for the sensitivity figures is unusable.
    #[error(
        "the sensitivity's {grid} must be increasing relative errors above -1 (-100 %), at least \
         one (got {errors:?})"
    )]
    Grid {
        /// `curve_errors` or `map_errors`.
        grid: &'static str,
        /// The errors given.
        errors: Vec<f64>,
    },
    /// The rigid reference motion cannot be planned.
    #[error("{robot}: the rigid reference motion: {source}")]
    Plan {
        /// The robot's name.
        robot: String,
        /// Why.
        source: PlanError,
    },
    /// A figure cannot be drawn.
    #[error("{title}: {source}")]
    Plot {
        /// The figure's title.
        title: String,
        /// Why.
        source: PlotError,
    },
    /// The datasheet cannot be rendered.
    #[error(transparent)]
    Datasheet(#[from] DatasheetError),
    /// A file cannot be written (the old one, if any, is kept).
    #[error(transparent)]
    File(#[from] crate::io::FileError),
    /// A folder cannot be created.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// One torque law at one `y1` degree.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The law.
    pub law: Law,
    /// Degree of `y1`.
    pub degree: usize,
    /// Its own motion time, s, where the report's is too short for the arm: the law's shortest
    /// time within the motor limits and the springs' ranges (`None`: the report's time).
    pub slowed_to: Option<f64>,
}

impl Scenario {
    /// The law at `degree`, at the report's motion time.
    pub fn new(law: Law, degree: usize) -> Self {
        Scenario {
            law,
            degree,
            slowed_to: None,
        }
    }

    /// A legend label, e.g. `first-order friction compensation, y1 degree 11` (the paper's laws
    /// plan `y1`) or `exact (damped flat output), degree 11` (the others plan `z`), with its own
    /// time where it is slowed.
    pub fn label(&self) -> String {
        let planned = if self.law.plans_y1() { "y1 " } else { "" };
        let slowed = self
            .slowed_to
            .map_or(String::new(), |t| format!(", slowed to {t:.3} s"));
        format!("{}, {planned}degree {}{slowed}", self.law, self.degree)
    }
}

/// `scenarios` as the arm can run them: each at `motion`'s time where that keeps the motors
/// within `limits` and the passive joints within `max_deflection` (rad), else at the law's own
/// shortest time that does ([`flatarm::experiments::best::executable`]).
///
/// # Errors
/// [`ReportError::Executable`] when a law cannot fit at any time.
pub fn executable(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    scenarios: &[Scenario],
    (limits, max_deflection): (&[flatarm::MotorLimit], &[Option<f64>]),
) -> Result<Vec<Scenario>, ReportError> {
    scenarios
        .iter()
        .map(|s| {
            let mut job = motion.job(s.law);
            job.degree = Some(s.degree);
            let e = flatarm::experiments::best::executable(robot, &job, limits, max_deflection)
                .map_err(|source| ReportError::Executable {
                    robot: name.to_string(),
                    scenario: s.label(),
                    source: Box::new(source),
                })?;
            Ok(Scenario {
                slowed_to: e.slowed.then_some(e.tf),
                ..s.clone()
            })
        })
        .collect()
}

/// The scenarios of a report for a robot with `p` passive joints: the paper's (frictionless at
/// its least degree and two more, first-order friction compensation), the exact law on the
/// damped flat output (the default law) and the robust laws of order 2 and 3 in torque mode
/// where their polynomial fits the planner ([`MAX_DEGREE`]), each of these three at
/// [`Law::default_degree`].
pub fn default_scenarios(p: usize) -> Vec<Scenario> {
    let f = Law::Frictionless.min_degree(p);
    let mut out = vec![
        Scenario::new(Law::Frictionless, f),
        Scenario::new(Law::Frictionless, f + 2),
        Scenario::new(Law::FirstOrder, Law::FirstOrder.min_degree(p)),
    ];
    let robust = [2, 3].map(|order| Law::Robust {
        order,
        mode: Mode::Torque,
    });
    for law in std::iter::once(Law::Exact).chain(robust) {
        if law.min_degree(p) + 2 <= MAX_DEGREE {
            out.push(Scenario::new(law, law.default_degree(p)));
        }
    }
    out
}

/// The scenarios of a report for the arm `spec`: [`default_scenarios`], and for a passive joint
/// with Coulomb friction (one passive joint) the `equivalent-viscous` law (the paper's equivalent
/// damper) and the `coulomb` law (its exact compensation), each at [`Law::default_degree`].
pub fn scenarios_for(spec: &flatarm::Spec) -> Vec<Scenario> {
    let p = spec.passive_count();
    let mut out = default_scenarios(p);
    if p == 1 && spec.passive[0].has_friction() {
        for law in [Law::EquivalentViscous, Law::Coulomb] {
            out.push(Scenario::new(law, law.default_degree(p)));
        }
    }
    out
}

/// A motion to report on, and how long to watch after it.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSpec {
    /// The motion in degrees, its time fixed (`min` and `best` are resolved before a report).
    pub motion: MotionDeg,
    /// How long to watch after `t_f`, s.
    pub window: f64,
}

impl MotionSpec {
    /// `motion` checked against the arm `robot` (one angle per joint, in range, the passive
    /// joints 0: [`MotionDeg::check`]), watched for `window` s after `t_f`.
    ///
    /// # Errors
    /// [`ReportError::Angles`] with the check's message.
    pub fn checked(
        motion: MotionDeg,
        robot: &dyn FlatRobot,
        window: f64,
    ) -> Result<Self, ReportError> {
        let spec = robot.spec();
        (motion.check(spec.name, spec.dof(), spec.motors())).map_err(ReportError::Angles)?;
        Ok(MotionSpec { motion, window })
    }

    /// A single rest-to-rest motion from `from` to `to` (degrees) in `time` s, watched for
    /// `window` s; [`report`] checks it against the arm.
    pub fn rest_to_rest(from: Vec<f64>, to: Vec<f64>, time: f64, window: f64) -> Self {
        MotionSpec {
            motion: MotionDeg::rest_to_rest(from, to, TimeArg::Fixed(time)),
            window,
        }
    }

    /// The motion time, s.
    pub fn time(&self) -> f64 {
        self.motion.seconds()
    }

    /// The job of this motion under `law` (angles in radians), at the law's default degree.
    pub fn job(&self, law: Law) -> job::Job {
        let mut j = self.motion.job(law);
        j.window = self.window;
        j
    }
}

/// The motion of a description's `motion` section, if it has one.
pub fn motion_section(r: &Robot) -> Option<MotionDeg> {
    (r.motion.as_ref()).map(|m| {
        MotionDeg::rest_to_rest(m.from_deg.clone(), m.to_deg.clone(), TimeArg::Fixed(m.time))
    })
}

/// The motion of the description's `motion` section, checked against `robot` and watched for
/// `window` s.
///
/// # Errors
/// [`ReportError::MissingMotion`] when the description has none; [`ReportError::Angles`] when
/// it does not fit the arm.
pub fn motion_of(r: &Robot, robot: &dyn FlatRobot, window: f64) -> Result<MotionSpec, ReportError> {
    let motion = motion_section(r).ok_or_else(|| ReportError::MissingMotion {
        file: r.file.clone(),
    })?;
    MotionSpec::checked(motion, robot, window)
}

/// What goes into a report besides the scenarios.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportOptions {
    /// The sensitivity figures; `None` leaves them out.
    pub sensitivity: Option<SensitivityOptions>,
    /// The recommended motion (the choice of `--time best` under the robot file's `settle`
    /// tolerance and uncertainty, about 2 s per robot in a release build).
    pub recommend: bool,
    /// With it, the race of every method to the same requirement, as a table and the bar chart
    /// "time to settle within spec" (about 5 s per robot in a release build).
    pub race: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            sensitivity: Some(SensitivityOptions::default()),
            recommend: true,
            race: true,
        }
    }
}

/// What a report produced.
#[derive(Debug)]
pub struct Report {
    /// The robot's name.
    pub name: String,
    /// Each scenario with its metrics.
    pub rows: Vec<(Scenario, Metrics)>,
    /// The datasheet.
    pub html: PathBuf,
    /// The SVG files (also inlined in the datasheet).
    pub svgs: Vec<PathBuf>,
    /// Whether the robot file gives any motor limit or spring range to run the laws within.
    pub limited: bool,
    /// Runs whose open-loop error is the integrator's own, grown by an unstable open loop
    /// (`flatarm::experiments::amplification`), with the scenario's label: checked for the laws on the damped
    /// flat output, whose torques are exact, so that a stable arm costs no second run.
    pub amplified: Vec<(String, flatarm::experiments::amplification::Amplification)>,
}

/// Plans and simulates every scenario and writes `out/<name>/` (SVGs and `datasheet.html`),
/// with the default [`ReportOptions`].
pub fn report(
    robot: &(dyn FlatRobot + Sync),
    model: &Model,
    motion: &MotionSpec,
    scenarios: &[Scenario],
    out: &Path,
) -> Result<Report, ReportError> {
    report_with(
        robot,
        model,
        motion,
        scenarios,
        &ReportOptions::default(),
        out,
    )
}

/// [`report`] with the given options.
pub fn report_with(
    robot: &(dyn FlatRobot + Sync),
    model: &Model,
    motion: &MotionSpec,
    scenarios: &[Scenario],
    options: &ReportOptions,
    out: &Path,
) -> Result<Report, ReportError> {
    let name = model.robot.name.clone();
    // Only motions the arm can make: a law too fast for the motors or the springs runs at its
    // own shortest time that fits them.
    let ranges = (
        &model.robot.motor_limits[..],
        &model.robot.max_deflection[..],
    );
    let scenarios = &executable(robot, &name, motion, scenarios, ranges)?;
    let runs = runs::run(robot, &name, motion, scenarios)?;
    let mut figures = paper::figures(robot, &name, motion, &runs)?;
    if !motion.motion.via.is_empty() {
        figures.push(via_figure(robot, &name, motion, scenarios)?);
    }
    let mut sensitivity = None;
    if let Some(opts) = &options.sensitivity {
        let s = sensitivity::Sensitivity::compute(robot, &name, motion, &runs, opts)?;
        figures.extend(sensitivity::figures(&name, motion, &s)?);
        sensitivity = Some(s);
    }
    let mut recommended = if options.recommend {
        recommended(robot, model, motion)
    } else {
        None
    };
    if let (true, Some(rec)) = (options.race, recommended.as_mut())
        && let Some((rows, chart)) = race(robot, model, motion)?
    {
        rec.race = rows;
        figures.push(("race".into(), chart));
    }
    let dir = out.join(&name);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Io { path, source }
    };
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let mut svgs = Vec::new();
    for (file, f) in &figures {
        let p = dir.join(format!("{file}.svg"));
        crate::io::write_atomic(&p, f.svg.as_bytes())?;
        svgs.push(p);
    }
    let plots = figures.into_iter().map(|(_, f)| f).collect();
    let amplified = amplified(robot, motion, &runs);
    let mut sheet = sheet::sheet(robot, model, motion, &runs, sensitivity.as_ref(), plots);
    sheet.recommended = recommended;
    sheet.warnings = amplified
        .iter()
        .map(|(label, a)| format!("{label}: {a}."))
        .collect();
    let html = dir.join("datasheet.html");
    let text = datasheet::render(&sheet)?;
    crate::io::write_atomic(&html, text.as_bytes())?;
    let rows = runs.into_iter().map(|(s, o)| (s, o.metrics)).collect();
    let limited = model.robot.motor_limits.iter().any(|l| l.is_limited())
        || model.robot.max_deflection.iter().any(Option::is_some);
    Ok(Report {
        name,
        rows,
        html,
        svgs,
        limited,
        amplified,
    })
}

/// The runs of the laws on the damped flat output whose error the amplification check puts
/// down to the integrator (the paper's truncated laws leave errors of their own, and checking
/// them would cost a second run each on any arm). A check run that fails gives no verdict: the
/// report's own runs succeeded.
fn amplified(
    robot: &(dyn FlatRobot + Sync),
    motion: &MotionSpec,
    runs: &[runs::Run],
) -> Vec<(String, flatarm::experiments::amplification::Amplification)> {
    runs.iter()
        .filter(|(s, _)| !s.law.plans_y1())
        .filter_map(|(s, outcome)| {
            let job = runs::job_of(motion, s);
            let verdict = flatarm::experiments::amplification::check_run(robot, &job, outcome);
            verdict.ok().flatten().map(|a| (s.label(), a))
        })
        .collect()
}

/// The fastest motion that settles within the robot file's `settle` tolerance under its
/// `uncertainty`, within its limits and ranges, in torque mode (`None` without a tolerance).
fn recommended(
    robot: &(dyn FlatRobot + Sync),
    model: &Model,
    motion: &MotionSpec,
) -> Option<crate::datasheet::Recommended> {
    let r = &model.robot;
    let requirement = flatarm::experiments::best::Requirement {
        limits: r.motor_limits.clone(),
        max_deflection: r.max_deflection.clone(),
        uncertainty: r.uncertainty.clone(),
        settle: r.settle?,
        mode: Mode::Torque,
    };
    let job = motion.job(Law::Exact);
    let progress = flatarm::experiments::sweep::no_progress;
    Some(
        match flatarm::experiments::best::choose(robot, &job, &requirement, &progress) {
            Ok(choice) => crate::datasheet::Recommended {
                requirement: crate::render::choice::requirement_text(&requirement),
                rows: crate::render::choice::rows(&requirement, &choice.candidates),
                verdict: crate::render::choice::verdict(&choice),
                race: Vec::new(),
            },
            Err(e) => crate::datasheet::Recommended {
                requirement: crate::render::choice::requirement_text(&requirement),
                rows: match &e {
                    flatarm::experiments::best::BestError::CannotMeet { candidates, .. } => {
                        crate::render::choice::rows(&requirement, candidates)
                    }
                    _ => Vec::new(),
                },
                verdict: e.to_string(),
                race: Vec::new(),
            },
        },
    )
}

/// The race to the robot file's `settle` tolerance, torque mode: its rows (method, total time,
/// peak torque) fastest first, and its bar chart. `None` when the file has no tolerance; a race
/// that cannot run leaves it out (the recommended motion says why).
#[allow(clippy::type_complexity)]
fn race(
    robot: &(dyn FlatRobot + Sync),
    model: &Model,
    motion: &MotionSpec,
) -> Result<Option<(Vec<(String, Vec<String>)>, Figure)>, ReportError> {
    let r = &model.robot;
    let Some(settle) = r.settle else {
        return Ok(None);
    };
    let requirement = flatarm::experiments::best::Requirement {
        limits: r.motor_limits.clone(),
        max_deflection: r.max_deflection.clone(),
        uncertainty: r.uncertainty.clone(),
        settle,
        mode: Mode::Torque,
    };
    let progress = flatarm::experiments::sweep::no_progress;
    let Ok(race) = flatarm::experiments::best::race::race(
        robot,
        &motion.job(Law::Exact),
        &requirement,
        &progress,
    ) else {
        return Ok(None);
    };
    let title = format!("{}: time to settle within spec, torque mode", r.name);
    let bars = crate::render::choice::race_bars(&race, &title);
    let svg = plot::bars_svg(&bars, plot::DEFAULT_WIDTH, plot::DEFAULT_HEIGHT + 200).map_err(
        |source| ReportError::Plot {
            title: title.clone(),
            source,
        },
    )?;
    let caption = format!(
        "Each method's shortest total time that {}, within the motor limits, fastest first; the \
         fastest flat motion and the fastest shaped one are darker.",
        crate::render::choice::requirement_text(&requirement)
    );
    let rows = bars
        .bars
        .iter()
        .map(|(label, t)| {
            let t = t.map_or("never".to_string(), |t| format!("{t:.4} s"));
            (label.clone(), vec![t])
        })
        .collect();
    Ok(Some((
        rows,
        Figure {
            title,
            caption,
            svg,
        },
    )))
}

/// One warning line per amplified run of `reports`, for the command line.
pub fn amplification_warnings(reports: &[Report]) -> String {
    let mut s = String::new();
    for r in reports {
        for (label, a) in &r.amplified {
            s.push_str(&format!(
                "warning: {}, {label}: {a} (flatarm simulate --servo KP,KD)\n",
                r.name
            ));
        }
    }
    s
}

/// The planned end-effector path through the via points, under the exact law if a scenario has
/// it (the default law), else the first scenario's.
fn via_figure(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    scenarios: &[Scenario],
) -> Result<(String, Figure), ReportError> {
    let exact = Scenario::new(
        Law::Exact,
        Law::Exact.default_degree(robot.spec().passive_count()),
    );
    let scenario = (scenarios.iter().find(|s| s.law == Law::Exact))
        .or(scenarios.first())
        .cloned()
        .unwrap_or(exact);
    let job = runs::job_of(motion, &scenario);
    let planned = job.motion(robot).map_err(|source| ReportError::Job {
        robot: name.to_string(),
        scenario: scenario.label(),
        source: Box::new(source),
    })?;
    let plot = crate::via::via_path(&planned, 400);
    let caption = format!(
        "The end effector's path as {} plans it, through {} via point{} ({}); crosses mark the \
         start, each via point's configuration and the end.",
        scenario.label(),
        motion.motion.via.len(),
        if motion.motion.via.len() == 1 {
            ""
        } else {
            "s"
        },
        motion.motion.via_kind.name()
    );
    Ok(("via_path".to_string(), figure(&plot, &caption)?))
}

/// A plot as a datasheet figure with its caption.
fn figure(p: &Plot, caption: &str) -> Result<Figure, ReportError> {
    let svg = plot::to_svg(p, plot::DEFAULT_WIDTH, plot::DEFAULT_HEIGHT).map_err(|source| {
        ReportError::Plot {
            title: p.title.clone(),
            source,
        }
    })?;
    Ok(Figure {
        title: p.title.clone(),
        caption: caption.to_string(),
        svg,
    })
}

/// The summary table the main job prints: per robot and law, the passive joint's residual, the
/// end effector's residual and the peak torque.
pub fn summary(reports: &[Report]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<54} {:>9} {:>14} {:>11} {:>13} {:>12}  within limits",
        "robot", "law", "t_f (s)", "passive (deg)", "freq (Hz)", "tip res. (mm)", "peak (N m)",
    );
    for r in reports {
        for (sc, m) in &r.rows {
            let p = m.passive.first();
            let within = match (sc.slowed_to, r.limited) {
                (None, false) => "no limits given",
                (None, true) => "yes",
                (Some(_), _) => "yes, slowed: the motion's time is too short",
            };
            let law = Scenario {
                slowed_to: None,
                ..sc.clone()
            };
            let _ = writeln!(
                s,
                "{:<16} {:<54} {:>9.4} {:>14.5} {:>11} {:>13.4} {:>12.5}  {within}",
                r.name,
                law.label(),
                m.tf,
                p.map_or(0.0, |p| p.max_deviation.to_degrees()),
                p.and_then(|p| p.frequency_hz)
                    .map_or("-".to_string(), |f| format!("{f:.4}")),
                m.tip_residual_mm,
                m.peak_torque.iter().copied().fold(0.0, f64::max)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::{Report, amplification_warnings};
    use flatarm::experiments::amplification::Amplification;
    use std::path::PathBuf;

    /// One line per amplified run, naming the robot and the scenario and asking for a servo;
    /// nothing for a report without.
    #[test]
    fn amplified_runs_are_warned_about_one_line_each() {
        let report = |amplified| Report {
            name: "arm".into(),
            rows: Vec::new(),
            html: PathBuf::new(),
            svgs: Vec::new(),
            limited: false,
            amplified,
        };
        let a = Amplification {
            rtol: [1e-10, 1e-8],
            error: 1.0,
            divergence: 2.0,
        };
        let text = amplification_warnings(&[
            report(Vec::new()),
            report(vec![("exact".into(), a), ("robust R = 2".into(), a)]),
        ]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert!(lines[0].starts_with("warning: arm, exact: this open-loop motion"));
        assert!(lines[1].starts_with("warning: arm, robust R = 2:"));
        assert!(
            lines
                .iter()
                .all(|l| l.contains("114.5916 deg") && l.contains("--servo"))
        );
        assert_eq!(amplification_warnings(&[report(Vec::new())]), "");
    }
}
