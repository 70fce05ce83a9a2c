//! Online replanning from any state: new targets mid-motion, stops without ringing, and the
//! replans of a feedback loop (docs/online.md).
//!
//! A replan is two steps (docs/physics.md, "From a measured state to the flat outputs"):
//!
//! 1. the measured state (angles, velocities, the torques applied now) mapped to the flat
//!    outputs' derivatives, by the robot's generated straight-line code
//!    ([`FlatRobot::law_flat_from_state`], [`FlatRobot::proximal_from_state`]);
//! 2. one polynomial per flat output from those derivatives to the target at rest, from a basis
//!    precomputed in normalised time ([`Online::new`]): a handful of multiply-adds per output.
//!
//! The new plan continues the state and the torque without a jump, and its torques end at rest
//! at the new `t_f` exactly as a plan from rest does: no residual on the model. Derivatives that
//! the state does not determine (above the law's, and a robust law's pre-filter state) start at
//! zero ([`Start::State`]) or are taken from the plan being followed ([`Start::Measured`]).
//!
//! Everything here is `no_std` and allocation-free: the planner is fixed-size
//! ([`Online<R, N, M>`] for `N` joints and `M` motors), its arrays bounded by [`MAX_DEGREE`].
//! [`Online::replan_min_time`] and [`Online::stop`] search the shortest time within the motor
//! limits and the springs' ranges ([`Online::set_max_deflection`]) at their true extrema (a
//! grid of [`GRID`] intervals brackets every local maximum, Brent's method refines it, as
//! `flatarm::motion::limits` does for planned motions).

// The kernels index fixed-size arrays as the equations do (joint k, derivative i), and the
// negated comparisons are NaN guards that must fail on NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

#[doc(hidden)]
mod grid_basis;
mod hermite;
#[cfg(feature = "std")]
pub mod run;
mod screen;
mod search;
mod segment;
mod simplex;
#[cfg(test)]
mod tests;

use crate::FlatRobot;
use core::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use flatarm_core::{Law, MotorLimit};
use hermite::{Basis, FreeStop};
use segment::{Segment, Table};

pub use screen::SCREEN_POINTS;
use search::Look;
pub use search::{GRID, Peak, SCAN_FROM, SCAN_POINTS, SCAN_TO, TIME_TOLERANCE, Usage};
pub use simplex::SIMPLEX_EVALUATIONS;

/// The first guesses' slots: a search to a target, and a stop.
const MOVE: usize = 0;
const STOP: usize = 1;

/// Highest polynomial degree the planner takes (the planner's `plan::MAX_DEGREE`).
pub const MAX_DEGREE: usize = 25;

/// Coefficients of a polynomial of [`MAX_DEGREE`].
const CAP: usize = MAX_DEGREE + 1;
/// `r + 1` for the highest degree `2r + 1`.
const RCAP: usize = MAX_DEGREE.div_ceil(2);

/// Largest joint angle a state or target may have, rad: 100 turns (`plan::MAX_ANGLE`).
pub const MAX_ANGLE: f64 = 200.0 * core::f64::consts::PI;

/// Largest passive deflection a state may have, rad: one full turn. No spring joint turns that
/// far; a state beyond it is outside the model's range (a spring that slipped, an encoder that
/// lost count), and gets [`OnlineError::OutOfRange`].
pub const MAX_DEFLECTION: f64 = 2.0 * core::f64::consts::PI;

/// Largest joint speed a state may have, rad/s.
pub const MAX_SPEED: f64 = 1.0e4;

/// Shortest motion a replan makes, s (`plan::MIN_DURATION`).
pub const MIN_DURATION: f64 = 1e-3;

/// Longest motion a replan makes, s (`plan::MAX_DURATION`).
pub const MAX_DURATION: f64 = 1000.0;

/// The shares of the measured state's torque that [`Online::replan_min_time`] and
/// [`Online::stop`] step to when no motion continuing that torque stays within the limits: the
/// first, then the torques that hold the motor joints' speeds, then the second. (A step to zero
/// torque, once between them, found a motion for 34 of the 9,196 searches on the benchmark's
/// first 32,768 states of each arm and kind that tried it, at a cost of about 5,100 probes.)
pub const TORQUE_STEPS: [f64; 2] = [0.5, -0.5];

/// For a stop that no torque step, no stop of least bending, no chosen end ([`STOP_LEADS`]) and
/// no torques at the limits bring within the limits, where one joint is passive: the first
/// derivative of the planned signal that the state leaves free (degree above the law's least)
/// set as a free swing's, `y^(d+1) = -c (k / J) y^(d-1)` with the spring's `k` and the last
/// link's inertia `J`, for each of these `c` in turn (the state's own torque kept). On the
/// benchmark's walks the stops that a free derivative found had `c` from 0.3 to 30; tried
/// before [`FREE_STEPS`], this family took the calls of over 100 probes from 107 to 24 on 2.6
/// million, the most probes from 773 to 232, and 95 of the 138 times it changed came out
/// shorter (down to 0.67), 43 longer (up to 1.09).
pub const SWING_STEPS: [f64; 7] = [4.0, 2.0, 8.0, 1.0, 16.0, 0.5, 32.0];

/// For a stop that no torque step, no stop of least bending, no chosen end ([`STOP_LEADS`]) and
/// no swing ([`SWING_STEPS`]) brings within the limits:
/// the first derivative of the planned signal that the state leaves free (degree above the
/// law's least), set in turn to the state's highest derivative (its size) times each of these,
/// 1/s (the state's own torque kept), each sign against the derivative two orders below the
/// free one first. In the order that rescued the most stops of the random walk of the
/// benchmark.
pub const FREE_STEPS: [f64; 8] = [10.0, -10.0, 30.0, -30.0, 100.0, -100.0, 300.0, -300.0];

/// After [`FREE_STEPS`], once every family's times have been scanned too (the last resort
/// before the simplex): the free derivative far larger than the state's highest, for a state
/// whose highest derivative passes near zero while a stop needs the one above it thousands of
/// times larger (one state in 655,360 of the benchmark's walk).
pub const FAR_FREE_STEPS: [f64; 6] = [1e3, -1e3, 3e3, -3e3, 1e4, -1e4];

/// A family of the free derivative ([`SWING_STEPS`], [`FREE_STEPS`], [`FAR_FREE_STEPS`]) ends
/// where two of its members in a row end their search at the peak-to-limit ratio that the stop
/// they perturb (the state's own torque, the same pass) ended at, to within this share (in
/// `ln`): the free derivative then does not reach the peak that binds, which the derivatives the
/// state fixes set, and the family's other members fail as those did. On the benchmark's 20
/// walks of both arms (2.6 million calls) this changed no time and took the most probes of one
/// stop from 232 to 187 (4-DOF) and from 218 to 174 (2-DOF), and of one shortest replan of the
/// 4-DOF from 186 to 156. It ends a family in 8 of those calls; at 3 % a time changed.
pub const SAME_FAILURE: f64 = 0.01;

/// For a stop that neither a torque step nor the stop of least bending with the free
/// derivatives chosen brings within the limits: a stop at a chosen point rather than
/// where `int y''^2` is least, each flat output's present value plus its rate times each of
/// these leads in turn, s (the state's own torque kept).
pub const STOP_LEADS: [f64; 4] = [0.05, 0.1, 0.2, 0.4];

/// Where a planned motion ends.
#[derive(Clone, Copy, Debug)]
pub(super) enum End<'a, const M: usize> {
    /// At rest at these flat-output values.
    At(&'a [f64; M]),
    /// A stop: each output at rest where its `int y''^2` is least.
    Stop,
    /// A stop whose planned signal also takes the derivatives the state leaves free where its
    /// `int y''^2` is least ([`FreeStop`]).
    StopFree,
}

/// The peak-to-limit ratio a search that found no motion within the limits ended at (`None`
/// for any other outcome).
fn failed_at(found: &Result<f64, OnlineError>) -> Option<f64> {
    match no_motion(found)? {
        OnlineError::Infeasible { ratio, .. } | OnlineError::DeflectionInfeasible { ratio, .. } => {
            Some(ratio)
        }
        _ => None,
    }
}

/// The error of a search that found no motion within the limits, which the next family may
/// still find; `None` where the search is done (a motion, or an error no family changes).
fn no_motion(found: &Result<f64, OnlineError>) -> Option<OnlineError> {
    match found {
        Err(e @ (OnlineError::Infeasible { .. } | OnlineError::DeflectionInfeasible { .. })) => {
            Some(*e)
        }
        _ => None,
    }
}

/// Every torque finite and within its limit.
fn within_torque<const M: usize>(tau: &[f64; M], limits: &[MotorLimit; M]) -> bool {
    tau.iter()
        .zip(limits)
        .all(|(t, l)| t.is_finite() && l.max_torque.is_none_or(|max| t.abs() <= max))
}

/// A measured state of an arm with `N` joints and `M` motors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const N: usize, const M: usize> {
    /// Joint angles `q_1 ..= q_n`, rad (relative, as everywhere in flatarm).
    pub q: [f64; N],
    /// Joint velocities, rad/s.
    pub qd: [f64; N],
    /// The motor torques applied now, N m: what keeps the new plan's torque continuous. In
    /// position mode, the torques that realise the motor joints' present accelerations
    /// ([`Online::torques_for`]).
    pub tau: [f64; M],
}

impl<const N: usize, const M: usize> State<N, M> {
    /// At rest at `q`, holding it with `tau`.
    pub fn rest(q: [f64; N], tau: [f64; M]) -> Self {
        State {
            q,
            qd: [0.0; N],
            tau,
        }
    }
}

/// Where a replan starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start<'a, const N: usize, const M: usize> {
    /// A measured state, with nothing known beyond it: the derivatives that the state does not
    /// determine start at zero (the torque is continuous, its rate may jump).
    State(&'a State<N, M>),
    /// The current plan at `t` seconds since its replan, every derivative continued: a new
    /// target for a running motion (the torque and as many of its derivatives as the degree
    /// allows are continuous).
    Plan(f64),
    /// A measured state, the derivatives it does not determine (above the law's, and a robust
    /// law's pre-filter state) taken from the current plan at `t` seconds since its replan: a
    /// feedback loop's replan, which corrects what the state shows and keeps following the
    /// plan in what it cannot see (with [`Start::State`] those restart at zero on every replan,
    /// and above the law's least degree the loop diverges). Before any plan, as
    /// [`Start::State`].
    Measured(&'a State<N, M>, f64),
}

impl<'a, const N: usize, const M: usize> From<&'a State<N, M>> for Start<'a, N, M> {
    fn from(s: &'a State<N, M>) -> Self {
        Start::State(s)
    }
}

/// The plan at one instant: the motor torques and every joint's planned state (the servo
/// references are the first `M` joints').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const M: usize> {
    /// Motor torques `tau_1 ..= tau_m`, N m.
    pub tau: [f64; M],
    /// Planned `q`, rad.
    pub q: [f64; N],
    /// Planned `qd`, rad/s.
    pub qd: [f64; N],
    /// Planned `qdd`, rad/s^2.
    pub qdd: [f64; N],
}

impl<const N: usize, const M: usize> Default for Sample<N, M> {
    fn default() -> Self {
        Sample {
            tau: [0.0; M],
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }
}

impl<const N: usize, const M: usize> Sample<N, M> {
    /// The planned state as a [`State`] (to replan from the plan itself).
    pub fn state(&self) -> State<N, M> {
        State {
            q: self.q,
            qd: self.qd,
            tau: self.tau,
        }
    }
}

/// Why a replan (or a sample) could not be made. Every failure is one of these: the planner never
/// panics and never returns a non-finite number.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum OnlineError {
    /// The planner's sizes are not the robot's.
    #[error("the planner is for {n} joints and {m} motors, but the robot has {dof} and {motors}")]
    WrongRobot {
        /// `N`.
        n: usize,
        /// `M`.
        m: usize,
        /// The robot's joints.
        dof: usize,
        /// The robot's motors.
        motors: usize,
    },
    /// The robot has no generated inverse for the law (the paper's truncated laws have none, and
    /// a robot emits robust laws only for its `robust_orders`).
    #[error(
        "the robot has no generated flat_from_state for the {law} law: online replanning needs \
         the exact law or an emitted robust law"
    )]
    LawNotSupported {
        /// The law.
        law: Law,
    },
    /// A degree that is even, too low for the law or above [`MAX_DEGREE`].
    #[error(
        "degree {degree} is not valid here: it must be odd, at least {minimum} and at most \
         {MAX_DEGREE}"
    )]
    BadDegree {
        /// The degree asked for.
        degree: usize,
        /// The least the law (or, for the proximal outputs, their accelerations) needs.
        minimum: usize,
    },
    /// A NaN or infinite number in the state, the target, a time or a limit.
    #[error("{what} is {value}, not a finite number")]
    NonFinite {
        /// Which value.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A state or target outside the model's range.
    #[error(
        "{what} of joint {joint} is {value:e}, beyond the model's range ({limit:e}; a passive \
         deflection beyond one turn, an angle beyond 100 turns, or a speed beyond 1e4 rad/s)"
    )]
    OutOfRange {
        /// Which value: "angle", "deflection" or "speed".
        what: &'static str,
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A target with a passive joint not at 0 (targets are at rest, springs unloaded).
    #[error("the target's passive joint {joint} is {value} rad: a target is at rest, give it as 0")]
    PassiveTarget {
        /// The joint, 1-based.
        joint: usize,
        /// Its value.
        value: f64,
    },
    /// A motion time outside [`MIN_DURATION`] ..= [`MAX_DURATION`].
    #[error("motion time {tf} s is outside {MIN_DURATION} ..= {MAX_DURATION} s")]
    BadDuration {
        /// The time given.
        tf: f64,
    },
    /// No motor has a limit (or a limit is not `> 0`).
    #[error(
        "the limits do not bound anything: give each motor's max_torque or max_speed, > 0 \
         (motor {motor})"
    )]
    BadLimits {
        /// The first motor at fault (1-based; 0: none has a limit).
        motor: usize,
    },
    /// Even the longest motion exceeds a limit: the state itself does (its torque or speed is
    /// beyond the limit now), or a static load needs more than the motor gives.
    #[error(
        "no motion within {MAX_DURATION} s keeps the motors within their limits: motor {motor} \
         needs {ratio:.3} times its limit (the present state itself may exceed it)"
    )]
    Infeasible {
        /// The motor, 1-based.
        motor: usize,
        /// Its peak over its limit at the longest time tried.
        ratio: f64,
    },
    /// No motion keeps a passive joint within its range ([`Online::set_max_deflection`]).
    #[error(
        "no motion within {MAX_DURATION} s keeps passive joint {joint} within its max_deflection: \
         it needs {ratio:.3} times its range (the present state itself may exceed it)"
    )]
    DeflectionInfeasible {
        /// The joint, 1-based.
        joint: usize,
        /// Its peak over its range at the longest time tried.
        ratio: f64,
    },
    /// A passive joint's range that is not a finite number `> 0`, or a list of ranges of the
    /// wrong length.
    #[error(
        "max_deflection {value} of joint {joint} is not valid: give one range per passive joint \
         (joint 0: the list's length), each > 0 rad or none"
    )]
    BadDeflection {
        /// The joint, 1-based (0: the list's length is wrong, `value` is it).
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The planned torques or states are not finite numbers (a state the straight-line code
    /// cannot map, far outside any arm's range).
    #[error("the plan is not finite at t = {t} s: the state is beyond double precision")]
    NonFiniteOutput {
        /// Time since the replan, s.
        t: f64,
    },
    /// `sample` before any plan.
    #[error("no plan yet: call replan, replan_min_time or stop first")]
    NoPlan,
    /// A search that ran out of its budget of evaluations of a motion's limits
    /// ([`Online::set_probe_budget`]) before it found a time within them; the plan is as it
    /// was.
    #[error(
        "the search needed more than its budget of {budget} probes (set_probe_budget): \
         raise the budget, or treat the state as one to stop from by other means"
    )]
    OverBudget {
        /// The budget.
        budget: usize,
    },
}

/// The online planner of a robot with `N` joints and `M` motors under one law: holds the
/// current plan (one polynomial per flat output) and replans it from any state.
///
/// ```
/// flatarm::flat_robot!("robots/2dof.yaml");
/// use flatarm::motion::online::{Online, Start, State};
///
/// let mut online = Online::<_, 2, 1>::new(&Paper2dof, flatarm::Law::Exact, 11, 5).unwrap();
/// let start = State::rest([0.0, 0.0], [0.0]);
/// online.replan(&start, &[std::f64::consts::PI, 0.0], 1.0).unwrap();
/// let s = online.sample(0.5).unwrap();          // torques and references at t = 0.5 s
/// // A new target at 0.5 s, continuing the plan there:
/// online.replan(Start::Plan(0.5), &[2.0, 0.0], 0.8).unwrap();
/// // A stop from a measured state (here the plan's, 0.3 s into the new motion):
/// let measured = online.sample(0.3).unwrap().state();
/// let stop = online.stop(&measured, &Paper2dof::MOTOR_LIMITS).unwrap();
/// assert!(stop > 0.0);
/// ```
pub struct Online<'r, R: FlatRobot + ?Sized, const N: usize, const M: usize> {
    robot: &'r R,
    law: Law,
    /// `law.derivatives(p)`.
    d: usize,
    /// Of which the last `free` are the pre-filter's (robust laws).
    free: usize,
    basis: Basis,
    proximal_basis: Basis,
    /// The planned signal's stop with its free derivatives chosen ([`End::StopFree`]).
    free_stop: FreeStop,
    /// The current plan: output 0 the law's planned signal, 1.. the proximal joints.
    segs: [Segment; M],
    /// A second stage from rest where `segs` ends, after it: a shortest replan that first
    /// stops ([`Online::replan_min_time`]).
    then: Option<[Segment; M]>,
    planned: bool,
    /// The last shortest time found of each kind of search (to a target, [`MOVE`]; a stop,
    /// [`STOP`]), the next one's first guess: a stop from a moving state is often much shorter
    /// than a motion to a new target, and a shortest replan that stops first makes both.
    guess: [f64; 2],
    /// [`SAME_FAILURE`] (a field so that the tests can turn the rule off and compare).
    same_failure: f64,
    /// The kind of the present search, its slot in `guess`.
    slot: usize,
    /// The last motor link's absolute angle as a polynomial in the planned signal,
    /// `th_m0 = sum_i speed[i] z^(i)` (the law's, probed from its generated joints): its speed
    /// without the other joints' states, for the limits' many samples.
    th_m0: [f64; CAP],
    /// Each joint's range (`f64::INFINITY`: none; only passive joints have one).
    max_deflection: [f64; N],
    /// The passive deflections as polynomials in the planned signal, `q_j = sum_i defl[j][i]
    /// z^(i)` (probed, as `th_m0`), when the law's are linear in it and independent of the
    /// proximal joints (`defl_linear`; else they are evaluated by the generated joints).
    defl: [[f64; CAP]; N],
    defl_linear: bool,
    /// The deflection screen's table ([`screen`]).
    screen: screen::Screen,
    /// The bases on the searches' grids ([`grid_basis`]).
    grid_basis: grid_basis::GridBasis,
    /// The drive's sample period, s (0: none): the searches end their motions on it.
    period: f64,
    /// The most probes one `replan_min_time` or `stop` may make (`usize::MAX`: no budget).
    budget: usize,
    /// The tail's `k / J` (1/s^2, from the robot's spring and mass matrix) where one joint is
    /// passive, else 0: a free swing has `y'' = -(k / J) y` in every derivative
    /// ([`SWING_STEPS`]).
    swing: f64,
    /// The probes the present search has made (atomic only so that the planner stays `Sync`;
    /// plain loads and stores, which every target has).
    spent: AtomicUsize,
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Clone for Online<'_, R, N, M> {
    fn clone(&self) -> Self {
        Online {
            spent: AtomicUsize::new(self.spent()),
            ..*self
        }
    }
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> core::fmt::Debug
    for Online<'_, R, N, M>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Online")
            .field("robot", &self.robot.spec().name)
            .field("law", &self.law)
            .field("degree", &(2 * self.basis.r + 1))
            .field("t_f", &self.duration())
            .finish_non_exhaustive()
    }
}

fn finite(what: &'static str, value: f64) -> Result<(), OnlineError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(OnlineError::NonFinite { what, value })
    }
}

impl<'r, R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'r, R, N, M> {
    /// A planner for `robot` under `law` with polynomials of `degree` for the law's planned
    /// signal and `proximal_degree` for the proximal joints (odd; at least the law's
    /// [`Law::min_degree`] and 5).
    ///
    /// # Errors
    /// [`OnlineError::WrongRobot`], [`OnlineError::LawNotSupported`], [`OnlineError::BadDegree`].
    pub fn new(
        robot: &'r R,
        law: Law,
        degree: usize,
        proximal_degree: usize,
    ) -> Result<Self, OnlineError> {
        let spec = robot.spec();
        let (dof, motors, p) = (spec.dof(), spec.motors(), spec.passive_count());
        if dof != N || motors != M || M == 0 || M >= N {
            return Err(OnlineError::WrongRobot {
                n: N,
                m: M,
                dof,
                motors,
            });
        }
        let law = law.normalized();
        let Some(free) = law.free_derivatives(p) else {
            return Err(OnlineError::LawNotSupported { law });
        };
        let d = law.derivatives(p);
        let minimum = law.min_degree(p);
        if degree.is_multiple_of(2) || degree < minimum || degree > MAX_DEGREE {
            return Err(OnlineError::BadDegree { degree, minimum });
        }
        if proximal_degree.is_multiple_of(2) || !(5..=MAX_DEGREE).contains(&proximal_degree) {
            return Err(OnlineError::BadDegree {
                degree: proximal_degree,
                minimum: 5,
            });
        }
        // The robot must have the law's generated inverse.
        let mut z = [0.0; CAP];
        let zeros = [0.0; CAP];
        if !robot.law_flat_from_state(
            law,
            &zeros[..N],
            &zeros[..N],
            &zeros[..M],
            &zeros[..free],
            &mut z[..=d],
        ) {
            return Err(OnlineError::LawNotSupported { law });
        }
        // th_m0 = q_1 + ... + q_m0 from the law's joints at unit derivatives (a linear map).
        let mut th_m0 = [0.0; CAP];
        for (i, c) in th_m0.iter_mut().enumerate().take(d + 1) {
            let mut unit = [0.0; CAP];
            unit[i] = 1.0;
            let mut joints = [[0.0; 3]; N];
            robot.law_joints(law, &unit[..=d], &[[0.0; 3]; M][..M - 1], &mut joints);
            *c = joints[..M].iter().map(|j| j[0]).sum();
        }
        let (defl, defl_linear) = Self::probe_deflections(robot, law, d);
        let basis = Basis::new((degree - 1) / 2);
        let proximal_basis = Basis::new((proximal_degree - 1) / 2);
        Ok(Online {
            robot,
            law,
            d,
            free,
            th_m0,
            max_deflection: [f64::INFINITY; N],
            defl,
            defl_linear,
            period: 0.0,
            basis,
            proximal_basis,
            free_stop: FreeStop::new(&basis, d + 1),
            screen: screen::Screen::new(&basis, &defl, M, defl_linear),
            grid_basis: grid_basis::GridBasis::new(&basis, d + 1, &proximal_basis),
            segs: [Segment::rest(0.0); M],
            then: None,
            planned: false,
            guess: [1.0; 2],
            same_failure: SAME_FAILURE,
            slot: MOVE,
            budget: usize::MAX,
            swing: if p == 1 {
                // The last joint's own inertia, whatever the others' angles.
                let mut m = [[0.0; N]; N];
                robot.mass_matrix(&[0.0; N], m.as_flattened_mut());
                spec.passive[0].stiffness / m[N - 1][N - 1]
            } else {
                0.0
            },
            spent: AtomicUsize::new(0),
        })
    }

    /// The passive deflections' coefficients in the planned signal's derivatives (the law's
    /// joints at unit derivatives), and whether that linear map is exact: checked at a mixed
    /// point with the proximal joints moving.
    fn probe_deflections(robot: &R, law: Law, d: usize) -> ([[f64; CAP]; N], bool) {
        let mut defl = [[0.0; CAP]; N];
        let prox0 = [[0.0; 3]; M];
        for i in 0..=d {
            let mut unit = [0.0; CAP];
            unit[i] = 1.0;
            let mut joints = [[0.0; 3]; N];
            robot.law_joints(law, &unit[..=d], &prox0[..M - 1], &mut joints);
            for j in M..N {
                defl[j][i] = joints[j][0];
            }
        }
        let z: [f64; CAP] = core::array::from_fn(|i| 0.7 - 0.31 * i as f64);
        let prox: [[f64; 3]; M] = core::array::from_fn(|k| [0.4 + k as f64, -1.3, 2.1]);
        let mut joints = [[0.0; 3]; N];
        robot.law_joints(law, &z[..=d], &prox[..M - 1], &mut joints);
        let linear = (M..N).all(|j| {
            let v: f64 = (0..=d).map(|i| defl[j][i] * z[i]).sum();
            let size: f64 = (0..=d).map(|i| (defl[j][i] * z[i]).abs()).sum();
            (v - joints[j][0]).abs() <= 1e-12 * size.max(1e-300)
        });
        (defl, linear)
    }

    /// The passive deflections of `tabs` at `t` into `out[M..]` (rad).
    #[inline]
    fn deflections_into(&self, tabs: &[Table; M], t: f64, out: &mut [f64; N]) {
        let z = tabs[0].eval_all(t);
        if self.defl_linear {
            self.deflections_of(&z, &[[0.0; 3]; M], out);
            return;
        }
        let mut prox = [[0.0; 3]; M];
        for k in 0..M - 1 {
            let v = tabs[k + 1].eval_all(t);
            prox[k] = [v[0], v[1], v[2]];
        }
        self.deflections_of(&z, &prox, out);
    }

    /// The passive deflections into `out[M..]` (rad) from the planned signal's derivatives `z`
    /// and the proximal joints' states `prox` (which the linear map does not use).
    #[inline]
    fn deflections_of(&self, z: &[f64], prox: &[[f64; 3]; M], out: &mut [f64; N]) {
        if self.defl_linear {
            for j in M..N {
                out[j] = (0..=self.d).map(|i| self.defl[j][i] * z[i]).sum();
            }
            return;
        }
        let mut joints = [[0.0; 3]; N];
        self.robot
            .law_joints(self.law, &z[..=self.d], &prox[..M - 1], &mut joints);
        for j in M..N {
            out[j] = joints[j][0];
        }
    }

    /// Whether any passive joint has a range.
    fn bounds_deflection(&self) -> bool {
        self.max_deflection.iter().any(|m| m.is_finite())
    }

    /// The robot.
    pub fn robot(&self) -> &'r R {
        self.robot
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The current plan's motion time, s (0 before any plan).
    pub fn duration(&self) -> f64 {
        match (self.planned, &self.then) {
            (false, _) => 0.0,
            (true, None) => self.segs[0].tf,
            (true, Some(then)) => self.segs[0].tf + then[0].tf,
        }
    }

    /// The stage of the current plan at `t` s since its replan, and the time into it.
    fn stage_at(&self, t: f64) -> (&[Segment; M], f64) {
        match &self.then {
            Some(then) if t >= self.segs[0].tf => (then, t - self.segs[0].tf),
            _ => (&self.segs, t),
        }
    }

    /// When the current plan's second stage starts, s since its replan (`None`: the plan is
    /// one stage): a shortest replan that stops first and then goes from rest.
    pub fn second_stage(&self) -> Option<f64> {
        self.then.as_ref().map(|_| self.segs[0].tf)
    }

    /// Where the current plan comes to rest: every joint's angle (passive joints 0).
    pub fn end(&self) -> [f64; N] {
        let segs = self.then.as_ref().unwrap_or(&self.segs);
        let mut q = [0.0; N];
        let mut before = 0.0;
        for k in 0..M - 1 {
            q[k] = segs[k + 1].end;
            before += q[k];
        }
        q[M - 1] = segs[0].end - before;
        q
    }

    /// Checks a state: finite, angles within [`MAX_ANGLE`], deflections within
    /// [`MAX_DEFLECTION`], speeds within [`MAX_SPEED`].
    fn check_state(state: &State<N, M>) -> Result<(), OnlineError> {
        for j in 0..N {
            finite("a joint angle of the state", state.q[j])?;
            finite("a joint velocity of the state", state.qd[j])?;
            let (what, limit) = if j >= M {
                ("deflection", MAX_DEFLECTION)
            } else {
                ("angle", MAX_ANGLE)
            };
            if state.q[j].abs() > limit {
                return Err(OnlineError::OutOfRange {
                    what,
                    joint: j + 1,
                    value: state.q[j],
                    limit,
                });
            }
            if state.qd[j].abs() > MAX_SPEED {
                return Err(OnlineError::OutOfRange {
                    what: "speed",
                    joint: j + 1,
                    value: state.qd[j],
                    limit: MAX_SPEED,
                });
            }
        }
        for &t in &state.tau {
            finite("a motor torque of the state", t)?;
        }
        Ok(())
    }

    fn check_target(target: &[f64; N]) -> Result<(), OnlineError> {
        for (j, &v) in target.iter().enumerate() {
            finite("a target angle", v)?;
            if j >= M && v != 0.0 {
                return Err(OnlineError::PassiveTarget {
                    joint: j + 1,
                    value: v,
                });
            }
            if v.abs() > MAX_ANGLE {
                return Err(OnlineError::OutOfRange {
                    what: "angle",
                    joint: j + 1,
                    value: v,
                    limit: MAX_ANGLE,
                });
            }
        }
        Ok(())
    }

    /// Output `k`'s derivatives `0 ..= r` of the current plan at `t` (zeros before any plan).
    fn plan_derivatives(&self, t: f64) -> [[f64; CAP]; M] {
        let mut out = [[0.0; CAP]; M];
        if self.planned {
            let (segs, t) = self.stage_at(t);
            for (k, o) in out.iter_mut().enumerate() {
                let r = self.basis(k).r;
                segs[k].eval(t, &mut o[..=r]);
            }
        }
        out
    }

    /// The flat outputs' derivatives at the start, in seconds: `starts[0]` the law's planned
    /// signal, `starts[k]` proximal joint `k`; with `torque`, a state's motor torques replaced
    /// by it (a torque step at the replan: [`Online::replan_min_time`]'s fallback).
    fn starts(
        &self,
        start: Start<'_, N, M>,
        torque: Option<&[f64; M]>,
    ) -> Result<[[f64; CAP]; M], OnlineError> {
        let (state, on) = match start {
            Start::State(s) => (s, None),
            Start::Measured(s, t) => {
                finite("the time in the plan", t)?;
                (s, self.planned.then(|| self.plan_derivatives(t)))
            }
            Start::Plan(t) => {
                finite("the time in the plan", t)?;
                if !self.planned {
                    return Err(OnlineError::NoPlan);
                }
                return Ok(self.plan_derivatives(t));
            }
        };
        Self::check_state(state)?;
        let tau = torque.unwrap_or(&state.tau);
        // What the state leaves free: zero, or the plan's (its highest derivatives, a robust
        // law's pre-filter state among them).
        let mut starts = on.unwrap_or([[0.0; CAP]; M]);
        let mut free = [0.0; CAP];
        free[..self.free].copy_from_slice(&starts[0][self.d + 1 - self.free..=self.d]);
        // The state's own: z^(0..=d), proximal 0..=2.
        self.robot.law_flat_from_state(
            self.law,
            &state.q,
            &state.qd,
            tau,
            &free[..self.free],
            &mut starts[0][..=self.d],
        );
        let mut prox = [[0.0; 3]; M];
        self.robot
            .proximal_from_state(&state.q, &state.qd, tau, &mut prox[..M - 1]);
        for k in 0..M - 1 {
            starts[k + 1][..3].copy_from_slice(&prox[k]);
        }
        for row in &starts {
            for &v in row {
                if !v.is_finite() {
                    return Err(OnlineError::NonFiniteOutput { t: 0.0 });
                }
            }
        }
        Ok(starts)
    }

    /// The flat outputs' rest values at `target`.
    fn ends(target: &[f64; N]) -> [f64; M] {
        let mut ends = [0.0; M];
        ends[0] = target.iter().sum();
        ends[1..].copy_from_slice(&target[..M - 1]);
        ends
    }

    /// Output `k`'s basis.
    fn basis(&self, k: usize) -> &Basis {
        if k == 0 {
            &self.basis
        } else {
            &self.proximal_basis
        }
    }

    /// The normalised start derivatives of output `k` over `tf` into `a` (entries past the
    /// basis's `r` left as they are).
    fn normalised(&self, k: usize, start: &[f64; CAP], tf: f64, a: &mut [f64; CAP]) {
        let r = self.basis(k).r;
        let mut s = 1.0;
        for j in 0..=r {
            a[j] = start[j] * s;
            s *= tf;
        }
    }

    /// The segments from `starts` over `tf`, to `end`.
    fn segments(&self, starts: &[[f64; CAP]; M], end: End<'_, M>, tf: f64) -> [Segment; M] {
        let mut w = [([0.0; CAP], 0.0); M];
        self.weights_into(starts, end, tf, &mut w);
        self.segments_of(&w, tf)
    }

    /// Each output's normalised start derivatives and end value over `tf`
    /// ([`Online::normalised_to`]) into `out`.
    fn weights_into(
        &self,
        starts: &[[f64; CAP]; M],
        end: End<'_, M>,
        tf: f64,
        out: &mut search::Weights<M>,
    ) {
        for (k, (a, e)) in out.iter_mut().enumerate() {
            *e = self.normalised_to(k, &starts[k], end, tf, a);
        }
    }

    /// The segments of `weights` over `tf`.
    fn segments_of(&self, weights: &search::Weights<M>, tf: f64) -> [Segment; M] {
        core::array::from_fn(|k| self.segment_of(k, &weights[k], tf))
    }

    /// Output `k`'s segment of its weights `(a, e)` over `tf`.
    fn segment_of(&self, k: usize, (a, e): &([f64; CAP], f64), tf: f64) -> Segment {
        let basis = self.basis(k);
        Segment::new(basis, &a[..=basis.r], *e, tf)
    }

    /// Output `k`'s normalised start derivatives over `tf` into `a` (the free ones chosen, for
    /// [`End::StopFree`]); returns its end value.
    fn normalised_to(
        &self,
        k: usize,
        start: &[f64; CAP],
        end: End<'_, M>,
        tf: f64,
        a: &mut [f64; CAP],
    ) -> f64 {
        let basis = self.basis(k);
        self.normalised(k, start, tf, a);
        match end {
            End::At(e) => e[k],
            End::StopFree if k == 0 => self.free_stop.apply(a, basis.r),
            End::Stop | End::StopFree => (0..=basis.r).map(|j| a[j] * basis.stop[j]).sum(),
        }
    }

    /// Replans from `start` (a measured [`State`], or the current plan at a time: [`Start`]) to
    /// rest at `target` (every joint's angle, passive joints 0) in `tf` seconds. Time restarts at
    /// 0: [`Online::sample`] takes the time since this call.
    ///
    /// # Errors
    /// [`OnlineError::NonFinite`], [`OnlineError::OutOfRange`] and
    /// [`OnlineError::PassiveTarget`] for the state and target, [`OnlineError::BadDuration`],
    /// [`OnlineError::NonFiniteOutput`].
    pub fn replan<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        target: &[f64; N],
        tf: f64,
    ) -> Result<(), OnlineError> {
        finite("the motion time", tf)?;
        if !(MIN_DURATION..=MAX_DURATION).contains(&tf) {
            return Err(OnlineError::BadDuration { tf });
        }
        Self::check_target(target)?;
        let starts = self.starts(start.into(), None)?;
        self.segs = self.segments(&starts, End::At(&Self::ends(target)), tf);
        self.then = None;
        self.planned = true;
        Ok(())
    }

    /// Replans from `start` to rest at `target` in the shortest time that keeps every motor
    /// within `limits` at the true extrema of its torque and speed, and every passive joint
    /// within its range ([`Online::set_max_deflection`]), to [`TIME_TOLERANCE`]; returns that
    /// time.
    ///
    /// From a measured state the new torque starts at the state's. Where no motion from that
    /// torque stays within the limits (a motor at its limit with its torque still rising, or at
    /// its speed limit still accelerating), the replan steps the torque (a step that a
    /// torque-controlled motor makes at once) to, in turn, half the state's, the torques that
    /// hold the motor joints' speeds, and minus half the state's ([`TORQUE_STEPS`]), each
    /// within the limits, and takes the first that has a motion within the limits.
    ///
    /// Where no direct motion reaches the target within the limits (near a spring's range with
    /// its deflection still growing, every one overshoots the range), the plan stops first, in
    /// the shortest time ([`Online::stop`]), and goes from rest there in the shortest time: two
    /// stages ([`Online::second_stage`]), the shortest of that form, not the shortest motion.
    /// That is tried before the torque steps where a range is what bound.
    ///
    /// # Errors
    /// As [`Online::replan`], [`OnlineError::BadLimits`], [`OnlineError::Infeasible`],
    /// [`OnlineError::DeflectionInfeasible`], and [`OnlineError::OverBudget`] under a probe
    /// budget ([`Online::set_probe_budget`]).
    pub fn replan_min_time<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        target: &[f64; N],
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        Self::check_target(target)?;
        let ends = Self::ends(target);
        self.spent.store(0, Relaxed);
        let found = self.search(start.into(), End::At(&ends), limits);
        self.within_budget(found)
    }

    /// Brings the arm from `start` to rest, wherever that is, in the shortest time within
    /// `limits` and the passive joints' ranges (each flat output comes to rest where its
    /// `int y''^2` over the motion is least, so the stop is smooth and takes the way it was
    /// going); returns that time. The passive joints end at rest too: no residual. A torque step
    /// where the continuous torque has no motion within the limits, as
    /// [`Online::replan_min_time`]; where none has one either, the stop of least bending with
    /// the derivatives the state leaves free chosen too, a stop at a chosen end
    /// ([`STOP_LEADS`]), with the torques stepped to the limits, or with the first free
    /// derivative set as a free swing's ([`SWING_STEPS`]) or scaled ([`FREE_STEPS`]); where all
    /// of those fail, each again with its times scanned ([`SCAN_POINTS`]), and last a simplex
    /// search over the stop's time, ends and free derivative at once (at most
    /// [`SIMPLEX_EVALUATIONS`] probes).
    ///
    /// # Errors
    /// As [`Online::replan_min_time`].
    pub fn stop<'s>(
        &mut self,
        start: impl Into<Start<'s, N, M>>,
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        self.spent.store(0, Relaxed);
        let found = self.search(start.into(), End::Stop, limits);
        self.within_budget(found)
    }

    /// Bounds the work of one [`Online::replan_min_time`] or [`Online::stop`]: at most
    /// `probes` evaluations of a motion's limits (each a grid of the motion and its peaks
    /// refined; a few microseconds, docs/performance.md), `None` for no bound (the default).
    /// A search that runs out before it has found a time within the limits returns
    /// [`OnlineError::OverBudget`] and leaves the plan as it was. One that runs out after,
    /// while it narrows that time down, keeps the shortest time it has found, checked at full
    /// accuracy with one probe beyond the budget: a plan within the limits (every plan
    /// returned is, as without a budget), but not refined to [`TIME_TOLERANCE`]. An `Ok` with
    /// [`Online::last_probes`] above the budget is such a plan. For a controller that must
    /// answer within a fixed time: most searches take under ten probes, and the stops whose
    /// every family fails first take hundreds. The deflection screen's points, which only rule
    /// a search out (a thirtieth of a probe each, at most about a hundred per search), are not
    /// counted.
    ///
    /// # Errors
    /// [`OnlineError::OverBudget`] for a budget of 0.
    pub fn set_probe_budget(&mut self, probes: Option<usize>) -> Result<(), OnlineError> {
        match probes {
            Some(0) => Err(OnlineError::OverBudget { budget: 0 }),
            Some(b) => {
                self.budget = b;
                Ok(())
            }
            None => {
                self.budget = usize::MAX;
                Ok(())
            }
        }
    }

    /// The probes the last [`Online::replan_min_time`] or [`Online::stop`] made (more than the
    /// budget where it ran out, the refused ones counted): what a budget must allow for it.
    /// Above the budget after an `Ok`, the time returned is within the limits but not the
    /// shortest to [`TIME_TOLERANCE`] ([`Online::set_probe_budget`]).
    pub fn last_probes(&self) -> usize {
        self.spent()
    }

    fn spent(&self) -> usize {
        self.spent.load(Relaxed)
    }

    /// Whether the present search has run out of its budget.
    pub(super) fn over_budget(&self) -> bool {
        self.spent() > self.budget
    }

    /// Whether the present search may make one more probe (and counts it).
    pub(super) fn charge(&self) -> bool {
        let n = self.spent().saturating_add(1);
        self.spent.store(n, Relaxed);
        n <= self.budget
    }

    /// A search's result, its failure told as [`OnlineError::OverBudget`] where the budget ran
    /// out (what failed then is not known to have no motion).
    fn within_budget(&self, found: Result<f64, OnlineError>) -> Result<f64, OnlineError> {
        match found {
            Err(_) if self.over_budget() => Err(OnlineError::OverBudget {
                budget: self.budget,
            }),
            other => other,
        }
    }

    /// The shortest motion from `start`: directly, with the torque continuous; where that has
    /// no motion within the limits, with the torque stepped ([`Online::steps`]) or, for a new
    /// target, a stop first and then the motion from rest there ([`Online::stop_then_go`]),
    /// the latter first where a spring's range is what bound. A failed search leaves the
    /// current plan as it was.
    fn search(
        &mut self,
        start: Start<'_, N, M>,
        end: End<'_, M>,
        limits: &[MotorLimit; M],
    ) -> Result<f64, OnlineError> {
        let starts = self.starts(start, None)?;
        let End::At(ends) = end else {
            self.slot = STOP;
            // A stop: every family's local search first, then, where none has a stop within
            // the limits, the same families with their times scanned, and last the simplex.
            // The scans cost a few dozen probes each, so only the stops that need them pay.
            let found = self.stop_families(start, &starts, limits, false);
            let Some(error) = no_motion(&found) else {
                return found;
            };
            if let Ok(tf) = self.stop_families(start, &starts, limits, true) {
                return Ok(tf);
            }
            return self.simplex_stop(&starts, limits).ok_or(error);
        };
        self.slot = MOVE;
        let found = self.shortest(&starts, end, limits, Look::March);
        let Some(error) = no_motion(&found) else {
            return found;
        };
        // A direct motion with the torque stepped before a stop first: the deflection screen
        // makes the steps that a spring's range rules out cheap to rule out, and a direct
        // motion, where one exists, is as short or shorter far more often than not.
        if let Some(tf) = self.steps(start, &starts, end, limits, false, f64::NAN) {
            return Ok(tf);
        }
        if let Some(tf) = self.stop_then_go(start, ends, limits) {
            return Ok(tf);
        }
        Err(error)
    }

    /// The shortest stop from `start` in the stop's families in turn: from the state's own
    /// torque, then those of [`Online::steps`]; with `scan` (the second pass), each family's
    /// times scanned instead, where its march found nothing in the first ([`Look`]).
    fn stop_families(
        &mut self,
        start: Start<'_, N, M>,
        starts: &[[f64; CAP]; M],
        limits: &[MotorLimit; M],
        scan: bool,
    ) -> Result<f64, OnlineError> {
        let found = self.shortest(starts, End::Stop, limits, Look::of_pass(scan));
        let Some(error) = no_motion(&found) else {
            return found;
        };
        let base = failed_at(&found).unwrap_or(f64::NAN);
        self.steps(start, starts, End::Stop, limits, scan, base)
            .ok_or(error)
    }

    /// The shortest stop from `start` and then the shortest motion from rest there to `ends`,
    /// as one plan of two stages. Near a spring's range with its deflection still growing,
    /// every direct motion to a new target overshoots the range, while a stop (free to end
    /// where the arm was going) turns it back; from rest every target is reached within the
    /// limits in a long enough time.
    fn stop_then_go(
        &mut self,
        start: Start<'_, N, M>,
        ends: &[f64; M],
        limits: &[MotorLimit; M],
    ) -> Option<f64> {
        let before = (self.segs, self.then, self.planned);
        let t_stop = self.search(start, End::Stop, limits).ok()?;
        self.slot = MOVE;
        let stop = self.segs;
        let rest = core::array::from_fn(|k| {
            let mut a = [0.0; CAP];
            a[0] = stop[k].end;
            a
        });
        match self.shortest(&rest, End::At(ends), limits, Look::March) {
            Ok(t_go) => {
                self.then = Some(self.segs);
                self.segs = stop;
                Some(t_stop + t_go)
            }
            Err(_) => {
                (self.segs, self.then, self.planned) = before;
                None
            }
        }
    }

    /// Where the continuous torque (`starts`) has no motion within the limits: the torque
    /// stepped to each of [`TORQUE_STEPS`] and the speed-holding torques; for a stop, then, the
    /// stop of least bending with the free derivatives chosen ([`End::StopFree`]), the end
    /// chosen ([`STOP_LEADS`]), the torques at the limits ([`Online::limit_stop`]) and the
    /// first derivative the state leaves free ([`Online::free_stop`]; `base`, the ratio the stop
    /// from `starts` ended at). The first that has a motion within the limits is kept.
    fn steps(
        &mut self,
        start: Start<'_, N, M>,
        starts: &[[f64; CAP]; M],
        end: End<'_, M>,
        limits: &[MotorLimit; M],
        scan: bool,
        base: f64,
    ) -> Option<f64> {
        if let Start::State(state) | Start::Measured(state, _) = start {
            // A state whose torque is beyond a limit already is not one a motion within the
            // limits passes through: no step.
            if !within_torque(&state.tau, limits) {
                return None;
            }
            // The torques that hold the motor joints' speeds (their accelerations zero): where
            // a speed is at its limit and still rising, the one step that stops it rising.
            let hold = self.torques_for(&state.q, &state.qd, &[0.0; M]);
            let shares = TORQUE_STEPS.map(|f| core::array::from_fn(|i| state.tau[i] * f));
            for tau in &[shares[0], hold, shares[1]] {
                if let Some(tf) = self.try_torque(start, tau, end, limits, scan) {
                    return Some(tf);
                }
            }
        }
        if matches!(end, End::At(_)) {
            return None;
        }
        // The stop of least bending with the free derivatives chosen too, from the state's own
        // torque.
        if self.free_stop.first <= self.basis.r
            && let Ok(tf) = self.shortest(starts, End::StopFree, limits, Look::of_pass(scan))
        {
            return Some(tf);
        }
        // A stop elsewhere than at its end of least `int y''^2`, from the state's own torque.
        for lead in STOP_LEADS {
            let e: [f64; M] = core::array::from_fn(|k| starts[k][0] + starts[k][1] * lead);
            if let Ok(tf) = self.shortest(starts, End::At(&e), limits, Look::of_pass(scan)) {
                return Some(tf);
            }
        }
        // The hardest braking the motors allow (`2^m` combinations), and the derivative above
        // the state's ([`FREE_STEPS`]): the smaller family first.
        let limits_first = (1usize << M) <= FREE_STEPS.len();
        for family in [limits_first, !limits_first] {
            let found = if family {
                self.limit_stop(start, limits, scan)
            } else {
                self.free_stop(starts, limits, scan, base)
            };
            if found.is_some() {
                return found;
            }
        }
        None
    }

    /// A stop from `start` with every motor's torque stepped to `+max` or `-max`, each of the
    /// `2^m` combinations in turn (none where the state's torque is beyond a limit already).
    fn limit_stop(
        &mut self,
        start: Start<'_, N, M>,
        limits: &[MotorLimit; M],
        scan: bool,
    ) -> Option<f64> {
        let (Start::State(state) | Start::Measured(state, _)) = start else {
            return None;
        };
        if !within_torque(&state.tau, limits) {
            return None;
        }
        (0..1usize << M).find_map(|combo| {
            let tau = Self::limit_steps(limits, combo);
            self.try_torque(start, &tau, End::Stop, limits, scan)
        })
    }

    /// A stop from `starts` with the first derivative the state leaves free set as a free swing's
    /// ([`SWING_STEPS`]), then to the state's highest derivative times each of [`FREE_STEPS`] in
    /// turn, and with `scan` then of [`FAR_FREE_STEPS`], each against the derivative two orders
    /// below first (none where the degree leaves nothing free): a stop that brakes the spring
    /// sooner or later from the same torque. Each of the three families ends early as
    /// [`SAME_FAILURE`] says, against `base`, the ratio the stop from `starts` ended at.
    fn free_stop(
        &mut self,
        starts: &[[f64; CAP]; M],
        limits: &[MotorLimit; M],
        scan: bool,
        base: f64,
    ) -> Option<f64> {
        if self.basis.r <= self.d {
            return None;
        }
        let (rate, highest) = (self.swing, starts[0][self.d]);
        let below = self.d.checked_sub(1).map_or(0.0, |o| starts[0][o]);
        // As a free swing at the spring's rate: `y^(d+1) = -c (k / J) y^(d-1)`.
        let swings = SWING_STEPS
            .iter()
            .filter(|_| rate > 0.0 && below != 0.0)
            .map(|c| (0, -c * rate * below, Look::of_pass(scan)));
        // Each step against the derivative two orders below first (as a swing's second
        // derivative opposes it): the stops this family finds brake the spring. On the
        // benchmark's walks every free step that found a stop did, and trying that sign first
        // changed no time of 2.6 million.
        let scale = highest.abs() * if below > 0.0 { -1.0 } else { 1.0 };
        let near = FREE_STEPS.iter().map(|f| (1, f, Look::of_pass(scan)));
        // The far steps are new to the second pass: they march first.
        let far: &[f64] = if scan { &FAR_FREE_STEPS } else { &[] };
        let steps = near
            .chain(far.iter().map(|f| (2, f, Look::Both)))
            .filter(|_| highest != 0.0)
            .map(|(family, f, look)| (family, scale * f, look));
        // The family in turn and how many of its members in a row failed as the base did.
        let (mut family, mut same) = (0, 0);
        for (of, free, look) in swings.chain(steps) {
            if of != family {
                (family, same) = (of, 0);
            }
            if same >= 2 {
                continue;
            }
            let mut s = *starts;
            s[0][self.d + 1] = free;
            let found = self.shortest(&s, End::Stop, limits, look);
            if found.is_ok() {
                return found.ok();
            }
            match failed_at(&found) {
                Some(r) if (libm::log(r) - libm::log(base)).abs() < self.same_failure => same += 1,
                Some(_) => same = 0,
                None => {}
            }
        }
        None
    }

    /// The motor torques at the limits: motor `i` at `+max` where bit `i` of `combo` is set,
    /// else at `-max` (0 where it has no torque limit).
    fn limit_steps(limits: &[MotorLimit; M], combo: usize) -> [f64; M] {
        core::array::from_fn(|i| {
            let max = limits[i].max_torque.unwrap_or(0.0);
            if combo >> i & 1 == 1 { max } else { -max }
        })
    }

    /// The shortest motion from `start` with its torques stepped to `tau` (`None` where `tau`
    /// is beyond a limit or has no motion within them).
    fn try_torque(
        &mut self,
        start: Start<'_, N, M>,
        tau: &[f64; M],
        end: End<'_, M>,
        limits: &[MotorLimit; M],
        scan: bool,
    ) -> Option<f64> {
        if !within_torque(tau, limits) {
            return None;
        }
        let starts = self.starts(start, Some(tau)).ok()?;
        self.shortest(&starts, end, limits, Look::of_pass(scan))
            .ok()
    }

    /// Each passive joint's range, the largest `|q_j|` its spring allows (rad; `None`: no
    /// bound), for [`Online::replan_min_time`] and [`Online::stop`]: one entry per passive
    /// joint, as a robot file's `max_deflection`. No bound until this is called.
    ///
    /// # Errors
    /// [`OnlineError::BadDeflection`] for a list of the wrong length or a range that is not a
    /// finite number `> 0`.
    pub fn set_max_deflection(&mut self, max: &[Option<f64>]) -> Result<(), OnlineError> {
        if max.len() != N - M {
            return Err(OnlineError::BadDeflection {
                joint: 0,
                value: max.len() as f64,
            });
        }
        for (i, m) in max.iter().enumerate() {
            if let Some(v) = *m
                && !(v.is_finite() && v > 0.0)
            {
                return Err(OnlineError::BadDeflection {
                    joint: M + i + 1,
                    value: v,
                });
            }
        }
        for (i, m) in max.iter().enumerate() {
            self.max_deflection[M + i] = m.unwrap_or(f64::INFINITY);
        }
        Ok(())
    }

    /// The period at which the plan's torques are sampled for the drive (s; `None`, the default:
    /// not sampled). [`Online::replan_min_time`] and [`Online::stop`] then round their time up to
    /// a whole number of periods (still within the limits): at the end of a motion the torque's
    /// first derivative that the degree does not match jumps, and a jump between two samples
    /// leaves a residual of the order of the period cubed on the replayed profile, one on a
    /// sample of the order of its fourth power (docs/online.md). Replan on a sample too.
    ///
    /// # Errors
    /// [`OnlineError::BadDuration`] for a period that is not a finite number in
    /// [`MIN_DURATION`]`/ 1000 ..= 1` s.
    pub fn set_sample_period(&mut self, period: Option<f64>) -> Result<(), OnlineError> {
        match period {
            None => self.period = 0.0,
            Some(h) if h.is_finite() && (MIN_DURATION * 1e-3..=1.0).contains(&h) => {
                self.period = h;
            }
            Some(h) => return Err(OnlineError::BadDuration { tf: h }),
        }
        Ok(())
    }

    /// `tf` rounded up to a whole number of sample periods ([`Online::set_sample_period`]).
    fn on_grid(&self, tf: f64) -> f64 {
        if self.period > 0.0 {
            // The rounding's own error must not drop a period.
            let k = libm::ceil(tf / self.period * (1.0 - 1e-12));
            (k * self.period).max(self.period)
        } else {
            tf
        }
    }

    /// The passive joints' ranges (rad, `f64::INFINITY` where unbounded; the motor joints'
    /// entries are unbounded too).
    pub fn max_deflection(&self) -> [f64; N] {
        self.max_deflection
    }

    /// The plan at `t` seconds since the last replan: the motor torques and every joint's
    /// planned state. After the plan's end, at rest at its end.
    ///
    /// # Errors
    /// [`OnlineError::NoPlan`], [`OnlineError::NonFinite`] for a NaN time,
    /// [`OnlineError::NonFiniteOutput`].
    pub fn sample(&self, t: f64) -> Result<Sample<N, M>, OnlineError> {
        if !self.planned {
            return Err(OnlineError::NoPlan);
        }
        finite("the sample time", t)?;
        let mut s = Sample::default();
        // One sample: the direct evaluation (a table pays off over many).
        let mut z = [0.0; CAP];
        let (segs, t_in) = self.stage_at(t);
        segs[0].eval(t_in, &mut z[..=self.d]);
        let mut prox = [[0.0; 3]; M];
        for k in 0..M - 1 {
            segs[k + 1].eval(t_in, &mut prox[k]);
        }
        self.robot
            .law_motor_torques(self.law, &z[..=self.d], &prox[..M - 1], &mut s.tau);
        let mut joints = [[0.0; 3]; N];
        self.robot
            .law_joints(self.law, &z[..=self.d], &prox[..M - 1], &mut joints);
        for j in 0..N {
            s.q[j] = joints[j][0];
            s.qd[j] = joints[j][1];
            s.qdd[j] = joints[j][2];
        }
        let all = s.tau.iter().chain(&s.q).chain(&s.qd).chain(&s.qdd);
        if all.into_iter().all(|v| v.is_finite()) {
            Ok(s)
        } else {
            Err(OnlineError::NonFiniteOutput { t })
        }
    }

    /// The evaluation tables of `segs` into `tabs`: the law's signal to derivative `d`, the
    /// proximal outputs to 2.
    #[inline]
    fn fill_tables(&self, segs: &[Segment; M], tabs: &mut [Table; M]) {
        for (k, (s, t)) in segs.iter().zip(tabs.iter_mut()).enumerate() {
            s.fill(self.table_orders(k), t);
        }
    }

    /// The derivatives output `k`'s table holds: the law's signal to derivative `d`, a
    /// proximal output to 2.
    #[inline]
    fn table_orders(&self, k: usize) -> usize {
        if k == 0 { self.d + 1 } else { 3 }
    }

    /// The motor torques and the motor joints' speeds of `tabs` at `t`: what the limits look
    /// at, without the joints' full states.
    #[inline]
    fn limited_into(&self, tabs: &[Table; M], t: f64, tau: &mut [f64; M], speed: &mut [f64; M]) {
        self.limited_z(tabs, t, tau, speed);
    }

    /// As [`Online::limited_into`], returning the planned signal's derivatives at `t` (for the
    /// passive deflections of the same instant).
    #[inline]
    fn limited_z(
        &self,
        tabs: &[Table; M],
        t: f64,
        tau: &mut [f64; M],
        speed: &mut [f64; M],
    ) -> [f64; segment::KCAP] {
        let z = tabs[0].eval_all(t);
        let mut prox = [[0.0; 3]; M];
        for k in 0..M - 1 {
            let v = tabs[k + 1].eval_all(t);
            prox[k] = [v[0], v[1], v[2]];
        }
        self.limited_of(&z, &prox, tau, speed);
        z
    }

    /// The motor torques and the motor joints' speeds from the planned signal's derivatives
    /// `z` and the proximal joints' states `prox`.
    #[inline]
    fn limited_of(
        &self,
        z: &[f64],
        prox: &[[f64; 3]; M],
        tau: &mut [f64; M],
        speed: &mut [f64; M],
    ) {
        self.speeds_of(z, prox, speed);
        self.robot
            .law_motor_torques(self.law, &z[..=self.d], &prox[..M - 1], tau);
    }

    /// The motor joints' speeds from the planned signal's derivatives `z` and the proximal
    /// joints' states `prox`.
    #[inline]
    fn speeds_of(&self, z: &[f64], prox: &[[f64; 3]; M], speed: &mut [f64; M]) {
        let mut before = 0.0;
        for k in 0..M - 1 {
            speed[k] = prox[k][1];
            before += prox[k][1];
        }
        let mut thd = 0.0;
        for i in 0..self.d {
            thd += self.th_m0[i] * z[i + 1];
        }
        speed[M - 1] = thd - before;
    }

    /// The passive deflections from the planned signal's derivatives `z` at `t` (the linear
    /// map, or the generated joints from `tabs`) into `out[M..]`.
    #[inline]
    fn deflections_from(&self, tabs: &[Table; M], t: f64, z: &[f64], out: &mut [f64; N]) {
        if self.defl_linear {
            for j in M..N {
                out[j] = (0..=self.d).map(|i| self.defl[j][i] * z[i]).sum();
            }
        } else {
            self.deflections_into(tabs, t, out);
        }
    }

    /// The current plan's peaks at their true extrema, against `limits`.
    ///
    /// # Errors
    /// [`OnlineError::NoPlan`], [`OnlineError::BadLimits`].
    pub fn usage(&self, limits: &[MotorLimit; M]) -> Result<Usage<M>, OnlineError> {
        if !self.planned {
            return Err(OnlineError::NoPlan);
        }
        search::check_limits(limits)?;
        let mut trial = search::Trial::EMPTY;
        let mut grid = search::Grid::ZERO;
        let exact = search::Accuracy::EXACT;
        let first = self.usage_of(&self.segs, limits, exact, &mut trial, &mut grid);
        Ok(match &self.then {
            None => first,
            Some(then) => {
                let second = self.usage_of(then, limits, exact, &mut trial, &mut grid);
                first.merge(&second, self.segs[0].tf)
            }
        })
    }

    /// The motor torques that realise the motor joints' accelerations `qdd_motor` at `(q, qd)`
    /// on the model (the inverse dynamics of the motor rows with the passive joints free): the
    /// `tau` of a [`State`] in position mode, where the servo imposes accelerations.
    pub fn torques_for(&self, q: &[f64; N], qd: &[f64; N], qdd_motor: &[f64; M]) -> [f64; M] {
        tail_torques(self.robot, q, qd, qdd_motor)
    }
}

/// The motor torques that give the motor joints the accelerations `qdd_motor` at `(q, qd)`:
/// `tau_m = M_mm qdd_m + M_mp qdd_p + b_m + g_m` with the passive accelerations from
/// `M_pp qdd_p = -K q_p - C qd_p - b_p - g_p - M_pm qdd_m` (no allocation; NaN where `M_pp` is
/// not positive definite).
fn tail_torques<R: FlatRobot + ?Sized, const N: usize, const M: usize>(
    robot: &R,
    q: &[f64; N],
    qd: &[f64; N],
    qdd_motor: &[f64; M],
) -> [f64; M] {
    const MAXP: usize = 8;
    let mut mm = [[0.0; N]; N];
    robot.mass_matrix(q, mm.as_flattened_mut());
    let (mut b, mut g) = ([0.0; N], [0.0; N]);
    robot.coriolis(q, qd, &mut b);
    robot.gravity(q, &mut g);
    let spec = robot.spec();
    let p = N - M;
    let mut qdd = [0.0; N];
    qdd[..M].copy_from_slice(qdd_motor);
    if p > MAXP {
        return [f64::NAN; M];
    }
    let mut a = [[0.0; MAXP]; MAXP];
    let mut rhs = [0.0; MAXP];
    for r in 0..p {
        let i = M + r;
        let pj = &spec.passive[r];
        let coupling: f64 = (0..M).map(|c| mm[i][c] * qdd[c]).sum();
        rhs[r] = -pj.stiffness * q[i] - pj.damping * qd[i] - b[i] - g[i] - coupling;
        for c in 0..p {
            a[r][c] = mm[i][M + c];
        }
    }
    // Gaussian elimination on the small passive block (positive definite).
    for c in 0..p {
        let piv = a[c][c];
        if !(piv > 0.0) {
            return [f64::NAN; M];
        }
        for r in c + 1..p {
            let f = a[r][c] / piv;
            for k in c..p {
                a[r][k] -= f * a[c][k];
            }
            rhs[r] -= f * rhs[c];
        }
    }
    for c in (0..p).rev() {
        let mut v = rhs[c];
        for k in c + 1..p {
            v -= a[c][k] * rhs[k];
        }
        rhs[c] = v / a[c][c];
    }
    qdd[M..].copy_from_slice(&rhs[..p]);
    core::array::from_fn(|i| (0..N).map(|j| mm[i][j] * qdd[j]).sum::<f64>() + b[i] + g[i])
}
