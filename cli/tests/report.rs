//! Reports (issue 4): the files are produced, the plots contain the data they claim, the HTML has
//! every section and embeds every plot, and the datasheet's numbers are the simulation's.

use flatarm::job::{self, Job};
use flatarm_cli::datasheet::fmt_sig;
use flatarm_cli::dynamic::DynamicRobot;
use flatarm_cli::figures::{self, MotionSpec};
use std::path::PathBuf;

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn lines_in(svg: &str) -> usize {
    svg.matches("<polyline class=\"line ").count()
}

#[test]
fn a_report_has_every_plot_and_section_and_the_simulations_numbers() {
    let root = workspace();
    let robot = DynamicRobot::load(&root.join("robots/4dof.yaml"), "robots/4dof.yaml").unwrap();
    let motion = MotionSpec {
        from_deg: vec![-20.0, -20.0, -20.0, 0.0],
        to_deg: vec![185.0, 35.0, 20.0, 0.0],
        time: 0.5,
        window: 1.5,
    };
    let scenarios = figures::default_scenarios(1);
    let dir = out_dir("report_4dof");
    let rep = figures::report(&robot, &motion, &scenarios, &dir).unwrap_or_else(|e| panic!("{e}"));
    let html = std::fs::read_to_string(&rep.html).unwrap();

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
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    assert_eq!(rep.svgs.len(), 2 + 4 + 3 + 1);
    for p in &rep.svgs {
        let svg = std::fs::read_to_string(p).unwrap();
        // One line per scenario, plus the rigid reference on the path plot.
        let want = scenarios.len() + usize::from(p.ends_with("tip_path.svg"));
        assert_eq!(lines_in(&svg), want, "{}: one line per series", p.display());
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
        "equations",
        "vibration",
        "plots",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    assert!(!html.contains("<script"), "self-contained, no script");

    // The datasheet's numbers are the simulation's: an independent run of the same job.
    for (s, m) in &rep.rows {
        let mut j = Job::new(
            motion.from_deg.iter().map(|d| d.to_radians()).collect(),
            motion.to_deg.iter().map(|d| d.to_radians()).collect(),
            0.5,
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

#[test]
fn the_cli_report_and_main_job_write_their_files() {
    let dir = out_dir("report_cli");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flatarm"))
        .args(["report", "robots/2dof.yaml", "--out", dir.to_str().unwrap()])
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

/// The workspace root, where robots/ is.
fn workspace() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}
