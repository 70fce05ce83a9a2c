//! The generated inverse of `joints_from_flat_<law>`: `flat_from_state_<law>` (with
//! `proximal_from_state`) maps a state (angles, velocities, the torques now) to the flat outputs'
//! derivatives, and the law's forward functions give that state back, its accelerations those of
//! the forward dynamics (computed here by the simulator's own Cholesky on the generated M, b, g),
//! and its torques, to 1e-12, over random states: every robot of robots/ (p = 1 and p = 2,
//! horizontal and vertical), the exact law and every emitted robust law (their free derivatives
//! random), and a parametric robot. docs/physics.md, "From a measured state to the flat outputs".

mod common;
use common::Rng;

use flatarm::{FlatRobot, Law};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/2dof_vertical.yaml");
    flatarm::flat_robot!("robots/3dof_two_springs.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    pub mod parametric {
        flatarm::flat_robot!("robots/3dof_two_springs.yaml", parametric);
    }
}

/// The worst relative error of the round trip over `states` random states of `robot`, for each
/// of its laws that has an inverse; asserts 1e-12 on every entry.
fn round_trip(robot: &dyn FlatRobot, states: usize, seed: u64) -> Vec<(Law, f64)> {
    let spec = robot.spec();
    let (n, p) = (spec.dof(), spec.passive_count());
    let m = n - p;
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    for &law in robot.emitted_laws() {
        let Some(free) = flatarm::tail::free_derivatives(law, p) else {
            // The paper's truncated laws have no inverse, and say so.
            let mut z = vec![0.0; law.derivatives(p) + 1];
            assert!(!robot.law_flat_from_state(
                law,
                &[0.0; 8][..n],
                &[0.0; 8][..n],
                &[0.0; 8][..m],
                &[],
                &mut z
            ));
            continue;
        };
        let mut worst: f64 = 0.0;
        for _ in 0..states {
            // Any angles; deflections within a turn; speeds and torques of a fast motion.
            let q: Vec<f64> = (0..n)
                .map(|j| {
                    if j < m {
                        rng.range(-3.2, 3.2)
                    } else {
                        rng.range(-1.5, 1.5)
                    }
                })
                .collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.range(-20.0, 20.0)).collect();
            let tau: Vec<f64> = (0..m).map(|_| rng.range(-0.5, 0.5)).collect();
            let free_values: Vec<f64> = (0..free)
                .map(|i| rng.range(-1.0, 1.0) * 5f64.powi(i as i32 + 2 * p as i32 + 3))
                .collect();
            let mut z = vec![f64::NAN; law.derivatives(p) + 1];
            assert!(
                robot.law_flat_from_state(law, &q, &qd, &tau, &free_values, &mut z),
                "{law}"
            );
            assert_eq!(
                &z[z.len() - free..],
                &free_values[..],
                "the free derivatives pass through"
            );
            let mut prox = vec![[f64::NAN; 3]; m - 1];
            assert!(robot.proximal_from_state(&q, &qd, &tau, &mut prox));
            let mut joints = vec![[f64::NAN; 3]; n];
            assert!(robot.law_joints(law, &z, &prox, &mut joints));
            let mut tau_back = vec![f64::NAN; m];
            assert!(robot.law_motor_torques(law, &z, &prox, &mut tau_back));
            let mut qdd = vec![0.0; n];
            flatarm::motion::simulate::forward_dynamics(robot, &q, &qd, &tau, &mut qdd).unwrap();
            let scale = |xs: &[f64]| xs.iter().fold(1e-3f64, |a, x| a.max(x.abs()));
            // Torques relative to the range drawn (0.5 N m), the rest to the largest entry.
            let (sq, sqd, sqdd, st) = (scale(&q), scale(&qd), scale(&qdd), scale(&tau).max(0.5));
            for j in 0..n {
                for (k, (got, want, s)) in [
                    (joints[j][0], q[j], sq),
                    (joints[j][1], qd[j], sqd),
                    (joints[j][2], qdd[j], sqdd),
                ]
                .into_iter()
                .enumerate()
                {
                    let e = (got - want).abs() / s;
                    assert!(
                        e <= 1e-12,
                        "{}: {law}: joint {} derivative {k}: {got:e} vs {want:e} ({e:e})",
                        spec.name,
                        j + 1
                    );
                    worst = worst.max(e);
                }
            }
            for i in 0..m {
                let e = (tau_back[i] - tau[i]).abs() / st;
                assert!(
                    e <= 1e-12,
                    "{}: {law}: tau_{}: {} vs {} ({e:e})",
                    spec.name,
                    i + 1,
                    tau_back[i],
                    tau[i]
                );
                worst = worst.max(e);
            }
        }
        out.push((law, worst));
    }
    out
}

#[test]
fn every_robot_round_trips_to_1e_12() {
    let robots: [(&dyn FlatRobot, &str); 5] = [
        (&robots::Paper2dof, "p = 1, horizontal"),
        (
            &robots::Paper2dofVertical,
            "p = 1, vertical, gravity on the last motor",
        ),
        (&robots::TwoSprings3dof, "p = 2, horizontal"),
        (&robots::Vertical3dof, "p = 1, vertical, a proximal joint"),
        (&robots::Paper4dof, "p = 1, horizontal, two proximal joints"),
    ];
    for (i, (robot, what)) in robots.iter().enumerate() {
        let worst = round_trip(*robot, 2000, 20 + i as u64);
        assert!(!worst.is_empty());
        for (law, e) in worst {
            eprintln!("{} ({what}): {law}: worst {e:.1e}", robot.spec().name);
        }
    }
}

#[test]
fn a_parametric_robot_round_trips() {
    let robot = robots::parametric::TwoSprings3dof::nominal().unwrap();
    let worst = round_trip(&robot, 500, 3);
    assert!(worst.iter().any(|(l, _)| *l == Law::Exact));
}

/// The generated inverse is the runtime's numeric one (flatarm_core::tail on numbers).
#[test]
fn generated_and_numeric_inverses_agree() {
    use flatarm::tail::{TailMeasurement, exact_from_measurement};
    let robot = robots::TwoSprings3dof;
    let sym = flatarm::motion::laws::tail_symbols(&robot.spec()).unwrap();
    let mut rng = Rng::new(9);
    for _ in 0..200 {
        let q: [f64; 3] = rng.array(-1.0, 1.0);
        let qd: [f64; 3] = rng.array(-5.0, 5.0);
        let tau = [rng.range(-0.2, 0.2)];
        let z = robots::TwoSprings3dof::flat_from_state_exact(&q, &qd, &tau);
        let m = TailMeasurement {
            th_n: q.iter().sum(),
            thd_n: qd.iter().sum(),
            q: q[1..].to_vec(),
            qd: qd[1..].to_vec(),
            torque: tau[0],
        };
        let numeric = exact_from_measurement(&mut flatarm::algebra::Numeric, &sym, &m);
        for (a, b) in z.iter().zip(&numeric) {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0),
                "{a} vs {b}"
            );
        }
    }
}
