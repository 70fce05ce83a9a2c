//! Polynomials in the Laplace variable `s` (coefficient `i` multiplies `s^i`, that is the `i`-th
//! time derivative), over any [`Algebra`]; and the truncated double series in `s` and the damping
//! that the paper's laws expand.

use alloc::vec;
use alloc::vec::Vec;

use crate::algebra::Algebra;

/// `sum_i p[i] s^i`.
pub type Poly<E> = Vec<E>;

/// `p + q`.
pub fn add<A: Algebra>(a: &mut A, p: &[A::E], q: &[A::E]) -> Poly<A::E> {
    let len = p.len().max(q.len());
    (0..len)
        .map(|i| match (p.get(i), q.get(i)) {
            (Some(&x), Some(&y)) => a.add(x, y),
            (Some(&x), None) | (None, Some(&x)) => x,
            (None, None) => a.zero(),
        })
        .collect()
}

/// `k p`.
pub fn scale<A: Algebra>(a: &mut A, p: &[A::E], k: A::E) -> Poly<A::E> {
    p.iter().map(|&x| a.mul(k, x)).collect()
}

/// `p q`.
pub fn mul<A: Algebra>(a: &mut A, p: &[A::E], q: &[A::E]) -> Poly<A::E> {
    if p.is_empty() || q.is_empty() {
        return Vec::new();
    }
    let zero = a.zero();
    let mut out = vec![zero; p.len() + q.len() - 1];
    for (i, &x) in p.iter().enumerate() {
        if a.is_zero(x) {
            continue;
        }
        for (j, &y) in q.iter().enumerate() {
            if a.is_zero(y) {
                continue;
            }
            let t = a.mul(x, y);
            out[i + j] = a.add(out[i + j], t);
        }
    }
    out
}

/// `p^e`.
pub fn pow<A: Algebra>(a: &mut A, p: &[A::E], e: usize) -> Poly<A::E> {
    let mut out = vec![a.one()];
    for _ in 0..e {
        out = mul(a, &out, p);
    }
    out
}

/// `s^2 p` (two more derivatives).
pub fn times_s2<A: Algebra>(a: &mut A, p: &[A::E]) -> Poly<A::E> {
    if p.is_empty() {
        return Vec::new();
    }
    let zero = a.zero();
    [zero, zero].into_iter().chain(p.iter().copied()).collect()
}

/// `k + c s`, the passive joint's spring and damper (`c = None`: no damper).
pub fn spring<A: Algebra>(k: A::E, c: Option<A::E>) -> Poly<A::E> {
    match c {
        Some(c) => vec![k, c],
        None => vec![k],
    }
}

/// `sum_i p[i] x^(shift + i)`: the polynomial applied to a signal whose derivatives are `x`
/// (`x[d]` the `d`-th), dropping terms beyond the derivatives given.
pub fn apply(p: &[f64], x: &[f64], shift: usize) -> f64 {
    p.iter().zip(x.iter().skip(shift)).map(|(c, v)| c * v).sum()
}

/// A double series `sum_{e <= order} sum_i c[e][i] eps^e s^i` truncated at `eps^order`, where
/// `eps` counts powers of the damping coefficients (the paper's expansion of `1 / (k + c s)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Series<E> {
    /// `c[e]`: the polynomial in `s` at `eps^e`.
    pub c: Vec<Poly<E>>,
}

impl<E: Copy> Series<E> {
    /// `0`, truncated at `eps^order`.
    pub fn zero(order: usize) -> Self {
        Series {
            c: vec![Vec::new(); order + 1],
        }
    }

    /// `1`, truncated at `eps^order`.
    pub fn one<A: Algebra<E = E>>(a: &mut A, order: usize) -> Self {
        let mut s = Self::zero(order);
        s.c[0].push(a.one());
        s
    }

    /// The truncation order.
    pub fn order(&self) -> usize {
        self.c.len() - 1
    }

    /// `self + other`.
    pub fn add<A: Algebra<E = E>>(&self, a: &mut A, other: &Series<E>) -> Series<E> {
        Series {
            c: self
                .c
                .iter()
                .zip(&other.c)
                .map(|(x, y)| add(a, x, y))
                .collect(),
        }
    }

    /// `k self`.
    pub fn scale<A: Algebra<E = E>>(&self, a: &mut A, k: E) -> Series<E> {
        Series {
            c: self.c.iter().map(|x| scale(a, x, k)).collect(),
        }
    }

    /// `s^2 self`.
    pub fn times_s2<A: Algebra<E = E>>(&self, a: &mut A) -> Series<E> {
        Series {
            c: self.c.iter().map(|x| times_s2(a, x)).collect(),
        }
    }

    /// `self / (k + eps c s) = self sum_m (-eps c s)^m / k^(m+1)`, truncated at the series'
    /// order.
    pub fn over_spring<A: Algebra<E = E>>(&self, a: &mut A, k: E, c: Option<E>) -> Series<E> {
        let order = self.order();
        let mut out = Series::zero(order);
        let rk = a.recip(k);
        let mut factor = rk; // (-c/k)^m / k
        for m in 0..=order {
            if m > 0 {
                let Some(c) = c else { break };
                let nc = a.neg(c);
                let t = a.mul(factor, nc);
                factor = a.mul(t, rk);
            }
            for e in 0..=order - m {
                let shifted: Poly<E> = {
                    let zero = a.zero();
                    core::iter::repeat_n(zero, m)
                        .chain(self.c[e].iter().map(|&x| a.mul(factor, x)))
                        .collect::<Vec<_>>()
                };
                out.c[e + m] = add(a, &out.c[e + m], &shifted);
            }
        }
        out
    }

    /// `eps = 1`: the polynomial in `s`.
    pub fn collapse<A: Algebra<E = E>>(&self, a: &mut A) -> Poly<E> {
        let mut out: Poly<E> = Vec::new();
        for row in &self.c {
            out = add(a, &out, row);
        }
        while out.last().is_some_and(|&x| a.is_zero(x)) {
            out.pop();
        }
        out
    }
}
