//! Writes `generated/<robot>.rs` for every `robots/*.yaml`, so that a change of the generator or of
//! a robot shows up as a readable diff. `--check` only compares and fails on a stale copy.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let check = std::env::args().any(|a| a == "--check");
    let root = workspace_root();
    let robots = root.join("robots");
    let mut entries: Vec<PathBuf> = match std::fs::read_dir(&robots) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .collect(),
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", robots.display());
            return ExitCode::FAILURE;
        }
    };
    entries.sort();
    let mut failed = false;
    for path in entries {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let display = format!("robots/{stem}.yaml");
        let out = root.join("generated").join(format!("{stem}.rs"));
        let text = match flatarm_codegen::load(&path, &display)
            .and_then(|m| flatarm_codegen::generate_file(&m))
        {
            Ok(t) => t,
            Err(e) => {
                eprintln!("error: {e}");
                failed = true;
                continue;
            }
        };
        let current = std::fs::read_to_string(&out).unwrap_or_default();
        if current == text {
            println!("up to date  generated/{stem}.rs");
        } else if check {
            eprintln!(
                "stale       generated/{stem}.rs (run `{}`)",
                flatarm_codegen::REFRESH_COMMAND
            );
            failed = true;
        } else if let Err(e) = std::fs::write(&out, &text) {
            eprintln!("error: cannot write {}: {e}", out.display());
            failed = true;
        } else {
            println!("wrote       generated/{stem}.rs");
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// The workspace root: the parent of this crate's manifest directory.
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}
