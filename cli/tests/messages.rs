//! What the command line says about itself and its runs (regressions from trying it as a new user
//! would): the bare command's help says what the main job does, a replayed CSV profile is
//! titled as such, not with a law that was not used, a bad rate or a motion time in milliseconds
//! is refused before anything is planned, and an open-loop run that only shows the integrator's
//! error grown by an unstable open loop says so.

use std::path::PathBuf;

mod support;
use support::flatarm;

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

#[test]
fn a_bad_rate_or_a_motion_time_in_milliseconds_is_refused_before_planning() {
    let base = [
        "plan",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
        "--csv",
    ];
    let csv = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("messages_refused.csv");
    let mut args: Vec<&str> = base.to_vec();
    args.extend([csv.to_str().unwrap(), "--time", "1", "--rate", "0"]);
    let o = flatarm(&args);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(!o.status.success());
    assert!(err.contains("sampling rate 0 Hz is not valid"), "{err}");
    assert!(out.is_empty(), "nothing planned is printed: {out}");
    let mut args: Vec<&str> = base.to_vec();
    args.extend([csv.to_str().unwrap(), "--time", "600000"]);
    let o = flatarm(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("at most 1000 s"), "{err}");
}

#[test]
fn an_open_loop_error_grown_from_the_integrators_is_warned_about() {
    let (from, mut to) = (vec!["0"; 16].join(","), vec!["10"; 15]);
    to.push("0");
    let to = to.join(",");
    let args = [
        "simulate",
        "benches/robots/16dof.yaml",
        "--from",
        &from,
        "--to",
        &to,
        "--time",
        "2",
        "--window",
        "0.5",
    ];
    let o = flatarm(&args);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.starts_with("warning: this open-loop motion amplifies small errors"),
        "{out}"
    );
    assert!(out.contains("--servo KP,KD"), "{out}");
    // With a servo there is nothing to warn about.
    let mut servoed = args.to_vec();
    servoed.extend(["--servo", "0.1,0.005"]);
    let o = flatarm(&servoed);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(!out.contains("warning"), "{out}");
}
