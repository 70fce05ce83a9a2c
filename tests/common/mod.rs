//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// A small deterministic generator (splitmix64) so that "random" states are reproducible.
pub struct Rng(u64);

impl Rng {
    /// A generator with a fixed seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// An array of values uniform in [lo, hi).
    pub fn array<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        std::array::from_fn(|_| self.range(lo, hi))
    }
}

/// Relative difference with a floor on the scale, so that values near zero compare absolutely
/// against `scale`.
pub fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(scale)
}

/// The workspace root (these helpers serve the root crate's tests and, through `#[path]`, the
/// CLI crate's).
pub fn root() -> std::path::PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if dir.join("robots").is_dir() {
        dir
    } else {
        dir.parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or(dir)
    }
}

/// A random balanced arm: n links, p passive joints at the end, the tail links balanced by
/// counterweights (or by a centred last link), parameters over a decade or two; each passive
/// joint's spring gives its link a natural frequency of 0.3 to 10 Hz about the joint (a spring
/// picked in N m/rad instead gives stiff joints on light links, whose kHz modes no physical arm
/// has and an explicit integrator crawls through); its damping is `damping_scale` times a value
/// in 1e-6..1e-4 N m s/rad.
pub fn random_arm(rng: &mut Rng, n: usize, p: usize, vertical: bool, damping_scale: f64) -> String {
    let m0 = n - p; // 1-based last motor joint
    let mut links = Vec::new();
    let mut inertia_about_joint = vec![0.0; n + 1];
    // Build from the tip so that each balancing counterweight knows the distal mass.
    let mut distal = 0.0;
    for k in (1..=n).rev() {
        let mass = 10f64.powf(rng.range(-2.5, -0.5));
        let length = rng.range(0.05, 0.4);
        let inertia = mass * length * length * rng.range(0.01, 0.2);
        let needs_balance = k >= m0 && k >= 2;
        let (com, cw) = if k == n && needs_balance {
            (0.0, None)
        } else {
            let com = length * rng.range(0.2, 0.6);
            if needs_balance {
                let d = length * rng.range(0.05, 0.3);
                (com, Some(((mass * com + distal * length) / d, d)))
            } else {
                (com, None)
            }
        };
        let (cm, cd) = cw.unwrap_or((0.0, 0.0));
        inertia_about_joint[k] =
            inertia + mass * com * com + cm * cd * cd + distal * length * length;
        let cw_text = cw
            .map(|(m, d)| format!(", counterweight: {{ mass: {m:e}, distance: {d:e} }}"))
            .unwrap_or_default();
        links.push(format!("  - {{ mass: {mass:e}, inertia: {inertia:e}, length: {length:e}, com: {com:e}{cw_text} }}"));
        distal += mass + cm;
    }
    links.reverse();
    let passive: Vec<String> = (m0 + 1..=n)
        .map(|j| {
            let w = std::f64::consts::TAU * 10f64.powf(rng.range(-0.5, 1.0));
            format!(
                "  - {{ joint: {j}, stiffness: {:e}, damping: {:e} }}",
                inertia_about_joint[j] * w * w,
                damping_scale * 10f64.powf(rng.range(-6.0, -4.0))
            )
        })
        .collect();
    format!(
        "name: random_arm\nplane: {}\nlinks:\n{}\npassive_joints:\n{}\n",
        if vertical { "vertical" } else { "horizontal" },
        links.join("\n"),
        passive.join("\n")
    )
}

use flatarm::FlatRobot;
use flatarm::model::newton_euler;

/// Agreement asked of the generated dynamics with the Newton-Euler reference.
pub const TOL: f64 = 1e-12;

/// Compares M, b, g, the tip and the motor-torque recursion of `robot` with the reference at
/// `states` random states; returns the worst relative error seen.
pub fn compare_with_newton_euler(robot: &dyn FlatRobot, states: usize, seed: u64) -> f64 {
    let spec = robot.spec();
    let n = spec.dof();
    let m0 = spec.motors();
    let mut rng = Rng::new(seed);
    let mut worst: f64 = 0.0;
    let (mut m, mut m_ref) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut v, mut v_ref) = (vec![0.0; n], vec![0.0; n]);
    // Scales: the largest inertia, Coriolis and gravity magnitudes, so that entries that are
    // zero by symmetry compare absolutely.
    let j_scale: f64 = {
        let q = vec![0.0; n];
        newton_euler::mass_matrix(&spec, &q, &mut m_ref);
        m_ref.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
    };
    let g_scale = spec.gravity.max(1.0) * j_scale;
    for _ in 0..states {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.2, 3.2)).collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.range(-8.0, 8.0)).collect();
        robot.mass_matrix(&q, &mut m);
        newton_euler::mass_matrix(&spec, &q, &mut m_ref);
        for i in 0..n * n {
            let e = rel(m[i], m_ref[i], j_scale);
            assert!(
                e < TOL,
                "{}: M[{}][{}] {} vs reference {} ({e:e})",
                spec.name,
                i / n,
                i % n,
                m[i],
                m_ref[i]
            );
            worst = worst.max(e);
        }
        for i in 0..n {
            for j in 0..n {
                assert_eq!(m[i * n + j], m[j * n + i], "M symmetric");
            }
        }
        robot.coriolis(&q, &qd, &mut v);
        newton_euler::coriolis(&spec, &q, &qd, &mut v_ref);
        for i in 0..n {
            let e = rel(v[i], v_ref[i], 64.0 * j_scale);
            assert!(
                e < TOL,
                "{}: b[{i}] {} vs reference {} ({e:e})",
                spec.name,
                v[i],
                v_ref[i]
            );
            worst = worst.max(e);
        }
        robot.gravity(&q, &mut v);
        newton_euler::gravity(&spec, &q, &mut v_ref);
        for i in 0..n {
            let e = rel(v[i], v_ref[i], g_scale);
            assert!(
                e < TOL,
                "{}: g[{i}] {} vs reference {} ({e:e})",
                spec.name,
                v[i],
                v_ref[i]
            );
            worst = worst.max(e);
        }
        let tip = robot.tip(&q);
        let tip_ref = newton_euler::tip(&spec, &q);
        for i in 0..2 {
            assert!((tip[i] - tip_ref[i]).abs() < 1e-15 * 8.0, "tip");
        }
        // The recursion from the tip against full inverse dynamics: a tail at rest except for
        // its torque, so the motor torques are RNE torques + the tail torque on every joint.
        let prox: Vec<[f64; 3]> = (0..m0 - 1)
            .map(|_| {
                [
                    rng.range(-3.0, 3.0),
                    rng.range(-5.0, 5.0),
                    rng.range(-20.0, 20.0),
                ]
            })
            .collect();
        let tail_torque = rng.range(-0.1, 0.1);
        let tail_angle = rng.range(-3.0, 3.0);
        let mut tau = vec![0.0; m0];
        let mut tau_ref = vec![0.0; m0];
        robot.motor_torques(&prox, tail_torque, tail_angle, &mut tau);
        newton_euler::motor_torques(&spec, &prox, tail_torque, tail_angle, &mut tau_ref);
        for i in 0..m0 {
            let e = rel(tau[i], tau_ref[i], g_scale.max(1e-3));
            assert!(
                e < TOL,
                "{}: tau[{i}] {} vs reference {} ({e:e})",
                spec.name,
                tau[i],
                tau_ref[i]
            );
            worst = worst.max(e);
        }
    }
    worst
}

/// Cholesky succeeds: M is positive definite.
pub fn assert_positive_definite(robot: &dyn FlatRobot, seed: u64) {
    let n = robot.spec().dof();
    let mut rng = Rng::new(seed);
    let mut m = vec![0.0; n * n];
    for _ in 0..200 {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.2, 3.2)).collect();
        robot.mass_matrix(&q, &mut m);
        let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
        assert!(mm.cholesky().is_some(), "M not positive definite at {q:?}");
    }
}

/// The Newton-Euler model of `spec`'s arm with every passive joint's stiffness times `1 + e`:
/// the true arm of a stiffness error, for replays.
pub fn stiffer(spec: &flatarm::Spec, e: f64) -> newton_euler::ReferenceRobot {
    let passive: Vec<flatarm::PassiveJoint> = spec
        .passive
        .iter()
        .map(|pj| flatarm::PassiveJoint {
            stiffness: pj.stiffness * (1.0 + e),
            ..*pj
        })
        .collect();
    newton_euler::ReferenceRobot::new(&flatarm::Spec {
        passive: &passive,
        ..*spec
    })
    .expect("a stiffness error keeps the arm valid")
}

/// The largest `|q_j|` of a simulation's samples from `from` (s) on.
pub fn largest_after(traj: &flatarm::motion::simulate::Trajectory, from: f64, j: usize) -> f64 {
    traj.samples
        .iter()
        .filter(|s| s.t >= from)
        .map(|s| s.q[j].abs())
        .fold(0.0, f64::max)
}

/// `input` applied open loop from rest at `start` to the Newton-Euler model of `spec`'s arm with
/// every stiffness times `1 + e`, watched 2 s after `end` (s).
pub fn replay(
    spec: &flatarm::Spec,
    e: f64,
    input: &dyn flatarm::motion::simulate::TorqueInput,
    start: &[f64],
    end: f64,
) -> flatarm::motion::simulate::Trajectory {
    let truth = stiffer(spec, e);
    let rest = vec![0.0; start.len()];
    let options = flatarm::motion::simulate::SimOptions::default();
    flatarm::motion::simulate::simulate(&truth, input, start, &rest, end + 2.0, &options)
        .expect("the replay runs")
}
