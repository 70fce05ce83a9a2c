//! Reports: the files are produced, the plots contain the data they claim, the HTML has
//! every section and embeds every plot, and the datasheet's numbers are the simulation's.

use flatarm::experiments::job::{self, Job};
use flatarm_cli::datasheet::fmt_sig;
use flatarm_cli::report::{self, MotionSpec, ReportOptions, SensitivityOptions};
use flatarm_cli::tape_robot::TapeRobot;
use std::path::PathBuf;

mod support;
use support::workspace;

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn lines_in(svg: &str) -> usize {
    svg.matches("<polyline class=\"line ").count()
}

/// The number of series with at least one line.
fn series_in(svg: &str) -> usize {
    let mut seen: Vec<&str> = svg
        .split("<polyline class=\"line ")
        .skip(1)
        .map(|t| &t[..t.find('"').unwrap()])
        .collect();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}

/// The stroke colour of series `i`'s first line.
fn stroke(svg: &str, i: usize) -> String {
    let line = svg
        .split(&format!("class=\"line s{i}\""))
        .nth(1)
        .unwrap_or_else(|| panic!("no line s{i}"));
    let s = &line[line.find("stroke=\"").unwrap() + 8..];
    s[..s.find('"').unwrap()].to_string()
}

#[test]
fn a_report_has_every_plot_and_section_and_the_simulations_numbers() {
    let root = workspace();
    let robot = TapeRobot::load(&root.join("robots/4dof.yaml"), "robots/4dof.yaml").unwrap();
    let motion = MotionSpec::rest_to_rest(
        vec![-20.0, -20.0, -20.0, 0.0],
        vec![185.0, 35.0, 20.0, 0.0],
        0.5,
        1.5,
    );
    let scenarios = report::default_scenarios(1);
    let dir = out_dir("report_4dof");
    // Few sensitivity points: the report has every figure all the same.
    let options = ReportOptions {
        recommend: false,
        race: false,
        sensitivity: Some(SensitivityOptions {
            curve_errors: vec![-0.1, 0.0, 0.1],
            map_errors: vec![-0.1, 0.1],
            ..SensitivityOptions::default()
        }),
    };
    let rep = report::report_with(&robot, robot.model(), &motion, &scenarios, &options, &dir)
        .unwrap_or_else(|e| panic!("{e}"));
    let html = std::fs::read_to_string(&rep.html).unwrap();
    // Only motions the arm can make are shown: the paper's 0.5 s motion deflects the passive
    // joint 182 deg, beyond robots/4dof.yaml's 120 deg, so every law runs slower, at a time
    // within the motors' limits and the spring's range, judged on its simulation's samples.
    let limits = &robot.model().robot.motor_limits;
    let range = robot.model().robot.max_deflection[0].unwrap();
    for (s, m) in &rep.rows {
        let tf = s
            .slowed_to
            .unwrap_or_else(|| panic!("{} is not slowed", s.label()));
        assert_eq!(m.tf, tf);
        for (peak, l) in m.peak_torque.iter().zip(limits) {
            assert!(
                *peak <= l.max_torque.unwrap() * (1.0 + 1e-6),
                "{}: {peak}",
                s.label()
            );
        }
        // The plan at that time, sampled densely: torques, speeds and the deflection.
        let mut job = motion.job(s.law).retimed(tf);
        job.degree = Some(s.degree);
        let planned = job.motion(&robot).unwrap();
        for i in 0..=4000 {
            let t = tf * i as f64 / 4000.0;
            let (tau, state) = (planned.torques(t), planned.joint_state(t));
            for (j, l) in limits.iter().enumerate() {
                assert!(
                    tau[j].abs() <= l.max_torque.unwrap() * (1.0 + 1e-6),
                    "{}",
                    s.label()
                );
                assert!(state.qd[j].abs() <= l.max_speed.unwrap() * (1.0 + 1e-6));
            }
            assert!(state.q[3].abs() <= range * (1.0 + 1e-6), "{}", s.label());
        }
    }
    let scenarios: Vec<report::Scenario> = rep.rows.iter().map(|(s, _)| s.clone()).collect();
    // The YAML's motor limits are among the constants (robots/4dof.yaml: motor 3, 0.8 N m and
    // 60 rad/s).
    for name in ["tau_max_1", "qd_max_1", "tau_max_3", "qd_max_3"] {
        assert!(html.contains(name), "{name} missing from the datasheet");
    }

    // Files: the path, its zoom, one plot per joint, per motor, and per passive joint.
    let names: Vec<String> = rep
        .svgs
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "tip_path.svg",
        "tip_zoom.svg",
        "joint_q1.svg",
        "joint_q4.svg",
        "torque_1.svg",
        "torque_3.svg",
        "residual_q4.svg",
        "sensitivity_k.svg",
        "sensitivity_c.svg",
        "sensitivity_map.svg",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    assert_eq!(rep.svgs.len(), 2 + 4 + 3 + 1 + 3);
    // The paper's three scenarios, then the exact law and the robust ones (R = 2, 3).
    assert_eq!(scenarios.len(), 6);
    let on_w: Vec<usize> = (0..scenarios.len())
        .filter(|&i| scenarios[i].law.robustness().is_some())
        .collect();
    assert_eq!(on_w, [3, 4, 5]);
    let joint = std::fs::read_to_string(dir.join("paper_4dof/joint_q1.svg")).unwrap();
    for p in &rep.svgs {
        let svg = std::fs::read_to_string(p).unwrap();
        let file = p.file_name().unwrap().to_string_lossy();
        if file == "sensitivity_map.svg" {
            assert_eq!(svg.matches("class=\"cell\"").count(), 4, "a 2 x 2 map");
            continue;
        }
        if file.starts_with("sensitivity_") {
            // One line per law on W, each in the colour it has in every other plot.
            assert_eq!(lines_in(&svg), on_w.len(), "{file}");
            for &i in &on_w {
                assert!(svg.contains(&scenarios[i].label()), "{file}: legend");
                assert_eq!(
                    stroke(&svg, i),
                    stroke(&joint, i),
                    "{file}: colour of law {i}"
                );
            }
            continue;
        }
        // One line per scenario, plus the rigid reference on the path plot. The zoom clips the
        // lines to its window: a law that leaves it and comes back is drawn in pieces.
        let want = scenarios.len() + usize::from(p.ends_with("tip_path.svg"));
        assert_eq!(
            series_in(&svg),
            want,
            "{}: one series per line",
            p.display()
        );
        if file != "tip_zoom.svg" {
            assert_eq!(lines_in(&svg), want, "{}: one line per series", p.display());
        }
        for s in &scenarios {
            assert!(
                svg.contains(&s.label()),
                "{}: legend has {}",
                p.display(),
                s.label()
            );
        }
        assert!(
            svg.contains("(m)") || svg.contains("(deg)") || svg.contains("(N m)"),
            "axes carry units"
        );
        // Every plot is embedded in the datasheet, once.
        let body = &svg[svg.find("<svg").unwrap()..];
        assert_eq!(
            html.matches(body).count(),
            1,
            "{} embedded once",
            p.display()
        );
    }
    for id in [
        "parameters",
        "balance",
        "constants",
        "modes",
        "equations",
        "vibration",
        "sensitivity",
        "plots",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    assert!(!html.contains("<script"), "self-contained, no script");

    // The datasheet's numbers are the simulation's: an independent run of the same job.
    for (s, m) in &rep.rows {
        // At the law's own time where it is slowed to fit the arm.
        let mut j = Job::new(
            motion.motion.from.iter().map(|d| d.to_radians()).collect(),
            motion.motion.to.iter().map(|d| d.to_radians()).collect(),
            s.slowed_to.unwrap_or(0.5),
            s.law,
        );
        j.degree = Some(s.degree);
        j.window = 1.5;
        let again = job::run(&robot, &j).unwrap().metrics;
        assert_eq!(
            &again,
            m,
            "{}: the report's metrics are the simulation's",
            s.label()
        );
        let cell = fmt_sig(m.passive[0].max_deviation.to_degrees(), 4);
        assert!(
            html.contains(&cell),
            "{}: residual {cell} in the table",
            s.label()
        );
        let cell = fmt_sig(m.tip_residual_mm, 4);
        assert!(
            html.contains(&cell),
            "{}: tip residual {cell} in the table",
            s.label()
        );
    }
}

/// The sensitivity table's numbers are those of the true arm: a second description with every
/// stiffness 10 % higher, driven by the torques planned on the first.
#[test]
fn the_sensitivity_is_the_residual_of_the_true_arm() {
    let root = workspace();
    let yaml = std::fs::read_to_string(root.join("robots/2dof.yaml")).unwrap();
    assert!(yaml.contains("stiffness: 2.6e-3"));
    let stiffer = yaml.replace("stiffness: 2.6e-3", "stiffness: 2.86e-3");
    let dir = out_dir("report_sensitivity");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("stiffer.yaml");
    std::fs::write(&path, stiffer).unwrap();
    let nominal = TapeRobot::load(&root.join("robots/2dof.yaml"), "robots/2dof.yaml").unwrap();
    let truth = TapeRobot::load(&path, "stiffer.yaml").unwrap();

    let motion = report::motion_of(&nominal.model().robot, &nominal, 1.0).unwrap();
    let exact = report::Scenario::new(flatarm::motion::laws::Law::Exact, 11);
    let options = ReportOptions {
        recommend: false,
        race: false,
        sensitivity: Some(SensitivityOptions {
            curve_errors: vec![-0.1, 0.0, 0.1],
            map_errors: vec![0.0, 0.1],
            ..SensitivityOptions::default()
        }),
    };
    let rep = report::report_with(
        &nominal,
        nominal.model(),
        &motion,
        std::slice::from_ref(&exact),
        &options,
        &dir,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let html = std::fs::read_to_string(&rep.html).unwrap();
    let table = &html[html.find("<section id=\"sensitivity\">").unwrap()..];
    let table = &table[..table.find("</section>").unwrap()];

    let mut j = Job::new(
        motion.motion.from.iter().map(|d| d.to_radians()).collect(),
        motion.motion.to.iter().map(|d| d.to_radians()).collect(),
        motion.time(),
        exact.law,
    );
    j.degree = Some(exact.degree);
    j.window = motion.window;
    let planned = j.motion(&nominal).unwrap();
    let o = job::run_input(&truth, &planned, planned.end_time(), &j).unwrap();
    let residual = o.metrics.passive[0].max_deviation.to_degrees();
    // A 10 % stiffer spring leaves the exact law a residual of degrees (docs/results.md,
    // "Sensitivity": 12.9 deg).
    assert!(residual > 1.0, "{residual}");
    let cell = format!("<td class=\"num\">{}</td>", fmt_sig(residual, 4));
    assert!(table.contains(&cell), "{cell} in {table}");
    // With the model's own parameters, the report's run.
    let own = fmt_sig(rep.rows[0].1.passive[0].max_deviation.to_degrees(), 4);
    assert!(
        table.contains(&format!("<td class=\"num\">{own}</td>")),
        "{own} in {table}"
    );
}

#[test]
fn the_cli_report_and_main_job_write_their_files() {
    let dir = out_dir("report_cli");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flatarm"))
        .args([
            "report",
            "robots/2dof.yaml",
            "--quick",
            "--out",
            dir.to_str().unwrap(),
        ])
        .current_dir(workspace())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("paper_2dof") && out.contains("exact (damped flat output)"),
        "{out}"
    );
    assert!(dir.join("paper_2dof/datasheet.html").exists());
    assert!(dir.join("paper_2dof/residual_q2.svg").exists());
}

/// `report --via`: the motion goes through the via points (the end-effector path is drawn with
/// them marked), every law's run starts and ends there, and the exact law still leaves the
/// passive joint at rest after the last point; a via point with the wrong number of angles, or
/// `--time min` with via points, is refused.
#[test]
fn a_report_through_via_points_draws_the_path() {
    let dir = out_dir("report_via");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "report",
            "--quick",
            "robots/2dof.yaml",
            "--from",
            "0,0",
            "--to",
            "180,0",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_flatarm"))
            .args(&args)
            .current_dir(workspace())
            .output()
            .unwrap()
    };
    let o = run(&["--time", "1.2", "--via", "60,0@0.4;150,0@0.8"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.join("paper_2dof/via_path.svg")).unwrap();
    for label in [
        "start",
        "via point 1 at 0.400 s",
        "via point 2 at 0.800 s",
        "end",
    ] {
        assert!(svg.contains(label), "{label} missing from the via path");
    }
    let html = std::fs::read_to_string(dir.join("paper_2dof/datasheet.html")).unwrap();
    assert!(
        html.contains("through 2 via points (pass-through)"),
        "the datasheet shows the via path"
    );
    // The exact law's row: residual of the passive joint after the last point, in degrees.
    let exact = out
        .lines()
        .find(|l| l.contains("exact (damped flat output)"))
        .unwrap_or_else(|| panic!("{out}"));
    let cols: Vec<&str> = exact.split_whitespace().collect();
    // After the degree, t_f, then the residual.
    let at = cols.iter().position(|c| *c == "11").unwrap() + 1;
    assert_eq!(cols[at], "1.2000", "{exact}");
    let residual: f64 = cols[at + 1].parse().unwrap();
    assert!(
        residual < 1e-3,
        "{residual} deg after the last via point: {exact}"
    );

    let bad = run(&["--time", "1.2", "--via", "60@0.4"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert!(err.contains("via point 1 has 1 angles: give 2"), "{err}");
    let min = run(&["--time", "min", "--via", "60,0@0.4"]);
    let err = String::from_utf8_lossy(&min.stderr);
    assert!(
        !min.status.success() && err.contains("with via points give the motion time"),
        "{err}"
    );
}
