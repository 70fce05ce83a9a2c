//! A motion's profile as a motor drive replays it: its torques sampled at a rate (as `flatarm
//! plan` writes them), linearly interpolated, through the numeric Newton-Euler model of the
//! description (not the code that produced them), beside what [`super::replay_residual`] computes
//! the sampling adds. After the last sample its torque holds, which keeps an arm in a vertical
//! plane up.

use super::{LawError, Motion};
use crate::FlatRobot;
use crate::experiments::metrics::{self, MetricsError};
use crate::model::newton_euler::{ReferenceError, ReferenceRobot};
use crate::motion::simulate::{AfterEnd, SampledProfile, SimError, SimOptions, simulate};

/// One motion, sampled and replayed.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledReplay {
    /// The rate, Hz.
    pub rate: f64,
    /// Largest peak-to-peak of the passive joints after `t_f`, rad.
    pub peak_to_peak: f64,
    /// Largest `|q_j|` of the passive joints after `t_f`, rad.
    pub max: f64,
    /// What the sampling adds, computed on the linear tail, rad ([`super::replay_residual`]).
    pub computed: f64,
    /// Peak `|tau|` over the motors and samples, N m.
    pub peak_torque: f64,
}

/// Why a replay could not run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Sampling the motion, or the linear tail's computation, failed.
    #[error(transparent)]
    Law(#[from] LawError),
    /// The description has no Newton-Euler model.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    /// The replay's simulation failed.
    #[error("the replay's simulation: {0}")]
    Simulation(#[from] SimError),
    /// The residual could not be measured.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
}

/// Replays `motion` sampled at `rate` Hz on the Newton-Euler model, watching `window` seconds
/// after the profile ends.
///
/// # Errors
/// See [`ReplayError`].
pub fn replay_sampled<R: FlatRobot + ?Sized>(
    motion: &Motion<'_, R>,
    rate: f64,
    window: f64,
) -> Result<SampledReplay, ReplayError> {
    let spec = motion.robot().spec();
    let profile = motion.sample(rate)?;
    let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold)?;
    let truth = ReferenceRobot::new(&spec)?;
    let (n, p) = (spec.dof(), spec.passive_count());
    let t_end = input.end_time() + window;
    let start = motion.plan().start();
    let traj = simulate(
        &truth,
        &input,
        start,
        &vec![0.0; n],
        t_end,
        &SimOptions::default(),
    )?;
    let t = traj.times();
    let joints: Vec<Vec<f64>> = (n - p..n).map(|j| traj.joint(j)).collect();
    let r = metrics::worst_residual(
        &t,
        joints.iter().map(|q| (&q[..], 0.0)),
        motion.end_time(),
        t_end,
    )?;
    let peak_torque = profile
        .tau
        .iter()
        .flatten()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    Ok(SampledReplay {
        rate,
        peak_to_peak: r.peak_to_peak,
        max: r.max_deviation,
        computed: super::replay_residual(motion, rate)?,
        peak_torque,
    })
}
