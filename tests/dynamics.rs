//! The generated dynamics against an independent truth: the runtime's recursive Newton-Euler over
//! the rigid bodies (src/reference.rs), which never uses the generator's closed forms. Checked for
//! the robots in robots/ (through `flat_robot!`), for the run-time model of the CLI, and for random
//! balanced arms, at many random states, to 1e-12 relative.

mod common;
use common::{Rng, rel};
use flatarm::FlatRobot;
use flatarm::dynamic::DynamicRobot;
use flatarm::reference::{self, ReferenceRobot};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
}

const TOL: f64 = 1e-12;

/// Compares M, b, g, the tip and the motor-torque recursion of `robot` with the reference at
/// `states` random states; returns the worst relative error seen.
fn compare(robot: &dyn FlatRobot, states: usize, seed: u64) -> f64 {
    let spec = robot.spec();
    let n = spec.dof();
    let m0 = spec.motors();
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    let (mut m, mut m_ref) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut v, mut v_ref) = (vec![0.0; n], vec![0.0; n]);
    // Scales: the largest inertia, Coriolis and gravity magnitudes, so that entries that are
    // zero by symmetry compare absolutely.
    let j_scale: f64 = {
        let q = vec![0.0; n];
        reference::mass_matrix(&spec, &q, &mut m_ref);
        m_ref.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
    };
    let g_scale = spec.gravity.max(1.0) * j_scale;
    for _ in 0..states {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.2, 3.2)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.range(-8.0, 8.0)).collect();
        robot.mass_matrix(&q, &mut m);
        reference::mass_matrix(&spec, &q, &mut m_ref);
        for i in 0..n * n {
            let e = rel(m[i], m_ref[i], j_scale);
            assert!(
                e < TOL,
                "{}: M[{}][{}] {} vs reference {} ({e:e})",
                spec.name,
                i / n,
                i % n,
                m[i],
                m_ref[i]
            );
            worst = worst.max(e);
        }
        for i in 0..n {
            for j in 0..n {
                assert_eq!(m[i * n + j], m[j * n + i], "M symmetric");
            }
        }
        robot.coriolis(&q, &qd, &mut v);
        reference::coriolis(&spec, &q, &qd, &mut v_ref);
        for i in 0..n {
            let e = rel(v[i], v_ref[i], 64.0 * j_scale);
            assert!(
                e < TOL,
                "{}: b[{i}] {} vs reference {} ({e:e})",
                spec.name,
                v[i],
                v_ref[i]
            );
            worst = worst.max(e);
        }
        robot.gravity(&q, &mut v);
        reference::gravity(&spec, &q, &mut v_ref);
        for i in 0..n {
            let e = rel(v[i], v_ref[i], g_scale);
            assert!(
                e < TOL,
                "{}: g[{i}] {} vs reference {} ({e:e})",
                spec.name,
                v[i],
                v_ref[i]
            );
            worst = worst.max(e);
        }
        let tip = robot.tip(&q);
        let tip_ref = reference::tip(&spec, &q);
        for i in 0..2 {
            assert!((tip[i] - tip_ref[i]).abs() < 1e-15 * 8.0, "tip");
        }
        // The recursion from the tip against full inverse dynamics: a tail at rest except for
        // its torque, so the motor torques are RNE torques + the tail torque on every joint.
        let prox: Vec<[f64; 3]> = (0..m0 - 1)
            .map(|_| {
                [
                    rng.range(-3.0, 3.0),
                    rng.range(-5.0, 5.0),
                    rng.range(-20.0, 20.0),
                ]
            })
            .collect();
        let tail_torque = rng.range(-0.1, 0.1);
        let tail_angle = rng.range(-3.0, 3.0);
        let mut tau = vec![0.0; m0];
        let mut tau_ref = vec![0.0; m0];
        robot.motor_torques(&prox, tail_torque, tail_angle, &mut tau);
        reference::motor_torques(&spec, &prox, tail_torque, tail_angle, &mut tau_ref);
        for i in 0..m0 {
            let e = rel(tau[i], tau_ref[i], g_scale.max(1e-3));
            assert!(
                e < TOL,
                "{}: tau[{i}] {} vs reference {} ({e:e})",
                spec.name,
                tau[i],
                tau_ref[i]
            );
            worst = worst.max(e);
        }
    }
    worst
}

/// Cholesky succeeds: M is positive definite.
fn assert_positive_definite(robot: &dyn FlatRobot, seed: u64) {
    let n = robot.spec().dof();
    let mut rng = Rng::new(seed);
    let mut m = vec![0.0; n * n];
    for _ in 0..200 {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.2, 3.2)).collect();
        robot.mass_matrix(&q, &mut m);
        let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
        assert!(mm.cholesky().is_some(), "M not positive definite at {q:?}");
    }
}

#[test]
fn generated_robots_match_newton_euler() {
    for (robot, seed) in [
        (&robots::Paper2dof as &dyn FlatRobot, 1),
        (&robots::Paper4dof as &dyn FlatRobot, 2),
        (&robots::Vertical3dof as &dyn FlatRobot, 3),
    ] {
        let worst = compare(robot, 2000, seed);
        assert_positive_definite(robot, seed);
        eprintln!("{}: worst relative error {worst:e}", robot.spec().name);
    }
}

#[test]
fn run_time_models_match_newton_euler() {
    for file in [
        "robots/2dof.yaml",
        "robots/4dof.yaml",
        "robots/3dof_vertical.yaml",
    ] {
        let robot =
            DynamicRobot::load(&common::root().join(file), file).unwrap_or_else(|e| panic!("{e}"));
        compare(&robot, 500, 4);
    }
}

#[test]
fn the_reference_is_not_the_generator() {
    // A sanity check of the comparison itself: a robot whose description differs from the
    // reference's by 1 % in one mass must be caught.
    let robot = robots::Paper4dof;
    let spec = robot.spec();
    let mut links = spec.links.to_vec();
    links[1].mass *= 1.01;
    let other = ReferenceRobot {
        name: "perturbed".into(),
        links,
        passive: spec.passive.to_vec(),
        gravity: 0.0,
    };
    let q = [0.3, 0.7, -0.2, 0.1];
    let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
    robot.mass_matrix(&q, &mut a);
    other.mass_matrix(&q, &mut b);
    assert!(rel(a[0], b[0], 0.0) > 1e-4);
}

#[test]
fn random_balanced_arms_match_newton_euler() {
    let mut rng = Rng::new(99);
    for case in 0..40 {
        let n = 2 + case % 7;
        let p = 1 + (case / 7) % 2.min(n - 1);
        let p = p.min(n - 1);
        let vertical = case % 3 == 0;
        let yaml = common::random_arm(&mut rng, n, p, vertical, 1.0);
        let model = flatarm_codegen::from_yaml(&yaml, "random.yaml")
            .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        let robot = DynamicRobot::new(model);
        compare(&robot, 100, case as u64);
        assert_positive_definite(&robot, case as u64);
    }
}

#[test]
fn passive_torques_are_the_spring_and_damper() {
    let mut rng = Rng::new(21);
    let spec = robots::Paper4dof.spec();
    let (k, c) = (spec.passive[0].stiffness, spec.passive[0].damping);
    for _ in 0..100 {
        let q: [f64; 4] = rng.array(-1.0, 1.0);
        let qd: [f64; 4] = rng.array(-5.0, 5.0);
        let tau = robots::Paper4dof::passive_torques(&q, &qd);
        assert!(rel(tau[0], -k * q[3] - c * qd[3], 1e-9) < 1e-15);
    }
}
