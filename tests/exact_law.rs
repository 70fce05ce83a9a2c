//! The exact law and the robust laws against an independent truth: their profiles, sampled as
//! `flatarm plan` writes them (from the generated code), replayed with linear interpolation
//! through the numeric Newton-Euler model of the same YAML (`ReferenceRobot`, not the generated
//! code); the replay-error estimate of `plan` against that replay; and every new law on every
//! robot of `robots/` (p = 1 and p = 2, horizontal and vertical), in torque and in position mode.

use flatarm::experiments::metrics;
use flatarm::model::newton_euler::ReferenceRobot;
use flatarm::motion::laws::{self, Law, Mode, Motion};
use flatarm::motion::plan::Plan;
use flatarm::motion::simulate::{
    AfterEnd, SampledProfile, SimOptions, Trajectory, simulate, simulate_prescribed,
};
use flatarm::{FlatRobot, Spec};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
}
use robots::{Paper2dof, Paper4dof};

fn deg(x: &[f64]) -> Vec<f64> {
    x.iter().map(|d| d.to_radians()).collect()
}

/// The passive joints' residual after `tf` to `t_end` (rad): (peak-to-peak, largest |q|), the
/// worst over the passive joints.
fn residual(spec: &Spec, traj: &Trajectory, tf: f64) -> (f64, f64) {
    let t = traj.times();
    let t_end = *t.last().unwrap();
    let (n, p) = (spec.dof(), spec.passive_count());
    let mut worst = (0.0f64, 0.0f64);
    for j in n - p..n {
        let r = metrics::residual_vibration(&t, &traj.joint(j), 0.0, tf, t_end).unwrap();
        worst = (worst.0.max(r.peak_to_peak), worst.1.max(r.max_deviation));
    }
    worst
}

/// What a replay of `motion`'s profile sampled at `rate` leaves on the independent model:
/// residual (peak-to-peak, max; rad) and the profile's peak torque (N m).
struct Replay {
    peak_to_peak: f64,
    max: f64,
    peak_torque: f64,
}

fn replay<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>, rate: f64) -> Replay {
    let spec = motion.robot().spec();
    let truth = ReferenceRobot::new(&spec).unwrap();
    let profile = motion.sample(rate).unwrap();
    // The last sample (the torque at rest) holds, as in the library's replays.
    let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold).unwrap();
    let n = spec.dof();
    let t_end = input.end_time() + 2.0;
    let traj = simulate(
        &truth,
        &input,
        motion.plan().start(),
        &vec![0.0; n],
        t_end,
        &SimOptions::default(),
    )
    .unwrap();
    let (peak_to_peak, max) = residual(&spec, &traj, motion.end_time());
    let peak_torque = profile
        .tau
        .iter()
        .flatten()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    Replay {
        peak_to_peak,
        max,
        peak_torque,
    }
}

/// The largest passive |q| after `t_f` (rad) that the motion's continuous torques leave on the
/// independent model: the floor of what a replay there can resolve.
fn continuous_floor<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> f64 {
    let spec = motion.robot().spec();
    let truth = ReferenceRobot::new(&spec).unwrap();
    let n = spec.dof();
    let t_end = motion.end_time() + 2.0;
    let start = motion.plan().start().to_vec();
    let traj = simulate(
        &truth,
        motion,
        &start,
        &vec![0.0; n],
        t_end,
        &SimOptions::default(),
    )
    .unwrap();
    residual(&spec, &traj, motion.end_time()).1
}

fn two_dof(law: Law, degree: usize) -> Motion<'static, Paper2dof> {
    let plan = Plan::new(&deg(&[0.0, 0.0]), &deg(&[180.0, 0.0]), 1, 0.6, degree).unwrap();
    Motion::new(&Paper2dof, plan, law).unwrap()
}

fn four_dof(law: Law, degree: usize) -> Motion<'static, Paper4dof> {
    let plan = Plan::with_degrees(
        &deg(&[-20.0, -20.0, -20.0, 0.0]),
        &deg(&[185.0, 35.0, 20.0, 0.0]),
        1,
        0.5,
        degree,
        5,
    )
    .unwrap();
    Motion::new(&Paper4dof, plan, law).unwrap()
}

#[test]
fn two_dof_exact_law_targets() {
    // The targets: 0 -> 180 deg in 0.6 s, 2 kHz profile: <= 0.005 deg peak-to-peak at degree 9,
    // <= 1e-5 deg at degree 11, at a peak torque no higher than the first-order law's.
    let first = replay(&two_dof(Law::FirstOrder, 11), 2000.0);
    let e9 = replay(&two_dof(Law::Exact, 9), 2000.0);
    let e11 = replay(&two_dof(Law::Exact, 11), 2000.0);
    for (what, r) in [
        ("first order", &first),
        ("exact 9", &e9),
        ("exact 11", &e11),
    ] {
        eprintln!(
            "2-DOF {what}: {:.3e} deg peak-to-peak, {:.3e} deg max, peak {:.5} N m",
            r.peak_to_peak.to_degrees(),
            r.max.to_degrees(),
            r.peak_torque
        );
    }
    assert!(e9.peak_to_peak.to_degrees() <= 0.005);
    assert!(e11.peak_to_peak.to_degrees() <= 1e-5);
    assert!(e9.peak_torque <= first.peak_torque && e11.peak_torque <= first.peak_torque);
    // The first-order law's own residual, for scale: four orders of magnitude above.
    assert!(first.max.to_degrees() > 0.5);
}

#[test]
fn four_dof_exact_law_targets() {
    // The paper's 4-DOF motion, proximal outputs of degree 5: <= 1e-5 deg at degree 11 from a
    // 2 kHz profile; at degree 9 the 2 kHz interpolation alone leaves ~0.01 deg and 8 kHz
    // below 0.001 deg; peak torques no higher than the first-order law's 3.28 N m.
    let first = replay(&four_dof(Law::FirstOrder, 11), 2000.0);
    let e11 = replay(&four_dof(Law::Exact, 11), 2000.0);
    let e9 = replay(&four_dof(Law::Exact, 9), 2000.0);
    let e9_fine = replay(&four_dof(Law::Exact, 9), 8000.0);
    for (what, r) in [
        ("first order", &first),
        ("exact 11", &e11),
        ("exact 9, 2 kHz", &e9),
        ("exact 9, 8 kHz", &e9_fine),
    ] {
        eprintln!(
            "4-DOF {what}: {:.3e} deg peak-to-peak, {:.3e} deg max, peak {:.4} N m",
            r.peak_to_peak.to_degrees(),
            r.max.to_degrees(),
            r.peak_torque
        );
    }
    assert!(e11.peak_to_peak.to_degrees() <= 1e-5);
    assert!(e9.peak_to_peak.to_degrees() <= 0.02);
    assert!(e9_fine.peak_to_peak.to_degrees() <= 1e-3);
    assert!(
        (first.peak_torque - 3.28).abs() < 0.01,
        "{}",
        first.peak_torque
    );
    for r in [&e11, &e9] {
        assert!(r.peak_torque <= first.peak_torque);
    }
}

#[test]
fn replay_estimate_matches_the_replay() {
    // laws::replay_residual computes what linear interpolation between samples adds, on the
    // linear tail; the independent replay (the Newton-Euler model under the sampled profile)
    // measures it. The exact law at its default degree 11 is the hard case: its torque is smooth
    // at both ends, so the classical h^2 tau''/12 estimate cancels and left 6 to 10 orders of
    // magnitude out. Rates from 20 Hz to 20 kHz.
    let r3 = Law::robust(3, Mode::Torque).unwrap();
    let vertical = robots_with_motions()
        .into_iter()
        .find(|r| r.0.name == "paper_2dof_vertical")
        .unwrap();
    let vplan = Plan::new(&vertical.1, &vertical.2, 1, vertical.3, 9).unwrap();
    let vm = Motion::new(&vertical.0, vplan, Law::Exact).unwrap();
    let e11 = two_dof(Law::Exact, 11);
    let mut cases: Vec<(String, Replay, f64)> = Vec::new();
    let mut case = |what: String, got: Replay, est: f64| cases.push((what, got, est));
    for rate in [20.0, 100.0, 500.0, 2000.0, 20_000.0] {
        let est = laws::replay_residual(&e11, rate).unwrap();
        case(
            format!("2-DOF exact 11, {rate} Hz"),
            replay(&e11, rate),
            est,
        );
    }
    for rate in [2000.0, 10_000.0] {
        let m = two_dof(r3, 17);
        let est = laws::replay_residual(&m, rate).unwrap();
        case(format!("2-DOF R = 3, {rate} Hz"), replay(&m, rate), est);
    }
    let m = two_dof(Law::Exact, 9);
    let est = laws::replay_residual(&m, 2000.0).unwrap();
    case("2-DOF exact 9, 2 kHz".into(), replay(&m, 2000.0), est);
    let m = four_dof(Law::Exact, 9);
    let est = laws::replay_residual(&m, 2000.0).unwrap();
    case("4-DOF exact 9, 2 kHz".into(), replay(&m, 2000.0), est);
    // Link 1 unbalanced in a vertical plane: the error also swings it as a pendulum.
    let est = laws::replay_residual(&vm, 2000.0).unwrap();
    case(
        "vertical 2-DOF exact 9, 2 kHz".into(),
        replay(&vm, 2000.0),
        est,
    );
    for (what, got, est) in &cases {
        let ratio = got.max / est;
        eprintln!(
            "{what}: replay {:.4e} deg, estimate {:.4e} deg, ratio {ratio:.4}",
            got.max.to_degrees(),
            est.to_degrees()
        );
    }
    // Agreement to 10 %, or both below what the replay can resolve: the continuous torques'
    // own residual on the same model (its integrator's floor).
    let floor = continuous_floor(&e11);
    eprintln!("floor: {:.4e} deg", floor.to_degrees());
    for (what, got, est) in &cases {
        let ratio = got.max / est;
        let resolved = got.max > 10.0 * floor;
        assert!(
            (0.9..=1.1).contains(&ratio) || (!resolved && *est < got.max),
            "{what}: ratio {ratio}"
        );
    }
    assert!(cases[4].1.max < 2.0 * floor, "20 kHz is at the floor");
    // The library's own replay (what the main job prints) measures the same as this file's.
    let m = two_dof(Law::Exact, 9);
    let lib = laws::replay_sampled(&m, 2000.0, 2.0).unwrap();
    let here = replay(&m, 2000.0);
    assert_eq!((lib.max, lib.peak_to_peak), (here.max, here.peak_to_peak));
    assert_eq!(lib.computed, laws::replay_residual(&m, 2000.0).unwrap());
}

#[test]
fn the_default_rate_meets_its_threshold() {
    // The default rate is the lowest standard rate whose estimate is below 0.001 deg; the
    // replay at that rate is checked independently, and the next rate down would not do.
    for (what, m) in [
        ("exact 9", two_dof(Law::Exact, 9)),
        ("R = 2", two_dof(Law::robust(2, Mode::Torque).unwrap(), 13)),
    ] {
        let choice = laws::default_rate(&m).unwrap();
        assert!(choice.below_threshold, "{what}: {choice:?}");
        let got = replay(&m, choice.rate);
        eprintln!(
            "2-DOF {what}: default rate {} Hz, estimate {:.3e} deg, replay {:.3e} deg",
            choice.rate,
            choice.replay_residual.to_degrees(),
            got.max.to_degrees()
        );
        assert!(got.max < 2.0 * laws::REPLAY_THRESHOLD, "{what}");
        let i = laws::STANDARD_RATES
            .iter()
            .position(|&r| r == choice.rate)
            .unwrap();
        assert!(i > 0, "{what}: a lower rate exists");
        let lower = laws::replay_residual(&m, laws::STANDARD_RATES[i - 1]).unwrap();
        assert!(lower >= laws::REPLAY_THRESHOLD, "{what}: {lower:e}");
    }
    // A law smooth enough (degree 11) needs no more than the lowest rate.
    let smooth = laws::default_rate(&two_dof(Law::Exact, 11)).unwrap();
    assert_eq!(smooth.rate, laws::STANDARD_RATES[0]);
}

/// Every robot of robots/ with its reference motion, but those with dry friction at a passive
/// joint: the laws on the damped flat output are for springs and viscous dampers (the friction
/// laws have tests/coulomb.rs).
fn robots_with_motions() -> Vec<(ReferenceRobot, Vec<f64>, Vec<f64>, f64)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let mut files: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| flatarm_codegen::model::load(f, &f.display().to_string()).unwrap())
        .filter(|robot| !robot.passive.iter().any(|pj| pj.has_friction()))
        .map(|robot| {
            let motion = robot.motion.clone().expect("every robot has a motion");
            (
                ReferenceRobot::new(&robot.spec()).unwrap(),
                deg(&motion.from_deg),
                deg(&motion.to_deg),
                motion.time,
            )
        })
        .collect()
}

#[test]
fn new_laws_leave_every_robot_at_rest_in_both_modes() {
    // On the nominal arm every law on the damped flat output brings the full nonlinear model to
    // rest, whether the motors apply its torques (torque mode) or hold its joint angles (ideal
    // position control); and with the true k 10 % off, the law robust in a mode cuts the
    // residual in that mode well below the exact law's.
    let all = robots_with_motions();
    let kinds: Vec<(bool, bool)> = all
        .iter()
        .map(|(r, ..)| (r.spec().passive_count() == 2, r.gravity > 0.0))
        .collect();
    for want in [(false, false), (true, false), (false, true)] {
        assert!(
            kinds.contains(&want),
            "robots/ covers p = 1, p = 2, vertical"
        );
    }
    let options = SimOptions::default();
    for (robot, from, to, tf) in &all {
        let spec = robot.spec();
        let p = spec.passive_count();
        let window = 1.5;
        let stiff: Vec<_> = spec
            .passive
            .iter()
            .map(|j| flatarm::PassiveJoint {
                stiffness: j.stiffness * 1.1,
                ..*j
            })
            .collect();
        let off = ReferenceRobot::new(&Spec {
            passive: &stiff,
            ..spec
        })
        .unwrap();
        for mode in [Mode::Torque, Mode::Position] {
            let mut off_residual = Vec::new();
            for law in [Law::Exact, Law::robust(2, mode).unwrap()] {
                let degree = law.default_degree(p);
                let plan = Plan::new(from, to, p, *tf, degree).unwrap();
                let motion = Motion::new(robot, plan, law).unwrap();
                let run = |arm: &ReferenceRobot| -> Trajectory {
                    let n = spec.dof();
                    match mode {
                        Mode::Torque => {
                            simulate(arm, &motion, from, &vec![0.0; n], tf + window, &options)
                        }
                        Mode::Position => simulate_prescribed(
                            arm,
                            &motion,
                            &vec![0.0; p],
                            &vec![0.0; p],
                            tf + window,
                            &options,
                        ),
                    }
                    .unwrap()
                };
                let (_, nominal) = residual(&spec, &run(robot), *tf);
                let (_, perturbed) = residual(&spec, &run(&off), *tf);
                eprintln!(
                    "{} {law} in {mode} mode: {:.2e} deg nominal, {:.4} deg at k + 10 %",
                    spec.name,
                    nominal.to_degrees(),
                    perturbed.to_degrees()
                );
                assert!(
                    nominal.to_degrees() < 1e-5,
                    "{} {law} {mode}: {nominal:e} rad",
                    spec.name
                );
                off_residual.push(perturbed);
            }
            assert!(
                off_residual[1] * 3.0 < off_residual[0],
                "{} {mode}: {off_residual:?}",
                spec.name
            );
        }
    }
}
