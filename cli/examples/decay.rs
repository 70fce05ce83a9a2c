//! Writes a free decay of a robot's last passive joint, as `flatarm identify` reads it: the full
//! nonlinear model with the motors held at the start angles and the joint released from a
//! deflection, sampled at 200 Hz, with optional encoder-like noise.
//!
//!     cargo run -p flatarm-cli --example decay -- robots/2dof.yaml decay.csv [DEFLECTION_DEG] [SECONDS] [NOISE_DEG]

use flatarm::FlatRobot;
use flatarm::motion::simulate::{SimOptions, simulate_prescribed};
use flatarm_cli::tape_robot::TapeRobot;
use std::fmt::Write as _;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [robot, csv, rest @ ..] = args.as_slice() else {
        return Err(
            "usage: decay ROBOT.yaml OUT.csv [DEFLECTION_DEG] [SECONDS] [NOISE_DEG]".into(),
        );
    };
    let num = |i: usize, default: f64| rest.get(i).map_or(Ok(default), |s| s.parse::<f64>());
    let (deflection, seconds, noise) = (num(0, 10.0)?, num(1, 15.0)?, num(2, 0.0)?);
    let robot = TapeRobot::load(std::path::Path::new(robot), robot)?;
    let spec = robot.spec();
    let (m, p) = (spec.motors(), spec.passive_count());
    let hold = |_t: f64, _q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]| {};
    let mut q0 = vec![0.0; p];
    q0[p - 1] = deflection.to_radians();
    let options = SimOptions {
        output_dt: 5e-3,
        ..SimOptions::default()
    };
    let traj = simulate_prescribed(&robot, &hold, &q0, &vec![0.0; p], seconds, &options)?;
    // A fixed-seed xorshift for repeatable noise.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut text = String::from("t,q\n");
    for s in &traj.samples {
        let q = s.q[m + p - 1] + noise.to_radians() * 2.0 * uniform();
        writeln!(text, "{},{q:e}", s.t)?;
    }
    flatarm_cli::io::write_atomic(std::path::Path::new(csv), text.as_bytes())?;
    println!("wrote {csv}: {} samples", traj.samples.len());
    Ok(())
}
