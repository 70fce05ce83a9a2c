//! The README's command lines run as written: every `flatarm ...` line of an indented example
//! that names a robot of `robots/` (not the `ROBOT.yaml` synopses) is run in a scratch folder
//! holding a copy of `robots/` (so that `identify --write` edits the copy) and must succeed.
//! The decay that the README makes with `cargo run --example decay` is simulated here the same
//! way, by the library.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod support;
use support::workspace;

/// The words of a shell line: blanks split, single quotes group, a `#` after a blank starts a
/// comment.
fn words(line: &str) -> Vec<String> {
    let (mut out, mut word, mut quoted, mut started) = (Vec::new(), String::new(), false, false);
    let mut previous = ' ';
    for ch in line.chars() {
        match ch {
            '\'' => {
                quoted = !quoted;
                started = true;
            }
            '#' if !quoted && previous == ' ' => break,
            c if c.is_whitespace() && !quoted => {
                if started {
                    out.push(std::mem::take(&mut word));
                    started = false;
                }
            }
            c => {
                word.push(c);
                started = true;
            }
        }
        previous = ch;
    }
    if started {
        out.push(word);
    }
    out
}

/// A free decay of robots/2dof.yaml's passive joint, as the README's `decay` example writes it
/// (motor held, the joint deflected and let go, sampled at 100 Hz).
fn decay_csv(path: &Path) {
    use flatarm::motion::simulate::{SimOptions, simulate_prescribed};
    let robot = flatarm_cli::robots::compiled("2dof.yaml").unwrap();
    let hold = |_t: f64, _q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]| {};
    let options = SimOptions {
        output_dt: 1e-2,
        ..SimOptions::default()
    };
    let traj =
        simulate_prescribed(robot, &hold, &[10f64.to_radians()], &[0.0], 15.0, &options).unwrap();
    let mut body = String::from("t,q\n");
    for s in &traj.samples {
        body += &format!("{},{:e}\n", s.t, s.q[1]);
    }
    fs::write(path, body).unwrap();
}

#[test]
fn every_readme_command_line_runs() {
    let readme = fs::read_to_string(workspace().join("README.md")).unwrap();
    let lines: Vec<Vec<String>> = readme
        .lines()
        .filter_map(|l| l.strip_prefix("    flatarm "))
        .filter(|l| l.contains("robots/") && !l.contains("ROBOT.yaml"))
        .map(words)
        .collect();
    assert!(lines.len() >= 8, "{lines:?}");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("readme");
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(dir.join("robots")).unwrap();
    for e in fs::read_dir(workspace().join("robots")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "yaml") {
            fs::copy(&p, dir.join("robots").join(p.file_name().unwrap())).unwrap();
        }
    }
    decay_csv(&dir.join("decay.csv"));
    for args in &lines {
        let o = Command::new(env!("CARGO_BIN_EXE_flatarm"))
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "flatarm {}: {err}", args.join(" "));
        assert!(!err.contains("panicked"), "{err}");
    }
}
