//! Torque laws for the balanced tail, computed numerically from the [`Spec`].
//!
//! # The tail
//! With `p` passive joints the tail is links `m0 = n-p ..= n` (1-based). Because those links are
//! balanced (`S_k = 0`, see `physics.md`), their rows of the equations of motion are linear in the
//! absolute angles: `J_k thdd_k = tau_k - tau_{k+1}`, with
//! `J_k = I_Gk + m_k a_Gk^2 + m_ck a_ck^2 + D_k a_k^2`, `D_k = sum_{l>k} (m_l + m_cl)`,
//! `tau_{n+1} = 0` and, at a passive joint, `tau_j = -k_j q_j - c_j qd_j`. In the Laplace domain
//! (zero initial conditions), from the tip inward:
//!
//! ```text
//! TH_n = Y1,  T_n = J_n s^2 Y1,  Q_n = -T_n / (k_n + c_n s),  TH_{n-1} = TH_n - Q_n,
//! T_{n-1} = T_n + J_{n-1} s^2 TH_{n-1},  Q_{n-1} = -T_{n-1} / (k_{n-1} + c_{n-1} s),  ...
//! ```
//!
//! down to the torque `T_{m0} = J_{m0} s^2 TH_{m0} + T_{m0+1}` that the last motor passes to the
//! tail (the "tail torque"; an unbalanced link 1 adds its gravity term on top, which
//! [`FlatRobot::motor_torques`] does).
//!
//! # The laws
//! - [`Law::Order`]`(M)` expands every factor `(k_j + c_j s)^-1 = k_j^-1 sum_m (-c_j s / k_j)^m`
//!   and keeps the terms of total order `<= M` in the damping coefficients (replace every `c_j` by
//!   `eps c_j`, expand in `eps`, keep `eps^0 ..= eps^M`, set `eps = 1`). The tail torque, the
//!   absolute tail angles and the passive angles are then polynomials in `s` acting on `y1`:
//!   `tail_torque(t) = sum_d a_d y1^(d)(t)` ([`TailPolynomials`]).
//!   [`Law::Frictionless`] is `Order(0)` (paper eq. 5 for `p = 1`), [`Law::FirstOrder`] is
//!   `Order(1)` (paper eq. 14).
//! - [`Law::Exact`] keeps every `(k_j + c_j s)^-1` as the first-order filter it is
//!   ([`ExactTail`]): the passive joints then follow `c_j qd_j + k_j q_j = -T_j` exactly from
//!   rest, and the tail torque goes on after `t_f` while the passive joints relax.
//!
//! # Smoothness
//! A truncated law of order `M` uses `y1` up to derivative `d = 2p + 2 + M` (`2p + 2` without
//! friction). The torque is continuous and starts and ends at zero only if `y1^(d)` is continuous
//! and zero at both ends, so the rest-to-rest polynomial for `y1` needs `r >= d`, degree
//! `2d + 1` ([`min_degree`]; `p = 1`: 9 frictionless, 11 first order, as in the paper).

use core::fmt;

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::plan::{Plan, PlanError, RestToRest};
use crate::{FlatRobot, Spec};

/// Default balance tolerance, m: how far the centre of mass of a balanced assembly (links
/// `k ..= n` with counterweights) may sit off joint `k`, `|S_k| / (m_k + m_ck + D_k)`. The same
/// default as the YAML descriptions' `balance_tolerance` (0.1 mm); like the generated models,
/// the laws then take the static moments as exactly zero.
pub const BALANCE_TOLERANCE: f64 = 1e-4;

/// After `t_f` the exact law's tail torque counts as negligible once it stays below this
/// fraction of its peak ([`Motion::end_time`]).
pub const NEGLIGIBLE_TORQUE_FRACTION: f64 = 1e-9;

/// Most samples [`Motion::sample`] produces.
pub const MAX_SAMPLES: usize = 10_000_000;

/// A torque law for the passive tail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Law {
    /// No friction compensation: `Order(0)` (paper eq. 5 for `p = 1`).
    Frictionless,
    /// First-order friction compensation: `Order(1)` (paper eq. 14 for `p = 1`).
    FirstOrder,
    /// The damping expansion kept up to total order `M` in the damping coefficients (see the
    /// module documentation).
    Order(usize),
    /// No truncation: the passive joints as exact first-order filters.
    Exact,
}

impl Law {
    /// The truncation order `M` of a truncated law; `None` for [`Law::Exact`].
    pub fn truncation_order(self) -> Option<usize> {
        match self {
            Law::Frictionless => Some(0),
            Law::FirstOrder => Some(1),
            Law::Order(m) => Some(m),
            Law::Exact => None,
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Law::Frictionless => f.write_str("frictionless"),
            Law::FirstOrder => f.write_str("first-order friction compensation"),
            Law::Order(m) => write!(f, "order-{m} friction compensation"),
            Law::Exact => f.write_str("exact friction compensation"),
        }
    }
}

/// The highest derivative of `y1` that the law uses with `passive` passive joints:
/// `2p + 2 + M` for a truncated law of order `M`; for [`Law::Exact`] the frictionless `2p + 2`
/// (its torque tends to the frictionless one as the damping goes to zero).
pub fn derivative_order(law: Law, passive: usize) -> usize {
    let base = passive.saturating_mul(2).saturating_add(2);
    base.saturating_add(law.truncation_order().unwrap_or(0))
}

/// The lowest degree of the rest-to-rest polynomial for `y1` that the law accepts with
/// `passive` passive joints: `2 d + 1` with `d` = [`derivative_order`], so that `y1^(d)` is
/// continuous and zero at both ends. `p = 1`: frictionless 9, first order 11, order `M`
/// `9 + 2M`, exact 9.
///
/// For [`Law::Exact`] with damping the torque itself would be continuous with degree 7 already
/// (it uses `y1` up to the third derivative and the filtered passive angle), but as `c -> 0` it
/// becomes the frictionless torque, which needs degree `4p + 5`; with less the exact torque has
/// steep transients of duration `~ c / k` at both ends. So the exact law asks for the same degree
/// as the frictionless one.
pub fn min_degree(law: Law, passive: usize) -> usize {
    derivative_order(law, passive)
        .saturating_mul(2)
        .saturating_add(1)
}

/// Why a torque law could not be set up or evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum LawError {
    /// The arm has no passive joint, so there is no tail to compensate.
    NoPassiveJoint,
    /// The arm has no motor (`p >= n`).
    NoMotor {
        /// Number of joints `n`.
        joints: usize,
        /// Number of passive joints `p`.
        passive: usize,
    },
    /// A parameter of the arm is NaN or infinite.
    NonFinite {
        /// Which parameter.
        what: String,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be non-negative (mass, inertia, damping) is negative.
    Negative {
        /// Which parameter.
        what: String,
        /// Its value.
        value: f64,
    },
    /// A tail link's inertia `J_k` is not positive.
    NonPositiveInertia {
        /// The link, 1-based.
        link: usize,
        /// `J_k`, kg m^2.
        value: f64,
    },
    /// A passive joint's stiffness is not positive.
    NonPositiveStiffness {
        /// The joint, 1-based.
        joint: usize,
        /// `k_j`, N m/rad.
        value: f64,
    },
    /// A tail link is not balanced: links `k ..= n` do not have their centre of mass on joint
    /// `k` within the tolerance.
    Unbalanced {
        /// The link `k`, 1-based.
        link: usize,
        /// Its static moment `S_k = m_k a_Gk - m_ck a_ck + D_k a_k`, kg m.
        static_moment: f64,
        /// Offset of the centre of mass of links `k ..= n` from joint `k`, m.
        offset: f64,
        /// The allowed offset, m.
        tolerance: f64,
        /// The counterweight moment `m_ck a_ck = m_k a_Gk + D_k a_k` that would balance it,
        /// kg m.
        needed_moment: f64,
        /// The counterweight distance of the link, m.
        counterweight_distance: f64,
    },
    /// The plan is for another arm.
    PlanMismatch {
        /// Joints of the plan.
        plan_joints: usize,
        /// Passive joints of the plan.
        plan_passive: usize,
        /// Joints of the robot.
        robot_joints: usize,
        /// Passive joints of the robot.
        robot_passive: usize,
    },
    /// The `y1` polynomial is not smooth enough for the law.
    DegreeTooLow {
        /// The law.
        law: Law,
        /// The degree of the plan's `y1` polynomial.
        degree: usize,
        /// The lowest degree the law accepts.
        minimum: usize,
    },
    /// [`TailPolynomials`] were asked for the exact law, which is not a polynomial in `s`.
    NotPolynomial,
    /// The exact law cannot be evaluated accurately for this damping.
    ExactIllConditioned {
        /// The smallest relaxation time `c_j / k_j` of the damped passive joints, s.
        shortest: f64,
        /// The largest, s.
        longest: f64,
        /// The motion time, s.
        tf: f64,
    },
    /// The plan could not be built.
    Plan(PlanError),
    /// The sampling rate is not a positive finite number.
    BadRate {
        /// The rate given, Hz.
        rate: f64,
    },
    /// Sampling would produce too many samples.
    TooManySamples {
        /// Samples requested.
        samples: f64,
    },
    /// A time is NaN or infinite.
    BadTime {
        /// The time given, s.
        t: f64,
    },
    /// An output slice has the wrong length.
    WrongLength {
        /// Which slice.
        what: &'static str,
        /// The length needed.
        expected: usize,
        /// The length given.
        found: usize,
    },
}

impl fmt::Display for LawError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LawError::NoPassiveJoint => f.write_str(
                "the arm has no passive joint: a tail torque law needs at least one passive \
                 joint (p >= 1) at the end of the chain",
            ),
            LawError::NoMotor { joints, passive } => write!(
                f,
                "an arm with {joints} joints and {passive} passive joints has no motor: the \
                 number of passive joints must be less than the number of joints"
            ),
            LawError::NonFinite { what, value } => {
                write!(f, "{what} is {value}: it must be a finite number")
            }
            LawError::Negative { what, value } => {
                write!(f, "{what} is {value}: it must be zero or positive")
            }
            LawError::NonPositiveInertia { link, value } => write!(
                f,
                "link {link} has inertia J = {value} kg m^2 about its joint: a tail link needs \
                 J > 0 (give it a positive mass or barycentric inertia)"
            ),
            LawError::NonPositiveStiffness { joint, value } => write!(
                f,
                "passive joint {joint} has stiffness {value} N m/rad: it must be greater than 0"
            ),
            LawError::Unbalanced {
                link,
                static_moment,
                offset,
                tolerance,
                needed_moment,
                counterweight_distance,
            } => {
                write!(
                    f,
                    "link {link} is not balanced: the centre of mass of links {link}..n is {:.4} \
                     mm off joint {link} (S_{link} = m a_G - m_c a_c + D a = {static_moment:e} kg \
                     m; tolerance {:.4} mm), but it must be on the joint for the tail to be \
                     differentially flat; a counterweight with m_c a_c = {needed_moment:e} kg m \
                     would balance it",
                    offset * 1e3,
                    tolerance * 1e3
                )?;
                if *counterweight_distance > 0.0 && *needed_moment >= 0.0 {
                    write!(
                        f,
                        " (m_c = {:e} kg at the given a_c = {counterweight_distance} m)",
                        needed_moment / counterweight_distance
                    )?;
                }
                Ok(())
            }
            LawError::PlanMismatch {
                plan_joints,
                plan_passive,
                robot_joints,
                robot_passive,
            } => write!(
                f,
                "the plan is for {plan_joints} joints with {plan_passive} passive, but the robot \
                 has {robot_joints} joints with {robot_passive} passive"
            ),
            LawError::DegreeTooLow {
                law,
                degree,
                minimum,
            } => write!(
                f,
                "the y1 polynomial has degree {degree}, too low for the {law} law: it needs \
                 degree {minimum} or more (odd), so that every derivative of y1 the torque uses \
                 is continuous and zero at both ends"
            ),
            LawError::NotPolynomial => f.write_str(
                "the exact law is not a polynomial in s: use a truncated law (Frictionless, \
                 FirstOrder, Order(M)) for tail polynomials, or ExactTail for the exact one",
            ),
            LawError::ExactIllConditioned {
                shortest,
                longest,
                tf,
            } => write!(
                f,
                "the exact law cannot be evaluated accurately for passive joints whose \
                 relaxation times c/k range from {shortest:e} s to {longest:e} s with t_f = {tf} \
                 s: use a truncated law, or damping whose relaxation times are all below about \
                 t_f / 50 or all above about t_f / 4000"
            ),
            LawError::Plan(e) => write!(f, "{e}"),
            LawError::BadRate { rate } => write!(
                f,
                "sampling rate {rate} Hz is not valid: it must be a finite number greater than 0"
            ),
            LawError::TooManySamples { samples } => write!(
                f,
                "sampling would produce {samples:e} samples, more than the {MAX_SAMPLES} allowed: \
                 lower the rate"
            ),
            LawError::BadTime { t } => write!(f, "time {t} s is not a finite number"),
            LawError::WrongLength {
                what,
                expected,
                found,
            } => write!(f, "{what} has length {found}, but {expected} is needed"),
        }
    }
}

impl std::error::Error for LawError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LawError::Plan(e) => Some(e),
            _ => None,
        }
    }
}

impl From<PlanError> for LawError {
    fn from(e: PlanError) -> Self {
        LawError::Plan(e)
    }
}

/// The tail's parameters, checked.
#[derive(Clone, Debug, PartialEq)]
struct TailParams {
    /// First tail link `m0 = n - p`, 1-based.
    m0: usize,
    /// `J_{m0} ..= J_n`.
    j: Vec<f64>,
    /// Stiffness of joints `m0+1 ..= n`.
    k: Vec<f64>,
    /// Damping of joints `m0+1 ..= n`.
    c: Vec<f64>,
}

impl TailParams {
    fn new(spec: &Spec) -> Result<Self, LawError> {
        Self::with_tolerance(spec, BALANCE_TOLERANCE)
    }

    fn with_tolerance(spec: &Spec, tolerance: f64) -> Result<Self, LawError> {
        let n = spec.dof();
        let p = spec.passive_count();
        if p == 0 {
            return Err(LawError::NoPassiveJoint);
        }
        if p >= n {
            return Err(LawError::NoMotor {
                joints: n,
                passive: p,
            });
        }
        let m0 = n - p;
        spec.check_parameters(m0 - 1).map_err(|b| {
            if b.not_finite {
                LawError::NonFinite {
                    what: b.what(),
                    value: b.value,
                }
            } else {
                LawError::Negative {
                    what: b.what(),
                    value: b.value,
                }
            }
        })?;
        let mut k_s = Vec::with_capacity(p);
        let mut c_s = Vec::with_capacity(p);
        for (i, pj) in spec.passive.iter().enumerate() {
            let joint = m0 + 1 + i;
            if pj.stiffness <= 0.0 {
                return Err(LawError::NonPositiveStiffness {
                    joint,
                    value: pj.stiffness,
                });
            }
            k_s.push(pj.stiffness);
            c_s.push(pj.damping);
        }
        let mut j_s = Vec::with_capacity(p + 1);
        for idx in (m0 - 1)..n {
            let l = &spec.links[idx];
            let distal: f64 = spec.links[idx + 1..]
                .iter()
                .map(|d| d.mass + d.counterweight_mass)
                .sum();
            let j = l.inertia
                + l.mass * l.com * l.com
                + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance
                + distal * l.length * l.length;
            let link = idx + 1;
            if !(j > 0.0 && j.is_finite()) {
                return Err(LawError::NonPositiveInertia { link, value: j });
            }
            // Link 1 turns about the fixed base: its static moment enters only gravity, which
            // the robot's recursion adds; every other tail link must be balanced.
            if link >= 2 {
                let forward = l.mass * l.com + distal * l.length;
                let s = forward - l.counterweight_mass * l.counterweight_distance;
                let offset = s / (l.mass + l.counterweight_mass + distal);
                if offset.is_nan() || tolerance.is_nan() || offset.abs() > tolerance {
                    return Err(LawError::Unbalanced {
                        link,
                        static_moment: s,
                        offset,
                        tolerance,
                        needed_moment: forward,
                        counterweight_distance: l.counterweight_distance,
                    });
                }
            }
            j_s.push(j);
        }
        Ok(TailParams {
            m0,
            j: j_s,
            k: k_s,
            c: c_s,
        })
    }

    fn p(&self) -> usize {
        self.k.len()
    }
}

/// The inertias `J_{m0} ..= J_n` of the tail links about their joints (with the distal mass
/// lumped at the next joint), kg m^2, after checking that the tail is balanced. For `p = 1` the
/// paper's `I*_n = J_n` and `I*_{n-1} = J_{n-1} + J_n`.
///
/// # Errors
/// No passive joint or no motor, non-finite or negative parameters, `J_k <= 0`, a non-positive
/// stiffness, or a tail link (other than link 1) whose assembly's centre of mass is more than
/// [`BALANCE_TOLERANCE`] off its joint ([`LawError::Unbalanced`]).
pub fn tail_inertias(spec: &Spec) -> Result<Vec<f64>, LawError> {
    Ok(TailParams::new(spec)?.j)
}

/// The nonzero natural frequencies (rad/s, ascending) of the tail with the last motor's torque
/// zero and no damping: rows `m0 ..= n`, `J thdd + K th = 0` in the absolute angles, `K` the
/// chain stiffness (`k_j` between `th_{j-1}` and `th_j`). The rigid rotation of the whole tail
/// (frequency 0) is left out, so there are `p` of them. For `p = 1` this is the paper's eq. 19,
/// `w_n = sqrt(k_n I*_{n-1} / (I*_n (I*_{n-1} - I*_n)))`.
///
/// # Errors
/// As [`tail_inertias`].
pub fn tail_natural_frequencies(spec: &Spec) -> Result<Vec<f64>, LawError> {
    let tail = TailParams::new(spec)?;
    let size = tail.j.len();
    let mut kmat = DMatrix::<f64>::zeros(size, size);
    for (i, k) in tail.k.iter().enumerate() {
        // Joint m0+1+i joins tail links i and i+1.
        kmat[(i, i)] += k;
        kmat[(i + 1, i + 1)] += k;
        kmat[(i, i + 1)] -= k;
        kmat[(i + 1, i)] -= k;
    }
    let inv_sqrt: Vec<f64> = tail.j.iter().map(|j| 1.0 / j.sqrt()).collect();
    let sym = DMatrix::from_fn(size, size, |r, c| inv_sqrt[r] * kmat[(r, c)] * inv_sqrt[c]);
    let eig = SymmetricEigen::try_new(sym, 1e-15, 10_000).ok_or(LawError::NonFinite {
        what: "tail stiffness/inertia eigenproblem (did not converge)".to_string(),
        value: f64::NAN,
    })?;
    let mut w2: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    // The chain is connected (every k_j > 0), so exactly one eigenvalue is the rigid mode.
    Ok(w2.iter().skip(1).map(|v| v.max(0.0).sqrt()).collect())
}

/// A polynomial in `s` whose coefficients are polynomials in the damping scale `eps`, truncated
/// after `eps^M`: `c[o][d]` multiplies `eps^o s^d`.
#[derive(Clone, Debug)]
struct EpsPoly {
    c: Vec<Vec<f64>>,
}

impl EpsPoly {
    fn zero(order: usize) -> Self {
        EpsPoly {
            c: vec![Vec::new(); order + 1],
        }
    }

    fn one(order: usize) -> Self {
        let mut p = Self::zero(order);
        p.c[0] = vec![1.0];
        p
    }

    fn add_scaled(&mut self, other: &EpsPoly, f: f64) {
        for (a, b) in self.c.iter_mut().zip(&other.c) {
            if a.len() < b.len() {
                a.resize(b.len(), 0.0);
            }
            for (x, y) in a.iter_mut().zip(b) {
                *x += f * y;
            }
        }
    }

    fn times_s2(&self) -> Self {
        EpsPoly {
            c: self
                .c
                .iter()
                .map(|v| {
                    if v.is_empty() {
                        Vec::new()
                    } else {
                        let mut w = vec![0.0, 0.0];
                        w.extend_from_slice(v);
                        w
                    }
                })
                .collect(),
        }
    }

    /// `self * (k + eps c s)^-1`, truncated: `(1/k) sum_m (-c/k)^m eps^m s^m`.
    fn over_spring(&self, k: f64, c: f64) -> Self {
        let order = self.c.len() - 1;
        let mut out = Self::zero(order);
        for o in 0..=order {
            let mut acc: Vec<f64> = Vec::new();
            let mut factor = 1.0 / k;
            for m in 0..=o {
                let src = &self.c[o - m];
                if !src.is_empty() && factor != 0.0 {
                    if acc.len() < src.len() + m {
                        acc.resize(src.len() + m, 0.0);
                    }
                    for (d, v) in src.iter().enumerate() {
                        acc[d + m] += factor * v;
                    }
                }
                factor *= -c / k;
            }
            out.c[o] = acc;
        }
        out
    }

    /// The coefficients in `s` at `eps = 1`, without trailing zeros.
    fn collapse(&self) -> Vec<f64> {
        let len = self.c.iter().map(Vec::len).max().unwrap_or(0);
        let mut out = vec![0.0; len];
        for v in &self.c {
            for (o, x) in out.iter_mut().zip(v) {
                *o += x;
            }
        }
        while out.last() == Some(&0.0) {
            out.pop();
        }
        out
    }
}

/// Applies a polynomial in `s` to `y1`: `sum_d a[d] y1^(d + shift)` with `y[k] = y1^(k)`
/// (missing derivatives count as zero).
fn apply(a: &[f64], y: &[f64], shift: usize) -> f64 {
    a.iter()
        .enumerate()
        .map(|(d, ad)| ad * y.get(d + shift).copied().unwrap_or(0.0))
        .sum()
}

/// The tail relations of a truncated law as polynomials in `s` acting on `y1`: a quantity `x`
/// with coefficients `a` is `x(t) = sum_d a[d] y1^(d)(t)`.
#[derive(Clone, Debug, PartialEq)]
pub struct TailPolynomials {
    /// First tail link `m0 = n - p` (1-based): the joint of the last motor.
    pub first_link: usize,
    /// Truncation order `M` in the damping coefficients.
    pub order: usize,
    /// The tail torque `J_{m0} thdd_{m0} + tau_{m0+1}` that the last motor passes to the tail.
    pub torque: Vec<f64>,
    /// The absolute angles `th_{m0} ..= th_n` (`theta[i]` is `th_{m0+i}`; `th_n = y1`).
    pub theta: Vec<Vec<f64>>,
    /// The passive joint angles `q_{m0+1} ..= q_n` (`passive[i]` is `q_{m0+1+i}`).
    pub passive: Vec<Vec<f64>>,
}

impl TailPolynomials {
    /// The tail relations of a truncated `law` for the arm `spec`.
    ///
    /// # Errors
    /// [`LawError::NotPolynomial`] for [`Law::Exact`]; otherwise as [`tail_inertias`].
    pub fn new(spec: &Spec, law: Law) -> Result<Self, LawError> {
        let order = law.truncation_order().ok_or(LawError::NotPolynomial)?;
        let tail = TailParams::new(spec)?;
        Ok(Self::from_params(&tail, order))
    }

    fn from_params(tail: &TailParams, order: usize) -> Self {
        let p = tail.p();
        let mut theta = vec![EpsPoly::zero(order); p + 1];
        let mut passive = vec![EpsPoly::zero(order); p];
        theta[p] = EpsPoly::one(order);
        // Torque through joint m0 + p = n (the passive joint's torque tau_n).
        let mut torque = theta[p].times_s2();
        torque
            .c
            .iter_mut()
            .for_each(|v| v.iter_mut().for_each(|x| *x *= tail.j[p]));
        for t in (1..=p).rev() {
            let mut q = torque.over_spring(tail.k[t - 1], tail.c[t - 1]);
            q.c.iter_mut()
                .for_each(|v| v.iter_mut().for_each(|x| *x = -*x));
            let mut th = theta[t].clone();
            th.add_scaled(&q, -1.0);
            torque.add_scaled(&th.times_s2(), tail.j[t - 1]);
            passive[t - 1] = q;
            theta[t - 1] = th;
        }
        TailPolynomials {
            first_link: tail.m0,
            order,
            torque: torque.collapse(),
            theta: theta.iter().map(EpsPoly::collapse).collect(),
            passive: passive.iter().map(EpsPoly::collapse).collect(),
        }
    }

    /// The highest derivative of `y1` any relation uses (the highest nonzero coefficient
    /// degree), including the second derivative of the angles that the joint state needs.
    pub fn derivative_order(&self) -> usize {
        let top = |a: &Vec<f64>| a.len().saturating_sub(1);
        let angles = self
            .theta
            .iter()
            .chain(&self.passive)
            .map(|a| top(a) + 2)
            .max()
            .unwrap_or(0);
        top(&self.torque).max(angles)
    }

    /// The tail state for `y[k] = y1^(k)(t)`.
    fn state(&self, y: &[f64]) -> TailState {
        let triple = |a: &[f64]| [apply(a, y, 0), apply(a, y, 1), apply(a, y, 2)];
        TailState {
            torque: apply(&self.torque, y, 0),
            theta: self.theta.iter().map(|a| triple(a)).collect(),
            passive: self.passive.iter().map(|a| triple(a)).collect(),
        }
    }
}

/// The tail at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct TailState {
    /// The tail torque `J_{m0} thdd_{m0} + tau_{m0+1}`, N m.
    pub torque: f64,
    /// `[th, thd, thdd]` of the absolute angles `th_{m0} ..= th_n`.
    pub theta: Vec<[f64; 3]>,
    /// `[q, qd, qdd]` of the passive joints `m0+1 ..= n`.
    pub passive: Vec<[f64; 3]>,
}

/// Gauss-Legendre nodes on `(0, 1)` and weights summing to 1.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 1..=n {
        let mut x = (core::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push(((1.0 - x) / 2.0, w / 2.0));
    }
    out
}

/// Matrix exponential by scaling and squaring of a Taylor series (small matrices; never
/// panics: a non-finite input gives NaN).
fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    if n == 1 {
        return DMatrix::from_element(1, 1, a[(0, 0)].exp());
    }
    let norm = (0..n)
        .map(|c| a.column(c).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm.is_finite() {
        return DMatrix::from_element(n, n, f64::NAN);
    }
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.25 && squarings < 2000 {
        scale *= 0.5;
        squarings += 1;
    }
    let b = a * scale;
    let mut term = DMatrix::<f64>::identity(n, n);
    let mut sum = term.clone();
    for k in 1..=20 {
        term = &term * &b / k as f64;
        sum += &term;
    }
    for _ in 0..squarings {
        sum = &sum * &sum;
    }
    sum
}

/// A linear functional on the "jet" `(w_0 ..= w_D, x^(0), x^(1), ...)`: `w_d` the normalised
/// derivatives `t_f^d y1^(d)`, `x^(i)` the `i`-th normalised derivative of the filter states.
#[derive(Clone, Debug, PartialEq)]
struct Jet {
    w: Vec<f64>,
    x: Vec<Vec<f64>>,
}

impl Jet {
    fn zero(nw: usize) -> Self {
        Jet {
            w: vec![0.0; nw],
            x: Vec::new(),
        }
    }

    fn y1(nw: usize) -> Self {
        let mut j = Self::zero(nw);
        if let Some(w) = j.w.first_mut() {
            *w = 1.0;
        }
        j
    }

    fn state(nw: usize, ns: usize, s: usize) -> Self {
        let mut j = Self::zero(nw);
        let mut x0 = vec![0.0; ns];
        x0[s] = 1.0;
        j.x.push(x0);
        j
    }

    /// The functional of the derivative (with respect to `tau`).
    fn derivative(&self) -> Self {
        let mut w = vec![0.0; self.w.len()];
        let len = w.len();
        if len > 1 {
            w[1..].copy_from_slice(&self.w[..len - 1]);
        }
        let mut x = Vec::with_capacity(self.x.len() + 1);
        if !self.x.is_empty() {
            x.push(vec![0.0; self.x[0].len()]);
            x.extend(self.x.iter().cloned());
        }
        Jet { w, x }
    }

    fn add_scaled(&mut self, other: &Jet, f: f64) {
        for (a, b) in self.w.iter_mut().zip(&other.w) {
            *a += f * b;
        }
        if self.x.len() < other.x.len() {
            let ns = other.x[0].len();
            self.x.resize(other.x.len(), vec![0.0; ns]);
        }
        for (a, b) in self.x.iter_mut().zip(&other.x) {
            for (u, v) in a.iter_mut().zip(b) {
                *u += f * v;
            }
        }
    }

    fn scaled(&self, f: f64) -> Self {
        let mut j = Jet::zero(self.w.len());
        j.add_scaled(self, f);
        j
    }

    fn eval(&self, w: &[f64], x: &[DVector<f64>]) -> f64 {
        let mut v: f64 = self.w.iter().zip(w).map(|(a, b)| a * b).sum();
        for (a, xi) in self.x.iter().zip(x) {
            v += a.iter().zip(xi.iter()).map(|(u, z)| u * z).sum::<f64>();
        }
        v
    }
}

/// How [`ExactTail`] computes its filter states.
#[derive(Clone, Debug)]
enum Solver {
    /// No damped joint: every passive angle is algebraic.
    Algebraic,
    /// Polynomial particular solution plus the homogeneous decay (small damping).
    Series {
        /// `x_p(tau) = P w(tau)`.
        p_mat: DMatrix<f64>,
        /// `x(0) - P w(0+)`.
        h0: DVector<f64>,
    },
    /// Exact stepping on a uniform grid with Gauss-Legendre quadrature of the forcing
    /// (large damping).
    Stepping {
        /// Grid step in `tau`.
        step: f64,
        /// `x` at the grid points `0, step, ..., 1`.
        grid: Vec<DVector<f64>>,
    },
}

/// Gauss-Legendre points per quadrature step of [`Solver::Stepping`].
const GL_POINTS: usize = 16;
/// Largest loss of relative accuracy accepted from the series solution's cancellation.
const SERIES_MAX_AMPLIFICATION: f64 = 1e6;
/// Most grid steps of [`Solver::Stepping`].
const MAX_STEPS: usize = 8192;

/// The exact law: the passive joints as the first-order filters `c_j qd_j + k_j q_j = -T_j`
/// (no truncation of `(k_j + c_j s)^-1`), for any number `p >= 1` of passive joints, starting
/// from rest at `t = 0`.
///
/// With `th_n = y1` prescribed, the tail is a cascade of first-order filters from the tip inward
/// (only real poles `-k_j / c_j`). Each damped joint's angle is a filter state `x_j`; a joint with
/// `c_j = 0` is algebraic, `q_j = -T_j / k_j`, so with no damping at all the exact law is the
/// frictionless one. Every tail quantity is a linear function of `y1`'s derivatives and the
/// states' derivatives. The states are computed in normalised time `tau = t / t_f`:
/// - small damping (relaxation times `c_j / k_j` short compared with `t_f / degree`): the
///   polynomial particular solution `x_p = P w` (for `p = 1`,
///   `q_p = -(J_n/k) sum_m (-c/k)^m y1^(2+m)`) plus the homogeneous decay from `x(0) = 0`, with
///   their derivatives taken term by term (no division by small `c`);
/// - otherwise (where the series cancels badly): exact stepping of the linear system on a grid,
///   `x(tau + h) = e^(A h) x(tau) + int e^(A (h - s)) B w(tau + s) ds`, the integral by
///   16-point Gauss-Legendre quadrature.
///
/// After `t_f` `y1` is constant and the states decay as `e^(A (tau - 1))`; so does the tail
/// torque, which the motor must keep applying ([`ExactTail::end_time`]).
///
/// Starting from rest has a price: `q(0) = 0` while the polynomial particular solution does not
/// vanish at `0` (it contains `y1`'s derivatives above `r`), so the torque carries a fast
/// homogeneous term `~ e^(-k t / c)` at the start, and `q(t_f) != 0` relaxes the same way after
/// `t_f`. Both shrink quickly with the degree of `y1`: for the paper's 2-DOF (`c/k = 7.2 ms`,
/// `t_f = 0.6 s`) the start-up term is 42 % of the peak torque with degree 9, 9 % with 11, 2 %
/// with 13, 0.6 % with 15 and 0.05 % with 21 (`q(t_f)` = 2.4e-3, 5.6e-4, 1.5e-4, 4.6e-5,
/// 2.2e-6 rad).
#[derive(Clone, Debug)]
pub struct ExactTail {
    m0: usize,
    tf: f64,
    y1: RestToRest,
    nw: usize,
    ns: usize,
    /// Full first-order system on `z = (w, x)` (normalised time).
    a_bar: DMatrix<f64>,
    a_hat: DMatrix<f64>,
    b: DMatrix<f64>,
    /// Highest state derivative any output needs.
    order: usize,
    torque: Jet,
    theta: Vec<[Jet; 3]>,
    passive: Vec<[Jet; 3]>,
    solver: Solver,
    /// `x(1)`.
    x_end: DVector<f64>,
    w_end: Vec<f64>,
    peak: f64,
    end_time: f64,
    nodes: Vec<(f64, f64)>,
}

impl ExactTail {
    /// The exact law for the arm `spec` driven by the planned `y1`.
    ///
    /// # Errors
    /// As [`tail_inertias`], and [`LawError::ExactIllConditioned`] when damped joints with very
    /// short and very long relaxation times are mixed so that neither method is accurate
    /// (`p >= 2` only; one damped joint is always handled).
    pub fn new(spec: &Spec, y1: &RestToRest) -> Result<Self, LawError> {
        let tail = TailParams::new(spec)?;
        Self::from_params(&tail, y1)
    }

    fn from_params(tail: &TailParams, y1: &RestToRest) -> Result<Self, LawError> {
        let p = tail.p();
        let tf = y1.duration();
        let nw = y1.degree() + 1;
        let ns = tail.c.iter().filter(|c| **c > 0.0).count();
        let dim = nw + ns;
        let jn: Vec<f64> = tail.j.iter().map(|j| j / (tf * tf)).collect();

        // First-order system on z = (w, x): the w rows shift, the state rows are filled tip
        // first.
        let mut a_bar = DMatrix::<f64>::zeros(dim, dim);
        for d in 0..nw - 1 {
            a_bar[(d, d + 1)] = 1.0;
        }
        let row_times = |l: &DVector<f64>, a: &DMatrix<f64>| -> DVector<f64> { a.tr_mul(l) };

        let mut th_z = vec![DVector::<f64>::zeros(dim); p + 1];
        th_z[p][0] = 1.0;
        let mut th_j = vec![Jet::zero(nw); p + 1];
        th_j[p] = Jet::y1(nw);
        let mut q_j = vec![Jet::zero(nw); p];
        let mut next_state = 0;
        let mut lambdas = Vec::new();
        for t in (1..=p).rev() {
            let mut tz = DVector::<f64>::zeros(dim);
            let mut tj = Jet::zero(nw);
            for u in t..=p {
                let d2 = row_times(&row_times(&th_z[u], &a_bar), &a_bar);
                tz += d2 * jn[u];
                tj.add_scaled(&th_j[u].derivative().derivative(), jn[u]);
            }
            let (k, c) = (tail.k[t - 1], tail.c[t - 1]);
            let (qz, qj) = if c > 0.0 {
                let s = next_state;
                next_state += 1;
                // c/t_f x' + k x = -T  =>  x' = (t_f/c) (-T - k x)
                let mut row = tz * (-tf / c);
                row[nw + s] -= tf * k / c;
                a_bar.set_row(nw + s, &row.transpose());
                lambdas.push(c / (k * tf));
                let mut e = DVector::<f64>::zeros(dim);
                e[nw + s] = 1.0;
                (e, Jet::state(nw, ns, s))
            } else {
                (tz * (-1.0 / k), tj.scaled(-1.0 / k))
            };
            th_z[t - 1] = &th_z[t] - &qz;
            let mut th = th_j[t].clone();
            th.add_scaled(&qj, -1.0);
            th_j[t - 1] = th;
            q_j[t - 1] = qj;
        }
        let mut torque = Jet::zero(nw);
        for (u, th) in th_j.iter().enumerate() {
            torque.add_scaled(&th.derivative().derivative(), jn[u]);
        }
        let triple = |j: &Jet| {
            let d1 = j.derivative();
            let d2 = d1.derivative();
            [j.clone(), d1, d2]
        };
        let theta: Vec<[Jet; 3]> = th_j.iter().map(triple).collect();
        let passive: Vec<[Jet; 3]> = q_j.iter().map(triple).collect();
        let order = theta
            .iter()
            .chain(&passive)
            .flat_map(|t| t.iter())
            .chain(core::iter::once(&torque))
            .map(|j| j.x.len())
            .max()
            .unwrap_or(0);

        let a_hat = a_bar.view((nw, nw), (ns, ns)).into_owned();
        let b = a_bar.view((nw, 0), (ns, nw)).into_owned();
        let mut w_end = vec![0.0; nw];
        w_end[0] = y1.end();

        let mut me = ExactTail {
            m0: tail.m0,
            tf,
            y1: y1.clone(),
            nw,
            ns,
            a_bar,
            a_hat,
            b,
            order,
            torque,
            theta,
            passive,
            solver: Solver::Algebraic,
            x_end: DVector::zeros(ns),
            w_end,
            peak: 0.0,
            end_time: tf,
            nodes: gauss_legendre(GL_POINTS),
        };
        if ns > 0 {
            me.solver = match me.series_solver() {
                Some(s) => s,
                None => {
                    let shortest = lambdas.iter().copied().fold(f64::INFINITY, f64::min);
                    let longest = lambdas.iter().copied().fold(0.0, f64::max);
                    let steps = (2.0 / shortest).ceil();
                    if steps.is_nan() || steps > MAX_STEPS as f64 {
                        return Err(LawError::ExactIllConditioned {
                            shortest: shortest * tf,
                            longest: longest * tf,
                            tf,
                        });
                    }
                    me.stepping_solver((steps as usize).max(64))
                }
            };
            me.x_end = me.states_at(1.0, 0).swap_remove(0);
        }
        me.finish_end_time(&lambdas);
        Ok(me)
    }

    /// Normalised derivatives of `y1`'s polynomial piece at `tau` in `[0, 1]`.
    fn w_at(&self, tau: f64) -> Vec<f64> {
        let mut w = vec![0.0; self.nw];
        self.y1.eval_normalised(tau, &mut w);
        w
    }

    /// The series solver, or `None` if its cancellation would lose too much accuracy.
    fn series_solver(&self) -> Option<Solver> {
        let (ns, nw) = (self.ns, self.nw);
        let lu = self.a_hat.clone().lu();
        // G_m = A^-(m+1) B; P[:, e] = -sum_m G_m[:, e - m].
        let mut g = lu.solve(&self.b)?;
        let mut terms: Vec<DMatrix<f64>> = Vec::with_capacity(nw);
        let mut p_mat = DMatrix::<f64>::zeros(ns, nw);
        for m in 0..nw {
            for e in m..nw {
                for s in 0..ns {
                    p_mat[(s, e)] -= g[(s, e - m)];
                }
            }
            terms.push(g.clone());
            g = lu.solve(&g)?;
        }
        if p_mat.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let w0 = DVector::from_vec(self.w_at(0.0));
        let h0 = -(&p_mat * &w0);
        // Amplification: sum of |terms| over the largest |x|, on a grid.
        let mut abs_max = vec![0.0_f64; ns];
        let mut val_max = vec![0.0_f64; ns];
        for i in 0..=128 {
            let tau = i as f64 / 128.0;
            let w = DVector::from_vec(self.w_at(tau));
            let e = expm(&(&self.a_hat * tau));
            let hom = &e * &h0;
            let x = &p_mat * &w + &hom;
            for s in 0..ns {
                let mut a = hom[s].abs();
                for (m, gm) in terms.iter().enumerate() {
                    for e_idx in m..nw {
                        a += (gm[(s, e_idx - m)] * w[e_idx]).abs();
                    }
                }
                abs_max[s] = abs_max[s].max(a);
                val_max[s] = val_max[s].max(x[s].abs());
            }
        }
        let worst = abs_max
            .iter()
            .zip(&val_max)
            .map(|(a, v)| if *a == 0.0 { 1.0 } else { a / v })
            .fold(1.0, f64::max);
        (worst <= SERIES_MAX_AMPLIFICATION).then_some(Solver::Series { p_mat, h0 })
    }

    fn stepping_solver(&self, steps: usize) -> Solver {
        let step = 1.0 / steps as f64;
        let nodes = &self.nodes;
        let e_step = expm(&(&self.a_hat * step));
        let kernels: Vec<DMatrix<f64>> = nodes
            .iter()
            .map(|(xi, _)| expm(&(&self.a_hat * (step * (1.0 - xi)))))
            .collect();
        let mut grid = Vec::with_capacity(steps + 1);
        let mut x = DVector::<f64>::zeros(self.ns);
        grid.push(x.clone());
        for g in 0..steps {
            let t0 = g as f64 * step;
            let mut next = &e_step * &x;
            for ((xi, wt), ker) in nodes.iter().zip(&kernels) {
                let w = DVector::from_vec(self.w_at(t0 + step * xi));
                next += ker * (&self.b * w) * (wt * step);
            }
            x = next;
            grid.push(x.clone());
        }
        Solver::Stepping { step, grid }
    }

    /// `x^(i)(tau)` for `i = 0 ..= order` (derivatives with respect to `tau`).
    fn states_at(&self, tau: f64, order: usize) -> Vec<DVector<f64>> {
        let ns = self.ns;
        if ns == 0 || tau <= 0.0 {
            return vec![DVector::zeros(ns); order + 1];
        }
        match &self.solver {
            Solver::Algebraic => vec![DVector::zeros(ns); order + 1],
            Solver::Series { p_mat, h0 } => {
                let (w, hom0) = if tau <= 1.0 {
                    (self.w_at(tau), expm(&(&self.a_hat * tau)) * h0)
                } else {
                    let pw = p_mat * DVector::from_column_slice(&self.w_end);
                    (
                        self.w_end.clone(),
                        expm(&(&self.a_hat * (tau - 1.0))) * (&self.x_end - pw),
                    )
                };
                let mut out = Vec::with_capacity(order + 1);
                let mut hom = hom0;
                for i in 0..=order {
                    let shifted = DVector::from_iterator(
                        self.nw,
                        (0..self.nw).map(|d| w.get(d + i).copied().unwrap_or(0.0)),
                    );
                    out.push(p_mat * shifted + &hom);
                    hom = &self.a_hat * hom;
                }
                out
            }
            Solver::Stepping { step, grid } => {
                let (x, w) = if tau <= 1.0 {
                    let g = ((tau / step).floor() as usize).min(grid.len() - 1);
                    let t0 = g as f64 * step;
                    let delta = tau - t0;
                    let mut x = expm(&(&self.a_hat * delta)) * &grid[g];
                    if delta > 0.0 {
                        for &(xi, wt) in &self.nodes {
                            let w = DVector::from_vec(self.w_at(t0 + delta * xi));
                            x += expm(&(&self.a_hat * (delta * (1.0 - xi))))
                                * (&self.b * w)
                                * (wt * delta);
                        }
                    }
                    (x, self.w_at(tau))
                } else {
                    // Constant y1 after t_f: B w_end = 0 (the passive joints feel only the
                    // derivatives of y1), so the states just decay.
                    (
                        expm(&(&self.a_hat * (tau - 1.0))) * &self.x_end,
                        self.w_end.clone(),
                    )
                };
                let mut z = DVector::<f64>::zeros(self.nw + ns);
                z.rows_mut(0, self.nw).copy_from_slice(&w);
                z.rows_mut(self.nw, ns).copy_from(&x);
                let mut out = Vec::with_capacity(order + 1);
                for _ in 0..=order {
                    out.push(z.rows(self.nw, ns).into_owned());
                    z = &self.a_bar * z;
                }
                out
            }
        }
    }

    fn finish_end_time(&mut self, lambdas: &[f64]) {
        let samples = 2000;
        self.peak = (0..=samples)
            .map(|i| self.torque_at(i as f64 / samples as f64).abs())
            .fold(0.0, f64::max);
        self.end_time = self.tf;
        if self.ns == 0 || self.peak.is_nan() || self.peak <= 0.0 {
            return;
        }
        let longest = lambdas.iter().copied().fold(0.0, f64::max);
        let threshold = NEGLIGIBLE_TORQUE_FRACTION * self.peak;
        // After tau = 1 the torque is L e^(A (tau - 1)) x(1); bound it by sum |L_s| |x_s|.
        let l: DVector<f64> = {
            let mut l = DVector::<f64>::zeros(self.ns);
            let mut power = DMatrix::<f64>::identity(self.ns, self.ns);
            for xi in &self.torque.x {
                let coef = DVector::from_column_slice(xi);
                l += power.tr_mul(&coef);
                power = &self.a_hat * power;
            }
            l
        };
        let bound =
            |x: &DVector<f64>| -> f64 { l.iter().zip(x.iter()).map(|(a, b)| (a * b).abs()).sum() };
        let h = longest / 4.0;
        let e_h = expm(&(&self.a_hat * h));
        let mut x = self.x_end.clone();
        let mut tau = 1.0;
        let mut last_above = if bound(&x) > threshold {
            Some(1.0)
        } else {
            None
        };
        for _ in 0..1_000_000 {
            x = &e_h * x;
            tau += h;
            let b = bound(&x);
            if b > threshold {
                last_above = Some(tau);
            } else if last_above.is_none_or(|t| tau - t > 60.0 * longest) {
                break;
            }
        }
        let Some(t_above) = last_above else {
            return;
        };
        // Bisect the last crossing in [t_above, t_above + h].
        let at = |tau: f64| bound(&(expm(&(&self.a_hat * (tau - 1.0))) * &self.x_end));
        let (mut lo, mut hi) = (t_above, t_above + h);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if at(mid) > threshold {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.end_time = hi * self.tf;
    }

    fn torque_at(&self, tau: f64) -> f64 {
        let (w, x) = self.jet_at(tau, self.torque.x.len().saturating_sub(1));
        self.torque.eval(&w, &x)
    }

    fn jet_at(&self, tau: f64, order: usize) -> (Vec<f64>, Vec<DVector<f64>>) {
        let w = if tau <= 0.0 {
            let mut w = vec![0.0; self.nw];
            w[0] = self.y1.start();
            w
        } else if tau <= 1.0 {
            self.w_at(tau)
        } else {
            self.w_end.clone()
        };
        (w, self.states_at(tau, order))
    }

    /// The tail at time `t` (before `0` at rest).
    pub fn state(&self, t: f64) -> TailState {
        let tau = t / self.tf;
        let (w, x) = self.jet_at(tau, self.order);
        let (s1, s2) = (1.0 / self.tf, 1.0 / (self.tf * self.tf));
        let triple = |j: &[Jet; 3]| {
            [
                j[0].eval(&w, &x),
                j[1].eval(&w, &x) * s1,
                j[2].eval(&w, &x) * s2,
            ]
        };
        TailState {
            torque: self.torque.eval(&w, &x),
            theta: self.theta.iter().map(triple).collect(),
            passive: self.passive.iter().map(triple).collect(),
        }
    }

    /// The tail torque at time `t`, N m.
    pub fn torque(&self, t: f64) -> f64 {
        self.torque_at(t / self.tf)
    }

    /// The largest `|tail torque|` during the motion `[0, t_f]` (on a grid of 2001 points).
    pub fn peak_torque(&self) -> f64 {
        self.peak
    }

    /// The time after which `|tail torque|` stays below [`NEGLIGIBLE_TORQUE_FRACTION`] of its
    /// peak, s (`t_f` when nothing goes on after it, for example without damping).
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// First tail link `m0 = n - p`, 1-based.
    pub fn first_link(&self) -> usize {
        self.m0
    }

    /// Whether the filter states use the stepping solver (large damping) rather than the
    /// series solution.
    pub fn uses_stepping(&self) -> bool {
        matches!(self.solver, Solver::Stepping { .. })
    }
}

/// The tail model a [`Motion`] uses.
#[derive(Clone, Debug)]
enum Tail {
    Truncated(TailPolynomials, usize),
    Exact(Box<ExactTail>),
}

/// Joint angles, velocities and accelerations of all `n` joints at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// `q_1 ..= q_n`, rad.
    pub q: Vec<f64>,
    /// `qd_1 ..= qd_n`, rad/s.
    pub qd: Vec<f64>,
    /// `qdd_1 ..= qdd_n`, rad/s^2.
    pub qdd: Vec<f64>,
}

/// Motor torques sampled at a uniform step from `t = 0` to the motion's end time.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The sample step, s.
    pub dt: f64,
    /// Sample times `0, dt, 2 dt, ...` up to the first one at or after [`Motion::end_time`].
    pub t: Vec<f64>,
    /// `tau[i]` is the vector of the `n - p` motor torques at `t[i]`, N m.
    pub tau: Vec<Vec<f64>>,
}

/// A planned motion of a robot under a torque law: motor torques and joint states at any time.
pub struct Motion<'r, R: FlatRobot + ?Sized> {
    robot: &'r R,
    plan: Plan,
    law: Law,
    tail: Tail,
    end_time: f64,
    breakpoints: [f64; 1],
}

impl<R: FlatRobot + ?Sized> Clone for Motion<'_, R> {
    fn clone(&self) -> Self {
        Motion {
            robot: self.robot,
            plan: self.plan.clone(),
            law: self.law,
            tail: self.tail.clone(),
            end_time: self.end_time,
            breakpoints: self.breakpoints,
        }
    }
}

impl<R: FlatRobot + ?Sized> fmt::Debug for Motion<'_, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Motion")
            .field("robot", &self.robot.spec().name)
            .field("plan", &self.plan)
            .field("law", &self.law)
            .field("end_time", &self.end_time)
            .finish_non_exhaustive()
    }
}

impl<'r, R: FlatRobot + ?Sized> Motion<'r, R> {
    /// The motion of `robot` along `plan` with the tail torque from `law`.
    ///
    /// # Errors
    /// [`LawError::PlanMismatch`] if the plan is for another number of joints or passive joints,
    /// [`LawError::DegreeTooLow`] if the plan's `y1` degree is below [`min_degree`], and the
    /// errors of [`tail_inertias`] (unbalanced tail, bad parameters) and [`ExactTail::new`].
    pub fn new(robot: &'r R, plan: Plan, law: Law) -> Result<Self, LawError> {
        Self::with_balance_tolerance(robot, plan, law, BALANCE_TOLERANCE)
    }

    /// As [`Motion::new`], with the balance check's tolerance (m, centre-of-mass offset) given:
    /// pass the robot description's `balance_tolerance` when it is not the default.
    ///
    /// # Errors
    /// As [`Motion::new`]; a NaN or negative tolerance rejects every design.
    pub fn with_balance_tolerance(
        robot: &'r R,
        plan: Plan,
        law: Law,
        tolerance: f64,
    ) -> Result<Self, LawError> {
        let spec = robot.spec();
        if plan.dof() != spec.dof() || plan.passive_count() != spec.passive_count() {
            return Err(LawError::PlanMismatch {
                plan_joints: plan.dof(),
                plan_passive: plan.passive_count(),
                robot_joints: spec.dof(),
                robot_passive: spec.passive_count(),
            });
        }
        let params = TailParams::with_tolerance(&spec, tolerance)?;
        let minimum = min_degree(law, params.p());
        let degree = plan.y1().degree();
        if degree < minimum {
            return Err(LawError::DegreeTooLow {
                law,
                degree,
                minimum,
            });
        }
        let tail = match law.truncation_order() {
            Some(order) => {
                let polys = TailPolynomials::from_params(&params, order);
                let needed = polys.derivative_order() + 1;
                Tail::Truncated(polys, needed)
            }
            None => Tail::Exact(Box::new(ExactTail::from_params(&params, plan.y1())?)),
        };
        let end_time = match &tail {
            Tail::Truncated(..) => plan.duration(),
            Tail::Exact(e) => e.end_time(),
        };
        let breakpoints = [plan.duration()];
        Ok(Motion {
            robot,
            plan,
            law,
            tail,
            end_time,
            breakpoints,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &'r R {
        self.robot
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The torque law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The truncated law's tail polynomials (`None` for [`Law::Exact`]).
    pub fn tail_polynomials(&self) -> Option<&TailPolynomials> {
        match &self.tail {
            Tail::Truncated(p, _) => Some(p),
            Tail::Exact(_) => None,
        }
    }

    /// The exact law's tail model (`None` for a truncated law).
    pub fn exact_tail(&self) -> Option<&ExactTail> {
        match &self.tail {
            Tail::Exact(e) => Some(e),
            Tail::Truncated(..) => None,
        }
    }

    /// When the motor torques end: `t_f` for a truncated law (the torque is zero after it);
    /// for [`Law::Exact`] the time after which the tail torque stays below
    /// [`NEGLIGIBLE_TORQUE_FRACTION`] of its peak.
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// The tail at time `t`.
    pub fn tail_state(&self, t: f64) -> TailState {
        match &self.tail {
            Tail::Truncated(p, needed) => p.state(&self.plan.y1_at(t, *needed)),
            Tail::Exact(e) => e.state(t),
        }
    }

    /// The motor torques `tau_1 ..= tau_{n-p}` at time `t` into `tau`: the tail torque from the
    /// law, then the proximal recursion of [`FlatRobot::motor_torques`].
    ///
    /// # Errors
    /// [`LawError::WrongLength`] if `tau.len() != n - p`, [`LawError::BadTime`] if `t` is not
    /// finite.
    pub fn motor_torques(&self, t: f64, tau: &mut [f64]) -> Result<(), LawError> {
        let motors = self.plan.motors();
        if tau.len() != motors {
            return Err(LawError::WrongLength {
                what: "motor torque slice",
                expected: motors,
                found: tau.len(),
            });
        }
        if !t.is_finite() {
            return Err(LawError::BadTime { t });
        }
        let tail = self.tail_state(t);
        let proximal = self.plan.proximal_at(t);
        let angle = tail.theta.first().map_or(0.0, |th| th[0]);
        tau.fill(0.0);
        self.robot.motor_torques(&proximal, tail.torque, angle, tau);
        Ok(())
    }

    /// The motor torques at time `t` as a new vector (NaN for a non-finite `t`).
    pub fn torques(&self, t: f64) -> Vec<f64> {
        let mut tau = vec![0.0; self.plan.motors()];
        if self.motor_torques(t, &mut tau).is_err() {
            tau.fill(f64::NAN);
        }
        tau
    }

    /// `q`, `qd`, `qdd` of every joint at time `t`: the proximal joints from the plan, the last
    /// motor joint and the passive joints from the law's tail relations (for a truncated law the
    /// truncated ones, which the passive joints follow only approximately when damped).
    pub fn joint_state(&self, t: f64) -> JointState {
        let n = self.plan.dof();
        let tail = self.tail_state(t);
        let proximal = self.plan.proximal_at(t);
        let mut state = JointState {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
        };
        let mut before = [0.0; 3];
        for (i, pr) in proximal.iter().enumerate() {
            state.q[i] = pr[0];
            state.qd[i] = pr[1];
            state.qdd[i] = pr[2];
            for (b, v) in before.iter_mut().zip(pr) {
                *b += v;
            }
        }
        let m0 = proximal.len();
        if let Some(th) = tail.theta.first() {
            state.q[m0] = th[0] - before[0];
            state.qd[m0] = th[1] - before[1];
            state.qdd[m0] = th[2] - before[2];
        }
        for (i, q) in tail.passive.iter().enumerate() {
            state.q[m0 + 1 + i] = q[0];
            state.qd[m0 + 1 + i] = q[1];
            state.qdd[m0 + 1 + i] = q[2];
        }
        state
    }

    /// The motor torques sampled at `rate_hz` from `t = 0` to the first sample at or after
    /// [`Motion::end_time`].
    ///
    /// # Errors
    /// [`LawError::BadRate`] if the rate is not positive and finite,
    /// [`LawError::TooManySamples`] above [`MAX_SAMPLES`].
    pub fn sample(&self, rate_hz: f64) -> Result<Profile, LawError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(LawError::BadRate { rate: rate_hz });
        }
        let dt = 1.0 / rate_hz;
        let steps = (self.end_time * rate_hz - 1e-9).ceil().max(0.0);
        if steps.is_nan() || steps >= MAX_SAMPLES as f64 {
            return Err(LawError::TooManySamples {
                samples: steps + 1.0,
            });
        }
        let count = steps as usize + 1;
        let t: Vec<f64> = (0..count).map(|i| i as f64 * dt).collect();
        let mut tau = Vec::with_capacity(count);
        for &ti in &t {
            let mut row = vec![0.0; self.plan.motors()];
            self.motor_torques(ti, &mut row)?;
            tau.push(row);
        }
        Ok(Profile { dt, t, tau })
    }
}

/// A motion drives the simulator directly; `t_f` is a breakpoint (the torque's higher
/// derivatives jump there). On a slice of the wrong length the torques are NaN.
impl<R: FlatRobot + ?Sized> crate::simulate::TorqueInput for Motion<'_, R> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        if self.motor_torques(t, tau).is_err() {
            tau.fill(f64::NAN);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn motors(&self) -> Option<usize> {
        Some(self.plan.motors())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{self, ReferenceRobot};
    use crate::{Link, PassiveJoint};

    const K2: f64 = 0.0026;
    const C2: f64 = 1.87e-5;

    fn link(mass: f64, inertia: f64, length: f64, com: f64, cm: f64, cd: f64) -> Link {
        Link {
            mass,
            inertia,
            length,
            com,
            counterweight_mass: cm,
            counterweight_distance: cd,
        }
    }

    /// The paper's 2-DOF with link 2 balanced (its mass includes the counterweight, centre of
    /// mass on joint 2).
    fn two_dof_links() -> [Link; 2] {
        [
            link(0.0255, 4.5e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
        ]
    }

    fn spec<'a>(links: &'a [Link], passive: &'a [PassiveJoint]) -> Spec<'a> {
        Spec {
            name: "test",
            links,
            passive,
            gravity: 0.0,
        }
    }

    /// A 3-DOF arm with two passive joints; links 2 and 3 balanced.
    fn three_dof_links() -> [Link; 3] {
        // S_2 = 0.02 * 0.05 + 0.01 * 0.1 - m_c * 0.02 = 0 with m_c = 0.1.
        [
            link(0.03, 4e-5, 0.12, 0.06, 0.0, 0.0),
            link(0.02, 3e-5, 0.1, 0.05, 0.1, 0.02),
            link(0.01, 2e-5, 0.08, 0.0, 0.0, 0.0),
        ]
    }

    fn pj(stiffness: f64, damping: f64) -> PassiveJoint {
        PassiveJoint { stiffness, damping }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn inertias_of_the_paper_2dof() {
        let links = two_dof_links();
        let passive = [pj(K2, C2)];
        let j = tail_inertias(&spec(&links, &passive)).unwrap();
        let j1 = 4.5e-5 + 0.0255 * 0.071 * 0.071 + 0.0174 * 0.13 * 0.13;
        assert!(rel(j[0], j1) < 1e-15 && j[1] == 3.5e-5, "{j:?}");
    }

    #[test]
    fn natural_frequency_matches_eq_19_and_1_4_hz() {
        let links = two_dof_links();
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let w = tail_natural_frequencies(&s).unwrap();
        let j = tail_inertias(&s).unwrap();
        let (i_n, i_n1) = (j[1], j[0] + j[1]);
        let eq19 = (K2 * i_n1 / (i_n * (i_n1 - i_n))).sqrt();
        assert_eq!(w.len(), 1);
        assert!(rel(w[0], eq19) < 1e-12, "{} vs {eq19}", w[0]);
        let hz = w[0] / (2.0 * core::f64::consts::PI);
        eprintln!("2-DOF natural frequency {hz:.4} Hz ({:.4} rad/s)", w[0]);
        assert!((hz - 1.42).abs() < 0.01, "{hz} Hz");
        // The 4-DOF's balanced tail (robots/4dof.yaml): link 3 with its 0.425 kg counterweight.
        let four = [
            link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.028, 4.5e-5, 0.13, 0.071, 0.425, 0.01),
            link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
        ];
        let w = tail_natural_frequencies(&spec(&four, &passive)).unwrap();
        let hz = w[0] / (2.0 * core::f64::consts::PI);
        eprintln!("4-DOF tail natural frequency {hz:.4} Hz");
        assert!((hz - 1.417).abs() < 1e-3, "{hz} Hz");
    }

    #[test]
    fn natural_frequencies_p2_solve_the_characteristic_equation() {
        let links = three_dof_links();
        let passive = [pj(0.01, 0.0), pj(0.003, 0.0)];
        let s = spec(&links, &passive);
        let w = tail_natural_frequencies(&s).unwrap();
        let j = tail_inertias(&s).unwrap();
        assert_eq!(w.len(), 2);
        let (ka, kb) = (0.01, 0.003);
        for wi in &w {
            let l = wi * wi;
            // det(K - l J) for the 3x3 chain, divided by l (the rigid mode) and scaled.
            let m = [
                [ka - l * j[0], -ka, 0.0],
                [-ka, ka + kb - l * j[1], -kb],
                [0.0, -kb, kb - l * j[2]],
            ];
            let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]);
            let scale = (ka + kb).powi(3);
            assert!(det.abs() / scale < 1e-10, "w {wi}: det {det:e}");
        }
        assert!(w[0] < w[1]);
    }

    #[test]
    fn p1_polynomials_match_eqs_5_and_14() {
        let links = two_dof_links();
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let j = tail_inertias(&s).unwrap();
        let (i_n, i_n1) = (j[1], j[0] + j[1]);
        let a4 = i_n * (i_n1 - i_n) / K2;
        let a5 = -C2 * i_n * (i_n1 - i_n) / (K2 * K2);

        let f = TailPolynomials::new(&s, Law::Frictionless).unwrap();
        assert_eq!(f.first_link, 1);
        assert_eq!(f.torque.len(), 5);
        for (d, want) in [(0, 0.0), (1, 0.0), (2, i_n1), (3, 0.0), (4, a4)] {
            assert!((f.torque[d] - want).abs() <= 1e-15 * want.abs(), "d {d}");
        }
        // q_n = -(I*_n / k) y1'' and th_{n-1} = y1 + (I*_n / k) y1''.
        assert_eq!(f.passive[0], vec![0.0, 0.0, -i_n / K2]);
        assert_eq!(f.theta[1], vec![1.0]);
        assert_eq!(f.theta[0], vec![1.0, 0.0, i_n / K2]);
        assert_eq!(f.derivative_order(), 4);

        let g = TailPolynomials::new(&s, Law::FirstOrder).unwrap();
        assert_eq!(g.torque.len(), 6);
        assert!(rel(g.torque[2], i_n1) < 1e-15);
        assert!(rel(g.torque[4], a4) < 1e-15);
        assert!(rel(g.torque[5], a5) < 1e-14, "{} vs {a5}", g.torque[5]);
        assert_eq!(g.derivative_order(), 5);

        assert_eq!(TailPolynomials::new(&s, Law::Order(0)).unwrap(), f);
        assert_eq!(TailPolynomials::new(&s, Law::Order(1)).unwrap(), g);
        assert_eq!(
            TailPolynomials::new(&s, Law::Exact),
            Err(LawError::NotPolynomial)
        );
        // Order M: a_{4+m} = a4 (-c/k)^m.
        let h = TailPolynomials::new(&s, Law::Order(4)).unwrap();
        for m in 0..=4 {
            let want = a4 * (-C2 / K2).powi(m as i32);
            assert!(rel(h.torque[4 + m], want) < 1e-13, "m {m}");
        }
    }

    /// The chain of the module documentation evaluated at one complex-free real `s` with the
    /// damping scaled by `eps`: `(torque, theta, passive) / Y1`.
    fn chain_at(j: &[f64], k: &[f64], c: &[f64], s: f64, eps: f64) -> (f64, Vec<f64>, Vec<f64>) {
        let p = k.len();
        let mut th = vec![0.0; p + 1];
        let mut q = vec![0.0; p];
        th[p] = 1.0;
        let mut torque = j[p] * s * s;
        for t in (1..=p).rev() {
            q[t - 1] = -torque / (k[t - 1] + eps * c[t - 1] * s);
            th[t - 1] = th[t] - q[t - 1];
            torque += j[t - 1] * s * s * th[t - 1];
        }
        (torque, th, q)
    }

    fn poly_at(a: &[f64], s: f64) -> f64 {
        a.iter().rev().fold(0.0, |acc, v| acc * s + v)
    }

    #[test]
    fn p2_polynomials_follow_the_chain() {
        let links = three_dof_links();
        let (k, c) = ([0.01, 0.003], [3e-5, 1e-5]);
        let passive = [pj(k[0], c[0]), pj(k[1], c[1])];
        let s = spec(&links, &passive);
        let j = tail_inertias(&s).unwrap();
        // Frictionless: exactly the chain with c = 0, a polynomial of degree 2p+2 = 6.
        let f = TailPolynomials::new(&s, Law::Frictionless).unwrap();
        assert_eq!(f.torque.len(), 7);
        assert_eq!(f.first_link, 1);
        for sv in [0.3, 1.0, 2.5, 7.0] {
            let (t, th, q) = chain_at(&j, &k, &c, sv, 0.0);
            assert!(rel(poly_at(&f.torque, sv), t) < 1e-13);
            for (a, want) in f.theta.iter().zip(&th) {
                assert!(rel(poly_at(a, sv), *want) < 1e-13);
            }
            for (a, want) in f.passive.iter().zip(&q) {
                assert!(rel(poly_at(a, sv), *want) < 1e-13);
            }
        }
        assert_eq!(min_degree(Law::Frictionless, 2), 13);
        // Order M: the truncation error of the eps-expansion is O(eps^(M+1)).
        for m in 0..=3 {
            let law = Law::Order(m);
            let o = TailPolynomials::new(&s, law).unwrap();
            assert_eq!(o.torque.len() - 1, derivative_order(law, 2), "M {m}");
            let sv = 40.0;
            let err = |eps: f64| {
                // Evaluate the truncated law with every c scaled by eps.
                let cs = [c[0] * eps, c[1] * eps];
                let passive = [pj(k[0], cs[0]), pj(k[1], cs[1])];
                let o = TailPolynomials::new(&spec(&links, &passive), law).unwrap();
                (poly_at(&o.torque, sv) - chain_at(&j, &k, &c, sv, eps).0).abs()
            };
            let (e1, e2) = (err(1.0), err(0.5));
            let ratio = e1 / e2;
            let expect = 2f64.powi(m as i32 + 1);
            assert!(
                (ratio / expect - 1.0).abs() < 0.1,
                "M {m}: error ratio {ratio} (expected about {expect})"
            );
        }
    }

    #[test]
    fn min_degrees() {
        assert_eq!(min_degree(Law::Frictionless, 1), 9);
        assert_eq!(min_degree(Law::FirstOrder, 1), 11);
        assert_eq!(min_degree(Law::Order(0), 1), 9);
        assert_eq!(min_degree(Law::Order(3), 1), 15);
        assert_eq!(min_degree(Law::Exact, 1), 9);
        assert_eq!(min_degree(Law::FirstOrder, 2), 15);
        assert_eq!(derivative_order(Law::FirstOrder, 1), 5);
        assert_eq!(min_degree(Law::Order(usize::MAX), 1), usize::MAX);
    }

    fn two_dof_plan(degree: usize) -> Plan {
        Plan::new(&[0.0, 0.0], &[core::f64::consts::PI, 0.0], 1, 0.6, degree).unwrap()
    }

    /// `c q' + k q + T = 0` for every passive joint at sample times, relative to the largest
    /// `|T|`; T from the tail angles (`T_j = sum_{l >= j} J_l thdd_l`).
    fn filter_residual(tail: &ExactTail, j: &[f64], k: &[f64], c: &[f64], tf: f64) -> f64 {
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        let mut res = Vec::new();
        for i in 0..=200 {
            let t = tf * 1.5 * i as f64 / 200.0;
            let st = tail.state(t);
            let p = k.len();
            for jt in 1..=p {
                let torque: f64 = (jt..=p).map(|l| j[l] * st.theta[l][2]).sum();
                let [q, qd, _] = st.passive[jt - 1];
                res.push(c[jt - 1] * qd + k[jt - 1] * q + torque);
                scale = scale.max(torque.abs());
            }
        }
        for r in res {
            worst = worst.max(r.abs() / scale);
        }
        worst
    }

    #[test]
    fn exact_p1_solves_the_filter_equation() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        let mut worst_series: f64 = 0.0;
        let mut worst_step: f64 = 0.0;
        // From very light to very heavy damping: c/k from 1e-7 s to 40 s (t_f = 0.6 s).
        for c in [2.6e-10, 2.6e-8, C2, 1e-4, 5e-4, 2e-3, 1e-1] {
            let passive = [pj(K2, c)];
            let s = spec(&links, &passive);
            let j = tail_inertias(&s).unwrap();
            let tail = ExactTail::new(&s, plan.y1()).unwrap();
            let r = filter_residual(&tail, &j, &[K2], &[c], 0.6);
            if tail.uses_stepping() {
                worst_step = worst_step.max(r);
            } else {
                worst_series = worst_series.max(r);
            }
            assert!(r < 1e-10, "c {c}: residual {r:e}");
            // Starts from rest, continuous at t_f.
            let s0 = tail.state(0.0);
            assert!(s0.passive[0].iter().all(|v| v.abs() < 1e-14), "{s0:?}");
            let (a, b) = (tail.state(0.6 - 1e-9), tail.state(0.6 + 1e-9));
            for d in 0..3 {
                let scale = (0..=60)
                    .map(|i| tail.state(0.01 * i as f64).passive[0][d].abs())
                    .fold(1e-300, f64::max);
                assert!(
                    (a.passive[0][d] - b.passive[0][d]).abs() < 1e-6 * scale,
                    "c {c} d {d}: {a:?} {b:?}"
                );
            }
            // The angles add up to y1.
            let st = tail.state(0.37);
            assert!((st.theta[0][0] + st.passive[0][0] - plan.y1().value(0.37)).abs() < 1e-14);
        }
        eprintln!("exact p=1 filter residual: series {worst_series:e}, stepping {worst_step:e}");
        assert!(worst_step > 0.0, "the stepping solver was not exercised");
    }

    #[test]
    fn exact_p1_velocity_is_the_derivative_of_the_angle() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        for c in [C2, 2e-3] {
            let passive = [pj(K2, c)];
            let tail = ExactTail::new(&spec(&links, &passive), plan.y1()).unwrap();
            let h = 1e-5;
            for &t in &[0.1, 0.3, 0.55, 0.8] {
                let (a, b, m) = (tail.state(t - h), tail.state(t + h), tail.state(t));
                for d in 0..2 {
                    let fd = (b.passive[0][d] - a.passive[0][d]) / (2.0 * h);
                    let want = m.passive[0][d + 1];
                    assert!(
                        (fd - want).abs() < 1e-6 * want.abs().max(1e-3),
                        "c {c} t {t} d {d}: {fd} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn exact_tends_to_frictionless_as_c_vanishes() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        let frictionless = {
            let passive = [pj(K2, 0.0)];
            TailPolynomials::new(&spec(&links, &passive), Law::Frictionless).unwrap()
        };
        let exact_zero = {
            let passive = [pj(K2, 0.0)];
            ExactTail::new(&spec(&links, &passive), plan.y1()).unwrap()
        };
        let times: Vec<f64> = (1..60).map(|i| i as f64 * 0.01).collect();
        let peak = times
            .iter()
            .map(|&t| apply(&frictionless.torque, &plan.y1_at(t, 6), 0).abs())
            .fold(0.0, f64::max);
        let diff = |tail: &ExactTail| {
            times
                .iter()
                .map(|&t| {
                    (tail.torque(t) - apply(&frictionless.torque, &plan.y1_at(t, 6), 0)).abs()
                })
                .fold(0.0, f64::max)
                / peak
        };
        assert!(diff(&exact_zero) < 1e-14, "c = 0: {}", diff(&exact_zero));
        assert_eq!(exact_zero.end_time(), 0.6);
        // The difference is first order in c (the a5 term of eq. 14): d(c) / c settles.
        let mut slopes = Vec::new();
        for c in [1e-5, 1e-6, 1e-7, 1e-8] {
            let passive = [pj(K2, c)];
            let tail = ExactTail::new(&spec(&links, &passive), plan.y1()).unwrap();
            let d = diff(&tail);
            eprintln!("c {c:e}: exact vs frictionless {d:e}");
            slopes.push(d / c);
        }
        for w in slopes.windows(2) {
            assert!(rel(w[1], w[0]) < 0.01, "{slopes:?}");
        }
        assert!(slopes[3] * 1e-8 < 2e-4);
    }

    #[test]
    fn truncated_laws_converge_to_exact() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let exact = ExactTail::new(&s, plan.y1()).unwrap();
        // The exact law starts from rest, which the polynomial particular solution does not:
        // its homogeneous part e^{-k t / c} (c/k = 7.2 ms) is in no truncated law. Compare once
        // it has decayed below 1e-9 (t > 21 c/k), and before t_f, where the truncated laws
        // drop their terms y1^(6..) (not zero at t_f for degree 11) while the exact law relaxes.
        let times: Vec<f64> = (0..=40).map(|i| 0.15 + i as f64 * 0.01).collect();
        let peak = times
            .iter()
            .map(|&t| exact.torque(t).abs())
            .fold(0.0, f64::max);
        let mut errors = Vec::new();
        for m in 0..=9 {
            let poly = TailPolynomials::new(&s, Law::Order(m)).unwrap();
            let e = times
                .iter()
                .map(|&t| (apply(&poly.torque, &plan.y1_at(t, 14), 0) - exact.torque(t)).abs())
                .fold(0.0, f64::max)
                / peak;
            errors.push(e);
        }
        eprintln!("order-M vs exact tail torque (relative): {errors:?}");
        for w in errors.windows(2).take(7) {
            assert!(w[1] < w[0] * 0.5, "{errors:?}");
        }
        assert!(errors[1] < errors[0] / 5.0, "{errors:?}");
        // From order 7 on the torque polynomial reaches y1^(11), the whole series for degree
        // 11: what is left is the decayed start-up transient, e^(-21) of it.
        assert!(errors[7] < 1e-9 && errors[9] == errors[7], "{errors:?}");
        // The start-up transient itself, relative to the peak torque.
        let early = (0..=20)
            .map(|i| {
                let t = i as f64 * 0.002;
                let poly = TailPolynomials::new(&s, Law::Order(9)).unwrap();
                (apply(&poly.torque, &plan.y1_at(t, 14), 0) - exact.torque(t)).abs()
            })
            .fold(0.0, f64::max)
            / peak;
        eprintln!("exact law start-up transient (degree 11): {early:e} of the peak torque");
    }

    #[test]
    fn exact_p1_end_time_and_decay() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let j = tail_inertias(&s).unwrap();
        let tail = ExactTail::new(&s, plan.y1()).unwrap();
        // After t_f: torque = -J_{n-1} qdd = -J_{n-1} (k/c)^2 q(t_f) e^{-k (t - t_f)/c}.
        let q_tf = tail.state(0.6).passive[0][0];
        let a = K2 / C2;
        let predicted = |t: f64| -j[0] * a * a * q_tf * (-(a) * (t - 0.6)).exp();
        for t in [0.61, 0.7, 0.9] {
            assert!(rel(tail.torque(t), predicted(t)) < 1e-9, "t {t}");
        }
        let t_end = 0.6
            + (predicted(0.6).abs() / (NEGLIGIBLE_TORQUE_FRACTION * tail.peak_torque())).ln() / a;
        assert!(
            (tail.end_time() - t_end).abs() < 1e-9,
            "{} vs {t_end}",
            tail.end_time()
        );
        assert!(tail.end_time() > 0.6);
        assert!(
            tail.torque(tail.end_time() + 1e-6).abs()
                < NEGLIGIBLE_TORQUE_FRACTION * tail.peak_torque()
        );
    }

    #[test]
    fn exact_p2_mixed_damping() {
        let links = three_dof_links();
        let plan = Plan::new(&[0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], 2, 0.8, 13).unwrap();
        for (k, c) in [
            ([0.01, 0.003], [3e-5, 1e-5]),
            ([0.01, 0.003], [0.0, 1e-5]),
            ([0.01, 0.003], [3e-5, 0.0]),
            ([0.01, 0.01], [3e-5, 3e-5]),
            ([0.01, 0.003], [4e-3, 1e-3]),
        ] {
            let passive = [pj(k[0], c[0]), pj(k[1], c[1])];
            let s = spec(&links, &passive);
            let j = tail_inertias(&s).unwrap();
            let tail = ExactTail::new(&s, plan.y1()).unwrap();
            let r = filter_residual(&tail, &j, &k, &c, 0.8);
            eprintln!(
                "p=2 k {k:?} c {c:?}: residual {r:e} stepping {}",
                tail.uses_stepping()
            );
            assert!(r < 1e-9, "k {k:?} c {c:?}: {r:e}");
            let st = tail.state(0.0);
            assert!(
                st.passive.iter().flatten().all(|v| v.abs() < 1e-12),
                "{st:?}"
            );
        }
        // Mixing a very short and a very long relaxation time is refused with a clear error.
        let passive = [pj(0.01, 1e-9), pj(0.003, 1e-1)];
        let e = ExactTail::new(&spec(&links, &passive), plan.y1()).unwrap_err();
        assert!(matches!(e, LawError::ExactIllConditioned { .. }), "{e}");
    }

    #[test]
    fn spec_errors() {
        let links = two_dof_links();
        let e = tail_inertias(&spec(&links, &[])).unwrap_err();
        assert_eq!(e, LawError::NoPassiveJoint);
        let passive = [pj(K2, C2), pj(K2, C2)];
        assert!(matches!(
            tail_inertias(&spec(&links, &passive)),
            Err(LawError::NoMotor { .. })
        ));
        let passive = [pj(0.0, C2)];
        assert!(matches!(
            tail_inertias(&spec(&links, &passive)),
            Err(LawError::NonPositiveStiffness { joint: 2, .. })
        ));
        let passive = [pj(K2, -1.0)];
        assert!(matches!(
            tail_inertias(&spec(&links, &passive)),
            Err(LawError::Negative { .. })
        ));
        let passive = [pj(K2, f64::NAN)];
        assert!(matches!(
            tail_inertias(&spec(&links, &passive)),
            Err(LawError::NonFinite { .. })
        ));
        // The paper's literal table: link 2 has m 8.7 g with a_G = 0 and a counterweight of
        // 8.7 g at 0.08 m, which moves its centre of mass off joint 2.
        let literal = [links[0], link(8.7e-3, 3.5e-5, 0.08, 0.0, 8.7e-3, 0.08)];
        let passive = [pj(K2, C2)];
        let e = tail_inertias(&spec(&literal, &passive)).unwrap_err();
        assert!(matches!(e, LawError::Unbalanced { link: 2, .. }), "{e}");
        let msg = e.to_string();
        assert!(
            msg.contains("link 2 is not balanced") && msg.contains("40.0000 mm off joint 2"),
            "{msg}"
        );
        // Within 0.1 mm is accepted (and treated as balanced); a larger tolerance can be given.
        let near = [links[0], link(0.0174, 3.5e-5, 0.08, 0.5e-4, 0.0, 0.0)];
        assert!(tail_inertias(&spec(&near, &passive)).is_ok());
        let off = [links[0], link(0.0174, 3.5e-5, 0.08, 2e-4, 0.0, 0.0)];
        assert!(tail_inertias(&spec(&off, &passive)).is_err());
        let robot = Mock {
            spec: spec(&off, &passive),
        };
        assert!(Motion::new(&robot, two_dof_plan(9), Law::Frictionless).is_err());
        assert!(
            Motion::with_balance_tolerance(&robot, two_dof_plan(9), Law::Frictionless, 1e-3)
                .is_ok()
        );
        // An unbalanced link 3 of a 3-DOF with p = 2: a counterweight is proposed.
        let mut l3 = three_dof_links();
        l3[1].counterweight_mass = 0.05;
        let passive = [pj(0.01, 0.0), pj(0.003, 0.0)];
        let e = tail_inertias(&spec(&l3, &passive)).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("m_c = 1e-1 kg at the given a_c = 0.02 m"),
            "{msg}"
        );
        // Link 1 of the 2-DOF need not be balanced; a massless tail link is refused.
        let massless = [links[0], link(0.0, 0.0, 0.08, 0.0, 0.0, 0.0)];
        assert!(matches!(
            tail_inertias(&spec(&massless, &passive[..1])),
            Err(LawError::NonPositiveInertia { link: 2, .. })
        ));
    }

    /// A robot whose motor torques record the tail torque and the proximal inputs.
    struct Mock<'a> {
        spec: Spec<'a>,
    }

    impl FlatRobot for Mock<'_> {
        fn spec(&self) -> Spec<'_> {
            self.spec
        }
        fn mass_matrix(&self, _q: &[f64], _m: &mut [f64]) {}
        fn coriolis(&self, _q: &[f64], _qd: &[f64], _b: &mut [f64]) {}
        fn gravity(&self, _q: &[f64], _g: &mut [f64]) {}
        fn tip(&self, _q: &[f64]) -> [f64; 2] {
            [0.0, 0.0]
        }
        fn motor_torques(&self, proximal: &[[f64; 3]], tail: f64, angle: f64, tau: &mut [f64]) {
            let m = tau.len();
            tau[m - 1] = tail;
            for i in (0..m - 1).rev() {
                tau[i] = tau[i + 1] + proximal[i][2] + 1000.0 * angle;
            }
        }
    }

    #[test]
    fn motion_wiring_and_errors() {
        let links = two_dof_links();
        let passive = [pj(K2, C2)];
        let robot = Mock {
            spec: spec(&links, &passive),
        };
        let e = Motion::new(&robot, two_dof_plan(9), Law::FirstOrder).unwrap_err();
        assert_eq!(
            e,
            LawError::DegreeTooLow {
                law: Law::FirstOrder,
                degree: 9,
                minimum: 11
            }
        );
        assert!(e.to_string().contains("needs degree 11 or more"), "{e}");
        let wrong = Plan::new(&[0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], 1, 0.6, 11).unwrap();
        assert!(matches!(
            Motion::new(&robot, wrong, Law::FirstOrder),
            Err(LawError::PlanMismatch { .. })
        ));
        let motion = Motion::new(&robot, two_dof_plan(11), Law::FirstOrder).unwrap();
        assert_eq!(motion.end_time(), 0.6);
        let poly = motion.tail_polynomials().unwrap().clone();
        for &t in &[0.0, 0.1, 0.3, 0.6, 0.7] {
            let mut tau = [0.0];
            motion.motor_torques(t, &mut tau).unwrap();
            let want = apply(&poly.torque, &motion.plan().y1_at(t, 8), 0);
            assert_eq!(tau[0], want);
            let js = motion.joint_state(t);
            assert!((js.q[0] + js.q[1] - motion.plan().y1().value(t)).abs() < 1e-15);
        }
        assert_eq!(motion.torques(0.0), vec![0.0]);
        assert!(motion.torques(f64::NAN)[0].is_nan());
        assert!(matches!(
            motion.motor_torques(0.1, &mut [0.0, 0.0]),
            Err(LawError::WrongLength {
                expected: 1,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            motion.motor_torques(f64::INFINITY, &mut [0.0]),
            Err(LawError::BadTime { .. })
        ));
        for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(motion.sample(rate), Err(LawError::BadRate { .. })));
        }
        assert!(matches!(
            motion.sample(1e12),
            Err(LawError::TooManySamples { .. })
        ));
        let profile = motion.sample(1000.0).unwrap();
        assert_eq!(profile.t.len(), 601);
        assert_eq!(profile.tau.len(), 601);
        assert!((profile.t[600] - 0.6).abs() < 1e-12 && profile.dt == 1e-3);
        assert!(profile.tau[0][0] == 0.0 && profile.tau[600][0].abs() < 1e-12);
        // The exact law runs past t_f.
        let exact = Motion::new(&robot, two_dof_plan(9), Law::Exact).unwrap();
        assert!(exact.end_time() > 0.6 && exact.exact_tail().is_some());
        let profile = exact.sample(500.0).unwrap();
        assert!(*profile.t.last().unwrap() >= exact.end_time());
        assert!(profile.t[profile.t.len() - 2] < exact.end_time());
        assert!(profile.tau[301][0].abs() > 0.0);
    }

    #[test]
    fn motion_wiring_3dof() {
        let links = [
            link(0.03, 4e-5, 0.12, 0.06, 0.0, 0.0),
            two_dof_links()[0],
            two_dof_links()[1],
        ];
        // Link 2 balanced: forward 0.0255*0.071 + 0.0174*0.13, counterweight at 0.01.
        let mut links = links;
        links[1].counterweight_mass = (0.0255 * 0.071 + 0.0174 * 0.13) / 0.01;
        let passive = [pj(K2, C2)];
        let robot = Mock {
            spec: spec(&links, &passive),
        };
        let plan = Plan::new(&[0.2, 0.4, 0.0], &[1.0, -0.5, 0.0], 1, 0.5, 11).unwrap();
        let motion = Motion::new(&robot, plan, Law::FirstOrder).unwrap();
        let t = 0.2;
        let tail = motion.tail_state(t);
        let prox = motion.plan().proximal_at(t);
        let tau = motion.torques(t);
        assert_eq!(tau[1], tail.torque);
        assert_eq!(tau[0], tail.torque + prox[0][2] + 1000.0 * tail.theta[0][0]);
        let js = motion.joint_state(t);
        assert_eq!(js.q[0], prox[0][0]);
        assert!((js.q.iter().sum::<f64>() - motion.plan().y1().value(t)).abs() < 1e-14);
        assert!((js.q[0] + js.q[1] - tail.theta[0][0]).abs() < 1e-15);
        assert!((js.qdd[0] + js.qdd[1] - tail.theta[0][2]).abs() < 1e-12);
        assert_eq!(js.q[2], tail.passive[0][0]);
    }

    /// The motion is dynamically consistent: the Newton-Euler inverse dynamics of the full arm
    /// at the planned joint state gives the motor torques, and at the passive joints the spring
    /// and damper torque (exactly for the exact law; for truncated laws up to the truncation).
    #[test]
    fn exact_motion_is_consistent_with_inverse_dynamics() {
        let mut links = [
            link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.028, 3.9e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.028, 4.5e-5, 0.13, 0.071, 0.0, 0.01),
            link(0.0174, 3.5e-5, 0.08, 0.0, 0.0, 0.0),
        ];
        links[2].counterweight_mass = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01;
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let robot = ReferenceRobot::new(&s).unwrap();
        let d = core::f64::consts::PI / 180.0;
        let plan = Plan::new(
            &[-20.0 * d, -20.0 * d, -20.0 * d, 0.0],
            &[185.0 * d, 35.0 * d, 20.0 * d, 0.0],
            1,
            0.5,
            11,
        )
        .unwrap();
        let mut residuals = Vec::new();
        for law in [Law::Exact, Law::FirstOrder, Law::Frictionless] {
            let motion = Motion::new(&robot, plan.clone(), law).unwrap();
            let mut worst_motor: f64 = 0.0;
            let mut worst_passive: f64 = 0.0;
            let mut peak_motor: f64 = 0.0;
            let mut peak_passive: f64 = 0.0;
            for i in 0..=60 {
                let t = motion.end_time().min(0.8) * i as f64 / 60.0;
                let js = motion.joint_state(t);
                let mut full = vec![0.0; 4];
                reference::inverse_dynamics(&s, &js.q, &js.qd, &js.qdd, &mut full);
                let tau = motion.torques(t);
                for m in 0..3 {
                    worst_motor = worst_motor.max((full[m] - tau[m]).abs());
                    peak_motor = peak_motor.max(tau[m].abs());
                }
                let spring = -K2 * js.q[3] - C2 * js.qd[3];
                worst_passive = worst_passive.max((full[3] - spring).abs());
                peak_passive = peak_passive.max(full[3].abs());
            }
            let (rm, rp) = (worst_motor / peak_motor, worst_passive / peak_passive);
            eprintln!("{law}: motor mismatch {rm:e}, passive-row residual {rp:e}");
            assert!(rm < 1e-9, "{law}: motor {rm:e}");
            residuals.push(rp);
        }
        // Exact: the passive row holds to rounding; the truncated laws leave a residual that
        // shrinks with the order.
        assert!(residuals[0] < 1e-9, "{residuals:?}");
        assert!(residuals[1] < residuals[2] / 3.0, "{residuals:?}");
    }

    /// The paper's 2-DOF scenarios simulated with the full model (Dormand-Prince): residual
    /// oscillation of the passive joint after t_f, and the exact law's motion as planned.
    #[test]
    fn paper_2dof_residual_vibration() {
        use crate::metrics;
        use crate::simulate::{SimOptions, simulate};
        let links = two_dof_links();
        let passive = [pj(K2, C2)];
        let s = spec(&links, &passive);
        let robot = ReferenceRobot::new(&s).unwrap();
        let t_end = 2.6;
        let mut results = Vec::new();
        for (law, degree) in [
            (Law::Frictionless, 9),
            (Law::Frictionless, 11),
            (Law::FirstOrder, 11),
            (Law::Exact, 11),
        ] {
            let motion = Motion::new(&robot, two_dof_plan(degree), law).unwrap();
            let traj = simulate(
                &robot,
                &motion,
                &[0.0, 0.0],
                &[0.0, 0.0],
                t_end,
                &SimOptions::default(),
            )
            .unwrap();
            let t: Vec<f64> = traj.samples.iter().map(|x| x.t).collect();
            let q2: Vec<f64> = traj.samples.iter().map(|x| x.q[1]).collect();
            let r = metrics::residual_vibration(&t, &q2, 0.0, 0.6, t_end).unwrap();
            let (tw, qw) = metrics::window(&t, &q2, 0.6, t_end).unwrap();
            let f = metrics::dominant_frequency(tw, qw).unwrap();
            // Planned against simulated passive angle over the whole run.
            let planned_gap = traj
                .samples
                .iter()
                .map(|x| (x.q[1] - motion.joint_state(x.t).q[1]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{law}, degree {degree}: residual q2 after t_f: peak-to-peak {:.3e} rad, max \
                 {:.3e} rad, frequency {f:?} Hz; |q2 - planned| <= {planned_gap:.2e} rad",
                r.peak_to_peak, r.max_deviation
            );
            results.push((r, f, planned_gap));
        }
        // Frictionless: the passive joint rings at the natural frequency after t_f.
        for (r, f, _) in &results[..2] {
            assert!(r.max_deviation > 1e-3, "{r:?}");
            assert!((f.unwrap() - 1.42).abs() < 0.03, "{f:?}");
        }
        // First order: much smaller; exact: no oscillation, the motion is the planned one.
        assert!(results[2].0.max_deviation < results[1].0.max_deviation / 10.0);
        // The exact law leaves q2(t_f) = q_p(t_f) (from y1's derivatives above 5, not zero at
        // t_f for degree 11), which relaxes as e^(-k t / c) without crossing zero.
        assert!(results[3].0.max_deviation < results[2].0.max_deviation / 10.0);
        assert!(results[3].1.is_none(), "{:?}", results[3]);
        assert!(results[3].2 < 1e-9, "{:?}", results[3]);
    }

    /// Where both solvers are accurate they agree: the series with its homogeneous decay and
    /// the exact stepping with quadrature.
    #[test]
    fn exact_solvers_agree() {
        let links = two_dof_links();
        let plan = two_dof_plan(11);
        // c/k = 0.03 t_f: the series is accepted.
        let passive = [pj(K2, 0.03 * K2 * 0.6)];
        let s = spec(&links, &passive);
        let series = ExactTail::new(&s, plan.y1()).unwrap();
        assert!(!series.uses_stepping());
        let mut stepping = series.clone();
        stepping.solver = stepping.stepping_solver(256);
        stepping.x_end = stepping.states_at(1.0, 0).swap_remove(0);
        assert!(stepping.uses_stepping());
        let mut worst = [0.0_f64; 4];
        let mut peak = [0.0_f64; 4];
        for i in 0..=150 {
            let t = 0.9 * i as f64 / 150.0;
            let (a, b) = (series.state(t), stepping.state(t));
            for d in 0..3 {
                worst[d] = worst[d].max((a.passive[0][d] - b.passive[0][d]).abs());
                peak[d] = peak[d].max(a.passive[0][d].abs());
            }
            worst[3] = worst[3].max((a.torque - b.torque).abs());
            peak[3] = peak[3].max(a.torque.abs());
        }
        let rel: Vec<f64> = worst.iter().zip(&peak).map(|(w, p)| w / p).collect();
        eprintln!("series vs stepping (q, qd, qdd, torque): {rel:?}");
        assert!(rel.iter().all(|r| *r < 1e-10), "{rel:?}");
    }
}
