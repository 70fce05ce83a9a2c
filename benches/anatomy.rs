//! Where a 64-link arm's time goes: the generated motor torques and mass matrix taken apart, beside
//! the generic RNEA and CRBA of `benches/generic/mod.rs`, on the same machine in one run.
//!
//!     cargo bench --bench anatomy
//!
//! Rows (ns per call, this thread's CPU time, fastest of 50 samples of 200 batches of 64 states):
//! - the sines and cosines of the 62 proximal angles, by `flatarm::math::sin_cos_all` and by
//!   `f64::sin_cos`;
//! - the generated `proximal_torques` (the recursion behind every motor-torque law), and the
//!   generic RNEA with the platform's and with flatarm's `sin_cos`;
//! - the generated `coriolis` and the generic RNEA with `qdd = 0`;
//! - the generated `mass_matrix` (returning a new matrix), `mass_matrix_into` (into a matrix
//!   the caller keeps) and `FlatRobot::mass_matrix` (into the caller's slice), the generic CRBA
//!   with either `sin_cos`, and the fill of the 64 x 64 entries alone from prepared arrays:
//!   `flatarm::math::symmetric_fill_into`, written straight into the caller's matrix (the floor
//!   for any code that writes every entry).
//!
//! Before timing, the generated results are checked against the generic ones.

#[path = "support/clock.rs"]
mod clock;
mod generic;

use clock::Clock;
use flatarm::FlatRobot;
use generic::{Arm, Scratch, Trig};
use std::hint::black_box;

flatarm::flat_robot!("benches/robots/64dof.yaml");

/// Links, and proximal links (the motors but the last).
const N: usize = 64;
const PROXIMAL: usize = 62;
/// States per batch, batches per sample, samples.
const BATCH: usize = 64;
const REPEAT: usize = 200;
const SAMPLES: usize = 50;

/// Fastest of [`SAMPLES`] samples, ns per state.
fn best(mut f: impl FnMut()) -> f64 {
    let mut best = f64::MAX;
    for _ in 0..SAMPLES {
        let t = Clock::now();
        for _ in 0..REPEAT {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / (REPEAT * BATCH) as f64);
    }
    best
}

/// A small deterministic generator of values in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn main() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let spec = Bench64dof.spec();
    let (std_arm, fast_arm) = (Arm::new(&spec, Trig::Std), Arm::new(&spec, Trig::Flatarm));
    let states: Vec<[[f64; N]; 3]> = (0..BATCH)
        .map(|_| [(); 3].map(|_| std::array::from_fn(|_| rng.next())))
        .collect();
    let proximal: Vec<[[f64; 3]; PROXIMAL]> = states
        .iter()
        .map(|[q, qd, qdd]| std::array::from_fn(|k| [q[k], qd[k], qdd[k]]))
        .collect();
    let angles: Vec<[f64; PROXIMAL]> = states
        .iter()
        .map(|[q, ..]| {
            let mut th = 0.0;
            std::array::from_fn(|k| {
                th += q[k];
                th
            })
        })
        .collect();

    check(&states, &proximal, &std_arm);
    println!("64-link arm, ns per call (thread CPU time, fastest of {SAMPLES} samples)");
    println!("| what | ns |");
    println!("|---|---:|");
    torques(&states, &proximal, &angles, [&std_arm, &fast_arm]);
    mass_matrix(&states, [&std_arm, &fast_arm], &mut rng);
}

/// Prints a table row.
fn row(what: &str, ns: f64) {
    println!("| {what} | {ns:.1} |");
}

/// The generated rows and M against the generic RNEA and CRBA on the same states.
fn check(states: &[[[f64; N]; 3]], proximal: &[[[f64; 3]; PROXIMAL]], std_arm: &Arm) {
    let mut scratch = Scratch::new();
    let mut tau = [0.0; N];
    let mut m = vec![0.0; N * N];
    for ([q, qd, qdd], prox) in states.iter().zip(proximal) {
        // The generic torque of joint 63 is what the tail needs from motor 62's side.
        std_arm.rnea(q, qd, qdd, false, &mut tau, &mut scratch);
        let rows = Bench64dof::proximal_torques(prox, tau[PROXIMAL], 0.0);
        for k in 0..PROXIMAL {
            assert!(
                (rows[k] - tau[k]).abs() <= 1e-9 * tau[k].abs().max(1.0),
                "tau_{k}"
            );
        }
        std_arm.crba(q, &mut m, &mut scratch);
        let gm = Bench64dof::mass_matrix(q);
        for (k, x) in gm.iter().flatten().enumerate() {
            assert!(
                (x - m[k]).abs() <= 1e-9 * m[k].abs().max(1e-3),
                "M entry {k}"
            );
        }
    }
}

/// The trigonometry, the motor-torque recursion and b.
fn torques(
    states: &[[[f64; N]; 3]],
    proximal: &[[[f64; 3]; PROXIMAL]],
    angles: &[[f64; PROXIMAL]],
    [std_arm, fast_arm]: [&Arm; 2],
) {
    let mut scratch = Scratch::new();
    let mut tau = [0.0; N];
    row(
        "sin_cos_all of the 62 proximal angles",
        best(|| {
            for a in black_box(angles) {
                black_box(flatarm::math::sin_cos_all(*a));
            }
        }),
    );
    row(
        "f64::sin_cos of the 62 proximal angles",
        best(|| {
            for a in black_box(angles) {
                for &x in a {
                    black_box(x.sin_cos());
                }
            }
        }),
    );
    row(
        "generated proximal_torques",
        best(|| {
            for p in black_box(proximal) {
                black_box(Bench64dof::proximal_torques(p, 0.1, 0.2));
            }
        }),
    );
    for (name, arm) in [
        ("generic RNEA, f64::sin_cos", &std_arm),
        ("generic RNEA, flatarm sin_cos", &fast_arm),
    ] {
        row(
            name,
            best(|| {
                for [q, qd, qdd] in black_box(states) {
                    arm.rnea(q, qd, qdd, true, &mut tau, &mut scratch);
                    black_box(&mut tau);
                }
            }),
        );
    }
    let zero = [0.0; N];
    row(
        "generated coriolis",
        best(|| {
            for [q, qd, _] in black_box(states) {
                black_box(Bench64dof::coriolis(q, qd));
            }
        }),
    );
    row(
        "generic RNEA with qdd = 0, f64::sin_cos",
        best(|| {
            for [q, qd, _] in black_box(states) {
                std_arm.rnea(q, qd, &zero, false, &mut tau, &mut scratch);
                black_box(&mut tau);
            }
        }),
    );
}

/// The mass matrix and the fill of its entries.
fn mass_matrix(states: &[[[f64; N]; 3]], [std_arm, fast_arm]: [&Arm; 2], rng: &mut Rng) {
    let mut scratch = Scratch::new();
    let mut m = vec![0.0; N * N];
    row(
        "generated mass_matrix (returns the matrix)",
        best(|| {
            for [q, ..] in black_box(states) {
                black_box(&Bench64dof::mass_matrix(q));
            }
        }),
    );
    let mut kept = Box::new([[0.0; N]; N]);
    row(
        "generated mass_matrix_into, the caller's matrix",
        best(|| {
            for [q, ..] in black_box(states) {
                Bench64dof::mass_matrix_into(q, &mut kept);
                black_box(&mut kept);
            }
        }),
    );
    row(
        "generated, through FlatRobot::mass_matrix (the caller's slice)",
        best(|| {
            for [q, ..] in black_box(states) {
                Bench64dof.mass_matrix(q, &mut m);
                black_box(&mut m);
            }
        }),
    );
    for (name, arm) in [
        ("generic CRBA, f64::sin_cos", &std_arm),
        ("generic CRBA, flatarm sin_cos", &fast_arm),
    ] {
        row(
            name,
            best(|| {
                for [q, ..] in black_box(states) {
                    arm.crba(q, &mut m, &mut scratch);
                    black_box(&mut m);
                }
            }),
        );
    }
    let v: [[f64; N]; 6] = [(); 6].map(|_| std::array::from_fn(|_| rng.next()));
    row(
        "symmetric_fill_into alone, the caller's matrix (the floor)",
        best(|| {
            for _ in 0..BATCH {
                flatarm::math::symmetric_fill_into(&mut kept, black_box(&v));
                black_box(&mut kept);
            }
        }),
    );
}
