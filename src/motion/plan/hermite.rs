//! The two-point Hermite basis of degree `2r + 1` on `[0, 1]`, in exact integer arithmetic.
//!
//! `A_j(u) = u^j / j! (1 - u)^(r+1) sum_{k=0}^{r-j} C(r+k, k) u^k` has `A_j^(i)(0) = delta_ij` and
//! `A_j^(i)(1) = 0` for `i <= r`; `B_j(u) = (-1)^j A_j(1 - u)` is its mirror at `u = 1`. A
//! polynomial of degree `2r + 1` with values and derivatives `1 ..= r` given at both ends is
//! `sum_j a_j A_j + b_j B_j`. The coefficients are integers (times `1 / j!`), computed in `i128`,
//! so both Taylor expansions, about `u = 0` and about `u = 1`, are exact before the one rounding
//! to `f64`.

/// The basis for one `r`: for each `j = 0 ..= r`, the Taylor coefficients of `A_j` about `0`
/// (`at0[j][i]`: of `u^i`) and about `1` (`at1[j][i]`: of `w^i` in `A_j(1 - w)`).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Hermite {
    pub(super) r: usize,
    pub(super) at0: Vec<Vec<f64>>,
    pub(super) at1: Vec<Vec<f64>>,
}

fn mul(a: &[i128], b: &[i128]) -> Vec<i128> {
    let mut out = vec![0i128; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn binomial(n: usize, k: usize) -> i128 {
    if k > n {
        return 0;
    }
    (0..k.min(n - k)).fold(1i128, |b, i| b * (n - i) as i128 / (i + 1) as i128)
}

/// `(1 - x)^n`.
fn one_minus_pow(n: usize) -> Vec<i128> {
    (0..=n)
        .map(|i| if i % 2 == 0 { 1 } else { -1 } * binomial(n, i))
        .collect()
}

/// `x^n`.
fn pow(n: usize) -> Vec<i128> {
    let mut v = vec![0i128; n + 1];
    v[n] = 1;
    v
}

impl Hermite {
    /// The basis of degree `2r + 1`.
    pub(super) fn new(r: usize) -> Self {
        let len = 2 * r + 2;
        let mut at0 = Vec::with_capacity(r + 1);
        let mut at1 = Vec::with_capacity(r + 1);
        for j in 0..=r {
            let sum: Vec<i128> = (0..=r - j).map(|k| binomial(r + k, k)).collect();
            // S_j(1 - w) = sum_k C(r+k, k) (1 - w)^k.
            let mut mirrored = vec![0i128; r - j + 1];
            for (k, c) in sum.iter().enumerate() {
                for (i, v) in one_minus_pow(k).iter().enumerate() {
                    mirrored[i] += c * v;
                }
            }
            let left = mul(&mul(&pow(j), &one_minus_pow(r + 1)), &sum);
            let right = mul(&mul(&one_minus_pow(j), &pow(r + 1)), &mirrored);
            let factorial = (1..=j).product::<usize>() as f64;
            let to_f64 = |v: Vec<i128>| {
                let mut out: Vec<f64> = v.iter().map(|&c| c as f64 / factorial).collect();
                out.resize(len, 0.0);
                out
            };
            at0.push(to_f64(left));
            at1.push(to_f64(right));
        }
        Hermite { r, at0, at1 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn horner_derivative(c: &[f64], x: f64, k: usize) -> f64 {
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
    fn cubic_hermite_is_the_textbook_one() {
        let h = Hermite::new(1);
        assert_eq!(h.at0[0], vec![1.0, 0.0, -3.0, 2.0]);
        assert_eq!(h.at0[1], vec![0.0, 1.0, -2.0, 1.0]);
    }

    #[test]
    fn basis_interpolates_at_both_ends() {
        for r in 0..=12 {
            let h = Hermite::new(r);
            for j in 0..=r {
                for i in 0..=r {
                    let want = if i == j { 1.0 } else { 0.0 };
                    let d0 = horner_derivative(&h.at0[j], 0.0, i);
                    // About 1 in w = 1 - u: d/du = -d/dw.
                    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                    let d1 = sign * horner_derivative(&h.at1[j], 0.0, i);
                    // Exact but for the one rounding of each coefficient by 1/j!.
                    assert!((d0 - want).abs() < 1e-15, "r {r} A_{j}^({i})(0) = {d0}");
                    assert_eq!(d1, 0.0, "r {r} A_{j}^({i})(1)");
                }
                // The two expansions are the same polynomial.
                for &u in &[0.2, 0.5, 0.7] {
                    let a = horner_derivative(&h.at0[j], u, 0);
                    let b = horner_derivative(&h.at1[j], 1.0 - u, 0);
                    // To the rounding of the larger expansion's terms.
                    let size: f64 = h.at0[j].iter().chain(&h.at1[j]).map(|c| c.abs()).sum();
                    assert!(
                        (a - b).abs() < 1e-14 * size,
                        "r {r} j {j} u {u}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
