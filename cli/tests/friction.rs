//! The friction laws and flags on the command line (docs/friction.md).

mod support;
use support::{flatarm, text, tmp};

const MOTION: [&str; 6] = ["--from", "0,0", "--to", "180,0", "--time", "1.0"];

#[test]
fn check_prints_the_stick_band() {
    let (out, err) = text(&flatarm(&["check", "robots/2dof_coulomb.yaml"]));
    assert!(
        out.contains("Coulomb friction F = 2.000e-4 N m (F_s = F); stick band F/k = +-4.4074 deg"),
        "{out}{err}"
    );
}

#[test]
fn simulate_runs_both_friction_laws() {
    let mut args = vec!["simulate", "robots/2dof_coulomb.yaml"];
    args.extend(MOTION);
    args.extend(["--window", "3", "--law", "coulomb"]);
    let o = flatarm(&args);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("coulomb law: deflection of degree 7"), "{out}");
    assert!(out.contains("2 reversal(s)"), "{out}");
    // At rest to the integrator's tolerance.
    let r = residual_deg(&out);
    assert!(r < 1e-6, "{r}: {out}");
    args.pop();
    args.push("equivalent-viscous");
    let o = flatarm(&args);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("c_eq = c + 4 F / (pi w A) = 7.8511e-5 N m s/rad"),
        "{out}"
    );
}

#[test]
fn plan_puts_the_steps_between_its_samples() {
    let csv = tmp("coulomb_2k.csv");
    let mut args = vec!["plan", "robots/2dof_coulomb.yaml"];
    args.extend(MOTION);
    args.extend([
        "--law",
        "coulomb",
        "--rate",
        "2000",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let o = flatarm(&args);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("coulomb (exact Coulomb compensation) law, degree 9"),
        "{out}"
    );
    assert!(out.contains("on the stick-slip simulation"), "{out}");
    let mut sim = vec!["simulate", "robots/2dof_coulomb.yaml"];
    sim.extend(MOTION);
    sim.extend(["--window", "3", "--profile", csv.to_str().unwrap()]);
    let o = flatarm(&sim);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    // The 2 kHz replay: 4.3e-4 deg (docs/results.md).
    let r = residual_deg(&out);
    assert!((3e-4..6e-4).contains(&r), "{r}: {out}");
}

#[test]
fn friction_flags_are_checked_and_the_law_needs_one_passive_joint() {
    let mut args = vec!["simulate", "robots/2dof_coulomb.yaml"];
    args.extend(MOTION);
    args.extend(["--law", "coulomb", "--stiction", "1e-4"]);
    let (_, err) = text(&flatarm(&args));
    assert!(
        err.contains("--stiction: joint 2 stiction: must be >= its coulomb friction 2.000e-4 N m"),
        "{err}"
    );
    let mut args = vec!["simulate", "robots/2dof_coulomb.yaml"];
    args.extend(MOTION);
    args.extend(["--law", "coulomb", "--coulomb", "-1"]);
    let (_, err) = text(&flatarm(&args));
    assert!(
        err.contains("--coulomb: joint 2 coulomb: must be >= 0 N m"),
        "{err}"
    );
    let mut args = vec!["simulate", "robots/2dof_coulomb.yaml"];
    args.extend(MOTION);
    args.extend(["--stiction-margin", "lots"]);
    let (_, err) = text(&flatarm(&args));
    assert!(err.contains("invalid stiction margin `lots`"), "{err}");
    let o = flatarm(&[
        "simulate",
        "robots/3dof_two_springs.yaml",
        "--from",
        "0,0,0",
        "--to",
        "90,0,0",
        "--time",
        "1.5",
        "--law",
        "coulomb",
        "--coulomb",
        "1e-4",
    ]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("the coulomb law compensates one passive joint at the tip"),
        "{err}"
    );
}

/// The passive joint 2's largest residual that `simulate` prints, deg.
fn residual_deg(table: &str) -> f64 {
    let rest = table
        .split("passive joint 2: residual ")
        .nth(1)
        .expect("a residual line");
    rest.split(' ').next().unwrap().parse().unwrap()
}
