//! Arguments that several commands share: the motion, the law, and the simulation's watch.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use flatarm::experiments::best::{Choice, Requirement};
use flatarm::experiments::job::Job;
use flatarm::motion::laws::{Law, Mode};
use flatarm::motion::limits::LimitError;
use flatarm::motion::plan::ViaKind;
use flatarm::rules::{Field, Item};
use flatarm::{FlatRobot, MotorLimit, Settle, Spec};
use flatarm_cli::motion::{self, MotionDeg, TimeArg, ViaList};
use flatarm_cli::tape_robot::TapeRobot;
use std::path::{Path, PathBuf};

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

/// The motion's flags, one declaration for every command that takes a motion: `--from`, `--to`,
/// `--time`, `--via` and `--via-kind`. Each command says which are required and where a missing
/// one comes from ([`MotionFlags::motion`]).
#[derive(Args, Clone)]
pub struct MotionFlags {
    /// Start joint angles, degrees, comma-separated (passive joints 0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,
    /// End joint angles, degrees, comma-separated (passive joints 0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub to: Option<Vec<f64>>,
    /// Motion time t_f, s; `min`: the shortest t_f that keeps every motor within its limits
    /// (the robot file's `motors`, or --max-torque / --max-speed) under the law; `best`: the law
    /// and the shortest time that settle within the tolerance for every k and c of the
    /// uncertainty (--k-error, --c-error, --residual or --tip), within the limits.
    #[arg(long, allow_hyphen_values = true, value_parser = motion::parse_time)]
    pub time: Option<TimeArg>,
    /// Via points `ANGLES@TIME;ANGLES@TIME`: degrees for every joint (passive ones 0), comma-
    /// separated, and the time in s from the start, e.g. `90,0@0.3;150,0@0.5`.
    #[arg(long, allow_hyphen_values = true, value_parser = motion::parse_via)]
    pub via: Option<ViaList>,
    /// How the via points are passed: pass-through (smoothly, the passive joints at rest only at
    /// the end) or stop-and-go (at rest at each).
    #[arg(long, default_value = "pass-through", value_parser = motion::parse_kind)]
    pub via_kind: ViaKind,
}

impl MotionFlags {
    /// The motion the flags give; a flag left out comes from `fallback` (a robot file's
    /// `motion` section), else it is an error that says to give it, or `alternative`.
    pub fn motion(&self, fallback: Option<&MotionDeg>, alternative: &str) -> Result<MotionDeg> {
        let missing = |f: &str| anyhow::anyhow!("give {f}{alternative}");
        let via = match &self.via {
            Some(v) => v.0.clone(),
            None => fallback.map(|m| m.via.clone()).unwrap_or_default(),
        };
        Ok(MotionDeg {
            from: (self.from.clone())
                .or_else(|| fallback.map(|m| m.from.clone()))
                .ok_or_else(|| missing("--from"))?,
            to: (self.to.clone())
                .or_else(|| fallback.map(|m| m.to.clone()))
                .ok_or_else(|| missing("--to"))?,
            time: (self.time)
                .or_else(|| fallback.map(|m| m.time))
                .ok_or_else(|| missing("--time"))?,
            via,
            via_kind: self.via_kind,
        })
    }
}

/// A motion and the law that drives it: the motion's flags ([`MotionFlags`]) or a motion file
/// (`--motion`).
#[derive(Args)]
pub struct MotionArgs {
    #[command(flatten)]
    pub flags: MotionFlags,
    /// A motion file (YAML: from, to, time, kind, waypoints: [{angles, time}]) instead of
    /// --from, --to, --time and --via.
    #[arg(long, conflicts_with_all = ["from", "to", "time", "via"])]
    pub motion: Option<PathBuf>,
    /// Torque law: exact (the damped flat output, for any damping), robust:R or
    /// robust:R:position (R = 2..5, the exact law made robust), frictionless, first-order or
    /// order:M (the paper's laws, M = 0..8); for a passive joint with Coulomb friction coulomb
    /// (its exact compensation) or equivalent-viscous (the paper's equivalent damper).
    #[arg(long, default_value = "exact")]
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
    #[command(flatten)]
    pub limits: LimitArgs,
    #[command(flatten)]
    pub settle: SettleArgs,
    #[command(flatten)]
    pub friction: FrictionArgs,
}

/// The passive joints' dry friction over the robot file's, and how the `coulomb` law plans for
/// stiction (docs/friction.md).
#[derive(Args)]
pub struct FrictionArgs {
    /// Kinetic Coulomb friction F of every passive joint, N m, over the robot file's `coulomb`
    /// (the laws and the simulation both see it).
    #[arg(long, allow_hyphen_values = true)]
    pub coulomb: Option<f64>,
    /// Static friction F_s (>= F) of every passive joint, N m, over the robot file's `stiction`
    /// (default: F).
    #[arg(long, allow_hyphen_values = true)]
    pub stiction: Option<f64>,
    /// The coulomb law's stiction margin M: with F_s > F it plans the breakaway and every
    /// reversal with at least (1 + M) F_s; `off` plans as if F_s = F (the joint then sticks at
    /// the start until the torque builds up to F_s).
    #[arg(long, default_value = "0.1", value_parser = parse_margin)]
    pub stiction_margin: Margin,
}

/// The coulomb law's deflection degree in a sampled profile when `--degree` is not given.
pub const SAMPLED_COULOMB_DEGREE: usize = 9;

/// A stiction margin, or none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin(pub Option<f64>);

fn parse_margin(s: &str) -> Result<Margin, String> {
    if s == "off" {
        return Ok(Margin(None));
    }
    match s.parse::<f64>() {
        Ok(m) if m.is_finite() && m >= 0.0 => Ok(Margin(Some(m))),
        _ => Err(format!(
            "invalid stiction margin `{s}`: a fraction >= 0 (0.1: plan the breakaway at 1.1 F_s), \
             or `off`"
        )),
    }
}

impl FrictionArgs {
    /// Whether a flag overrides the file's friction.
    fn overrides(&self) -> bool {
        self.coulomb.is_some() || self.stiction.is_some()
    }

    /// `robot` with the flags' friction at every passive joint, checked by flatarm's rules (a
    /// new run-time model when a flag is given).
    pub fn apply(&self, robot: TapeRobot) -> Result<TapeRobot> {
        if !self.overrides() {
            return Ok(robot);
        }
        let mut file = robot.model().robot.clone();
        let motors = file.motors();
        for (i, pj) in file.passive.iter_mut().enumerate() {
            let coulomb = self.coulomb.unwrap_or(pj.coulomb);
            // A new kinetic level without a static one sets F_s = F.
            let stiction = match (self.stiction, self.coulomb) {
                (Some(fs), _) => fs,
                (None, Some(f)) => f,
                (None, None) => pj.stiction,
            };
            *pj = pj.with_friction(coulomb, stiction);
            if let Some(e) = flatarm::rules::passive_violations(motors + i + 1, pj).next() {
                let flag = match e {
                    flatarm::ParamError::Invalid {
                        field: Field::Coulomb,
                        ..
                    } => "--coulomb",
                    _ => "--stiction",
                };
                bail!("{flag}: {e}");
            }
        }
        let model = flatarm_codegen::derive(&file)?;
        Ok(TapeRobot::new(model))
    }
}

/// What `--time best` must meet, over the robot file's `uncertainty` and `settle`.
#[derive(Args)]
pub struct SettleArgs {
    /// With --time best: the relative half-width of every passive joint's stiffness band,
    /// `10%` or `0.1` (default: the robot file's `uncertainty`).
    #[arg(long, value_parser = motion::parse_fraction)]
    pub k_error: Option<f64>,
    /// With --time best: the relative half-width of every passive joint's damping band.
    #[arg(long, value_parser = motion::parse_fraction)]
    pub c_error: Option<f64>,
    /// With --time best: the largest |q| of every passive joint after t_f, deg (default: the
    /// robot file's `settle`).
    #[arg(long, conflicts_with = "tip")]
    pub residual: Option<f64>,
    /// With --time best: the end effector's largest distance from its target after t_f, mm.
    #[arg(long)]
    pub tip: Option<f64>,
}

impl SettleArgs {
    /// Whether any flag is given (they apply to `--time best` only).
    fn any(&self) -> bool {
        self.k_error.is_some()
            || self.c_error.is_some()
            || self.residual.is_some()
            || self.tip.is_some()
    }

    /// The requirement of `--time best` for `robot`: its file's ranges, uncertainty and
    /// settling tolerance, with these flags over them, the motor limits and the mode.
    pub fn requirement(
        &self,
        robot: &TapeRobot,
        limits: Vec<MotorLimit>,
        mode: Mode,
    ) -> Result<Requirement> {
        let file = &robot.model().robot;
        let mut uncertainty = file.uncertainty.clone();
        for (flag, given, field) in [
            ("--k-error", self.k_error, Field::StiffnessUncertainty),
            ("--c-error", self.c_error, Field::DampingUncertainty),
        ] {
            let Some(v) = given else { continue };
            if let Err(e) = field.check(Item::Arm, v) {
                bail!(
                    "{flag}: {}",
                    e.requirement().map_or(e.to_string(), |r| r.to_string())
                );
            }
            for u in &mut uncertainty {
                match field {
                    Field::StiffnessUncertainty => u.stiffness = v,
                    _ => u.damping = v,
                }
            }
        }
        let settle = match (self.residual, self.tip) {
            (Some(deg), _) => Settle::Passive(deg.to_radians()),
            (None, Some(mm)) => Settle::Tip(mm * 1e-3),
            (None, None) => file.settle.ok_or_else(|| {
                anyhow::anyhow!(
                    "--time best needs a tolerance: give --residual DEG (every passive joint) or \
                     --tip MM (the end effector), or a `settle` section in {}",
                    file.file
                )
            })?,
        };
        if let Some(e) = flatarm::rules::settle_violation(&settle) {
            let flag = if self.residual.is_some() {
                "--residual"
            } else if self.tip.is_some() {
                "--tip"
            } else {
                "settle"
            };
            bail!(
                "{flag}: {}",
                e.requirement().map_or(e.to_string(), |r| r.to_string())
            );
        }
        Ok(Requirement {
            limits,
            max_deflection: file.max_deflection.clone(),
            uncertainty,
            settle,
            mode,
        })
    }
}

/// Motor limits that override the robot file's `motors`.
#[derive(Args)]
pub struct LimitArgs {
    /// Torque limit, N m: one value for every motor, or a comma list, one per motor.
    #[arg(long, allow_hyphen_values = true)]
    pub max_torque: Option<String>,
    /// Speed limit of each motor's joint, rad/s: one value, or a comma list, one per motor.
    #[arg(long, allow_hyphen_values = true)]
    pub max_speed: Option<String>,
}

impl LimitArgs {
    /// The robot's limits with the command line's overrides, checked by flatarm's rules.
    pub fn resolve(&self, robot: &dyn FlatRobot) -> Result<Vec<MotorLimit>> {
        let motors = robot.spec().motors();
        let mut limits = robot.motor_limits().to_vec();
        limits.resize(motors, MotorLimit::NONE);
        for (flag, given, torque) in [
            ("--max-torque", &self.max_torque, true),
            ("--max-speed", &self.max_speed, false),
        ] {
            let Some(text) = given else { continue };
            let values = motion::parse_limits(flag, text, motors).map_err(anyhow::Error::msg)?;
            for (i, (l, v)) in limits.iter_mut().zip(values).enumerate() {
                let field = if torque {
                    Field::MaxTorque
                } else {
                    Field::MaxSpeed
                };
                if let Err(e) = field.check(Item::Joint(i + 1), v) {
                    bail!(
                        "{flag}: motor {}: {}",
                        i + 1,
                        e.requirement().map_or(e.to_string(), |r| r.to_string())
                    );
                }
                if torque {
                    l.max_torque = Some(v);
                } else {
                    l.max_speed = Some(v);
                }
            }
        }
        Ok(limits)
    }
}

/// A job ready to run, and what the command line should tell about its time.
pub struct Planned {
    /// The job, with its final `t_f`.
    pub job: Job,
    /// The shortest time found (`--time min`), the decision of `--time best`, or the limit
    /// closest to binding.
    pub note: Option<String>,
    /// The optimised torque of `--time best`, when it is faster than every law: what to apply
    /// instead of the job's law.
    pub optimised: Option<flatarm::experiments::best::limit::Limit>,
}

impl MotionArgs {
    /// The files a command with these arguments reads: the robot at `robot` (`ROBOT`) and the
    /// motion file, if any.
    pub fn inputs<'a>(&'a self, robot: &'a Path) -> Vec<(&'static str, &'a Path)> {
        std::iter::once(("ROBOT", robot))
            .chain(self.motion.as_deref().map(|m| ("--motion", m)))
            .collect()
    }

    /// The robot at `path` with the friction flags over its file's.
    pub fn robot(&self, path: &Path) -> Result<TapeRobot> {
        self.friction.apply(crate::commands::load(path)?)
    }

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

    /// The motion, from the flags or the motion file (degrees).
    fn given(&self) -> Result<MotionDeg> {
        match &self.motion {
            Some(path) => motion::read_motion_file(path).map_err(anyhow::Error::msg),
            None => self.flags.motion(None, " (or a motion file with --motion)"),
        }
    }

    /// The job for `robot`, with angles in radians and `--time min` and `--time best` resolved;
    /// a fixed time is checked against the motor limits.
    pub fn job(&self, robot: &TapeRobot) -> Result<Planned> {
        self.job_with(robot, None)
    }

    /// As [`MotionArgs::job`], for a sampled profile: the coulomb law's degree is 9 unless
    /// `--degree` says otherwise (its torque's slope then starts and ends at zero, which a
    /// linearly interpolated profile needs; docs/friction.md, "Sampled profiles").
    pub fn job_for_profile(&self, robot: &TapeRobot) -> Result<Planned> {
        self.job_with(robot, Some(SAMPLED_COULOMB_DEGREE))
    }

    fn job_with(&self, robot: &TapeRobot, coulomb_degree: Option<usize>) -> Result<Planned> {
        let (mut job, time) = self.prepare(robot, coulomb_degree)?;
        let limits = self.limits.resolve(robot)?;
        if time == TimeArg::Best {
            let requirement = self.settle.requirement(robot, limits, self.mode.into())?;
            let choice = choose_best(robot, &job, &requirement)?;
            return Ok(Planned {
                note: Some(flatarm_cli::render::choice::decision(&choice)),
                optimised: choice.optimised.map(|o| o.command),
                job: choice.job,
            });
        }
        let note = within_limits(robot, &mut job, &limits, time)?;
        Ok(Planned {
            job,
            note,
            optimised: None,
        })
    }

    /// The job for `robot` as a frame for a command that is not the law's (a replayed profile):
    /// its motion, with a fixed time, and no check of the law against the motor limits (the
    /// command that runs is checked instead).
    pub fn frame(&self, robot: &TapeRobot) -> Result<Job> {
        let (job, time) = self.prepare(robot, None)?;
        if !matches!(time, TimeArg::Fixed(_)) {
            bail!(
                "--time min and --time best plan the law's torques; with --profile give the \
                 profile's motion time"
            );
        }
        Ok(job)
    }

    /// The job before its time is resolved or checked, and the time asked for; the coulomb
    /// law's degree is `coulomb_degree` unless `--degree` says otherwise.
    fn prepare(&self, robot: &TapeRobot, coulomb_degree: Option<usize>) -> Result<(Job, TimeArg)> {
        let spec: Spec = robot.spec();
        let given = self.given()?;
        (given.check(spec.name, spec.dof(), spec.motors())).map_err(anyhow::Error::msg)?;
        if given.time == TimeArg::Best {
            if self.robust.is_some() || self.law != Law::Exact || self.degree.is_some() {
                bail!(
                    "--time best chooses the law and its degree: drop --law, --robust and \
                     --degree (--mode says which actuation it is for)"
                );
            }
        } else if self.settle.any() {
            bail!(
                "--k-error, --c-error, --residual and --tip say what --time best must meet; give \
                 --time best, or drop them"
            );
        }
        let mut job = given.job(self.law()?);
        job.degree = self.degree;
        if job.law == Law::Coulomb && job.degree.is_none() {
            job.degree = coulomb_degree;
        }
        job.coulomb.stiction_margin = self.friction.stiction_margin.0;
        Ok((job, given.time))
    }
}

/// The choice of `--time best` for `job`'s motion, with a progress bar once it takes a second.
pub fn choose_best(robot: &TapeRobot, job: &Job, requirement: &Requirement) -> Result<Choice> {
    let laws = requirement.laws().len() as u64;
    let bar = flatarm_cli::progress::SweepBar::new("choosing the law and the time", laws);
    let progress = |done: usize, total: usize| bar.update(done, total);
    let result = flatarm::experiments::best::choose(robot, job, requirement, &progress);
    bar.finish();
    result.map_err(|e| anyhow::anyhow!(flatarm_cli::render::choice::error_text(requirement, &e)))
}

/// Resolves `--time min` (the job gets the shortest time) or checks a fixed time against the
/// limits; says which limit is active.
pub fn within_limits(
    robot: &dyn FlatRobot,
    job: &mut Job,
    limits: &[MotorLimit],
    time: TimeArg,
) -> Result<Option<String>> {
    let limited = limits.iter().any(MotorLimit::is_limited);
    match time {
        TimeArg::Min => {
            // `MotionDeg::check` has refused via points with `min`.
            let best = job.min_time(robot, limits)?;
            job.time = best.tf;
            Ok(Some(format!(
                "shortest t_f within the motor limits: {:.4} s (to {:.2} %); active limit: {}",
                best.tf,
                100.0 * flatarm::motion::limits::TIME_TOLERANCE,
                best.binding
            )))
        }
        TimeArg::Best => bail!("--time best is resolved with the motion's uncertainty, not here"),
        TimeArg::Fixed(_) if !limited => Ok(None),
        TimeArg::Fixed(_) => {
            let motion = job.motion(robot)?;
            match flatarm::motion::limits::check(&motion, limits) {
                Ok((_, binding)) => Ok(binding.map(|b| {
                    format!(
                        "within the motor limits; closest: {b}, {:.1} % of it",
                        100.0 * b.ratio()
                    )
                })),
                Err(LimitError::Exceeded { binding, .. }) => {
                    let shortest = if job.via.is_empty() {
                        job.min_time(robot, limits).ok().map(|m| m.tf)
                    } else {
                        None
                    };
                    let e = LimitError::Exceeded { binding, shortest };
                    match shortest {
                        Some(_) => bail!("{e} (--time min)"),
                        None => bail!("{e}"),
                    }
                }
                Err(e) => Err(e.into()),
            }
        }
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
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub window: f64,
    /// End-effector settling band, mm.
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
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
