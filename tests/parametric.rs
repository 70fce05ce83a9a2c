//! Parametric robots (`flat_robot!("...", parametric)`): run-time geometry and masses, balance
//! checked when the robot is built.

mod common;
use common::{Rng, rel};
use flatarm::FlatRobot;
use flatarm::params::ParamError;
use flatarm::reference;

mod concrete {
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
}
mod parametric {
    flatarm::flat_robot!("robots/4dof.yaml", parametric);
    flatarm::flat_robot!("robots/3dof_vertical.yaml", parametric);
}

#[test]
fn nominal_parametric_robot_equals_the_concrete_one() {
    let p = parametric::Paper4dof::nominal().expect("the description is balanced");
    let mut rng = Rng::new(5);
    for _ in 0..500 {
        let q: [f64; 4] = rng.array(-3.0, 3.0);
        let qd: [f64; 4] = rng.array(-5.0, 5.0);
        let y: [f64; 6] = rng.array(-20.0, 20.0);
        let prox: [[f64; 3]; 2] = [rng.array(-3.0, 3.0), rng.array(-3.0, 3.0)];
        let (a, b) = (p.mass_matrix(&q), concrete::Paper4dof::mass_matrix(&q));
        for i in 0..4 {
            for j in 0..4 {
                assert!(rel(a[i][j], b[i][j], 1e-9) < 1e-14);
            }
        }
        let (a, b) = (p.coriolis(&q, &qd), concrete::Paper4dof::coriolis(&q, &qd));
        for i in 0..4 {
            assert!(rel(a[i], b[i], 1e-9) < 1e-14);
        }
        let (a, b) = (
            p.motor_torques_first_order(&y, &prox),
            concrete::Paper4dof::motor_torques_first_order(&y, &prox),
        );
        for i in 0..3 {
            assert!(rel(a[i], b[i], 1e-9) < 1e-13);
        }
    }
    assert!(
        rel(
            p.natural_frequency(),
            concrete::Paper4dof::NATURAL_FREQUENCY,
            0.0
        ) < 1e-14
    );
}

#[test]
fn perturbed_parameters_match_newton_euler() {
    // A 10 % change of a proximal link's mass and of the spring: still flat, and the dynamics
    // follow the new numbers (checked against the numeric reference, gravity included).
    let mut links = parametric::Vertical3dof::NOMINAL_LINKS;
    let mut passive = parametric::Vertical3dof::NOMINAL_PASSIVE_JOINTS;
    links[0].mass *= 1.1;
    links[0].length *= 0.9;
    passive[0].stiffness *= 1.1;
    let robot = parametric::Vertical3dof::new(links, passive).expect("link 1 need not be balanced");
    let spec = robot.spec();
    let mut rng = Rng::new(6);
    for _ in 0..300 {
        let q: [f64; 3] = rng.array(-3.0, 3.0);
        let qd: [f64; 3] = rng.array(-5.0, 5.0);
        let mut m = [0.0; 9];
        reference::mass_matrix(&spec, &q, &mut m);
        let mm = robot.mass_matrix(&q);
        for i in 0..9 {
            assert!(rel(mm[i / 3][i % 3], m[i], 1e-6) < 1e-12);
        }
        let mut g = [0.0; 3];
        reference::gravity(&spec, &q, &mut g);
        let gg = robot.gravity(&q);
        for i in 0..3 {
            assert!(rel(gg[i], g[i], 1e-3) < 1e-12);
        }
        let mut b = [0.0; 3];
        reference::coriolis(&spec, &q, &qd, &mut b);
        let bb = robot.coriolis(&q, &qd);
        for i in 0..3 {
            assert!(rel(bb[i], b[i], 1e-3) < 1e-12);
        }
    }
    let nominal = parametric::Vertical3dof::nominal().unwrap();
    assert!(
        robot.natural_frequency() > nominal.natural_frequency(),
        "a stiffer spring rings faster"
    );
}

#[test]
fn unbalancing_parameters_are_an_error_not_a_panic() {
    let mut links = parametric::Paper4dof::NOMINAL_LINKS;
    links[2].counterweight_mass = 0.38; // Table III's literal value
    match parametric::Paper4dof::new(links, parametric::Paper4dof::NOMINAL_PASSIVE_JOINTS) {
        Err(ParamError::Unbalanced {
            link,
            offset,
            counterweight,
            ..
        }) => {
            assert_eq!(link, 2);
            assert!((offset * 1e3 - 1.058).abs() < 1e-3, "offset {offset}");
            assert!(rel(counterweight.unwrap(), 0.425, 0.0) < 1e-12);
        }
        other => panic!("expected an imbalance of link 3, got {other:?}"),
    }
    let mut links = parametric::Paper4dof::NOMINAL_LINKS;
    links[1].mass = f64::NAN;
    assert!(matches!(
        parametric::Paper4dof::new(links, parametric::Paper4dof::NOMINAL_PASSIVE_JOINTS),
        Err(ParamError::Invalid {
            index: 1,
            field: "mass",
            ..
        })
    ));
    let mut passive = parametric::Paper4dof::NOMINAL_PASSIVE_JOINTS;
    passive[0].stiffness = 0.0;
    let err =
        parametric::Paper4dof::new(parametric::Paper4dof::NOMINAL_LINKS, passive).unwrap_err();
    assert!(err.to_string().contains("stiffness must be > 0"), "{err}");
}

#[test]
fn runtime_mass_properties_agree_with_the_generator() {
    let robot = parametric::Paper4dof::nominal().unwrap();
    let model = flatarm_codegen::load(&common::root().join("robots/4dof.yaml"), "robots/4dof.yaml")
        .unwrap();
    let props = flatarm::params::mass_properties(robot.links());
    for k in 0..4 {
        assert!(rel(props.inertia[k], model.props.inertia[k], 0.0) < 1e-15);
        assert!(rel(props.static_moment[k], model.props.static_moment[k], 1e-9) < 1e-15);
    }
}
