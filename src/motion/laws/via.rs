//! Via points under the laws on the damped flat output: their planned signal `z` is not
//! `y1 = th_n` (for the exact law `th_n = z + (c/k) z'` up to scale), so a pass-through plan whose
//! `z` passed the via angles would miss them wherever `z' != 0`. The map from `z`'s values at the
//! via points to `th_n` there is affine (the tail relations are linear), so one linear solve gives
//! the values of `z` that put `th_n` exactly on the via points.

use nalgebra::{DMatrix, DVector};

use super::{LawError, Motion};
use crate::FlatRobot;
use crate::motion::plan::Plan;
use flatarm_core::Law;

/// `th_n = q_1 + ... + q_n` at each via point's time, as the law plans it.
fn th_n_at_via<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>) -> Vec<f64> {
    motion
        .plan()
        .waypoints()
        .iter()
        .map(|w| motion.joint_state(w.time).q.iter().sum())
        .collect()
}

/// The motion of `robot` along `plan` under `law` ([`Motion::new`]), with the planned flat
/// output's values at the via points chosen so that `y1 = th_n` passes every via point: the
/// via point's `q_1 + ... + q_n`. Without via points, or for the paper's laws (which plan `y1`
/// itself), it is [`Motion::new`].
///
/// # Errors
/// As [`Motion::new`]; [`LawError::NonFinite`] if the correction cannot be solved.
pub fn through_via<'r, R: FlatRobot + ?Sized>(
    robot: &'r R,
    plan: Plan,
    law: Law,
) -> Result<Motion<'r, R>, LawError> {
    let k = plan.waypoints().len();
    if k == 0 || law.plans_y1() {
        return Motion::new(robot, plan, law);
    }
    let targets: Vec<f64> = plan
        .waypoints()
        .iter()
        .map(|w| w.angles.iter().sum())
        .collect();
    let base = Motion::new(robot, plan.with_y1_via(&targets)?, law)?;
    let at_base = th_n_at_via(&base);
    // Column l: how th_n at every via point moves per radian of z at via point l.
    let mut g = DMatrix::<f64>::zeros(k, k);
    for l in 0..k {
        let mut z = targets.clone();
        z[l] += 1.0;
        let moved = th_n_at_via(&Motion::new(robot, plan.with_y1_via(&z)?, law)?);
        for m in 0..k {
            g[(m, l)] = moved[m] - at_base[m];
        }
    }
    let miss = DVector::from_iterator(k, (0..k).map(|m| targets[m] - at_base[m]));
    let dz = g
        .lu()
        .solve(&miss)
        .filter(|d| d.iter().all(|v| v.is_finite()))
        .ok_or(LawError::NonFinite { t: plan.duration() })?;
    let z: Vec<f64> = targets.iter().zip(dz.iter()).map(|(t, d)| t + d).collect();
    Motion::new(robot, plan.with_y1_via(&z)?, law)
}
