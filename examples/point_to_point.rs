//! A point-to-point motion of the paper's 2-DOF arm, from YAML to residual vibration:
//!
//!     cargo run --release --example point_to_point
//!
//! The robot's dynamics are generated at compile time by `flat_robot!`; the motion is planned on
//! the flat output `y1 = q1 + q2`, the open-loop torque follows the first-order friction
//! compensation law (paper eq. 28), and a simulation of the full nonlinear model shows what is
//! left of the passive joint's oscillation after the motion.

use flatarm::motion::laws::{Law, Motion};
use flatarm::motion::plan::Plan;
use flatarm::motion::simulate::{SimOptions, simulate};

flatarm::flat_robot!("robots/2dof.yaml");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (start, end) = ([0.0, 0.0], [std::f64::consts::PI, 0.0]);
    let tf = 0.6;
    println!(
        "paper_2dof: I*_1 = {:.4e}, I*_2 = {:.4e} kg m^2, natural frequency {:.4} Hz (eq. 19)",
        Paper2dof::TAIL_INERTIAS[0],
        Paper2dof::TAIL_INERTIAS[1],
        Paper2dof::NATURAL_FREQUENCY / std::f64::consts::TAU
    );
    for (law, degree) in [
        (Law::Frictionless, 9),
        (Law::FirstOrder, 11),
        (Law::Exact, 13),
    ] {
        let plan = Plan::new(&start, &end, Paper2dof::PASSIVE, tf, degree)?;
        let motion = Motion::new(&Paper2dof, plan, law)?;
        // Torque at mid-motion, straight from the generated recursion for comparison.
        let tau_mid = motion.torques(tf / 2.0)[0];
        let traj = simulate(
            &Paper2dof,
            &motion,
            &start,
            &[0.0, 0.0],
            tf + 2.0,
            &SimOptions::default(),
        )?;
        let residual = traj
            .samples
            .iter()
            .filter(|s| s.t >= tf)
            .map(|s| s.q[1].abs())
            .fold(0.0, f64::max);
        println!(
            "{law}, degree {degree}: tau_1(t_f/2) = {tau_mid:+.5} N m, residual |q2| after t_f = {:.4} deg",
            residual.to_degrees()
        );
    }
    Ok(())
}
