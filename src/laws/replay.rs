//! What replaying a sampled torque profile costs: the residual vibration that linear
//! interpolation between samples adds, estimated from the torque's curvature, and the default
//! sampling rate that follows from it.
//!
//! Between samples `h` apart, linear interpolation of a smooth torque `tau` is off by
//! `-(t - t_i)(t_(i+1) - t) tau''(t) / 2`, whose average over a step is `-h^2 tau''(t) / 12`: a
//! slow error that the tail responds to like to any torque (the remaining ripple has the
//! sampling frequency, far above the tail's modes, and is filtered out). The balanced tail is a
//! linear system driven by the torque `T_m0` of the last motor alone (the proximal links do not
//! reach it), so the residual that the interpolation adds is that of the linear tail driven by
//! `h^2 T_m0''(t) / 12`: `C h^2`, with `C` from one integration of the linear tail.

use flatarm_core::mass::{LinkMass, mass_properties};
use flatarm_core::poly::apply;
use flatarm_core::tail::TailSymbols;

use super::LawError;
use super::motion::Motion;
use super::tail::tail_symbols;
use crate::FlatRobot;
use crate::simulate::{IntegratorOptions, SimError, integrate};

/// The rates [`default_rate`] chooses from, Hz: the 1-2-5 series from 500 Hz to 100 kHz.
pub const STANDARD_RATES: [f64; 9] = [
    500.0, 1000.0, 2000.0, 5000.0, 10_000.0, 20_000.0, 50_000.0, 100_000.0, 200_000.0,
];

/// The replay residual [`default_rate`] aims below: 0.001 deg, in rad.
pub const REPLAY_THRESHOLD: f64 = 1.0e-3 * std::f64::consts::PI / 180.0;

/// The tail `m0 ..= n` as a linear system in absolute angles, `J_k thdd_k = T_k - T_(k+1)`, with
/// `T_m0` the input, `T_j = -k_j q_j - c_j qd_j` at the passive joints and `T_(n+1) = 0`.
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

    /// `dy` of the state `y = [th_m0..th_n, thd_m0..thd_n]` under the input torque `u`, with
    /// `kg th_m0` added to link `m0`'s torque (the linearised gravity of an unbalanced link 1).
    fn rates(&self, u: f64, kg: f64, y: &[f64], dy: &mut [f64]) {
        let links = self.j.len();
        let (th, thd) = y.split_at(links);
        let torque = |k: usize| -> f64 {
            match k {
                0 => u + kg * th[0],
                k if k == links => 0.0,
                k => -(self.k[k - 1] * (th[k] - th[k - 1]) + self.c[k - 1] * (thd[k] - thd[k - 1])),
            }
        };
        dy[..links].copy_from_slice(thd);
        for k in 0..links {
            dy[links + k] = (torque(k) - torque(k + 1)) / self.j[k];
        }
    }

    /// The largest `|q_j|` of the passive joints from `tf` to `tf + window`, starting at rest
    /// under the input `u(t)` on `[0, tf]` (zero after), with the gravity stiffness `kg(t)` on
    /// link `m0`.
    fn residual(
        &self,
        u: impl Fn(f64) -> f64,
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
        let options = IntegratorOptions {
            rtol: 1e-9,
            atol: 1e-15,
            ..IntegratorOptions::default()
        };
        integrate(
            |t, y, dy| {
                let ut = if t < tf { u(t) } else { 0.0 };
                self.rates(ut, kg(t), y, dy);
                Ok(())
            },
            0.0,
            &vec![0.0; 2 * links],
            &times,
            &[tf],
            &options,
            |_, y| {
                for w in y[..links].windows(2) {
                    worst = worst.max((w[1] - w[0]).abs());
                }
            },
        )?;
        Ok(worst)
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

/// The replay estimate of a motion: `C` in `residual = C h^2`.
///
/// The drive is the curvature of the last motor's whole torque: the tail torque `T_m0` (from its
/// polynomial) plus, when that motor carries an unbalanced link 1 in a vertical plane, the
/// gravity term `g S_1 cos(th_1)` it also applies (by central differences of the motion's torque
/// minus `T_m0`). Link 1's gravity then also acts on the error, linearised about the plan:
/// `+g S_1 sin(th_1(t)) dth_1`, a pendulum that the open-loop torque does not hold.
fn curvature_gain<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Result<f64, LawError> {
    let spec = motion.robot().spec();
    let sym = tail_symbols(&spec)?;
    let tail = motion.tail_law();
    let plan = motion.plan();
    let d = tail.derivatives + 2;
    let tf = motion.end_time();
    let last = plan.motors() - 1;
    let g_s1 = if spec.gravity != 0.0 && plan.motors() == 1 {
        let mut props = vec![LinkMass::default(); spec.dof()];
        mass_properties(spec.links, &mut props);
        spec.gravity * props[0].static_moment
    } else {
        0.0
    };
    let rest = |t: f64| {
        let z = plan.y1_at(t, tail.derivatives);
        motion.torques(t)[last] - apply(&tail.torque, &z, 0)
    };
    let h = 1e-4 * tf;
    let drive = |t: f64| {
        let mut c = apply(&tail.torque, &plan.y1_at(t, d), 2);
        if g_s1 != 0.0 {
            c += (rest(t + h) - 2.0 * rest(t) + rest(t - h)) / (h * h);
        }
        c / 12.0
    };
    let theta0 = tail.angles.first();
    let kg = |t: f64| match theta0 {
        Some(a) if g_s1 != 0.0 => g_s1 * apply(a, &plan.y1_at(t, tail.derivatives), 0).sin(),
        _ => 0.0,
    };
    LinearTail::new(&sym)
        .residual(drive, kg, tf, watch(&sym)?)
        .map_err(LawError::Tail)
}

/// The residual vibration (rad, largest `|q_j|` of the passive joints after `t_f`) that replaying
/// `motion`'s torques sampled at `rate_hz` with linear interpolation adds to the motion's own,
/// estimated from the curvature of the tail torque (see the module's documentation).
///
/// # Errors
/// [`LawError::BadRate`] for a rate that is not positive and finite, the errors of
/// [`super::tail_symbols`], and [`LawError::Tail`] if the linear tail cannot be integrated.
pub fn replay_residual<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    rate_hz: f64,
) -> Result<f64, LawError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(LawError::BadRate { rate: rate_hz });
    }
    Ok(curvature_gain(motion)? / (rate_hz * rate_hz))
}

/// The residual vibration (rad) that `motion`'s continuous torques leave on the nominal arm:
/// the linear tail driven by the law's tail torque. Zero to rounding for the laws on the damped
/// flat output; the truncation's effect for the paper's laws.
///
/// # Errors
/// As [`replay_residual`].
pub fn law_residual<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Result<f64, LawError> {
    let sym = tail_symbols(&motion.robot().spec())?;
    let tail = motion.tail_law();
    let plan = motion.plan();
    let drive = |t: f64| apply(&tail.torque, &plan.y1_at(t, tail.derivatives), 0);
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
    let gain = curvature_gain(motion)?;
    let at = |rate: f64| gain / (rate * rate);
    let last = STANDARD_RATES[STANDARD_RATES.len() - 1];
    let choice = STANDARD_RATES
        .iter()
        .copied()
        .find(|&r| at(r) < REPLAY_THRESHOLD)
        .map_or(
            RateChoice {
                rate: last,
                replay_residual: at(last),
                below_threshold: false,
            },
            |rate| RateChoice {
                rate,
                replay_residual: at(rate),
                below_threshold: true,
            },
        );
    Ok(choice)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_tail_of_one_joint_is_the_two_mass_oscillator() {
        // Free response from q = 1e-3 on the 2-DOF's tail: the passive joint oscillates at
        // w = sqrt(k (J1 + J2) / (J1 J2)) (paper eq. 19); check dy against the hand-written
        // equations at one state.
        let tail = LinearTail {
            j: vec![4e-4, 3.5e-5],
            k: vec![2.6e-3],
            c: vec![1.87e-5],
        };
        let y = [0.1, 0.3, -0.2, 0.5];
        let mut dy = [0.0; 4];
        tail.rates(0.01, 0.0, &y, &mut dy);
        let t2 = -(2.6e-3 * 0.2 + 1.87e-5 * 0.7);
        assert_eq!(dy[..2], [-0.2, 0.5]);
        assert!((dy[2] - (0.01 - t2) / 4e-4).abs() < 1e-12);
        assert!((dy[3] - t2 / 3.5e-5).abs() < 1e-12);
        // A constant torque for 0.2 s, then free: the relative angle's largest swing is bounded
        // by twice its static deflection under the same acceleration.
        let u = 1e-3;
        let r = tail.residual(|_| u, |_| 0.0, 0.2, 2.0).unwrap();
        let accel = u / (4e-4 + 3.5e-5);
        let static_q = 3.5e-5 * accel / 2.6e-3;
        assert!(
            r > 0.1 * static_q && r <= 2.0 * static_q * 1.0001,
            "{r} vs {static_q}"
        );
    }
}
