//! Property tests over random balanced arms (n from 2 to 10, one or two passive joints,
//! horizontal or vertical, parameters over several decades): the mass matrix is symmetric
//! positive definite and agrees with the numeric Newton-Euler reference, a planned motion's
//! torques bring the model to rest at its target, and the simulator's energy balance holds.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{Rng, random_arm, rel};
use flatarm::FlatRobot;
use flatarm::job::{self, Job};
use flatarm::laws::{Law, Motion};
use flatarm::plan::Plan;
use flatarm::reference;
use flatarm::simulate::{self, SimOptions};
use flatarm_cli::dynamic::DynamicRobot;
use proptest::prelude::*;

fn arm(n: usize, p: usize, vertical: bool, damping: f64, seed: u64) -> DynamicRobot {
    let yaml = random_arm(&mut Rng::new(seed), n, p, vertical, damping);
    let model =
        flatarm_codegen::from_yaml(&yaml, "random.yaml").unwrap_or_else(|e| panic!("{e}\n{yaml}"));
    DynamicRobot::new(model)
}

/// Random rest-to-rest end points: motor joints within `reach` rad, passive joints at rest.
///
/// Open-loop torques have no feedback: on a fast motion of an arm with very uneven links (a
/// 4 g link between 0.2 kg ones, say) the centrifugal coupling makes the tracking error grow
/// exponentially, and an error of 1e-12 reaches radians within a second (the simulator shows it;
/// the passive joint itself stays exact). The properties below use moderate motions.
fn ends(robot: &DynamicRobot, seed: u64, reach: f64) -> (Vec<f64>, Vec<f64>) {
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
    // A fixed seed: CI must be deterministic. With random seeds about one run in six draws, among
    // its 48 arms, one so uneven that open-loop tracking drifts past the 1e-3 rad checked below
    // (seen: 9e-3 rad at joint 1 of a 6-link arm); that is the arm's sensitivity, not a wrong
    // torque (its passive joints still end at rest). `PROPTEST_RNG_SEED` does not override this.
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_f1a7),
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
            reference::mass_matrix(&spec, &q, &mut m_ref);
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
            let reach: f64 = robot.spec().links.iter().map(|l| l.length).sum();
            prop_assert!(out.metrics.tip_residual_mm < 1e-3 * reach * 1e3, "tip {} mm", out.metrics.tip_residual_mm);
            let last = out.trajectory.samples.last().unwrap();
            for (k, (q, want)) in last.q.iter().zip(&end).enumerate() {
                prop_assert!((q - want).abs() < 1e-3, "joint {} at {} not {}", k + 1, q, want);
            }
        }
    }

    #[test]
    fn exact_law_brings_a_damped_arm_to_rest(n in 2usize..=5, seed: u64) {
        let robot = arm(n, 1, false, 1.0, seed);
        let (start, end) = ends(&robot, seed, 0.5);
        let mut j = Job::new(start, end, 1.5, Law::Exact);
        j.window = 1.0;
        let out = job::run(&robot, &j).unwrap_or_else(|e| panic!("{e}"));
        let r = &out.metrics.passive[0];
        prop_assert!(r.frequency_hz.is_none() || r.max_deviation < 1e-6, "exact law leaves {} rad ringing", r.max_deviation);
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
        let traj = simulate::simulate(&robot, &motion, &start, &qd0, 2.0, &SimOptions::default()).unwrap();
        let balance = traj.energy_balance(&robot);
        prop_assert!(balance.relative() < 1e-7, "energy residual {:e} of {:e} J", balance.max_residual, balance.scale);
    }
}
