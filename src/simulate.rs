//! Forward dynamics and simulation of the full nonlinear model of any [`FlatRobot`].
//!
//! The model is
//!
//! ```text
//! M(q) qdd = tau - b(q, qd) - g(q) - K q - C qd
//! ```
//!
//! with `tau` holding the motor torques in entries `0..n-p` and zero in the passive entries, and
//! `K`, `C` diagonal with the stiffness and damping of the passive joints (the last `p` joints)
//! and zero elsewhere. `M`, `b` and `g` come from the robot's own [`FlatRobot`] functions, so a
//! simulation exercises exactly the code being checked; the passive joints come from
//! [`FlatRobot::spec`]. The accelerations are solved with a Cholesky factorisation of `M`
//! (`nalgebra`), never an inverse; an `M` that is not finite, not symmetric or not positive
//! definite is an error ([`SimError::MassMatrix`]).
//!
//! [`integrate`] is an adaptive Dormand-Prince 5(4) integrator (the 5th-order solution is
//! propagated, the embedded 4th-order one estimates the error) that lands exactly on every
//! requested output time and never steps across a breakpoint of the input (it restarts there with
//! a fresh derivative). [`simulate`] uses it on the state `[q, qd, W_motor, D_damper, W_gravity]`:
//! the energy integrals are integrated as extra ODE states, so they are as accurate as the
//! motion itself.
//!
//! # Energy ledger
//! Along any solution of the model,
//!
//! ```text
//! d/dt (T + V_el + V_g) = tau . qd - sum c_j qd_j^2        (T = 1/2 qd^T M qd)
//! ```
//!
//! so `W_motor - D_damper = Δ(T + V_el + V_g)` with `W_motor = ∫ tau . qd dt` over the motors and
//! `D_damper = ∫ sum c_j qd_j^2 dt` over the passive joints. [`Trajectory::energies`] evaluates
//! `T` with the robot's own `M`, `V_el = 1/2 sum k_j q_j^2`, and `V_g` with
//! [`reference::potential_energy`] computed from the [`Spec`] (the trait exposes `g = dV/dq`, not
//! `V`). The integrated `W_gravity = ∫ qd . g(q) dt` uses the robot's `g` and must equal
//! `ΔV_g`: [`EnergyBalance::gravity_mismatch`] flags a `g` that is not the gradient of the spec's
//! potential. The balance as a whole holds only if `b` is consistent with `M` (`qd . b = 1/2
//! qd^T Mdot qd`), so it is a check of the robot's dynamics as well as of the integrator.

use std::fmt;

use nalgebra::{Cholesky, DMatrix, DVector};

use crate::reference;
use crate::robot::{FlatRobot, Spec};

/// What is wrong with a mass matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassMatrixProblem {
    /// An entry is NaN or infinite.
    NotFinite,
    /// `M[row][col]` and `M[col][row]` differ by more than `1e-9` of the largest entry.
    NotSymmetric {
        /// Row of the offending entry (0-based).
        row: usize,
        /// Column of the offending entry (0-based).
        col: usize,
    },
    /// The Cholesky factorisation failed: `M` is not (numerically) positive definite, i.e. a
    /// pivot is not positive or below `1e-12` of its diagonal entry.
    NotPositiveDefinite,
}

impl fmt::Display for MassMatrixProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => write!(f, "has a non-finite entry"),
            Self::NotSymmetric { row, col } => {
                write!(
                    f,
                    "is not symmetric (entries ({row}, {col}) and ({col}, {row}))"
                )
            }
            Self::NotPositiveDefinite => write!(f, "is not positive definite"),
        }
    }
}

/// Why a simulation or integration failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A slice has the wrong length.
    Length {
        /// Which argument, e.g. `"q0"`.
        what: &'static str,
        /// The length the robot implies.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// The robot's spec has more passive joints than joints.
    TooManyPassive {
        /// Number of passive joints.
        passive: usize,
        /// Number of joints.
        joints: usize,
    },
    /// An argument or option is out of range.
    InvalidArgument {
        /// Which argument and what it must be, e.g. `"rtol (finite, >= 0)"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// Output times are not finite, not sorted, or start before the initial time.
    BadOutputTimes,
    /// The mass matrix is unusable.
    MassMatrix {
        /// Time at which it happened, when known (`None` from [`forward_dynamics`]).
        t: Option<f64>,
        /// What is wrong with it.
        problem: MassMatrixProblem,
    },
    /// The state derivative (or the input) became NaN or infinite.
    NonFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// More step attempts than [`IntegratorOptions::max_steps`].
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Number of step attempts (accepted and rejected).
        steps: usize,
    },
    /// The step size fell below what floating point can resolve at `t` (a singularity or an
    /// unattainable tolerance).
    StepTooSmall {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length {
                what,
                expected,
                got,
            } => write!(f, "`{what}` has length {got}, expected {expected}"),
            Self::TooManyPassive { passive, joints } => {
                write!(f, "{passive} passive joints but only {joints} joints")
            }
            Self::InvalidArgument { what, value } => write!(f, "invalid {what}: {value}"),
            Self::BadOutputTimes => write!(
                f,
                "output times must be finite, sorted, and not before the initial time"
            ),
            Self::MassMatrix {
                t: Some(t),
                problem,
            } => {
                write!(f, "the mass matrix at t = {t} s {problem}")
            }
            Self::MassMatrix { t: None, problem } => write!(f, "the mass matrix {problem}"),
            Self::NonFinite { t } => {
                write!(f, "the state derivative is not finite at t = {t} s")
            }
            Self::MaxSteps { t, steps } => write!(
                f,
                "gave up after {steps} step attempts at t = {t} s (raise max_steps or loosen the \
                 tolerances)"
            ),
            Self::StepTooSmall { t, h } => write!(
                f,
                "step size {h} s too small at t = {t} s (singularity or unattainable tolerance)"
            ),
        }
    }
}

impl std::error::Error for SimError {}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    if expected == got {
        Ok(())
    } else {
        Err(SimError::Length {
            what,
            expected,
            got,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Forward dynamics
// ---------------------------------------------------------------------------------------------

/// Evaluation workspace for `M qdd = tau - b - g - K q - C qd`.
struct Model<'r, R: FlatRobot + ?Sized> {
    robot: &'r R,
    n: usize,
    motors: usize,
    /// Stiffness per joint (0 for motor joints).
    k: Vec<f64>,
    /// Damping per joint (0 for motor joints).
    c: Vec<f64>,
    m: Vec<f64>,
    b: Vec<f64>,
    /// Gravity vector of the last evaluation.
    g: Vec<f64>,
}

impl<'r, R: FlatRobot + ?Sized> Model<'r, R> {
    fn new(robot: &'r R) -> Result<Self, SimError> {
        let spec = robot.spec();
        let (n, p) = (spec.dof(), spec.passive_count());
        if p > n {
            return Err(SimError::TooManyPassive {
                passive: p,
                joints: n,
            });
        }
        let mut k = vec![0.0; n];
        let mut c = vec![0.0; n];
        for (i, pj) in spec.passive.iter().enumerate() {
            k[n - p + i] = pj.stiffness;
            c[n - p + i] = pj.damping;
        }
        Ok(Self {
            robot,
            n,
            motors: n - p,
            k,
            c,
            m: vec![0.0; n * n],
            b: vec![0.0; n],
            g: vec![0.0; n],
        })
    }

    /// Accelerations into `qdd`; leaves `g(q)` in `self.g`. Slices must have the right lengths.
    fn accel(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), MassMatrixProblem> {
        let n = self.n;
        self.robot.mass_matrix(q, &mut self.m);
        self.robot.coriolis(q, qd, &mut self.b);
        self.robot.gravity(q, &mut self.g);
        let mut scale = 0.0_f64;
        for x in &self.m {
            if !x.is_finite() {
                return Err(MassMatrixProblem::NotFinite);
            }
            scale = scale.max(x.abs());
        }
        for row in 0..n {
            for col in row + 1..n {
                if (self.m[row * n + col] - self.m[col * n + row]).abs() > 1e-9 * scale {
                    return Err(MassMatrixProblem::NotSymmetric { row, col });
                }
            }
        }
        let mat = DMatrix::from_row_slice(n, n, &self.m);
        let chol = Cholesky::new(mat).ok_or(MassMatrixProblem::NotPositiveDefinite)?;
        {
            let l = chol.l_dirty();
            for j in 0..n {
                let pivot = l[(j, j)];
                if pivot.is_nan() || pivot * pivot <= 1e-12 * self.m[j * n + j] {
                    return Err(MassMatrixProblem::NotPositiveDefinite);
                }
            }
        }
        let mut rhs = DVector::from_fn(n, |i, _| {
            let t = if i < self.motors { tau[i] } else { 0.0 };
            t - self.b[i] - self.g[i] - self.k[i] * q[i] - self.c[i] * qd[i]
        });
        chol.solve_mut(&mut rhs);
        qdd.copy_from_slice(rhs.as_slice());
        Ok(())
    }
}

/// Joint accelerations `qdd` (length `n`) of `robot` at `(q, qd)` (length `n`) under the motor
/// torques `tau_motor` (length `n - p`), from `M qdd = tau - b - g - K q - C qd`.
pub fn forward_dynamics<R: FlatRobot + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    tau_motor: &[f64],
    qdd: &mut [f64],
) -> Result<(), SimError> {
    let mut model = Model::new(robot)?;
    check_len("q", model.n, q.len())?;
    check_len("qd", model.n, qd.len())?;
    check_len("tau_motor", model.motors, tau_motor.len())?;
    check_len("qdd", model.n, qdd.len())?;
    model
        .accel(q, qd, tau_motor, qdd)
        .map_err(|problem| SimError::MassMatrix { t: None, problem })
}

// ---------------------------------------------------------------------------------------------
// Torque inputs
// ---------------------------------------------------------------------------------------------

/// Motor torques as a function of time.
///
/// Closures `Fn(f64, &mut [f64])` implement it with no breakpoints. The integrator evaluates
/// [`TorqueInput::torques`] on each interval between consecutive breakpoints only at times
/// strictly inside it (a time within one ulp of a breakpoint is moved inside), so an input may
/// jump at a breakpoint and the value it returns exactly there does not matter to the
/// integration; it only appears in the recorded samples.
pub trait TorqueInput {
    /// Writes the motor torques at time `t` into `tau` (length `n - p`; it arrives zeroed).
    fn torques(&self, t: f64, tau: &mut [f64]);

    /// Sorted times at which the torques may be discontinuous or have a kink (for example the
    /// end of the motion `t_f`, or the knots of a sampled profile); the integrator restarts at
    /// each of them instead of stepping across. Default: none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }

    /// Number of torques the input provides, if it knows; [`simulate`] then checks it against
    /// the robot's number of motors. Default: `None`.
    fn motors(&self) -> Option<usize> {
        None
    }
}

impl<F: Fn(f64, &mut [f64])> TorqueInput for F {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self(t, tau)
    }
}

/// No motor torque at all (the motor joints are free).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZeroTorque;

impl TorqueInput for ZeroTorque {
    fn torques(&self, _t: f64, tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

/// Any input with extra breakpoints (for example a closure that switches off at `t_f`).
#[derive(Clone, Debug, PartialEq)]
pub struct WithBreakpoints<I> {
    input: I,
    breakpoints: Vec<f64>,
}

impl<I: TorqueInput> WithBreakpoints<I> {
    /// `input` with `extra` breakpoints added to its own (non-finite ones are dropped).
    pub fn new(input: I, extra: &[f64]) -> Self {
        let mut breakpoints: Vec<f64> = input
            .breakpoints()
            .iter()
            .chain(extra)
            .copied()
            .filter(|t| t.is_finite())
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        Self { input, breakpoints }
    }

    /// The wrapped input.
    pub fn input(&self) -> &I {
        &self.input
    }
}

impl<I: TorqueInput> TorqueInput for WithBreakpoints<I> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self.input.torques(t, tau);
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        self.input.motors()
    }
}

/// What a [`SampledProfile`] gives after its last sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AfterEnd {
    /// Zero torque (the motors switch off).
    Zero,
    /// The last sample's value, held.
    Hold,
}

/// Motor torques sampled at a uniform time step from `t = 0`, linearly interpolated between
/// samples.
///
/// Sample `i` is the torque at `t = i * dt`. Before `t = 0` the first sample holds; after the
/// last sample at `t_end = (len - 1) * dt` the profile is zero or holds the last sample
/// ([`AfterEnd`]); at `t_end` itself it is the last sample. Every sample time is a breakpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledProfile {
    dt: f64,
    motors: usize,
    values: Vec<f64>,
    after_end: AfterEnd,
    knots: Vec<f64>,
}

impl SampledProfile {
    /// A profile of `values.len() / motors` samples, row-major (`values[i * motors + j]` is motor
    /// `j` at `t = i * dt`). Errors: `dt` not finite and positive, `motors == 0`, no samples, a
    /// length that is not a multiple of `motors`, or a non-finite value.
    pub fn new(
        dt: f64,
        motors: usize,
        values: Vec<f64>,
        after_end: AfterEnd,
    ) -> Result<Self, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidArgument {
                what: "sample step dt (finite, > 0)",
                value: dt,
            });
        }
        if motors == 0 {
            return Err(SimError::InvalidArgument {
                what: "number of motors of a sampled profile (>= 1)",
                value: 0.0,
            });
        }
        if values.is_empty() || !values.len().is_multiple_of(motors) {
            return Err(SimError::Length {
                what: "values (a non-zero multiple of motors)",
                expected: motors * values.len().div_ceil(motors).max(1),
                got: values.len(),
            });
        }
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(SimError::InvalidArgument {
                what: "sampled torque (finite)",
                value: *bad,
            });
        }
        let len = values.len() / motors;
        let knots = (1..len).map(|i| i as f64 * dt).collect();
        Ok(Self {
            dt,
            motors,
            values,
            after_end,
            knots,
        })
    }

    /// A profile from one slice per sample; every sample must have the same non-zero length.
    pub fn from_samples<S: AsRef<[f64]>>(
        dt: f64,
        samples: &[S],
        after_end: AfterEnd,
    ) -> Result<Self, SimError> {
        let motors = samples.first().map_or(0, |s| s.as_ref().len());
        let mut values = Vec::with_capacity(motors * samples.len());
        for s in samples {
            check_len("sample", motors, s.as_ref().len())?;
            values.extend_from_slice(s.as_ref());
        }
        Self::new(dt, motors, values, after_end)
    }

    /// The sample step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / self.motors
    }

    /// Whether there are no samples (never true for a constructed profile).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Time of the last sample, `(len - 1) * dt`.
    pub fn end_time(&self) -> f64 {
        (self.len() - 1) as f64 * self.dt
    }

    /// Sample `i` (the torques at `t = i * dt`), if it exists.
    pub fn sample(&self, i: usize) -> Option<&[f64]> {
        self.values.get(i * self.motors..(i + 1) * self.motors)
    }
}

impl TorqueInput for SampledProfile {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        let m = self.motors;
        let last = self.len() - 1;
        let row = |i: usize| &self.values[i * m..(i + 1) * m];
        if t > self.end_time() {
            match self.after_end {
                AfterEnd::Zero => tau.iter_mut().take(m).for_each(|x| *x = 0.0),
                AfterEnd::Hold => crate::math::copy_into(tau, row(last)),
            }
            return;
        }
        if t.is_nan() || t <= 0.0 || last == 0 {
            // Before the start (or NaN): the first sample.
            crate::math::copy_into(tau, row(0));
            return;
        }
        let s = t / self.dt;
        let i = (s.floor() as usize).min(last - 1);
        let f = (s - i as f64).clamp(0.0, 1.0);
        let (a, b) = (row(i), row(i + 1));
        for ((x, a), b) in tau.iter_mut().zip(a).zip(b) {
            *x = a + f * (b - a);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.knots
    }

    fn motors(&self) -> Option<usize> {
        Some(self.motors)
    }
}

// ---------------------------------------------------------------------------------------------
// Dormand-Prince 5(4)
// ---------------------------------------------------------------------------------------------

/// Options of the adaptive Dormand-Prince 5(4) integrator.
///
/// A step is accepted when the RMS over the components of `err_i / (atol + rtol * max(|y_i|,
/// |y_new_i|))` is at most 1, where `err_i` is the difference between the embedded 5th- and
/// 4th-order solutions: `rtol` and `atol` bound the local error per step, and the global error
/// is typically a modest multiple of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorOptions {
    /// Relative tolerance (default `1e-10`).
    pub rtol: f64,
    /// Absolute tolerance (default `1e-12`).
    pub atol: f64,
    /// Maximum number of step attempts, accepted and rejected (default `1_000_000`); exceeding it
    /// returns [`SimError::MaxSteps`] instead of running on.
    pub max_steps: usize,
    /// First step size; `None` (default) chooses it automatically (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Largest step size (default infinite).
    pub max_step: f64,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: f64::INFINITY,
        }
    }
}

impl IntegratorOptions {
    fn validate(&self) -> Result<(), SimError> {
        let bad = |what, value| Err(SimError::InvalidArgument { what, value });
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return bad("rtol (finite, >= 0)", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return bad("atol (finite, >= 0)", self.atol);
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return bad("tolerances (rtol and atol not both 0)", 0.0);
        }
        if let Some(h) = self.initial_step
            && !(h.is_finite() && h > 0.0)
        {
            return bad("initial_step (finite, > 0)", h);
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad("max_step (> 0)", self.max_step);
        }
        Ok(())
    }
}

/// Work done by an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The 5th-order weights: stage 7 is evaluated at the new point (FSAL).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Integrates `y' = rhs(t, y)` from `(t0, y0)` and calls `observer(t, y)` at each of the sorted
/// `outputs` (times `>= t0`; integration ends at the last one), landing on each exactly.
///
/// The step never crosses a time in `breakpoints` (any order; those outside `(t0, t_last)` are
/// ignored): the integrator stops there and restarts with a fresh derivative, and on each interval
/// between stops it evaluates `rhs` only at times strictly inside (see [`TorqueInput`]), so a
/// right-hand side that jumps at a breakpoint is integrated as two smooth pieces. Errors from
/// `rhs` are passed through; a step whose error estimate is not finite is rejected and retried
/// with a smaller step.
pub fn integrate<F, O>(
    mut rhs: F,
    t0: f64,
    y0: &[f64],
    outputs: &[f64],
    breakpoints: &[f64],
    options: &IntegratorOptions,
    mut observer: O,
) -> Result<Stats, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    O: FnMut(f64, &[f64]),
{
    options.validate()?;
    if !t0.is_finite() {
        return Err(SimError::InvalidArgument {
            what: "initial time (finite)",
            value: t0,
        });
    }
    if outputs.iter().any(|t| !t.is_finite())
        || outputs.windows(2).any(|w| w[1] < w[0])
        || outputs.first().is_some_and(|&t| t < t0)
    {
        return Err(SimError::BadOutputTimes);
    }
    let mut stats = Stats::default();
    let Some(&t_final) = outputs.last() else {
        return Ok(stats);
    };
    let dim = y0.len();
    let mut y = y0.to_vec();
    let mut oi = 0;
    while oi < outputs.len() && outputs[oi] <= t0 {
        observer(t0, &y);
        oi += 1;
    }
    if oi == outputs.len() {
        return Ok(stats);
    }

    // Hard stops: breakpoints strictly inside (t0, t_final), then t_final.
    let mut stops: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| b.is_finite() && b > t0 && b < t_final)
        .collect();
    stops.sort_by(f64::total_cmp);
    stops.push(t_final);
    // Breakpoints closer than a few ulps are one.
    stops.dedup_by(|b, a| *b - *a <= 16.0 * f64::EPSILON * a.abs().max(b.abs()));
    if let Some(last) = stops.last_mut() {
        *last = t_final;
    }

    let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0; dim]);
    let mut ynew = vec![0.0; dim];
    let mut ystage = vec![0.0; dim];
    let mut h = options.initial_step;
    let mut t = t0;
    let mut attempts = 0usize;
    let mut last_rejected = false;

    for &tb in &stops {
        // Evaluate only inside (ta, tb): nudge by one ulp off each breakpoint.
        let lo = if t == t0 { t0 } else { t.next_up() };
        let hi = tb.next_down().max(lo);
        let clamp = |s: f64| s.clamp(lo, hi);
        rhs(clamp(t), &y, &mut k[0])?;
        stats.evaluations += 1;
        let mut hprop = match h {
            Some(h) => h,
            None => {
                stats.evaluations += 1;
                initial_step(&mut rhs, t, tb, clamp, &y, &k[0], options, &mut ystage)?
            }
        };
        while t < tb {
            let target = tb.min(outputs[oi]);
            let remaining = target - t;
            let mut hs = hprop.min(options.max_step);
            let landing = hs * 1.01 >= remaining;
            if landing {
                hs = remaining;
            }
            attempts += 1;
            if attempts > options.max_steps {
                return Err(SimError::MaxSteps {
                    t,
                    steps: attempts - 1,
                });
            }
            // A step shortened to land on a stop may be as short as it likes.
            if !landing
                && (hs <= 4.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE) || t + hs == t)
            {
                return Err(SimError::StepTooSmall { t, h: hs });
            }
            // Stages 2..7.
            for s in 1..7 {
                for i in 0..dim {
                    let mut acc = 0.0;
                    for (j, kj) in k.iter().enumerate().take(s) {
                        acc += A[s][j] * kj[i];
                    }
                    ystage[i] = y[i] + hs * acc;
                }
                if s == 6 {
                    ynew.copy_from_slice(&ystage);
                }
                rhs(clamp(t + C[s] * hs), &ystage, &mut k[s])?;
                stats.evaluations += 1;
            }
            let mut sum = 0.0;
            for i in 0..dim {
                let mut e = 0.0;
                for (ej, kj) in E.iter().zip(&k) {
                    e += ej * kj[i];
                }
                let sc = options.atol + options.rtol * y[i].abs().max(ynew[i].abs());
                // (An exactly zero error estimate is zero even where the scale is 0.)
                let r = if e == 0.0 { 0.0 } else { hs * e / sc };
                sum += r * r;
            }
            let err = if dim == 0 {
                0.0
            } else {
                (sum / dim as f64).sqrt()
            };
            if err.is_finite() && err <= 1.0 {
                stats.accepted += 1;
                let mut fac = if err == 0.0 {
                    FAC_MAX
                } else {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
                };
                if last_rejected {
                    fac = fac.min(1.0);
                }
                last_rejected = false;
                let hnext = hs * fac;
                // A step shortened to land on a stop says little about the right step size.
                hprop = if landing { hnext.max(hprop) } else { hnext };
                t = if landing { target } else { t + hs };
                std::mem::swap(&mut y, &mut ynew);
                k.swap(0, 6);
                while oi < outputs.len() && outputs[oi] <= t {
                    observer(t, &y);
                    oi += 1;
                }
            } else {
                stats.rejected += 1;
                last_rejected = true;
                let fac = if err.is_finite() {
                    (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, 1.0)
                } else {
                    FAC_MIN
                };
                hprop = hs * fac;
            }
        }
        h = Some(hprop);
    }
    Ok(stats)
}

/// Hairer's initial step heuristic (Hairer, Norsett, Wanner, Solving ODEs I, II.4).
#[allow(clippy::too_many_arguments)]
fn initial_step<F>(
    rhs: &mut F,
    t: f64,
    tb: f64,
    clamp: impl Fn(f64) -> f64,
    y: &[f64],
    f0: &[f64],
    options: &IntegratorOptions,
    work: &mut [f64],
) -> Result<f64, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
{
    let dim = y.len();
    if dim == 0 {
        return Ok((tb - t).min(options.max_step));
    }
    let sc: Vec<f64> = y
        .iter()
        .map(|v| options.atol + options.rtol * v.abs())
        .collect();
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let s: f64 = v.map(|x| x * x).sum();
        (s / dim as f64).sqrt()
    };
    let d0 = rms(&mut y.iter().zip(&sc).map(|(a, s)| a / s));
    let d1 = rms(&mut f0.iter().zip(&sc).map(|(a, s)| a / s));
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 || !d1.is_finite() {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(tb - t).min(options.max_step);
    for i in 0..dim {
        work[i] = y[i] + h0 * f0[i];
    }
    let mut f1 = vec![0.0; dim];
    rhs(clamp(t + h0), work, &mut f1)?;
    let d2 = rms(&mut f1.iter().zip(f0).zip(&sc).map(|((a, b), s)| (a - b) / s)) / h0;
    let dm = d1.max(d2);
    let h1 = if !dm.is_finite() || dm <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dm).powf(0.2)
    };
    Ok((100.0 * h0).min(h1).min(options.max_step))
}

// ---------------------------------------------------------------------------------------------
// Simulation
// ---------------------------------------------------------------------------------------------

/// Options of [`simulate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Integrator tolerances and limits.
    pub integrator: IntegratorOptions,
    /// Output sample step, s (default `1e-3`): samples at `t = i * output_dt` up to `t_end`,
    /// plus `t_end` itself if it is not on that grid.
    pub output_dt: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            integrator: IntegratorOptions::default(),
            output_dt: 1e-3,
        }
    }
}

/// The most output samples [`simulate`] will produce.
pub const MAX_SAMPLES: usize = 100_000_000;

/// One output sample of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Joint angles (length `n`), rad.
    pub q: Vec<f64>,
    /// Joint velocities (length `n`), rad/s.
    pub qd: Vec<f64>,
    /// Motor torques at `t` (length `n - p`), N m, as the input gives them at `t`.
    pub tau: Vec<f64>,
    /// Motor work `∫ tau . qd_motor dt` from the start, J.
    pub motor_work: f64,
    /// Energy dissipated by the dampers, `∫ sum c_j qd_j^2 dt`, J.
    pub damper_dissipation: f64,
    /// `∫ qd . g(q) dt` with the robot's gravity vector, J: the rise of gravitational potential
    /// energy as the robot's `g` implies it.
    pub gravity_work: f64,
}

/// The energies of the arm at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// Time, s.
    pub t: f64,
    /// Kinetic energy `1/2 qd^T M qd` with the robot's `M`, J.
    pub kinetic: f64,
    /// Spring energy `1/2 sum k_j q_j^2`, J.
    pub elastic: f64,
    /// Gravitational potential energy from the spec ([`reference::potential_energy`]), J.
    pub potential: f64,
    /// Motor work since the start, J.
    pub motor_work: f64,
    /// Damper dissipation since the start, J.
    pub damper_dissipation: f64,
    /// `∫ qd . g dt` since the start, J.
    pub gravity_work: f64,
}

impl Energy {
    /// `kinetic + elastic + potential`.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.elastic + self.potential
    }
}

/// How well a trajectory satisfies the energy ledger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyBalance {
    /// Largest `|(W_motor - D_damper) - Δ(T + V_el + V_g)|` over the samples, J.
    pub max_residual: f64,
    /// Largest `|ΔV_g - W_gravity|` over the samples, J.
    pub gravity_mismatch: f64,
    /// Energy scale: the largest `|T| + |V_el| + |ΔV_g| + |W_motor| + |D_damper|` over the
    /// samples, J.
    pub scale: f64,
}

impl EnergyBalance {
    /// `max_residual / scale` (0 when nothing moves).
    pub fn relative(&self) -> f64 {
        if self.scale > 0.0 {
            self.max_residual / self.scale
        } else {
            0.0
        }
    }
}

/// The result of [`simulate`].
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Output samples at the requested times.
    pub samples: Vec<Sample>,
    /// Integrator work.
    pub stats: Stats,
}

impl Trajectory {
    /// Sample times.
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }

    /// The time series of joint `j` (0-based) angle; empty if there is no such joint.
    pub fn joint(&self, j: usize) -> Vec<f64> {
        self.samples
            .iter()
            .filter_map(|s| s.q.get(j).copied())
            .collect()
    }

    /// The energies at every sample; `robot` must be the simulated one.
    pub fn energies<R: FlatRobot + ?Sized>(&self, robot: &R) -> Vec<Energy> {
        let spec = robot.spec();
        self.samples
            .iter()
            .map(|s| Energy {
                t: s.t,
                kinetic: kinetic_energy(robot, &s.q, &s.qd),
                elastic: elastic_energy(&spec, &s.q),
                potential: potential_energy(&spec, &s.q),
                motor_work: s.motor_work,
                damper_dissipation: s.damper_dissipation,
                gravity_work: s.gravity_work,
            })
            .collect()
    }

    /// Checks `W_motor - D_damper = Δ(T + V_el + V_g)` over the whole trajectory.
    pub fn energy_balance<R: FlatRobot + ?Sized>(&self, robot: &R) -> EnergyBalance {
        let e = self.energies(robot);
        let mut out = EnergyBalance {
            max_residual: 0.0,
            gravity_mismatch: 0.0,
            scale: 0.0,
        };
        let Some(e0) = e.first().copied() else {
            return out;
        };
        for x in &e {
            let dv = x.potential - e0.potential;
            let r = (x.motor_work - x.damper_dissipation) - (x.mechanical() - e0.mechanical());
            out.max_residual = out.max_residual.max(r.abs());
            out.gravity_mismatch = out.gravity_mismatch.max((dv - x.gravity_work).abs());
            let s = x.kinetic.abs()
                + x.elastic.abs()
                + dv.abs()
                + x.motor_work.abs()
                + x.damper_dissipation.abs();
            out.scale = out.scale.max(s);
        }
        out
    }
}

/// Kinetic energy `1/2 qd^T M(q) qd` with the robot's own mass matrix (lengths as the robot
/// implies; missing entries read as zero).
pub fn kinetic_energy<R: FlatRobot + ?Sized>(robot: &R, q: &[f64], qd: &[f64]) -> f64 {
    let n = robot.spec().dof();
    let mut m = vec![0.0; n * n];
    robot.mass_matrix(q, &mut m);
    let v = |i: usize| qd.get(i).copied().unwrap_or(0.0);
    let mut t = 0.0;
    for i in 0..n {
        for j in 0..n {
            t += v(i) * m[i * n + j] * v(j);
        }
    }
    0.5 * t
}

/// Spring energy `1/2 sum k_j q_j^2` of the passive joints ([`reference::elastic_energy`]).
pub fn elastic_energy(spec: &Spec, q: &[f64]) -> f64 {
    reference::elastic_energy(spec, q)
}

/// Gravitational potential energy computed from the spec's bodies
/// ([`reference::potential_energy`]).
pub fn potential_energy(spec: &Spec, q: &[f64]) -> f64 {
    reference::potential_energy(spec, q)
}

/// The output times of [`simulate`]: `i * dt` for `i = 0, 1, ...` up to `t_end`, and `t_end`.
fn output_times(t_end: f64, dt: f64) -> Result<Vec<f64>, SimError> {
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(SimError::InvalidArgument {
            what: "t_end (finite, >= 0)",
            value: t_end,
        });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::InvalidArgument {
            what: "output_dt (finite, > 0)",
            value: dt,
        });
    }
    let steps = (t_end / dt * (1.0 + 1e-12)).floor();
    if steps.is_nan() || steps >= MAX_SAMPLES as f64 {
        return Err(SimError::InvalidArgument {
            what: "output_dt (too small for t_end: more than MAX_SAMPLES samples)",
            value: dt,
        });
    }
    let mut times: Vec<f64> = (0..=steps as usize)
        .map(|i| (i as f64 * dt).min(t_end))
        .collect();
    if let Some(&last) = times.last()
        && t_end - last > 1e-9 * dt
    {
        times.push(t_end);
    }
    Ok(times)
}

/// Simulates `robot` from `(q0, qd0)` at `t = 0` to `t_end` under the motor torques of `input`,
/// with samples every `options.output_dt` (and at `t_end`).
///
/// `q0` and `qd0` have length `n`; the input provides `n - p` torques (checked when it reports
/// [`TorqueInput::motors`]). See the [module documentation](self) for the model and the energy
/// ledger.
pub fn simulate<R: FlatRobot + ?Sized, I: TorqueInput + ?Sized>(
    robot: &R,
    input: &I,
    q0: &[f64],
    qd0: &[f64],
    t_end: f64,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    let mut model = Model::new(robot)?;
    let (n, motors) = (model.n, model.motors);
    check_len("q0", n, q0.len())?;
    check_len("qd0", n, qd0.len())?;
    if let Some(m) = input.motors() {
        check_len("input torques", motors, m)?;
    }
    let times = output_times(t_end, options.output_dt)?;
    let mut y0 = Vec::with_capacity(2 * n + 3);
    y0.extend_from_slice(q0);
    y0.extend_from_slice(qd0);
    y0.extend_from_slice(&[0.0; 3]);
    if let Some(bad) = y0.iter().find(|v| !v.is_finite()) {
        return Err(SimError::InvalidArgument {
            what: "initial state (finite)",
            value: *bad,
        });
    }
    let damping = model.c.clone();
    let mut tau = vec![0.0; motors];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), SimError> {
        let (q, rest) = y.split_at(n);
        let qd = &rest[..n];
        tau.fill(0.0);
        input.torques(t, &mut tau);
        let (dq, rest) = dy.split_at_mut(n);
        let (dqd, ledger) = rest.split_at_mut(n);
        model
            .accel(q, qd, &tau, dqd)
            .map_err(|problem| SimError::MassMatrix {
                t: Some(t),
                problem,
            })?;
        dq.copy_from_slice(qd);
        ledger[0] = tau.iter().zip(qd).map(|(a, b)| a * b).sum();
        ledger[1] = damping.iter().zip(qd).map(|(c, v)| c * v * v).sum();
        ledger[2] = model.g.iter().zip(qd).map(|(g, v)| g * v).sum();
        if dy.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SimError::NonFinite { t })
        }
    };
    let mut samples = Vec::with_capacity(times.len());
    let observer = |t: f64, y: &[f64]| {
        let mut tau = vec![0.0; motors];
        input.torques(t, &mut tau);
        samples.push(Sample {
            t,
            q: y[..n].to_vec(),
            qd: y[n..2 * n].to_vec(),
            tau,
            motor_work: y[2 * n],
            damper_dissipation: y[2 * n + 1],
            gravity_work: y[2 * n + 2],
        });
    };
    let stats = integrate(
        rhs,
        0.0,
        &y0,
        &times,
        input.breakpoints(),
        &options.integrator,
        observer,
    )?;
    Ok(Trajectory { samples, stats })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::ReferenceRobot;
    use crate::robot::{Link, PassiveJoint};

    fn link(mass: f64, inertia: f64, length: f64, com: f64, mc: f64, ac: f64) -> Link {
        Link {
            mass,
            inertia,
            length,
            com,
            counterweight_mass: mc,
            counterweight_distance: ac,
        }
    }

    fn robot(links: &[Link], passive: &[PassiveJoint], gravity: f64) -> ReferenceRobot {
        ReferenceRobot::new(&Spec {
            name: "test",
            links,
            passive,
            gravity,
            balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
        })
        .unwrap()
    }

    type Samples = Vec<(f64, Vec<f64>)>;

    fn run_ode(
        rhs: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
        y0: &[f64],
        outputs: &[f64],
        breakpoints: &[f64],
        options: &IntegratorOptions,
    ) -> Result<(Samples, Stats), SimError> {
        let mut out = Vec::new();
        let stats = integrate(rhs, 0.0, y0, outputs, breakpoints, options, |t, y| {
            out.push((t, y.to_vec()))
        })?;
        Ok((out, stats))
    }

    #[test]
    fn exponential_growth_and_decay() {
        let outputs: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        for lambda in [1.0, -1.0, -20.0] {
            let (out, stats) = run_ode(
                |_, y, dy| {
                    dy[0] = lambda * y[0];
                    Ok(())
                },
                &[1.0],
                &outputs,
                &[],
                &IntegratorOptions::default(),
            )
            .unwrap();
            assert_eq!(out.len(), outputs.len());
            let mut worst = 0.0_f64;
            for ((t, y), want_t) in out.iter().zip(&outputs) {
                assert_eq!(t, want_t, "output times are exact");
                let exact = (lambda * t).exp();
                worst = worst.max((y[0] - exact).abs() / (exact + 1e-12 / 1e-10));
            }
            assert!(worst < 2e-9, "lambda {lambda}: relative error {worst:e}");
            assert!(stats.accepted > 0 && stats.evaluations > 6 * stats.accepted);
        }
    }

    #[test]
    fn harmonic_oscillator_twenty_periods() {
        let w = 2.0 * std::f64::consts::PI;
        let outputs: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
        let (out, _) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &outputs,
            &[],
            &IntegratorOptions::default(),
        )
        .unwrap();
        let worst = out
            .iter()
            .map(|(t, y)| {
                (y[0] - (w * t).cos())
                    .abs()
                    .max((y[1] / w + (w * t).sin()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "error {worst:e} after 20 periods");
        // Looser tolerance, looser answer, fewer steps: the tolerance is actually in control.
        let loose = IntegratorOptions {
            rtol: 1e-6,
            atol: 1e-8,
            ..Default::default()
        };
        let (out6, s6) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &[20.0],
            &[],
            &loose,
        )
        .unwrap();
        let e6 = (out6[0].1[0] - 1.0).abs();
        assert!(e6 < 1e-4 && e6 > worst, "rtol 1e-6 error {e6:e}");
        assert!(s6.accepted < 2000);
    }

    #[test]
    fn breakpoints_are_not_stepped_across() {
        // y' = step(t - 0.5) + 2 |t - 0.7|: y(1) = 0.5 + (0.49 + 0.09).
        let f = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t >= 0.5 { 1.0 } else { 0.0 } + 2.0 * (t - 0.7).abs();
            Ok(())
        };
        let (out, stats) = run_ode(
            f,
            &[0.0],
            &[0.25, 1.0],
            &[0.7, 0.5, 3.0, -1.0],
            &Default::default(),
        )
        .unwrap();
        assert_eq!(out[0].0, 0.25);
        assert!((out[0].1[0] - 2.0 * (0.7 * 0.25 - 0.25 * 0.25 / 2.0)).abs() < 1e-15);
        assert!((out[1].1[0] - 1.08).abs() < 1e-14, "{}", out[1].1[0]);
        assert_eq!(stats.rejected, 0, "piecewise polynomial: no step rejected");
        // The value exactly at a breakpoint is never used: a spike there changes nothing.
        let spike = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t == 0.5 { 1e9 } else { 1.0 };
            Ok(())
        };
        let (out, _) = run_ode(spike, &[0.0], &[1.0], &[0.5], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.0).abs() < 1e-14);
        // Without the breakpoint the step is still integrated, at the cost of rejections.
        let (out, stats) = run_ode(f, &[0.0], &[1.0], &[], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.08).abs() < 1e-8);
        assert!(stats.rejected > 0);
    }

    #[test]
    fn integrator_errors_instead_of_hanging() {
        let few = IntegratorOptions {
            max_steps: 10,
            ..Default::default()
        };
        let osc = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[100.0], &[], &few),
            Err(SimError::MaxSteps { steps: 10, .. })
        ));
        // Blow-up at t = 1.
        let blow = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[0] * y[0];
            Ok(())
        };
        let e = run_ode(blow, &[1.0], &[2.0], &[], &Default::default()).unwrap_err();
        assert!(
            matches!(e, SimError::StepTooSmall { .. } | SimError::MaxSteps { .. }),
            "{e}"
        );
        let bad = IntegratorOptions {
            rtol: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[1.0], &[], &bad),
            Err(SimError::InvalidArgument { .. })
        ));
        assert_eq!(
            run_ode(osc, &[1.0, 0.0], &[1.0, 0.5], &[], &Default::default()).unwrap_err(),
            SimError::BadOutputTimes
        );
        // rhs errors pass through.
        let failing = |t: f64, _: &[f64], _: &mut [f64]| Err(SimError::NonFinite { t });
        assert!(matches!(
            run_ode(failing, &[1.0], &[1.0], &[], &Default::default()),
            Err(SimError::NonFinite { .. })
        ));
        // No outputs: nothing to do.
        let (out, stats) = run_ode(osc, &[1.0, 0.0], &[], &[], &Default::default()).unwrap();
        assert!(out.is_empty() && stats.evaluations == 0);
    }

    #[test]
    fn sampled_profile_interpolates_and_ends() {
        let p = SampledProfile::from_samples(
            0.5,
            &[[0.0, 1.0], [2.0, 1.0], [4.0, -1.0]],
            AfterEnd::Zero,
        )
        .unwrap();
        assert_eq!(p.len(), 3);
        assert_eq!(p.end_time(), 1.0);
        assert_eq!(p.breakpoints(), &[0.5, 1.0]);
        assert_eq!(p.motors(), Some(2));
        let at = |p: &SampledProfile, t: f64| {
            let mut tau = [9.0; 2];
            p.torques(t, &mut tau);
            tau
        };
        assert_eq!(at(&p, -1.0), [0.0, 1.0]);
        assert_eq!(at(&p, 0.25), [1.0, 1.0]);
        assert_eq!(at(&p, 0.75), [3.0, 0.0]);
        assert_eq!(at(&p, 1.0), [4.0, -1.0]);
        assert_eq!(at(&p, 1.0f64.next_up()), [0.0, 0.0]);
        let h = SampledProfile::new(0.5, 2, p.values.clone(), AfterEnd::Hold).unwrap();
        assert_eq!(at(&h, 7.0), [4.0, -1.0]);
        assert_eq!(h.sample(1), Some(&[2.0, 1.0][..]));
        assert_eq!(h.sample(3), None);
        assert!(SampledProfile::new(0.0, 1, vec![1.0], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 0, vec![], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 2, vec![1.0; 3], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 1, vec![], AfterEnd::Zero).is_err());
        assert!(SampledProfile::new(0.1, 1, vec![f64::NAN], AfterEnd::Zero).is_err());
        assert!(
            SampledProfile::from_samples(0.1, &[vec![1.0], vec![1.0, 2.0]], AfterEnd::Zero)
                .is_err()
        );
        let one = SampledProfile::new(0.1, 1, vec![3.0], AfterEnd::Zero).unwrap();
        assert_eq!(one.breakpoints(), &[] as &[f64]);
        let mut tau = [0.0];
        one.torques(0.0, &mut tau);
        assert_eq!(tau, [3.0]);
        one.torques(0.05, &mut tau);
        assert_eq!(tau, [0.0]);
        // Integrating the profile itself: exact trapezoid of the samples, then zero.
        let q = SampledProfile::new(
            0.1,
            1,
            (0..11).map(|i| (i * i) as f64).collect(),
            AfterEnd::Zero,
        )
        .unwrap();
        let (out, stats) = run_ode(
            |t, _, dy| {
                q.torques(t, dy);
                Ok(())
            },
            &[0.0],
            &[2.0],
            q.breakpoints(),
            &Default::default(),
        )
        .unwrap();
        let trapezoid: f64 = (0..10)
            .map(|i| 0.05 * ((i * i + (i + 1) * (i + 1)) as f64))
            .sum();
        assert!(
            (out[0].1[0] - trapezoid).abs() < 1e-12,
            "{} vs {trapezoid}",
            out[0].1[0]
        );
        assert_eq!(stats.rejected, 0);
    }

    /// Horizontal 2-link arm, link 2 balanced on its joint (com 0, no counterweight):
    /// constant M = [[J1+J2, J2], [J2, J2]], b = g = 0, so the system is linear.
    /// Returns the robot, J1, J2 and k.
    fn linear_arm(damping: f64) -> (ReferenceRobot, f64, f64, f64) {
        let (m1, i1, a1, ag1) = (0.4, 3e-3, 0.3, 0.12);
        let (m2, i2) = (0.15, 2e-3);
        let k = 0.8;
        let r = robot(
            &[
                link(m1, i1, a1, ag1, 0.0, 0.0),
                link(m2, i2, 0.2, 0.0, 0.0, 0.0),
            ],
            &[PassiveJoint {
                stiffness: k,
                damping,
            }],
            0.0,
        );
        let j1 = i1 + m1 * ag1 * ag1 + m2 * a1 * a1;
        let j2 = i2;
        (r, j1, j2, k)
    }

    /// Times where `x` crosses zero, from cubic Hermite interpolation between samples.
    fn zero_crossings(t: &[f64], x: &[f64], xd: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        for i in 0..t.len() - 1 {
            if x[i] == 0.0 || x[i].signum() == x[i + 1].signum() {
                continue;
            }
            let (t0, h) = (t[i], t[i + 1] - t[i]);
            let herm = |s: f64| {
                let (s2, s3) = (s * s, s * s * s);
                (2.0 * s3 - 3.0 * s2 + 1.0) * x[i]
                    + (s3 - 2.0 * s2 + s) * h * xd[i]
                    + (-2.0 * s3 + 3.0 * s2) * x[i + 1]
                    + (s3 - s2) * h * xd[i + 1]
            };
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if herm(mid).signum() == x[i].signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(t0 + 0.5 * (lo + hi) * h);
        }
        out
    }

    #[test]
    fn linear_two_dof_natural_frequency() {
        let (r, j1, j2, k) = linear_arm(0.0);
        let w = (k * (j1 + j2) / (j1 * j2)).sqrt();
        let t_end = 12.0 * 2.0 * std::f64::consts::PI / w;
        let traj = simulate(
            &r,
            &ZeroTorque,
            &[0.0, 0.1],
            &[0.0, 0.0],
            t_end,
            &Default::default(),
        )
        .unwrap();
        let t = traj.times();
        let x = traj.joint(1);
        let xd: Vec<f64> = traj.samples.iter().map(|s| s.qd[1]).collect();
        let z = zero_crossings(&t, &x, &xd);
        assert!(z.len() >= 20);
        let half_period = (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
        let w_meas = std::f64::consts::PI / half_period;
        let rel = (w_meas - w).abs() / w;
        assert!(rel < 1e-6, "frequency {w_meas} vs {w}: {rel:e}");
        // And the whole motion is the cosine; link 1 counter-rotates (zero total momentum).
        for s in &traj.samples {
            let exact = 0.1 * (w * s.t).cos();
            assert!(
                (s.q[1] - exact).abs() < 1e-9,
                "t {}: {} vs {exact}",
                s.t,
                s.q[1]
            );
            // (J1+J2) qd1 + J2 qd2 = 0  =>  q1 = -J2/(J1+J2) q2 + const.
            let q1_exact = -j2 / (j1 + j2) * (s.q[1] - 0.1);
            assert!((s.q[0] - q1_exact).abs() < 1e-9);
        }
    }

    #[test]
    fn linear_two_dof_damped_decay() {
        let c = 4e-3;
        let (r, j1, j2, k) = linear_arm(c);
        let mu = j1 * j2 / (j1 + j2);
        let wn = (k / mu).sqrt();
        let sigma = c / (2.0 * mu);
        let zeta = sigma / wn;
        let wd = (wn * wn - sigma * sigma).sqrt();
        let t_end = 8.0 * 2.0 * std::f64::consts::PI / wd;
        let opts = SimOptions {
            output_dt: 2e-3,
            ..Default::default()
        };
        let traj = simulate(&r, &ZeroTorque, &[0.0, 0.1], &[0.0, 0.0], t_end, &opts).unwrap();
        for s in &traj.samples {
            let exact =
                0.1 * (-sigma * s.t).exp() * ((wd * s.t).cos() + sigma / wd * (wd * s.t).sin());
            assert!(
                (s.q[1] - exact).abs() < 1e-9,
                "t {}: {} vs {exact}",
                s.t,
                s.q[1]
            );
        }
        // Peaks of q2: zeros of qd2 (Hermite with qdd2 from the forward dynamics).
        let t = traj.times();
        let v: Vec<f64> = traj.samples.iter().map(|s| s.qd[1]).collect();
        let a: Vec<f64> = traj
            .samples
            .iter()
            .map(|s| {
                let mut qdd = [0.0; 2];
                forward_dynamics(&r, &s.q, &s.qd, &[0.0], &mut qdd).unwrap();
                qdd[1]
            })
            .collect();
        let peaks_t = zero_crossings(&t, &v, &a);
        // Peak values from the samples' Hermite interpolant of q2 at the peak times.
        let q2 = traj.joint(1);
        let value_at = |tp: f64| {
            let i = t.partition_point(|&x| x <= tp) - 1;
            let (h, s) = (t[i + 1] - t[i], (tp - t[i]) / (t[i + 1] - t[i]));
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * q2[i]
                + (s3 - 2.0 * s2 + s) * h * v[i]
                + (-2.0 * s3 + 3.0 * s2) * q2[i + 1]
                + (s3 - s2) * h * v[i + 1]
        };
        let maxima: Vec<f64> = peaks_t
            .iter()
            .map(|&tp| value_at(tp))
            .filter(|x| *x > 0.0)
            .collect();
        assert!(maxima.len() >= 6);
        let delta_exact = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
        for pair in maxima.windows(2) {
            let delta = (pair[0] / pair[1]).ln();
            let rel = (delta - delta_exact).abs() / delta_exact;
            assert!(
                rel < 1e-6,
                "log decrement {delta} vs {delta_exact}: {rel:e}"
            );
        }
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
        let last = traj.samples.last().unwrap();
        assert!(last.damper_dissipation > 0.0 && last.motor_work == 0.0);
    }

    fn three_link_vertical() -> ReferenceRobot {
        robot(
            &[
                link(1.2, 0.02, 0.4, 0.18, 0.0, 0.0),
                link(0.8, 0.01, 0.3, 0.12, 0.3, 0.05),
                link(0.4, 0.004, 0.2, 0.07, 0.1, 0.03),
            ],
            &[PassiveJoint {
                stiffness: 3.0,
                damping: 0.02,
            }],
            9.81,
        )
    }

    #[test]
    fn energy_balance_three_link_vertical() {
        let r = three_link_vertical();
        let input = |t: f64, tau: &mut [f64]| {
            tau[0] = 6.0 + 2.0 * (3.0 * t).sin();
            tau[1] = 1.0 * (5.0 * t).cos();
        };
        let traj = simulate(
            &r,
            &input,
            &[-1.2, 0.4, 0.2],
            &[0.5, 0.0, -1.0],
            3.0,
            &Default::default(),
        )
        .unwrap();
        assert_eq!(traj.samples.len(), 3001);
        assert_eq!(traj.samples[3000].t, 3.0);
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-8, "{bal:?} rel {:e}", bal.relative());
        assert!(bal.gravity_mismatch < 1e-8 * bal.scale, "{bal:?}");
        let last = traj.samples.last().unwrap();
        assert!(last.motor_work.abs() > 0.1 && last.damper_dissipation > 1e-3);
        assert_eq!(last.tau, vec![6.0 + 2.0 * 9.0f64.sin(), 15.0f64.cos()]);
        // The equations of motion hold at every sample: ID(q, qd, qdd) + K q + C qd = tau.
        let spec = r.spec();
        for s in traj.samples.iter().step_by(97) {
            let mut qdd = [0.0; 3];
            forward_dynamics(&r, &s.q, &s.qd, &s.tau, &mut qdd).unwrap();
            let id = reference::inverse_dynamics_checked(&spec, &s.q, &s.qd, &qdd).unwrap();
            let want = [s.tau[0], s.tau[1], -3.0 * s.q[2] - 0.02 * s.qd[2]];
            for (a, b) in id.iter().zip(want) {
                assert!((a - b).abs() < 1e-11 * (1.0 + b.abs()));
            }
        }
    }

    #[test]
    fn energy_balance_with_sampled_profile_that_switches_off() {
        let r = three_link_vertical();
        let dt = 0.01;
        let samples: Vec<[f64; 2]> = (0..=50)
            .map(|i| {
                let t = i as f64 * dt;
                [8.0 * (4.0 * t).sin() + 3.0, -1.5 * (6.0 * t).sin()]
            })
            .collect();
        let profile = SampledProfile::from_samples(dt, &samples, AfterEnd::Zero).unwrap();
        let opts = SimOptions {
            output_dt: 0.004,
            ..Default::default()
        };
        let traj = simulate(&r, &profile, &[-1.0, 0.3, 0.0], &[0.0; 3], 1.0, &opts).unwrap();
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-8, "{bal:?} rel {:e}", bal.relative());
        // After the profile ends the motors do no work.
        let w_end = traj.samples.iter().find(|s| s.t >= 0.5).unwrap().motor_work;
        assert!((traj.samples.last().unwrap().motor_work - w_end).abs() < 1e-13);
        assert!(traj.samples.last().unwrap().tau == vec![0.0, 0.0]);
    }

    /// A robot whose mass matrix is whatever the test says.
    struct Bad(Vec<f64>, Vec<Link>);
    impl FlatRobot for Bad {
        fn spec(&self) -> Spec<'_> {
            Spec {
                name: "bad",
                links: &self.1,
                passive: &[],
                gravity: 0.0,
                balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
            }
        }
        fn mass_matrix(&self, _q: &[f64], m: &mut [f64]) {
            m.copy_from_slice(&self.0);
        }
        fn coriolis(&self, _q: &[f64], _qd: &[f64], b: &mut [f64]) {
            b.fill(0.0);
        }
        fn gravity(&self, _q: &[f64], g: &mut [f64]) {
            g.fill(0.0);
        }
        fn tip(&self, _q: &[f64]) -> [f64; 2] {
            [0.0; 2]
        }
        fn motor_torques(&self, _p: &[[f64; 3]], _tt: f64, _ta: f64, _tau: &mut [f64]) {}
    }

    #[test]
    fn unusable_mass_matrix_is_an_error() {
        let links = vec![link(1.0, 0.1, 1.0, 0.5, 0.0, 0.0); 2];
        let cases = [
            (
                vec![1.0, 2.0, 2.0, 1.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 0.0, 0.0, 0.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 1.0, 1.0, 1.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 0.5, 0.0, 1.0],
                MassMatrixProblem::NotSymmetric { row: 0, col: 1 },
            ),
            (vec![f64::NAN, 0.0, 0.0, 1.0], MassMatrixProblem::NotFinite),
        ];
        for (m, problem) in cases {
            let bad = Bad(m, links.clone());
            let mut qdd = [0.0; 2];
            assert_eq!(
                forward_dynamics(&bad, &[0.0; 2], &[0.0; 2], &[0.0; 2], &mut qdd),
                Err(SimError::MassMatrix { t: None, problem })
            );
            let e = simulate(
                &bad,
                &ZeroTorque,
                &[0.0; 2],
                &[0.0; 2],
                1.0,
                &Default::default(),
            )
            .unwrap_err();
            assert_eq!(
                e,
                SimError::MassMatrix {
                    t: Some(0.0),
                    problem
                }
            );
            assert!(!e.to_string().is_empty());
        }
        let good = Bad(vec![2.0, 1.0, 1.0, 2.0], links);
        let mut qdd = [0.0; 2];
        forward_dynamics(&good, &[0.0; 2], &[0.0; 2], &[3.0, 0.0], &mut qdd).unwrap();
        assert!((qdd[0] - 2.0).abs() < 1e-15 && (qdd[1] + 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let r = three_link_vertical();
        let o = SimOptions::default();
        let z = ZeroTorque;
        assert!(matches!(
            simulate(&r, &z, &[0.0; 2], &[0.0; 3], 1.0, &o),
            Err(SimError::Length { what: "q0", .. })
        ));
        assert!(matches!(
            simulate(&r, &z, &[0.0; 3], &[0.0; 3], -1.0, &o),
            Err(SimError::InvalidArgument { .. })
        ));
        assert!(matches!(
            simulate(&r, &z, &[0.0; 3], &[f64::NAN; 3], 1.0, &o),
            Err(SimError::InvalidArgument { .. })
        ));
        let tiny = SimOptions {
            output_dt: 1e-12,
            ..o
        };
        assert!(simulate(&r, &z, &[0.0; 3], &[0.0; 3], 1e6, &tiny).is_err());
        let p = SampledProfile::new(0.1, 3, vec![0.0; 3], AfterEnd::Zero).unwrap();
        assert!(matches!(
            simulate(&r, &p, &[0.0; 3], &[0.0; 3], 1.0, &o),
            Err(SimError::Length {
                what: "input torques",
                expected: 2,
                got: 3
            })
        ));
        let nan_input = |_: f64, tau: &mut [f64]| tau[0] = f64::NAN;
        assert!(matches!(
            simulate(&r, &nan_input, &[0.0; 3], &[0.0; 3], 1.0, &o),
            Err(SimError::NonFinite { .. })
        ));
        let mut qdd = [0.0; 3];
        assert!(forward_dynamics(&r, &[0.0; 3], &[0.0; 3], &[0.0; 3], &mut qdd).is_err());
        // t_end = 0: just the initial sample; a t_end off the output grid is still sampled.
        let t0 = simulate(&r, &z, &[0.0; 3], &[0.0; 3], 0.0, &o).unwrap();
        assert_eq!(t0.samples.len(), 1);
        let odd = simulate(&r, &z, &[0.0; 3], &[0.0; 3], 0.0105, &o).unwrap();
        assert_eq!(odd.times().last(), Some(&0.0105));
        assert_eq!(odd.samples.len(), 12);
    }

    #[test]
    fn works_through_trait_objects_and_close_breakpoints() {
        let r = three_link_vertical();
        let robot: &dyn FlatRobot = &r;
        let f = |t: f64, tau: &mut [f64]| tau[0] = if t < 0.2 { 5.0 } else { 0.0 };
        let w = WithBreakpoints::new(f, &[0.2, 0.2 + 1e-15, 0.2 + 3e-16, 0.1]);
        let input: &dyn TorqueInput = &w;
        let opts = SimOptions {
            output_dt: 0.01,
            ..Default::default()
        };
        let traj = simulate(robot, input, &[-1.0, 0.3, 0.0], &[0.0; 3], 0.4, &opts).unwrap();
        assert_eq!(traj.samples.len(), 41);
        assert!(traj.energy_balance(robot).relative() < 1e-9);
    }

    #[test]
    fn with_breakpoints_merges() {
        let f = |t: f64, tau: &mut [f64]| tau[0] = if t < 0.3 { 1.0 } else { 0.0 };
        let w = WithBreakpoints::new(f, &[0.3, f64::NAN, 0.1, 0.3]);
        assert_eq!(w.breakpoints(), &[0.1, 0.3]);
        let p = SampledProfile::new(0.2, 1, vec![0.0, 1.0, 2.0], AfterEnd::Zero).unwrap();
        let wp = WithBreakpoints::new(p, &[0.3]);
        assert_eq!(wp.breakpoints(), &[0.2, 0.3, 0.4]);
        assert_eq!(wp.motors(), Some(1));
        let mut tau = [0.0];
        wp.torques(0.1, &mut tau);
        assert!((tau[0] - 0.5).abs() < 1e-15);
        w.input()(0.0, &mut tau);
        assert_eq!(tau[0], 1.0);
    }
}
