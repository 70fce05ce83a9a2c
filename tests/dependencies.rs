//! A library user who writes `flatarm = "0.1"` gets the runtime, not the command line: with its
//! default features, flatarm's dependency tree holds none of the CLI's crates.

use std::process::Command;

#[test]
fn default_features_pull_in_no_cli_dependency() {
    let out = Command::new(env!("CARGO"))
        .args([
            "tree", "-p", "flatarm", "--edges", "normal", "--prefix", "none", "--format", "{p}",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("CARGO_TERM_COLOR", "never")
        .output()
        .expect("cargo runs");
    let tree = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names: Vec<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(
        names.contains(&"nalgebra") && names.contains(&"flatarm-core"),
        "{tree}"
    );
    for cli in [
        "clap",
        "plotters",
        "askama",
        "csv",
        "serde_json",
        "flatarm-cli",
        "anyhow",
    ] {
        assert!(
            !names.contains(&cli),
            "flatarm's default features pull in {cli}:\n{tree}"
        );
    }
}
