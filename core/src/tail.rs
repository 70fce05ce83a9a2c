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
    let mut factors = vec![Vec::new(); p + 1];
    for i in (1..=p).rev() {
        let (f, rk) = unit_spring(a, sym.k[i - 1], sym.c[i - 1]);
        let fth = poly::mul(a, &f, &th[i]);
        let t_over_k = poly::scale(a, &t, rk);
        th[i - 1] = poly::add(a, &fth, &t_over_k);
        let ft = poly::mul(a, &f, &t);
        let inertial = poly::times_s2(a, &th[i - 1]);
        let inertial = poly::scale(a, &inertial, sym.j[i - 1]);
        t = poly::add(a, &ft, &inertial);
        factors[i] = f;
    }
    let mut g = vec![vec![one]];
    for f in factors.iter().skip(1) {
        let next = poly::mul(a, &g[g.len() - 1], f);
        g.push(next);
    }
    Damped { th, t_m0: t, g }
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
}
