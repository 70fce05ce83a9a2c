//! Servo references and closed-loop simulation: a long arm replayed open loop from a sampled
//! profile drifts away from its target, the same profile as feedforward of a PD loop on the
//! sampled references brings it there, and the tracking errors say how closely the motors
//! followed.

use flatarm::FlatRobot;
use flatarm::experiments::job::{self, Commands, Drive, Job};
use flatarm::motion::laws::{Law, Motion};
use flatarm::motion::simulate::{AfterEnd, SampledProfile, SampledReference};

mod robots {
    flatarm::flat_robot!("benches/robots/8dof.yaml");
}
use robots::Bench8dof;

fn deg(x: &[f64]) -> Vec<f64> {
    x.iter().map(|d| d.to_radians()).collect()
}

/// The motion's motor joints sampled as `flatarm plan --references` writes them.
fn references<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    t: &[f64],
    dt: f64,
) -> SampledReference {
    let m = motion.plan().motors();
    let rows: Vec<[Vec<f64>; 3]> = t
        .iter()
        .map(|&ti| {
            let js = motion.joint_state(ti);
            [
                js.q[..m].to_vec(),
                js.qd[..m].to_vec(),
                js.qdd[..m].to_vec(),
            ]
        })
        .collect();
    let samples: Vec<[&[f64]; 3]> = rows
        .iter()
        .map(|r| [&r[0][..], &r[1][..], &r[2][..]])
        .collect();
    SampledReference::new(dt, &samples).unwrap()
}

#[test]
fn the_servo_brings_the_replayed_long_arm_to_its_target() {
    // 8 links, 7 motors: 0 -> (90, 30, 30, 30, 30, 30, 30, 0) deg in 1 s, exact law.
    let robot = Bench8dof;
    let job0 = Job::new(
        deg(&[0.0; 8]),
        deg(&[90.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 0.0]),
        1.0,
        Law::Exact,
    );
    let analytic = job::run(&robot, &job0).unwrap().metrics;
    let motion = job0.motion(&robot).unwrap();
    let profile = motion.sample(2000.0).unwrap();
    let torques = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Zero).unwrap();
    // Open loop, with the plan as the reference that the tracking errors are measured from.
    let open_commands = Commands {
        torques: Some(&torques),
        reference: Some(&motion),
        torque_end: torques.end_time(),
        degree: 0,
    };
    let open = job::run_commands(&robot, &open_commands, &job0)
        .unwrap()
        .metrics;
    let refs = references(&motion, &profile.t, profile.dt);
    let motors = robot.spec().motors();
    let servo_job = Job {
        drive: Drive::Servo {
            kp: vec![2.0; motors],
            kd: vec![0.05; motors],
        },
        ..job0.clone()
    };
    let commands = Commands {
        torques: Some(&torques),
        reference: Some(&refs),
        torque_end: torques.end_time(),
        degree: 0,
    };
    let servo = job::run_commands(&robot, &commands, &servo_job)
        .unwrap()
        .metrics;
    let worst_tracking = |m: &job::Metrics| {
        m.tracking
            .iter()
            .map(|t| t.during.max(t.after))
            .fold(0.0, f64::max)
    };
    eprintln!(
        "8-DOF end-effector distance from its target at the end: analytic torques {:.4} mm, \
         2 kHz open loop {:.1} mm, 2 kHz with the servo {:.4} mm (tracking {:.2e} deg)",
        analytic.tip_final_mm,
        open.tip_final_mm,
        servo.tip_final_mm,
        worst_tracking(&servo).to_degrees()
    );
    // The analytic torques reach the target; their 2 kHz samples, open loop, do not: the
    // proximal chain has no spring to bring it back, so the interpolation error drifts away.
    assert!(analytic.tip_final_mm < 0.01);
    assert!(open.tip_final_mm > 50.0);
    assert!(
        worst_tracking(&open) > 0.1,
        "open loop, the joints leave their plan"
    );
    // With the servo: within 1 mm, every joint on its plan, and no new vibration.
    assert!(servo.tip_final_mm < 1.0);
    assert_eq!(servo.tracking.len(), motors);
    assert!(worst_tracking(&servo).to_degrees() < 0.01);
    assert!(servo.passive[0].max_deviation.to_degrees() < 0.01);
    // The servo did little: the feedforward carries the motion, so the price is the same.
    for (a, b) in servo.peak_torque.iter().zip(&analytic.peak_torque) {
        assert!((a - b).abs() < 0.05 * b.abs().max(1e-3), "{a} vs {b}");
    }
}

#[test]
fn a_drive_without_what_it_needs_is_refused() {
    let robot = Bench8dof;
    let job0 = Job {
        drive: Drive::Prescribed,
        ..Job::new(
            deg(&[0.0; 8]),
            deg(&[10.0; 7].iter().chain(&[0.0]).copied().collect::<Vec<_>>()),
            1.0,
            Law::Exact,
        )
    };
    let none = Commands {
        torques: None,
        reference: None,
        torque_end: 1.0,
        degree: 0,
    };
    let e = job::run_commands(&robot, &none, &job0).unwrap_err();
    assert!(e.to_string().contains("needs a reference motion"), "{e}");
    let bad = Job {
        drive: Drive::Servo {
            kp: vec![1.0; 7],
            kd: vec![-1.0; 7],
        },
        ..job0.clone()
    };
    let motion = job0.motion(&robot).unwrap();
    let e = job::run_commands(
        &robot,
        &Commands {
            torques: Some(&motion),
            reference: Some(&motion),
            torque_end: 1.0,
            degree: 0,
        },
        &bad,
    )
    .unwrap_err();
    assert!(e.to_string().contains("KD of joint 1 is -1"), "{e}");
}
