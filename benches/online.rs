//! Latency of the online planner by Ruckig's method (Berscheid and Kroeger, RSS 2021): 20 runs
//! of 32,768 random states and targets, every state reachable within the motor limits (a random
//! walk of the planner itself, `benches/support/online_inputs.rs`), each call timed on its own;
//! the mean and the worst calculation time over all 655,360 calls, for `replan` (a fixed time,
//! 0.3 to 2 s), `replan_min_time` and `stop`, on the paper's 2-DOF and 4-DOF (exact law, degree
//! 11, proximal outputs degree 5, the robot files' motor limits).
//!
//!     cargo bench --bench online [-- RUNS [CALLS]]
//!
//! `FLATARM_BENCH_NO_RANGES=1` leaves the springs' ranges (`max_deflection`) out, for the walk
//! and the planner: the motor limits alone. `FLATARM_BENCH_BUDGET=N` gives the planner a budget
//! of `N` probes a search (`Online::set_probe_budget`); the searches it refuses are counted
//! among the typed errors, those that keep a time found before the budget ran out (within the
//! limits, not refined) are counted apart.
//!
//! Each call is timed by the wall clock (`Instant`, whose own cost, measured here, is taken off);
//! the worst is also given on the thread's CPU clock, which leaves out the time the thread spent
//! descheduled (the machine's other builds share its two cores). Targets: `replan`
//! mean <= 1 us (2-DOF) and <= 3 us (4-DOF), worst <= 20 us; `replan_min_time` and `stop` mean
//! <= 50 us, worst <= 200 us. Figures in docs/performance.md.

#[path = "support/clock.rs"]
mod clock;
#[path = "support/online_inputs.rs"]
mod online_inputs;

use clock::Clock;
use flatarm::motion::online::{Online, OnlineError};
use flatarm::{FlatRobot, Law, MotorLimit};
use online_inputs::{Input, ranges, walk};
use std::hint::black_box;
use std::time::Instant;

flatarm::flat_robot!("robots/2dof.yaml");
flatarm::flat_robot!("robots/4dof.yaml");

/// The times of one kind of call.
#[derive(Default)]
struct Times {
    wall: Vec<f64>,
    /// Every call on the thread's CPU clock.
    cpu: Vec<f64>,
    cpu_worst: f64,
    errors: usize,
    /// The worst of the calls that succeeded (a search that ends in a typed error is longer).
    ok_worst: f64,
    /// The probes of every search (`Online::last_probes`; none for a fixed-time replan).
    probes: Vec<usize>,
    /// The searches that succeeded with more probes than the budget: a time found before the
    /// budget ran out, kept unrefined.
    kept_at_budget: usize,
}

impl Times {
    fn report(&mut self, what: &str) {
        let n = self.wall.len();
        self.wall.sort_by(f64::total_cmp);
        self.cpu.sort_by(f64::total_cmp);
        let mean = self.wall.iter().sum::<f64>() / n as f64;
        let cpu_mean = self.cpu.iter().sum::<f64>() / n as f64;
        let pct = |v: &[f64], p: f64| v[((n as f64 * p) as usize).min(n - 1)] * 1e6;
        println!(
            "  {what:<16} mean {:>8.2} us   median {:>8.2}   p99.9 {:>8.2}   p99.99 {:>8.2}   worst {:>9.2}   cpu clock: mean {:>8.2} p99.9 {:>8.2} p99.99 {:>8.2} worst {:>9.2} (of the successes {:>9.2})   {} calls, {} typed errors",
            mean * 1e6,
            pct(&self.wall, 0.5),
            pct(&self.wall, 0.999),
            pct(&self.wall, 0.9999),
            self.wall[n - 1] * 1e6,
            cpu_mean * 1e6,
            pct(&self.cpu, 0.999),
            pct(&self.cpu, 0.9999),
            self.cpu_worst * 1e6,
            self.ok_worst * 1e6,
            n,
            self.errors
        );
        if !self.probes.is_empty() {
            self.probes.sort_unstable();
            let k = self.probes.len();
            let at = |p: f64| self.probes[((k as f64 * p) as usize).min(k - 1)];
            println!(
                "  {:<16} probes: mean {:.2}   median {}   p99.9 {}   p99.99 {}   most {}   kept at the budget {}",
                "",
                self.probes.iter().sum::<usize>() as f64 / k as f64,
                at(0.5),
                at(0.999),
                at(0.9999),
                self.probes[k - 1],
                self.kept_at_budget
            );
        }
    }
}

/// `Instant::now` pairs' own cost (median of many), s.
fn clock_overhead() -> f64 {
    let mut v: Vec<f64> = (0..10_000)
        .map(|_| {
            let a = Instant::now();
            let b = Instant::now();
            (b - a).as_secs_f64()
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times `f` into `times`; whether it succeeded.
fn timed<T>(times: &mut Times, overhead: f64, f: impl FnOnce() -> Result<T, OnlineError>) -> bool {
    let c0 = Clock::now();
    let t0 = Instant::now();
    let r = black_box(f());
    let wall = t0.elapsed().as_secs_f64();
    let cpu = c0.elapsed().as_secs_f64();
    times.wall.push((wall - overhead).max(0.0));
    times.cpu_worst = times.cpu_worst.max(cpu);
    times.cpu.push(cpu);
    if r.is_err() {
        times.errors += 1;
    } else {
        times.ok_worst = times.ok_worst.max(cpu);
    }
    r.is_ok()
}

fn bench<R: FlatRobot, const N: usize, const M: usize>(
    name: &str,
    robot: &R,
    limits: &[MotorLimit; M],
    file: &str,
    runs: usize,
    calls: usize,
    overhead: f64,
) {
    let mut online = Online::<_, N, M>::new(robot, Law::Exact, 11, 5).unwrap();
    // FLATARM_BENCH_NO_RANGES=1: the motor limits alone (the springs' ranges unbounded).
    let ranges = if std::env::var_os("FLATARM_BENCH_NO_RANGES").is_some() {
        vec![None; N - M]
    } else {
        ranges(file)
    };
    online.set_max_deflection(&ranges).unwrap();
    let budget: Option<usize> = std::env::var("FLATARM_BENCH_BUDGET")
        .ok()
        .and_then(|v| v.parse().ok());
    online.set_probe_budget(budget).unwrap();
    let over = |probes: usize| budget.is_some_and(|b| probes > b);
    let (mut replan, mut min_time, mut stop) =
        (Times::default(), Times::default(), Times::default());
    let start = Instant::now();
    for run in 0..runs {
        let inputs: Vec<Input<N, M>> = walk(robot, limits, &ranges, calls, 1000 + run as u64);
        for x in &inputs {
            timed(&mut replan, overhead, || {
                online.replan(&x.state, &x.target, x.tf)
            });
        }
        for x in &inputs {
            let ok = timed(&mut min_time, overhead, || {
                online.replan_min_time(&x.state, &x.target, limits)
            });
            min_time.probes.push(online.last_probes());
            min_time.kept_at_budget += usize::from(ok && over(online.last_probes()));
        }
        for x in &inputs {
            let ok = timed(&mut stop, overhead, || online.stop(&x.state, limits));
            stop.probes.push(online.last_probes());
            stop.kept_at_budget += usize::from(ok && over(online.last_probes()));
        }
    }
    println!(
        "{name}: {runs} runs of {calls} states ({:.0} s)",
        start.elapsed().as_secs_f64()
    );
    replan.report("replan");
    min_time.report("replan_min_time");
    stop.report("stop");
}

fn main() {
    let mut args = std::env::args().skip(1).filter(|a| !a.starts_with('-'));
    let runs: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let calls: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(32_768);
    let overhead = clock_overhead();
    println!(
        "clock: Instant pair {:.1} ns (taken off each call); {}",
        overhead * 1e9,
        std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(
                |c| c.lines().find(|l| l.starts_with("model name")).map(|l| l
                    .split(':')
                    .nth(1)
                    .unwrap_or("")
                    .trim()
                    .to_string())
            )
            .unwrap_or_default()
    );
    bench::<_, 2, 1>(
        "2-DOF",
        &Paper2dof,
        &Paper2dof::MOTOR_LIMITS,
        "robots/2dof.yaml",
        runs,
        calls,
        overhead,
    );
    bench::<_, 4, 3>(
        "4-DOF",
        &Paper4dof,
        &Paper4dof::MOTOR_LIMITS,
        "robots/4dof.yaml",
        runs,
        calls,
        overhead,
    );
}
