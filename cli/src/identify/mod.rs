//! Identification of a passive joint's spring and damper from a free decay of its angle with the
//! motors held still (`flatarm identify`).
//!
//! With the motors locked, the passive joint `j` carries links `j ..= n`. For the last joint of a
//! one-spring tail (the paper's arms) that is link `n` alone, and the decay is one damped mode,
//! `J_n qdd + c qd + k q = 0` (`D_P` of docs/physics.md, "Actuation modes"): `w_n^2 = k / J_n`, `2
//! zeta w_n = c / J_n`. With several passive joints the free decay mixes their modes; flatarm then
//! supports joint `j` with every other passive joint clamped, so that links `j ..= n` turn as one
//! body about joint `j` with inertia `J_j + ... + J_n` (the tail is balanced, so no cross terms).
//!
//! The decay `q(t) = e^(-sigma t) (a cos w_d t + b sin w_d t) + offset + drift t` is fitted by
//! Levenberg-Marquardt (`fit`); then `w_n^2 = w_d^2 + sigma^2`, `k = J w_n^2`, `c = 2 sigma J`,
//! with standard deviations from the fit's covariance (residual variance times `(J^T J)^-1`).

mod decay;
mod fit;
mod judge;
mod yaml;

pub use decay::{Decay, read_decay};
pub use fit::{DecayFit, MIN_PERIODS, MIN_SAMPLES, fit_decay};
pub use judge::{FileValues, Verdict, judge};
pub use yaml::set_passive_joint;

use flatarm::Spec;

/// Why a decay could not give `k` and `c`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// The file is not a `t,q` CSV.
    #[error("{0}")]
    Csv(String),
    /// Too few samples.
    #[error("{found} samples: a decay needs at least {MIN_SAMPLES} (and {MIN_PERIODS} periods)")]
    TooShort {
        /// Samples given.
        found: usize,
    },
    /// The sample times are not uniform.
    #[error(
        "the samples are not uniform in time: step {step:e} s at t = {t} s against a mean of \
         {mean:e} s (more than 1 % apart); resample the record at a constant rate"
    )]
    NonUniform {
        /// The odd step, s.
        step: f64,
        /// Where, s.
        t: f64,
        /// The mean step, s.
        mean: f64,
    },
    /// Fewer periods than [`MIN_PERIODS`].
    #[error(
        "the record shows {periods:.1} periods of oscillation: at least {MIN_PERIODS} are needed to \
         fit the frequency and the decay; record longer (or deflect the joint further)"
    )]
    TooFewPeriods {
        /// Periods seen.
        periods: f64,
    },
    /// Levenberg-Marquardt did not converge.
    #[error("the damped-sinusoid fit did not converge ({0}); is the record a free decay?")]
    FitFailed(String),
    /// The joint cannot be identified.
    #[error("{0}")]
    Joint(String),
}

/// What a decay says about a passive joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Identified {
    /// The joint, 1-based.
    pub joint: usize,
    /// The inertia the joint turns, kg m^2.
    pub inertia: f64,
    /// `k`, N m/rad, and its standard deviation.
    pub stiffness: (f64, f64),
    /// `c`, N m s/rad, and its standard deviation.
    pub damping: (f64, f64),
    /// The fit.
    pub fit: DecayFit,
    /// What the fit says about itself, and about the robot file's values.
    pub verdict: Verdict,
}

/// The inertia passive joint `joint` (1-based) turns with the motors held and the other passive
/// joints clamped: `J_j + ... + J_n` (see the module docs).
///
/// # Errors
/// [`IdentifyError::Joint`] if `joint` is not a passive joint.
pub fn joint_inertia(spec: &Spec, joint: usize) -> Result<f64, IdentifyError> {
    let (n, m) = (spec.dof(), spec.motors());
    if !(m + 1..=n).contains(&joint) {
        return Err(IdentifyError::Joint(format!(
            "joint {joint} is not a passive joint of {}: its passive joints are {}..={n}",
            spec.name,
            m + 1
        )));
    }
    let mut props = vec![flatarm::mass::LinkMass::of(&spec.links[0], 0.0); n];
    flatarm::mass::mass_properties(spec.links, &mut props);
    let j: Vec<f64> = props.iter().map(|p| p.inertia).collect();
    Ok(flatarm::mass::tail_inertia(&j, joint - 1))
}

/// `k` and `c` of passive joint `joint` from a decay of its angle.
///
/// # Errors
/// As [`joint_inertia`] and [`fit_decay`].
pub fn identify(spec: &Spec, joint: usize, decay: &Decay) -> Result<Identified, IdentifyError> {
    let inertia = joint_inertia(spec, joint)?;
    let fit = fit_decay(decay)?;
    let (s, w) = (fit.sigma, fit.omega_d);
    let k = inertia * (w * w + s * s);
    let c = 2.0 * s * inertia;
    // Gradients of k and c in (sigma, w_d), through the covariance of those two.
    let [[vss, vsw], [_, vww]] = fit.cov_sigma_omega;
    let (gs, gw) = (2.0 * inertia * s, 2.0 * inertia * w);
    let var_k = gs * gs * vss + 2.0 * gs * gw * vsw + gw * gw * vww;
    let var_c = 4.0 * inertia * inertia * vss;
    let was = spec.passive[joint - spec.motors() - 1];
    let file = FileValues {
        stiffness: was.stiffness,
        damping: was.damping,
        inertia,
    };
    let verdict = judge(&fit, decay.step(), (k, c), file);
    Ok(Identified {
        joint,
        inertia,
        stiffness: (k, var_k.max(0.0).sqrt()),
        damping: (c, var_c.max(0.0).sqrt()),
        fit,
        verdict,
    })
}

#[cfg(test)]
mod tests;
