//! The two-point Hermite basis of degree `2r + 1` on `[0, 1]` in fixed-size arrays (the same
//! basis as `plan`'s, without an allocator), and the weights that choose a stop's end.
//!
//! `A_j(u) = u^j / j! (1 - u)^(r+1) sum_{k=0}^{r-j} C(r+k, k) u^k` has `A_j^(i)(0) = delta_ij`
//! and `A_j^(i)(1) = 0` for `i <= r`. A polynomial of degree `2r + 1` with derivatives `0 ..= r`
//! given at `u = 0` and at rest at `e` at `u = 1` is `e + (a_0 - e) A_0 + sum_(j >= 1) a_j A_j`
//! (`1 - A_0` is the basis function of the end value). The coefficients are integers over `j!`,
//! computed in `i128`, so the expansions about `u = 0` and about `u = 1` are exact before one
//! rounding each.

use super::{CAP, RCAP};

/// The basis for one `r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Basis {
    /// `r`: derivatives `0 ..= r` at each end; degree `2r + 1`.
    pub(super) r: usize,
    /// `at0[j][i]`: coefficient of `u^i` in `A_j(u)`.
    pub(super) at0: [[f64; CAP]; RCAP],
    /// `at1[j][i]`: coefficient of `w^i` in `A_j(1 - w)`.
    pub(super) at1: [[f64; CAP]; RCAP],
    /// `stop[j] = int A_j'' A_0'' / int (A_0'')^2` over `[0, 1]`: the end value of least
    /// `int (y'')^2` among the polynomials that start with normalised derivatives `a` and end at
    /// rest is `sum_j a_j stop[j]` ([`super::Online::stop`]).
    pub(super) stop: [f64; RCAP],
}

/// `a * b` of integer polynomials of lengths `la`, `lb` (the result has `la + lb - 1` terms).
fn mul(a: &[i128], b: &[i128], out: &mut [i128; 2 * CAP]) -> usize {
    *out = [0; 2 * CAP];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    a.len() + b.len() - 1
}

fn binomial(n: usize, k: usize) -> i128 {
    if k > n {
        return 0;
    }
    (0..k.min(n - k)).fold(1i128, |b, i| b * (n - i) as i128 / (i + 1) as i128)
}

/// `(1 - x)^n` into `out`; its length.
fn one_minus_pow(n: usize, out: &mut [i128; 2 * CAP]) -> usize {
    *out = [0; 2 * CAP];
    for (i, o) in out.iter_mut().enumerate().take(n + 1) {
        *o = if i % 2 == 0 { 1 } else { -1 } * binomial(n, i);
    }
    n + 1
}

/// `int_0^1 p'' q'' du` of two polynomials given by their coefficients.
fn second_derivative_product(p: &[f64; CAP], q: &[f64; CAP]) -> f64 {
    let mut s = 0.0;
    for i in 2..CAP {
        if p[i] == 0.0 {
            continue;
        }
        for l in 2..CAP {
            let (a, b) = (i as f64, l as f64);
            s += p[i] * a * (a - 1.0) * q[l] * b * (b - 1.0) / (a + b - 3.0);
        }
    }
    s
}

impl Basis {
    /// The basis of degree `2r + 1` (`r < RCAP`).
    pub(super) fn new(r: usize) -> Self {
        let mut at0 = [[0.0; CAP]; RCAP];
        let mut at1 = [[0.0; CAP]; RCAP];
        let mut t1 = [0i128; 2 * CAP];
        let mut t2 = [0i128; 2 * CAP];
        let mut t3 = [0i128; 2 * CAP];
        for j in 0..=r {
            let sum_len = r - j + 1;
            let mut sum = [0i128; CAP];
            for (k, s) in sum.iter_mut().enumerate().take(sum_len) {
                *s = binomial(r + k, k);
            }
            // S_j(1 - w) = sum_k C(r+k, k) (1 - w)^k.
            let mut mirrored = [0i128; CAP];
            for (k, c) in sum.iter().enumerate().take(sum_len) {
                let l = one_minus_pow(k, &mut t1);
                for i in 0..l {
                    mirrored[i] += c * t1[i];
                }
            }
            let factorial = (1..=j).product::<usize>() as f64;
            // Left: u^j (1 - u)^(r+1) S_j(u).
            let l1 = one_minus_pow(r + 1, &mut t1);
            let l2 = mul(&t1[..l1], &sum[..sum_len], &mut t2);
            for i in 0..l2 {
                if i + j < CAP {
                    at0[j][i + j] = t2[i] as f64 / factorial;
                }
            }
            // Right, in w = 1 - u: (1 - w)^j w^(r+1) S_j(1 - w).
            let l1 = one_minus_pow(j, &mut t1);
            let l3 = mul(&t1[..l1], &mirrored[..sum_len], &mut t3);
            for i in 0..l3 {
                if i + r + 1 < CAP {
                    at1[j][i + r + 1] = t3[i] as f64 / factorial;
                }
            }
        }
        let g00 = second_derivative_product(&at0[0], &at0[0]);
        let mut stop = [0.0; RCAP];
        for (j, s) in stop.iter_mut().enumerate().take(r + 1) {
            *s = second_derivative_product(&at0[j], &at0[0]) / g00;
        }
        Basis { r, at0, at1, stop }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn derivative(c: &[f64], x: f64, k: usize) -> f64 {
        let mut d = c.to_vec();
        for _ in 0..k {
            d = d
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, v)| v * i as f64)
                .collect();
        }
        d.iter().rev().fold(0.0, |acc, &v| acc * x + v)
    }

    #[test]
    fn basis_interpolates_and_its_two_expansions_agree() {
        for r in 1..RCAP {
            let b = Basis::new(r);
            for j in 0..=r {
                for i in 0..=r {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((derivative(&b.at0[j], 0.0, i) - want).abs() < 1e-15);
                    assert_eq!(derivative(&b.at1[j], 0.0, i), 0.0);
                }
                for u in [0.2, 0.5, 0.9] {
                    let (x, y) = (
                        derivative(&b.at0[j], u, 0),
                        derivative(&b.at1[j], 1.0 - u, 0),
                    );
                    let size: f64 = b.at0[j].iter().chain(&b.at1[j]).map(|c| c.abs()).sum();
                    assert!((x - y).abs() < 1e-14 * size, "r {r} j {j} u {u}");
                }
            }
            // The end value of a motion from rest at 0 to rest is 0, and the weights are finite.
            assert!(b.stop.iter().all(|s| s.is_finite()));
            assert!((b.stop[0] - 1.0).abs() < 1e-12);
        }
    }
}
