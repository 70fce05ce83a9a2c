//! Input shaping, the baseline that practitioners use against residual vibration (docs/physics.md,
//! "Input shaping"): a train of impulses convolved with a rigid rest-to-rest command, so that the
//! modes the actuation excites cancel at the end.
//!
//! - [`Shaper`]: the impulse train of ZV, ZVD, ZVDD or EI for one mode (Singer and Seering 1990;
//!   Singhose et al. for EI), or for several modes at once (the convolution of their trains), and
//!   its residual-vibration ratio `V(w, zeta)` at any true mode.
//! - [`RigidMotion`]: the motor joints planned as if the passive joints were stiff (rest-to-rest
//!   polynomials), optionally shaped: `q(t) = sum_i A_i q_rigid(t - t_i)`, the rigid command of
//!   duration `T - t_last` convolved with the train so that everything takes `T`. It is a
//!   [`MotorReference`] (position mode) and [`RigidTorques`] turns it into the rigid arm's
//!   inverse-dynamics torques (torque mode).
//!
//! Shape at the modes the actuation sees: the roots of `D_P` in position mode, of `D_T` in torque
//! mode ([`crate::motion::laws::modes`]). In torque mode the rigid torque of the last motor is
//! `(J_m0 + ... + J_n) thdd_m0`, linear in the shaped motion, so shaping the motion shapes what
//! drives the tail.

use std::f64::consts::PI;

use crate::model::newton_euler::{self, ReferenceError, ReferenceRobot};
use crate::motion::laws::ModeInfo;
use crate::motion::plan::{PlanError, RestToRest};
use crate::motion::simulate::{MotorReference, TorqueInput};
use crate::{FlatRobot, Spec};

/// Which shaper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShaperKind {
    /// Zero vibration: two impulses, half a damped period apart.
    Zv,
    /// Zero vibration and derivative: three impulses over one damped period.
    Zvd,
    /// ZVD with a second derivative: four impulses over one and a half periods.
    Zvdd,
    /// ZVDD with a third derivative: five impulses over two periods.
    Zvddd,
    /// Modified zero vibration: three impulses over three quarters of a period, spaced
    /// `0.375 T_d` apart (shorter than ZVD, less robust).
    Mzv,
    /// Extra insensitive: three impulses over one period, with `tolerance` the vibration left at
    /// the design frequency (for example 0.05).
    Ei {
        /// The residual vibration ratio allowed at the design frequency, in `[0, 1)`.
        tolerance: f64,
    },
    /// Two-hump extra insensitive: four impulses over one and a half periods.
    Ei2 {
        /// The residual vibration ratio allowed at the two humps, in `(0, 1)`.
        tolerance: f64,
    },
    /// Three-hump extra insensitive: five impulses over two periods.
    Ei3 {
        /// The residual vibration ratio allowed at the three humps, in `(0, 1)`.
        tolerance: f64,
    },
}

impl ShaperKind {
    /// Every shaper of the race, with the tolerance `V = 0.05` for the EI family.
    pub const ALL: [ShaperKind; 8] = [
        ShaperKind::Zv,
        ShaperKind::Mzv,
        ShaperKind::Zvd,
        ShaperKind::Zvdd,
        ShaperKind::Zvddd,
        ShaperKind::Ei { tolerance: 0.05 },
        ShaperKind::Ei2 { tolerance: 0.05 },
        ShaperKind::Ei3 { tolerance: 0.05 },
    ];
}

impl std::fmt::Display for ShaperKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShaperKind::Zv => f.write_str("ZV"),
            ShaperKind::Zvd => f.write_str("ZVD"),
            ShaperKind::Zvdd => f.write_str("ZVDD"),
            ShaperKind::Zvddd => f.write_str("ZVDDD"),
            ShaperKind::Mzv => f.write_str("MZV"),
            ShaperKind::Ei { tolerance } => write!(f, "EI (V = {tolerance})"),
            ShaperKind::Ei2 { tolerance } => write!(f, "2-hump EI (V = {tolerance})"),
            ShaperKind::Ei3 { tolerance } => write!(f, "3-hump EI (V = {tolerance})"),
        }
    }
}

/// Why a shaper or a shaped motion cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapingError {
    /// A bang-coast-bang motion with an acceleration or a speed that is not positive, or with
    /// nothing to move.
    #[error(
        "a bang-coast-bang motion needs an acceleration and a speed > 0 and a joint that moves \
         (got {accel} rad/s^2, {speed} rad/s)"
    )]
    BadProfile {
        /// The acceleration given.
        accel: f64,
        /// The speed given.
        speed: f64,
    },
    /// A mode cannot be shaped (not finite, not positive, or not underdamped).
    #[error(
        "cannot shape a mode of {natural} rad/s with damping ratio {damping_ratio}: a shaper \
         needs a finite natural frequency > 0 and a damping ratio in [0, 1)"
    )]
    BadMode {
        /// Natural frequency, rad/s.
        natural: f64,
        /// Damping ratio.
        damping_ratio: f64,
    },
    /// The EI tolerance is out of range.
    #[error("EI tolerance {0} is not valid: it must be in [0, 1)")]
    BadTolerance(f64),
    /// No mode was given.
    #[error("a shaper needs at least one mode")]
    NoMode,
    /// The shaper is as long as the motion or longer.
    #[error(
        "the {kind} shaper takes {duration:.4} s, which does not fit in a motion of {total} s \
         (the rigid command would have {:.4} s): choose a longer motion or a shorter shaper",
        total - duration
    )]
    DoesNotFit {
        /// The shaper.
        kind: String,
        /// Its duration `t_last`, s.
        duration: f64,
        /// The motion time asked for, s.
        total: f64,
    },
    /// The start and end configurations do not match.
    #[error("the rigid motion has {start} start angles but {end} end angles")]
    Lengths {
        /// Start angles.
        start: usize,
        /// End angles.
        end: usize,
    },
    /// The rigid polynomials cannot be planned.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The arm is not a valid description.
    #[error(transparent)]
    Arm(#[from] ReferenceError),
}

/// An impulse train: amplitudes `A_i` (summing to 1) at times `t_i` (from 0, increasing).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaper {
    name: String,
    amplitudes: Vec<f64>,
    times: Vec<f64>,
}

impl Shaper {
    /// `kind`'s train for the mode `w_n` (rad/s), damping ratio `zeta` (docs/physics.md, "Input
    /// shaping").
    ///
    /// # Errors
    /// [`ShapingError::BadMode`], [`ShapingError::BadTolerance`].
    pub fn new(kind: ShaperKind, natural: f64, damping_ratio: f64) -> Result<Self, ShapingError> {
        let zeta = damping_ratio;
        if !(natural.is_finite() && natural > 0.0 && zeta.is_finite() && (0.0..1.0).contains(&zeta))
        {
            return Err(ShapingError::BadMode {
                natural,
                damping_ratio,
            });
        }
        let wd = natural * (1.0 - zeta * zeta).sqrt();
        let half = PI / wd;
        let k = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        let tolerance = |v: f64, zero_ok: bool| {
            let ok = v.is_finite() && v < 1.0 && (v > 0.0 || (zero_ok && v == 0.0));
            if ok {
                Ok(v)
            } else {
                Err(ShapingError::BadTolerance(v))
            }
        };
        // Impulses every half period, except MZV's, every 0.375 T_d (with its own K').
        let mut spacing = half;
        let a: Vec<f64> = match kind {
            ShaperKind::Zv => vec![1.0, k],
            ShaperKind::Zvd => vec![1.0, 2.0 * k, k * k],
            ShaperKind::Zvdd => vec![1.0, 3.0 * k, 3.0 * k * k, k.powi(3)],
            ShaperKind::Zvddd => vec![1.0, 4.0 * k, 6.0 * k * k, 4.0 * k.powi(3), k.powi(4)],
            ShaperKind::Mzv => {
                spacing = 0.75 * half;
                let k = (-0.75 * zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
                let a1 = 1.0 - 1.0 / 2f64.sqrt();
                vec![a1, (2f64.sqrt() - 1.0) * k, a1 * k * k]
            }
            ShaperKind::Ei { tolerance: v } => {
                let v = tolerance(v, true)?;
                vec![
                    (1.0 + v) / 4.0,
                    (1.0 - v) / 2.0 * k,
                    (1.0 + v) / 4.0 * k * k,
                ]
            }
            ShaperKind::Ei2 { tolerance: v } => {
                let v = tolerance(v, false)?;
                let v2 = v * v;
                let x = (v2 * ((1.0 - v2).sqrt() + 1.0)).cbrt();
                let a1 = (3.0 * x * x + 2.0 * x + 3.0 * v2) / (16.0 * x);
                vec![a1, (0.5 - a1) * k, (0.5 - a1) * k * k, a1 * k.powi(3)]
            }
            ShaperKind::Ei3 { tolerance: v } => {
                let v = tolerance(v, false)?;
                let a1 = (1.0 + 3.0 * v + 2.0 * (2.0 * (v + 1.0) * v).sqrt()) / 16.0;
                let a2 = (1.0 - v) * k / 4.0;
                let k2 = k * k;
                vec![
                    a1,
                    a2,
                    ((1.0 + v) / 2.0 - 2.0 * a1) * k2,
                    a2 * k2,
                    a1 * k2 * k2,
                ]
            }
        };
        let sum: f64 = a.iter().sum();
        Ok(Shaper {
            name: kind.to_string(),
            amplitudes: a.iter().map(|x| x / sum).collect(),
            times: (0..a.len()).map(|i| i as f64 * spacing).collect(),
        })
    }

    /// `kind`'s train for every mode of `modes`, convolved (one train that cancels them all).
    ///
    /// # Errors
    /// [`ShapingError::NoMode`], and as [`Shaper::new`].
    pub fn for_modes(kind: ShaperKind, modes: &[ModeInfo]) -> Result<Self, ShapingError> {
        let mut trains = modes
            .iter()
            .map(|m| Shaper::new(kind, m.natural, m.damping_ratio));
        let first = trains.next().ok_or(ShapingError::NoMode)??;
        trains.try_fold(first, |acc, s| Ok(acc.convolve(&s?)))
    }

    /// The train of `self` followed by `other`: every pair of impulses, amplitudes multiplied
    /// and times added (coincident times merged).
    pub fn convolve(&self, other: &Shaper) -> Shaper {
        let mut pairs: Vec<(f64, f64)> = self
            .times
            .iter()
            .zip(&self.amplitudes)
            .flat_map(|(t, a)| {
                other
                    .times
                    .iter()
                    .zip(&other.amplitudes)
                    .map(move |(u, b)| (t + u, a * b))
            })
            .collect();
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut times: Vec<f64> = Vec::new();
        let mut amplitudes: Vec<f64> = Vec::new();
        for (t, a) in pairs {
            match times.last() {
                Some(&last) if (t - last).abs() <= 1e-12 * t.abs().max(1.0) => {
                    *amplitudes.last_mut().unwrap_or(&mut 0.0) += a;
                }
                _ => {
                    times.push(t);
                    amplitudes.push(a);
                }
            }
        }
        Shaper {
            name: self.name.clone(),
            amplitudes,
            times,
        }
    }

    /// The shaper's name, e.g. `ZVD`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The amplitudes `A_i`, summing to 1.
    pub fn amplitudes(&self) -> &[f64] {
        &self.amplitudes
    }

    /// The impulse times `t_i`, s, from 0.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// How long the train lasts, `t_last`, s.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The residual vibration that the train leaves of a mode `w` (rad/s), damping ratio `zeta`,
    /// as a fraction of what a single impulse leaves (docs/physics.md, "Input shaping"):
    /// `V = exp(-zeta w t_last) sqrt[(sum A_i e^(zeta w t_i) cos w_d t_i)^2
    /// + (sum A_i e^(zeta w t_i) sin w_d t_i)^2]`.
    pub fn residual_ratio(&self, w: f64, zeta: f64) -> f64 {
        let wd = w * (1.0 - zeta * zeta).max(0.0).sqrt();
        let (mut c, mut s) = (0.0, 0.0);
        for (a, t) in self.amplitudes.iter().zip(&self.times) {
            let e = a * (zeta * w * t).exp();
            c += e * (wd * t).cos();
            s += e * (wd * t).sin();
        }
        (-zeta * w * self.duration()).exp() * c.hypot(s)
    }
}

/// The motor joints of a rest-to-rest motion planned as if the passive joints were stiff, as
/// rest-to-rest polynomials of one degree, optionally shaped (see the module's documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidMotion {
    joints: Vec<RigidPath>,
    shaper: Option<Shaper>,
    total: f64,
    breakpoints: Vec<f64>,
}

impl RigidMotion {
    /// The motor joints from `start` to `end` (rad, motor joints only) in `total` seconds, each a
    /// rest-to-rest polynomial of `degree` (odd, e.g. 5 or 7) lasting `total - t_last`, convolved
    /// with `shaper` (`None`: unshaped, the rigid command over the whole `total`).
    ///
    /// # Errors
    /// [`ShapingError::DoesNotFit`] if the shaper lasts `total` or longer (it is not stretched),
    /// [`ShapingError::Lengths`], and the planner's errors.
    pub fn new(
        start: &[f64],
        end: &[f64],
        total: f64,
        degree: usize,
        shaper: Option<Shaper>,
    ) -> Result<Self, ShapingError> {
        same_lengths(start, end)?;
        let t_last = shaper.as_ref().map_or(0.0, Shaper::duration);
        if let Some(s) = &shaper
            && (t_last >= total || t_last.is_nan())
        {
            return Err(ShapingError::DoesNotFit {
                kind: s.name().to_string(),
                duration: t_last,
                total,
            });
        }
        let rigid = total - t_last;
        let joints = start
            .iter()
            .zip(end)
            .map(|(&a, &b)| RestToRest::new(a, b, rigid, degree).map(RigidPath::Polynomial))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::assemble(joints, shaper, total, rigid))
    }

    /// The time-optimal rigid motion from `start` to `end` (rad, motor joints only) for the
    /// acceleration `accel` (rad/s^2, > 0) and the speed `speed` (rad/s, > 0, may be infinite)
    /// of the joint that moves furthest: accelerate, coast at `speed` if it is reached, and brake
    /// (bang-coast-bang); every other joint on the same timing, scaled to its distance. Convolved
    /// with `shaper`, it takes the rigid motion's time plus the shaper's.
    ///
    /// # Errors
    /// [`ShapingError::Lengths`], and [`ShapingError::BadProfile`] for an acceleration or speed
    /// that is not positive, or a motion that does not move.
    pub fn bang_coast_bang(
        start: &[f64],
        end: &[f64],
        accel: f64,
        speed: f64,
        shaper: Option<Shaper>,
    ) -> Result<Self, ShapingError> {
        same_lengths(start, end)?;
        let far = start
            .iter()
            .zip(end)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, f64::max);
        if !(accel.is_finite() && accel > 0.0 && speed > 0.0 && far > 0.0 && far.is_finite()) {
            return Err(ShapingError::BadProfile { accel, speed });
        }
        // Triangular when the speed is not reached.
        let ramp = (speed / accel).min((far / accel).sqrt());
        let coast = (far - accel * ramp * ramp) / (accel * ramp);
        let rigid = 2.0 * ramp + coast.max(0.0);
        let joints = start
            .iter()
            .zip(end)
            .map(|(&a, &b)| {
                RigidPath::BangCoastBang(BangCoastBang {
                    from: a,
                    accel: (b - a) / (ramp * (ramp + coast.max(0.0))),
                    ramp,
                    coast: coast.max(0.0),
                })
            })
            .collect();
        let total = rigid + shaper.as_ref().map_or(0.0, Shaper::duration);
        Ok(Self::assemble(joints, shaper, total, rigid))
    }

    fn assemble(joints: Vec<RigidPath>, shaper: Option<Shaper>, total: f64, rigid: f64) -> Self {
        let mut breakpoints: Vec<f64> = shaper
            .as_ref()
            .map_or(vec![0.0], |s| s.times().to_vec())
            .iter()
            .flat_map(|t| [*t, t + rigid])
            .filter(|t| *t > 0.0)
            .collect();
        // A bang-coast-bang's acceleration jumps where it starts and stops coasting.
        if let Some(RigidPath::BangCoastBang(b)) = joints.first() {
            let starts = shaper.as_ref().map_or(vec![0.0], |s| s.times().to_vec());
            for t0 in starts {
                breakpoints.extend([t0 + b.ramp, t0 + b.ramp + b.coast]);
            }
        }
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        RigidMotion {
            joints,
            shaper,
            total,
            breakpoints,
        }
    }

    /// The total motion time, s.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The shaper, if any.
    pub fn shaper(&self) -> Option<&Shaper> {
        self.shaper.as_ref()
    }

    /// `[q, qd, qdd]` of motor joint `j` at `t`.
    pub fn joint(&self, j: usize, t: f64) -> [f64; 3] {
        let Some(y) = self.joints.get(j) else {
            return [0.0; 3];
        };
        let y = |t: f64, out: &mut [f64; 3]| match y {
            RigidPath::Polynomial(p) => p.eval(t, out),
            RigidPath::BangCoastBang(b) => *out = b.at(t),
        };
        let mut out = [0.0; 3];
        match &self.shaper {
            None => y(t, &mut out),
            Some(s) => {
                let mut one = [0.0; 3];
                for (a, ti) in s.amplitudes().iter().zip(s.times()) {
                    y(t - ti, &mut one);
                    for (o, v) in out.iter_mut().zip(one) {
                        *o += a * v;
                    }
                }
            }
        }
        out
    }
}

/// [`ShapingError::Lengths`] unless the start and the end have one angle per motor joint each.
fn same_lengths(start: &[f64], end: &[f64]) -> Result<(), ShapingError> {
    if start.len() == end.len() {
        Ok(())
    } else {
        Err(ShapingError::Lengths {
            start: start.len(),
            end: end.len(),
        })
    }
}

/// One motor joint's rigid path.
#[derive(Clone, Debug, PartialEq)]
enum RigidPath {
    /// A rest-to-rest polynomial.
    Polynomial(RestToRest),
    /// Accelerate, coast, brake.
    BangCoastBang(BangCoastBang),
}

/// Constant acceleration for `ramp`, constant speed for `coast`, constant braking for `ramp`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct BangCoastBang {
    from: f64,
    accel: f64,
    ramp: f64,
    coast: f64,
}

impl BangCoastBang {
    /// `[q, qd, qdd]` at `t` (at rest before 0 and after the end).
    fn at(&self, t: f64) -> [f64; 3] {
        let (a, r, c) = (self.accel, self.ramp, self.coast);
        let v = a * r;
        let end = 2.0 * r + c;
        let (q, qd, qdd) = if t <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if t < r {
            (0.5 * a * t * t, a * t, a)
        } else if t < r + c {
            (0.5 * a * r * r + v * (t - r), v, 0.0)
        } else if t < end {
            let u = end - t;
            (v * (r + c) - 0.5 * a * u * u, a * u, -a)
        } else {
            (v * (r + c), 0.0, 0.0)
        };
        [self.from + q, qd, qdd]
    }
}

impl MotorReference for RigidMotion {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let outputs = q.iter_mut().zip(qd.iter_mut()).zip(qdd.iter_mut());
        for (j, ((q, qd), qdd)) in outputs.enumerate().take(self.joints.len()) {
            [*q, *qd, *qdd] = self.joint(j, t);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.joints.len())
    }
}

/// The torques that move a rigid arm (every passive joint held at 0) along a motor reference:
/// Newton-Euler inverse dynamics of the description, the motor entries. The rigid command of
/// torque mode.
pub struct RigidTorques<'a, M: ?Sized> {
    arm: ReferenceRobot,
    reference: &'a M,
    breakpoints: Vec<f64>,
}

impl<'a, M: MotorReference + ?Sized> RigidTorques<'a, M> {
    /// The rigid torques of `spec`'s arm along `reference`.
    ///
    /// # Errors
    /// [`ShapingError::Arm`] for a description the reference model rejects.
    pub fn new(spec: &Spec, reference: &'a M) -> Result<Self, ShapingError> {
        Ok(RigidTorques {
            arm: ReferenceRobot::new(spec)?,
            reference,
            breakpoints: reference.breakpoints().to_vec(),
        })
    }
}

impl<M: MotorReference + ?Sized> TorqueInput for RigidTorques<'_, M> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        let spec = self.arm.spec();
        let (n, m) = (spec.dof(), spec.motors());
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.reference
            .motor_state(t, &mut q[..m], &mut qd[..m], &mut qdd[..m]);
        let mut full = vec![0.0; n];
        newton_euler::inverse_dynamics(&spec, &q, &qd, &qdd, &mut full);
        crate::math::copy_into(tau, &full[..m]);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.arm.spec().motors())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::simulate::{IntegratorOptions, integrate};

    /// The residual vibration of a linear oscillator `x'' + 2 zeta w x' + w^2 x = w^2 u(t)`
    /// driven by a unit step shaped by `s` (the step's impulses at `t_i`), from an independent
    /// integration: the amplitude of `x - 1` at the last impulse over that of the unshaped step
    /// at its start (the definition of `V`).
    fn simulated_ratio(s: &Shaper, w: f64, zeta: f64) -> f64 {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let amplitude = |times: &[f64], amps: &[f64]| {
            let t0 = times.last().copied().unwrap_or(0.0);
            let mut at_t0 = None;
            integrate(
                |t, y, dy| {
                    let u: f64 = times
                        .iter()
                        .zip(amps)
                        .filter(|(ti, _)| t > **ti)
                        .map(|(_, a)| a)
                        .sum();
                    dy[0] = y[1];
                    dy[1] = w * w * (u - y[0]) - 2.0 * zeta * w * y[1];
                    Ok(())
                },
                0.0,
                &[0.0, 0.0],
                &[t0],
                times,
                &IntegratorOptions {
                    rtol: 1e-12,
                    atol: 1e-15,
                    ..IntegratorOptions::default()
                },
                |_, y| {
                    // The free response about 1 from here: e cos + ((v + zeta w e) / w_d) sin.
                    let e = if t0 == 0.0 { -1.0 } else { y[0] - 1.0 };
                    at_t0 = Some(e.hypot((y[1] + zeta * w * e) / wd));
                },
            )
            .unwrap();
            at_t0.unwrap()
        };
        amplitude(s.times(), s.amplitudes()) / amplitude(&[0.0], &[1.0])
    }

    #[test]
    fn shapers_leave_what_their_formula_says() {
        // V(w, zeta) of docs/physics.md, "Input shaping", against a simulated shaped oscillator, at
        // the design frequency and off it.
        for zeta in [0.0, 0.05, 0.2] {
            for kind in ShaperKind::ALL {
                let s = Shaper::new(kind, 10.0, zeta).unwrap();
                assert!((s.amplitudes().iter().sum::<f64>() - 1.0).abs() < 1e-15);
                for w in [7.0, 9.0, 10.0, 11.0, 13.0] {
                    let formula = s.residual_ratio(w, zeta);
                    let simulated = simulated_ratio(&s, w, zeta);
                    assert!(
                        (formula - simulated).abs() < 1e-6,
                        "{kind} zeta {zeta} w {w}: formula {formula}, simulated {simulated}"
                    );
                }
            }
        }
    }

    #[test]
    fn known_figures_at_ten_percent() {
        // zeta = 0, +-10 % frequency error: ZV leaves 15.6 %, ZVD 2.45 % (Singer and Seering);
        // at the design frequency ZV and ZVD leave nothing and EI its tolerance.
        let (zv, zvd) = (
            Shaper::new(ShaperKind::Zv, 1.0, 0.0).unwrap(),
            Shaper::new(ShaperKind::Zvd, 1.0, 0.0).unwrap(),
        );
        for w in [0.9, 1.1] {
            assert!(
                (zv.residual_ratio(w, 0.0) - 0.156).abs() < 5e-4,
                "{}",
                zv.residual_ratio(w, 0.0)
            );
            assert!(
                (zvd.residual_ratio(w, 0.0) - 0.0245).abs() < 5e-5,
                "{}",
                zvd.residual_ratio(w, 0.0)
            );
        }
        assert!(zv.residual_ratio(1.0, 0.0) < 1e-15 && zvd.residual_ratio(1.0, 0.0) < 1e-15);
        let ei = Shaper::new(ShaperKind::Ei { tolerance: 0.05 }, 1.0, 0.0).unwrap();
        assert!((ei.residual_ratio(1.0, 0.0) - 0.05).abs() < 1e-12);
        // ZVDDD and MZV cancel the design mode, damped or not; ZVDDD is ZV four times over.
        for zeta in [0.0, 0.1] {
            for kind in [ShaperKind::Zvddd, ShaperKind::Mzv] {
                let s = Shaper::new(kind, 1.0, zeta).unwrap();
                assert!(s.residual_ratio(1.0, zeta) < 1e-12, "{kind}");
            }
        }
        let four = zv.convolve(&zv).convolve(&zv).convolve(&zv);
        let zvddd = Shaper::new(ShaperKind::Zvddd, 1.0, 0.0).unwrap();
        for (a, b) in four.amplitudes().iter().zip(zvddd.amplitudes()) {
            assert!((a - b).abs() < 1e-15);
        }
        // The hump shapers stay within V over a band that widens with the humps (Singhose's
        // insensitivities at 5 %: about 0.40, 0.73 and 0.97 of the frequency, so +-20, 36 and
        // 48 %): at +-30 % 2-hump EI is within 5 % and EI is not; at +-42 % 3-hump EI is, and
        // 2-hump EI is not.
        let band = |kind: ShaperKind, span: f64| {
            let s = Shaper::new(kind, 1.0, 0.0).unwrap();
            (0..=200)
                .map(|i| s.residual_ratio(1.0 - span + 2.0 * span * i as f64 / 200.0, 0.0))
                .fold(0.0, f64::max)
        };
        let v = 0.05 * (1.0 + 1e-9);
        assert!(band(ShaperKind::Ei2 { tolerance: 0.05 }, 0.3) <= v);
        assert!(band(ShaperKind::Ei { tolerance: 0.05 }, 0.3) > v);
        assert!(band(ShaperKind::Ei3 { tolerance: 0.05 }, 0.42) <= v);
        assert!(band(ShaperKind::Ei2 { tolerance: 0.05 }, 0.42) > v);
        // ZVD is ZV convolved with itself; the convolution of two modes cancels both.
        let twice = zv.convolve(&zv);
        for (a, b) in twice.amplitudes().iter().zip(zvd.amplitudes()) {
            assert!((a - b).abs() < 1e-15);
        }
        let modes = [
            ModeInfo {
                natural: 3.0,
                damping_ratio: 0.01,
            },
            ModeInfo {
                natural: 8.0,
                damping_ratio: 0.02,
            },
        ];
        let both = Shaper::for_modes(ShaperKind::Zv, &modes).unwrap();
        assert_eq!(both.amplitudes().len(), 4);
        for m in modes {
            assert!(both.residual_ratio(m.natural, m.damping_ratio) < 1e-12);
        }
        assert!((zvd.duration() - 2.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn shaped_motion_takes_the_total_time_and_refuses_a_shaper_too_long() {
        let zvd = Shaper::new(ShaperKind::Zvd, 8.0, 0.01).unwrap();
        let m = RigidMotion::new(&[0.0, 1.0], &[2.0, -1.0], 1.0, 7, Some(zvd.clone())).unwrap();
        assert_eq!(m.motors(), Some(2));
        // At rest at the start, at the end exactly at T, and monotone in between for joint 1.
        assert_eq!(m.joint(0, 0.0), [0.0, 0.0, 0.0]);
        let end = m.joint(1, 1.0);
        assert!((end[0] + 1.0).abs() < 1e-15 && end[1].abs() < 1e-15 && end[2].abs() < 1e-12);
        let before = m.joint(0, 1.0 - 1e-3);
        assert!(before[0] < 2.0 && before[1] > 0.0);
        // The breakpoints are where each shifted copy starts and ends.
        assert!(m.breakpoints().iter().any(|&b| (b - 1.0).abs() < 1e-12));
        let e = RigidMotion::new(&[0.0], &[1.0], 0.7, 7, Some(zvd)).unwrap_err();
        assert!(matches!(e, ShapingError::DoesNotFit { .. }), "{e}");
        assert!(
            e.to_string().contains("does not fit in a motion of 0.7 s"),
            "{e}"
        );
        // Bang-coast-bang: 2 rad at 10 rad/s^2 and 3 rad/s ramps for 0.3 s and coasts for
        // 2/3 - 0.3 s; a short move is triangular; each joint ends at its target, at rest.
        let b = RigidMotion::bang_coast_bang(&[0.0, 1.0], &[2.0, 0.0], 10.0, 3.0, None).unwrap();
        let total = 2.0 * 0.3 + (2.0 - 10.0 * 0.09) / 3.0;
        assert!((b.total() - total).abs() < 1e-12, "{}", b.total());
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(
            close(b.joint(0, 0.1), [0.05, 1.0, 10.0]),
            "{:?}",
            b.joint(0, 0.1)
        );
        assert!((b.joint(0, 0.5)[1] - 3.0).abs() < 1e-12 && b.joint(0, 0.5)[2] == 0.0);
        for (j, want) in [(0, 2.0), (1, 0.0)] {
            let [q, qd, _] = b.joint(j, total + 0.1);
            assert!((q - want).abs() < 1e-12 && qd == 0.0);
        }
        let tri = RigidMotion::bang_coast_bang(&[0.0], &[0.4], 10.0, 3.0, None).unwrap();
        assert!((tri.total() - 2.0 * 0.2).abs() < 1e-12);
        assert!((tri.joint(0, 0.2)[1] - 2.0).abs() < 1e-12);
        assert!(RigidMotion::bang_coast_bang(&[0.0], &[0.0], 10.0, 3.0, None).is_err());
        assert_eq!(
            b.joint(0, -0.1),
            [0.0, 0.0, 0.0],
            "at rest before it starts"
        );
        assert!(Shaper::new(ShaperKind::Zv, 1.0, 1.0).is_err());
        assert!(Shaper::new(ShaperKind::Ei { tolerance: 1.5 }, 1.0, 0.0).is_err());
        assert!(Shaper::for_modes(ShaperKind::Zv, &[]).is_err());
    }
}
