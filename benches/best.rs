//! `--time best` as a user runs it: the law and the shortest motion time that settles within
//! 0.1 deg for every stiffness within +-10 % and damping within +-30 %, within the motor limits
//! of the robot file, for the paper's 2-DOF (0 -> 180 deg) and 4-DOF (its section-5 motion).
//! Targets: 2 s (2-DOF) and 20 s (4-DOF) on 2 cores. Prints the median and fastest of repeated
//! runs (wall time) on 1 thread and on every core.
//!
//!     cargo bench --bench best

use flatarm::experiments::best::{self, Requirement};
use flatarm::experiments::job::Job;
use flatarm::experiments::sweep::no_progress;
use flatarm::motion::laws::{Law, Mode};
use flatarm::{FlatRobot, Settle, Uncertainty};
use std::time::Instant;

flatarm::flat_robot!("robots/2dof.yaml");
flatarm::flat_robot!("robots/4dof.yaml");

fn choose(robot: &(dyn FlatRobot + Sync), from: &[f64], to: &[f64]) -> f64 {
    let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<_>>();
    let job = Job::new(rad(from), rad(to), 1.0, Law::Exact);
    let p = robot.spec().passive_count();
    let requirement = Requirement {
        limits: robot.motor_limits().to_vec(),
        max_deflection: vec![None; p],
        uncertainty: vec![
            Uncertainty {
                stiffness: 0.10,
                damping: 0.30,
            };
            p
        ],
        settle: Settle::Passive(0.1f64.to_radians()),
        mode: Mode::Torque,
    };
    let choice = best::choose(robot, &job, &requirement, &no_progress).expect("a motion exists");
    choice.best().tf.expect("the chosen law has a time")
}

fn time(label: &str, runs: usize, threads: usize, f: impl Fn() -> f64 + Sync) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let mut s: Vec<(f64, f64)> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            let tf = pool.install(|| std::hint::black_box(f()));
            (t.elapsed().as_secs_f64(), tf)
        })
        .collect();
    s.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!(
        "{label}, {threads} thread(s): median {:.3} s, fastest {:.3} s ({runs} runs); t_f {:.4} s",
        s[runs / 2].0,
        s[0].0,
        s[0].1
    );
}

fn main() {
    let runs = if std::env::args().any(|a| a == "--bench") {
        5
    } else {
        1
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for threads in [1, cores] {
        time("2-DOF, 0 -> 180 deg", runs, threads, || {
            choose(&Paper2dof, &[0.0, 0.0], &[180.0, 0.0])
        });
        time("4-DOF, section 5", runs, threads, || {
            choose(
                &Paper4dof,
                &[-20.0, -20.0, -20.0, 0.0],
                &[185.0, 35.0, 20.0, 0.0],
            )
        });
    }
}
