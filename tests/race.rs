//! The race to a specification (`flatarm::experiments::best::race`) on the paper's 2-DOF, torque mode,
//! 0 -> 180 deg within 0.15 N m and 30 rad/s, settled within 0.1 deg for every stiffness within
//! the band: the shapers' times against an independent computation of the same race (the best
//! shaper's total time, to 3 %), and the chosen flat law faster than the best shaper; with the
//! `optimise` feature (on in `cargo test --workspace`, where the command line turns it on), the
//! limit against the same computation and replayed, and the optimised continuous torque.

use flatarm::FlatRobot;
use flatarm::experiments::best::Requirement;
use flatarm::experiments::best::race::{self, Base, Entrant};
use flatarm::experiments::job::Job;
use flatarm::experiments::shaping::{RigidMotion, RigidTorques, Shaper};
use flatarm::experiments::sweep::no_progress;
use flatarm::motion::laws;
use flatarm::motion::laws::{Law, Mode};
use flatarm::{MotorLimit, Settle, Uncertainty};

mod common;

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
    let end = motion.total();
    let traj = common::replay(&nominal, e, &torques, &[0.0, 0.0], end);
    common::largest_after(&traj, end, 1)
}

// One test per band, so that the three races run side by side. Each gives the band, the best
// shaper's total time and the limit computed independently, and whether this race's shaper must
// agree with it to 3 % or may only be faster: at +-20 % its scan finds a ZVDDD motion that settles
// sooner, which the replay confirms.

#[test]
fn the_flat_motion_beats_the_best_shaper_at_5_percent() {
    flat_beats_the_best_shaper(0.05, 1.200, 0.873, true);
}

#[test]
fn the_flat_motion_beats_the_best_shaper_at_10_percent() {
    flat_beats_the_best_shaper(0.10, 1.200, 0.985, true);
}

#[test]
fn the_flat_motion_beats_the_best_shaper_at_20_percent() {
    flat_beats_the_best_shaper(0.20, 1.702, 1.197, false);
}

fn flat_beats_the_best_shaper(band: f64, shaper_time: f64, limit: f64, agree: bool) {
    let job = Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        1.0,
        Law::Exact,
    );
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
    let l = r.limit.as_ref().unwrap().tf;
    eprintln!("+-{band}: limit {l:.4} s against {limit}");
    assert!(
        (l / limit - 1.0).abs() < 0.03,
        "+-{band}: limit {l} against {limit}"
    );
    // Every stiffness of the band, replayed on the reference model.
    for i in 0..=8 {
        let e = band * (-1.0 + 0.25 * i as f64);
        let q = shaped_residual(shaped, e).to_degrees();
        assert!(q <= 0.1 * 1.02, "+-{band}, k error {e}: {q} deg");
    }
    assert!(shaped.peak_torque.unwrap() <= 0.15 * (1.0 + 1e-9));
}

/// The limit's command: piecewise-constant torques.
#[cfg(feature = "optimise")]
struct Steps {
    h: f64,
    tau: Vec<f64>,
    knots: Vec<f64>,
}

#[cfg(feature = "optimise")]
impl flatarm::motion::simulate::TorqueInput for Steps {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        let i = (t / self.h).floor();
        tau[0] = if t < 0.0 || i as usize >= self.tau.len() {
            0.0
        } else {
            self.tau[i as usize]
        };
    }

    fn breakpoints(&self) -> &[f64] {
        &self.knots
    }

    fn motors(&self) -> Option<usize> {
        Some(1)
    }
}

/// The limit's command, replayed on the Newton-Euler model at the band's ends and centre, meets
/// the requirement it was computed for (within the second-order cone's conservative amplitude),
/// reaches the target, and has converged in the number of intervals.
#[cfg(feature = "optimise")]
#[test]
fn the_limit_is_a_command_that_meets_the_requirement() {
    let job = Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        1.0,
        Law::Exact,
    );
    let req = requirement(0.10);
    let coarse =
        flatarm::experiments::best::limit::limit(&Paper2dof, &job, &req, 400, 1.07).unwrap();
    let fine = flatarm::experiments::best::limit::limit(&Paper2dof, &job, &req, 800, 1.07).unwrap();
    assert!(
        (fine.tf / coarse.tf - 1.0).abs() < 0.005,
        "{} against {}",
        fine.tf,
        coarse.tf
    );
    let h = coarse.tf / coarse.torques.len() as f64;
    let input = Steps {
        h,
        knots: (1..=coarse.torques.len()).map(|i| i as f64 * h).collect(),
        tau: coarse.torques.clone(),
    };
    assert!(
        coarse
            .torques
            .iter()
            .all(|t| t.abs() <= 0.15 * (1.0 + 1e-6))
    );
    settles_within_the_limits(&input, coarse.tf, &[-0.1, 0.0, 0.1]);
}

/// `input`, replayed on the Newton-Euler model of the arm with each stiffness error of
/// `errors`, leaves at most 0.1 deg after `end`, keeps the motor joint within 30 rad/s, and
/// ends about the target (the rigid angle pi, the oscillation within the tolerance).
#[cfg(feature = "optimise")]
fn settles_within_the_limits(
    input: &dyn flatarm::motion::simulate::TorqueInput,
    end: f64,
    errors: &[f64],
) {
    for &e in errors {
        let traj = common::replay(&Paper2dof.spec(), e, input, &[0.0, 0.0], end);
        let q2 = common::largest_after(&traj, end, 1).to_degrees();
        assert!(q2 <= 0.1 * 1.001, "k error {e}: {q2} deg");
        let speed = traj
            .samples
            .iter()
            .map(|s| s.qd[0].abs())
            .fold(0.0, f64::max);
        assert!(speed <= 30.0 * 1.01, "{speed}");
        let last = traj.samples.last().unwrap();
        assert!((last.q[0] - std::f64::consts::PI).abs() < 0.2f64.to_radians());
    }
}

/// The optimised continuous torque: a little slower than the limit, much faster than the
/// minimum-degree flat law, and its samples at the knots, replayed by linear interpolation (as
/// a drive replays `plan --csv`) on the Newton-Euler model, settle within the tolerance over
/// the band.
#[cfg(feature = "optimise")]
#[test]
fn the_optimised_ramps_replay_exactly_and_settle() {
    use flatarm::experiments::best::limit::{self, Shape};
    use flatarm::motion::simulate::{AfterEnd, SampledProfile};
    let job = Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        1.0,
        Law::Exact,
    );
    let req = requirement(0.10);
    let steps = limit::shortest(&Paper2dof, &job, &req, (400, Shape::Steps), 1.07).unwrap();
    let ramps = limit::shortest(&Paper2dof, &job, &req, (400, Shape::Ramps), 1.07).unwrap();
    eprintln!("steps {:.4} s, ramps {:.4} s", steps.tf, ramps.tf);
    assert!(ramps.tf >= steps.tf * 0.999 && ramps.tf <= steps.tf * 1.05);
    assert!(ramps.tf < 1.0657 * 0.95, "{}", ramps.tf);
    let (t, tau) = ramps.knots().unwrap();
    let input = SampledProfile::from_samples(t[1], &tau, AfterEnd::Zero).unwrap();
    settles_within_the_limits(&input, ramps.tf, &[-0.1, -0.05, 0.0, 0.05, 0.1]);
}
