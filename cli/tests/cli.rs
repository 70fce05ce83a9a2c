//! The `flatarm` command line, run as a user runs it: every command works on any robot YAML at
//! run time, and bad arguments get a usage message and a non-zero exit, never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn flatarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flatarm"))
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    dir.join(name)
}

#[test]
fn check_prints_the_balance_report() {
    let o = flatarm(&["check", "robots/4dof.yaml"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("balanced (required)"), "{out}");
    assert!(
        out.contains("1.4169 Hz"),
        "natural frequency of the 4-DOF tail: {out}"
    );
}

#[test]
fn plan_writes_a_uniform_csv_that_simulate_replays() {
    let csv = tmp("plan_2dof.csv");
    let csv_s = csv.to_str().unwrap();
    let o = flatarm(&[
        "plan",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--law",
        "first-order",
        "--rate",
        "500",
        "--csv",
        csv_s,
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    let body = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = body.lines().collect();
    assert_eq!(lines[0], "t,tau_1");
    assert_eq!(lines.len(), 1 + 301, "0.6 s at 500 Hz, both ends included");
    let times: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for w in times.windows(2) {
        assert!((w[1] - w[0] - 0.002).abs() < 1e-12, "uniform step");
    }
    // Replaying the profile gives nearly the metrics of the continuous law.
    let base = [
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--json",
    ];
    let law = flatarm(&[&base[..], &["--law", "first-order"]].concat());
    let replay = flatarm(&[&base[..], &["--profile", csv_s]].concat());
    assert!(
        law.status.success() && replay.status.success(),
        "{} {}",
        text(&law).1,
        text(&replay).1
    );
    let a: serde_json::Value = serde_json::from_slice(&law.stdout).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap();
    let res = |v: &serde_json::Value| v["passive"][0]["residual_max_rad"].as_f64().unwrap();
    assert!(
        (res(&a) / res(&b) - 1.0).abs() < 0.02,
        "continuous {} vs 500 Hz replay {}",
        res(&a),
        res(&b)
    );
}

#[test]
fn simulate_prints_a_table_for_every_law() {
    for law in ["frictionless", "first-order", "order:3", "exact"] {
        let o = flatarm(&[
            "simulate",
            "robots/3dof_vertical.yaml",
            "--from",
            "-90,0,0",
            "--to",
            "30,40,0",
            "--time",
            "0.8",
            "--law",
            law,
        ]);
        let (out, err) = text(&o);
        assert!(o.status.success(), "{law}: {err}");
        assert!(
            out.contains("passive joint 3") && out.contains("motor 2: peak"),
            "{out}"
        );
    }
}

/// Bad commands: each fails with exit code 1 or 2 (clap's usage errors), a message that says what
/// is wrong, and no panic.
#[test]
fn bad_commands_are_refused_with_a_clear_message() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["check", "no/such.yaml"],
            "cannot read the robot description",
        ),
        (&["check", "README.md"], "README.md"),
        (
            &["check", "tests/ui/paper_table_3_literal.yaml"],
            "counterweight of 0.3119 kg",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0",
                "--to",
                "180,0",
                "--time",
                "0.6",
            ],
            "--from needs 2 joint angles",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,10",
                "--to",
                "180,0",
                "--time",
                "0.6",
            ],
            "passive joints must be at rest",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0",
            ],
            "must be a finite number greater than 0",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "-0.5",
            ],
            "must be a finite number greater than 0",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--law",
                "first-order",
                "--degree",
                "9",
            ],
            "needs degree 11 or more",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--law",
                "frictionless",
                "--degree",
                "8",
            ],
            "degree",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--law",
                "warp",
            ],
            "valid: frictionless, first-order",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--window",
                "0",
            ],
            "window",
        ),
        (
            &[
                "plan",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--rate",
                "0",
                "--csv",
                "/tmp/flatarm-never.csv",
            ],
            "rate",
        ),
        (
            &[
                "plan",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
            ],
            "--csv",
        ),
        (
            &[
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "0.6",
                "--profile",
                "README.md",
            ],
            "header must be `t,tau_1`",
        ),
        (&["frobnicate"], "unrecognized subcommand"),
    ];
    for (args, want) in cases {
        let o = flatarm(args);
        let (out, err) = text(&o);
        assert!(!o.status.success(), "{args:?} should fail:\n{out}");
        assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
        assert!(err.contains(want), "{args:?}: expected {want:?} in:\n{err}");
    }
}

#[test]
fn absurd_requests_are_refused_instead_of_writing_inf() {
    let csv = tmp("absurd.csv");
    let csv_s = csv.to_str().unwrap();
    let cases: [(&[&str], &str); 3] = [
        (
            &["--to", "1e306,0", "--time", "0.6"],
            "within +-628 rad (100 turns)",
        ),
        (&["--to", "180,0", "--time", "1e-9"], "at least 0.001 s"),
        (
            &["--to", "180,0", "--time", "inf"],
            "must be a finite number",
        ),
    ];
    for (extra, want) in cases {
        let _ = std::fs::remove_file(&csv);
        let mut args = vec!["plan", "robots/2dof.yaml", "--from", "0,0", "--csv", csv_s];
        args.extend_from_slice(extra);
        let o = flatarm(&args);
        let (_, err) = text(&o);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(err.contains(want), "{args:?}: expected {want:?} in:\n{err}");
        assert!(!csv.exists(), "{args:?} wrote a file");
    }
}

/// The workspace root, where robots/ is.
fn workspace() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}
