//! The `flatarm` binary run as a user runs it, from the workspace root: what the command-line
//! tests share.
#![allow(dead_code)] // each test file uses its part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root, where `robots/` is.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `flatarm ARGS` from the workspace root.
pub fn flatarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flatarm"))
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the binary runs")
}

/// The run's standard output and standard error, as text.
pub fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A path for a test's scratch file in the target's temporary folder.
pub fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}
