//! Feedback by replanning: the paper's 2-DOF, 0 -> 180 deg in 1 s, the
//! plant's stiffness off by +10 %, -10 % and +20 %; replans every 20 ms from the simulated,
//! measured state (the independent Newton-Euler model as the plant) over max(t_f - t, 0.4 s) at
//! degree 9, within the open-loop law's peak torque; with 0.01 deg of encoder noise; in position
//! mode; the rate it needs and the stiffness errors where it stops meeting 0.01 deg. The
//! figures of docs/results.md ("Feedback by replanning"):
//!
//!     cargo run --release --example feedback [-- DEGREE [R]]
//!
//! `DEGREE` (default 9, the exact law's least) plans above the least degree, the derivatives a
//! measured state leaves free continued from the plan being followed; `R` (2 or 3) plans under
//! the robust law of that order in torque mode instead of the exact law.

use flatarm::Law;
use flatarm::motion::online::run::{Feedback, FeedbackFigures, planner, study};

flatarm::flat_robot!("robots/2dof.yaml");

fn row(f: &FeedbackFigures) -> String {
    format!(
        "  k {:+4.0} %  every {:>5.0} ms  noise {:.2} deg  {:<8}  residual {:>10}  peak {:.6} N m",
        f.k_error * 100.0,
        f.every * 1000.0,
        f.noise.to_degrees(),
        f.mode.name(),
        f.residual.map_or("diverged".to_string(), |r| format!(
            "{:.4} deg",
            r.to_degrees()
        )),
        f.peak_torque
    )
}

fn main() {
    let mut args = std::env::args().skip(1);
    let degree: usize = args.next().map_or(9, |a| a.parse().expect("a degree"));
    let law = match args.next() {
        Some(r) => Law::robust(
            r.parse().expect("a robustness order"),
            flatarm::Mode::Torque,
        )
        .expect("an order of 2 or more"),
        None => Law::Exact,
    };
    let mut p = planner(&Paper2dof, law, degree, 5).expect("the 2-DOF emits the law");
    let base = Feedback {
        start: vec![0.0, 0.0],
        target: vec![std::f64::consts::PI, 0.0],
        tf: 1.0,
        every: 0.02,
        horizon: 0.4,
        k_error: 0.0,
        noise: 0.0,
        seed: 1,
        mode: flatarm::Mode::Torque,
        watch: 3.0,
        torque_cap: None,
        restart_free: false,
    };
    let t0 = std::time::Instant::now();
    let s = study(&Paper2dof, p.as_mut(), &base, 0.01f64.to_radians()).expect("the study runs");
    println!(
        "the open-loop law's peak torque: {:.5} N m; residual from t_f + 1 s:",
        s.open_loop_peak[0]
    );
    for f in &s.open_loop {
        println!("{} (open loop)", row(f));
    }
    println!(
        "the studied cases ({law} law, degree {degree}, every 20 ms, horizon 0.4 s, within the \
         open-loop peak):"
    );
    for f in &s.cases {
        println!("{}", row(f));
    }
    println!("replan interval (torque mode, no noise):");
    for f in &s.rates {
        println!("{}", row(f));
    }
    println!("stiffness error (every 20 ms):");
    for f in &s.k_errors {
        println!("{}", row(f));
    }
    let tol = 0.01f64.to_radians();
    println!(
        "slowest interval meeting 0.01 deg in all three cases within the open-loop peak: {}",
        s.slowest_rate(tol)
            .map_or("none".into(), |e| format!("{:.0} ms", e * 1000.0))
    );
    let (lo, hi) = s.k_range(tol);
    println!(
        "stiffness errors meeting 0.01 deg at 20 ms: {:+.0} % to {:+.0} % ({:.1} s)",
        lo * 100.0,
        hi * 100.0,
        t0.elapsed().as_secs_f64()
    );
}
