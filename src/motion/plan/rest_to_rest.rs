//! One rest-to-rest polynomial (paper eq. 31), solved in normalised time.

use nalgebra::{DMatrix, DVector};

use super::MAX_DEGREE;
use super::error::PlanError;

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
        let what = "trajectory";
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
        let coeffs = normalised_coefficients(degree)?;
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

pub(super) fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// `deriv[k][i]` = coefficient of `tau^i` in the `k`-th derivative.
pub(super) fn derivative_table(c: &[f64]) -> Vec<Vec<f64>> {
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

/// `a x = b` by LU, then `passes` rounds of iterative refinement with the residual computed in
/// twice the working precision ([`compensated_residual`]); a singular or non-finite solution is
/// [`PlanError::Singular`] for a polynomial of `degree`.
pub(super) fn solve_refined(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    passes: usize,
    degree: usize,
) -> Result<DVector<f64>, PlanError> {
    let size = b.len();
    let lu = a.clone().lu();
    let mut x = lu.solve(b).ok_or(PlanError::Singular { degree })?;
    for _ in 0..passes {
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
    Ok(x)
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
    // The matrix and right-hand side are exact integers, so four refinements give the
    // coefficients correctly rounded rather than with the LU's cond(A) * eps error.
    let x = solve_refined(&a, &b, 4, degree)?;
    let mut c = vec![0.0; size];
    c.extend(x.iter().copied());
    Ok(c)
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
}
