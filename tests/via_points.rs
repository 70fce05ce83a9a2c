//! Motions through via points, judged by the full nonlinear simulation (`flatarm::experiments::job::run`): the
//! flat outputs pass every via point at its time, the passive joints are deflected there when
//! passing through and at rest when stopping, and after the last point the residual vibration is
//! what a single rest-to-rest motion leaves (the exact law: next to nothing).

use flatarm::FlatRobot;
use flatarm::experiments::job::{self, Job};
use flatarm::motion::laws::Law;
use flatarm::motion::plan::{ViaKind, Waypoint};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|d| d.to_radians()).collect()
}

fn via(angles: &[f64], time: f64) -> Waypoint {
    Waypoint {
        angles: deg(angles),
        time,
    }
}

/// Simulates `job` and returns (largest |q_n| after t_f, |q_n| at each via time, the largest
/// miss of y1 = th_n at the via times), in degrees.
fn run(robot: &dyn FlatRobot, job: &Job) -> (f64, Vec<f64>, f64) {
    let out = job::run(robot, job).unwrap();
    let n = robot.spec().dof();
    let at = |t: f64| {
        out.trajectory
            .samples
            .iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .unwrap()
    };
    let mut deflection = Vec::new();
    let mut miss: f64 = 0.0;
    for w in &job.via {
        let s = at(w.time);
        assert!(
            (s.t - w.time).abs() < 1e-9,
            "no output sample at {}",
            w.time
        );
        deflection.push(s.q[n - 1].abs().to_degrees());
        let y1: f64 = s.q.iter().sum();
        let want: f64 = w.angles.iter().sum();
        miss = miss.max((y1 - want).abs().to_degrees());
    }
    (
        out.metrics.passive[0].max_deviation.to_degrees(),
        deflection,
        miss,
    )
}

#[test]
fn via_points_on_the_paper_2dof_and_4dof() {
    let two = (
        &robots::Paper2dof as &dyn FlatRobot,
        Job::new(deg(&[0.0, 0.0]), deg(&[180.0, 0.0]), 1.2, Law::Exact),
        vec![via(&[60.0, 0.0], 0.4), via(&[150.0, 0.0], 0.8)],
    );
    let four = (
        &robots::Paper4dof as &dyn FlatRobot,
        Job::new(
            deg(&[-20.0, -20.0, -20.0, 0.0]),
            deg(&[185.0, 35.0, 20.0, 0.0]),
            1.0,
            Law::Exact,
        ),
        vec![via(&[90.0, 10.0, 0.0, 0.0], 0.5)],
    );
    for (robot, single, points) in [two, four] {
        let name = robot.spec().name;
        let (alone, _, _) = run(robot, &single);
        for kind in [ViaKind::PassThrough, ViaKind::StopAndGo] {
            let mut job = single.clone();
            job.via = points.clone();
            job.via_kind = kind;
            let (residual, deflection, miss) = run(robot, &job);
            eprintln!(
                "{name} {}: residual {residual:.2e} deg (single motion {alone:.2e}), passive \
                 joint at the via points {deflection:.3?} deg, y1 misses by {miss:.1e} deg",
                kind.name()
            );
            // The flat output passes every via point.
            assert!(miss < 1e-3, "{miss}");
            // After the last point, no more than a single motion leaves (both at noise level).
            assert!(
                residual < 1e-3 && residual < 10.0 * alone.max(1e-5),
                "{residual}"
            );
            match kind {
                ViaKind::PassThrough => assert!(deflection.iter().all(|&d| d > 0.1)),
                ViaKind::StopAndGo => assert!(deflection.iter().all(|&d| d < 1e-3)),
            }
        }
    }
}

#[test]
fn the_first_order_law_leaves_what_a_single_motion_leaves() {
    // The paper's truncated law is not exact: its residual after the last via point is of the
    // size of a single motion's, set by the last segment's motion.
    let robot = robots::Paper2dof;
    let mut job = Job::new(deg(&[0.0, 0.0]), deg(&[180.0, 0.0]), 1.2, Law::FirstOrder);
    let (alone, _, _) = run(&robot, &job);
    job.via = vec![via(&[90.0, 0.0], 0.6)];
    let (residual, _, _) = run(&robot, &job);
    eprintln!("first-order: residual {residual:.3} deg, single motion {alone:.3} deg");
    assert!(
        residual < 3.0 * alone && residual > alone / 3.0,
        "{residual} vs {alone}"
    );
}
