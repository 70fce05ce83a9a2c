//! Rest-to-rest polynomial trajectories for the flat outputs (paper section 4, eq. 31).
//!
//! A rest-to-rest polynomial of degree `2r + 1` goes from `y0` at `t = 0` to `yf` at `t = t_f`
//! with derivatives `1 ..= r` zero at both ends. Its coefficients come from the linear system of
//! the boundary conditions (the paper's eq. 31), set up and solved (LU, nalgebra) in normalised
//! time `tau = t / t_f`, where the system stays well conditioned for degree 15, 21 and more; in
//! seconds it is badly conditioned from degree 11 on. Derivatives with respect to `t` are the
//! normalised ones times `t_f^-k`.
//!
//! A [`Plan`] holds the flat outputs of an arm with `p` passive joints (see `physics.md`,
//! "Flat outputs"): `y1 = th_n = q_1 + ... + q_n` and `y_i = q_{i-1}` for `i = 2 ..= n-p`.

use core::fmt;

use nalgebra::{DMatrix, DVector};

/// Degree of the proximal flat outputs `y_2 ..= y_{n-p}` when none is given: quintic, so that
/// `q`, `qd` and `qdd` of the proximal joints are continuous and at rest at both ends.
pub const DEFAULT_PROXIMAL_DEGREE: usize = 5;

/// Highest polynomial degree accepted. The condition number of the boundary-condition system
/// grows about a thousandfold every 4 degrees (1.6e14 at degree 21, 1.3e17 at degree 25); with
/// the compensated iterative refinement used here the coefficients are still correctly rounded
/// at 25, beyond that `f64` cannot resolve the system.
pub const MAX_DEGREE: usize = 25;

/// A passive joint angle at either end larger than this (rad) is not "at rest".
pub const REST_TOLERANCE: f64 = 1e-12;

/// Which end of a motion a value belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The start, `t = 0`.
    Start,
    /// The end, `t = t_f`.
    End,
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            End::Start => "start",
            End::End => "end",
        })
    }
}

/// Why a trajectory or a plan could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanError {
    /// The motion time is not a positive finite number.
    BadDuration {
        /// The motion time given, s.
        tf: f64,
    },
    /// A boundary value is NaN or infinite.
    NonFinite {
        /// What the value is (for example "start angle of joint 2").
        what: String,
        /// The value given.
        value: f64,
    },
    /// The polynomial degree is even, below 3 or above [`MAX_DEGREE`].
    BadDegree {
        /// Which polynomial (for example "y1").
        what: &'static str,
        /// The degree given.
        degree: usize,
    },
    /// The arm has no motor: `p >= n`, or no joints at all.
    NoMotor {
        /// Number of joints `n`.
        joints: usize,
        /// Number of passive joints `p`.
        passive: usize,
    },
    /// The start and end configurations do not have one angle per joint.
    WrongLength {
        /// Which configuration.
        end: End,
        /// The number of joints `n` expected.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A passive joint is not at rest (`q = 0`) at the start or at the end.
    PassiveNotAtRest {
        /// Which end of the motion.
        end: End,
        /// The joint, 1-based.
        joint: usize,
        /// Its angle given, rad.
        angle: f64,
    },
    /// The boundary-condition system could not be solved (should not happen for valid degrees).
    Singular {
        /// The degree whose system failed.
        degree: usize,
    },
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::BadDuration { tf } => write!(
                f,
                "motion time t_f = {tf} s is not valid: it must be a finite number greater than 0"
            ),
            PlanError::NonFinite { what, value } => {
                write!(
                    f,
                    "{what} is {value}: boundary values must be finite numbers"
                )
            }
            PlanError::BadDegree { what, degree } => write!(
                f,
                "degree {degree} of the {what} polynomial is not valid: a rest-to-rest polynomial \
                 has odd degree 2r+1 between 3 and {MAX_DEGREE} (3, 5, 7, 9, 11, ...)"
            ),
            PlanError::NoMotor { joints, passive } => write!(
                f,
                "an arm with {joints} joints and {passive} passive joints has no motor: the \
                 number of passive joints must be less than the number of joints"
            ),
            PlanError::WrongLength {
                end,
                expected,
                found,
            } => write!(
                f,
                "the {end} configuration has {found} joint angles, but the arm has {expected} \
                 joints: give one angle (rad) per joint"
            ),
            PlanError::PassiveNotAtRest { end, joint, angle } => write!(
                f,
                "passive joint {joint} is at {angle} rad at the {end} of the motion: the passive \
                 joints must be at rest (q = 0, spring unloaded) at both ends of a rest-to-rest \
                 motion (|q| <= {REST_TOLERANCE:e} rad)"
            ),
            PlanError::Singular { degree } => write!(
                f,
                "the boundary-condition system of the degree-{degree} polynomial is singular"
            ),
        }
    }
}

impl std::error::Error for PlanError {}

/// A rest-to-rest polynomial `y(t)` of odd degree `2r + 1`: `y(0) = y0`, `y(t_f) = yf`, and
/// derivatives `1 ..= r` zero at both ends. Before `0` and after `t_f` it is at rest at `y0` and
/// `yf` (all derivatives zero).
///
/// Internally `y(t) = y0 + (yf - y0) s(t / t_f)` with `s` the normalised polynomial (`s(0) = 0`,
/// `s(1) = 1`). `s` is evaluated by Horner's rule about the nearer end, using its symmetry
/// `s(tau) = 1 - s(1 - tau)`: near `tau = 1` that avoids the cancellation of the large
/// alternating monomial coefficients, so the values and derivatives at `t_f` are exact.
#[derive(Clone, Debug, PartialEq)]
pub struct RestToRest {
    y0: f64,
    yf: f64,
    tf: f64,
    degree: usize,
    /// `deriv[k][i]`: coefficient of `tau^i` in `s^(k)(tau)`; `deriv[0]` are the coefficients of
    /// `s`.
    deriv: Vec<Vec<f64>>,
}

impl RestToRest {
    /// The rest-to-rest polynomial of the given odd `degree >= 3` from `y0` at `t = 0` to `yf` at
    /// `t = tf`.
    ///
    /// # Errors
    /// [`PlanError::BadDuration`] if `tf` is not a positive finite number,
    /// [`PlanError::NonFinite`] if `y0` or `yf` is not finite, [`PlanError::BadDegree`] if the
    /// degree is even, below 3 or above [`MAX_DEGREE`].
    pub fn new(y0: f64, yf: f64, tf: f64, degree: usize) -> Result<Self, PlanError> {
        Self::named(y0, yf, tf, degree, "trajectory")
    }

    fn named(
        y0: f64,
        yf: f64,
        tf: f64,
        degree: usize,
        what: &'static str,
    ) -> Result<Self, PlanError> {
        if !(tf.is_finite() && tf > 0.0) {
            return Err(PlanError::BadDuration { tf });
        }
        for (name, value) in [("start value", y0), ("end value", yf)] {
            if !value.is_finite() {
                return Err(PlanError::NonFinite {
                    what: format!("{name} of the {what}"),
                    value,
                });
            }
        }
        let coeffs = normalised_coefficients(degree).map_err(|e| match e {
            PlanError::BadDegree { degree, .. } => PlanError::BadDegree { what, degree },
            other => other,
        })?;
        let deriv = derivative_table(&coeffs);
        Ok(RestToRest {
            y0,
            yf,
            tf,
            degree,
            deriv,
        })
    }

    /// Polynomial degree `2r + 1`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// `r`: derivatives `1 ..= r` vanish at both ends (and are continuous at `0` and `t_f` with
    /// the rest before and after).
    pub fn rest_order(&self) -> usize {
        (self.degree - 1) / 2
    }

    /// Motion time `t_f`, s.
    pub fn duration(&self) -> f64 {
        self.tf
    }

    /// Value at `t = 0`.
    pub fn start(&self) -> f64 {
        self.y0
    }

    /// Value at `t = t_f`.
    pub fn end(&self) -> f64 {
        self.yf
    }

    /// Coefficients `c_0 ..= c_{2r+1}` of the normalised polynomial
    /// `s(tau) = sum_j c_j tau^j`, `s(0) = 0`, `s(1) = 1` (the "smoothstep" polynomial; degree 5:
    /// `10 tau^3 - 15 tau^4 + 6 tau^5`).
    pub fn normalised_coefficients(&self) -> &[f64] {
        &self.deriv[0]
    }

    /// Coefficients `a_j` of the polynomial in seconds, `y(t) = sum_j a_j t^j` on `[0, t_f]`
    /// (as the paper's eq. 31 would give them; evaluating this form loses accuracy for high
    /// degrees, which [`RestToRest::eval`] avoids).
    pub fn coefficients(&self) -> Vec<f64> {
        let delta = self.yf - self.y0;
        let mut scale = 1.0;
        self.deriv[0]
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let a = delta * c * scale;
                scale /= self.tf;
                if j == 0 { self.y0 + a } else { a }
            })
            .collect()
    }

    /// Writes `y^(k)(t)` into `out[k]` for `k = 0 .. out.len()`. Before `0` and after `t_f` the
    /// value is `y0` or `yf` and every derivative is zero; derivatives above the degree are zero.
    /// A NaN `t` gives NaN.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if t.is_nan() {
            out.fill(f64::NAN);
            return;
        }
        if t <= 0.0 || t >= self.tf {
            out.fill(0.0);
            if let Some(v) = out.first_mut() {
                *v = if t <= 0.0 { self.y0 } else { self.yf };
            }
            return;
        }
        self.eval_normalised(t / self.tf, out);
        let mut scale = 1.0;
        for o in out.iter_mut().skip(1) {
            scale /= self.tf;
            *o *= scale;
        }
    }

    /// Writes the derivatives with respect to normalised time `tau = t / t_f` of the polynomial
    /// piece, `d^k y / d tau^k = (yf - y0) s^(k)(tau)` (`k = 0`: the value), into `out[k]`.
    /// `tau` is clamped to `[0, 1]`, so at the ends these are the one-sided values of the
    /// polynomial (its derivatives above `r` do not vanish there), not the rest outside.
    pub fn eval_normalised(&self, tau: f64, out: &mut [f64]) {
        if tau.is_nan() {
            out.fill(f64::NAN);
            return;
        }
        let tau = tau.clamp(0.0, 1.0);
        let delta = self.yf - self.y0;
        let (u, mirrored) = if tau > 0.5 {
            (1.0 - tau, true)
        } else {
            (tau, false)
        };
        for (k, o) in out.iter_mut().enumerate() {
            let s = self.deriv.get(k).map_or(0.0, |c| horner(c, u));
            *o = if k == 0 {
                if mirrored {
                    self.yf - delta * s
                } else {
                    self.y0 + delta * s
                }
            } else {
                // s^(k)(tau) = -(-1)^k s^(k)(1 - tau) for k >= 1.
                let sign = if mirrored && k % 2 == 0 { -1.0 } else { 1.0 };
                sign * delta * s
            };
        }
    }

    /// `y(t)`.
    pub fn value(&self, t: f64) -> f64 {
        self.derivative(t, 0)
    }

    /// `y^(k)(t)` (k = 0 is the value).
    pub fn derivative(&self, t: f64, k: usize) -> f64 {
        let mut out = vec![0.0; k + 1];
        self.eval(t, &mut out);
        out[k]
    }

    /// The normalised polynomial's `k`-th derivative at `tau` by plain Horner about `tau = 0`
    /// (no mirroring), for tests of the coefficients themselves.
    #[cfg(test)]
    fn raw_normalised(&self, tau: f64, k: usize) -> f64 {
        self.deriv.get(k).map_or(0.0, |c| horner(c, tau))
    }
}

fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// `deriv[k][i]` = coefficient of `tau^i` in the `k`-th derivative.
fn derivative_table(c: &[f64]) -> Vec<Vec<f64>> {
    let mut table = vec![c.to_vec()];
    for _ in 1..c.len() {
        let prev = table.last().map_or(&[][..], |v| v.as_slice());
        let next: Vec<f64> = prev
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, ci)| ci * i as f64)
            .collect();
        table.push(next);
    }
    table
}

/// `b - a . x` with about twice the working precision (Ogita, Rump and Oishi's `Dot2`: exact
/// products through fused multiply-add, exact sums through TwoSum).
fn compensated_residual(b: f64, a: &[f64], x: &[f64]) -> f64 {
    let mut sum = b;
    let mut err = 0.0;
    for (&ai, &xi) in a.iter().zip(x) {
        let p = -ai * xi;
        let p_err = (-ai).mul_add(xi, -p);
        let s = sum + p;
        let z = s - sum;
        let s_err = (sum - (s - z)) + (p - z);
        sum = s;
        err += p_err + s_err;
    }
    sum + err
}

/// Binomial coefficient as `f64` (exact while it fits in 53 bits, which holds for `n <= 41`).
fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    let mut b: u128 = 1;
    for i in 0..k {
        b = b * (n - i) as u128 / (i + 1) as u128;
    }
    b as f64
}

/// Coefficients of the normalised rest-to-rest polynomial `s` of the given degree, from the
/// boundary-condition system (paper eq. 31) in normalised time. Its rows at `tau = 0` read
/// `s^(k)(0) = k! c_k = 0` for `k = 0 ..= r`, so `c_0 ..= c_r` vanish; its rows at `tau = 1`,
/// divided by `k!`, read `sum_j C(j, k) c_j = delta_k0` and give the top coefficients
/// `c_{r+1} ..= c_{2r+1}` through an `(r+1)`-square LU solve. (Dividing by `k!` turns the entries
/// `j! / (j-k)!` into binomial coefficients, exact integers in `f64`.)
fn normalised_coefficients(degree: usize) -> Result<Vec<f64>, PlanError> {
    if degree < 3 || degree.is_multiple_of(2) || degree > MAX_DEGREE {
        return Err(PlanError::BadDegree {
            what: "trajectory",
            degree,
        });
    }
    let r = (degree - 1) / 2;
    let size = r + 1;
    let a = DMatrix::<f64>::from_fn(size, size, |k, j| binomial(r + 1 + j, k));
    let mut b = DVector::<f64>::zeros(size);
    b[0] = 1.0;
    let lu = a.clone().lu();
    let mut x = lu.solve(&b).ok_or(PlanError::Singular { degree })?;
    // Iterative refinement with the residual computed in twice the working precision (the
    // matrix and right-hand side are exact integers), so the coefficients come out correctly
    // rounded rather than with the LU's cond(A) * eps error.
    for _ in 0..4 {
        let residual = DVector::from_iterator(
            size,
            (0..size).map(|i| {
                let row: Vec<f64> = (0..size).map(|j| a[(i, j)]).collect();
                compensated_residual(b[i], &row, x.as_slice())
            }),
        );
        match lu.solve(&residual) {
            Some(dx) => x += dx,
            None => break,
        }
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::Singular { degree });
    }
    let mut c = vec![0.0; size];
    c.extend(x.iter().copied());
    Ok(c)
}

/// The flat outputs of a rest-to-rest motion of an arm with `n` joints, `p` of them passive:
/// `y1 = th_n = q_1 + ... + q_n` (the absolute angle of the last link) and `y_i = q_{i-1}` for
/// `i = 2 ..= n-p` (the proximal motor joints `1 ..= n-p-1`). The joint `n-p` (the last motor)
/// and the passive joints follow from `y1` through a torque law (see [`crate::laws`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    joints: usize,
    passive: usize,
    tf: f64,
    start: Vec<f64>,
    end: Vec<f64>,
    y1: RestToRest,
    proximal: Vec<RestToRest>,
}

impl Plan {
    /// A plan from `start` to `end` (joint angles `q_1 ..= q_n`, rad) in `tf` seconds for an arm
    /// whose last `passive` joints are passive, with a degree-`y1_degree` polynomial for `y1`
    /// and degree-[`DEFAULT_PROXIMAL_DEGREE`] polynomials for the proximal outputs.
    ///
    /// # Errors
    /// As [`Plan::with_degrees`].
    pub fn new(
        start: &[f64],
        end: &[f64],
        passive: usize,
        tf: f64,
        y1_degree: usize,
    ) -> Result<Self, PlanError> {
        Self::with_degrees(start, end, passive, tf, y1_degree, DEFAULT_PROXIMAL_DEGREE)
    }

    /// A plan with an explicit degree for the proximal outputs `y_2 ..= y_{n-p}` too.
    ///
    /// # Errors
    /// [`PlanError::NoMotor`] if `passive >= start.len()`, [`PlanError::WrongLength`] if `end`
    /// has a different length, [`PlanError::NonFinite`] for a NaN or infinite angle,
    /// [`PlanError::PassiveNotAtRest`] if a passive joint is not at 0 at either end,
    /// [`PlanError::BadDuration`] and [`PlanError::BadDegree`] as [`RestToRest::new`].
    pub fn with_degrees(
        start: &[f64],
        end: &[f64],
        passive: usize,
        tf: f64,
        y1_degree: usize,
        proximal_degree: usize,
    ) -> Result<Self, PlanError> {
        let joints = start.len();
        if passive >= joints {
            return Err(PlanError::NoMotor { joints, passive });
        }
        if end.len() != joints {
            return Err(PlanError::WrongLength {
                end: End::End,
                expected: joints,
                found: end.len(),
            });
        }
        for (which, q) in [(End::Start, start), (End::End, end)] {
            for (i, &angle) in q.iter().enumerate() {
                if !angle.is_finite() {
                    return Err(PlanError::NonFinite {
                        what: format!("{which} angle of joint {}", i + 1),
                        value: angle,
                    });
                }
            }
            for (i, &angle) in q.iter().enumerate().skip(joints - passive) {
                if angle.abs() > REST_TOLERANCE {
                    return Err(PlanError::PassiveNotAtRest {
                        end: which,
                        joint: i + 1,
                        angle,
                    });
                }
            }
        }
        let y1 = RestToRest::named(start.iter().sum(), end.iter().sum(), tf, y1_degree, "y1")?;
        let proximal = (0..joints - passive - 1)
            .map(|i| RestToRest::named(start[i], end[i], tf, proximal_degree, "proximal output"))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Plan {
            joints,
            passive,
            tf,
            start: start.to_vec(),
            end: end.to_vec(),
            y1,
            proximal,
        })
    }

    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.joints
    }

    /// Number of passive joints `p`.
    pub fn passive_count(&self) -> usize {
        self.passive
    }

    /// Number of motors `n - p`.
    pub fn motors(&self) -> usize {
        self.joints - self.passive
    }

    /// Planned motion time `t_f`, s.
    pub fn duration(&self) -> f64 {
        self.tf
    }

    /// Start configuration `q_1 ..= q_n`, rad.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// End configuration `q_1 ..= q_n`, rad.
    pub fn end(&self) -> &[f64] {
        &self.end
    }

    /// The trajectory of `y1 = th_n`.
    pub fn y1(&self) -> &RestToRest {
        &self.y1
    }

    /// The trajectories of the proximal joints `q_1 ..= q_{n-p-1}` (flat outputs
    /// `y_2 ..= y_{n-p}`).
    pub fn proximal(&self) -> &[RestToRest] {
        &self.proximal
    }

    /// `y1^(k)(t)` into `out[k]` for `k = 0 .. out.len()`.
    pub fn y1_derivatives(&self, t: f64, out: &mut [f64]) {
        self.y1.eval(t, out);
    }

    /// `y1` and its derivatives `0 ..= max_order` at `t`.
    pub fn y1_at(&self, t: f64, max_order: usize) -> Vec<f64> {
        let mut out = vec![0.0; max_order + 1];
        self.y1.eval(t, &mut out);
        out
    }

    /// `[q, qd, qdd]` of the proximal joints `1 ..= n-p-1` at `t`, into `out` (as far as both
    /// reach; `out.len()` should be `n - p - 1`).
    pub fn proximal_into(&self, t: f64, out: &mut [[f64; 3]]) {
        for (o, y) in out.iter_mut().zip(&self.proximal) {
            y.eval(t, o);
        }
    }

    /// `[q, qd, qdd]` of the proximal joints `1 ..= n-p-1` at `t`, the form
    /// [`crate::FlatRobot::motor_torques`] takes.
    pub fn proximal_at(&self, t: f64) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.proximal.len()];
        self.proximal_into(t, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed form of the normalised rest-to-rest ("smoothstep") polynomial of degree 2r+1:
    /// `s(x) = sum_{j=0}^{r} (-1)^j C(r+j, j) C(2r+1, r-j) x^(r+1+j)`.
    fn smoothstep(r: usize) -> Vec<f64> {
        let mut c = vec![0.0; 2 * r + 2];
        for j in 0..=r {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            c[r + 1 + j] = sign * binomial(r + j, j) * binomial(2 * r + 1, r - j);
        }
        c
    }

    #[test]
    fn quintic_is_10_15_6() {
        let y = RestToRest::new(0.0, 1.0, 1.0, 5).unwrap();
        let c = y.normalised_coefficients();
        let expect = [0.0, 0.0, 0.0, 10.0, -15.0, 6.0];
        for (a, b) in c.iter().zip(expect) {
            assert!((a - b).abs() < 1e-13, "{c:?}");
        }
    }

    #[test]
    fn coefficients_match_smoothstep_closed_form() {
        let mut worst: f64 = 0.0;
        for degree in (3..=MAX_DEGREE).step_by(2) {
            let y = RestToRest::new(0.0, 1.0, 1.0, degree).unwrap();
            let exact = smoothstep((degree - 1) / 2);
            for (a, b) in y.normalised_coefficients().iter().zip(&exact) {
                // Each coefficient to 1e-12 of its own size (zeros exactly).
                let rel = (a - b).abs() / b.abs().max(1.0);
                worst = worst.max(rel);
                assert!(rel < 1e-12, "degree {degree}: {a} vs {b} (rel {rel:e})");
            }
        }
        eprintln!("worst relative coefficient error up to degree {MAX_DEGREE}: {worst:e}");
    }

    #[test]
    fn boundary_derivatives_vanish() {
        for degree in (3..=21).step_by(2) {
            let r = (degree - 1) / 2;
            let y = RestToRest::new(0.0, 1.0, 1.0, degree).unwrap();
            for k in 1..=r {
                // Scale: the largest |s^(k)| on [0, 1].
                let peak = (0..=400)
                    .map(|i| y.raw_normalised(i as f64 / 400.0, k).abs())
                    .fold(0.0_f64, f64::max);
                for tau in [0.0, 1.0] {
                    let raw = y.raw_normalised(tau, k).abs() / peak;
                    assert!(raw < 1e-9, "degree {degree} k {k} tau {tau}: {raw:e}");
                }
            }
            // The public evaluation is exact at the ends.
            let mut out = vec![0.0; r + 1];
            y.eval(1.0 - 1e-300, &mut out);
            for (k, v) in out.iter().enumerate().skip(1) {
                assert!(v.abs() < 1e-9, "degree {degree}: y^({k}) = {v}");
            }
            // The first derivative that is not constrained is nonzero at the ends.
            assert!(y.raw_normalised(0.0, r + 1).abs() > 1.0);
        }
    }

    #[test]
    fn values_and_scaled_derivatives() {
        let (y0, yf, tf) = (0.3, 2.1, 0.6);
        let y = RestToRest::new(y0, yf, tf, 11).unwrap();
        assert_eq!(y.value(0.0), y0);
        assert_eq!(y.value(tf), yf);
        assert!((y.value(tf / 2.0) - (y0 + yf) / 2.0).abs() < 1e-14);
        // Derivatives against central differences and against the seconds-form coefficients
        // differentiated term by term (an independent code path).
        let a = y.coefficients();
        let peaks: Vec<f64> = (0..=12)
            .map(|k| {
                (0..=600)
                    .map(|i| y.derivative(tf * i as f64 / 600.0, k).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let h = 1e-4;
        let mut worst_fd: f64 = 0.0;
        let mut worst_poly: f64 = 0.0;
        for &t in &[0.05, 0.2, 0.31, 0.45, 0.58] {
            let mut d = [0.0; 12];
            y.eval(t, &mut d);
            for k in 0..4 {
                let fd = (y.derivative(t + h, k) - y.derivative(t - h, k)) / (2.0 * h);
                worst_fd = worst_fd.max((fd - d[k + 1]).abs() / peaks[k + 1]);
            }
            for (k, dk) in d.iter().enumerate() {
                let mut c: Vec<f64> = a.clone();
                for _ in 0..k {
                    c = c
                        .iter()
                        .enumerate()
                        .skip(1)
                        .map(|(j, v)| v * j as f64)
                        .collect();
                }
                worst_poly = worst_poly.max((horner(&c, t) - dk).abs() / peaks[k]);
            }
        }
        eprintln!("finite differences {worst_fd:e}, seconds-form polynomial {worst_poly:e}");
        assert!(worst_fd < 1e-6, "{worst_fd:e}");
        assert!(worst_poly < 1e-11, "{worst_poly:e}");
        // The two Horner branches agree at the midpoint.
        let eps = 1e-12;
        for (k, peak) in peaks.iter().enumerate() {
            let a = y.derivative(tf * (0.5 - eps), k);
            let b = y.derivative(tf * (0.5 + eps), k);
            assert!((a - b).abs() <= 1e-10 * peak, "k {k}: {a} vs {b}");
        }
        // Seconds-form coefficients reproduce the same values.
        let a = y.coefficients();
        for &t in &[0.1, 0.3, 0.5] {
            let v = horner(&a, t);
            assert!((v - y.value(t)).abs() < 1e-12);
        }
    }

    #[test]
    fn at_rest_outside_the_motion() {
        let y = RestToRest::new(-1.0, 1.0, 2.0, 7).unwrap();
        let mut out = [9.0; 5];
        y.eval(-0.1, &mut out);
        assert_eq!(out, [-1.0, 0.0, 0.0, 0.0, 0.0]);
        y.eval(2.5, &mut out);
        assert_eq!(out, [1.0, 0.0, 0.0, 0.0, 0.0]);
        y.eval(f64::NAN, &mut out);
        assert!(out.iter().all(|v| v.is_nan()));
        // Derivatives above the degree are zero; the degree-th is constant.
        let mut high = [0.0; 10];
        y.eval(0.7, &mut high);
        assert_eq!(high[8], 0.0);
        assert_eq!(high[9], 0.0);
        let c7 = 5040.0 * y.normalised_coefficients()[7] * 2.0 / 2f64.powi(7);
        assert!((high[7] - c7).abs() < 1e-9 * c7.abs());
    }

    #[test]
    fn trajectory_errors() {
        assert_eq!(
            RestToRest::new(0.0, 1.0, 0.0, 5),
            Err(PlanError::BadDuration { tf: 0.0 })
        );
        assert!(matches!(
            RestToRest::new(0.0, 1.0, f64::NAN, 5),
            Err(PlanError::BadDuration { .. })
        ));
        assert!(matches!(
            RestToRest::new(0.0, 1.0, -1.0, 5),
            Err(PlanError::BadDuration { .. })
        ));
        assert!(matches!(
            RestToRest::new(f64::INFINITY, 1.0, 1.0, 5),
            Err(PlanError::NonFinite { .. })
        ));
        for degree in [0, 1, 2, 4, 10, MAX_DEGREE + 2] {
            let e = RestToRest::new(0.0, 1.0, 1.0, degree).unwrap_err();
            assert!(matches!(e, PlanError::BadDegree { .. }));
            let msg = e.to_string();
            assert!(
                msg.contains("odd degree") && msg.contains(&degree.to_string()),
                "{msg}"
            );
        }
    }

    #[test]
    fn plan_outputs() {
        let d = core::f64::consts::PI / 180.0;
        let start = [-20.0 * d, -20.0 * d, -20.0 * d, 0.0];
        let end = [185.0 * d, 35.0 * d, 20.0 * d, 0.0];
        let plan = Plan::new(&start, &end, 1, 0.5, 11).unwrap();
        assert_eq!((plan.dof(), plan.passive_count(), plan.motors()), (4, 1, 3));
        assert_eq!(plan.y1().degree(), 11);
        assert_eq!(plan.proximal().len(), 2);
        assert!(plan.proximal().iter().all(|p| p.degree() == 5));
        let y = plan.y1_at(0.0, 3);
        assert!((y[0] - (-60.0 * d)).abs() < 1e-15 && y[1] == 0.0);
        let y = plan.y1_at(0.5, 3);
        assert!((y[0] - 240.0 * d).abs() < 1e-14);
        let prox = plan.proximal_at(0.5);
        assert!((prox[0][0] - 185.0 * d).abs() < 1e-14 && (prox[1][0] - 35.0 * d).abs() < 1e-14);
        let mid = plan.proximal_at(0.25);
        assert!((mid[1][0] - 7.5 * d).abs() < 1e-14);
        assert!(mid[0][1] > 0.0);
        // 2-DOF: no proximal outputs.
        let plan = Plan::with_degrees(&[0.0, 0.0], &[3.0, 0.0], 1, 0.6, 9, 7).unwrap();
        assert!(plan.proximal_at(0.3).is_empty());
    }

    #[test]
    fn plan_errors() {
        let e = Plan::new(&[0.0, 0.1], &[1.0, 0.0], 1, 1.0, 9).unwrap_err();
        assert_eq!(
            e,
            PlanError::PassiveNotAtRest {
                end: End::Start,
                joint: 2,
                angle: 0.1
            }
        );
        assert!(
            e.to_string()
                .contains("must be at rest (q = 0, spring unloaded)")
        );
        let e = Plan::new(&[0.0, 0.0, 0.0], &[1.0, 0.0, 1e-9], 2, 1.0, 9).unwrap_err();
        assert!(matches!(
            e,
            PlanError::PassiveNotAtRest {
                end: End::End,
                joint: 3,
                ..
            }
        ));
        assert!(Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, 1.0, 9).is_ok());
        assert!(Plan::new(&[0.0, 1e-13], &[1.0, 0.0], 1, 1.0, 9).is_ok());
        assert!(matches!(
            Plan::new(&[0.0, 0.0], &[1.0, 0.0, 0.0], 1, 1.0, 9),
            Err(PlanError::WrongLength { found: 3, .. })
        ));
        assert!(matches!(
            Plan::new(&[0.0, 0.0], &[1.0, 0.0], 2, 1.0, 9),
            Err(PlanError::NoMotor { .. })
        ));
        assert!(matches!(
            Plan::new(&[], &[], 0, 1.0, 9),
            Err(PlanError::NoMotor { .. })
        ));
        assert!(matches!(
            Plan::new(&[f64::NAN, 0.0], &[1.0, 0.0], 1, 1.0, 9),
            Err(PlanError::NonFinite { .. })
        ));
        assert!(matches!(
            Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, -1.0, 9),
            Err(PlanError::BadDuration { .. })
        ));
        let e = Plan::new(&[0.0, 0.0], &[1.0, 0.0], 1, 1.0, 8).unwrap_err();
        assert_eq!(
            e,
            PlanError::BadDegree {
                what: "y1",
                degree: 8
            }
        );
        let e = Plan::with_degrees(&[0.0, 0.0, 0.0], &[1.0, 1.0, 0.0], 1, 1.0, 9, 4).unwrap_err();
        assert!(e.to_string().contains("proximal output"));
    }
}
