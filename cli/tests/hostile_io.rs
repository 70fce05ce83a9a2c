//! Files and bad input, run as a user runs the binary: nothing a user has is lost (a full disk
//! leaves the old file, an output never overwrites an input), and no input is swallowed (a
//! truncated profile is warned about, `/dev/zero` is an error, empty via points and a stray
//! `--hold` are refused). Every failure exits with a message, never a panic or a signal.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod support;
use support::{flatarm, workspace};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The run exited with `code` (not killed by a signal), without a panic or an allocation
/// failure; its stderr.
fn exited(o: &Output, code: i32) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{:?}: {err}", o.status);
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "{err}"
    );
    err
}

/// A fresh folder for one test.
fn folder(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("hostile_io_{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A 64 KiB tmpfs mounted on a folder for one test, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mounts it, or prints why not and gives `None` (the test is then skipped).
    fn mount(name: &str) -> Option<Tmpfs> {
        let dir = folder(name);
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&dir)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("note: {name} skipped: mount -t tmpfs is refused here");
            return None;
        }
        Some(Tmpfs(dir))
    }

    /// Fills what is left of it with the file `filler`.
    fn fill(&self) {
        let mut f = fs::File::create(self.0.join("filler")).unwrap();
        let block = vec![b'x'; 4096];
        while std::io::Write::write_all(&mut f, &block).is_ok() {}
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A free decay of robots/2dof.yaml's passive joint (k 2.6e-3), as `identify` reads it.
fn decay_csv(path: &Path) {
    use flatarm::motion::simulate::{SimOptions, simulate_prescribed};
    let robot = flatarm_cli::robots::compiled("2dof.yaml").unwrap();
    let hold = |_t: f64, _q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]| {};
    let options = SimOptions {
        output_dt: 5e-3,
        ..SimOptions::default()
    };
    let traj = simulate_prescribed(robot, &hold, &[0.15], &[0.0], 12.0, &options).unwrap();
    let mut body = String::from("t,q\n");
    for s in &traj.samples {
        body += &format!("{},{:e}\n", s.t, s.q[1]);
    }
    fs::write(path, body).unwrap();
}

const MOTION: [&str; 6] = ["--from", "0,0", "--to", "90,0", "--time", "0.6"];

fn plan(robot: &str, extra: &[&str]) -> Output {
    let mut args = vec!["plan", robot];
    args.extend(MOTION);
    args.extend(extra);
    flatarm(&args)
}

fn simulate(extra: &[&str]) -> Output {
    let mut args = vec!["simulate", "robots/2dof.yaml"];
    args.extend(MOTION);
    args.extend(extra);
    flatarm(&args)
}

#[test]
fn identify_write_on_a_full_disk_keeps_the_robot_file() {
    let Some(disk) = Tmpfs::mount("full_identify") else {
        return;
    };
    let decay = folder("full_identify_decay").join("decay.csv");
    decay_csv(&decay);
    let robot = disk.0.join("2dof.yaml");
    let original = fs::read_to_string(workspace().join("robots/2dof.yaml"))
        .unwrap()
        .replace("stiffness: 2.6e-3", "stiffness: 2.86e-3");
    fs::write(&robot, &original).unwrap();
    disk.fill();
    let o = flatarm(&["identify", s(&robot), "--decay", s(&decay), "--write"]);
    let err = exited(&o, 1);
    assert!(
        err.contains("cannot write") && err.contains("2dof.yaml") && err.contains("unchanged"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(&robot).unwrap(), original);
    assert_eq!(names(&disk.0), ["2dof.yaml", "filler"]);
    // The fit is not lost with the write: it was printed first.
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(shown.contains("stiffness k = 2.6"), "{shown}");
}

/// A robot file in a fresh folder, and a decay CSV beside it made by `body` from a sound one.
fn identify_case(name: &str, body: impl Fn(&str) -> String) -> (PathBuf, PathBuf, String) {
    let dir = folder(name);
    let robot = dir.join("2dof.yaml");
    let original = fs::read_to_string(workspace().join("robots/2dof.yaml")).unwrap();
    fs::write(&robot, &original).unwrap();
    let decay = dir.join("decay.csv");
    decay_csv(&decay);
    let sound = fs::read_to_string(&decay).unwrap();
    fs::write(&decay, body(&sound)).unwrap();
    (robot, decay, original)
}

#[test]
fn identify_refuses_noise_and_never_writes_a_suspect_fit_unasked() {
    // Noise alone (a seeded sequence of +-1 mrad): refused, printed, not written.
    let noise = |sound: &str| {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut out = String::from("t,q\n");
        for (i, _) in sound.lines().skip(1).enumerate() {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            out += &format!(
                "{},{:e}\n",
                i as f64 * 5e-3,
                (x % 2001) as f64 * 1e-6 - 1e-3
            );
        }
        out
    };
    let (robot, decay, original) = identify_case("identify_noise", noise);
    let o = flatarm(&["identify", s(&robot), "--decay", s(&decay), "--write"]);
    let err = exited(&o, 1);
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(
        err.contains("cannot support k and c") && err.contains("nothing was written"),
        "{err}"
    );
    assert!(
        shown.contains("REFUSED") && shown.contains("mostly noise"),
        "{shown}"
    );
    assert_eq!(fs::read_to_string(&robot).unwrap(), original);

    // The sound decay with its times in ms: a clean fit of a k 1e-6 of the file's. Warned;
    // --write refuses it; --force writes it.
    let in_ms = |sound: &str| {
        let mut out = String::from("t,q\n");
        for line in sound.lines().skip(1) {
            let (t, q) = line.split_once(',').unwrap();
            out += &format!("{},{q}\n", 1e3 * t.parse::<f64>().unwrap());
        }
        out
    };
    let (robot, decay, original) = identify_case("identify_ms", in_ms);
    let o = flatarm(&["identify", s(&robot), "--decay", s(&decay)]);
    exited(&o, 0);
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(
        shown.contains("warning") && shown.contains("in ms"),
        "{shown}"
    );
    let o = flatarm(&["identify", s(&robot), "--decay", s(&decay), "--write"]);
    let err = exited(&o, 1);
    assert!(
        err.contains("not writing") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(&robot).unwrap(), original);
    let o = flatarm(&[
        "identify",
        s(&robot),
        "--decay",
        s(&decay),
        "--write",
        "--force",
    ]);
    exited(&o, 0);
    assert_ne!(fs::read_to_string(&robot).unwrap(), original);
}

#[test]
fn plan_on_a_full_disk_keeps_the_old_profile_and_writes_nothing_new() {
    let Some(disk) = Tmpfs::mount("full_plan") else {
        return;
    };
    let csv = disk.0.join("tau.csv");
    // 601 rows at 1 kHz fit (about 25 kB); 12,001 rows at 20 kHz do not.
    let o = plan("robots/2dof.yaml", &["--rate", "1000", "--csv", s(&csv)]);
    exited(&o, 0);
    let old = fs::read(&csv).unwrap();
    let o = plan("robots/2dof.yaml", &["--rate", "20000", "--csv", s(&csv)]);
    let err = exited(&o, 1);
    assert!(
        err.contains("cannot write") && err.contains("tau.csv") && err.contains("unchanged"),
        "{err}"
    );
    assert_eq!(fs::read(&csv).unwrap(), old);
    assert_eq!(names(&disk.0), ["tau.csv"]);
    // The kept profile still replays, without a warning.
    let o = simulate(&["--profile", s(&csv)]);
    let err = exited(&o, 0);
    assert!(!err.contains("warning"), "{err}");
    // A new file on a full disk: none at all afterwards.
    disk.fill();
    let new = disk.0.join("new.csv");
    let o = plan("robots/2dof.yaml", &["--csv", s(&new)]);
    let err = exited(&o, 1);
    assert!(err.contains("nothing was written"), "{err}");
    assert_eq!(names(&disk.0), ["filler", "tau.csv"]);
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_refused() {
    let dir = folder("clash");
    let robot = dir.join("2dof.yaml");
    fs::copy(workspace().join("robots/2dof.yaml"), &robot).unwrap();
    let original = fs::read(&robot).unwrap();
    // The robot file as the profile, spelt another way.
    let same = dir.join("sub/../2dof.yaml");
    fs::create_dir(dir.join("sub")).unwrap();
    let o = plan(s(&robot), &["--csv", s(&same)]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--csv") && err.contains("ROBOT") && err.contains(s(&same)),
        "{err}"
    );
    assert_eq!(fs::read(&robot).unwrap(), original);
    // Two outputs on one file, before anything is written.
    let a = dir.join("a.csv");
    let o = plan(s(&robot), &["--csv", s(&a), "--references", s(&a)]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--csv and --references both name") && err.contains(s(&a)),
        "{err}"
    );
    let o = plan(s(&robot), &["--csv", s(&a), "--svg", s(&robot)]);
    let err = exited(&o, 1);
    assert!(err.contains("--svg") && err.contains("ROBOT"), "{err}");
    assert_eq!(names(&dir), ["2dof.yaml", "sub"]);
    // A motion file as an output.
    let motion = dir.join("motion.yaml");
    fs::write(&motion, "from: [0, 0]\nto: [90, 0]\ntime: 0.6\n").unwrap();
    let o = flatarm(&[
        "plan",
        s(&robot),
        "--motion",
        s(&motion),
        "--csv",
        s(&a),
        "--references",
        s(&motion),
    ]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--references") && err.contains("--motion"),
        "{err}"
    );
    assert_eq!(
        fs::read_to_string(&motion).unwrap(),
        "from: [0, 0]\nto: [90, 0]\ntime: 0.6\n"
    );
    assert_eq!(fs::read(&robot).unwrap(), original);
    assert_eq!(names(&dir), ["2dof.yaml", "motion.yaml", "sub"]);
}

/// `report` and `compare` write `OUT/<robot>/`: a robot file among the files they write there
/// is refused before any work.
#[test]
fn a_robot_file_among_the_reports_files_is_refused() {
    let dir = folder("report_clash");
    fs::create_dir(dir.join("paper_2dof")).unwrap();
    let original = fs::read(workspace().join("robots/2dof.yaml")).unwrap();
    for file in ["datasheet.html", "compare_position_k.svg"] {
        let robot = dir.join("paper_2dof").join(file);
        fs::write(&robot, &original).unwrap();
        let o = if file.ends_with(".html") {
            flatarm(&["report", s(&robot), "--out", s(&dir)])
        } else {
            flatarm(&[
                "compare",
                s(&robot),
                "--from",
                "0,0",
                "--to",
                "90,0",
                "--time",
                "1",
                "--out",
                s(&dir),
            ])
        };
        let err = exited(&o, 1);
        assert!(
            err.contains("--out") && err.contains("ROBOT") && err.contains(file),
            "{err}"
        );
        assert_eq!(fs::read(&robot).unwrap(), original);
        fs::remove_file(&robot).unwrap();
    }
    assert!(names(&dir.join("paper_2dof")).is_empty());
}

#[test]
fn an_out_folder_that_is_a_file_is_refused_before_any_work() {
    let dir = folder("out_file");
    let file = dir.join("out");
    fs::write(&file, "mine\n").unwrap();
    let o = flatarm(&["report", "robots/2dof.yaml", "--out", s(&file)]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--out") && err.contains(s(&file)) && err.contains("not a folder"),
        "{err}"
    );
    let o = flatarm(&[
        "compare",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
        "--time",
        "1",
        "--out",
        s(&file),
    ]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--out") && err.contains("not a folder"),
        "{err}"
    );
    // OUT/<robot> a file: refused too, before the sweep and the runs.
    let robot_dir = dir.join("paper_2dof");
    fs::write(&robot_dir, "mine too\n").unwrap();
    let o = flatarm(&[
        "compare",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
        "--time",
        "1",
        "--out",
        s(&dir),
    ]);
    let err = exited(&o, 1);
    assert!(
        err.contains("paper_2dof") && err.contains("not a folder"),
        "{err}"
    );
    let o = flatarm(&["report", "robots/2dof.yaml", "--out", s(&dir)]);
    let err = exited(&o, 1);
    assert!(
        err.contains("paper_2dof") && err.contains("not a folder"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(&file).unwrap(), "mine\n");
    assert_eq!(fs::read_to_string(&robot_dir).unwrap(), "mine too\n");
}

#[test]
fn a_truncated_profile_is_warned_about() {
    let dir = folder("cut");
    let csv = dir.join("tau.csv");
    exited(
        &plan("robots/2dof.yaml", &["--rate", "1000", "--csv", s(&csv)]),
        0,
    );
    // The whole profile replays quietly.
    let err = exited(&simulate(&["--profile", s(&csv)]), 0);
    assert!(!err.contains("warning"), "{err}");
    // Cut at 0.3 s, as a full disk leaves it.
    let text = fs::read_to_string(&csv).unwrap();
    let cut: String = text.lines().take(302).map(|l| format!("{l}\n")).collect();
    let short = dir.join("short.csv");
    fs::write(&short, cut).unwrap();
    let o = simulate(&["--profile", s(&short)]);
    let err = exited(&o, 0);
    assert!(
        err.contains("warning: ")
            && err.contains(s(&short))
            && err.contains("ends at 0.3 s")
            && err.contains("before the motion's t_f = 0.6 s (--time)")
            && err.contains("on torques")
            && err.contains("looks truncated"),
        "{err}"
    );
    // The whole profile against a shorter --time: a warning of another kind.
    let mut args = vec![
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
    ];
    args.extend(["--time", "0.5", "--profile", s(&csv)]);
    let err = exited(&flatarm(&args), 0);
    assert!(
        err.contains("after the motion's t_f = 0.5 s") && !err.contains("truncated"),
        "{err}"
    );
}

#[test]
fn files_without_bounds_are_refused_with_the_bound() {
    let dir = folder("unbounded");
    let csv = dir.join("tau.csv");
    let bound = "a line longer than 1 MiB, the most flatarm reads in one line";
    for (args, file) in [
        (vec!["check", "/dev/zero"], "/dev/zero"),
        (
            vec![
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "90,0",
                "--time",
                "0.6",
                "--profile",
                "/dev/zero",
            ],
            "/dev/zero",
        ),
        (
            vec![
                "simulate",
                "robots/2dof.yaml",
                "--from",
                "0,0",
                "--to",
                "90,0",
                "--time",
                "0.6",
                "--servo",
                "1,0.1",
                "--references",
                "/dev/zero",
            ],
            "/dev/zero",
        ),
        (
            vec!["identify", "robots/2dof.yaml", "--decay", "/dev/zero"],
            "/dev/zero",
        ),
        (
            vec![
                "plan",
                "robots/2dof.yaml",
                "--motion",
                "/dev/zero",
                "--csv",
                s(&csv),
            ],
            "/dev/zero",
        ),
    ] {
        let err = exited(&flatarm(&args), 1);
        assert!(err.contains(file) && err.contains(bound), "{args:?}: {err}");
    }
    let o = simulate(&["--profile", "/dev/urandom"]);
    let err = exited(&o, 1);
    assert!(
        err.contains("/dev/urandom") && err.contains("not UTF-8 text"),
        "{err}"
    );
    assert!(names(&dir).is_empty());
}

#[test]
fn empty_via_points_and_a_stray_hold_are_refused() {
    for via in ["", ";", " ; "] {
        let o = simulate(&["--via", via]);
        let err = exited(&o, 2);
        assert!(
            err.contains("--via") && err.contains("has no via point: write ANGLES@TIME"),
            "{via:?}: {err}"
        );
    }
    let o = simulate(&["--hold"]);
    let err = exited(&o, 1);
    assert!(
        err.contains("--hold") && err.contains("--profile only"),
        "{err}"
    );
}

/// A sweep long enough for plain progress lines, with stderr piped: the lines come at most one
/// every 5 s and none in the first 5 s, so their number is bounded by the run's wall time (at
/// least one once it has run 6 s; the bound holds on a faster machine too).
#[test]
fn a_long_run_off_a_terminal_prints_plain_progress_lines() {
    let dir = folder("progress");
    let start = std::time::Instant::now();
    let o = flatarm(&[
        "compare",
        "robots/4dof.yaml",
        "--from",
        "-20,-20,-20,0",
        "--to",
        "185,35,20,0",
        "--time",
        "3",
        "--points",
        "17",
        "--out",
        s(&dir),
    ]);
    let seconds = start.elapsed().as_secs_f64();
    let err = exited(&o, 0);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("compare: ")).collect();
    for l in &lines {
        assert!(
            l.ends_with(" of 306 simulations)") && l.contains(" % ("),
            "{err}"
        );
    }
    assert!(lines.len() as f64 <= seconds / 5.0, "{seconds} s: {err}");
    if seconds > 6.0 {
        assert!(!lines.is_empty(), "{seconds} s: {err}");
    }
    // No bar's control characters in a log.
    assert!(!err.contains('\r') && !err.contains('\x1b'), "{err:?}");
}

#[test]
fn what_can_be_planned_is_one_rule_at_every_entry() {
    // R = 5 on one passive joint: least degree 25, the planner's cap; the default stays there.
    let o = flatarm(&[
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
        "--time",
        "2",
        "--robust",
        "5",
    ]);
    exited(&o, 0);
    // R = 3 on two passive joints needs 29: refused by the law's rule, not by the planner's.
    let o = flatarm(&[
        "plan",
        "robots/3dof_two_springs.yaml",
        "--from",
        "0,0,0",
        "--to",
        "90,0,0",
        "--time",
        "2",
        "--robust",
        "3",
        "--csv",
        s(&folder("caps").join("x.csv")),
    ]);
    let err = exited(&o, 1);
    assert!(
        err.contains("degree at least 29") && err.contains("lower robustness order"),
        "{err}"
    );
    // order:M is capped where core caps it.
    let o = simulate(&["--law", "order:12"]);
    let err = exited(&o, 2);
    assert!(err.contains("at most 8"), "{err}");
}
