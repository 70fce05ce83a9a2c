//! A 41 x 41 sensitivity map of the paper's 2-DOF (relative errors of -30 % .. +30 % in k and in
//! c; the exact law, degree 11, 0 -> 180 deg in 0.6 s, torque mode, 2 s watched after t_f): 1681
//! simulations of the full nonlinear model, on a 1-thread and on a 2-thread rayon pool.
//! Targets: under 2 s on 2 cores, and at least 1.8x faster on 2 threads than on 1.
//! Prints the median and fastest wall time of repeated runs and the ratio, and checks that both
//! pools give the same map bit for bit.
//!
//!     cargo bench --bench sweep
//!
//! Wall time, not CPU time: the point is the parallel speed-up. On a machine shared with other
//! work, a busy core shows as a lower ratio; the fastest run is the least disturbed one. To tell
//! the sweep's scaling from the machine's, the bench also times a calibration between the runs:
//! the same number of independent pure-arithmetic tasks on both pools, which is the speed-up any
//! embarrassingly parallel work can get from the two cores at that moment.

use flatarm::experiments::sweep::{self, SensitivityMap, SweepOptions};
use flatarm::motion::laws::{Law, Mode, Motion};
use flatarm::motion::plan::Plan;
use std::time::Instant;

flatarm::flat_robot!("robots/2dof.yaml");

fn map(threads: usize, errors: &[f64]) -> (SensitivityMap, f64) {
    let plan = Plan::new(&[0.0, 0.0], &[std::f64::consts::PI, 0.0], 1, 0.6, 11).expect("plan");
    let motion = Motion::new(&Paper2dof, plan, Law::Exact).expect("law");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let options = SweepOptions::default();
    let start = Instant::now();
    let m = pool
        .install(|| {
            sweep::sensitivity(
                &motion,
                Mode::Torque,
                errors,
                errors,
                &options,
                &sweep::no_progress,
            )
        })
        .expect("sweep runs");
    (m, start.elapsed().as_secs_f64())
}

/// 1681 independent tasks of pure arithmetic (about as long as the sweep's simulations, no
/// memory traffic) on a pool of `threads`: the wall time.
fn calibration(threads: usize) -> f64 {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let start = Instant::now();
    let total: f64 = pool.install(|| {
        (0..1681u32)
            .into_par_iter()
            .map(|i| {
                let mut x = f64::from(i) * 1e-3;
                for _ in 0..200_000 {
                    x = x * 0.999_999 + 1e-7;
                }
                x
            })
            .sum()
    });
    std::hint::black_box(total);
    start.elapsed().as_secs_f64()
}

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    // `cargo test` runs bench targets without `--bench`: a 5 x 5 map once, as a smoke test.
    let (count, runs) = if quick { (5, 1) } else { (41, 5) };
    let errors = sweep::symmetric_errors(0.3, count);
    let mut times = [Vec::new(), Vec::new()];
    let mut calibrations = [Vec::new(), Vec::new()];
    let mut maps = Vec::new();
    for _ in 0..runs {
        for (slot, threads) in [1, 2].into_iter().enumerate() {
            let (m, t) = map(threads, &errors);
            times[slot].push(t);
            maps.push(m);
            if !quick {
                calibrations[slot].push(calibration(threads));
            }
        }
    }
    assert!(
        maps.windows(2).all(|w| w[0] == w[1]),
        "the maps differ between pools"
    );
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0])
    };
    let (med1, min1) = stats(&mut times[0]);
    let (med2, min2) = stats(&mut times[1]);
    let worst = maps[0]
        .residuals
        .iter()
        .map(|r| r.passive)
        .fold(0.0, f64::max);
    println!(
        "{count} x {count} map of the 2-DOF ({} runs, largest residual {:.2} deg):",
        count * count,
        worst.to_degrees()
    );
    println!("  1 thread : median {med1:.3} s, fastest {min1:.3} s ({runs} runs)");
    println!("  2 threads: median {med2:.3} s, fastest {min2:.3} s ({runs} runs)");
    println!(
        "  speed-up 1 -> 2 threads: {:.2}x (medians), {:.2}x (fastest)",
        med1 / med2,
        min1 / min2
    );
    if !quick {
        let (c1, f1) = stats(&mut calibrations[0]);
        let (c2, f2) = stats(&mut calibrations[1]);
        println!(
            "  the machine's own ceiling (1681 pure-arithmetic tasks, same pools, between the \
             runs): {c1:.3} s -> {c2:.3} s, {:.2}x (medians), {:.2}x (fastest)",
            c1 / c2,
            f1 / f2
        );
    }
}
