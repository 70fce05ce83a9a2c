//! The shortest motion time within the motor limits: bracket by doubling or halving, then bisect
//! (geometrically) on feasibility.

use super::{Binding, LimitError, Usage, validate};
use crate::FlatRobot;
use crate::motion::laws::{LawError, Motion};
use crate::motion::plan::MIN_DURATION;
use flatarm_core::spec::MotorLimit;

/// Longest motion time the search tries, s (the longest a plan accepts): a motion that exceeds
/// a limit even this slowly is held back by a static load (gravity), not by its speed.
pub const MAX_SEARCH_TIME: f64 = crate::motion::plan::MAX_DURATION;

/// The search stops when the bracket `[lo, hi]` has `hi / lo - 1` below this (0.01 %, well
/// inside the 0.1 % asked of it); the time returned is `hi`, which is feasible.
pub const TIME_TOLERANCE: f64 = 1e-4;

/// The shortest motion found.
#[derive(Clone, Debug, PartialEq)]
pub struct MinTime {
    /// The motion time, s (feasible; the infeasible side of the bracket is within
    /// [`TIME_TOLERANCE`] of it).
    pub tf: f64,
    /// The limit that sets it (the closest to its limit at `tf`).
    pub binding: Binding,
    /// Every motor's peaks at `tf`.
    pub usage: Usage,
    /// How many motion times were evaluated.
    pub evaluations: usize,
}

/// The shortest `t_f` for which `motion_at(t_f)` keeps every motor within `limits` over the whole
/// motion, starting the bracket at `guess` (s; any positive time, e.g. the time asked for).
///
/// # Errors
/// [`LimitError::NoLimits`] if no motor has a limit, [`LimitError::Infeasible`] if even
/// [`MAX_SEARCH_TIME`] exceeds one, the errors of [`validate`], and those of `motion_at`.
pub fn min_time<'r, R, F>(
    mut motion_at: F,
    limits: &[MotorLimit],
    guess: f64,
) -> Result<MinTime, LimitError>
where
    R: FlatRobot + ?Sized + 'r,
    F: FnMut(f64) -> Result<Motion<'r, R>, LawError>,
{
    let mut evaluations = 0;
    let mut eval = |tf: f64| -> Result<(Usage, Binding), LimitError> {
        evaluations += 1;
        let motion = motion_at(tf)?;
        if !validate(limits, motion.plan().motors())? {
            return Err(LimitError::NoLimits);
        }
        let usage = Usage::of(&motion)?;
        let binding = usage.binding(limits).ok_or(LimitError::NoLimits)?;
        Ok((usage, binding))
    };
    let feasible = |b: &Binding| b.ratio() <= 1.0;
    let guess = if guess.is_finite() { guess } else { 1.0 };
    let t = guess.clamp(MIN_DURATION, MAX_SEARCH_TIME);
    let first = eval(t)?;
    let (mut lo, mut hi, mut best) = if feasible(&first.1) {
        let mut hi = (t, first);
        loop {
            let lo = (hi.0 / 2.0).max(MIN_DURATION);
            if lo == hi.0 {
                // Feasible at the shortest time flatarm plans.
                break (lo, hi.0, hi.1);
            }
            let at = eval(lo)?;
            if !feasible(&at.1) {
                break (lo, hi.0, hi.1);
            }
            hi = (lo, at);
        }
    } else {
        let mut lo = (t, first);
        loop {
            if lo.0 >= MAX_SEARCH_TIME {
                return Err(LimitError::Infeasible(lo.1.1));
            }
            let hi = (lo.0 * 2.0).min(MAX_SEARCH_TIME);
            let at = eval(hi)?;
            if feasible(&at.1) {
                break (lo.0, hi, at);
            }
            lo = (hi, at);
        }
    };
    while hi / lo - 1.0 > TIME_TOLERANCE {
        let mid = (lo * hi).sqrt();
        let at = eval(mid)?;
        if feasible(&at.1) {
            hi = mid;
            best = at;
        } else {
            lo = mid;
        }
    }
    Ok(MinTime {
        tf: hi,
        binding: best.1,
        usage: best.0,
        evaluations,
    })
}
