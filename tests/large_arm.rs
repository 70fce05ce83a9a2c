//! The largest arm the format allows builds in a user's crate: tests/arm64/ expands
//! `flat_robot!("../../../benches/robots/64dof.yaml")` (64 links, 63 motors) in a plain debug build
//! with full debug info, as `cargo build` does. That build used to crash rustc: every entry of the
//! mass matrix had its own `let`, each `let` opens a nested debug scope, and at 56 to 64 links the
//! nesting overflowed the stack of LLVM's debug-info pass. The generated code now has a few
//! hundred bindings per function at most (the recursion over the links) and the mass matrix's
//! entries come from one loop.
//!
//! The crate is built by the same cargo into `<target>/tmp/user-crates`, beside tests/no_std.rs's
//! crate, so that the proc macro's dependencies are compiled once for both; it is then run
//! on random states: its mass matrix, Coriolis and gravity vectors, tip and motor-torque recursion
//! must match `flatarm::model::newton_euler`'s Newton-Euler to 1e-12 relative, like tests/dynamics.rs.

mod common;
use common::{Rng, TOL, rel, root};
use flatarm::model::newton_euler;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

fn manifest() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/arm64/Cargo.toml")
}

fn target_dir() -> PathBuf {
    // Shared with tests/no_std.rs: the proc macro's dependencies are then compiled once.
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-crates")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn a_64_link_arm_builds_in_debug_and_matches_newton_euler() {
    let started = Instant::now();
    let out = Command::new(env!("CARGO"))
        .arg("build")
        .arg("--manifest-path")
        .arg(manifest())
        .arg("--target-dir")
        .arg(target_dir())
        .env("CARGO_TERM_COLOR", "never")
        // The outer build's settings are not this crate's business.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "the 64-link crate must build in debug:\n{}",
        text(&out.stderr)
    );
    eprintln!("debug build: {:.1} s", started.elapsed().as_secs_f64());

    let model = flatarm_codegen::load(
        &root().join("benches/robots/64dof.yaml"),
        "benches/robots/64dof.yaml",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let spec = model.robot.spec();
    let n = spec.dof();
    let m0 = spec.motors() - 1;
    assert_eq!(n, 64);

    // Random states, written for the binary.
    let mut rng = Rng::new(64);
    let states: Vec<[Vec<f64>; 3]> = (0..20)
        .map(|_| {
            [
                (0..n).map(|_| rng.range(-3.2, 3.2)).collect(),
                (0..n).map(|_| rng.range(-8.0, 8.0)).collect(),
                (0..n).map(|_| rng.range(-20.0, 20.0)).collect(),
            ]
        })
        .collect();
    let tail_torques: Vec<f64> = states.iter().map(|_| rng.range(-0.1, 0.1)).collect();
    let mut input = String::new();
    for (s, t) in states.iter().zip(&tail_torques) {
        for x in s.iter().flatten().chain([t]) {
            input.push_str(&format!("{x:?} "));
        }
        input.push('\n');
    }
    let exe = target_dir().join("debug").join(format!(
        "flatarm-arm64-check{}",
        std::env::consts::EXE_SUFFIX
    ));
    let mut child = Command::new(&exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{}: {e}", exe.display()));
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write states");
    let run = child.wait_with_output().expect("the binary runs");
    assert!(run.status.success(), "{}", text(&run.stderr));
    let lines: Vec<Vec<f64>> = text(&run.stdout)
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|w| w.parse().expect("a number"))
                .collect()
        })
        .collect();
    assert_eq!(lines.len(), states.len());

    let mut m_ref = vec![0.0; n * n];
    newton_euler::mass_matrix(&spec, &vec![0.0; n], &mut m_ref);
    let j_scale = m_ref.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let mut worst: (f64, &str) = (0.0, "");
    for (([q, qd, qdd], &tail), got) in states.iter().zip(&tail_torques).zip(&lines) {
        assert_eq!(got.len(), n * n + 2 * n + 2 + m0 + 1);
        let (m, rest) = got.split_at(n * n);
        let (b, rest) = rest.split_at(n);
        let (g, rest) = rest.split_at(n);
        let (tip, tau) = rest.split_at(2);
        newton_euler::mass_matrix(&spec, q, &mut m_ref);
        let mut v = vec![0.0; n];
        let mut checks: Vec<(&str, f64, f64, f64)> = Vec::new();
        for i in 0..n * n {
            checks.push(("M", m[i], m_ref[i], j_scale));
        }
        newton_euler::coriolis(&spec, q, qd, &mut v);
        for i in 0..n {
            checks.push(("b", b[i], v[i], 64.0 * j_scale));
        }
        newton_euler::gravity(&spec, q, &mut v);
        for i in 0..n {
            checks.push(("g", g[i], v[i], j_scale));
        }
        let tip_ref = newton_euler::tip(&spec, q);
        checks.push(("tip x", tip[0], tip_ref[0], 1.0));
        checks.push(("tip y", tip[1], tip_ref[1], 1.0));
        let prox: Vec<[f64; 3]> = (0..m0).map(|k| [q[k], qd[k], qdd[k]]).collect();
        let mut tau_ref = vec![0.0; m0 + 1];
        newton_euler::motor_torques(&spec, &prox, tail, 0.0, &mut tau_ref);
        // The scales of tests/common: entries that cancel compare against the largest inertia.
        let g_scale = spec.gravity.max(1.0) * j_scale;
        for i in 0..=m0 {
            checks.push(("tau", tau[i], tau_ref[i], g_scale.max(1e-3)));
        }
        for (what, a, b, scale) in checks {
            let e = rel(a, b, scale);
            assert!(e < TOL, "{what}: {a} vs reference {b} ({e:e})");
            if e > worst.0 {
                worst = (e, what);
            }
        }
    }
    eprintln!(
        "64 links, debug build: worst relative error {:e} ({})",
        worst.0, worst.1
    );
}
