//! The balanced tail's torque laws, derived once for every law and every algebra: the runtime
//! runs this on numbers, the generator on its expression graph and emits the result.
//!
//! # The tail
//! With `p` passive joints the tail is links `m0 = n-p ..= n` (1-based). Because those links are
//! balanced, their rows of the equations of motion are linear in the absolute angles,
//! `J_k thdd_k = T_k - T_{k+1}` (`T_{n+1} = 0`; at a passive joint `T_j = -(k_j + c_j s) Q_j` in
//! the Laplace domain, zero initial conditions; `TH_{j-1} = TH_j - Q_j`). Every law below writes
//! the torque `T_m0` that the last motor passes to the tail, and the absolute tail angles
//! `TH_k`, as polynomials in `s` acting on one planned signal `z(t)`: `T_m0(t) = sum_i
//! torque[i] z^(i)(t)`. An unbalanced link 1 adds its gravity term `g S_1 cos(th_1)` on top.
//!
//! # The paper's laws (`z = y1 = th_n`)
//! From the tip inward, `T_n = J_n s^2 Y1`, `Q_n = -T_n / (k_n + c_n s)`, ... with every
//! `1 / (k_j + c_j s)` expanded as `k_j^-1 sum_m (-c_j s / k_j)^m` and the terms of total order
//! `<= M` in the damping kept ([`Law::Order`]; `M = 0` is eq. 5, `M = 1` eq. 14).
//!
//! # The damped flat output (`z = prod_j k_j W`, exact for any damping)
//! With `TH_n = P(s) W`, `P = prod_j (k_j + c_j s)`, every division is exact: writing
//! `TH_k = G_k th_k W` and `T_k = G_k t_k W` with `G_k` the product of the factors of the passive
//! joints `m0+1 ..= k`,
//!
//! ```text
//! th_n = 1,  t_n = J_n s^2,
//! th_(k-1) = (k_k + c_k s) th_k + t_k,   t_(k-1) = (k_k + c_k s) t_k + J_(k-1) s^2 th_(k-1),
//! ```
//!
//! so `T_m0 = t_m0 W` and `TH_m0 = th_m0 W` need no division by a polynomial (docs/physics.md, "The
//! damped flat output"). The planned signal is scaled to `y1`'s units, `z = P(0) W`, so that it
//! starts and ends where `y1` does; in `z` each factor reads `1 + (c_j / k_j) s`. The mode
//! polynomials are `D_T = t_m0 / s^2` (torque mode) and `D_P = th_m0` (position mode), and the
//! robust law of order `R` plans `V` with `W = (D / D(0))^(R-1) V` (docs/physics.md, "Robustness
//! orders"), `z = P(0) V`.

use alloc::vec;
use alloc::vec::Vec;

use crate::algebra::Algebra;
use crate::law::{Law, Mode};
use crate::poly::{self, Poly, Series};

/// The tail's parameters in an algebra: `J_m0 ..= J_n` and the passive joints' `k`, `c`.
#[derive(Clone, Debug, PartialEq)]
pub struct TailSymbols<E> {
    /// `J_k` of the tail links `m0 ..= n` (`p + 1` values).
    pub j: Vec<E>,
    /// Stiffness of joints `m0+1 ..= n` (`p` values).
    pub k: Vec<E>,
    /// Damping of joints `m0+1 ..= n`; `None` where it is structurally zero.
    pub c: Vec<Option<E>>,
}

impl<E> TailSymbols<E> {
    /// Number of passive joints `p`.
    pub fn p(&self) -> usize {
        self.k.len()
    }
}

/// One law's tail: polynomials in `s` acting on the planned signal `z`.
#[derive(Clone, Debug, PartialEq)]
pub struct TailLaw<E> {
    /// The law (normalised).
    pub law: Law,
    /// The torque `T_m0` that the last motor passes to the tail (without gravity).
    pub torque: Poly<E>,
    /// The absolute angles `TH_k` of the tail links `k = m0 ..= n` (index 0 is link `m0`).
    pub angles: Vec<Poly<E>>,
    /// The highest derivative of `z` the law uses, [`Law::derivatives`].
    pub derivatives: usize,
}

/// Derives `law`'s tail from `sym`.
pub fn tail_law<A: Algebra>(a: &mut A, sym: &TailSymbols<A::E>, law: Law) -> TailLaw<A::E> {
    let law = law.normalized();
    let (torque, angles) = match (law.truncation_order(), law.robustness()) {
        (Some(m), _) => truncated(a, sym, m),
        (None, r) => damped(a, sym, r.unwrap_or(1), law.mode()),
    };
    TailLaw {
        law,
        torque,
        angles,
        derivatives: law.derivatives(sym.p()),
    }
}

/// The paper's laws: `y1 = th_n` planned, the damping expanded to order `m`.
fn truncated<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    m: usize,
) -> (Poly<A::E>, Vec<Poly<A::E>>) {
    let p = sym.p();
    let mut th = Series::one(a, m); // TH_n = Y1
    let mut t_next = Series::zero(m);
    let mut angles = vec![Vec::new(); p + 1];
    for i in (0..=p).rev() {
        angles[i] = th.collapse(a);
        let inertial = th.times_s2(a).scale(a, sym.j[i]);
        let t = t_next.add(a, &inertial);
        if i == 0 {
            return (t.collapse(a), angles);
        }
        // Q = -T / (k + c s); TH_(i-1) = TH_i - Q = TH_i + T / (k + c s).
        let over = t.over_spring(a, sym.k[i - 1], sym.c[i - 1]);
        th = th.add(a, &over);
        t_next = t;
    }
    unreachable!("the loop returns at the last motor's link")
}

/// The reduced polynomials `th_k`, `t_k` of the damped flat output, and the factors `G_k`, all
/// in `z = P(0) W`: each spring factor as `1 + (c_j / k_j) s`, so that the generated code reads
/// `J_2 / K_2`, `C_2 / K_2` rather than products that cancel.
struct Damped<E> {
    th: Vec<Poly<E>>,
    t_m0: Poly<E>,
    g: Vec<Poly<E>>,
    /// `t_i` for `i = 0 ..= p`: the torque into tail link `i` is `T_i = t_i zeta_i`, with
    /// `zeta_i = (prod_(j <= i) f_j) z` (`t[0]` is `t_m0`, `t[p] = J_n s^2`).
    t: Vec<Poly<E>>,
    /// `1 / k_i` of passive joint `i` (index 0 unused).
    rk: Vec<E>,
}

/// `(k + c s) / k = 1 + (c / k) s`, and `1 / k`.
fn unit_spring<A: Algebra>(a: &mut A, k: A::E, c: Option<A::E>) -> (Poly<A::E>, A::E) {
    let rk = a.recip(k);
    let one = a.one();
    let f = match c {
        Some(c) => vec![one, a.mul(c, rk)],
        None => vec![one],
    };
    (f, rk)
}

fn damped_chain<A: Algebra>(a: &mut A, sym: &TailSymbols<A::E>) -> Damped<A::E> {
    let p = sym.p();
    let one = a.one();
    let mut th = vec![Vec::new(); p + 1];
    th[p] = vec![one];
    let mut t = poly::times_s2(a, &[sym.j[p]]);
    let mut ts = vec![Vec::new(); p + 1];
    ts[p] = t.clone();
    let mut factors = vec![Vec::new(); p + 1];
    let mut rks = vec![one; p + 1];
    for i in (1..=p).rev() {
        let (f, rk) = unit_spring(a, sym.k[i - 1], sym.c[i - 1]);
        let fth = poly::mul(a, &f, &th[i]);
        let t_over_k = poly::scale(a, &t, rk);
        th[i - 1] = poly::add(a, &fth, &t_over_k);
        let ft = poly::mul(a, &f, &t);
        let inertial = poly::times_s2(a, &th[i - 1]);
        let inertial = poly::scale(a, &inertial, sym.j[i - 1]);
        t = poly::add(a, &ft, &inertial);
        ts[i - 1] = t.clone();
        factors[i] = f;
        rks[i] = rk;
    }
    let mut g = vec![vec![one]];
    for f in factors.iter().skip(1) {
        let next = poly::mul(a, &g[g.len() - 1], f);
        g.push(next);
    }
    Damped {
        th,
        t_m0: t,
        g,
        t: ts,
        rk: rks,
    }
}

/// The mode polynomial of the tail in `mode` (docs/physics.md, "Actuation modes"), up to a
/// constant factor:
/// `D_T = T_m0 / (s^2 W)` or `D_P = TH_m0 / W`, divided by `prod_j k_j`. For `p = 1`,
/// `D_T ~ J_m0 J_n s^2 + (J_m0 + J_n)(k + c s)` and `D_P ~ J_n s^2 + c s + k`; its roots are the
/// tail's free modes in that mode.
pub fn mode_polynomial<A: Algebra>(a: &mut A, sym: &TailSymbols<A::E>, mode: Mode) -> Poly<A::E> {
    let d = damped_chain(a, sym);
    mode_of(&d, mode)
}

fn mode_of<E: Copy>(d: &Damped<E>, mode: Mode) -> Poly<E> {
    match mode {
        Mode::Torque => d.t_m0.get(2..).map(<[E]>::to_vec).unwrap_or_default(),
        Mode::Position => d.th[0].clone(),
    }
}

/// `D(0)` of [`mode_polynomial`], written as what it is: `J_m0 + ... + J_n` in torque mode, 1 in
/// position mode (so the generated code divides by a named sum, which the graph cannot factor
/// out of the polynomial's constant coefficient).
fn mode_at_zero<A: Algebra>(a: &mut A, sym: &TailSymbols<A::E>, mode: Mode) -> A::E {
    match mode {
        Mode::Torque => {
            let mut j = a.zero();
            for &jk in &sym.j {
                j = a.add(j, jk);
            }
            j
        }
        Mode::Position => a.one(),
    }
}

/// The robust law's pre-filter `(D(s) / D(0))^(r-1)` in `mode` (1 for `r <= 1`): the robust law
/// of order `r` is the exact law applied to `w = (D(s) / D(0))^(r-1) z`, where `z` is the
/// planned signal (docs/physics.md, "Robustness orders").
pub fn robust_prefilter<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    r: usize,
    mode: Mode,
) -> Poly<A::E> {
    if r <= 1 {
        return vec![a.one()];
    }
    let d = mode_polynomial(a, sym, mode);
    let d0 = mode_at_zero(a, sym, mode);
    let rd0 = a.recip(d0);
    let normalised = poly::scale(a, &d, rd0);
    poly::pow(a, &normalised, r - 1)
}

/// The laws on the damped flat output: exact (`r = 1`) and robust of order `r` in `mode`.
fn damped<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    r: usize,
    mode: Mode,
) -> (Poly<A::E>, Vec<Poly<A::E>>) {
    let chain = damped_chain(a, sym);
    let factor = robust_prefilter(a, sym, r, mode);
    let torque = poly::mul(a, &chain.t_m0, &factor);
    let angles = chain
        .th
        .iter()
        .zip(&chain.g)
        .map(|(th, g)| {
            let full = poly::mul(a, g, th);
            poly::mul(a, &full, &factor)
        })
        .collect();
    (torque, angles)
}

/// What one instant of a measured state says about the tail (0-based tail indices: link `m0` is
/// 0, link `n` is `p`; passive joint `i = 1 ..= p` joins tail links `i - 1` and `i`).
#[derive(Clone, Debug, PartialEq)]
pub struct TailMeasurement<E> {
    /// The last link's absolute angle `th_n = q_1 + ... + q_n`.
    pub th_n: E,
    /// Its rate `thd_n`.
    pub thd_n: E,
    /// The passive deflections `q_(m0+1) ..= q_n` (`p` values).
    pub q: Vec<E>,
    /// Their rates.
    pub qd: Vec<E>,
    /// The torque `T_m0` that the last motor passes to the tail now (its motor torque less the
    /// gravity term of an unbalanced link 1).
    pub torque: E,
}

/// The inverse of the exact law's tail relations at one instant: from a measured state of the
/// tail (and the torque now), the planned output `z = P(0) W` and its derivatives
/// `0 ..= 2p + 2`, the derivatives the exact law's torque uses (docs/physics.md, "From a measured
/// state to the flat outputs").
///
/// From the tip inward, `zeta_i = (prod_(j <= i) f_j) z` is the flat output of the sub-chain of
/// links `i ..= p` (`f_j = 1 + (c_j / k_j) s`, `zeta_p = th_n`, `zeta_0 = z`); the torque into
/// link `i` is `T_i = t_i zeta_i` and the passive deflection `q_i = -t_i zeta_(i-1) / k_i`. Each
/// step inward knows `zeta_i` to derivative `N = 2 (p - i) + 2` and gets `zeta_(i-1)` to `N + 2`:
/// every derivative below `N + 1` from `zeta_(i-1)^(j) = zeta_i^(j) - (c_i/k_i) zeta_(i-1)^(j+1)`
/// taken downward (affine in the unknown `a = zeta_(i-1)^(N+1)`), `a` from the deflection rate
/// `qd_i`, and the top one from the torque `T_(i-1)` (the spring torque of joint `i - 1`, or the
/// motor's at `i = 1`). The divisions are by `k_i`, by the leading coefficients of the `t_i`
/// (products of inertias over stiffnesses) and by `sum_m t_i[m] (-c_i/k_i)^(N-m)`, which is
/// `t_i[N]` to first order in the damping: none by a damping alone.
pub fn exact_from_measurement<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    m: &TailMeasurement<A::E>,
) -> Vec<A::E> {
    let p = sym.p();
    let d = damped_chain(a, sym);
    // Link p: zeta_p = th_n, its rate, and its acceleration from T_p = J_n s^2 zeta_p.
    let mut zeta = vec![m.th_n, m.thd_n];
    let tp = torque_into(a, sym, m, p);
    let z2 = top_derivative(a, &d.t[p], &zeta, tp);
    zeta.push(z2);
    for i in (1..=p).rev() {
        zeta = step_inward(a, sym, &d, m, &zeta, i);
    }
    zeta
}

/// `T_i`, the torque into tail link `i`: the spring and damper of passive joint `i` from the
/// state, `-(k_i q_i + c_i qd_i)`, or the motor's `T_0`.
fn torque_into<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    m: &TailMeasurement<A::E>,
    i: usize,
) -> A::E {
    if i == 0 {
        return m.torque;
    }
    let kq = a.mul(sym.k[i - 1], m.q[i - 1]);
    let spring = match sym.c[i - 1] {
        Some(c) => {
            let cqd = a.mul(c, m.qd[i - 1]);
            a.add(kq, cqd)
        }
        None => kq,
    };
    a.neg(spring)
}

/// The top derivative `n` of `zeta_i` from `T_i = t_i zeta_i`, given its derivatives `0 .. n`.
fn top_derivative<A: Algebra>(a: &mut A, t: &[A::E], zeta: &[A::E], ti: A::E) -> A::E {
    let n = t.len() - 1;
    let mut rest = ti;
    for (c, z) in t[..n].iter().zip(zeta) {
        if a.is_zero(*c) {
            continue;
        }
        let term = a.mul(*c, *z);
        rest = a.sub(rest, term);
    }
    let lead = a.recip(t[n]);
    a.mul(rest, lead)
}

/// One step inward, from `zeta_i` (derivatives `0 ..= N`) to `zeta_(i-1)` (`0 ..= N + 2`): the
/// derivatives affine in the unknown `zeta_(i-1)^(N+1)`, the unknown from the deflection rate
/// `qd_i`, the top derivative from the torque into link `i - 1`.
fn step_inward<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    d: &Damped<A::E>,
    m: &TailMeasurement<A::E>,
    zeta: &[A::E],
    i: usize,
) -> Vec<A::E> {
    // r = c_i / k_i: f_i = 1 + r s.
    let r = sym.c[i - 1].map(|c| a.mul(c, d.rk[i]));
    let (alpha, beta) = affine_below(a, zeta, r);
    let unknown = from_deflection_rate(a, sym.k[i - 1], m.qd[i - 1], &d.t[i], &alpha, &beta);
    let n = zeta.len() - 1;
    let mut next: Vec<A::E> = (0..=n + 1)
        .map(|j| {
            if a.is_zero(beta[j]) {
                alpha[j]
            } else {
                let b = a.mul(beta[j], unknown);
                a.add(alpha[j], b)
            }
        })
        .collect();
    let t_in = torque_into(a, sym, m, i - 1);
    let last = top_derivative(a, &d.t[i - 1], &next, t_in);
    next.push(last);
    next
}

/// `zeta_(i-1)^(j) = alpha_j + beta_j a` for `j = 0 ..= N + 1`, from
/// `zeta_(i-1)^(j) = zeta_i^(j) - r zeta_(i-1)^(j+1)` taken downward (`beta_j = (-r)^(N+1-j)`;
/// without damping, `zeta_(i-1)^(j) = zeta_i^(j)`).
fn affine_below<A: Algebra>(a: &mut A, zeta: &[A::E], r: Option<A::E>) -> (Vec<A::E>, Vec<A::E>) {
    let n = zeta.len() - 1;
    let zero = a.zero();
    let one = a.one();
    let mut alpha = vec![zero; n + 2];
    let mut beta = vec![zero; n + 2];
    beta[n + 1] = one;
    for j in (0..=n).rev() {
        match r {
            Some(r) => {
                let ra = a.mul(r, alpha[j + 1]);
                alpha[j] = a.sub(zeta[j], ra);
                let rb = a.mul(r, beta[j + 1]);
                beta[j] = a.neg(rb);
            }
            None => alpha[j] = zeta[j],
        }
    }
    (alpha, beta)
}

/// The unknown `zeta_(i-1)^(N+1)` from the deflection rate,
/// `-k_i qd_i = sum_m t_i[m] zeta_(i-1)^(m+1)` with `zeta_(i-1)^(j) = alpha_j + beta_j a`.
fn from_deflection_rate<A: Algebra>(
    a: &mut A,
    k: A::E,
    qd: A::E,
    t: &[A::E],
    alpha: &[A::E],
    beta: &[A::E],
) -> A::E {
    let kqd = a.mul(k, qd);
    let mut num = a.neg(kqd);
    let mut den = a.zero();
    for (mi, &c) in t.iter().enumerate() {
        if a.is_zero(c) {
            continue;
        }
        let ta = a.mul(c, alpha[mi + 1]);
        num = a.sub(num, ta);
        if !a.is_zero(beta[mi + 1]) {
            let tb = a.mul(c, beta[mi + 1]);
            den = a.add(den, tb);
        }
    }
    let rden = a.recip(den);
    a.mul(num, rden)
}

/// The robust law's planned signal `V` (`z = P(0) V`, derivatives `0 ..= 2pR + 2`) from the exact
/// law's `w = (D(s) / D(0))^(R-1) z` at one instant (`w`, derivatives `0 ..= 2p + 2`, from
/// [`exact_from_measurement`]) and the `2p (R - 1)` derivatives `2p + 3 ..= 2pR + 2` of `z` that
/// the state leaves free (the pre-filter's own state: a running plan's, or zeros): the lower ones
/// from `z^(j) = w^(j) - sum_(m >= 1) F_m z^(j+m)`, downward, `F` the pre-filter (`F_0 = 1`).
pub fn robust_from_exact<A: Algebra>(
    a: &mut A,
    sym: &TailSymbols<A::E>,
    order: usize,
    mode: Mode,
    w: &[A::E],
    free: &[A::E],
) -> Vec<A::E> {
    let f = robust_prefilter(a, sym, order, mode);
    let low = w.len();
    let zero = a.zero();
    let mut z = vec![zero; low + free.len()];
    z[low..].copy_from_slice(free);
    for j in (0..low).rev() {
        let mut v = w[j];
        for (mi, &c) in f.iter().enumerate().skip(1) {
            if a.is_zero(c) || j + mi >= z.len() {
                continue;
            }
            let term = a.mul(c, z[j + mi]);
            v = a.sub(v, term);
        }
        z[j] = v;
    }
    z
}

/// [`Law::free_derivatives`]: how many derivatives of a law's planned signal a state leaves
/// free (`None`: the law has no inverse).
pub fn free_derivatives(law: Law, p: usize) -> Option<usize> {
    law.free_derivatives(p)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::algebra::Numeric;

    fn p1(c: f64) -> TailSymbols<f64> {
        TailSymbols {
            j: vec![4.676055e-4, 3.5e-5],
            k: vec![2.6e-3],
            c: vec![Some(c)],
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
    }

    /// The paper's eqs. 5 and 14 for one passive joint, written out by hand.
    #[test]
    fn paper_laws_are_eqs_5_and_14() {
        let s = p1(1.87e-5);
        let (j1, j2, k, c) = (s.j[0], s.j[1], s.k[0], 1.87e-5);
        let f = tail_law(&mut Numeric, &s, Law::Frictionless);
        assert!(rel(f.torque[2], j1 + j2) < 1e-15);
        assert!(rel(f.torque[4], j1 * j2 / k) < 1e-15);
        let o = tail_law(&mut Numeric, &s, Law::FirstOrder);
        assert!(rel(o.torque[5], -c * j1 * j2 / (k * k)) < 1e-15);
        // Passive joint, c = 0: q_n = th_n - th_(n-1) = -(J_n / k) y1''.
        assert!(rel(f.angles[1][0] - f.angles[0][0], 0.0) < 1e-15);
        assert!(rel(f.angles[0][2], j2 / k) < 1e-15);
    }

    /// docs/physics.md, "The damped flat output", for p = 1: th_n = k W + c W', th_m0 = k W + c W'
    /// + J_n W'', in z = k W.
    #[test]
    fn exact_law_for_one_passive_joint() {
        let s = p1(1.87e-5);
        let (j1, j2, k, c) = (s.j[0], s.j[1], s.k[0], 1.87e-5);
        let e = tail_law(&mut Numeric, &s, Law::Exact);
        let want_n = [1.0, c / k];
        let want_m0 = [1.0, c / k, j2 / k];
        for (got, want) in [(&e.angles[1], &want_n[..]), (&e.angles[0], &want_m0[..])] {
            for (g, w) in got.iter().zip(want) {
                assert!(rel(*g, *w) < 1e-15, "{got:?} vs {want:?}");
            }
        }
        // T_m0 = J_m0 thdd_m0 + J_n thdd_n.
        let want_t = [0.0, 0.0, (j1 + j2), (j1 + j2) * c / k, j1 * j2 / k];
        for (g, w) in e.torque.iter().zip(want_t) {
            assert!(
                (g - w).abs() <= 1e-15 * w.abs().max(1e-12),
                "{:?}",
                e.torque
            );
        }
        assert_eq!(e.derivatives, 4);
    }

    /// For p = 2 the reduced chain must satisfy the tail's equations exactly: at any complex-free
    /// test point s, J_k s^2 TH_k = T_k - T_(k+1) and T_j = -(k_j + c_j s) Q_j, checked on the
    /// polynomials evaluated at a few real s.
    #[test]
    fn exact_law_solves_the_tail_for_p2() {
        let s = TailSymbols {
            j: vec![3.0e-4, 1.2e-4, 4.0e-5],
            k: vec![5.0e-3, 2.0e-3],
            c: vec![Some(2.0e-5), Some(1.0e-5)],
        };
        let e = tail_law(&mut Numeric, &s, Law::Exact);
        let at = |p: &[f64], x: f64| p.iter().rev().fold(0.0, |acc, c| acc * x + c);
        for x in [0.3, 1.7, -2.2, 9.0] {
            let th: std::vec::Vec<f64> = e.angles.iter().map(|p| at(p, x)).collect();
            // Torques from the tip: T_3 = J_3 s^2 TH_3, T_2 = T_3 + J_2 s^2 TH_2.
            let t3 = s.j[2] * x * x * th[2];
            let t2 = t3 + s.j[1] * x * x * th[1];
            let t1 = t2 + s.j[0] * x * x * th[0];
            let q3 = th[2] - th[1];
            let q2 = th[1] - th[0];
            let scale = t1.abs().max(1e-12);
            assert!((t3 + (s.k[1] + s.c[1].unwrap() * x) * q3).abs() < 1e-12 * scale);
            assert!((t2 + (s.k[0] + s.c[0].unwrap() * x) * q2).abs() < 1e-12 * scale);
            assert!(rel(at(&e.torque, x), t1) < 1e-12);
        }
        assert_eq!(e.torque.len() - 1, e.derivatives);
    }

    /// The robust law puts zeros of multiplicity R at the roots of the mode polynomial: for
    /// p = 1 and c = 0, D_T's roots are s = +-i w_n (eq. 19), and T_m0 / s^2 must vanish there
    /// with R - 1 derivatives (checked on the real polynomial in s^2 = -w^2).
    #[test]
    fn robust_law_has_multiple_zeros_at_the_modes() {
        let s = p1(0.0);
        let (j1, j2, k) = (s.j[0], s.j[1], s.k[0]);
        let w2 = k * (j1 + j2) / (j1 * j2); // eq. 19 with I*_(n-1) = J1 + J2, I*_n = J2
        for (mode, w2) in [(Mode::Torque, w2), (Mode::Position, k / j2)] {
            for r in 2..=3 {
                let law = tail_law(&mut Numeric, &s, Law::robust(r, mode).unwrap());
                let d = mode_polynomial(&mut Numeric, &s, mode);
                // With c = 0 every polynomial is even: evaluate in u = s^2.
                let even =
                    |p: &[f64]| -> std::vec::Vec<f64> { p.iter().step_by(2).copied().collect() };
                let target = match mode {
                    Mode::Torque => law.torque[2..].to_vec(),
                    Mode::Position => law.angles[0].clone(),
                };
                let mut q = even(&target);
                let dd = even(&d);
                let at = |p: &[f64], u: f64| p.iter().rev().fold(0.0, |acc, c| acc * u + c);
                let scale = q.iter().fold(0.0f64, |m, c| m.max(c.abs())) * w2.powi(q.len() as i32);
                for order in 0..r {
                    assert!(
                        at(&q, -w2).abs() < 1e-9 * scale,
                        "R = {r}, {mode}: derivative {order}"
                    );
                    // derivative in u
                    q = q
                        .iter()
                        .enumerate()
                        .skip(1)
                        .map(|(i, c)| c * i as f64)
                        .collect();
                }
                assert!(
                    at(&dd, -w2).abs() < 1e-9 * dd.iter().fold(0.0f64, |m, c| m.max(c.abs())) * w2
                );
            }
        }
    }

    /// A small deterministic generator for the round trips below.
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.unit()
        }
    }

    fn random_tail(rng: &mut Lcg, p: usize, damped: bool) -> TailSymbols<f64> {
        let j: std::vec::Vec<f64> = (0..=p).map(|_| 10f64.powf(rng.range(-5.0, -3.0))).collect();
        let k = (1..=p)
            .map(|i| {
                let w = 10f64.powf(rng.range(0.3, 1.8));
                j[i] * w * w
            })
            .collect();
        let c = (0..p)
            .map(|_| damped.then(|| 10f64.powf(rng.range(-6.0, -4.0))))
            .collect();
        TailSymbols { j, k, c }
    }

    /// What the tail's forward relations make of `z`: the measurement `exact_from_measurement`
    /// inverts.
    fn measure(law: &TailLaw<f64>, z: &[f64]) -> TailMeasurement<f64> {
        let p = law.angles.len() - 1;
        let th: std::vec::Vec<[f64; 2]> = law
            .angles
            .iter()
            .map(|a| [poly::apply(a, z, 0), poly::apply(a, z, 1)])
            .collect();
        TailMeasurement {
            th_n: th[p][0],
            thd_n: th[p][1],
            q: (1..=p).map(|i| th[i][0] - th[i - 1][0]).collect(),
            qd: (1..=p).map(|i| th[i][1] - th[i - 1][1]).collect(),
            torque: poly::apply(&law.torque, z, 0),
        }
    }

    /// Each field of a measurement against another, relative to the magnitude of the terms that
    /// make it up (`scale`), so that a deflection that is a small difference compares fairly.
    fn same_measurement(
        a: &TailMeasurement<f64>,
        b: &TailMeasurement<f64>,
        scale: &TailMeasurement<f64>,
        tol: f64,
        what: &str,
    ) {
        let pairs = [
            (a.th_n, b.th_n, scale.th_n),
            (a.thd_n, b.thd_n, scale.thd_n),
            (a.torque, b.torque, scale.torque),
        ]
        .into_iter()
        .chain(
            a.q.iter()
                .zip(&b.q)
                .zip(&scale.q)
                .map(|((x, y), s)| (*x, *y, *s)),
        )
        .chain(
            a.qd.iter()
                .zip(&b.qd)
                .zip(&scale.qd)
                .map(|((x, y), s)| (*x, *y, *s)),
        );
        for (i, (x, y, s)) in pairs.enumerate() {
            assert!(
                (x - y).abs() <= tol * s,
                "{what}: field {i}: {x:e} vs {y:e} (scale {s:e})"
            );
        }
    }

    /// Field by field, the larger of two scales.
    fn larger(a: &TailMeasurement<f64>, b: &TailMeasurement<f64>) -> TailMeasurement<f64> {
        let v = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p.max(*q)).collect();
        TailMeasurement {
            th_n: a.th_n.max(b.th_n),
            thd_n: a.thd_n.max(b.thd_n),
            q: v(&a.q, &b.q),
            qd: v(&a.qd, &b.qd),
            torque: a.torque.max(b.torque),
        }
    }

    /// The magnitudes of the terms of [`measure`].
    fn measure_scale(law: &TailLaw<f64>, z: &[f64]) -> TailMeasurement<f64> {
        let abs = |p: &[f64]| -> std::vec::Vec<f64> { p.iter().map(|c| c.abs()).collect() };
        let za: std::vec::Vec<f64> = z.iter().map(|x| x.abs()).collect();
        let angles: std::vec::Vec<std::vec::Vec<f64>> = law.angles.iter().map(|a| abs(a)).collect();
        let p = angles.len() - 1;
        let th: std::vec::Vec<[f64; 2]> = angles
            .iter()
            .map(|a| [poly::apply(a, &za, 0), poly::apply(a, &za, 1)])
            .collect();
        TailMeasurement {
            th_n: th[p][0],
            thd_n: th[p][1],
            q: (1..=p).map(|i| th[i][0] + th[i - 1][0]).collect(),
            qd: (1..=p).map(|i| th[i][1] + th[i - 1][1]).collect(),
            torque: poly::apply(&abs(&law.torque), &za, 0),
        }
    }

    /// The inverse is a right inverse of the tail's relations: a measurement made from any
    /// derivatives maps to derivatives that make the same measurement, p = 1, 2, 3, with and
    /// without damping, for the exact law and (with their free derivatives) the robust laws, for
    /// motions slower and faster than the tail's slowest mode. (The other way round, derivatives
    /// to a state and back, the highest derivatives of a slow motion are poorly determined: the
    /// torque hardly depends on them.)
    #[test]
    fn measurement_round_trips() {
        let mut rng = Lcg(7);
        for p in 1..=3 {
            for damped in [true, false] {
                for _ in 0..50 {
                    let sym = random_tail(&mut rng, p, damped);
                    let exact = tail_law(&mut Numeric, &sym, Law::Exact);
                    // The slowest mode's rate: `w` with `|F_m| w^m <= 1` for both modes' filters.
                    let w = [Mode::Torque, Mode::Position]
                        .iter()
                        .flat_map(|&mode| {
                            let f = robust_prefilter(&mut Numeric, &sym, 2, mode);
                            f.into_iter()
                                .enumerate()
                                .skip(1)
                                .filter(|(_, c)| *c != 0.0)
                                .map(|(m, c)| c.abs().powf(-1.0 / m as f64))
                        })
                        .fold(f64::INFINITY, f64::min);
                    for speed in [0.3, 3.0, 30.0] {
                        let at = |i: usize| (speed * w).powi(i as i32);
                        let z: std::vec::Vec<f64> = (0..=exact.derivatives)
                            .map(|i| rng.range(-1.0, 1.0) * at(i))
                            .collect();
                        let m = measure(&exact, &z);
                        let back = exact_from_measurement(&mut Numeric, &sym, &m);
                        assert_eq!(back.len(), z.len());
                        let scale =
                            larger(&measure_scale(&exact, &z), &measure_scale(&exact, &back));
                        let what = std::format!("exact, p {p}, damped {damped}, speed {speed}");
                        // p = 3 at 30 times its slowest mode loses two more digits.
                        let tol = if p < 3 { 1e-12 } else { 1e-10 };
                        same_measurement(&measure(&exact, &back), &m, &scale, tol, &what);
                        for (r, mode) in [(2, Mode::Torque), (2, Mode::Position), (3, Mode::Torque)]
                        {
                            let law = tail_law(&mut Numeric, &sym, Law::robust(r, mode).unwrap());
                            let v: std::vec::Vec<f64> = (0..=law.derivatives)
                                .map(|i| rng.range(-1.0, 1.0) * at(i))
                                .collect();
                            let m = measure(&law, &v);
                            let w = exact_from_measurement(&mut Numeric, &sym, &m);
                            let free = free_derivatives(law.law, p).unwrap();
                            assert_eq!(w.len() + free, v.len());
                            let back =
                                robust_from_exact(&mut Numeric, &sym, r, mode, &w, &v[w.len()..]);
                            let scale =
                                larger(&measure_scale(&law, &v), &measure_scale(&law, &back));
                            same_measurement(&measure(&law, &back), &m, &scale, 1e-10, "robust");
                        }
                    }
                }
            }
        }
        assert_eq!(free_derivatives(Law::FirstOrder, 1), None);
    }
}
