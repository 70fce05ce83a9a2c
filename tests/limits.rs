//! Motor limits against brute force: the peaks found at the true extrema against dense sampling,
//! and the shortest motion time against a scan of `t_f` (which also checks that feasibility is
//! monotone in `t_f`, the assumption the bisection rests on), for the paper's 2-DOF at R = 1, 2,
//! 3, its 4-DOF with the limits of robots/4dof.yaml, and the vertical 2-DOF, whose gravity torque
//! does not scale with `t_f`.

use flatarm::experiments::job::Job;
use flatarm::motion::laws::{Law, LawError, Mode, Motion};
use flatarm::motion::limits::{self, LimitError, LimitKind};
use flatarm::{FlatRobot, MotorLimit};

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
    flatarm::flat_robot!("robots/4dof.yaml");
    flatarm::flat_robot!("robots/2dof_vertical.yaml");
}
use robots::{Paper2dof, Paper2dofVertical, Paper4dof};

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|d| d.to_radians()).collect()
}

struct Case<'a> {
    robot: &'a dyn FlatRobot,
    job: Job,
    limits: Vec<MotorLimit>,
}

impl Case<'_> {
    fn motion(&self, tf: f64) -> Result<Motion<'_, dyn FlatRobot + '_>, LawError> {
        let mut job = self.job.clone();
        job.time = tf;
        job.motion(self.robot).map_err(|e| match e {
            flatarm::experiments::job::JobError::Law(e) => e,
            flatarm::experiments::job::JobError::Plan(e) => LawError::Plan(e),
            other => panic!("{other}"),
        })
    }

    /// `max(peak / limit)` from `samples` plain samples of the torques and joint speeds: no
    /// extremum search, an independent estimate from below.
    fn sampled_ratio(&self, tf: f64, samples: usize) -> f64 {
        let motion = self.motion(tf).unwrap();
        let m = motion.plan().motors();
        let mut worst: f64 = 0.0;
        for i in 0..=samples {
            let t = tf * i as f64 / samples as f64;
            let tau = motion.torques(t);
            let qd = motion.joint_state(t).qd;
            for (j, l) in self.limits.iter().enumerate().take(m) {
                if let Some(x) = l.max_torque {
                    worst = worst.max(tau[j].abs() / x);
                }
                if let Some(x) = l.max_speed {
                    worst = worst.max(qd[j].abs() / x);
                }
            }
        }
        worst
    }

    /// The shortest feasible `t_f` by a scan: 2 % steps over `[lo, hi]`, asserting that once
    /// feasible every longer time is, then 0.02 % steps across the crossing.
    fn scan(&self, lo: f64, hi: f64) -> f64 {
        let mut times = vec![lo];
        while *times.last().unwrap() < hi {
            times.push(times.last().unwrap() * 1.02);
        }
        let ratios: Vec<f64> = times.iter().map(|&t| self.sampled_ratio(t, 800)).collect();
        for w in ratios.windows(2) {
            assert!(w[1] <= w[0] * (1.0 + 1e-6), "not monotone: {w:?}");
        }
        let k = ratios
            .iter()
            .position(|&r| r <= 1.0)
            .expect("feasible in the scan");
        assert!(k > 0, "already feasible at the scan's start");
        let mut t = times[k - 1];
        while self.sampled_ratio(t, 4000) > 1.0 {
            t *= 1.0002;
        }
        t
    }
}

fn two_dof(law: Law, max_torque: f64) -> Case<'static> {
    Case {
        robot: &Paper2dof,
        job: Job::new(deg(&[0.0, 0.0]), deg(&[180.0, 0.0]), 0.6, law),
        limits: vec![MotorLimit {
            max_torque: Some(max_torque),
            max_speed: Some(30.0),
        }],
    }
}

#[test]
fn the_description_carries_the_limits() {
    let want = MotorLimit {
        max_torque: Some(0.15),
        max_speed: Some(30.0),
    };
    assert_eq!(Paper2dof::MOTOR_LIMITS, [want]);
    assert_eq!(Paper2dof.motor_limits(), &[want]);
    assert_eq!(Paper4dof::MOTOR_LIMITS[2].max_torque, Some(0.8));
    // A robot without a `motors` section has no limit.
    assert!(
        Paper2dofVertical
            .motor_limits()
            .iter()
            .all(|l| !l.is_limited())
    );
}

#[test]
fn peaks_are_at_the_true_extrema() {
    let case = two_dof(Law::Exact, 0.15);
    let motion = case.motion(0.6).unwrap();
    let usage = limits::Usage::of(&motion).unwrap();
    let u = usage.motors[0];
    // Dense sampling approaches the peak from below, to (pi k / N)^2 of it.
    let n = 20_000;
    let (mut tau, mut speed) = (0.0f64, 0.0f64);
    for i in 0..=n {
        let t = 0.6 * i as f64 / n as f64;
        tau = tau.max(motion.torques(t)[0].abs());
        speed = speed.max(motion.joint_state(t).qd[0].abs());
    }
    eprintln!(
        "peak torque {:?}, sampled {tau}; peak speed {:?}, sampled {speed}",
        u.torque, u.speed
    );
    assert!(u.torque.value >= tau && u.torque.value - tau < 1e-6 * tau);
    assert!(u.speed.value >= speed && u.speed.value - speed < 1e-6 * speed);
    // docs/results.md: 0.098 N m at degree 11 (the exact law, paper_2dof).
    assert!((u.torque.value - 0.098).abs() < 0.001);
    let b = usage.binding(&case.limits).unwrap();
    assert_eq!((b.motor, b.kind), (1, LimitKind::Torque));
}

#[test]
fn shortest_time_matches_a_scan_of_t_f_for_r_1_2_3() {
    let mut found = Vec::new();
    for r in 1..=3 {
        let case = two_dof(Law::robust(r, Mode::Torque).unwrap(), 0.15);
        let best = limits::min_time(|tf| case.motion(tf), &case.limits, 0.6).unwrap();
        let scanned = case.scan(best.tf * 0.7, best.tf * 1.5);
        eprintln!(
            "R = {r}: t_f = {:.5} s ({} evaluations, {}), scan {scanned:.5} s",
            best.tf, best.evaluations, best.binding
        );
        assert!(
            (best.tf - scanned).abs() < 1e-3 * scanned,
            "{} vs {scanned}",
            best.tf
        );
        assert!(best.binding.ratio() <= 1.0 && best.binding.ratio() > 0.999);
        found.push(best.tf);
    }
    // Robustness costs time: each order needs a longer motion for the same torque.
    assert!(found[0] < found[1] && found[1] < found[2], "{found:?}");
}

#[test]
fn shortest_time_with_several_motors_and_with_gravity() {
    let four = Case {
        robot: &Paper4dof,
        job: Job::new(
            deg(&[-20.0, -20.0, -20.0, 0.0]),
            deg(&[185.0, 35.0, 20.0, 0.0]),
            0.5,
            Law::Exact,
        ),
        limits: Paper4dof::MOTOR_LIMITS.to_vec(),
    };
    let vertical = Case {
        robot: &Paper2dofVertical,
        job: Job::new(deg(&[-150.0, 0.0]), deg(&[-30.0, 0.0]), 0.8, Law::Exact),
        // Holding at -150 deg takes g S_1 cos(150 deg) = 0.035 N m of the 0.05.
        limits: vec![MotorLimit {
            max_torque: Some(0.05),
            max_speed: None,
        }],
    };
    for case in [four, vertical] {
        let best = limits::min_time(|tf| case.motion(tf), &case.limits, 1.0).unwrap();
        let scanned = case.scan(best.tf * 0.7, best.tf * 1.5);
        eprintln!(
            "{}: t_f = {:.5} s ({}), scan {scanned:.5} s",
            case.robot.spec().name,
            best.tf,
            best.binding
        );
        assert!(
            (best.tf - scanned).abs() < 1e-3 * scanned,
            "{} vs {scanned}",
            best.tf
        );
    }
}

#[test]
fn infeasible_limits_get_a_clear_error() {
    let vertical = Case {
        robot: &Paper2dofVertical,
        job: Job::new(deg(&[-150.0, 0.0]), deg(&[-30.0, 0.0]), 0.8, Law::Exact),
        limits: vec![MotorLimit {
            max_torque: Some(0.03),
            max_speed: None,
        }],
    };
    let e = limits::min_time(|tf| vertical.motion(tf), &vertical.limits, 1.0).unwrap_err();
    assert!(matches!(e, LimitError::Infeasible(_)), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("motor 1 needs 0.03") && msg.contains("against gravity"),
        "{msg}"
    );

    let mut case = two_dof(Law::Exact, 0.15);
    case.limits[0].max_torque = Some(0.0);
    let e = limits::min_time(|tf| case.motion(tf), &case.limits, 0.6).unwrap_err();
    assert_eq!(e.to_string(), "joint 1 max_torque: must be > 0 N m (got 0)");
    case.limits = vec![MotorLimit::NONE];
    let e = limits::min_time(|tf| case.motion(tf), &case.limits, 0.6).unwrap_err();
    assert_eq!(e, LimitError::NoLimits);
    case.limits = vec![];
    let e = limits::min_time(|tf| case.motion(tf), &case.limits, 0.6).unwrap_err();
    assert!(matches!(
        e,
        LimitError::WrongCount {
            expected: 1,
            found: 0
        }
    ));

    // A fixed time whose peak is above the limit.
    let case = two_dof(Law::Exact, 0.05);
    let e = limits::check(&case.motion(0.6).unwrap(), &case.limits).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("motor 1 needs 0.098") && msg.contains("above its max_torque 0.05 N m"),
        "{msg}"
    );
    assert!(limits::check(&case.motion(1.2).unwrap(), &case.limits).is_ok());
}
