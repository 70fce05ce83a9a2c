//! The path of a motion through its via points: the end effector in the plane as the law plans
//! it, with a cross at each via point's configuration (its flat outputs) and at both ends.

use crate::plot::{Plot, Series};
use flatarm::FlatRobot;
use flatarm::motion::laws::Motion;

/// A cross of half-width `d` at `(x, y)`, drawn as one polyline.
fn cross(label: String, x: f64, y: f64, d: f64) -> Series {
    Series::new(
        label,
        vec![x - d, x + d, x, x - d, x + d],
        vec![y - d, y + d, y, y + d, y - d],
    )
}

/// The planned end-effector path (mm) of `motion` over `[0, t_f]` from `samples` joint states,
/// with the via points' configurations marked. Passing through, the end effector misses a via
/// point's tip by what the passive joints' deflection turns the last links: the flat outputs
/// (the proximal joints and the last link's angle) pass it exactly.
pub fn via_path<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>, samples: usize) -> Plot {
    let robot = motion.robot();
    let plan = motion.plan();
    let tf = plan.duration();
    let samples = samples.max(2);
    let (mut x, mut y) = (
        Vec::with_capacity(samples + 1),
        Vec::with_capacity(samples + 1),
    );
    for i in 0..=samples {
        let q = motion.joint_state(tf * i as f64 / samples as f64).q;
        let [px, py] = robot.tip(&q);
        x.push(px * 1e3);
        y.push(py * 1e3);
    }
    let reach: f64 = robot.spec().links.iter().map(|l| l.length).sum::<f64>() * 1e3;
    let d = 0.02 * reach;
    let title = format!(
        "{}: end-effector path, {} via point{} ({})",
        robot.spec().name,
        plan.waypoints().len(),
        if plan.waypoints().len() == 1 { "" } else { "s" },
        plan.via_kind().name()
    );
    let mut plot = Plot::new(title, "x (mm)", "y (mm)")
        .with_equal_aspect()
        .with_series(Series::new(format!("{} law", motion.law()), x, y));
    let marks = std::iter::once(("start".to_string(), plan.start()))
        .chain(plan.waypoints().iter().enumerate().map(|(i, w)| {
            (
                format!("via point {} at {:.3} s", i + 1, w.time),
                w.angles.as_slice(),
            )
        }))
        .chain(std::iter::once(("end".to_string(), plan.end())));
    for (label, q) in marks {
        let [px, py] = robot.tip(q);
        plot = plot.with_series(cross(label, px * 1e3, py * 1e3, d));
    }
    plot
}
