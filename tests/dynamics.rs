//! The generated dynamics against an independent truth: the runtime's recursive Newton-Euler over
//! the rigid bodies (src/model/newton_euler.rs), which never uses the generator's closed forms. Checked for
//! the robots in robots/ (through `flat_robot!`) at many random states, to 1e-12 relative. The
//! run-time models of the CLI and random balanced arms: cli/tests/tape_robots.rs.

mod common;
use common::{Rng, assert_positive_definite, compare_with_newton_euler as compare, rel};
use flatarm::FlatRobot;
use flatarm::model::newton_euler::ReferenceRobot;

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
    // The benchmarks' long arms, written as unrolled recursions (see `mass_matrix`'s doc).
    flatarm::flat_robot!("benches/robots/8dof.yaml");
    flatarm::flat_robot!("benches/robots/16dof.yaml");
    flatarm::flat_robot!("benches/robots/32dof.yaml");
    flatarm::flat_robot!("benches/robots/64dof.yaml");
}

/// Every robot against Newton-Euler at 2000 random states, and its M positive definite.
fn check_all(robots: &[(&dyn FlatRobot, u64)]) {
    for &(robot, seed) in robots {
        let worst = compare(robot, 2000, seed);
        assert_positive_definite(robot, seed);
        eprintln!("{}: worst relative error {worst:e}", robot.spec().name);
    }
}

#[test]
fn generated_robots_match_newton_euler() {
    check_all(&[
        (&robots::Paper2dof as &dyn FlatRobot, 1),
        (&robots::Paper4dof as &dyn FlatRobot, 2),
        (&robots::Vertical3dof as &dyn FlatRobot, 3),
    ]);
}

/// The recursive form (M through composite inertias, b and the motor torques through the
/// recursion over the links) up to the format's 64 links.
#[test]
fn long_arms_match_newton_euler() {
    check_all(&[
        (&robots::Bench8dof as &dyn FlatRobot, 8),
        (&robots::Bench16dof as &dyn FlatRobot, 16),
        (&robots::Bench32dof as &dyn FlatRobot, 32),
        (&robots::Bench64dof as &dyn FlatRobot, 64),
    ]);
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
        balance_tolerance: spec.balance_tolerance,
    };
    let q = [0.3, 0.7, -0.2, 0.1];
    let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
    robot.mass_matrix(&q, &mut a);
    other.mass_matrix(&q, &mut b);
    assert!(rel(a[0], b[0], 0.0) > 1e-4);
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
