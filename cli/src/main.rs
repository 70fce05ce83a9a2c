//! The `flatarm` command line: checks, plans, simulates and reports on any robot YAML at run
//! time, from the same derived model that `flat_robot!` emits (no recompilation). Without a
//! command it runs the main job over the robots of `robots/`, through their generated code.

mod args;
mod commands;

use args::{MotionArgs, SimulateArgs};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flatarm",
    version,
    about = "Oscillation-free point-to-point motions for planar differentially flat under-actuated arms",
    long_about = "Oscillation-free point-to-point motions for planar differentially flat under-actuated arms.\n\n\
                  Without a command: the main job. For every robot in robots/ (through its generated \
                  code): print its check report, plan and simulate its reference motion under every \
                  torque law, write the figures and a datasheet to out/<robot>/, and print the \
                  summary table."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The balance report, derived constants and tail modes of a robot.
    Check {
        /// The robot description (YAML).
        robot: PathBuf,
    },
    /// Plan a rest-to-rest motion and write its motor torque profile as CSV.
    Plan {
        /// The robot description (YAML).
        robot: PathBuf,
        #[command(flatten)]
        motion: MotionArgs,
        /// Sample rate of the profile, Hz. Default: the lowest of 500, 1000, 2000, 5000, 10000,
        /// 20000, 50000, 100000, 200000 Hz at which replaying the profile with linear
        /// interpolation leaves less than 0.001 deg of residual vibration (estimated from the
        /// torque's curvature).
        #[arg(long, allow_hyphen_values = true)]
        rate: Option<f64>,
        /// Output file: header `t,tau_1,...,tau_m` (s, N m), one row per sample, uniform step.
        #[arg(long)]
        csv: PathBuf,
        /// Also write each motor joint's planned angle, velocity and acceleration at the same
        /// times (the references of a servo): header `t,q_1,...,q_m,qd_1,...,qd_m,qdd_1,...,qdd_m`
        /// (s, rad, rad/s, rad/s^2).
        #[arg(long)]
        references: Option<PathBuf>,
    },
    /// Simulate the full nonlinear model under a planned motion's torques (or a CSV profile),
    /// open loop, with a servo (--servo, --kp/--kd) or in ideal position control (--mode
    /// position), and print what is left after the motion.
    Simulate {
        /// The robot description (YAML).
        robot: PathBuf,
        #[command(flatten)]
        motion: MotionArgs,
        #[command(flatten)]
        sim: SimulateArgs,
    },
    /// Input shaping (ZV, ZVD, EI on the rigid motion) against the paper's laws, the exact law
    /// and the robust ones, all in the same time on the full nonlinear model: residual against
    /// the error in k and in c, and the price (peak torque, or peak acceleration of the last
    /// motor link in position mode). Prints a table and writes two SVG plots.
    Compare {
        /// The robot description (YAML).
        robot: PathBuf,
        #[command(flatten)]
        args: commands::compare::CompareArgs,
    },
    /// Plan and simulate a motion under every torque law and write SVG plots and an HTML
    /// datasheet to OUT/<robot>/ (the motion defaults to the one in the YAML's `motion` section).
    Report {
        /// The robot description (YAML).
        robot: PathBuf,
        /// Start joint angles, degrees, comma-separated (passive joints 0).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        from: Option<Vec<f64>>,
        /// End joint angles, degrees, comma-separated (passive joints 0).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        to: Option<Vec<f64>>,
        /// Motion time t_f, s.
        #[arg(long, allow_hyphen_values = true)]
        time: Option<f64>,
        /// How long to watch after t_f, s.
        #[arg(long, default_value_t = 2.0)]
        window: f64,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => commands::main_job::run(),
        Some(Command::Check { robot }) => commands::check::run(&robot),
        Some(Command::Plan {
            robot,
            motion,
            rate,
            csv,
            references,
        }) => commands::plan::run(
            &robot,
            &motion,
            &commands::plan::PlanOutput {
                rate,
                csv: &csv,
                references: references.as_deref(),
            },
        ),
        Some(Command::Simulate { robot, motion, sim }) => {
            commands::simulate::run(&robot, &motion, &sim)
        }
        Some(Command::Compare { robot, args }) => commands::compare::run(&robot, &args),
        Some(Command::Report {
            robot,
            from,
            to,
            time,
            window,
            out,
        }) => commands::report::run(&robot, from, to, time, window, &out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
