//! The generated torques at `LANES` points in one call (`law_motor_torques_lanes`, which the
//! online planner fills its grids with) are the torques of the same law point by point
//! (`law_motor_torques`), to the bit, for every law every robot of robots/ emits (p = 1 and
//! p = 2, horizontal and vertical, the Coulomb law, a parametric robot); and short or long
//! slices give no panic.

mod common;
use common::Rng;

use flatarm::{FlatRobot, LANES};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/2dof_coulomb.yaml");
    flatarm::flat_robot!("robots/2dof_vertical.yaml");
    flatarm::flat_robot!("robots/3dof_two_springs.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    pub mod parametric {
        flatarm::flat_robot!("robots/3dof_two_springs.yaml", parametric);
    }
}

/// Every emitted law of `robot` at 50 random sets of `LANES` points: lanes against points.
fn lanes_are_points(robot: &dyn FlatRobot, seed: u64) {
    let spec = robot.spec();
    let (n, p) = (spec.dof(), spec.passive_count());
    let m = n - p;
    let mut rng = Rng::new(seed);
    assert!(!robot.emitted_laws().is_empty(), "{}", spec.name);
    for &law in robot.emitted_laws() {
        let k = law.derivatives(p) + 1;
        for _ in 0..50 {
            let z: Vec<[f64; LANES]> = (0..k).map(|_| rng.array(-50.0, 50.0)).collect();
            let prox: Vec<[[f64; LANES]; 3]> = (0..m - 1)
                .map(|_| std::array::from_fn(|_| rng.array(-4.0, 4.0)))
                .collect();
            let mut tau = vec![[f64::NAN; LANES]; m];
            assert!(
                robot.law_motor_torques_lanes(law, &z, &prox, &mut tau),
                "{law}"
            );
            for l in 0..LANES {
                let zl: Vec<f64> = z.iter().map(|v| v[l]).collect();
                let pl: Vec<[f64; 3]> = prox.iter().map(|v| [v[0][l], v[1][l], v[2][l]]).collect();
                let mut want = vec![f64::NAN; m];
                assert!(robot.law_motor_torques(law, &zl, &pl, &mut want));
                for i in 0..m {
                    assert_eq!(
                        tau[i][l].to_bits(),
                        want[i].to_bits(),
                        "{}: {law}: motor {} lane {l}: {} against {}",
                        spec.name,
                        i + 1,
                        tau[i][l],
                        want[i]
                    );
                }
            }
        }
        // Wrong lengths: whatever fits is written, nothing panics.
        let mut short = vec![[0.0; LANES]; m.saturating_sub(1)];
        robot.law_motor_torques_lanes(law, &[[1.0; LANES]], &[], &mut short);
        let mut long = vec![[0.0; LANES]; m + 2];
        robot.law_motor_torques_lanes(
            law,
            &vec![[1.0; LANES]; k + 3],
            &vec![[[1.0; LANES]; 3]; m + 3],
            &mut long,
        );
        assert!(long[m..].iter().all(|v| *v == [0.0; LANES]), "{law}");
    }
}

#[test]
fn the_torques_at_lanes_are_the_torques_point_by_point() {
    lanes_are_points(&robots::Paper2dof, 1);
    lanes_are_points(&robots::Paper2dofCoulomb, 2);
    lanes_are_points(&robots::Paper2dofVertical, 3);
    lanes_are_points(&robots::TwoSprings3dof, 4);
    lanes_are_points(&robots::Vertical3dof, 5);
    lanes_are_points(&robots::Paper4dof, 6);
    lanes_are_points(&robots::parametric::TwoSprings3dof::nominal().unwrap(), 7);
}
