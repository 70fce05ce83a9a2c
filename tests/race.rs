//! The race to a specification (`flatarm::best::race`) on the paper's 2-DOF, torque mode,
//! 0 -> 180 deg within 0.15 N m and 30 rad/s, settled within 0.1 deg for every stiffness within
//! the band: the shapers' times against an independent computation of the same race (the best
//! shaper's total time, to 3 %), and the chosen flat law faster than the best shaper.

use flatarm::best::Requirement;
use flatarm::best::race::{self, Base, Entrant};
use flatarm::job::Job;
use flatarm::laws;
use flatarm::laws::{Law, Mode};
use flatarm::reference::ReferenceRobot;
use flatarm::shaping::{RigidMotion, RigidTorques, Shaper};
use flatarm::simulate::{self, SimOptions};
use flatarm::sweep::no_progress;
use flatarm::{FlatRobot, PassiveJoint, Spec};
use flatarm::{MotorLimit, Settle, Uncertainty};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
}
use robots::Paper2dof;

fn requirement(k: f64) -> Requirement {
    Requirement {
        limits: vec![MotorLimit {
            max_torque: Some(0.15),
            max_speed: Some(30.0),
        }],
        max_deflection: vec![None],
        uncertainty: vec![Uncertainty {
            stiffness: k,
            damping: 0.0,
        }],
        settle: Settle::Passive(0.1f64.to_radians()),
        mode: Mode::Torque,
    }
}

/// The largest `|q_2|` after the shaped command of `lap` ends, on the Newton-Euler model of the
/// arm with stiffness `k (1 + e)`: the command rebuilt from the lap's parameter.
fn shaped_residual(lap: &race::Lap, e: f64) -> f64 {
    let Entrant::Shaped(kind, base) = lap.entrant else {
        panic!("not shaped")
    };
    let nominal = Paper2dof.spec();
    let modes = laws::modes(&nominal, Mode::Torque).unwrap();
    let shaper = Shaper::for_modes(kind, &modes).unwrap();
    let (from, to) = ([0.0], [std::f64::consts::PI]);
    let x = lap.parameter.unwrap();
    let motion = match base {
        Base::BangCoastBang => RigidMotion::bang_coast_bang(&from, &to, x, 30.0, Some(shaper)),
        Base::Polynomial => RigidMotion::new(&from, &to, x, race::RIGID_DEGREE, Some(shaper)),
    }
    .unwrap();
    let torques = RigidTorques::new(&nominal, &motion).unwrap();
    let passive = [PassiveJoint {
        stiffness: nominal.passive[0].stiffness * (1.0 + e),
        ..nominal.passive[0]
    }];
    let truth = ReferenceRobot::new(&Spec {
        passive: &passive,
        ..nominal
    })
    .unwrap();
    let end = motion.total();
    let traj = simulate::simulate(
        &truth,
        &torques,
        &[0.0, 0.0],
        &[0.0, 0.0],
        end + 2.0,
        &SimOptions::default(),
    )
    .unwrap();
    traj.samples
        .iter()
        .filter(|s| s.t >= end)
        .map(|s| s.q[1].abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_flat_motion_beats_the_best_shaper_at_every_band() {
    let job = Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        1.0,
        Law::Exact,
    );
    // (band, the best shaper's total time computed independently, and whether this race must
    // agree with it to 3 % or may only be faster: at +-20 % its scan finds a ZVDDD motion that
    // settles sooner, which the replay below confirms)
    for (band, shaper_time, agree) in [
        (0.05, 1.200, true),
        (0.10, 1.200, true),
        (0.20, 1.702, false),
    ] {
        let r = race::race(&Paper2dof, &job, &requirement(band), &no_progress).unwrap();
        let shaped = r.fastest_shaped().unwrap();
        let flat = r.fastest_flat().unwrap();
        let ts = shaped.total.unwrap();
        eprintln!(
            "+-{band}: best shaper {} {ts:.4} s, best flat {} {:.4} s",
            shaped.entrant,
            flat.entrant,
            flat.total.unwrap()
        );
        if agree {
            assert!(
                (ts / shaper_time - 1.0).abs() < 0.03,
                "+-{band}: {ts} against {shaper_time}"
            );
        } else {
            assert!(
                ts <= shaper_time * 1.03,
                "+-{band}: {ts} against {shaper_time}"
            );
        }
        assert!(flat.total.unwrap() < ts, "+-{band}");
        // Every stiffness of the band, replayed on the reference model.
        for i in 0..=8 {
            let e = band * (-1.0 + 0.25 * i as f64);
            let q = shaped_residual(shaped, e).to_degrees();
            assert!(q <= 0.1 * 1.02, "+-{band}, k error {e}: {q} deg");
        }
        assert!(shaped.peak_torque.unwrap() <= 0.15 * (1.0 + 1e-9));
    }
}
