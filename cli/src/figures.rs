//! Reports: for one robot and one rest-to-rest motion, every torque law planned and simulated,
//! the paper's kinds of figures as SVG (end-effector paths with the rigid reference and a zoom on
//! the end of the motion, joint rotations, motor torques, the passive joint's residual
//! oscillation), and a self-contained HTML datasheet.

use crate::datasheet::{
    self, BalanceRow, Constant, Datasheet, Equation, Figure, LinkRow, PassiveRow, VibrationRow,
};
use crate::dynamic::DynamicRobot;
use crate::plot::{self, Plot, Series};
use flatarm::FlatRobot;
use flatarm::job::{self, Job, Metrics, Outcome};
use flatarm::laws::{self, Law};
use flatarm::plan::Plan;
use std::path::{Path, PathBuf};

/// One torque law at one `y1` degree.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The law.
    pub law: Law,
    /// Degree of `y1`.
    pub degree: usize,
}

impl Scenario {
    /// A legend label, e.g. `first-order friction compensation, y1 degree 11`.
    pub fn label(&self) -> String {
        format!("{}, y1 degree {}", self.law, self.degree)
    }
}

/// The paper's scenarios for a robot with `p` passive joints: frictionless at the least degree
/// and two more, first-order friction compensation, and the exact law.
pub fn default_scenarios(p: usize) -> Vec<Scenario> {
    let f = Law::Frictionless.min_degree(p);
    vec![
        Scenario {
            law: Law::Frictionless,
            degree: f,
        },
        Scenario {
            law: Law::Frictionless,
            degree: f + 2,
        },
        Scenario {
            law: Law::FirstOrder,
            degree: Law::FirstOrder.min_degree(p),
        },
        Scenario {
            law: Law::Exact,
            degree: job::default_degree(Law::Exact, p),
        },
    ]
}

/// A motion to report on, in degrees and seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionSpec {
    /// Start joint angles, degrees.
    pub from_deg: Vec<f64>,
    /// End joint angles, degrees.
    pub to_deg: Vec<f64>,
    /// Motion time, s.
    pub time: f64,
    /// How long to watch after `t_f`, s.
    pub window: f64,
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
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|d| d.to_radians()).collect()
}

/// Plans and simulates every scenario and writes `out/<name>/` (SVGs and `datasheet.html`).
pub fn report(
    robot: &DynamicRobot,
    motion: &MotionSpec,
    scenarios: &[Scenario],
    out: &Path,
) -> Result<Report, String> {
    let spec = robot.spec();
    let model = robot.model();
    let name = model.robot.name.clone();
    let (n, m) = (spec.dof(), spec.motors());
    for (what, v) in [("from", &motion.from_deg), ("to", &motion.to_deg)] {
        if v.len() != n {
            return Err(format!(
                "--{what} needs {n} joint angles in degrees for {name} (got {})",
                v.len()
            ));
        }
    }
    let (start, end) = (deg(&motion.from_deg), deg(&motion.to_deg));
    let mut runs: Vec<(Scenario, Outcome)> = Vec::new();
    for s in scenarios {
        let mut j = Job::new(start.clone(), end.clone(), motion.time, s.law);
        j.degree = Some(s.degree);
        j.window = motion.window;
        let o = job::run(robot, &j).map_err(|e| format!("{name}, {}: {e}", s.label()))?;
        runs.push((s.clone(), o));
    }
    let dir = out.join(&name);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let tf = motion.time;
    let mut figures: Vec<(String, Figure)> = Vec::new();
    let times = |o: &Outcome| {
        o.trajectory
            .samples
            .iter()
            .map(|s| s.t)
            .collect::<Vec<f64>>()
    };
    let tips = |o: &Outcome| {
        o.trajectory
            .samples
            .iter()
            .map(|s| robot.tip(&s.q))
            .collect::<Vec<[f64; 2]>>()
    };

    // End-effector paths, with the rigid reference (passive joints locked at 0 along the plan):
    // for the 2-DOF, the paper's 1-DOF link of length a1 + a2.
    let plan = Plan::new(
        &start,
        &end,
        spec.passive_count(),
        tf,
        scenarios.first().map_or(9, |s| s.degree),
    )
    .map_err(|e| e.to_string())?;
    let rigid: Vec<[f64; 2]> = (0..=400)
        .map(|i| {
            let t = tf * i as f64 / 400.0;
            let prox = plan.proximal_at(t);
            let y1 = plan.y1_at(t, 0)[0];
            let mut q = vec![0.0; n];
            let mut acc = 0.0;
            for (k, p) in prox.iter().enumerate() {
                q[k] = p[0];
                acc += p[0];
            }
            q[m - 1] = y1 - acc;
            robot.tip(&q)
        })
        .collect();
    let mut path = Plot::new(
        format!("{name}: end-effector path in the x-y plane"),
        "x (m)",
        "y (m)",
    )
    .with_equal_aspect();
    // The laws first, so that each keeps its colour in every plot; the reference last.
    for (s, o) in &runs {
        let tp = tips(o);
        path = path.with_series(Series::new(
            s.label(),
            tp.iter().map(|p| p[0]).collect(),
            tp.iter().map(|p| p[1]).collect(),
        ));
    }
    path = path.with_series(Series::new(
        "rigid reference (passive joints locked)",
        rigid.iter().map(|p| p[0]).collect(),
        rigid.iter().map(|p| p[1]).collect(),
    ));
    figures.push(("tip_path".into(), figure(&path, "The end-effector path of each law from rest to rest, and the path of the same motion with the passive joints locked (the paper's Figs. 3 to 5 and 8).")?));
    // Zoom on the end of the motion.
    let target = robot.tip(&end);
    let worst = runs
        .iter()
        .map(|(_, o)| o.metrics.tip_residual_mm.max(o.metrics.tip_error_mm))
        .fold(0.5, f64::max);
    let half = (1.5 * worst * 1e-3).min(0.05);
    let mut zoom = Plot::new(
        format!("{name}: end of the motion (zoom)"),
        "x (m)",
        "y (m)",
    )
    .with_equal_aspect()
    .with_ranges(
        Some((target[0] - half, target[0] + half)),
        Some((target[1] - half, target[1] + half)),
    );
    for (s, o) in &runs {
        let tp = tips(o);
        let t = times(o);
        let from = t.iter().position(|&ti| ti >= 0.8 * tf).unwrap_or(0);
        zoom = zoom.with_series(Series::new(
            s.label(),
            tp[from..].iter().map(|p| p[0]).collect(),
            tp[from..].iter().map(|p| p[1]).collect(),
        ));
    }
    figures.push(("tip_zoom".into(), figure(&zoom, &format!("Zoom on the target, ±{:.1} mm, from 0.8 t_f to the end of the simulation: the residual vibration of the end effector.", half * 1e3))?));
    // Joint rotations.
    for k in 0..n {
        let kind = if k >= m { "passive" } else { "motor" };
        let mut pl = Plot::new(
            format!("{name}: joint {} ({kind})", k + 1),
            "t (s)",
            format!("q{} (deg)", k + 1),
        );
        for (s, o) in &runs {
            pl = pl.with_series(Series::new(
                s.label(),
                times(o),
                o.trajectory
                    .samples
                    .iter()
                    .map(|x| x.q[k].to_degrees())
                    .collect(),
            ));
        }
        figures.push((
            format!("joint_q{}", k + 1),
            figure(
                &pl,
                &format!(
                    "Simulated rotation of joint {} under each law (the paper's Figs. 6 and 7).",
                    k + 1
                ),
            )?,
        ));
    }
    // Motor torques.
    for k in 0..m {
        let mut pl = Plot::new(
            format!("{name}: motor {} torque", k + 1),
            "t (s)",
            format!("tau{} (N m)", k + 1),
        );
        for (s, o) in &runs {
            let t = times(o);
            let end_t = o.metrics.torque_end.max(tf) * 1.05;
            let last = t.iter().position(|&ti| ti > end_t).unwrap_or(t.len());
            pl = pl.with_series(Series::new(
                s.label(),
                t[..last].to_vec(),
                o.trajectory.samples[..last]
                    .iter()
                    .map(|x| x.tau[k])
                    .collect(),
            ));
        }
        figures.push((
            format!("torque_{}", k + 1),
            figure(
                &pl,
                &format!("Open-loop torque of motor {} for each law.", k + 1),
            )?,
        ));
    }
    // Residual oscillation of the passive joints after t_f.
    for k in m..n {
        let mut pl = Plot::new(
            format!("{name}: passive joint {} after t_f", k + 1),
            "t (s)",
            format!("q{} (deg)", k + 1),
        );
        for (s, o) in &runs {
            let t = times(o);
            let from = t.iter().position(|&ti| ti >= tf).unwrap_or(0);
            pl = pl.with_series(Series::new(
                s.label(),
                t[from..].to_vec(),
                o.trajectory.samples[from..]
                    .iter()
                    .map(|x| x.q[k].to_degrees())
                    .collect(),
            ));
        }
        figures.push((format!("residual_q{}", k + 1), figure(&pl, &format!("Residual oscillation of passive joint {} after the motion ends at t_f = {tf} s.", k + 1))?));
    }
    let mut svgs = Vec::new();
    for (file, f) in &figures {
        let p = dir.join(format!("{file}.svg"));
        std::fs::write(&p, &f.svg).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        svgs.push(p);
    }
    let sheet = sheet(
        robot,
        motion,
        &runs,
        figures.into_iter().map(|(_, f)| f).collect(),
    )?;
    let html = dir.join("datasheet.html");
    let text = datasheet::render(&sheet).map_err(|e| e.to_string())?;
    std::fs::write(&html, text).map_err(|e| format!("cannot write {}: {e}", html.display()))?;
    let rows = runs.into_iter().map(|(s, o)| (s, o.metrics)).collect();
    Ok(Report {
        name,
        rows,
        html,
        svgs,
    })
}

fn figure(p: &Plot, caption: &str) -> Result<Figure, String> {
    let svg = plot::to_svg(p, plot::DEFAULT_WIDTH, plot::DEFAULT_HEIGHT)
        .map_err(|e| format!("{}: {e}", p.title))?;
    Ok(Figure {
        title: p.title.clone(),
        caption: caption.to_string(),
        svg,
    })
}

fn sheet(
    robot: &DynamicRobot,
    motion: &MotionSpec,
    runs: &[(Scenario, Outcome)],
    plots: Vec<Figure>,
) -> Result<Datasheet, String> {
    let model = robot.model();
    let r = &model.robot;
    let spec = robot.spec();
    let m0 = spec.motors();
    let mut constants: Vec<Constant> = model
        .tail_inertias
        .iter()
        .enumerate()
        .map(|(i, v)| Constant {
            name: format!("I*_{}", m0 + i),
            value: *v,
            unit: "kg m^2".into(),
            note: "tail inertia (paper eq. 2)".into(),
        })
        .collect();
    if let Some(w) = model.natural_frequency {
        constants.push(Constant {
            name: "w_n".into(),
            value: w / std::f64::consts::TAU,
            unit: "Hz".into(),
            note: format!("natural frequency, paper eq. 19 ({w:.6} rad/s)"),
        });
    }
    if let Ok(ws) = laws::tail_natural_frequencies(&spec) {
        for (i, w) in ws.iter().enumerate() {
            constants.push(Constant {
                name: format!("f_{}", i + 1),
                value: w / std::f64::consts::TAU,
                unit: "Hz".into(),
                note: "tail natural frequency, from its linear model (eigenvalues)".into(),
            });
        }
    }
    for (k, j) in model.props.iter().map(|p| p.inertia).enumerate() {
        constants.push(Constant {
            name: format!("J_{}", k + 1),
            value: j,
            unit: "kg m^2".into(),
            note: "link inertia about its joint, distal mass lumped".into(),
        });
    }
    let equations = crate::report::formulas(model)
        .into_iter()
        .map(|(lhs, rhs)| Equation { lhs, rhs })
        .collect();
    let vibration = runs
        .iter()
        .map(|(s, o)| {
            let mt = &o.metrics;
            let p0 = mt.passive.first();
            VibrationRow {
                law: s.label(),
                passive_pp_deg: p0.map_or(0.0, |p| p.peak_to_peak.to_degrees()),
                passive_max_deg: p0.map_or(0.0, |p| p.max_deviation.to_degrees()),
                frequency_hz: p0.and_then(|p| p.frequency_hz),
                tip_error_mm: mt.tip_error_mm,
                tip_residual_mm: mt.tip_residual_mm,
                settle_time_s: mt.settle_time,
                peak_torque: mt.peak_torque.iter().copied().fold(0.0, f64::max),
                rms_torque: mt.rms_torque.iter().copied().fold(0.0, f64::max),
            }
        })
        .collect();
    let plane = match r.plane {
        flatarm_codegen::model::Plane::Horizontal => "horizontal plane".to_string(),
        flatarm_codegen::model::Plane::Vertical => {
            format!("vertical plane, g = {} m/s^2", r.gravity)
        }
    };
    Ok(Datasheet {
        name: r.name.clone(),
        file: r.file.clone(),
        description: r.description.clone(),
        plane,
        links: spec
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| LinkRow {
                index: i + 1,
                mass: l.mass,
                inertia: l.inertia,
                length: l.length,
                com: l.com,
                counterweight_mass: l.counterweight_mass,
                counterweight_distance: l.counterweight_distance,
            })
            .collect(),
        passive: r
            .passive
            .iter()
            .enumerate()
            .map(|(i, p)| PassiveRow {
                joint: r.passive_joint(i),
                stiffness: p.stiffness,
                damping: p.damping,
            })
            .collect(),
        balance: model
            .balance
            .iter()
            .map(|b| BalanceRow {
                link: b.link + 1,
                static_moment: b.static_moment,
                offset_mm: b.offset * 1e3,
                required: b.required,
                balanced: b.balanced,
            })
            .collect(),
        constants,
        equations,
        motion: format!(
            "Rest to rest from q = {:?} deg to q = {:?} deg in t_f = {} s; each law's torques applied open loop to a simulation of \
             the full nonlinear model (adaptive Dormand-Prince, rtol 1e-10) with the spring and the viscous damper, watched \
             for {} s after t_f. Residuals are measured from t_f on.",
            motion.from_deg, motion.to_deg, motion.time, motion.window
        ),
        vibration,
        plots,
    })
}

/// The summary table the main job prints: per robot and law, the passive joint's residual, the
/// end effector's residual and the peak torque.
pub fn summary(reports: &[Report]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<54} {:>14} {:>11} {:>13} {:>12}",
        "robot", "law", "passive (deg)", "freq (Hz)", "tip res. (mm)", "peak (N m)"
    );
    for r in reports {
        for (sc, m) in &r.rows {
            let p = m.passive.first();
            let _ = writeln!(
                s,
                "{:<16} {:<54} {:>14.5} {:>11} {:>13.4} {:>12.5}",
                r.name,
                sc.label(),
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
