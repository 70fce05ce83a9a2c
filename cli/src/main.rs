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
    /// Plan a motion (rest-to-rest, or through via points) and write its motor torque profile as
    /// CSV.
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
        /// Also write the planned end-effector path, with the via points marked, as SVG.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Also write each motor joint's planned angle, velocity and acceleration at the same
        /// times (the references of a servo): header `t,q_1,...,q_m,qd_1,...,qd_m,qdd_1,...,qdd_m`
        /// (s, rad, rad/s, rad/s^2).
        #[arg(long)]
        references: Option<PathBuf>,
        #[command(flatten)]
        online: commands::online::OnlineArgs,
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
        #[command(flatten)]
        online: commands::online::OnlineArgs,
    },
    /// Estimate a passive joint's stiffness k and damping c from a free decay of its angle with
    /// the motors held still (a damped-sinusoid fit; k = J w_n^2, c = 2 zeta w_n J).
    Identify {
        /// The robot description (YAML); J comes from it.
        robot: PathBuf,
        /// The decay: CSV with the header `t,q` (s, rad), uniform in time, at least 3 periods.
        #[arg(long)]
        decay: PathBuf,
        /// The passive joint (default: the last joint). With several passive joints, the others
        /// must be clamped during the decay.
        #[arg(long)]
        joint: Option<usize>,
        /// Write k and c into the robot file in place (its comments and layout are kept). A fit
        /// the record cannot support is never written.
        #[arg(long)]
        write: bool,
        /// With --write: write even a fit that disagrees with the file's k or c by a large
        /// factor, or whose file frequency is above the record's Nyquist frequency (warnings
        /// that usually mean a record in ms or an aliased one).
        #[arg(long, requires = "write")]
        force: bool,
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
        #[command(flatten)]
        args: commands::report::ReportArgs,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => commands::main_job::run(),
        Some(Command::Check { robot }) => commands::check::run(&robot),
        Some(Command::Identify {
            robot,
            decay,
            joint,
            write,
            force,
        }) => commands::identify::run(&robot, &decay, joint, write, force),
        Some(Command::Plan {
            robot,
            motion,
            rate,
            csv,
            references,
            svg,
            online,
        }) => {
            let output = commands::plan::PlanOutput {
                rate,
                csv: &csv,
                references: references.as_deref(),
                svg: svg.as_deref(),
            };
            if online.any() {
                commands::online::plan(&robot, &motion, &online, &output)
            } else {
                commands::plan::run(&robot, &motion, &output)
            }
        }
        Some(Command::Simulate {
            robot,
            motion,
            sim,
            online,
        }) => {
            if online.any() {
                commands::online::simulate(&robot, &motion, &sim, &online)
            } else {
                commands::simulate::run(&robot, &motion, &sim)
            }
        }
        Some(Command::Compare { robot, args }) => commands::compare::run(&robot, &args),
        Some(Command::Report { robot, args }) => commands::report::run(&robot, &args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
