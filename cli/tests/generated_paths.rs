//! The product runs what the user reviews: the main job drives the robots of `robots/` through
//! the code `flat_robot!` generated for them (`flatarm_cli::robots`). Here every compiled robot
//! is checked against the two run-time paths that share nothing with its emitted code but the
//! derivation: the torque laws derived numerically by the runtime (`Motion::numeric`, from the
//! robot's `Spec` alone), and the CLI's run-time model of the same YAML (expression tapes).
//! Every emitted law, p = 1 and p = 2 robots, horizontal and vertical.

use flatarm::FlatRobot;
use flatarm::motion::laws::{Law, Mode, Motion};
use flatarm::motion::plan::Plan;
use flatarm_cli::tape_robot::TapeRobot;

mod support;
use support::workspace;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(scale)
}

#[test]
fn every_robot_in_robots_is_compiled_in() {
    let mut files: Vec<String> = std::fs::read_dir(workspace().join("robots"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".yaml"))
        .collect();
    files.sort();
    let compiled: Vec<&str> = flatarm_cli::robots::ALL.iter().map(|(f, _)| *f).collect();
    assert_eq!(
        files, compiled,
        "add the new robot to cli/src/robots.rs so the main job runs its generated code"
    );
    let p: Vec<usize> = flatarm_cli::robots::ALL
        .iter()
        .map(|(_, r)| r.spec().passive_count())
        .collect();
    assert!(
        p.contains(&1) && p.contains(&2),
        "robots/ covers p = 1 and p = 2: {p:?}"
    );
}

/// A plan for `robot` under `law`: the YAML's reference motion, at the law's default degree.
fn plan(robot: &dyn FlatRobot, dynamic: &TapeRobot, law: Law) -> Plan {
    let m = dynamic
        .model()
        .robot
        .motion
        .clone()
        .expect("every robot has a motion");
    let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<_>>();
    let p = robot.spec().passive_count();
    Plan::new(
        &rad(&m.from_deg),
        &rad(&m.to_deg),
        p,
        m.time,
        law.default_degree(p),
    )
    .unwrap()
}

#[test]
fn generated_laws_equal_the_run_time_derivation() {
    let mut checked = 0;
    for (file, robot) in flatarm_cli::robots::ALL {
        let robot: &dyn FlatRobot = robot;
        let display = format!("robots/{file}");
        let dynamic = TapeRobot::load(&workspace().join(&display), &display).unwrap();
        let emitted = robot.emitted_laws().to_vec();
        assert!(emitted.contains(&Law::Exact) && emitted.contains(&Law::FirstOrder));
        // Every emitted law, and one the robot does not emit (which must fall back).
        let extra = [Law::Order(3), Law::robust(2, Mode::Position).unwrap()];
        for law in emitted.iter().copied().chain(extra) {
            let p = robot.spec().passive_count();
            if law.min_degree(p) + 2 > flatarm::motion::plan::MAX_DEGREE {
                continue;
            }
            let plan = plan(robot, &dynamic, law);
            let generated = Motion::new(robot, plan.clone(), law).unwrap();
            let numeric = Motion::numeric(robot, plan.clone(), law).unwrap();
            let tapes = Motion::new(&dynamic, plan.clone(), law).unwrap();
            assert_eq!(
                generated.uses_generated_code(),
                emitted.contains(&law),
                "{file} {law}"
            );
            assert!(!numeric.uses_generated_code());
            let tf = plan.duration();
            let scale = (0..=100)
                .flat_map(|i| numeric.torques(tf * i as f64 / 100.0))
                .fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..=100 {
                let t = tf * i as f64 / 100.0;
                for (a, b, c) in itertools(
                    &generated.torques(t),
                    &numeric.torques(t),
                    &tapes.torques(t),
                ) {
                    assert!(rel(a, b, scale) < 1e-12, "{file} {law} t {t}: {a} vs {b}");
                    assert!(
                        rel(c, b, scale) < 1e-12,
                        "{file} {law} t {t}: tape {c} vs {b}"
                    );
                }
                let (jg, jn) = (generated.joint_state(t), numeric.joint_state(t));
                for (a, b) in
                    jg.q.iter()
                        .chain(&jg.qd)
                        .chain(&jg.qdd)
                        .zip(jn.q.iter().chain(&jn.qd).chain(&jn.qdd))
                {
                    assert!(
                        rel(*a, *b, 1e-3) < 1e-12,
                        "{file} {law} t {t}: joints {a} vs {b}"
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} law-robot pairs");
}

fn itertools<'a>(
    a: &'a [f64],
    b: &'a [f64],
    c: &'a [f64],
) -> impl Iterator<Item = (f64, f64, f64)> + 'a {
    a.iter().zip(b).zip(c).map(|((x, y), z)| (*x, *y, *z))
}

#[test]
fn compiled_dynamics_equal_the_run_time_model() {
    for (file, robot) in flatarm_cli::robots::ALL {
        let display = format!("robots/{file}");
        let dynamic = TapeRobot::load(&workspace().join(&display), &display).unwrap();
        assert_eq!(robot.spec(), dynamic.spec(), "{file}");
        let n = robot.spec().dof();
        let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
        for s in 0..50 {
            let q: Vec<f64> = (0..n)
                .map(|i| ((s * 7 + i * 3) as f64 * 0.37).sin() * 3.0)
                .collect();
            let qd: Vec<f64> = (0..n)
                .map(|i| ((s * 5 + i) as f64 * 0.71).cos() * 4.0)
                .collect();
            robot.mass_matrix(&q, &mut a);
            dynamic.mass_matrix(&q, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!(rel(*x, *y, 1e-6) < 1e-13, "{file}: M {x} vs {y}");
            }
            robot.coriolis(&q, &qd, &mut a[..n]);
            dynamic.coriolis(&q, &qd, &mut b[..n]);
            robot.gravity(&q, &mut a[n..2 * n]);
            dynamic.gravity(&q, &mut b[n..2 * n]);
            for (x, y) in a[..2 * n].iter().zip(&b[..2 * n]) {
                assert!(rel(*x, *y, 1e-6) < 1e-12, "{file}: b, g {x} vs {y}");
            }
            assert_eq!(
                robot.tip(&q).map(|x| (x * 1e12).round()),
                dynamic.tip(&q).map(|x| (x * 1e12).round())
            );
        }
    }
}

/// The inverse maps from a state (`flat_from_state_<law>`, `proximal_from_state`): the compiled
/// code and the run-time model's tapes agree, for every emitted law that has one.
#[test]
fn compiled_inverse_maps_equal_the_run_time_model() {
    let mut checked = 0;
    for (file, robot) in flatarm_cli::robots::ALL {
        let display = format!("robots/{file}");
        let dynamic = TapeRobot::load(&workspace().join(&display), &display).unwrap();
        let spec = robot.spec();
        let (n, p) = (spec.dof(), spec.passive_count());
        let m = n - p;
        for s in 0..50 {
            let q: Vec<f64> = (0..n)
                .map(|i| ((s * 7 + i * 3) as f64 * 0.37).sin())
                .collect();
            let qd: Vec<f64> = (0..n)
                .map(|i| ((s * 5 + i) as f64 * 0.71).cos() * 4.0)
                .collect();
            let tau: Vec<f64> = (0..m).map(|i| ((s + i) as f64 * 0.3).sin() * 0.1).collect();
            let (mut a, mut b) = (vec![[0.0; 3]; m - 1], vec![[0.0; 3]; m - 1]);
            assert!(robot.proximal_from_state(&q, &qd, &tau, &mut a));
            assert!(dynamic.proximal_from_state(&q, &qd, &tau, &mut b));
            for (x, y) in a.as_flattened().iter().zip(b.as_flattened()) {
                assert!(rel(*x, *y, 1e-3) < 1e-12, "{file}: proximal {x} vs {y}");
            }
            for &law in robot.emitted_laws() {
                let Some(free) = flatarm::tail::free_derivatives(law, p) else {
                    continue;
                };
                let free: Vec<f64> = (0..free).map(|i| i as f64 * 0.5).collect();
                let d = law.derivatives(p) + 1;
                let (mut za, mut zb) = (vec![0.0; d], vec![0.0; d]);
                assert!(robot.law_flat_from_state(law, &q, &qd, &tau, &free, &mut za));
                assert!(dynamic.law_flat_from_state(law, &q, &qd, &tau, &free, &mut zb));
                for (x, y) in za.iter().zip(&zb) {
                    assert!(rel(*x, *y, 1e-3) < 1e-12, "{file} {law}: {x} vs {y}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 50 * 10, "{checked}");
}
