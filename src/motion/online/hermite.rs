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

/// A stop's end and its free start derivatives chosen together: among the polynomials that
/// start with the normalised derivatives `a_0 .. a_(f-1)` (what a state determines) and end at
/// rest, the end `e` and the derivatives `a_f ..= a_r` (what it leaves free) of least
/// `int (y'')^2`, as linear maps of the given ones. For the exact law's planned signal of one
/// passive joint, `y''` is the passive deflection over `-J_n`: the stop of least deflection
/// energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FreeStop {
    /// `f`: the first free derivative (`f > r`: none, and this is the plain stop).
    pub(super) first: usize,
    /// `e = a_0 - sum_(j < f) a_j u[j]`.
    pub(super) u: [f64; RCAP],
    /// `a_(f + i) = sum_(j < f) a_j free[i][j]`.
    pub(super) free: [[f64; RCAP]; RCAP],
}

impl FreeStop {
    /// The maps for `basis` with derivatives `first ..= r` free (none if `first > r`).
    pub(super) fn new(basis: &Basis, first: usize) -> Self {
        let r = basis.r;
        let mut out = FreeStop {
            first,
            u: [0.0; RCAP],
            free: [[0.0; RCAP]; RCAP],
        };
        if first == 0 || first > r {
            out.first = r + 1;
            // e = sum_j a_j stop[j] = a_0 - sum_j a_j (delta_0j - stop[j]).
            for j in 0..=r {
                out.u[j] = if j == 0 { 1.0 } else { 0.0 } - basis.stop[j];
            }
            return out;
        }
        // Unknowns x = (u, a_first, ..., a_r) with u = a_0 - e, y'' = u A_0'' + sum a_j A_j'':
        // the normal equations G_xx x = -G_xk a_k for each given a_k, k = 1 .. first - 1
        // (a_0 enters through u only).
        let unknown = |i: usize| if i == 0 { 0 } else { first + i - 1 };
        let n = r - first + 2;
        let g = |i: usize, j: usize| second_derivative_product(&basis.at0[i], &basis.at0[j]);
        let mut m = [[0.0; RCAP + 1]; RCAP + 1];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = g(unknown(i), unknown(j));
            }
        }
        for k in 1..first {
            let mut rhs = [0.0; RCAP + 1];
            for (i, v) in rhs.iter_mut().enumerate().take(n) {
                *v = -g(unknown(i), k);
            }
            let x = solve(m, rhs, n);
            out.u[k] = x[0];
            for i in 1..n {
                out.free[i - 1][k] = x[i];
            }
        }
        out
    }

    /// The end and the free derivatives for the given normalised derivatives `a[..first]`,
    /// written into `a[first..=r]`; returns the end.
    pub(super) fn apply(&self, a: &mut [f64; CAP], r: usize) -> f64 {
        let f = self.first.min(r + 1);
        let e = a[0] - (0..f).map(|j| a[j] * self.u[j]).sum::<f64>();
        for i in 0..(r + 1).saturating_sub(f) {
            a[f + i] = (0..f).map(|j| a[j] * self.free[i][j]).sum();
        }
        e
    }
}

/// `m x = b` for the leading `n x n` block, by Gaussian elimination with partial pivoting (the
/// Gram matrices here are positive definite).
fn solve(mut m: [[f64; RCAP + 1]; RCAP + 1], mut b: [f64; RCAP + 1], n: usize) -> [f64; RCAP + 1] {
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap_or(c);
        m.swap(c, p);
        b.swap(c, p);
        for i in c + 1..n {
            let f = m[i][c] / m[c][c];
            for j in c..n {
                m[i][j] -= f * m[c][j];
            }
            b[i] -= f * b[c];
        }
    }
    let mut x = [0.0; RCAP + 1];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| m[c][j] * x[j]).sum();
        x[c] = (b[c] - s) / m[c][c];
    }
    x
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

    /// `int_0^1 (y'')^2` by Simpson's rule on 2000 intervals (an independent quadrature).
    fn bending(b: &Basis, a: &[f64], e: f64) -> f64 {
        let mut c = [0.0; CAP];
        c[0] = e;
        for (j, &aj) in a.iter().enumerate() {
            let w = if j == 0 { aj - e } else { aj };
            for i in 0..CAP {
                c[i] += w * b.at0[j][i];
            }
        }
        crate::math::simpson(0.0, 1.0, 2000, |u| derivative(&c, u, 2).powi(2))
    }

    #[test]
    fn the_free_stop_bends_least() {
        for (r, first) in [(5, 5), (6, 5), (5, 3), (2, 3)] {
            let b = Basis::new(r);
            let fs = FreeStop::new(&b, first);
            let mut a = [0.0; CAP];
            let given = [0.3, -1.2, 2.5, 0.7, -4.0];
            a[..first.min(r + 1)].copy_from_slice(&given[..first.min(r + 1)]);
            let e = fs.apply(&mut a, r);
            let best = bending(&b, &a[..=r], e);
            // Moving the end or any free derivative bends more.
            for d in [1e-3, -1e-3] {
                assert!(bending(&b, &a[..=r], e + d) > best, "r {r} end");
                for j in first..=r {
                    // A free derivative's basis function is small (`u^j / j!`): a step of its
                    // own size.
                    let mut p = a;
                    p[j] += d * 10.0 * a[j].abs().max(1.0);
                    assert!(
                        bending(&b, &p[..=r], e) > best,
                        "r {r} a_{j}: {} against {best}, e {e}, a {a:?}, end moved {}",
                        bending(&b, &p[..=r], e),
                        bending(&b, &a[..=r], e + d)
                    );
                }
            }
            // With nothing free it is the plain stop.
            if first > r {
                let plain: f64 = (0..=r).map(|j| a[j] * b.stop[j]).sum();
                assert!((plain - e).abs() < 1e-12, "{plain} {e}");
            }
        }
    }
}
