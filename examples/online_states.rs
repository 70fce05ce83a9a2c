//! `flatarm::motion::online` over many random reachable states: no failure and no non-finite output.
//!
//!     cargo run --release --example online_states [-- STATES]     # default 1e6 per arm
//!
//! The states are a random walk of the planner itself, so every one is reachable within the
//! limits with a margin: from each, a shortest replan to a random target or a shortest stop (in
//! turn) within 95 % of every motor limit and passive range (`benches/support/online_inputs.rs`),
//! then the next state is that plan at a random time. From every state the planner under test
//! (the full limits and the robot file's `max_deflection`) makes a fixed-time replan to a random
//! target (in 0.05 to 3 s), a shortest replan and a stop, and samples each plan at 9 times; every
//! torque and reference must be finite, and every error a typed one (counted). The figures are in
//! docs/online.md.

use flatarm::motion::online::{Online, OnlineError, State};
use flatarm::{FlatRobot, Law, MotorLimit};
use std::time::Instant;

flatarm::flat_robot!("robots/2dof.yaml");
flatarm::flat_robot!("robots/4dof.yaml");

#[path = "../benches/support/online_inputs.rs"]
#[allow(dead_code)]
mod online_inputs;
use online_inputs::{MARGIN, Rng, ranges, with_margin};

#[derive(Default, Debug)]
struct Count {
    states: usize,
    plans: usize,
    samples: usize,
    infeasible: usize,
    deflection_infeasible: usize,
    out_of_range: usize,
    other_errors: usize,
    non_finite: usize,
    /// Steps of the walk itself that failed (and restarted it at rest).
    walk_failures: usize,
}

fn finite<const N: usize, const M: usize>(o: &Online<'_, impl FlatRobot, N, M>, c: &mut Count) {
    c.plans += 1;
    let tf = o.duration();
    for k in 0..=8 {
        c.samples += 1;
        match o.sample(tf * k as f64 / 8.0) {
            Ok(s) => {
                if !s
                    .tau
                    .iter()
                    .chain(&s.q)
                    .chain(&s.qd)
                    .chain(&s.qdd)
                    .all(|v| v.is_finite())
                {
                    c.non_finite += 1;
                }
            }
            Err(_) => c.non_finite += 1,
        }
    }
}

fn tally<T>(r: Result<T, OnlineError>, c: &mut Count) -> bool {
    match r {
        Ok(_) => true,
        Err(e @ OnlineError::Infeasible { .. }) => {
            c.infeasible += 1;
            if c.infeasible <= 3 && std::env::var_os("ONLINE_STATES_VERBOSE").is_some() {
                eprintln!("  {e}");
            }
            false
        }
        Err(e @ OnlineError::DeflectionInfeasible { .. }) => {
            c.deflection_infeasible += 1;
            if c.deflection_infeasible <= 3 && std::env::var_os("ONLINE_STATES_VERBOSE").is_some() {
                eprintln!("  {e}");
            }
            false
        }
        Err(OnlineError::OutOfRange { .. }) => {
            // A state the walk reached with a spring beyond one turn: outside the model.
            c.out_of_range += 1;
            false
        }
        Err(e) => {
            c.other_errors += 1;
            if c.other_errors < 5 {
                eprintln!("  error: {e}");
            }
            false
        }
    }
}

fn walk<R: FlatRobot, const N: usize, const M: usize>(
    robot: &R,
    limits: &[MotorLimit; M],
    file: &str,
    states: usize,
    seed: u64,
) -> Count {
    let mut rng = Rng(seed);
    // ONLINE_STATES_NO_RANGES=1: the motor limits alone (the passive ranges unbounded).
    let ranges = if std::env::var_os("ONLINE_STATES_NO_RANGES").is_some() {
        vec![None; N - M]
    } else {
        ranges(file)
    };
    let mut walker = Online::<_, N, M>::new(robot, Law::Exact, 11, 5).unwrap();
    let mut probe = walker.clone();
    probe.set_max_deflection(&ranges).unwrap();
    let margined: Vec<Option<f64>> = ranges.iter().map(|r| r.map(|v| v * MARGIN)).collect();
    walker.set_max_deflection(&margined).unwrap();
    let walk_limits = with_margin(limits);
    let mut c = Count::default();
    let target = |rng: &mut Rng| -> [f64; N] {
        std::array::from_fn(|j| if j < M { rng.range(-3.2, 3.2) } else { 0.0 })
    };
    let mut state = State::<N, M>::rest([0.0; N], [0.0; M]);
    while c.states < states {
        c.states += 1;
        // From this state: a fixed-time replan, a shortest replan and a stop.
        if tally(
            probe.replan(&state, &target(&mut rng), rng.range(0.05, 3.0)),
            &mut c,
        ) {
            finite(&probe, &mut c);
        }
        let goal = target(&mut rng);
        let r = probe.replan_min_time(&state, &goal, limits);
        if r.is_err() && std::env::var_os("ONLINE_STATES_SCAN").is_some() {
            // Is there a feasible time the search missed? A fine scan of ln t_f.
            let mut scan = probe.clone();
            let found = (0..3000).find_map(|i| {
                let tf = 1e-3 * 1e6f64.powf(i as f64 / 3000.0);
                scan.replan(&state, &goal, tf).ok()?;
                (scan.usage(limits).ok()?.ratio <= 1.0).then_some(tf)
            });
            eprintln!("  scan after {r:?}: {found:?}");
        }
        let verbose = std::env::var_os("ONLINE_STATES_VERBOSE").is_some();
        if r.is_err() && verbose {
            eprintln!("  shortest replan from {state:?} to {goal:?}");
        }
        if tally(r, &mut c) {
            finite(&probe, &mut c);
        }
        let r = probe.stop(&state, limits);
        if r.is_err() && verbose {
            eprintln!("  stop from {state:?}");
        }
        if tally(r, &mut c) {
            finite(&probe, &mut c);
        }
        // The walk: a shortest replan or a stop, then the next state at a random time of it.
        let ok = if c.states % 4 == 0 {
            walker.stop(&state, &walk_limits).is_ok()
        } else {
            walker
                .replan_min_time(&state, &target(&mut rng), &walk_limits)
                .is_ok()
        };
        if !ok && verbose {
            eprintln!("  the walk failed from {state:?}");
        }
        c.walk_failures += usize::from(!ok);
        if !ok {
            state = State::rest([0.0; N], [0.0; M]);
            walker.replan(&state, &[0.0; N], 1.0).unwrap();
            continue;
        }
        let t = rng.range(0.0, walker.duration());
        state = walker.sample(t).unwrap().state();
    }
    c
}

fn main() {
    let states: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse::<f64>().expect("a number of states") as usize)
        .unwrap_or(1_000_000);
    let start = Instant::now();
    let c2 = walk::<_, 2, 1>(
        &Paper2dof,
        &Paper2dof::MOTOR_LIMITS,
        "robots/2dof.yaml",
        states,
        1,
    );
    let t2 = start.elapsed();
    println!("2-DOF: {c2:?} in {:.1} s", t2.as_secs_f64());
    let start = Instant::now();
    let c4 = walk::<_, 4, 3>(
        &Paper4dof,
        &Paper4dof::MOTOR_LIMITS,
        "robots/4dof.yaml",
        states,
        2,
    );
    let t4 = start.elapsed();
    println!("4-DOF: {c4:?} in {:.1} s", t4.as_secs_f64());
    let bad = c2.non_finite + c4.non_finite + c2.other_errors + c4.other_errors;
    if bad > 0 {
        eprintln!("FAILED: {bad} non-finite outputs or untyped failures");
        std::process::exit(1);
    }
    println!(
        "no failure and no non-finite output over {} states ({} plans, {} samples); typed \
         errors: Infeasible {} and {}, OutOfRange {} and {}",
        c2.states + c4.states,
        c2.plans + c4.plans,
        c2.samples + c4.samples,
        c2.infeasible,
        c4.infeasible,
        c2.out_of_range,
        c4.out_of_range
    );
}
