//! Parametric robots (`flat_robot!("...", parametric)`): run-time geometry and masses, balance
//! checked when the robot is built.

mod common;
use common::{Rng, rel};
use flatarm::FlatRobot;
use flatarm::ParamError;
use flatarm::balance::Fix;
use flatarm::model::newton_euler;
use flatarm::rules::{Field, Item};

mod concrete {
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/3dof_vertical.yaml");
}
mod parametric {
    flatarm::flat_robot!("robots/2dof.yaml", parametric);
    flatarm::flat_robot!("robots/4dof.yaml", parametric);
    flatarm::flat_robot!("robots/3dof_vertical.yaml", parametric);
    // A long coupled chain: the recursive form, its static moments `S_k` fields too.
    flatarm::flat_robot!("benches/robots/16dof.yaml", parametric);
    // Beyond 16 links the mass matrix's entries come from `mass_matrix_parts` through a loop,
    // written straight into the trait's slice.
    flatarm::flat_robot!("benches/robots/32dof.yaml", parametric);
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
        newton_euler::mass_matrix(&spec, &q, &mut m);
        let mm = robot.mass_matrix(&q);
        for i in 0..9 {
            assert!(rel(mm[i / 3][i % 3], m[i], 1e-6) < 1e-12);
        }
        let mut g = [0.0; 3];
        newton_euler::gravity(&spec, &q, &mut g);
        let gg = robot.gravity(&q);
        for i in 0..3 {
            assert!(rel(gg[i], g[i], 1e-3) < 1e-12);
        }
        let mut b = [0.0; 3];
        newton_euler::coriolis(&spec, &q, &qd, &mut b);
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
        Err(ParamError::Unbalanced(u)) => {
            assert_eq!(u.link, 3);
            assert!((u.offset * 1e3 - 1.058).abs() < 1e-3, "offset {}", u.offset);
            let Fix::AtItsDistance { mass, .. } = u.fix else {
                panic!("{:?}", u.fix)
            };
            assert!(rel(mass, 0.425, 0.0) < 1e-12);
        }
        other => panic!("expected an imbalance of link 3, got {other:?}"),
    }
    let mut links = parametric::Paper4dof::NOMINAL_LINKS;
    links[1].mass = f64::NAN;
    assert!(matches!(
        parametric::Paper4dof::new(links, parametric::Paper4dof::NOMINAL_PASSIVE_JOINTS),
        Err(ParamError::Invalid {
            item: Item::Link(2),
            field: Field::Mass,
            ..
        })
    ));
    let mut passive = parametric::Paper4dof::NOMINAL_PASSIVE_JOINTS;
    passive[0].stiffness = 0.0;
    let err =
        parametric::Paper4dof::new(parametric::Paper4dof::NOMINAL_LINKS, passive).unwrap_err();
    assert_eq!(
        err.to_string(),
        "joint 4 stiffness: must be > 0 N m/rad (got 0)"
    );
}

/// The parametric robot's run-time constants are the fixed robot's: one derivation, two
/// emissions.
#[test]
fn parametric_constants_equal_the_fixed_robots() {
    let robot = parametric::Paper4dof::nominal().unwrap();
    assert_eq!(robot.tail_inertias(), &concrete::Paper4dof::TAIL_INERTIAS);
    assert_eq!(
        robot.natural_frequency(),
        concrete::Paper4dof::NATURAL_FREQUENCY
    );
}

/// Sensitivity study: torques planned with the nominal parameters, applied to an arm
/// whose spring or damper is 10 % off. Prints the residual the error leaves, per law; the figures
/// are in docs/results.md.
#[test]
fn ten_percent_error_in_k_or_c() {
    use flatarm::motion::laws::{Law, Motion};
    use flatarm::motion::plan::Plan;
    use flatarm::motion::simulate::{SimOptions, simulate};
    let nominal = parametric::Paper2dof::nominal().unwrap();
    let (start, end) = ([0.0, 0.0], [std::f64::consts::PI, 0.0]);
    let residual = |plant: &parametric::Paper2dof, law: Law, degree: usize| {
        let plan = Plan::new(&start, &end, 1, 0.6, degree).unwrap();
        let motion = Motion::new(&nominal, plan, law).unwrap();
        let t_end = motion.end_time() + 2.0;
        let traj = simulate(
            plant,
            &motion,
            &start,
            &[0.0, 0.0],
            t_end,
            &SimOptions::default(),
        )
        .unwrap();
        traj.samples
            .iter()
            .filter(|s| s.t >= 0.6)
            .map(|s| s.q[1].abs())
            .fold(0.0, f64::max)
    };
    let with = |dk: f64, dc: f64| {
        let mut p = parametric::Paper2dof::NOMINAL_PASSIVE_JOINTS;
        p[0].stiffness *= dk;
        p[0].damping *= dc;
        parametric::Paper2dof::new(parametric::Paper2dof::NOMINAL_LINKS, p).unwrap()
    };
    let mut table = Vec::new();
    let robust = |r| Law::robust(r, flatarm::Mode::Torque).unwrap();
    for (law, degree) in [
        (Law::Frictionless, 9),
        (Law::FirstOrder, 11),
        (Law::Exact, 11),
        (robust(2), 15),
        (robust(3), 19),
    ] {
        let exact_plant = residual(&nominal, law, degree);
        let k_off = residual(&with(1.1, 1.0), law, degree);
        let c_off = residual(&with(1.0, 1.1), law, degree);
        table.push((law, exact_plant, k_off, c_off));
        eprintln!(
            "{law}: residual {:.5} deg nominal, {:.5} deg with k +10 %, {:.5} deg with c +10 %",
            exact_plant.to_degrees(),
            k_off.to_degrees(),
            c_off.to_degrees()
        );
    }
    let (_, f_nom, f_k, _) = table[0];
    let (_, e_nom, e_k, e_c) = table[2];
    // The robust laws of the parametric robot (emitted for the file's robust_orders) trade the
    // residual of a stiffness error for peak torque: order d^R (docs/physics.md, "Robustness
    // orders").
    let (r2, r3) = (table[3].2, table[4].2);
    assert!(
        r2 < e_k / 5.0 && r3 < r2 / 5.0,
        "R = 2: {r2}, R = 3: {r3} vs exact {e_k}"
    );
    // The cancellation at t_f rests on the spring: with k 10 % off every law leaves about the
    // same large residual (the friction compensation no longer matters).
    assert!(
        e_k > 100.0 * e_nom,
        "a stiffness error spoils the exact law ({e_k} vs {e_nom})"
    );
    assert!(
        (e_k / f_k - 1.0).abs() < 0.15,
        "with k off, exact {e_k} ~ frictionless {f_k}"
    );
    // A damping error leaves a residual proportional to it: 10 % of what ignoring the damper
    // altogether leaves (the frictionless law on the damped plant).
    let ratio = e_c / f_nom;
    assert!(
        (0.05..0.2).contains(&ratio),
        "a 10 % damping error leaves {ratio} of the friction effect"
    );
    assert!(e_c < e_k, "a damper error matters less than a spring error");
}

/// `links` with the first `proximal` changed by `change(link, k / proximal)` (the balanced tail
/// left as it is, so that the arm stays flat).
fn vary<const N: usize>(
    mut links: [flatarm::Link; N],
    proximal: usize,
    change: impl Fn(&mut flatarm::Link, f64),
) -> [flatarm::Link; N] {
    for (k, l) in links.iter_mut().take(proximal).enumerate() {
        change(l, k as f64 / proximal as f64);
    }
    links
}

#[test]
fn a_parametric_recursive_robot_matches_newton_euler() {
    // Every proximal link changed (the tail left balanced): the recursion's S_k, J_k and a_k are
    // run-time fields and follow the new numbers.
    let links = vary(parametric::Bench16dof::NOMINAL_LINKS, 14, |l, f| {
        l.mass *= 1.0 + 0.3 * f;
        l.length *= 1.0 - 0.2 * f;
        l.com *= 1.0 - 0.5 * f;
        l.inertia *= 1.0 + f;
    });
    let robot = parametric::Bench16dof::new(links, parametric::Bench16dof::NOMINAL_PASSIVE_JOINTS)
        .expect("the tail is untouched, so the arm stays flat");
    let worst = common::compare_with_newton_euler(&robot, 500, 16);
    assert!(worst > 0.0);
    // And the nominal robot is the concrete one's model (tests/dynamics.rs checks that against
    // Newton-Euler too).
    let nominal = parametric::Bench16dof::nominal().expect("balanced");
    common::compare_with_newton_euler(&nominal, 100, 17);
}

#[test]
fn a_parametric_arm_of_32_links_matches_newton_euler() {
    let links = vary(parametric::Bench32dof::NOMINAL_LINKS, 30, |l, f| {
        l.mass *= 1.0 + 0.3 * f;
        l.length *= 1.0 - 0.2 * f;
    });
    let robot = parametric::Bench32dof::new(links, parametric::Bench32dof::NOMINAL_PASSIVE_JOINTS)
        .expect("the tail is untouched, so the arm stays flat");
    common::compare_with_newton_euler(&robot, 100, 32);
    // The by-value matrix is the one written into the caller's.
    let q: [f64; 32] = std::array::from_fn(|k| 0.1 * k as f64 - 1.0);
    let mut m = [[f64::NAN; 32]; 32];
    robot.mass_matrix_into(&q, &mut m);
    assert_eq!(m, robot.mass_matrix(&q));
}
