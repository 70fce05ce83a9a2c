//! Identification against known truths: synthetic decays with known `k` and `c` (seeded noise at
//! 1 % and 5 % of the amplitude, a drifting offset), and a decay of the full nonlinear model
//! simulated with the motor held still.

use super::*;
use crate::robots;
use flatarm::FlatRobot;
use flatarm::motion::simulate::{SimOptions, simulate_prescribed};

/// A small seeded generator (xorshift64*) and Gaussian noise by Box-Muller.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.unit().max(1e-300), self.unit());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The paper's 2-DOF: J_2 = 3.5e-5 kg m^2.
fn paper() -> &'static dyn FlatRobot {
    robots::compiled("2dof.yaml").unwrap()
}

/// `q(t)` of `J qdd + c qd + k q = 0` from `q0` at rest, plus noise (`noise` x amplitude) and a
/// drift of the offset, sampled at `rate` for `duration` s.
fn synthetic(
    (j, k, c): (f64, f64, f64),
    noise: f64,
    drift: f64,
    (rate, duration): (f64, f64),
    seed: u64,
) -> Decay {
    let wn = (k / j).sqrt();
    let zeta = c / (2.0 * (k * j).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let q0 = 0.1;
    let mut rng = Rng(seed);
    let n = (rate * duration) as usize;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let q = t
        .iter()
        .map(|&t| {
            let e = (-zeta * wn * t).exp();
            let clean = q0 * e * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
            clean + 0.01 + drift * t + noise * q0 * rng.gauss()
        })
        .collect();
    Decay::new(t, q).unwrap()
}

#[test]
fn synthetic_decays_give_back_k_and_c() {
    let spec = paper().spec();
    let j = joint_inertia(&spec, 2).unwrap();
    assert!((j - 3.5e-5).abs() < 1e-12, "{j}");
    let (k, c) = (2.6e-3, 1.87e-5);
    // (noise, drift rad/s, k tolerance, c tolerance)
    let cases = [
        (0.01, 0.0, 0.005, 0.05),
        (0.01, 2e-3, 0.005, 0.05),
        (0.05, 0.0, 0.01, 0.15),
        (0.05, 2e-3, 0.01, 0.15),
    ];
    for (noise, drift, tol_k, tol_c) in cases {
        for seed in [1, 2, 3] {
            let decay = synthetic((j, k, c), noise, drift, (200.0, 20.0), seed);
            let id = identify(&spec, 2, &decay).unwrap();
            let (ek, ec) = (id.stiffness.0 / k - 1.0, id.damping.0 / c - 1.0);
            eprintln!(
                "noise {noise}, drift {drift}, seed {seed}: k {:+.3} % (sd {:.3} %), c {:+.2} % (sd {:.2} %)",
                100.0 * ek,
                100.0 * id.stiffness.1 / k,
                100.0 * ec,
                100.0 * id.damping.1 / c
            );
            assert!(ek.abs() < tol_k && ec.abs() < tol_c, "k {ek:e}, c {ec:e}");
            // The reported uncertainty covers the error.
            assert!(
                ek.abs() * k < 4.0 * id.stiffness.1 + 1e-12,
                "k error beyond 4 sd"
            );
            assert!(
                ec.abs() * c < 4.0 * id.damping.1 + 1e-12,
                "c error beyond 4 sd"
            );
            assert!((id.fit.drift - drift).abs() < 1e-3);
            // A sound record of the file's own joint: nothing refused or suspected.
            assert_eq!(id.verdict, Verdict::default(), "{:?}", id.verdict);
        }
    }
}

#[test]
fn a_simulated_decay_of_the_full_model_gives_back_the_description() {
    // The motor holds joint 1 at 30 deg; joint 2 starts deflected by 10 deg, at rest.
    let robot = paper();
    let hold = |_t: f64, q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]| {
        q[0] = 30f64.to_radians();
    };
    let options = SimOptions {
        output_dt: 5e-3,
        ..SimOptions::default()
    };
    let traj =
        simulate_prescribed(robot, &hold, &[10f64.to_radians()], &[0.0], 15.0, &options).unwrap();
    let t: Vec<f64> = traj.samples.iter().map(|s| s.t).collect();
    let q: Vec<f64> = traj.samples.iter().map(|s| s.q[1]).collect();
    let spec = robot.spec();
    let id = identify(&spec, 2, &Decay::new(t, q).unwrap()).unwrap();
    let (k, c) = (spec.passive[0].stiffness, spec.passive[0].damping);
    eprintln!("k {} vs {k}, c {} vs {c}", id.stiffness.0, id.damping.0);
    assert!((id.stiffness.0 / k - 1.0).abs() < 1e-4);
    assert!((id.damping.0 / c - 1.0).abs() < 1e-3);
}

#[test]
fn bad_decays_are_refused() {
    let spec = paper().spec();
    let j = joint_inertia(&spec, 2).unwrap();
    let (k, c) = (2.6e-3, 1.87e-5);
    // 1.4 Hz for 1.5 s: two periods.
    let short = synthetic((j, k, c), 0.0, 0.0, (200.0, 1.5), 1);
    let e = identify(&spec, 2, &short).unwrap_err();
    assert!(matches!(e, IdentifyError::TooFewPeriods { .. }), "{e}");
    assert!(e.to_string().contains("at least 3"), "{e}");
    // Negative damping: it grows.
    let grows = synthetic((j, k, -c), 0.01, 0.0, (200.0, 10.0), 1);
    let v = identify(&spec, 2, &grows).unwrap().verdict;
    assert!(
        v.refusals
            .iter()
            .any(|r| r.contains("does not decay") && r.contains("grows")),
        "{v:?}"
    );
    // Not a passive joint; too few samples; uneven steps.
    assert!(
        joint_inertia(&spec, 1)
            .unwrap_err()
            .to_string()
            .contains("passive joints are 2..=2")
    );
    let e = Decay::new(vec![0.0; 10], vec![0.0; 10]).unwrap_err();
    assert!(matches!(e, IdentifyError::TooShort { found: 10 }));
    let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
    t[50] += 0.003;
    let e = Decay::new(t, vec![0.0; 100]).unwrap_err();
    assert!(e.to_string().contains("not uniform"), "{e}");
}

#[test]
fn decay_files_must_be_t_q() {
    let dir = std::env::temp_dir().join(format!("flatarm_identify_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.csv");
    std::fs::write(&path, "time,angle\n0,1\n").unwrap();
    let e = read_decay(&path).unwrap_err().to_string();
    assert!(
        e.contains("the header is `time,angle`") && e.contains("`t,q`"),
        "{e}"
    );
    std::fs::write(&path, "t,q\n0,1\n0.01,x\n").unwrap();
    let e = read_decay(&path).unwrap_err().to_string();
    assert!(e.contains("line 3: q is not a number"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The fit judges itself: each bad record below is one a user has handed `identify`, and each is
/// caught by the check named for it, while the sound records above pass every check.
#[test]
fn records_that_cannot_support_the_numbers_are_refused_or_suspected() {
    let spec = paper().spec();
    let j = joint_inertia(&spec, 2).unwrap();
    let (k, c) = (2.6e-3, 1.87e-5);

    // Noise alone: whatever the fit finds, it is not a result.
    let mut rng = Rng(7);
    let t: Vec<f64> = (0..4000).map(|i| i as f64 / 200.0).collect();
    let q: Vec<f64> = t.iter().map(|_| 1e-3 * rng.gauss()).collect();
    match identify(&spec, 2, &Decay::new(t, q).unwrap()) {
        Err(e) => eprintln!("noise: {e}"),
        Ok(id) => {
            eprintln!("noise: k {:e}, {:?}", id.stiffness.0, id.verdict);
            assert!(!id.verdict.accepted());
        }
    }

    // A decay drowned in noise three times its size.
    let drowned = synthetic((j, k, c), 3.0, 0.0, (200.0, 20.0), 3);
    match identify(&spec, 2, &drowned) {
        Err(e) => eprintln!("drowned: {e}"),
        Ok(id) => assert!(
            id.verdict
                .refusals
                .iter()
                .any(|r| r.contains("mostly noise")),
            "{:?}",
            id.verdict
        ),
    }

    // The same clean decay with its time column in ms: a clean fit, k 1e-6 of the file's.
    let clean = synthetic((j, k, c), 0.01, 0.0, (200.0, 20.0), 1);
    let ms = Decay::new(clean.t.iter().map(|t| 1e3 * t).collect(), clean.q.clone()).unwrap();
    let id = identify(&spec, 2, &ms).unwrap();
    assert!((id.stiffness.0 / (1e-6 * k) - 1.0).abs() < 0.01);
    assert!(id.verdict.accepted(), "{:?}", id.verdict);
    assert!(
        id.verdict.suspicions.iter().any(|s| s.contains("in ms")),
        "{:?}",
        id.verdict
    );

    // Sampled at 1.6 Hz, below twice the joint's 1.37 Hz: the record shows a clean 0.23 Hz.
    let aliased = synthetic((j, k, 0.2 * c), 0.0, 0.0, (1.6, 60.0), 1);
    let id = identify(&spec, 2, &aliased).unwrap();
    let alias_hz = 1.6 - (k / j).sqrt() / std::f64::consts::TAU;
    assert!((id.fit.omega_d / std::f64::consts::TAU / alias_hz - 1.0).abs() < 0.01);
    assert!(
        id.verdict.suspicions.iter().any(|s| s.contains("aliased")),
        "{:?}",
        id.verdict
    );

    // Four samples per period, not aliased but too coarse to resolve the decay.
    let hz = (k / j).sqrt() / std::f64::consts::TAU;
    let coarse = synthetic((j, k, c), 0.0, 0.0, (4.0 * hz, 30.0), 1);
    match identify(&spec, 2, &coarse) {
        Err(e) => eprintln!("coarse: {e}"),
        Ok(id) => assert!(
            id.verdict
                .refusals
                .iter()
                .any(|r| r.contains("samples per period")),
            "{:?}",
            id.verdict
        ),
    }
}
