//! A whole point-to-point job for the 4-DOF, as a user runs it: plan the flat outputs, sample the
//! first-order torque profile at 1 kHz, and simulate 3 s of the full nonlinear model under it.
//! Target: under 10 ms. Prints the median and fastest of repeated runs (wall time).
//!
//!     cargo bench --bench job

use flatarm::motion::laws::{Law, Motion};
use flatarm::motion::plan::Plan;
use flatarm::motion::simulate::{AfterEnd, SampledProfile, SimOptions, simulate};
use std::time::Instant;

flatarm::flat_robot!("robots/4dof.yaml");

fn deg(v: [f64; 4]) -> [f64; 4] {
    v.map(f64::to_radians)
}

/// Plan, sample, simulate; returns the final passive angle (so nothing is optimised away).
fn job(sampled: bool) -> f64 {
    let (start, end) = (
        deg([-20.0, -20.0, -20.0, 0.0]),
        deg([185.0, 35.0, 20.0, 0.0]),
    );
    let plan = Plan::new(&start, &end, 1, 0.5, 11).expect("valid plan");
    let motion = Motion::new(&Paper4dof, plan, Law::FirstOrder).expect("valid law");
    let options = SimOptions::default();
    let traj = if sampled {
        let profile = motion.sample(1000.0).expect("valid rate");
        let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Zero)
            .expect("valid profile");
        simulate(&Paper4dof, &input, &start, &[0.0; 4], 3.0, &options)
    } else {
        simulate(&Paper4dof, &motion, &start, &[0.0; 4], 3.0, &options)
    }
    .expect("simulation runs");
    traj.samples.last().map_or(0.0, |s| s.q[3])
}

fn time(label: &str, runs: usize, f: impl Fn() -> f64) {
    let mut ms: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "{label}: median {:.2} ms, fastest {:.2} ms ({runs} runs)",
        ms[runs / 2],
        ms[0]
    );
}

fn main() {
    // `cargo test` runs bench targets with `--bench`-less arguments only when asked; be quick then.
    let runs = if std::env::args().any(|a| a == "--bench") {
        30
    } else {
        1
    };
    time(
        "4-DOF job: plan + 1 kHz first-order profile + 3 s simulation of the sampled profile",
        runs,
        || job(true),
    );
    time(
        "4-DOF job: plan + 3 s simulation under the continuous law",
        runs,
        || job(false),
    );
}
