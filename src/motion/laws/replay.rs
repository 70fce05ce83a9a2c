//! What replaying a sampled torque profile costs: the residual vibration that linear
//! interpolation between samples adds, computed on the linear tail, and the default sampling
//! rate that follows from it.
//!
//! The balanced tail is a linear system driven by the torque `T_m0` of the last motor alone (the
//! proximal links do not reach it). A profile sampled every `h` and replayed with linear
//! interpolation drives it with `T_h(t)`, the interpolant, instead of `T_m0(t)`; by linearity the
//! vibration the sampling adds is the tail's response to the error `e(t) = T_h(t) - T_m0(t)`
//! alone, started at rest. That response is integrated here as it is: `e` is piecewise smooth
//! between samples, every sample time is a breakpoint, and the state is the error's own (its
//! deflections are state variables, so the tolerance is relative to them, not to the motion's
//! angles). Nothing is approximated but the integration, which is why it agrees with a full
//! nonlinear replay at every rate (docs/results.md, "What a sampled profile leaves"). The
//! classical estimate `h^2 T_m0''/12` (the average of the interpolation error over a step) is
//! only its slow part: for a rest-to-rest law whose torque is smooth at both ends that part
//! cancels at the modes, and what is left is the ripple near each sample, orders of magnitude
//! larger.

use flatarm_core::mass::{LinkMass, mass_properties};
use flatarm_core::poly::apply;
use flatarm_core::tail::TailSymbols;

use super::LawError;
use super::motion::Motion;
use super::tail::tail_symbols;
use crate::FlatRobot;
use crate::motion::simulate::{IntegratorOptions, SimError, integrate};

/// The rates [`default_rate`] chooses from, Hz: the 1-2-5 series from 500 Hz to 100 kHz.
pub const STANDARD_RATES: [f64; 9] = [
    500.0, 1000.0, 2000.0, 5000.0, 10_000.0, 20_000.0, 50_000.0, 100_000.0, 200_000.0,
];

/// The replay residual [`default_rate`] aims below: 0.001 deg, in rad.
pub const REPLAY_THRESHOLD: f64 = 1.0e-3 * std::f64::consts::PI / 180.0;

/// The tail `m0 ..= n` as a linear system, `J_k thdd_k = T_k - T_(k+1)`, with `T_m0` the input,
/// `T_j = -k_j q_j - c_j qd_j` at the passive joints and `T_(n+1) = 0`. Its state is
/// `[th_m0, q_(m0+1)..q_n, thd_m0, qd_(m0+1)..qd_n]`: the passive deflections themselves, so that
/// a small residual is integrated to the tolerance relative to its own size.
struct LinearTail {
    j: Vec<f64>,
    k: Vec<f64>,
    c: Vec<f64>,
}

impl LinearTail {
    fn new(sym: &TailSymbols<f64>) -> Self {
        LinearTail {
            j: sym.j.clone(),
            k: sym.k.clone(),
            c: sym.c.iter().map(|c| c.unwrap_or(0.0)).collect(),
        }
    }

    /// `dy` of the state `y` under the input torque `u`, with `kg th_m0` added to link `m0`'s
    /// torque (the linearised gravity of an unbalanced link 1).
    fn rates(&self, u: f64, kg: f64, y: &[f64], dy: &mut [f64]) {
        let links = self.j.len();
        let (x, xd) = y.split_at(links);
        let torque = |k: usize| -> f64 {
            match k {
                0 => u + kg * x[0],
                k if k == links => 0.0,
                k => -(self.k[k - 1] * x[k] + self.c[k - 1] * xd[k]),
            }
        };
        dy[..links].copy_from_slice(xd);
        let mut previous = 0.0;
        for k in 0..links {
            let thdd = (torque(k) - torque(k + 1)) / self.j[k];
            dy[links + k] = if k == 0 { thdd } else { thdd - previous };
            previous = thdd;
        }
    }

    /// The largest `|q_j|` of the passive joints from `tf` to `tf + window`, starting at rest
    /// under the input `u(t)` (zero from `end` on), with the gravity stiffness `kg(t)` on link
    /// `m0`; `u` may jump at each of `breakpoints`.
    fn residual(
        &self,
        mut drive: Drive<impl FnMut(f64) -> f64>,
        kg: impl Fn(f64) -> f64,
        tf: f64,
        window: f64,
    ) -> Result<f64, SimError> {
        let links = self.j.len();
        let steps = 400;
        let times: Vec<f64> = (0..=steps)
            .map(|i| tf + window * i as f64 / steps as f64)
            .collect();
        let mut worst = 0.0f64;
        let mut stops = core::mem::take(&mut drive.breakpoints);
        stops.push(drive.end);
        // The state is the response itself, so the tolerance is relative to it; the absolute
        // one is set far below the deflection the drive's largest torque would hold statically
        // (`u / k`), so that it only keeps a component crossing zero from stalling the steps.
        let options = IntegratorOptions {
            rtol: 1e-10,
            atol: 1e-13 * drive.peak(&stops) / self.k.iter().fold(f64::INFINITY, |a, &b| a.min(b)),
            ..IntegratorOptions::default()
        };
        integrate(
            |t, y, dy| {
                let ut = if t < drive.end { (drive.u)(t) } else { 0.0 };
                self.rates(ut, kg(t), y, dy);
                Ok(())
            },
            0.0,
            &vec![0.0; 2 * links],
            &times,
            &stops,
            &options,
            |_, y| {
                for q in &y[1..links] {
                    worst = worst.max(q.abs());
                }
            },
        )?;
        Ok(worst)
    }
}

/// An input torque of the linear tail: `u(t)` up to `end`, zero after, smooth between
/// `breakpoints`.
struct Drive<U> {
    u: U,
    end: f64,
    breakpoints: Vec<f64>,
}

impl<U: FnMut(f64) -> f64> Drive<U> {
    /// The largest `|u|` at the middle of each interval between `stops` (where an
    /// interpolation's error peaks) and at 64 even times, N m; a small positive floor for a drive
    /// that is zero.
    fn peak(&mut self, stops: &[f64]) -> f64 {
        let mut peak = f64::MIN_POSITIVE;
        let mut previous = 0.0;
        for &t in stops.iter().filter(|&&t| t > 0.0 && t <= self.end) {
            peak = peak.max((self.u)(0.5 * (previous + t)).abs());
            previous = t;
        }
        for i in 0..64 {
            peak = peak.max((self.u)(self.end * (i as f64 + 0.5) / 64.0).abs());
        }
        if peak.is_finite() {
            peak
        } else {
            f64::MIN_POSITIVE
        }
    }
}

/// How long to watch the linear tail after `t_f`: two periods of its slowest torque-mode
/// oscillation (its free response peaks within the first), at least 0.1 s.
fn watch(sym: &TailSymbols<f64>) -> Result<f64, LawError> {
    let modes = super::modes::modes_of(sym, flatarm_core::Mode::Torque)?;
    let slowest = modes
        .iter()
        .map(|m| m.natural)
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    Ok(if slowest.is_finite() {
        (2.0 * std::f64::consts::TAU / slowest).max(0.1)
    } else {
        0.1
    })
}

/// When the last motor carries an unbalanced link 1 in a vertical
/// plane, link 1's gravity stiffness `g S_1 cos(th_1(t))` on the error (linearised about the
/// plan: a pendulum that the open-loop torque does not hold).
fn gravity_stiffness<'a, R: FlatRobot + ?Sized>(
    motion: &'a Motion<'_, R>,
) -> impl Fn(f64) -> f64 + 'a {
    let spec = motion.robot().spec();
    let tail = motion.tail_law();
    let plan = motion.plan();
    let g_s1 = if spec.gravity != 0.0 && plan.motors() == 1 {
        let mut props = vec![LinkMass::default(); spec.dof()];
        mass_properties(spec.links, &mut props);
        spec.gravity * props[0].static_moment
    } else {
        0.0
    };
    let theta0 = tail.angles.first();
    move |t: f64| match theta0 {
        Some(a) if g_s1 != 0.0 => g_s1 * apply(a, &plan.y1_at(t, tail.derivatives), 0).sin(),
        _ => 0.0,
    }
}

/// The residual vibration (rad, largest `|q_j|` of the passive joints after `t_f`) that replaying
/// `motion`'s torques sampled at `rate_hz` (as [`Motion::sample`] samples them) with linear
/// interpolation adds to the motion's own: the linear tail's response to the interpolation's
/// error (see the module's documentation).
///
/// # Errors
/// [`LawError::BadRate`] for a rate that is not positive and finite, the errors of
/// [`Motion::sample`] and [`super::tail_symbols`], and [`LawError::Tail`] if the linear tail
/// cannot be integrated.
pub fn replay_residual<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    rate_hz: f64,
) -> Result<f64, LawError> {
    let sym = tail_symbols(&motion.robot().spec())?;
    let profile = motion.sample(rate_hz)?;
    let last = motion.plan().motors() - 1;
    let samples: Vec<f64> = profile.tau.iter().map(|row| row[last]).collect();
    let dt = profile.dt;
    let end = profile.t.last().copied().unwrap_or(0.0);
    let mut tau = vec![0.0; motion.plan().motors()];
    let error = move |t: f64| {
        // The interpolant between the samples around t, less the torque it samples.
        let s = (t / dt).clamp(0.0, (samples.len() - 1) as f64);
        let i = (s.floor() as usize).min(samples.len().saturating_sub(2));
        let f = s - i as f64;
        let interpolated = match samples.get(i + 1) {
            Some(next) => samples[i] + f * (next - samples[i]),
            None => samples[i],
        };
        if motion.motor_torques(t, &mut tau).is_err() {
            return f64::NAN;
        }
        interpolated - tau[last]
    };
    let drive = Drive {
        u: error,
        end,
        breakpoints: profile.t.clone(),
    };
    LinearTail::new(&sym)
        .residual(
            drive,
            gravity_stiffness(motion),
            motion.end_time(),
            watch(&sym)?,
        )
        .map_err(LawError::Tail)
}

/// The residual vibration (rad) that `motion`'s continuous torques leave on the nominal arm:
/// the linear tail driven by the law's tail torque. Zero to rounding for the laws on the damped
/// flat output; the truncation's effect for the paper's laws.
///
/// # Errors
/// The errors of [`super::tail_symbols`], and [`LawError::Tail`] if the linear tail cannot be
/// integrated.
pub fn law_residual<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Result<f64, LawError> {
    if motion.coulomb_tail().is_some() {
        // Rest-to-rest by construction on the tail with its Coulomb friction, which the linear
        // model does not have (docs/physics.md, "Coulomb friction at the passive joint").
        return Ok(0.0);
    }
    let sym = tail_symbols(&motion.robot().spec())?;
    let tail = motion.tail_law();
    let plan = motion.plan();
    let drive = Drive {
        u: |t: f64| apply(&tail.torque, &plan.y1_at(t, tail.derivatives), 0),
        end: motion.end_time(),
        breakpoints: Vec::new(),
    };
    LinearTail::new(&sym)
        .residual(drive, |_| 0.0, motion.end_time(), watch(&sym)?)
        .map_err(LawError::Tail)
}

/// The sampling rate [`default_rate`] chose, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateChoice {
    /// The rate, Hz.
    pub rate: f64,
    /// The estimated replay residual at that rate, rad ([`replay_residual`]).
    pub replay_residual: f64,
    /// Whether it is below [`REPLAY_THRESHOLD`] (false only when even the highest standard rate
    /// is not enough; the highest is then chosen).
    pub below_threshold: bool,
}

/// The lowest of [`STANDARD_RATES`] whose estimated replay residual ([`replay_residual`]) is
/// below [`REPLAY_THRESHOLD`] (0.001 deg); the highest if none is.
///
/// # Errors
/// As [`replay_residual`].
pub fn default_rate<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Result<RateChoice, LawError> {
    let mut residual = f64::NAN;
    // Lowest first: the cost of each rate grows with it, and the search stops at the first.
    for &rate in &STANDARD_RATES {
        residual = replay_residual(motion, rate)?;
        if residual < REPLAY_THRESHOLD {
            return Ok(RateChoice {
                rate,
                replay_residual: residual,
                below_threshold: true,
            });
        }
    }
    Ok(RateChoice {
        rate: STANDARD_RATES[STANDARD_RATES.len() - 1],
        replay_residual: residual,
        below_threshold: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_tail_of_one_joint_is_the_two_mass_oscillator() {
        // The 2-DOF's tail at one state, against the hand-written equations in absolute angles
        // (th_1 = 0.1, th_2 = th_1 + q = 0.4, rates -0.2 and -0.2 + 0.7).
        let tail = LinearTail {
            j: vec![4e-4, 3.5e-5],
            k: vec![2.6e-3],
            c: vec![1.87e-5],
        };
        let y = [0.1, 0.3, -0.2, 0.7];
        let mut dy = [0.0; 4];
        tail.rates(0.01, 0.0, &y, &mut dy);
        let t2 = -(2.6e-3 * 0.3 + 1.87e-5 * 0.7);
        let (thdd1, thdd2) = ((0.01 - t2) / 4e-4, t2 / 3.5e-5);
        assert_eq!(dy[..2], [-0.2, 0.7]);
        assert!((dy[2] - thdd1).abs() < 1e-12);
        assert!((dy[3] - (thdd2 - thdd1)).abs() < 1e-9);
        // A constant torque for 0.2 s, then free: the relative angle's largest swing is bounded
        // by twice its static deflection under the same acceleration.
        let u = 1e-3;
        let drive = Drive {
            u: |_| u,
            end: 0.2,
            breakpoints: Vec::new(),
        };
        let r = tail.residual(drive, |_| 0.0, 0.2, 2.0).unwrap();
        let accel = u / (4e-4 + 3.5e-5);
        let static_q = 3.5e-5 * accel / 2.6e-3;
        assert!(
            r > 0.1 * static_q && r <= 2.0 * static_q * 1.0001,
            "{r} vs {static_q}"
        );
    }
}
