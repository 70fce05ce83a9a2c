//! The command line's online replanning: `plan --retarget / --stop-at` write the whole torque
//! profile and the references, which `simulate --profile` replays to rest at the new target;
//! `simulate --retarget / --stop-at` run the timeline; `simulate --replan-every` is feedback by
//! replanning against a plant whose stiffness is off, and meets its targets; bad online
//! arguments get an error, not a panic.

mod support;
use support::{flatarm, text, tmp};

/// The number after `key` in `text` (the first one).
fn number_after(text: &str, key: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("no `{key}` in {text}"))
        + key.len();
    text[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .find(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no number after `{key}` in {text}"))
}

#[test]
fn plan_with_a_retarget_writes_a_profile_that_rests_at_the_new_target() {
    let csv = tmp("online_retarget.csv");
    let refs = tmp("online_retarget_refs.csv");
    let o = flatarm(&[
        "plan",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--retarget",
        "90,0@0.3",
        "--rate",
        "2000",
        "--csv",
        csv.to_str().unwrap(),
        "--references",
        refs.to_str().unwrap(),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("at 0.3000 s: retarget to 90.00,0.00 deg"),
        "{out}"
    );
    assert!(
        out.contains("at rest from 0.9000 s at 90.000,0.000 deg"),
        "{out}"
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 1801, "header and 0.9 s at 2 kHz");
    let header = std::fs::read_to_string(&refs).unwrap();
    assert!(
        header.starts_with("t,q_1,qd_1,qdd_1") || header.starts_with("t,q_1"),
        "{header}"
    );
    // Replayed on the model: at rest at 90 deg, nothing left.
    let o = flatarm(&[
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "90,0",
        "--time",
        "0.9",
        "--profile",
        csv.to_str().unwrap(),
        "--hold",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let residual = number_after(&out, "residual ");
    assert!(residual < 1e-3, "{out}");
}

#[test]
fn simulate_runs_retargets_and_stops_open_loop_and_in_position_mode() {
    let o = flatarm(&[
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
        "--retarget",
        "90,0@0.3",
        "--retarget",
        "120,0@0.6",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("at 0.6000 s: retarget to 120.00,0.00 deg"),
        "{out}"
    );
    assert!(out.contains("t_f = 1.2 s"), "{out}");
    assert!(number_after(&out, "residual ") < 1e-4, "{out}");
    // A stop of the 4-DOF in ideal position control: to rest, within the limits.
    let o = flatarm(&[
        "simulate",
        "robots/4dof.yaml",
        "--from",
        "-20,-20,-20,0",
        "--to",
        "185,35,20,0",
        "--time",
        "0.8",
        "--stop-at",
        "0.4",
        "--mode",
        "position",
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("at 0.4000 s: stop"), "{out}");
    assert!(number_after(&out, "residual ") < 1e-4, "{out}");
    let peak3 = number_after(&out, "motor 3: peak ");
    assert!(peak3 <= 0.8 + 1e-9, "motor 3 within 0.8 N m: {out}");
}

/// `simulate` of the feedback figures' motion (the 2-DOF, 0 -> 180 deg in 1 s) with `extra`.
fn feedback_run<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "1",
    ];
    args.extend_from_slice(extra);
    args
}

/// The feedback targets on the 2-DOF (0 -> 180 deg in 1 s): <= 0.01 deg from 1 s after
/// t_f for a plant stiffness off by +10 %, -10 % and +20 %, <= 0.02 deg with 0.01 deg of encoder
/// noise, at a peak torque no higher than the open-loop law's (0.0107 N m).
#[test]
fn feedback_by_replanning_meets_the_targets() {
    let run_every = |every: &str, k: &str, extra: &[&str]| {
        let mut args = feedback_run(&["--replan-every", every, "--plant-k-error", k, "--json"]);
        args.extend_from_slice(extra);
        let o = flatarm(&args);
        let (out, err) = text(&o);
        assert!(o.status.success(), "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        (
            v["passive_residual_deg"].as_f64().unwrap(),
            v["peak_torque_nm"].as_f64().unwrap(),
            v["open_loop_peak_torque_nm"].as_f64().unwrap(),
        )
    };
    let run = |k: &str, extra: &[&str]| run_every("0.02", k, extra);
    // One replan at 0 and none after: the open-loop law.
    let (open_loop, sampled, open_loop_peak) = run_every("100", "10%", &[]);
    assert!(open_loop > 1.0, "open loop leaves degrees: {open_loop}");
    assert!(sampled <= open_loop_peak && sampled > 0.999 * open_loop_peak);
    for k in ["10%", "-10%", "20%"] {
        let (r, peak, _) = run(k, &[]);
        assert!(r <= 0.01, "k {k}: {r} deg");
        assert!(peak <= open_loop_peak, "k {k}: {peak} N m");
        let (r, peak, _) = run(k, &["--encoder-noise", "0.01"]);
        assert!(r <= 0.02, "k {k} with noise: {r} deg");
        assert!(peak <= open_loop_peak, "k {k} with noise: {peak} N m");
    }
}

/// Feedback by replanning under a robust law runs, and warns that it has been seen to diverge,
/// naming the law that converges; under the exact law there is no such warning.
#[test]
fn feedback_under_a_robust_law_warns() {
    let args = |law: &'static str, degree: &'static str| {
        feedback_run(&[
            "--law",
            law,
            "--degree",
            degree,
            "--replan-every",
            "100",
            "--plant-k-error",
            "10%",
        ])
    };
    let o = flatarm(&args("robust:2", "13"));
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("feedback by replanning"), "{out}");
    assert!(
        err.contains("warning: feedback by replanning under the robust law R = 2")
            && err.contains("--law exact converges"),
        "{err}"
    );
    let o = flatarm(&args("exact", "9"));
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
}

#[test]
fn bad_online_arguments_are_errors() {
    let base = [
        "simulate",
        "robots/2dof.yaml",
        "--from",
        "0,0",
        "--to",
        "180,0",
        "--time",
        "0.6",
    ];
    for (extra, says) in [
        (vec!["--retarget", "90,0@0.9"], "after the motion has ended"),
        (vec!["--retarget", "90@0.3"], "2 joints"),
        (vec!["--retarget", "90,5@0.3"], "passive joint 2"),
        (
            vec!["--retarget", "90,0@0.3;100,0@0.4"],
            "one target per --retarget",
        ),
        (vec!["--encoder-noise", "0.01"], "--replan-every"),
        (
            vec!["--replan-every", "0.02", "--retarget", "90,0@0.3"],
            "drop --retarget",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter());
        let o = flatarm(&args);
        let (out, err) = text(&o);
        assert!(!o.status.success(), "{extra:?}: {out}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A stop needs limits: the vertical 2-DOF's file has none.
    let o = flatarm(&[
        "simulate",
        "robots/2dof_vertical.yaml",
        "--from",
        "-150,0",
        "--to",
        "-30,0",
        "--time",
        "0.8",
        "--stop-at",
        "0.4",
    ]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("motor limits"), "{err}");
}
