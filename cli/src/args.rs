//! Arguments that several commands share: the motion, the law, and the simulation's watch.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use flatarm::job::Job;
use flatarm::laws::{Law, Mode};
use flatarm::{FlatRobot, Spec};
use std::path::PathBuf;

/// The actuation mode, as the command line spells it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// The motors apply the planned torques.
    #[default]
    Torque,
    /// Each motor is servoed to its planned angle.
    Position,
}

impl From<ModeArg> for Mode {
    fn from(m: ModeArg) -> Mode {
        match m {
            ModeArg::Torque => Mode::Torque,
            ModeArg::Position => Mode::Position,
        }
    }
}

/// A rest-to-rest motion and the law that drives it.
#[derive(Args)]
pub struct MotionArgs {
    /// Start joint angles, degrees, comma-separated (passive joints 0).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    pub from: Vec<f64>,
    /// End joint angles, degrees, comma-separated (passive joints 0).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    pub to: Vec<f64>,
    /// Motion time t_f, s.
    #[arg(long, allow_hyphen_values = true)]
    pub time: f64,
    /// Torque law: exact (the damped flat output, for any damping), frictionless, first-order or
    /// order:M (the paper's laws).
    #[arg(long, default_value = "exact", value_parser = flatarm_cli::io::parse_law)]
    pub law: Law,
    /// Robustness order R of the exact law to errors in k and c (R = 1: the exact law itself):
    /// the residual after a relative error d is of order d^R, at the price of peak torque.
    #[arg(long)]
    pub robust: Option<usize>,
    /// The actuation mode whose tail modes a robust law protects.
    #[arg(long, value_enum, default_value_t = ModeArg::Torque)]
    pub mode: ModeArg,
    /// Degree of the planned polynomial (default: the law's least, two more for the exact and
    /// robust laws).
    #[arg(long)]
    pub degree: Option<usize>,
}

impl MotionArgs {
    /// The law the arguments ask for.
    pub fn law(&self) -> Result<Law> {
        match self.robust {
            None => Ok(self.law),
            Some(r) if self.law == Law::Exact => Ok(Law::robust(r, self.mode.into())?),
            Some(_) => bail!(
                "--robust applies to the exact law (the damped flat output); the {} law has no \
                 robustness order",
                self.law
            ),
        }
    }

    /// The job for `robot`, with angles in radians.
    pub fn job(&self, robot: &dyn FlatRobot) -> Result<Job> {
        let spec: Spec = robot.spec();
        let n = spec.dof();
        for (what, v) in [("--from", &self.from), ("--to", &self.to)] {
            if v.len() != n {
                bail!(
                    "{what} needs {n} joint angles in degrees for {} (got {})",
                    spec.name,
                    v.len()
                );
            }
        }
        let rad = |v: &[f64]| v.iter().map(|d| d.to_radians()).collect::<Vec<_>>();
        let mut job = Job::new(rad(&self.from), rad(&self.to), self.time, self.law()?);
        job.degree = self.degree;
        Ok(job)
    }
}

/// How `simulate` drives the arm and what it watches.
#[derive(Args)]
pub struct SimulateArgs {
    /// Apply this CSV torque profile (as `plan` writes it) instead of the law's torques,
    /// linearly interpolated; the motion arguments then give the start, the target and t_f.
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// With --profile: hold the last torques after the profile ends (default: zero).
    #[arg(long)]
    pub hold: bool,
    /// How long to watch after t_f, s.
    #[arg(long, default_value_t = 2.0)]
    pub window: f64,
    /// End-effector settling band, mm.
    #[arg(long, default_value_t = 0.1)]
    pub band: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub servo: ServoArgs,
}

/// The servo of `simulate`: a PD loop on every motor joint around the planned torques.
#[derive(Args)]
pub struct ServoArgs {
    /// Servo every motor joint with the same gains KP,KD (N m/rad, N m s/rad):
    /// tau = tau_planned + KP (q_ref - q) + KD (qd_ref - qd). The planned torques are the law's
    /// (or --profile's); the reference is the law's planned joint angles (or --references').
    #[arg(
        long,
        value_name = "KP,KD",
        value_delimiter = ',',
        allow_hyphen_values = true,
        conflicts_with_all = ["kp", "kd"]
    )]
    pub servo: Option<Vec<f64>>,
    /// Per-joint proportional gains, N m/rad, comma-separated: one per motor joint, or one for
    /// all (with --kd).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "kd"
    )]
    pub kp: Option<Vec<f64>>,
    /// Per-joint derivative gains, N m s/rad, comma-separated: one per motor joint, or one for
    /// all (with --kp).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "kp"
    )]
    pub kd: Option<Vec<f64>>,
    /// The servo's (or, with --mode position and no gains, ideal position control's) reference:
    /// a CSV file as `plan --references` writes it, instead of the law's planned joints.
    #[arg(long)]
    pub references: Option<PathBuf>,
}

impl ServoArgs {
    /// The gains `(KP, KD)` per motor joint, if a servo is asked for.
    pub fn gains(&self, motors: usize) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
        let (kp, kd) = match (&self.servo, &self.kp, &self.kd) {
            (Some(both), _, _) => match both[..] {
                [kp, kd] => (vec![kp; motors], vec![kd; motors]),
                _ => bail!(
                    "--servo takes two numbers, KP,KD (got {}); for per-joint gains use --kp and --kd",
                    both.len()
                ),
            },
            (None, Some(kp), Some(kd)) => (
                per_joint("--kp", kp, motors)?,
                per_joint("--kd", kd, motors)?,
            ),
            _ => return Ok(None),
        };
        for (flag, gains) in [("KP", &kp), ("KD", &kd)] {
            if let Some((j, g)) = gains
                .iter()
                .enumerate()
                .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
            {
                bail!(
                    "servo gain {flag} of motor joint {} is {g}: gains must be finite numbers >= 0",
                    j + 1
                );
            }
        }
        Ok(Some((kp, kd)))
    }
}

/// `values` for every motor joint: one per joint, or one for all.
fn per_joint(flag: &str, values: &[f64], motors: usize) -> Result<Vec<f64>> {
    match values.len() {
        1 => Ok(vec![values[0]; motors]),
        n if n == motors => Ok(values.to_vec()),
        n => bail!("{flag} needs 1 value or one per motor joint ({motors}), got {n}"),
    }
}
