//! The `flatarm` command line, run as a user runs it: every command works on any robot YAML at
//! run time, and bad arguments get a usage message and a non-zero exit, never a panic.

mod support;
use support::{flatarm, text, tmp};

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
    // Link 3's counterweight cancels it exactly (0.425 kg at 0.01 m): its moment reads 0, not
    // the -4.3e-19 kg m and -0.0000 mm of floating-point rounding; link 2's is a real number.
    let row = |k: &str| {
        out.lines()
            .find(|l| l.trim_start().starts_with(k))
            .map(|l| l.split_whitespace().collect::<Vec<_>>())
            .unwrap_or_default()
    };
    assert_eq!(row("3 ")[..3], ["3", "0", "0"], "{out}");
    assert_eq!(row("2 ")[1], "6.3140e-2", "{out}");
    assert!(!out.contains("e-19") && !out.contains("-0.0000"), "{out}");
    // The YAML's `motors:` limits, as written there.
    assert!(
        out.contains(
            "motor limits: motor 1: 5 N m, 30 rad/s; motor 2: 2.5 N m, 30 rad/s; motor 3: 0.8 N m, 60 rad/s"
        ),
        "{out}"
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

#[test]
fn plan_chooses_its_rate_prices_the_law_and_warns_about_coarse_sampling() {
    let csv = tmp("plan_r3.csv");
    let refs = tmp("plan_r3_refs.csv");
    let base = [
        "plan",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--robust",
        "3",
        "--degree",
        "17",
        // R = 3 in 0.6 s needs 19 N m and 1,400 rad/s, far beyond the file's motor, and winds
        // the passive joint about 9 turns.
        "--max-torque",
        "100",
        "--max-speed",
        "10000",
        "--csv",
        csv.to_str().unwrap(),
    ];
    // At 2 kHz the sampling of R = 3 leaves 0.63 deg (tests/exact_law.rs): a warning.
    let o = flatarm(&[&base[..], &["--rate", "2000"]].concat());
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("motor 1: peak 19.2"), "the price: {out}");
    assert!(out.contains("RMS"), "{out}");
    assert!(
        err.contains("warning: at 2000 Hz the sampling alone leaves about 0.634 deg"),
        "{err}"
    );
    assert!(err.contains("--rate 100000"), "{err}");
    // By default the rate follows from the same estimate, and there is nothing to warn about.
    let o = flatarm(&[&base[..], &["--references", refs.to_str().unwrap()]].concat());
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("at 100000 Hz (default rate)"), "{out}");
    assert!(!err.contains("sampling alone"), "{err}");
    // What it does warn about: R = 3 in 0.6 s winds the passive joint several turns.
    assert!(
        err.contains("passive joint 2 is planned to deflect") && err.contains("full turn"),
        "{err}"
    );
    let body = std::fs::read_to_string(&refs).unwrap();
    let lines: Vec<&str> = body.lines().collect();
    assert_eq!(lines[0], "t,q_1,qd_1,qdd_1");
    assert_eq!(lines.len(), 1 + 60_001);
    // The references end at rest at the target.
    let last: Vec<f64> = lines[60_001]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (last[1] - std::f64::consts::PI).abs() < 1e-9 && last[2].abs() < 1e-9,
        "{last:?}"
    );
}

#[test]
fn simulate_servo_and_position_mode_report_tracking() {
    let csv = tmp("servo_4dof.csv");
    let refs = tmp("servo_4dof_refs.csv");
    let motion = [
        "robots/4dof.yaml",
        "--from",
        "-20,-20,-20,0",
        "--to",
        "185,35,20,0",
        "--time",
        "0.5",
        // The robust laws of this test need more than the file's motors give in 0.5 s.
        "--max-torque",
        "100",
        "--max-speed",
        "1000",
    ];
    let o = flatarm(
        &[
            &["plan"][..],
            &motion[..],
            &["--rate", "2000", "--csv", csv.to_str().unwrap()],
            &["--references", refs.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let json = |extra: &[&str]| -> serde_json::Value {
        let o = flatarm(&[&["simulate"][..], &motion[..], &["--json"], extra].concat());
        assert!(o.status.success(), "{extra:?}: {}", text(&o).1);
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let servo = json(&[
        "--profile",
        csv.to_str().unwrap(),
        "--references",
        refs.to_str().unwrap(),
        "--kp",
        "2,1,0.5",
        "--kd",
        "0.05",
    ]);
    assert!(
        servo["drive"]
            .as_str()
            .unwrap()
            .starts_with("servo KP [2.0, 1.0, 0.5], KD [0.05, 0.05, 0.05]")
    );
    let tracking = servo["tracking"].as_array().unwrap();
    assert_eq!(tracking.len(), 3);
    for t in tracking {
        assert!(t["during_rad"].as_f64().unwrap() < 1e-3, "{t}");
        assert!(t["after_rad"].as_f64().unwrap() < 1e-3, "{t}");
    }
    assert!(servo["tip_final_mm"].as_f64().unwrap() < 0.1, "{servo}");
    // Ideal position control along the R = 2 position-mode law: at rest after t_f, and the
    // motor torques that realise it are its price.
    let held = json(&["--mode", "position", "--robust", "2"]);
    assert_eq!(held["drive"], "ideal position control");
    assert!(
        held["passive"][0]["residual_max_rad"].as_f64().unwrap() < 1e-6,
        "{held}"
    );
    assert!(held["peak_torque_nm"][0].as_f64().unwrap() > 1.0);
    // The table says what drove the motors and how well they followed.
    let o = flatarm(&[&["simulate"][..], &motion[..], &["--servo", "2,0.05"]].concat());
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("servo KP [2.0, 2.0, 2.0]"), "{out}");
    assert!(out.contains("motor joint 3: tracking error max"), "{out}");
}

#[test]
fn compare_puts_the_shapers_beside_the_laws() {
    let dir = tmp("compare");
    let o = flatarm(&[
        "compare",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--points",
        "3",
        "--span",
        "0.1",
        "--window",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("position mode, every method in 0.6 s"),
        "{out}"
    );
    assert!(out.contains("peak thdd_m0 (rad/s^2)"), "{out}");
    // ZVD takes one damped period of D_P, 0.73 s: reported, not stretched.
    assert!(
        out.contains("rigid, ZVD-shaped")
            && out.contains("does not fit: the ZVD shaper takes 0.7293 s"),
        "{out}"
    );
    for name in [
        "rigid, ZV-shaped",
        "exact (damped flat output)",
        "robust R = 3 (position mode)",
    ] {
        assert!(out.contains(name), "{name}: {out}");
    }
    for which in ["k", "c"] {
        let svg =
            std::fs::read_to_string(dir.join(format!("paper_2dof/compare_position_{which}.svg")))
                .unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("robust R = 2"),
            "{which}"
        );
    }
    // Off a terminal there is no bar: at most plain progress lines, if the run is slow.
    assert!(
        !err.contains('\r') && !err.contains('\x1b'),
        "no progress bar when stderr is not a terminal: {err:?}"
    );
}

/// `simulate` of the paper's 2-DOF motion, for the bad requests to add to.
const SIM2: [&str; 8] = [
    "simulate",
    "robots/2dof.yaml",
    "--from",
    "0,0",
    "--to",
    "180,0",
    "--time",
    "0.6",
];

/// `compare` of the paper's 2-DOF motion, for the bad requests to add to.
const CMP2: [&str; 8] = [
    "compare",
    "robots/2dof.yaml",
    "--from",
    "0,0",
    "--to",
    "180,0",
    "--time",
    "0.6",
];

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
            &["check", "macros/tests/ui/paper_table_3_literal.yaml"],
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
            "--from: passive joint 2 is 10 deg; give it as 0",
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
            "valid: exact, frictionless, first-order",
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
        (
            &[&CMP2[..], &["--points", "4"]].concat(),
            "--points must be odd and at least 3",
        ),
        (
            &[&CMP2[..], &["--span", "1.5"]].concat(),
            "--span must be a number in (0, 1)",
        ),
        (
            &[&CMP2[..], &["--mode", "speed"]].concat(),
            "[possible values: torque, position]",
        ),
        (&[&CMP2[..], &["--window", "-1"]].concat(), "window"),
        (
            &[&SIM2[..], &["--robust", "0"]].concat(),
            "R must be at least 1",
        ),
        (
            &[&SIM2[..], &["--robust", "3", "--degree", "15"]].concat(),
            "needs degree 17 or more",
        ),
        (&[&SIM2[..], &["--robust", "9"]].concat(), "at most 5"),
        (
            &[&SIM2[..], &["--mode", "velocity"]].concat(),
            "[possible values: torque, position]",
        ),
        (
            &[&SIM2[..], &["--law", "first-order", "--robust", "2"]].concat(),
            "--robust applies to the exact law",
        ),
        (
            &[&SIM2[..], &["--servo", "2,-0.1"]].concat(),
            "servo gain KD of motor joint 1 is -0.1: gains must be finite numbers >= 0",
        ),
        (
            &[&SIM2[..], &["--servo", "nan,0.1"]].concat(),
            "servo gain KP of motor joint 1 is NaN",
        ),
        (
            &[&SIM2[..], &["--kp", "inf", "--kd", "0.1"]].concat(),
            "servo gain KP of motor joint 1 is inf",
        ),
        (
            &[&SIM2[..], &["--servo", "2"]].concat(),
            "--servo takes two numbers",
        ),
        (
            &[&SIM2[..], &["--kp", "1,2", "--kd", "0.1"]].concat(),
            "--kp needs 1 value or one per motor joint (1), got 2",
        ),
        (&[&SIM2[..], &["--kp", "1"]].concat(), "--kd"),
        (
            &[&SIM2[..], &["--servo", "1,0.1", "--kp", "1", "--kd", "1"]].concat(),
            "cannot be used with",
        ),
        (
            &[&SIM2[..], &["--references", "README.md"]].concat(),
            "--references is a servo reference",
        ),
        (
            &[
                &SIM2[..],
                &["--servo", "1,0.1", "--references", "README.md"],
            ]
            .concat(),
            "the header must be `t,q_1,qd_1,qdd_1`",
        ),
        (
            &[&SIM2[..], &["--mode", "position", "--profile", "README.md"]].concat(),
            "--profile gives torques",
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
                "--csv",
                "/tmp/flatarm-never.csv",
                "--references",
                "/no/such/dir/refs.csv",
            ],
            "cannot write /no/such/dir/refs.csv",
        ),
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
            "joint 1 is 1.000e306 deg; flatarm plans joint angles within +-36000 deg (100 turns)",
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

/// `plan` prints each passive joint's planned deflection: for the paper's 2-DOF (0 -> 180 deg in
/// 0.6 s, the exact law) it is the largest |q2| that the full nonlinear simulation of the same
/// plan shows during the motion. A robust law forced into too short a time winds the passive
/// joint of the two-spring arm more than a full turn, and gets a warning; the paper's motion
/// does not.
#[test]
fn plan_prints_the_passive_deflection_and_warns_beyond_a_full_turn() {
    let csv = tmp("deflection.csv");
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
        "--csv",
        csv_s,
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    let printed: f64 = out
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("passive joint 2: planned deflection up to ")
        })
        .and_then(|r| r.trim_end_matches(" deg").parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    let robot = flatarm_cli::tape_robot::TapeRobot::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/2dof.yaml"),
        "robots/2dof.yaml",
    )
    .unwrap();
    let job = flatarm::experiments::job::Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        0.6,
        flatarm::motion::laws::Law::Exact,
    );
    let run = flatarm::experiments::job::run(&robot, &job).unwrap();
    let simulated = (run.trajectory.samples.iter())
        .filter(|s| s.t <= 0.6)
        .map(|s| s.q[1].abs().to_degrees())
        .fold(0.0, f64::max);
    assert!(
        (printed - simulated).abs() < 0.01,
        "planned {printed} deg, simulated {simulated} deg"
    );
    let o = flatarm(&[
        "plan",
        "robots/3dof_two_springs.yaml",
        "--from",
        "0,0,0",
        "--to",
        "90,0,0",
        "--time",
        "1",
        "--robust",
        "2",
        "--csv",
        csv_s,
    ]);
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning: passive joint 2 is planned to deflect up to")
            && err.contains("more than a full turn"),
        "{err}"
    );
    let o = flatarm(&[
        "plan",
        "robots/4dof.yaml",
        "--from",
        "-20,-20,-20,0",
        "--to",
        "185,35,20,0",
        "--time",
        "0.5",
        "--csv",
        csv_s,
    ]);
    let (out, err) = text(&o);
    assert!(
        out.contains("passive joint 4: planned deflection up to 18"),
        "{out}"
    );
    assert!(!err.contains("full turn"), "{err}");
}
