//! `flatarm` with `default-features = false` is `no_std`: the crate in tests/nostd/ (a
//! `#![no_std]` library that expands `flat_robot!("../../../robots/4dof.yaml")` and calls the
//! generated mass matrix, motor torques and `FlatRobot` methods) must build.
//!
//! Only the host target is installed, so the crate cannot be built for a bare-metal target.
//! Instead it defines its own `#[panic_handler]`: `std` has one too, so the build fails with a
//! duplicate `panic_impl` lang item if anything in its dependency graph links `std` (see
//! tests/nostd/src/lib.rs). `tripwire_fires` shows that this check works, and
//! `dependency_tree_is_no_std` that the only crates compiled for the target are flatarm and libm,
//! with none of flatarm's features (no `std`, no nalgebra).
//!
//! The crate is built by the same cargo into `<target>/tmp/user-crates` (shared with
//! tests/large_arm.rs's crate), so that it neither competes for
//! the main build directory's lock nor leaves a `target/` in the source tree. A cold build compiles
//! syn, serde and yaml_serde for the proc macro (timings in docs/performance.md, "no_std"); later
//! runs are incremental.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn manifest() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/nostd/Cargo.toml")
}

fn target_dir() -> PathBuf {
    // Shared with tests/large_arm.rs: the proc macro's dependencies are then compiled once.
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-crates")
}

/// `cargo <args> --manifest-path tests/nostd/Cargo.toml`, with the cargo that runs these tests.
fn cargo(args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(args)
        .arg("--manifest-path")
        .arg(manifest())
        .env("CARGO_TERM_COLOR", "never")
        // The outer build's settings are not this crate's business.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR");
    cmd.output().expect("cargo runs")
}

fn build(extra: &[&str]) -> Output {
    let target = target_dir();
    let mut args = vec![
        "build",
        "--target-dir",
        target.to_str().expect("UTF-8 target dir"),
    ];
    args.extend_from_slice(extra);
    cargo(&args)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The crate builds as `#![no_std]` with its own panic handler; then, with `std` pulled in on
/// purpose (`--features tripwire-std`), the same crate must fail with the duplicate lang item,
/// which shows that the first build really had no `std` anywhere in its graph. Sequential in one
/// test so that the two builds do not wait on each other's lock.
#[test]
fn builds_without_std_and_tripwire_fires() {
    let out = build(&[]);
    assert!(
        out.status.success(),
        "the no_std crate must build:\n{}",
        text(&out.stderr)
    );

    let out = build(&["--features", "tripwire-std"]);
    let stderr = text(&out.stderr);
    assert!(
        !out.status.success(),
        "with std pulled in the build must fail:\n{stderr}"
    );
    assert!(
        stderr.contains("duplicate lang item") && stderr.contains("panic_impl"),
        "it must fail because of std's panic handler, not for another reason:\n{stderr}"
    );
}

/// What is compiled for the target (normal edges, proc macros and their host-only dependencies
/// left out): exactly this crate, flatarm with no features, flatarm-core, libm and thiserror's
/// no_std runtime part.
#[test]
fn dependency_tree_is_no_std() {
    let out = cargo(&[
        "tree",
        "--edges",
        "normal,no-proc-macro",
        "--prefix",
        "none",
        "--format",
        "{p} [{f}]",
    ]);
    let tree = text(&out.stdout);
    assert!(
        out.status.success(),
        "cargo tree failed:\n{}",
        text(&out.stderr)
    );
    let mut names: Vec<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(
        names,
        [
            "flatarm",
            "flatarm-core",
            "flatarm-nostd-check",
            "libm",
            "thiserror"
        ],
        "unexpected target-side dependencies:\n{tree}"
    );
    let flatarm = tree
        .lines()
        .find(|l| l.starts_with("flatarm v"))
        .expect("flatarm is listed");
    assert!(
        flatarm.ends_with("[]"),
        "flatarm must have no features enabled: {flatarm}"
    );

    // And nowhere in the whole graph, proc-macro side included, is there nalgebra.
    let out = cargo(&["tree", "--edges", "normal", "--prefix", "none"]);
    let all = text(&out.stdout);
    assert!(
        out.status.success(),
        "cargo tree failed:\n{}",
        text(&out.stderr)
    );
    assert!(
        !all.contains("nalgebra"),
        "nalgebra must not be in the graph:\n{all}"
    );
}

/// The real failure the tripwire is there for: flatarm's `std` feature (nalgebra, planning,
/// simulation) switched on fails the build. Ignored by default because it compiles nalgebra
/// (about 25 s more); run with `cargo test --test no_std -- --ignored`. It also adds nalgebra to
/// tests/nostd/Cargo.lock, which the next ordinary build takes out again.
#[test]
#[ignore = "compiles nalgebra; run with --ignored"]
fn flatarm_std_feature_trips_the_check() {
    let out = build(&["--features", "flatarm/std"]);
    let stderr = text(&out.stderr);
    assert!(
        !out.status.success(),
        "flatarm with std must not build here:\n{stderr}"
    );
    assert!(
        stderr.contains("duplicate lang item") && stderr.contains("which `flatarm` depends on"),
        "it must fail because flatarm brings in std:\n{stderr}"
    );
}
