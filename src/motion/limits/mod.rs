//! Motor limits: how much of each motor's torque and speed limit a planned motion uses, checked
//! at the true extrema over the whole motion ([`extrema`]), and the shortest motion time within
//! the limits ([`min_time`]).
//!
//! A motion's torque is a smooth function of time; the inertial terms scale like `1 / t_f^2`, the
//! speeds like `1 / t_f`, but the Coriolis, gravity and damping terms do not scale simply, so
//! [`min_time`] does not extrapolate: it brackets the shortest feasible time by doubling and
//! halving, then bisects on feasibility (which the tests check is monotone in `t_f`).

pub mod extrema;
mod search;

pub use extrema::Peak;
pub use search::{MAX_SEARCH_TIME, MinTime, TIME_TOLERANCE, min_time};

use crate::FlatRobot;
use crate::motion::laws::{LawError, Motion};
use crate::motion::simulate::{SampledProfile, Trajectory};
use flatarm_core::fmt::Sig;
use flatarm_core::rules::{self, ParamError};
use flatarm_core::spec::MotorLimit;
use std::fmt;

/// Which limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// `max_torque`, N m.
    Torque,
    /// `max_speed`, rad/s.
    Speed,
}

impl LimitKind {
    /// The field's name in a robot file: `max_torque` or `max_speed`.
    pub fn field(self) -> &'static str {
        match self {
            LimitKind::Torque => "max_torque",
            LimitKind::Speed => "max_speed",
        }
    }

    /// The unit: `N m` or `rad/s`.
    pub fn unit(self) -> &'static str {
        match self {
            LimitKind::Torque => "N m",
            LimitKind::Speed => "rad/s",
        }
    }
}

/// The peaks of one motor over a motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorUsage {
    /// Largest `|tau|`, N m.
    pub torque: Peak,
    /// Largest `|qd|` of the motor's joint, rad/s.
    pub speed: Peak,
}

/// The limit a motion comes closest to (or exceeds the most).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Binding {
    /// The motor's joint, 1-based.
    pub motor: usize,
    /// Torque or speed.
    pub kind: LimitKind,
    /// The motion's peak.
    pub peak: Peak,
    /// The limit.
    pub limit: f64,
}

impl Binding {
    /// `peak / limit`: at most 1 within the limit.
    pub fn ratio(&self) -> f64 {
        self.peak.value / self.limit
    }
}

impl fmt::Display for Binding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let u = self.kind.unit();
        write!(
            f,
            "motor {} {} {} {u} (peak {} {u} at t = {} s)",
            self.motor,
            self.kind.field(),
            Sig(self.limit),
            Sig(self.peak.value),
            Sig(self.peak.t)
        )
    }
}

/// Every motor's peaks over a motion, `0 ..= end_time`.
#[derive(Clone, Debug, PartialEq)]
pub struct Usage {
    /// Per motor, joints `1 ..= n-p`.
    pub motors: Vec<MotorUsage>,
}

impl Usage {
    /// The peaks of `motion`'s motor torques and motor joint speeds at their true extrema.
    ///
    /// # Errors
    /// [`LawError::NonFinite`] where a torque is not finite.
    pub fn of<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Result<Usage, LawError> {
        let m = motion.plan().motors();
        let mut tau = vec![0.0; m];
        let signal = |t: f64, out: &mut [f64]| -> Result<(), LawError> {
            motion.motor_torques(t, &mut tau)?;
            let state = motion.joint_state(t);
            out[..m].copy_from_slice(&tau);
            out[m..].copy_from_slice(&state.qd[..m]);
            if out.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(LawError::NonFinite { t })
            }
        };
        let p = extrema::peaks(signal, 2 * m, (0.0, motion.end_time()), extrema::GRID)?;
        Ok(Usage {
            motors: (0..m)
                .map(|i| MotorUsage {
                    torque: p[i],
                    speed: p[m + i],
                })
                .collect(),
        })
    }

    /// The peaks of a sampled torque profile as it was applied in a simulated run: each motor's
    /// `|tau|` at the profile's samples (linear interpolation peaks there, and the profile
    /// holds or drops to zero after its end), and its joint's `|qd|` at the run's output samples
    /// (the speed of what actually ran, not of a law).
    pub fn of_run(profile: &SampledProfile, run: &Trajectory) -> Usage {
        let m = profile.sample(0).map_or(0, <[f64]>::len);
        let mut motors = vec![
            MotorUsage {
                torque: Peak { value: 0.0, t: 0.0 },
                speed: Peak { value: 0.0, t: 0.0 },
            };
            m
        ];
        for i in 0..profile.len() {
            let t = i as f64 * profile.dt();
            for (u, tau) in motors.iter_mut().zip(profile.sample(i).unwrap_or(&[])) {
                if tau.abs() > u.torque.value {
                    u.torque = Peak {
                        value: tau.abs(),
                        t,
                    };
                }
            }
        }
        for s in &run.samples {
            for (u, qd) in motors.iter_mut().zip(&s.qd) {
                if qd.abs() > u.speed.value {
                    u.speed = Peak {
                        value: qd.abs(),
                        t: s.t,
                    };
                }
            }
        }
        Usage { motors }
    }

    /// The limit with the largest `peak / limit` (`None` without any limit).
    pub fn binding(&self, limits: &[MotorLimit]) -> Option<Binding> {
        let mut best: Option<Binding> = None;
        for (i, (u, l)) in self.motors.iter().zip(limits).enumerate() {
            let candidates = [
                (LimitKind::Torque, u.torque, l.max_torque),
                (LimitKind::Speed, u.speed, l.max_speed),
            ];
            for (kind, peak, limit) in candidates {
                let Some(limit) = limit else { continue };
                let b = Binding {
                    motor: i + 1,
                    kind,
                    peak,
                    limit,
                };
                if best.is_none_or(|x| b.ratio() > x.ratio()) {
                    best = Some(b);
                }
            }
        }
        best
    }
}

/// Why limits could not be checked or met.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// A limit is not `> 0` (or not finite).
    #[error("{0}")]
    Param(#[from] ParamError),
    /// The limits are for another number of motors.
    #[error("limits are given for {found} motors, but the arm has {expected}")]
    WrongCount {
        /// Motors of the arm.
        expected: usize,
        /// Limits given.
        found: usize,
    },
    /// No motor has a limit: there is no shortest time.
    #[error(
        "no motor has a limit, so there is no shortest motion: give max_torque or max_speed (the \
         robot file's `motors`, or --max-torque / --max-speed)"
    )]
    NoLimits,
    /// The planned motion exceeds a limit.
    #[error(
        "motor {motor} needs {value} {unit} at t = {t} s, above its {field} {limit} {unit}{}",
        match shortest { Some(s) => format!("; the shortest feasible time is {} s", Sig(*s)), None => String::new() },
        motor = .binding.motor, value = Sig(binding.peak.value), unit = .binding.kind.unit(),
        t = Sig(binding.peak.t), field = .binding.kind.field(), limit = Sig(binding.limit)
    )]
    Exceeded {
        /// The limit exceeded the most.
        binding: Binding,
        /// The shortest motion time within the limits, if one was searched for and found.
        shortest: Option<f64>,
    },
    /// Even the slowest motion searched exceeds a limit (holding against gravity needs more than
    /// the motor gives).
    #[error(
        "no motion time satisfies the limits: even in {MAX_SEARCH_TIME} s motor {motor} needs \
         {value} {unit} at t = {t} s, above its {field} {limit} {unit}. A motion that slow \
         barely accelerates: what it needs is holding the arm against gravity in a vertical \
         plane, or the limit is far too small (check its unit)",
        motor = .0.motor, value = Sig(_0.peak.value), unit = .0.kind.unit(),
        t = Sig(_0.peak.t), field = .0.kind.field(), limit = Sig(_0.limit)
    )]
    Infeasible(Binding),
    /// The motion could not be planned or evaluated.
    #[error("{0}")]
    Law(#[from] LawError),
}

/// Checks `limits` by flatarm's rules (one per motor, each given limit `> 0`); `Ok(true)` when at
/// least one motor has a limit.
///
/// # Errors
/// [`LimitError::WrongCount`] and [`LimitError::Param`].
pub fn validate(limits: &[MotorLimit], motors: usize) -> Result<bool, LimitError> {
    if limits.len() != motors {
        return Err(LimitError::WrongCount {
            expected: motors,
            found: limits.len(),
        });
    }
    for (i, l) in limits.iter().enumerate() {
        if let Some(e) = rules::motor_violations(i + 1, l).next() {
            return Err(e.into());
        }
    }
    Ok(limits.iter().any(MotorLimit::is_limited))
}

/// The usage of `motion` and the limit it comes closest to; [`LimitError::Exceeded`] (without a
/// shortest time) when it exceeds one.
///
/// # Errors
/// As [`validate`], [`LimitError::Exceeded`], and the motion's errors.
pub fn check<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    limits: &[MotorLimit],
) -> Result<(Usage, Option<Binding>), LimitError> {
    validate(limits, motion.plan().motors())?;
    let usage = Usage::of(motion)?;
    let binding = usage.binding(limits);
    match binding {
        Some(b) if b.ratio() > 1.0 => Err(LimitError::Exceeded {
            binding: b,
            shortest: None,
        }),
        _ => Ok((usage, binding)),
    }
}
