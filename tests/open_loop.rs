//! `flatarm::experiments::amplification`: an open-loop run whose tracking error is the integrator's own error
//! grown by an unstable open loop is told apart from a run whose error is the law's.
//!
//! The 16-link bench arm (14 light links ahead of the 4-DOF's heavy balanced tail) moving every
//! motor joint 10 deg in 2 s: its planned torques match the Newton-Euler model to rounding, yet
//! the open-loop simulation ends far from the plan. The independent evidence that this is
//! amplified integration error and not the torques: the error shrinks as the integrator's
//! tolerance tightens, and a weak servo around the same torques holds the motion. The paper's
//! 2-DOF under the first-order law (a truncated law on a damped joint) has a real error of the
//! law's, which a looser run reproduces, and must not be flagged.

use flatarm::FlatRobot;
use flatarm::experiments::amplification::{self, FLOOR};
use flatarm::experiments::job::{self, Drive, Job, Outcome};
use flatarm::model::newton_euler;
use flatarm::motion::laws::Law;

mod robots {
    flatarm::flat_robot!("benches/robots/16dof.yaml");
    flatarm::flat_robot!("robots/2dof.yaml");
}
use robots::{Bench16dof, Paper2dof};

/// Runs `job` on `robot` under its planned torques and reference; returns the outcome and the
/// check's verdict.
fn run<R: FlatRobot>(robot: &R, job: &Job) -> (Outcome, Option<amplification::Amplification>) {
    let outcome = job::run(robot, job).expect("simulation");
    let verdict = amplification::check_run(robot, job, &outcome).expect("check run");
    (outcome, verdict)
}

/// The largest motor tracking error of a run, rad.
fn tracking(o: &Outcome) -> f64 {
    o.metrics
        .tracking
        .iter()
        .map(|t| t.during.max(t.after))
        .fold(0.0, f64::max)
}

fn arm_job() -> Job {
    let n = 16;
    let mut end = vec![10f64.to_radians(); n];
    end[n - 1] = 0.0;
    let mut job = Job::new(vec![0.0; n], end, 2.0, Law::Exact);
    job.window = 0.5;
    job
}

#[test]
fn the_torques_are_exact_but_the_open_loop_amplifies_the_integrators_error() {
    let robot = Bench16dof;
    let job = arm_job();
    // The torques along the plan are Newton-Euler's to rounding.
    let motion = job.motion(&robot).expect("plan");
    for i in 0..=20 {
        let t = 0.1 * f64::from(i);
        let js = motion.joint_state(t);
        let tau = motion.torques(t);
        let id = newton_euler::inverse_dynamics_checked(&robot.spec(), &js.q, &js.qd, &js.qdd)
            .expect("reference");
        for (a, b) in tau.iter().zip(&id) {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "t {t}: {a} vs {b}");
        }
    }
    let (open, verdict) = run(&robot, &job);
    let amplified = verdict.expect("the open-loop error is flagged as amplified");
    assert!(amplified.error > 1f64.to_radians(), "{amplified:?}");
    assert_eq!(amplified.error, tracking(&open));
    assert_eq!(amplified.rtol, [1e-10, 1e-8]);
    let message = amplified.to_string();
    assert!(
        message.contains("rtol 1e-8") && message.contains("servo"),
        "{message}"
    );
    // A tighter tolerance leaves a smaller error (at 1.5 s, before it saturates at the size of
    // the arm's angles): it is the integrator's, grown.
    let mut tight = job.clone();
    tight.integrator.rtol = 1e-12;
    tight.integrator.atol = 1e-14;
    let (tighter, _) = run(&robot, &tight);
    let at = |o: &Outcome, t: f64| {
        let s = o
            .trajectory
            .samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .expect("sample");
        let plan = motion.joint_state(t);
        s.q.iter()
            .zip(&plan.q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e10, e12) = (at(&open, 1.5), at(&tighter, 1.5));
    assert!(
        e12 < 0.1 * e10 && e10 < 1e-3,
        "at 1.5 s: rtol 1e-12 {e12:e} rad, 1e-10 {e10:e} rad"
    );
    // A weak servo around the same torques holds the motion.
    let servo = Job {
        drive: Drive::Servo {
            kp: vec![0.1; 15],
            kd: vec![0.005; 15],
        },
        ..job
    };
    let (held, verdict) = run(&robot, &servo);
    assert!(verdict.is_none());
    assert!(tracking(&held) < 1e-6, "servoed: {} rad", tracking(&held));
}

#[test]
fn a_laws_own_error_is_not_flagged() {
    let robot = Paper2dof;
    let job = Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        0.6,
        Law::FirstOrder,
    );
    let (open, verdict) = run(&robot, &job);
    // The first-order law on the damped joint leaves a real error, in the motor joint too.
    assert!(open.metrics.passive[0].max_deviation > 0.1f64.to_radians());
    assert!(tracking(&open) > FLOOR, "{}", tracking(&open));
    assert_eq!(verdict, None, "the looser run agrees");
}
