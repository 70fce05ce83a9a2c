//! One copy of every rule: the command line's `check`, `plan` and `simulate` judge a design by the
//! same rules (flatarm-core's), with the same words.

use std::path::PathBuf;

mod support;
use support::{flatarm, tmp};

/// The paper's 2-DOF with link 2's centre of mass 2 mm off joint 2, and `tolerance` (m) as its
/// balance tolerance.
fn off_by_2_mm(tolerance: Option<f64>) -> PathBuf {
    let tol = tolerance.map_or(String::new(), |t| format!("balance_tolerance: {t:e}\n"));
    let yaml = format!(
        "name: off_2dof\nplane: horizontal\n{tol}links:\n  - {{ mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2 }}\n  - {{ mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 2.0e-3 }}\npassive_joints:\n  - {{ joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }}\n"
    );
    let path = tmp(&format!("off_by_2_mm_{}.yaml", tolerance.is_some()));
    std::fs::write(&path, yaml).unwrap();
    path
}

const MOTION: [&str; 6] = ["--from", "0,0", "--to", "180,0", "--time", "0.6"];

/// The YAML's `balance_tolerance` holds for every command (it used to hold for `check` only,
/// while `plan` and `simulate` applied their own 0.1 mm).
#[test]
fn the_files_balance_tolerance_holds_everywhere() {
    let robot = off_by_2_mm(Some(5.0e-3));
    let robot = robot.to_str().unwrap();
    let csv = tmp("off_by_2_mm.csv");
    let check = flatarm(&["check", robot]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let mut plan = vec!["plan", robot];
    plan.extend(MOTION);
    plan.extend(["--csv", csv.to_str().unwrap()]);
    let o = flatarm(&plan);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut sim = vec!["simulate", robot];
    sim.extend(MOTION);
    let o = flatarm(&sim);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Without it the default 0.1 mm applies, and every command says the same thing in the same words.
#[test]
fn every_command_rejects_an_unbalanced_design_alike() {
    let robot = off_by_2_mm(None);
    let robot = robot.to_str().unwrap();
    let mut plan = vec!["plan", robot];
    plan.extend(MOTION);
    plan.extend(["--csv", "never-written.csv"]);
    let mut sim = vec!["simulate", robot];
    sim.extend(MOTION);
    let mut messages = Vec::new();
    for args in [vec!["check", robot], plan, sim] {
        let o = flatarm(&args);
        assert!(
            !o.status.success(),
            "{args:?} accepted an unbalanced design"
        );
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(
            err.contains(
                "links[1]: not balanced: the centre of mass of links 2..2 is 2 mm ahead of joint 2"
            ) && err.contains("tolerance 0.1 mm"),
            "{args:?}: {err}"
        );
        messages.push(err);
    }
    assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:#?}");
}
