//! What the command line says about itself and its runs (regressions from trying it as a new user
//! would): the bare command's help says what the main job does, and a replayed CSV profile is
//! titled as such, not with a law that was not used.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn flatarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flatarm"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .output()
        .expect("the binary runs")
}

#[test]
fn help_says_what_the_main_job_does() {
    let o = flatarm(&["--help"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for what in [
        "check report",
        "plan and simulate",
        "figures",
        "datasheet",
        "summary",
    ] {
        assert!(
            out.contains(what),
            "--help does not mention {what:?}:\n{out}"
        );
    }
    assert!(
        !out.contains("checks every robot in robots/ and print"),
        "{out}"
    );
}

#[test]
fn a_replayed_profile_is_titled_as_a_profile() {
    let csv: PathBuf = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("messages_profile.csv");
    let csv_s = csv.to_str().unwrap();
    let motion = ["--from", "0,0", "--to", "90,0", "--time", "0.6"];
    let mut plan = vec![
        "plan",
        "robots/2dof.yaml",
        "--law",
        "first-order",
        "--rate",
        "2000",
    ];
    plan.extend(motion);
    plan.extend(["--csv", csv_s]);
    let o = flatarm(&plan);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut sim = vec!["simulate", "robots/2dof.yaml", "--profile", csv_s];
    sim.extend(motion);
    let o = flatarm(&sim);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let title = out
        .lines()
        .find(|l| l.starts_with("paper_2dof:"))
        .unwrap_or_default();
    assert!(
        title.contains(&format!("torque profile {csv_s}")),
        "{title}"
    );
    assert!(!title.contains("law"), "no law was used: {title}");
    sim.push("--json");
    let o = flatarm(&sim);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON document");
    assert_eq!(json["profile"], csv_s);
    assert!(json["law"].is_null(), "{json}");
}
