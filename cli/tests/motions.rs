//! The command line's motion options, run as a user runs them: `--time min` against the motor
//! limits it must respect (read back from the CSV it writes), limits from the file and from the
//! flags, the error for a fixed time above a limit, via points and motion files.

use std::path::Path;
use std::process::Output;

mod support;
use support::{flatarm, text, tmp};

/// The CSV's duration and each motor's largest |tau|.
fn profile(path: &Path) -> (f64, Vec<f64>) {
    let body = std::fs::read_to_string(path).unwrap();
    let rows: Vec<Vec<f64>> = body
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let m = rows[0].len() - 1;
    let peaks = (0..m)
        .map(|j| rows.iter().map(|r| r[j + 1].abs()).fold(0.0, f64::max))
        .collect();
    (rows.last().unwrap()[0], peaks)
}

fn plan(extra: &[&str], csv: &Path) -> Output {
    let mut args = vec!["plan", "robots/2dof.yaml", "--csv", csv.to_str().unwrap()];
    args.extend_from_slice(extra);
    flatarm(&args)
}

/// The `t_f` the output names as the shortest.
fn shortest(out: &str) -> f64 {
    let after = out
        .split("shortest t_f within the motor limits: ")
        .nth(1)
        .unwrap();
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn time_min_uses_the_torque_limit_to_the_full() {
    for (limit, robust) in [("0.15", "1"), ("0.3", "2")] {
        let csv = tmp(&format!("min_{robust}.csv"));
        let o = plan(
            &[
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                "min",
                "--max-torque",
                limit,
                "--max-speed",
                "100",
                "--robust",
                robust,
                "--rate",
                "5000",
            ],
            &csv,
        );
        let (out, err) = text(&o);
        assert!(o.status.success(), "{err}");
        assert!(out.contains("active limit: motor 1 max_torque"), "{out}");
        let tf = shortest(&out);
        let (end, peaks) = profile(&csv);
        let limit: f64 = limit.parse().unwrap();
        // The samples of the profile stay within the limit and come within 0.1 % of it.
        assert!(peaks[0] <= limit && peaks[0] > 0.999 * limit, "{peaks:?}");
        assert!((end - tf).abs() < 2e-4, "{end} vs {tf}");
        // 0.1 % shorter exceeds it, with an error that names the limit and the shortest time.
        let o = plan(
            &[
                "--from",
                "0,0",
                "--to",
                "180,0",
                "--time",
                &format!("{}", tf * 0.999),
                "--max-torque",
                &format!("{limit}"),
                "--max-speed",
                "100",
                "--robust",
                robust,
            ],
            &csv,
        );
        let (_, err) = text(&o);
        assert!(!o.status.success());
        assert!(
            err.contains("motor 1 needs")
                && err.contains(&format!("above its max_torque {limit} N m")),
            "{err}"
        );
        // The search starts elsewhere, so it ends elsewhere within its 0.01 %.
        let named: f64 = err
            .split("the shortest feasible time is ")
            .nth(1)
            .and_then(|r| r.strip_suffix(" s (--time min)\n"))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{err}"));
        assert!((named - tf).abs() < 3e-4 * tf, "{named} vs {tf}");
    }
}

#[test]
fn limits_come_from_the_file_and_bad_ones_are_refused() {
    let csv = tmp("limits_file.csv");
    // robots/2dof.yaml: max_torque 0.15 N m; the paper's motion in 0.4 s needs more.
    let o = plan(&["--from", "0,0", "--to", "180,0", "--time", "0.4"], &csv);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("above its max_torque 0.15 N m") && err.contains("(--time min)"),
        "{err}"
    );
    let o = plan(&["--from", "0,0", "--to", "180,0", "--time", "0.6"], &csv);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("within the motor limits"), "{out}");
    let cases: [(&[&str], &str); 4] = [
        (
            &["--max-torque", "0"],
            "--max-torque: motor 1: must be > 0 N m (got 0)",
        ),
        (
            &["--max-speed", "1,2"],
            "one value for every motor or one per motor (1), got 2",
        ),
        (&["--max-torque", "abc"], "`abc` is not a number"),
        (&["--time", "soon"], "give t_f in seconds (e.g. 0.6), `min`"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["--from", "0,0", "--to", "180,0"];
        if !extra.contains(&"--time") {
            args.extend(["--time", "min"]);
        }
        args.extend_from_slice(extra);
        let o = plan(&args, &csv);
        let (_, err) = text(&o);
        assert!(
            !o.status.success() && err.contains(want),
            "{extra:?}: {err}"
        );
    }
    // A vertical arm whose motor cannot even hold it.
    let o = flatarm(&[
        "simulate",
        "robots/2dof_vertical.yaml",
        "--from",
        "-150,0",
        "--to",
        "-30,0",
        "--time",
        "min",
        "--max-torque",
        "0.03",
    ]);
    let (_, err) = text(&o);
    assert!(
        !o.status.success() && err.contains("no motion time satisfies the limits"),
        "{err}"
    );
}

#[test]
fn via_points_from_flags_and_from_a_motion_file() {
    let csv = tmp("via.csv");
    let svg = tmp("via.svg");
    let o = plan(
        &[
            "--from",
            "0,0",
            "--to",
            "180,0",
            "--time",
            "1.2",
            "--via",
            "60,0@0.4;150,0@0.8",
            "--svg",
            svg.to_str().unwrap(),
        ],
        &csv,
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("2 via points (pass-through)"), "{out}");
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("<svg") && picture.contains("via point 2 at 0.800 s"));
    let (end, _) = profile(&csv);
    assert!((end - 1.2).abs() < 1e-9);

    let file = tmp("motion.yaml");
    std::fs::write(
        &file,
        "from: [0, 0]\nto: [180, 0]\ntime: 1.2\nkind: stop-and-go\nwaypoints:\n  - { angles: [90, 0], time: 0.6 }\n",
    )
    .unwrap();
    let o = flatarm(&[
        "simulate",
        "robots/2dof.yaml",
        "--motion",
        file.to_str().unwrap(),
        "--json",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out[out.find('{').unwrap()..]).unwrap();
    let residual = v["passive"][0]["residual_max_rad"]
        .as_f64()
        .unwrap()
        .to_degrees();
    assert!(residual < 1e-3, "{v}");

    let cases: [(&[&str], &str); 4] = [
        (&["--via", "60@0.4"], "via point 1 has 1 angles: give 2"),
        (
            &["--via", "60,0@1.5"],
            "must lie after 0 s and before 1.2 s",
        ),
        (
            &["--via", "60,5@0.4"],
            "via point 1: passive joint 2 is 5 deg; give it as 0",
        ),
        (&["--via", "60,0"], "no `@TIME`"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["--from", "0,0", "--to", "180,0", "--time", "1.2"];
        args.extend_from_slice(extra);
        let o = plan(&args, &csv);
        let (_, err) = text(&o);
        assert!(
            !o.status.success() && err.contains(want),
            "{extra:?}: {err}"
        );
    }
    std::fs::write(
        &file,
        "from: [0, 0]\nto: [180, 0]\ntime: 1.2\nwaypoint: []\n",
    )
    .unwrap();
    let o = plan(&["--motion", file.to_str().unwrap()], &csv);
    let (_, err) = text(&o);
    assert!(
        !o.status.success() && err.contains("unknown field `waypoint`"),
        "{err}"
    );
}

#[test]
fn identify_writes_k_and_c_back_into_the_robot_file() {
    use flatarm::motion::simulate::{SimOptions, simulate_prescribed};
    // The truth: the full model of robots/2dof.yaml (k 2.6e-3, c 1.87e-5), motor held.
    let robot = flatarm_cli::robots::compiled("2dof.yaml").unwrap();
    let hold = |_t: f64, _q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]| {};
    let options = SimOptions {
        output_dt: 5e-3,
        ..SimOptions::default()
    };
    let traj = simulate_prescribed(robot, &hold, &[0.15], &[0.0], 12.0, &options).unwrap();
    let csv = tmp("decay.csv");
    let mut body = String::from("t,q\n");
    for s in &traj.samples {
        body += &format!("{},{:e}\n", s.t, s.q[1]);
    }
    std::fs::write(&csv, body).unwrap();
    // A copy of the file whose spring is 10 % off, as before identification.
    let original = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/2dof.yaml"),
    )
    .unwrap();
    let yaml = tmp("identify_2dof.yaml");
    std::fs::write(
        &yaml,
        original.replace("stiffness: 2.6e-3", "stiffness: 2.86e-3"),
    )
    .unwrap();
    let o = flatarm(&[
        "identify",
        yaml.to_str().unwrap(),
        "--decay",
        csv.to_str().unwrap(),
        "--write",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("comments and layout kept"), "{out}");
    let edited = std::fs::read_to_string(&yaml).unwrap();
    let value = |key: &str| -> f64 {
        let line = edited
            .lines()
            .find(|l| l.trim_start().starts_with(key))
            .unwrap();
        assert!(line.contains("# N m"), "comment lost: {line}");
        line.split(':')
            .nth(1)
            .unwrap()
            .split('#')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    assert!((value("stiffness:") / 2.6e-3 - 1.0).abs() < 1e-3);
    assert!((value("damping:") / 1.87e-5 - 1.0).abs() < 1e-2);
    assert_eq!(edited.lines().count(), original.lines().count());

    std::fs::write(&csv, "time,angle\n0,1\n").unwrap();
    let o = flatarm(&[
        "identify",
        "robots/2dof.yaml",
        "--decay",
        csv.to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert!(
        !o.status.success() && err.contains("the columns `t,q`"),
        "{err}"
    );
    let o = flatarm(&[
        "identify",
        "robots/2dof.yaml",
        "--decay",
        csv.to_str().unwrap(),
        "--joint",
        "1",
    ]);
    assert!(!o.status.success());
}
