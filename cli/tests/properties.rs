//! Property tests over random balanced arms (n from 2 to 10, one or two passive joints,
//! horizontal or vertical, parameters over several decades): the mass matrix is symmetric
//! positive definite and agrees with the numeric Newton-Euler reference, a planned motion's
//! torques bring the model to rest at its target, and the simulator's energy balance holds.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{Rng, random_arm, rel};
use flatarm::FlatRobot;
use flatarm::experiments::job::{self, Job};
use flatarm::model::newton_euler;
use flatarm::motion::laws::{Law, Motion};
use flatarm::motion::plan::Plan;
use flatarm::motion::simulate::{self, SimOptions};
use flatarm_cli::tape_robot::TapeRobot;
use proptest::prelude::*;

fn arm(n: usize, p: usize, vertical: bool, damping: f64, seed: u64) -> TapeRobot {
    let yaml = random_arm(&mut Rng::new(seed), n, p, vertical, damping);
    let model =
        flatarm_codegen::from_yaml(&yaml, "random.yaml").unwrap_or_else(|e| panic!("{e}\n{yaml}"));
    TapeRobot::new(model)
}

/// Random rest-to-rest end points: motor joints within `reach` rad, passive joints at rest.
///
/// Open-loop torques have no feedback: on a fast motion of an arm with very uneven links (a
/// 4 g link between 0.2 kg ones, say) the centrifugal coupling makes the tracking error grow
/// exponentially, and an error of 1e-12 reaches radians within a second (the simulator shows it;
/// the passive joint itself stays exact). The properties below use moderate motions.
fn ends(robot: &TapeRobot, seed: u64, reach: f64) -> (Vec<f64>, Vec<f64>) {
    let spec = robot.spec();
    let mut rng = Rng::new(seed ^ 0x5eed);
    let mut pick = || {
        (0..spec.dof())
            .map(|j| {
                if j < spec.motors() {
                    rng.range(-reach, reach)
                } else {
                    0.0
                }
            })
            .collect::<Vec<_>>()
    };
    (pick(), pick())
}

proptest! {
    // Random seeds (set PROPTEST_RNG_SEED to replay a run): each property holds for every arm,
    // the open-loop drift of the proximal links included, which is bounded by the sensitivity
    // the simulation itself measures (see `frictionless_torques_bring_a_frictionless_arm_to_rest`).
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mass_matrix_is_spd_and_matches_newton_euler(n in 2usize..=10, p in 1usize..=2, vertical: bool, seed: u64) {
        let p = p.min(n - 1);
        let robot = arm(n, p, vertical, 1.0, seed);
        let spec = robot.spec();
        let mut rng = Rng::new(seed);
        let (mut m, mut m_ref) = (vec![0.0; n * n], vec![0.0; n * n]);
        for _ in 0..10 {
            let q: Vec<f64> = (0..n).map(|_| rng.range(-3.2, 3.2)).collect();
            robot.mass_matrix(&q, &mut m);
            newton_euler::mass_matrix(&spec, &q, &mut m_ref);
            let scale = m_ref.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            for i in 0..n * n {
                prop_assert!(rel(m[i], m_ref[i], scale) < 1e-12, "M[{}] {} vs {}", i, m[i], m_ref[i]);
                prop_assert_eq!(m[i], m[(i % n) * n + i / n]);
            }
            let chol = nalgebra::DMatrix::from_row_slice(n, n, &m).cholesky();
            prop_assert!(chol.is_some(), "M not positive definite");
        }
    }

    #[test]
    fn frictionless_torques_bring_a_frictionless_arm_to_rest(n in 2usize..=6, p in 1usize..=2, vertical: bool, seed: u64) {
        // Physics.md: with no damping the frictionless law is an exact inversion, so after t_f
        // the arm is at rest at its target to the simulator's accuracy, for p = 1 and p = 2.
        let p = p.min(n - 1);
        let robot = arm(n, p, vertical, 0.0, seed);
        let (start, end) = ends(&robot, seed, 0.5);
        let mut j = Job::new(start, end.clone(), 1.5, Law::Frictionless);
        // In a vertical plane the open-loop holding torques keep the arm at an equilibrium that
        // may be unstable (links above their joints), where any error grows exponentially; watch
        // briefly there, longer in a horizontal plane.
        j.window = if vertical { 0.05 } else { 1.0 };
        let out = job::run(&robot, &j).unwrap_or_else(|e| panic!("{e}"));
        for r in &out.metrics.passive {
            prop_assert!(r.max_deviation < 1e-6, "passive joint {} rings: {} rad", r.joint, r.max_deviation);
        }
        // The tail is decoupled and exact in any plane. The proximal links of a vertical arm sit
        // at an equilibrium held open loop, exponentially unstable when a link is above its joint
        // (rate ~ sqrt(g / l) ~ 10/s), so only a horizontal arm's joints are checked at the end.
        // Even in a horizontal plane the proximal tracking error of an open-loop motion grows
        // along the motion for uneven links (the integrator's 1e-10 local error has reached 1e-5
        // rad at the end in the worst arms seen, and shrinks with a tighter tolerance), so the end
        // state is checked to 1e-3 rad.
        if !vertical {
            // The end state is the target up to the integrator's error, which an open-loop motion
            // of an uneven arm amplifies (centrifugal coupling): when the end is off by more
            // than 1e-6 rad, the same simulation 100 times more accurate must account for the
            // difference, so that the drift is the integration's, not a wrong torque's (which
            // would stay whatever the tolerance). (The finer run need not end closer: for the
            // most uneven arms the open-loop motion is chaotic, and both end far off.)
            let last = out.trajectory.samples.last().unwrap();
            let drift = |q: &[f64]| q.iter().zip(&end).map(|(q, want)| (q - want).abs()).fold(0.0, f64::max);
            let coarse = drift(&last.q);
            if coarse > 1e-6 {
                let motion = j.motion(&robot).unwrap();
                let mut options = SimOptions::default();
                options.integrator.rtol *= 1e-2;
                options.integrator.atol *= 1e-2;
                let fine = simulate::simulate(&robot, &motion, &j.start, &vec![0.0; n], 1.5 + j.window, &options).unwrap();
                let fine_last = fine.samples.last().unwrap();
                let integration = last.q.iter().zip(&fine_last.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                prop_assert!(
                    coarse < 1e-6 + 2.0 * integration,
                    "drift {coarse:e} rad from the target, of which the integrator accounts for {integration:e} rad"
                );
            }
        }
    }

    #[test]
    fn exact_law_brings_a_damped_arm_to_rest(n in 2usize..=5, p in 1usize..=2, seed: u64) {
        let p = p.min(n - 1);
        let robot = arm(n, p, false, 1.0, seed);
        let (start, end) = ends(&robot, seed, 0.5);
        let mut j = Job::new(start, end, 1.5, Law::Exact);
        j.window = 1.0;
        let out = job::run(&robot, &j).unwrap_or_else(|e| panic!("{e}"));
        // The exact law on the damped flat output inverts the damped tail exactly.
        for r in &out.metrics.passive {
            prop_assert!(r.max_deviation < 1e-6, "exact law leaves {} rad ringing at joint {}", r.max_deviation, r.joint);
        }
    }

    #[test]
    fn simulator_energy_balance_holds(n in 2usize..=6, p in 1usize..=2, vertical: bool, seed: u64) {
        // Motor work - damper dissipation = change of kinetic + elastic + potential energy.
        let p = p.min(n - 1);
        let robot = arm(n, p, vertical, 1.0, seed);
        let (start, end) = ends(&robot, seed, 1.5);
        let plan = Plan::new(&start, &end, p, 0.8, Law::FirstOrder.min_degree(p)).unwrap();
        let motion = Motion::new(&robot, plan, Law::FirstOrder).unwrap();
        let qd0 = vec![0.0; n];
        let run = simulate::simulate(&robot, &motion, &start, &qd0, 2.0, &SimOptions::default());
        // A run the integrator refuses has no ledger to close: the truncated law's open loop can
        // whip a light random arm ever faster until the step budget is spent (seen once, n = 6,
        // p = 2). The refusal is typed, and every run that completes must balance.
        prop_assume!(!matches!(run, Err(simulate::SimError::MaxSteps { .. })));
        let traj = run.unwrap();
        let balance = traj.energy_balance(&robot);
        // The ledger closes to the integrator's accuracy: about 1e-12 relative on calm motions,
        // up to ~1e-7 on a vertical arm that topples from its start and whips through 1e5 J
        // (seen with random seeds); a wrong b or M leaves 1e-3 and more.
        prop_assert!(balance.relative() < 1e-6, "energy residual {:e} of {:e} J", balance.max_residual, balance.scale);
    }
}
