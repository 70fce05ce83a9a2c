//! Online replanning (`flatarm::motion::online`): a replan continues the state and the torque it starts
//! from; a retarget at t_f / 2 and a stop from mid-motion, their whole torque profiles sampled at
//! 2 kHz and replayed through the independent Newton-Euler model, leave at most 1e-5 deg after
//! the new end, the stop within the motor limits; the shortest times are at the limits; random
//! states never give a non-finite output, and states outside the model's range a typed error.

mod common;
use common::{Rng, largest_after, replay};

use flatarm::motion::online::{MAX_DEFLECTION, Online, OnlineError, Start, State};
use flatarm::motion::simulate::{AfterEnd, SampledProfile};
use flatarm::{FlatRobot, Law, MotorLimit};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/3dof_two_springs.yaml");
}
use robots::{Paper2dof, Paper4dof, TwoSprings3dof};

const RATE: f64 = 2000.0;

fn rad<const N: usize>(deg: [f64; N]) -> [f64; N] {
    deg.map(f64::to_radians)
}

/// The torque profile of a plan followed by a replan at `switch` (s, on a sample), sampled at
/// [`RATE`] until `end` (s).
fn profile<R: FlatRobot, const N: usize, const M: usize>(
    rate: f64,
    first: &Online<'_, R, N, M>,
    second: &Online<'_, R, N, M>,
    switch: f64,
    end: f64,
) -> Vec<Vec<f64>> {
    let dt = 1.0 / rate;
    let count = (end * rate).ceil() as usize + 1;
    (0..count)
        .map(|i| {
            let t = i as f64 * dt;
            let s = if t < switch - 1e-12 {
                first.sample(t)
            } else {
                second.sample(t - switch)
            };
            s.unwrap().tau.to_vec()
        })
        .collect()
}

/// The largest passive deflection (deg) of the Newton-Euler replay of `tau` from rest at `start`
/// after `after` (s).
fn residual_after(
    rate: f64,
    spec: &flatarm::Spec,
    start: &[f64],
    tau: &[Vec<f64>],
    after: f64,
) -> f64 {
    let input = SampledProfile::from_samples(1.0 / rate, tau, AfterEnd::Hold).unwrap();
    let traj = replay(spec, 0.0, &input, start, input.end_time());
    let (n, p) = (spec.dof(), spec.passive_count());
    (n - p..n)
        .map(|j| largest_after(&traj, after, j))
        .fold(0.0, f64::max)
        .to_degrees()
}

/// `plan`'s first sample, which must continue `state`'s angles and velocities (state number
/// `i`, for the message).
fn continues<R: FlatRobot, const N: usize, const M: usize>(
    plan: &Online<'_, R, N, M>,
    state: &State<N, M>,
    i: usize,
) -> flatarm::motion::online::Sample<N, M> {
    let s0 = plan.sample(0.0).unwrap();
    for (x, y) in
        s0.q.iter()
            .chain(&s0.qd)
            .zip(state.q.iter().chain(&state.qd))
    {
        assert!((x - y).abs() < 1e-9, "state {i}: {x} vs {y}");
    }
    s0
}

/// `plan`'s continuous torques applied open loop to the Newton-Euler model `truth` from `state`,
/// for `end` s.
fn replay_from<R: FlatRobot, const N: usize, const M: usize>(
    truth: &flatarm::model::newton_euler::ReferenceRobot,
    plan: &Online<'_, R, N, M>,
    state: &State<N, M>,
    end: f64,
) -> flatarm::motion::simulate::Trajectory {
    let input = |t: f64, tau: &mut [f64]| tau.copy_from_slice(&plan.sample(t).unwrap().tau);
    flatarm::motion::simulate::simulate(
        truth,
        &input,
        &state.q,
        &state.qd,
        end,
        &flatarm::motion::simulate::SimOptions::default(),
    )
    .unwrap()
}

#[test]
fn a_replan_continues_the_state_and_the_torque() {
    let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    let start = rad([-20.0, -20.0, -20.0, 0.0]);
    a.replan(
        &State::rest(start, [0.0; 3]),
        &rad([185.0, 35.0, 20.0, 0.0]),
        0.8,
    )
    .unwrap();
    for t in [0.1, 0.37, 0.55] {
        let s = a.sample(t).unwrap();
        let mut b = a.clone();
        b.replan(&s.state(), &rad([60.0, -10.0, 5.0, 0.0]), 0.5)
            .unwrap();
        let s0 = b.sample(0.0).unwrap();
        for (x, y) in
            s.q.iter()
                .chain(&s.qd)
                .chain(&s.qdd)
                .chain(&s.tau)
                .zip(s0.q.iter().chain(&s0.qd).chain(&s0.qdd).chain(&s0.tau))
        {
            assert!(
                (x - y).abs() <= 1e-10 * x.abs().max(1.0),
                "t {t}: {x} vs {y}"
            );
        }
        // At rest at the target from the new t_f on.
        let end = b.sample(0.5).unwrap();
        assert_eq!(end.qd, [0.0; 4]);
        assert!((end.q[0] - 60f64.to_radians()).abs() < 1e-12);
        assert!(end.q[3].abs() < 1e-15 && end.tau.iter().all(|t| t.abs() < 1e-12));
    }
}

/// The state of the Newton-Euler replay of `tau` (from rest at `start`) at `t` (s, on the
/// output grid), with the torque applied then: what an arm's encoders would read.
fn measured<const N: usize, const M: usize>(
    rate: f64,
    spec: &flatarm::Spec,
    start: &[f64; N],
    tau: &[Vec<f64>],
    t: f64,
) -> State<N, M> {
    let input = SampledProfile::from_samples(1.0 / rate, tau, AfterEnd::Hold).unwrap();
    let truth = flatarm::model::newton_euler::ReferenceRobot::new(spec).unwrap();
    let traj = flatarm::motion::simulate::simulate(
        &truth,
        &input,
        start,
        &[0.0; N],
        t,
        &flatarm::motion::simulate::SimOptions::default(),
    )
    .unwrap();
    let last = traj.samples.last().unwrap();
    assert!((last.t - t).abs() < 1e-12);
    State {
        q: std::array::from_fn(|j| last.q[j]),
        qd: std::array::from_fn(|j| last.qd[j]),
        tau: std::array::from_fn(|j| last.tau[j]),
    }
}

/// The targets for a retarget at t_f / 2: on the 2-DOF (0 -> 180 deg in 0.6 s,
/// retargeted to 90 deg) and the 4-DOF (section 5's motion in 0.8 s, retargeted), degree 11,
/// 2 kHz, the Newton-Euler replay leaves <= 1e-5 deg after the new end, the plan continued
/// (`Start::Plan`). From the state the replay measures at the switch, 2 kHz leaves up to 6e-4
/// deg and 20 kHz <= 1e-5 (docs/online.md).
#[test]
fn a_retarget_at_half_time_leaves_nothing_after_the_new_end() {
    let tf = 0.6;
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    a.replan(&State::rest([0.0; 2], [0.0]), &rad([180.0, 0.0]), tf)
        .unwrap();
    let at = tf / 2.0;
    let target = rad([90.0, 0.0]);
    let spec = Paper2dof.spec();
    let mut b = a.clone();
    b.replan(Start::Plan(at), &target, tf).unwrap();
    let tau = profile(RATE, &a, &b, at, at + tf);
    let r = residual_after(RATE, &spec, &[0.0; 2], &tau, at + tf);
    eprintln!("2-DOF retarget at t_f/2 (the plan continued): {r:.2e} deg after the new end");
    assert!(r <= 1e-5, "{r:e} deg");
    // From what the replay measures at the switch (the bare state: the derivatives beyond it
    // start at zero). At 2 kHz the profile's linear interpolation after the replan is no longer
    // cancelled by what went before (as it is along one plan): 1e-4 to 6e-4 deg, falling as the
    // square of the step; 20 kHz meets the target.
    for (rate, bound) in [(RATE, 1e-3), (20_000.0, 1e-5)] {
        for at in [0.1, 0.45] {
            let first = profile(rate, &a, &a, 10.0, at);
            let state = measured::<2, 1>(rate, &spec, &[0.0; 2], &first, at);
            let mut c = a.clone();
            c.replan(&state, &target, tf).unwrap();
            let tau = profile(rate, &a, &c, at, at + tf);
            let r = residual_after(rate, &spec, &[0.0; 2], &tau, at + tf);
            eprintln!(
                "2-DOF retarget at {at} s from the measured state, {rate} Hz: {r:.2e} deg after \
                 the new end"
            );
            assert!(r <= bound, "{r:e} deg");
        }
    }

    let tf = 0.8;
    let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    let start = rad([-20.0, -20.0, -20.0, 0.0]);
    a.replan(
        &State::rest(start, [0.0; 3]),
        &rad([185.0, 35.0, 20.0, 0.0]),
        tf,
    )
    .unwrap();
    let mut b = a.clone();
    let at = tf / 2.0;
    b.replan(Start::Plan(at), &rad([120.0, -30.0, 40.0, 0.0]), tf)
        .unwrap();
    let tau = profile(RATE, &a, &b, at, at + tf);
    let r = residual_after(RATE, &Paper4dof.spec(), &start, &tau, at + tf);
    eprintln!("4-DOF retarget at t_f/2: {r:.2e} deg after the new end");
    assert!(r <= 1e-5, "{r:e} deg");
}

/// A stop from mid-motion (the 2-DOF at its fastest, the 4-DOF): the shortest stop within the
/// file's motor limits, its torques and speeds within them at their true extrema; replayed at
/// 2 kHz, <= 1e-5 deg after it (the 4-DOF at degree 13; at 11, 6.2e-5 with its end between two
/// samples, and 7.3e-7 ended on one: `a_stop_on_a_sample_meets_the_residual_at_degree_11`).
#[test]
fn a_stop_from_mid_motion_rests_within_the_limits() {
    let limits = Paper2dof::MOTOR_LIMITS;
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    let tf = a
        .replan_min_time(&State::rest([0.0; 2], [0.0]), &rad([180.0, 0.0]), &limits)
        .unwrap();
    let at = (tf / 2.0 * RATE).round() / RATE;
    let mut b = a.clone();
    let t_stop = b.stop(Start::Plan(at), &limits).unwrap();
    let u = b.usage(&limits).unwrap();
    eprintln!(
        "2-DOF: t_f {tf:.4} s, stop at {at:.4} s in {t_stop:.4} s, peak {:.4} N m, {:.3} rad/s (ratio {:.5})",
        u.torque[0].value, u.speed[0].value, u.ratio
    );
    assert!(u.ratio <= 1.0 && u.ratio > 0.99, "{u:?}");
    let tau = profile(RATE, &a, &b, at, at + t_stop);
    let r = residual_after(RATE, &Paper2dof.spec(), &[0.0; 2], &tau, at + t_stop);
    eprintln!("2-DOF stop: {r:.2e} deg after it");
    assert!(r <= 1e-5, "{r:e} deg");
    // The replayed torque profile stays within the limit too.
    let peak = tau.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak <= limits[0].max_torque.unwrap(), "{peak}");

    // The 4-DOF: a stop from mid-way through section 5's motion in 0.8 s, motor 3 at its limit.
    // At degree 11 the torque's second derivative jumps at the stop's end, which falls between
    // two 2 kHz samples here: 6.2e-5 deg (ended on a sample, 7.3e-7: the test below). Degree 13
    // leaves 1.7e-7 (docs/online.md).
    let limits = Paper4dof::MOTOR_LIMITS;
    let start = rad([-20.0, -20.0, -20.0, 0.0]);
    for (degree, bound) in [(11, 1e-4), (13, 1e-5)] {
        let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, degree, 5).unwrap();
        let tf = 0.8;
        a.replan(
            &State::rest(start, [0.0; 3]),
            &rad([185.0, 35.0, 20.0, 0.0]),
            tf,
        )
        .unwrap();
        let at = tf / 2.0;
        let mut b = a.clone();
        let t_stop = b.stop(Start::Plan(at), &limits).unwrap();
        let u = b.usage(&limits).unwrap();
        assert!(u.ratio <= 1.0 && u.ratio > 0.99, "{u:?}");
        let tau = profile(RATE, &a, &b, at, at + t_stop);
        let r = residual_after(RATE, &Paper4dof.spec(), &start, &tau, at + t_stop);
        eprintln!(
            "4-DOF, degree {degree}: stop at {at:.4} s in {t_stop:.4} s (ratio {:.5}, motor {}): \
             {r:.2e} deg after it",
            u.ratio,
            u.motor + 1
        );
        assert!(r <= bound, "{r:e} deg");
        for (i, l) in limits.iter().enumerate() {
            let peak = tau.iter().fold(0.0f64, |m, x| m.max(x[i].abs()));
            assert!(peak <= l.max_torque.unwrap(), "motor {}: {peak}", i + 1);
        }
    }
}

/// The shortest time is at the limits: feasible at it (ratio <= 1, within 1e-3 of 1), and a
/// motion 0.1 % shorter exceeds them; from rest it agrees with `flatarm::motion::limits::min_time`'s
/// search over the planned motion (the same law and degree) to its tolerance.
#[test]
fn the_shortest_time_is_at_the_limits() {
    let limits = Paper2dof::MOTOR_LIMITS;
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    let start = State::rest([0.0; 2], [0.0]);
    let target = rad([180.0, 0.0]);
    let tf = a.replan_min_time(&start, &target, &limits).unwrap();
    let u = a.usage(&limits).unwrap();
    assert!(u.ratio <= 1.0 && u.ratio > 0.999, "{u:?}");
    let mut b = a.clone();
    b.replan(&start, &target, tf * 0.999).unwrap();
    assert!(b.usage(&limits).unwrap().ratio > 1.0);
    let offline = flatarm::motion::limits::min_time(
        |t| {
            let plan = flatarm::motion::plan::Plan::new(&[0.0; 2], &target, 1, t, 11)?;
            flatarm::motion::laws::Motion::new(&Paper2dof, plan, Law::Exact)
        },
        &limits,
        1.0,
    )
    .unwrap();
    eprintln!(
        "2-DOF min time: online {tf:.5} s, offline {:.5} s",
        offline.tf
    );
    assert!(
        (tf / offline.tf - 1.0).abs() < 3e-4,
        "{tf} vs {}",
        offline.tf
    );
}

#[test]
fn states_outside_the_model_get_typed_errors() {
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    assert_eq!(a.sample(0.0), Err(OnlineError::NoPlan));
    let target = rad([90.0, 0.0]);
    let mut bad = State::rest([0.0; 2], [0.0]);
    bad.qd[1] = f64::NAN;
    assert!(matches!(
        a.replan(&bad, &target, 1.0),
        Err(OnlineError::NonFinite { .. })
    ));
    let mut turns = State::rest([0.0; 2], [0.0]);
    turns.q[1] = 3.0 * MAX_DEFLECTION;
    assert!(matches!(
        a.replan(&turns, &target, 1.0),
        Err(OnlineError::OutOfRange {
            what: "deflection",
            joint: 2,
            ..
        })
    ));
    let rest = State::rest([0.0; 2], [0.0]);
    assert!(matches!(
        a.replan(&rest, &[1.0, 0.5], 1.0),
        Err(OnlineError::PassiveTarget { joint: 2, .. })
    ));
    assert!(matches!(
        a.replan(&rest, &target, 0.0),
        Err(OnlineError::BadDuration { .. })
    ));
    assert!(matches!(
        a.replan(&rest, &target, f64::INFINITY),
        Err(OnlineError::NonFinite { .. })
    ));
    let none = [MotorLimit {
        max_torque: None,
        max_speed: None,
    }];
    assert!(matches!(
        a.stop(&rest, &none),
        Err(OnlineError::BadLimits { motor: 0 })
    ));
    // A state whose torque is beyond the limit already: no motion is within it.
    let hot = State::rest([0.0; 2], [0.2]);
    assert!(matches!(
        a.stop(&hot, &Paper2dof::MOTOR_LIMITS),
        Err(OnlineError::Infeasible { motor: 1, .. })
    ));
    // The wrong sizes, and a law without an inverse.
    assert!(matches!(
        Online::<_, 3, 1>::new(&Paper2dof, Law::Exact, 11, 5),
        Err(OnlineError::WrongRobot { .. })
    ));
    assert!(matches!(
        Online::<_, 2, 1>::new(&Paper2dof, Law::FirstOrder, 11, 5),
        Err(OnlineError::LawNotSupported { .. })
    ));
    assert!(matches!(
        Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 7, 5),
        Err(OnlineError::BadDegree { minimum: 9, .. })
    ));
}

/// Random states of a motion (any angles, deflections and speeds within the spring's range, the
/// torques within the limits) and random targets: every replan, shortest replan and stop either
/// succeeds with finite torques and references everywhere or returns a typed error; none panics.
/// (The 1e6-state run is `cargo run --release --example online_states`.)
#[test]
fn random_states_give_finite_plans_or_typed_errors() {
    let mut rng = Rng::new(11);
    let limits = Paper2dof::MOTOR_LIMITS;
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    let mut two = Online::<_, 3, 1>::new(
        &TwoSprings3dof,
        Law::robust(2, flatarm::Mode::Torque).unwrap(),
        21,
        5,
    )
    .unwrap();
    let mut ok = 0;
    for i in 0..400 {
        let state = State {
            q: [rng.range(-7.0, 7.0), rng.range(-1.5, 1.5)],
            qd: [rng.range(-25.0, 25.0), rng.range(-25.0, 25.0)],
            tau: [rng.range(-0.15, 0.15)],
        };
        let target = [rng.range(-7.0, 7.0), 0.0];
        let results = [
            a.replan(&state, &target, rng.range(0.05, 2.0)).map(|_| 0.0),
            a.replan_min_time(&state, &target, &limits),
            a.stop(&state, &limits),
        ];
        for r in results {
            match r {
                Ok(_) => {
                    ok += 1;
                    let tf = a.duration();
                    for k in 0..=20 {
                        let s = a.sample(tf * k as f64 / 20.0).unwrap();
                        assert!(
                            s.tau.iter().chain(&s.q).chain(&s.qd).all(|v| v.is_finite()),
                            "state {i}"
                        );
                    }
                }
                Err(OnlineError::Infeasible { .. }) => {}
                Err(e) => panic!("state {i}: {e}"),
            }
        }
        let s3 = State {
            q: [
                rng.range(-3.0, 3.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ],
            qd: [
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
                rng.range(-10.0, 10.0),
            ],
            tau: [rng.range(-0.2, 0.2)],
        };
        two.replan(&s3, &[1.0, 0.0, 0.0], 1.0).unwrap();
        assert!(two.sample(0.5).unwrap().tau[0].is_finite());
    }
    assert!(ok > 600, "{ok} of 1200 succeeded");
}

/// A stop whose profile is sampled at 2 kHz ends on a sample (`set_sample_period`): at degree 11
/// the torque's second derivative jumps at the stop's end, and a jump between two samples leaves
/// 6e-5 deg on the Newton-Euler replay of the 4-DOF's stop from mid-motion; on a sample it leaves
/// <= 1e-5 deg, within the limits.
#[test]
fn a_stop_on_a_sample_meets_the_residual_at_degree_11() {
    let limits = Paper4dof::MOTOR_LIMITS;
    let start = rad([-20.0, -20.0, -20.0, 0.0]);
    let spec = Paper4dof.spec();
    let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    let tf = 0.8;
    a.replan(
        &State::rest(start, [0.0; 3]),
        &rad([185.0, 35.0, 20.0, 0.0]),
        tf,
    )
    .unwrap();
    let at = tf / 2.0;
    let mut free = a.clone();
    let t_free = free.stop(Start::Plan(at), &limits).unwrap();
    let mut b = a.clone();
    b.set_sample_period(Some(1.0 / RATE)).unwrap();
    let t_stop = b.stop(Start::Plan(at), &limits).unwrap();
    let steps = t_stop * RATE;
    assert!((steps - steps.round()).abs() < 1e-9, "{steps}");
    assert!(
        t_stop >= t_free && t_stop < t_free + 1.0 / RATE,
        "{t_stop} {t_free}"
    );
    assert!(b.usage(&limits).unwrap().ratio <= 1.0);
    let tau = profile(RATE, &a, &b, at, at + t_stop);
    let r = residual_after(RATE, &spec, &start, &tau, at + t_stop);
    let tau_f = profile(RATE, &a, &free, at, at + t_free);
    let r_f = residual_after(RATE, &spec, &start, &tau_f, at + t_free);
    eprintln!(
        "4-DOF stop, degree 11, 2 kHz: ending between samples {r_f:.2e} deg ({t_free:.5} s), on \
         a sample {r:.2e} deg ({t_stop:.5} s)"
    );
    assert!(r <= 1e-5, "{r:e} deg");
    for (i, l) in limits.iter().enumerate() {
        let peak = tau.iter().fold(0.0f64, |m, x| m.max(x[i].abs()));
        assert!(peak <= l.max_torque.unwrap(), "motor {}: {peak}", i + 1);
    }
}

/// A passive joint's range: the shortest motion and the stop keep it (on the plan, at its true
/// extrema, and on the Newton-Euler replay), it binds where the motors alone would not, and a
/// state beyond it or a range that is not one get typed errors.
#[test]
fn the_passive_range_is_kept() {
    let limits = Paper2dof::MOTOR_LIMITS;
    let range = 30f64.to_radians();
    let rest = State::rest([0.0; 2], [0.0]);
    let target = rad([180.0, 0.0]);
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    let free = a.replan_min_time(&rest, &target, &limits).unwrap();
    let free_defl = (0..=4000)
        .map(|i| a.sample(free * i as f64 / 4000.0).unwrap().q[1].abs())
        .fold(0.0, f64::max);
    assert!(free_defl > range, "{}", free_defl.to_degrees());
    a.set_max_deflection(&[Some(range)]).unwrap();
    let tf = a.replan_min_time(&rest, &target, &limits).unwrap();
    let u = a.usage(&limits).unwrap();
    let planned = (0..=20_000)
        .map(|i| a.sample(tf * i as f64 / 20_000.0).unwrap().q[1].abs())
        .fold(0.0, f64::max);
    let tau = profile(20_000.0, &a, &a, 10.0, tf);
    let input = SampledProfile::from_samples(1.0 / 20_000.0, &tau, AfterEnd::Hold).unwrap();
    let traj = replay(&Paper2dof.spec(), 0.0, &input, &[0.0; 2], tf);
    let replayed = largest_after(&traj, 0.0, 1);
    eprintln!(
        "2-DOF, 0 -> 180 deg: shortest {free:.4} s deflecting {:.2} deg; within 30 deg {tf:.4} s, \
         planned peak {:.5} deg (usage {:.5} deg, joint {}), replayed {:.5} deg",
        free_defl.to_degrees(),
        planned.to_degrees(),
        u.deflection.value.to_degrees(),
        u.deflection_joint,
        replayed.to_degrees()
    );
    assert!(tf > free, "{tf} {free}");
    assert_eq!(u.deflection_joint, 2);
    assert!(
        planned <= range * (1.0 + 1e-9) && planned >= range * 0.999,
        "{planned}"
    );
    assert!(replayed <= range * (1.0 + 1e-4), "{replayed}");
    // A stop from mid-motion keeps it too.
    let mid = a.sample(tf / 2.0).unwrap().state();
    let t_stop = a.stop(&mid, &limits).unwrap();
    let stop_peak = (0..=4000)
        .map(|i| a.sample(t_stop * i as f64 / 4000.0).unwrap().q[1].abs())
        .fold(0.0, f64::max);
    assert!(stop_peak <= range * (1.0 + 1e-9), "{stop_peak}");
    // Typed errors.
    let mut beyond = rest;
    beyond.q[1] = 40f64.to_radians();
    assert!(matches!(
        a.stop(&beyond, &limits),
        Err(OnlineError::DeflectionInfeasible { joint: 2, .. })
    ));
    assert!(matches!(
        a.set_max_deflection(&[Some(-1.0)]),
        Err(OnlineError::BadDeflection { joint: 2, .. })
    ));
    assert!(matches!(
        a.set_max_deflection(&[Some(1.0), None]),
        Err(OnlineError::BadDeflection { joint: 0, .. })
    ));
}

/// Near a spring's range with its deflection still growing, no direct motion to a target the
/// other way stays within the range; the shortest replan then stops first (where the arm was
/// going) and goes from rest there. Every such plan continues the state, stays within the
/// limits and the range at their true extrema, is continuous at the junction, and on the
/// Newton-Euler model ends at rest at the target within the range.
/// The 2-DOF's planner with its spring held within 30 deg, holding the shortest 0 -> 180 deg
/// motion from rest within the file's limits: the planner, the limits, the range (rad) and
/// that motion's time.
fn within_thirty_degrees() -> (Online<'static, Paper2dof, 2, 1>, [MotorLimit; 1], f64, f64) {
    let limits = Paper2dof::MOTOR_LIMITS;
    let range = 30f64.to_radians();
    let mut a = Online::<_, 2, 1>::new(&Paper2dof, Law::Exact, 11, 5).unwrap();
    a.set_max_deflection(&[Some(range)]).unwrap();
    let tf = a
        .replan_min_time(&State::rest([0.0; 2], [0.0]), &rad([180.0, 0.0]), &limits)
        .unwrap();
    (a, limits, range, tf)
}

#[test]
fn a_replan_near_the_range_stops_first() {
    let (a, limits, range, tf) = within_thirty_degrees();
    let target = rad([-90.0, 0.0]);
    let truth = flatarm::model::newton_euler::ReferenceRobot::new(&Paper2dof.spec()).unwrap();
    let (mut staged, mut direct) = (0, 0);
    for i in 1..100 {
        let state = a.sample(tf * i as f64 / 100.0).unwrap().state();
        let mut b = a.clone();
        let t_new = b.replan_min_time(&state, &target, &limits).unwrap();
        let u = b.usage(&limits).unwrap();
        assert!(u.ratio <= 1.0, "state {i}: ratio {}", u.ratio);
        continues(&b, &state, i);
        let Some(ts) = b.second_stage() else {
            direct += 1;
            continue;
        };
        staged += 1;
        assert!(ts > 0.0 && ts < t_new, "{ts} {t_new}");
        // At the junction the arm is at rest and the torque continuous.
        let (before, after) = (b.sample(ts - 1e-9).unwrap(), b.sample(ts).unwrap());
        assert!(before.qd.iter().chain(&after.qd).all(|v| v.abs() < 1e-6));
        assert!(
            (before.tau[0] - after.tau[0]).abs() < 1e-6,
            "{before:?} {after:?}"
        );
        assert!((b.end()[0] - target[0]).abs() < 1e-12);
        // The usage covers both stages: its peaks are the dense samples' largest, and when.
        let dense: Vec<_> = (0..=40_000)
            .map(|j| {
                let t = t_new * j as f64 / 40_000.0;
                (t, b.sample(t).unwrap())
            })
            .collect();
        let tau_max = dense
            .iter()
            .map(|(_, s)| s.tau[0].abs())
            .fold(0.0, f64::max);
        let defl_max = dense.iter().map(|(_, s)| s.q[1].abs()).fold(0.0, f64::max);
        assert!(
            u.torque[0].value >= tau_max && u.torque[0].value <= tau_max * (1.0 + 1e-6),
            "{:?} against {tau_max}",
            u.torque[0]
        );
        // Its time is the whole plan's (the second stage's peaks shifted by the first's time).
        let at = b.sample(u.torque[0].t).unwrap().tau[0].abs();
        assert!(
            (at - u.torque[0].value).abs() <= 1e-9 * at,
            "{:?} {at}",
            u.torque[0]
        );
        assert!(
            u.deflection.value >= defl_max && u.deflection.value <= defl_max * (1.0 + 1e-6),
            "{:?} against {defl_max}",
            u.deflection
        );
        if staged > 3 {
            continue;
        }
        let traj = replay_from(&truth, &b, &state, t_new + 1.0);
        let peak = largest_after(&traj, 0.0, 1);
        let r = largest_after(&traj, t_new, 1).to_degrees();
        let q_end = traj.samples.last().unwrap().q[0];
        eprintln!(
            "2-DOF state {i} (deflection {:.2} deg, rate {:.1} deg/s): stop {ts:.4} s, then \
             {:.4} s; peak {:.4} deg, {r:.2e} deg after, q1 {:.6} deg",
            state.q[1].to_degrees(),
            state.qd[1].to_degrees(),
            t_new - ts,
            peak.to_degrees(),
            q_end.to_degrees()
        );
        assert!(peak <= range * (1.0 + 1e-4), "{}", peak.to_degrees());
        assert!(r <= 1e-5, "{r:e} deg");
        assert!((q_end - target[0]).abs() < 1e-6, "{q_end}");
    }
    eprintln!("{staged} of 99 states stopped first, {direct} went directly");
    assert!(staged > 0 && direct > 0, "{staged} {direct}");
}

/// A shortest replan that stops first is not beaten by a direct motion: no direct motion from
/// the state's own torque or any torque step reaches the target within the limits and the range
/// in less time. Checked by brute force (fixed-time replans on a dense scan of times, each judged
/// at its true extrema), not by the search's own rules, on the states where the 2-DOF's planner
/// stopped first. (Before torque steps were tried ahead of a stop first where a spring bound,
/// 4 of these states failed it.)
#[test]
fn a_replan_that_stops_first_is_not_beaten_by_a_direct_motion() {
    let (a, limits, _, tf) = within_thirty_degrees();
    let target = rad([-90.0, 0.0]);
    let max_torque = limits[0].max_torque.unwrap();
    let (mut staged, mut stepped) = (0, 0);
    for i in (1..100).step_by(2) {
        let state = a.sample(tf * i as f64 / 100.0).unwrap().state();
        let mut b = a.clone();
        let t_new = b.replan_min_time(&state, &target, &limits).unwrap();
        let torque = b.sample(0.0).unwrap().tau[0];
        if (torque - state.tau[0]).abs() > 1e-9 * max_torque {
            stepped += 1;
        }
        if b.second_stage().is_none() {
            continue;
        }
        staged += 1;
        // The state's torque, every step the planner may take (half of it, the torque that
        // holds the motor's speed, minus half) and zero, each over 1 ms .. 1000 s.
        let hold = b.torques_for(&state.q, &state.qd, &[0.0])[0];
        for tau in [1.0, 0.5, 0.0, -0.5]
            .map(|f| state.tau[0] * f)
            .into_iter()
            .chain([hold])
        {
            if tau.abs() > max_torque {
                continue;
            }
            let from = State {
                tau: [tau],
                ..state
            };
            let mut c = a.clone();
            for n in 0..=300 {
                let t = 1e-3 * 1e6f64.powf(n as f64 / 300.0);
                c.replan(&from, &target, t).unwrap();
                let ratio = c.usage(&limits).unwrap().ratio;
                assert!(
                    ratio > 1.0 || t >= t_new,
                    "state {i} stopped first ({t_new:.4} s), yet the torque {tau:.5} N m (the \
                     state's {:.5}) reaches the target directly in {t:.4} s (ratio {ratio:.4})",
                    state.tau[0]
                );
            }
        }
    }
    eprintln!("{staged} of 50 states stopped first; {stepped} replans stepped the torque");
    assert!(staged > 0, "no state stopped first");
}

/// The 4-DOF's shortest motion of section 5 (-20, -20, -20 -> 185, 35, 20 deg) within the file's
/// motor limits and the spring's `range`, as planned, and its time.
fn shortest_section_5(range: Option<f64>) -> (Online<'static, Paper4dof, 4, 3>, f64) {
    let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    a.set_max_deflection(&[range]).unwrap();
    let tf = a
        .replan_min_time(
            &State::rest(rad([-20.0, -20.0, -20.0, 0.0]), [0.0; 3]),
            &rad([185.0, 35.0, 20.0, 0.0]),
            &Paper4dof::MOTOR_LIMITS,
        )
        .unwrap();
    (a, tf)
}

/// States along a shortest motion of the 4-DOF (the planner's own, so reachable within the
/// limits): from each, a shortest replan to a new target exists. Where the continuous torque
/// has none (a motor near its limit with its torque still rising), the replan steps the torque
/// (a torque-controlled motor does that at once); every plan stays within the limits and, on
/// the Newton-Euler model from that state, ends at rest.
#[test]
fn every_state_of_a_shortest_motion_has_a_replan() {
    let limits = Paper4dof::MOTOR_LIMITS;
    let (a, tf) = shortest_section_5(None);
    let target = rad([60.0, 10.0, -30.0, 0.0]);
    let (mut stepped, mut failed) = (0, Vec::new());
    for i in 1..400 {
        let state = a.sample(tf * i as f64 / 400.0).unwrap().state();
        let mut b = a.clone();
        let t_new = match b.replan_min_time(&state, &target, &limits) {
            Ok(t) => t,
            Err(e) => {
                failed.push((i, e));
                continue;
            }
        };
        assert!(b.usage(&limits).unwrap().ratio <= 1.0);
        let s0 = continues(&b, &state, i);
        let same = |x: &f64, y: &f64| (x - y).abs() <= 1e-9 * y.abs().max(1e-3);
        if s0.tau.iter().zip(&state.tau).all(|(x, y)| same(x, y)) {
            continue;
        }
        stepped += 1;
        if stepped > 2 {
            continue;
        }
        let truth = flatarm::model::newton_euler::ReferenceRobot::new(&Paper4dof.spec()).unwrap();
        let traj = replay_from(&truth, &b, &state, t_new + 1.0);
        let r = largest_after(&traj, t_new, 3).to_degrees();
        eprintln!(
            "4-DOF state {i}: torque stepped from {:?} to {:?}, {t_new:.4} s, {r:.2e} deg after",
            state.tau, s0.tau
        );
        assert!(r <= 1e-5, "{r:e} deg");
    }
    eprintln!("{stepped} of 399 states needed a torque step; failed: {failed:?}");
    assert!(failed.is_empty(), "{failed:?}");
}

/// Feedback by replanning above the least degree: the derivatives a measured state leaves free
/// continued from the plan being followed (`Start::Measured`), the 2-DOF's loop at degree 11
/// meets 0.01 deg from 1 s after t_f with the stiffness 10 % off, within the open-loop law's peak
/// torque; restarting them at zero on every replan diverges. Under the robust law R = 2 (degree
/// 13) continuing them is far better than restarting them, but does not meet 0.01 deg
/// (docs/results.md).
#[test]
fn feedback_above_the_least_degree_converges() {
    use flatarm::motion::online::run::{Feedback, feedback, open_loop_peaks, planner};
    let base = Feedback {
        start: vec![0.0, 0.0],
        target: vec![std::f64::consts::PI, 0.0],
        tf: 1.0,
        every: 0.02,
        horizon: 0.4,
        k_error: 0.1,
        noise: 0.0,
        seed: 1,
        mode: flatarm::Mode::Torque,
        watch: 1.5,
        torque_cap: None,
        restart_free: false,
    };
    let robust = Law::robust(2, flatarm::Mode::Torque).unwrap();
    for (law, degree) in [(Law::Exact, 11), (robust, 13)] {
        let mut p = planner(&Paper2dof, law, degree, 5).unwrap();
        let peaks = open_loop_peaks(p.as_mut(), &base.start, &base.target, base.tf).unwrap();
        let run = Feedback {
            torque_cap: Some(peaks.clone()),
            ..base.clone()
        };
        let r = feedback(&Paper2dof, p.as_mut(), &run).unwrap();
        let residual = r.residual(base.tf + 1.0, &base.target).0.to_degrees();
        let restarted = feedback(
            &Paper2dof,
            p.as_mut(),
            &Feedback {
                restart_free: true,
                ..run.clone()
            },
        )
        .map(|r| r.residual(base.tf + 1.0, &base.target).0.to_degrees());
        eprintln!(
            "feedback, {law} law, degree {degree}, k +10 %, every 20 ms: {residual:.5} deg, peak \
             {:.5} N m (open loop {:.5}); free derivatives restarted: {restarted:?}",
            r.peak_torque(),
            peaks[0]
        );
        assert!(r.peak_torque() <= peaks[0] * (1.0 + 1e-9));
        let restarted = restarted.unwrap_or(f64::INFINITY);
        if law == Law::Exact {
            assert!(residual <= 0.01, "{residual} deg");
            assert!(restarted > 1.0, "{restarted} deg");
        } else {
            assert!(residual < 0.5 * restarted, "{residual} vs {restarted} deg");
        }
    }
}

/// A state of the 4-DOF that the limits leave no slack at (below).
fn without_slack() -> State<4, 3> {
    State {
        q: [
            0.05293979436288543,
            -0.5313313755302189,
            -2.4279892633695717,
            0.3084319942723952,
        ],
        qd: [
            6.908422204460781,
            6.814183192345952,
            -56.24670463248995,
            53.44080448812598,
        ],
        tau: [
            0.2617136893296393,
            -0.37080985153132967,
            -0.016659446064346217,
        ],
    }
}

/// `a`'s plan over `0 ..= t_end`, on 20,001 samples: within `limits` and the spring's `range`,
/// and at rest at the end.
fn within_on_dense(
    a: &Online<'_, Paper4dof, 4, 3>,
    t_end: f64,
    limits: &[MotorLimit; 3],
    range: f64,
) {
    let dense: Vec<_> = (0..=20_000)
        .map(|j| a.sample(t_end * j as f64 / 20_000.0).unwrap())
        .collect();
    for (i, l) in limits.iter().enumerate() {
        let peak = dense.iter().map(|s| s.tau[i].abs()).fold(0.0, f64::max);
        assert!(peak <= l.max_torque.unwrap(), "motor {}: {peak}", i + 1);
        let speed = dense.iter().map(|s| s.qd[i].abs()).fold(0.0, f64::max);
        assert!(speed <= l.max_speed.unwrap(), "motor {}: {speed}", i + 1);
    }
    let deflection = dense.iter().map(|s| s.q[3].abs()).fold(0.0, f64::max);
    assert!(deflection <= range * (1.0 + 1e-9), "{deflection}");
    let end = dense.last().unwrap();
    assert!(end.qd.iter().all(|v| v.abs() < 1e-9), "{end:?}");
}

/// `a`'s shortest stop from `state`, checked: within `limits` at its true extrema and on dense
/// samples, within the spring's `range`, continuing the state, and at rest after it on the
/// Newton-Euler model `truth` (at most 1e-5 deg). Returns its time.
fn checked_stop(
    a: &mut Online<'_, Paper4dof, 4, 3>,
    state: &State<4, 3>,
    limits: &[MotorLimit; 3],
    range: f64,
    truth: &flatarm::model::newton_euler::ReferenceRobot,
) -> f64 {
    let t_stop = a.stop(state, limits).unwrap();
    let u = a.usage(limits).unwrap();
    assert!(u.ratio <= 1.0, "{u:?}");
    continues(a, state, 0);
    within_on_dense(a, t_stop, limits, range);
    let traj = replay_from(truth, a, state, t_stop + 1.0);
    let r = largest_after(&traj, t_stop, 3).to_degrees();
    let peak = largest_after(&traj, 0.0, 3);
    eprintln!(
        "stop in {t_stop:.4} s (ratio {:.5}, motor {}), \
         replayed peak deflection {:.2} deg, {r:.2e} deg after",
        u.ratio,
        u.motor + 1,
        peak.to_degrees()
    );
    assert!(r <= 1e-5, "{r:e} deg");
    assert!(peak <= range * (1.0 + 1e-4), "{}", peak.to_degrees());
    t_stop
}

/// A state the limits leave no slack at (taken from a walk along shortest motions within 95 % of
/// the 4-DOF's limits and its spring's 120 deg range, where the walker's own plan was binding):
/// a stop exists (the rest of that motion), yet the shortest stop of least bending has a local
/// minimum of its peak-to-limit ratio near 0.2 s that the time search alone cannot leave when it
/// starts there (the time of the planner's previous stop: one from the middle of a shortest
/// 140 deg move, 0.197 s). The stop is found whatever that previous time, stays within the limits
/// and the range on dense samples, and on the Newton-Euler model ends at rest. From the trap it
/// is never longer than from no previous stop: there every local search fails, and a free swing
/// (`SWING_STEPS`) finds a stop of 0.333 s, shorter than the 0.4625 s found from the other two
/// (which agree).
#[test]
fn a_stop_without_slack_is_found_from_any_previous_time() {
    let limits = Paper4dof::MOTOR_LIMITS;
    let range = 120f64.to_radians();
    let state = without_slack();
    let truth = flatarm::model::newton_euler::ReferenceRobot::new(&Paper4dof.spec()).unwrap();
    let mut times = Vec::new();
    // The previous stops: none, and the stops from the middle of shortest moves of the first
    // joint by 140 deg (0.197 s, the trap) and by 80 deg (0.505 s).
    for previous in [None, Some(140.0), Some(80.0)] {
        let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
        a.set_max_deflection(&[Some(range)]).unwrap();
        if let Some(deg) = previous {
            let rest = State::rest([0.0; 4], [0.0; 3]);
            let t = a
                .replan_min_time(&rest, &rad([deg, 0.0, 0.0, 0.0]), &limits)
                .unwrap();
            let mid = a.sample(t / 2.0).unwrap().state();
            a.stop(&mid, &limits).unwrap();
        }
        eprint!("previous search {previous:?}: ");
        let t_stop = checked_stop(&mut a, &state, &limits, range, &truth);
        times.push(t_stop);
    }
    // Outside the trap the same stop, to the search's tolerance; from it none longer.
    assert!((times[2] - times[0]).abs() <= 1e-3 * times[0], "{times:?}");
    assert!(times[1] <= times[0] * (1.0 + 1e-3), "{times:?}");
}

/// A state of the 4-DOF where the planned signal's highest derivative that the state fixes
/// (`W''''`) passes near zero while the one above it, which the state leaves free (`W^(5)`), is
/// thousands of times larger (taken from the benchmark's walk, which reached it on a shortest
/// motion within 95 % of the limits and of the spring's 120 deg range, 0.15 s from that
/// motion's end, where the free derivative was 6,750 times the state's highest): a stop exists
/// (the rest of that motion), and is found once the free derivative is stepped far enough. The
/// stop is checked as the one above; a shortest replan to a new target from the same state
/// stays within the limits.
#[test]
fn a_stop_whose_free_derivative_dwarfs_the_state_is_found() {
    let limits = Paper4dof::MOTOR_LIMITS;
    let range = 120f64.to_radians();
    let state = State {
        q: [
            1.0092731183527217,
            2.186500268470951,
            -0.24614076109343463,
            0.1990955441375054,
        ],
        qd: [
            12.70937449301451,
            -7.910231893332738,
            -48.88869088436826,
            54.802017563111775,
        ],
        tau: [1.4282349243077013, 1.042690483565386, -0.02027993724290657],
    };
    let truth = flatarm::model::newton_euler::ReferenceRobot::new(&Paper4dof.spec()).unwrap();
    let mut a = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    a.set_max_deflection(&[Some(range)]).unwrap();
    checked_stop(&mut a, &state, &limits, range, &truth);
    a.replan_min_time(&state, &[0.16258, 0.11302, 0.13728, 0.0], &limits)
        .unwrap();
    let u = a.usage(&limits).unwrap();
    assert!(u.ratio <= 1.0, "{u:?}");
}

/// A probe budget bounds a search's work and changes nothing else: along the 4-DOF's shortest
/// motion, every shortest replan and stop given exactly the probes it made without a budget
/// returns the same time and plan. Given fewer (one fewer, and half), it either returns
/// `OverBudget` and leaves the plan as it was, or, where the budget ran out after the search
/// had found a time within the limits, keeps that time's plan, checked one probe beyond the
/// budget: within the limits and the range on dense samples, and no shorter than the shortest.
/// Both happen. The stop without slack above, which needs hundreds of probes, is refused
/// within a budget of 40.
#[test]
fn a_probe_budget_bounds_the_search_and_changes_nothing_else() {
    let limits = Paper4dof::MOTOR_LIMITS;
    let range = 120f64.to_radians();
    let (a, tf) = shortest_section_5(Some(range));
    let target = rad([60.0, 10.0, -30.0, 0.0]);
    let (mut most, mut refused, mut kept) = (0, 0, 0);
    for i in 1..40 {
        let state = a.sample(tf * i as f64 / 40.0).unwrap().state();
        for stop in [false, true] {
            let call = |b: &mut Online<'_, Paper4dof, 4, 3>| {
                if stop {
                    b.stop(&state, &limits)
                } else {
                    b.replan_min_time(&state, &target, &limits)
                }
            };
            let mut free = a.clone();
            let t_free = call(&mut free).unwrap();
            let probes = free.last_probes();
            most = most.max(probes);
            assert!(probes > 0);
            let mut exact = a.clone();
            exact.set_probe_budget(Some(probes)).unwrap();
            assert_eq!(call(&mut exact), Ok(t_free), "state {i}, stop {stop}");
            assert_eq!(exact.last_probes(), probes);
            for t in [0.0, 0.3 * t_free, t_free] {
                assert_eq!(exact.sample(t), free.sample(t));
            }
            for budget in [probes - 1, probes / 2] {
                if budget == 0 {
                    continue;
                }
                let mut short = a.clone();
                short.set_probe_budget(Some(budget)).unwrap();
                match call(&mut short) {
                    Ok(t) => {
                        assert!(short.last_probes() > budget, "state {i}, stop {stop}");
                        assert!(t >= t_free * (1.0 - 1e-12), "{t} against {t_free}");
                        within_on_dense(&short, t, &limits, range);
                        kept += 1;
                    }
                    Err(e) => {
                        assert_eq!(
                            e,
                            OnlineError::OverBudget { budget },
                            "state {i}, stop {stop}"
                        );
                        for t in [0.0, 0.1, tf] {
                            assert_eq!(short.sample(t), a.sample(t));
                        }
                        refused += 1;
                    }
                }
            }
        }
    }
    eprintln!("at most {most} probes along the motion; under less: {kept} kept, {refused} refused");
    assert!(kept > 0 && refused > 0, "{kept} kept, {refused} refused");
    let hard = without_slack();
    let mut b = Online::<_, 4, 3>::new(&Paper4dof, Law::Exact, 11, 5).unwrap();
    b.set_max_deflection(&[Some(120f64.to_radians())]).unwrap();
    let rest = State::rest([0.0; 4], [0.0; 3]);
    let t = b
        .replan_min_time(&rest, &rad([140.0, 0.0, 0.0, 0.0]), &limits)
        .unwrap();
    b.stop(&b.sample(t / 2.0).unwrap().state(), &limits)
        .unwrap();
    let mut c = b.clone();
    c.stop(&hard, &limits).unwrap();
    eprintln!("the stop without slack: {} probes", c.last_probes());
    assert!(c.last_probes() > 40, "{}", c.last_probes());
    b.set_probe_budget(Some(40)).unwrap();
    assert_eq!(
        b.stop(&hard, &limits),
        Err(OnlineError::OverBudget { budget: 40 })
    );
    assert!(matches!(
        b.set_probe_budget(Some(0)),
        Err(OnlineError::OverBudget { budget: 0 })
    ));
    // The probe count does not cost the planner its `Send` and `Sync`.
    fn shareable<T: Send + Sync>(_: &T) {}
    shareable(&b);
}
