//! The paper's kinds of figures for every scenario: the end-effector path with the rigid
//! reference (Figs. 3 to 5 and 8), a zoom on its end, the joint rotations (Figs. 6 and 7), the
//! motor torques and the passive joints' residual oscillation after `t_f`. Series `i` is
//! scenario `i` in every plot, so each law keeps its colour.

use super::runs::Run;
use super::{MotionSpec, ReportError, figure};
use crate::datasheet::Figure;
use crate::motion::radians;
use crate::plot::{Plot, Series};
use flatarm::FlatRobot;
use flatarm::experiments::job::Outcome;
use flatarm::motion::plan::Plan;

/// A named figure: its file stem and the figure.
pub(super) type Named = (String, Figure);

/// Every figure of the paper's kinds, in datasheet order.
pub(super) fn figures(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    runs: &[Run],
) -> Result<Vec<Named>, ReportError> {
    let mut out = vec![
        tip_path(robot, name, motion, runs)?,
        tip_zoom(robot, name, motion, runs)?,
    ];
    out.extend(joints(robot, name, runs)?);
    out.extend(torques(robot, name, runs)?);
    out.extend(residuals(robot, name, motion, runs)?);
    Ok(out)
}

fn times(o: &Outcome) -> Vec<f64> {
    o.trajectory.samples.iter().map(|s| s.t).collect()
}

fn tips(robot: &(dyn FlatRobot + Sync), o: &Outcome) -> Vec<[f64; 2]> {
    o.trajectory
        .samples
        .iter()
        .map(|s| robot.tip(&s.q))
        .collect()
}

/// The end-effector paths, with the rigid reference (passive joints locked at 0 along the plan):
/// for the 2-DOF, the paper's 1-DOF link of length a1 + a2.
fn tip_path(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    runs: &[Run],
) -> Result<Named, ReportError> {
    let spec = robot.spec();
    let (n, m) = (spec.dof(), spec.motors());
    let (start, end, tf) = (
        radians(&motion.motion.from),
        radians(&motion.motion.to),
        motion.time(),
    );
    let degree = runs.first().map_or(9, |(s, _)| s.degree);
    let plan = Plan::new(&start, &end, spec.passive_count(), tf, degree).map_err(|source| {
        ReportError::Plan {
            robot: name.to_string(),
            source,
        }
    })?;
    let rigid: Vec<[f64; 2]> = (0..=400)
        .map(|i| {
            let t = tf * i as f64 / 400.0;
            let mut q = vec![0.0; n];
            let mut acc = 0.0;
            for (k, p) in plan.proximal_at(t).iter().enumerate() {
                q[k] = p[0];
                acc += p[0];
            }
            q[m - 1] = plan.y1_at(t, 0)[0] - acc;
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
    for (s, o) in runs {
        let tp = tips(robot, o);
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
    let caption = "The end-effector path of each law from rest to rest, and the path of the same \
                   motion with the passive joints locked (the paper's Figs. 3 to 5 and 8).";
    Ok(("tip_path".into(), figure(&path, caption)?))
}

/// A zoom on the target from 0.8 `t_f` on: the end effector's residual vibration.
fn tip_zoom(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    runs: &[Run],
) -> Result<Named, ReportError> {
    let target = robot.tip(&radians(&motion.motion.to));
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
    for (s, o) in runs {
        let tp = tips(robot, o);
        let from = times(o)
            .iter()
            .position(|&ti| ti >= 0.8 * o.metrics.tf)
            .unwrap_or(0);
        zoom = zoom.with_series(Series::new(
            s.label(),
            tp[from..].iter().map(|p| p[0]).collect(),
            tp[from..].iter().map(|p| p[1]).collect(),
        ));
    }
    let caption = format!(
        "Zoom on the target, ±{:.1} mm, from 0.8 t_f to the end of the simulation: the residual \
         vibration of the end effector.",
        half * 1e3
    );
    Ok(("tip_zoom".into(), figure(&zoom, &caption)?))
}

/// The simulated rotation of every joint.
fn joints(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    runs: &[Run],
) -> Result<Vec<Named>, ReportError> {
    let spec = robot.spec();
    (0..spec.dof())
        .map(|k| {
            let kind = if k >= spec.motors() {
                "passive"
            } else {
                "motor"
            };
            let mut pl = Plot::new(
                format!("{name}: joint {} ({kind})", k + 1),
                "t (s)",
                format!("q{} (deg)", k + 1),
            );
            for (s, o) in runs {
                let q = o.trajectory.samples.iter().map(|x| x.q[k].to_degrees());
                pl = pl.with_series(Series::new(s.label(), times(o), q.collect()));
            }
            let caption = format!(
                "Simulated rotation of joint {} under each law (the paper's Figs. 6 and 7).",
                k + 1
            );
            Ok((format!("joint_q{}", k + 1), figure(&pl, &caption)?))
        })
        .collect()
}

/// The open-loop torque of every motor, up to a little after the torque ends.
fn torques(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    runs: &[Run],
) -> Result<Vec<Named>, ReportError> {
    (0..robot.spec().motors())
        .map(|k| {
            let mut pl = Plot::new(
                format!("{name}: motor {} torque", k + 1),
                "t (s)",
                format!("tau{} (N m)", k + 1),
            );
            for (s, o) in runs {
                let t = times(o);
                let end_t = o.metrics.torque_end.max(o.metrics.tf) * 1.05;
                let last = t.iter().position(|&ti| ti > end_t).unwrap_or(t.len());
                let tau = o.trajectory.samples[..last].iter().map(|x| x.tau[k]);
                pl = pl.with_series(Series::new(s.label(), t[..last].to_vec(), tau.collect()));
            }
            let caption = format!("Open-loop torque of motor {} for each law.", k + 1);
            Ok((format!("torque_{}", k + 1), figure(&pl, &caption)?))
        })
        .collect()
}

/// The residual oscillation of every passive joint after `t_f`.
fn residuals(
    robot: &(dyn FlatRobot + Sync),
    name: &str,
    motion: &MotionSpec,
    runs: &[Run],
) -> Result<Vec<Named>, ReportError> {
    let spec = robot.spec();
    let tf = motion.time();
    (spec.motors()..spec.dof())
        .map(|k| {
            let mut pl = Plot::new(
                format!("{name}: passive joint {} after t_f", k + 1),
                "t (s)",
                format!("q{} (deg)", k + 1),
            );
            for (s, o) in runs {
                let t = times(o);
                let from = t.iter().position(|&ti| ti >= o.metrics.tf).unwrap_or(0);
                let q = o.trajectory.samples[from..]
                    .iter()
                    .map(|x| x.q[k].to_degrees());
                pl = pl.with_series(Series::new(s.label(), t[from..].to_vec(), q.collect()));
            }
            let caption = format!(
                "Residual oscillation of passive joint {} after the motion ends at t_f = {tf} s \
                 (a law slowed to fit the arm's limits ends at its own t_f, in its label).",
                k + 1
            );
            Ok((format!("residual_q{}", k + 1), figure(&pl, &caption)?))
        })
        .collect()
}
