//! The CLI's run-time models (derived from any YAML and evaluated through expression tapes)
//! against the independent recursive Newton-Euler of `flatarm::model::newton_euler`: the robots in robots/
//! and random balanced arms, at many random states, to 1e-12 relative. Arms of 2 to 8 links take
//! the closed form or the recursion depending on their coupled pairs; those of 32 and 64 links
//! the recursion.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{Rng, assert_positive_definite, compare_with_newton_euler as compare};
use flatarm_cli::tape_robot::TapeRobot;

#[test]
fn run_time_models_match_newton_euler() {
    for file in [
        "robots/2dof.yaml",
        "robots/4dof.yaml",
        "robots/3dof_vertical.yaml",
    ] {
        let robot =
            TapeRobot::load(&common::root().join(file), file).unwrap_or_else(|e| panic!("{e}"));
        compare(&robot, 500, 4);
    }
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
        let robot = TapeRobot::new(model);
        compare(&robot, 100, case as u64);
        assert_positive_definite(&robot, case as u64);
    }
}

#[test]
fn long_random_arms_match_newton_euler() {
    let mut rng = Rng::new(3264);
    for (case, (n, p, vertical)) in [(32, 1, false), (32, 2, true), (64, 1, true), (64, 3, false)]
        .into_iter()
        .enumerate()
    {
        let yaml = common::random_arm(&mut rng, n, p, vertical, 1.0);
        let model = flatarm_codegen::from_yaml(&yaml, "random.yaml")
            .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        assert_eq!(model.form, flatarm_codegen::derive::Form::Recursive);
        let robot = TapeRobot::new(model);
        compare(&robot, 50, 100 + case as u64);
        assert_positive_definite(&robot, case as u64);
    }
}
