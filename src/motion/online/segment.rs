//! One flat output's polynomial from a state to rest, in normalised time, and its derivatives.

use super::hermite::Basis;
use super::{CAP, RCAP};

/// Most derivatives a [`Table`] holds: a law's torque uses derivatives `0 ..= d` with
/// `2d + 1 <= MAX_DEGREE`.
pub(super) const KCAP: usize = RCAP;

/// A segment ready for many evaluations: the coefficients of each derivative `k < kmax` in
/// seconds, about both ends, stored coefficient by coefficient (`d0[i][k]`), so that one Horner
/// pass evaluates every derivative at once, the derivatives side by side in vector lanes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Table {
    tf: f64,
    inv_tf: f64,
    end: f64,
    kmax: usize,
    n: usize,
    d0: [[f64; KCAP]; CAP],
    d1: [[f64; KCAP]; CAP],
}

impl Table {
    /// An empty table, to be filled by [`Segment::fill`].
    pub(super) const EMPTY: Table = Table {
        tf: 0.0,
        inv_tf: 0.0,
        end: 0.0,
        kmax: 0,
        n: 0,
        d0: [[0.0; KCAP]; CAP],
        d1: [[0.0; KCAP]; CAP],
    };

    /// `y^(k)(t)` into `out[k]`, `k = 0 .. out.len()` (at most the table's `kmax`); as
    /// [`Segment::eval`].
    #[cfg(test)]
    fn eval(&self, t: f64, out: &mut [f64]) {
        if !(t < self.tf) {
            out.fill(0.0);
            if let Some(o) = out.first_mut() {
                *o = self.end;
            }
            return;
        }
        let tau = if t > 0.0 { t * self.inv_tf } else { 0.0 };
        let (d, x) = if tau <= 0.5 {
            (&self.d0, tau)
        } else {
            (&self.d1, 1.0 - tau)
        };
        let mut v = [0.0; KCAP];
        for row in d[..self.n].iter().rev() {
            for (vk, c) in v.iter_mut().zip(row) {
                *vk = *vk * x + c;
            }
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o = if k < self.kmax { v[k] } else { 0.0 };
        }
    }

    /// Every derivative the table holds at `t`, by value (entries from `kmax` on are zero).
    /// Only the lanes that can hold a derivative are computed (4, 6, 8 or all [`KCAP`]): a
    /// proximal output's table holds 3.
    #[inline]
    pub(super) fn eval_all(&self, t: f64) -> [f64; KCAP] {
        match lanes(self.kmax) {
            4 => widen(self.eval_lanes::<4>(t)),
            6 => widen(self.eval_lanes::<6>(t)),
            8 => widen(self.eval_lanes::<8>(t)),
            _ => self.eval_lanes::<KCAP>(t),
        }
    }

    /// Derivatives `0 .. L` at `t` (`L <= KCAP`).
    #[inline]
    fn eval_lanes<const L: usize>(&self, t: f64) -> [f64; L] {
        let mut v = [0.0; L];
        if !(t < self.tf) {
            v[0] = self.end;
            return v;
        }
        let tau = if t > 0.0 { t * self.inv_tf } else { 0.0 };
        let (d, x) = if tau <= 0.5 {
            (&self.d0, tau)
        } else {
            (&self.d1, 1.0 - tau)
        };
        for row in d[..self.n].iter().rev() {
            for (vk, c) in v.iter_mut().zip(&row[..L]) {
                *vk = *vk * x + c;
            }
        }
        v
    }
}

/// The lanes [`Table::eval_all`] computes for a table of `kmax` derivatives (those past `kmax`
/// are zero).
#[inline]
fn lanes(kmax: usize) -> usize {
    match kmax {
        0..=4 => 4,
        5 | 6 => 6,
        7 | 8 => 8,
        _ => KCAP,
    }
}

/// `v` in a [`KCAP`] array, zeros after.
#[inline]
fn widen<const L: usize>(v: [f64; L]) -> [f64; KCAP] {
    let mut out = [0.0; KCAP];
    out[..L].copy_from_slice(&v);
    out
}

/// `y(t)` on `[0, t_f]`: derivatives `0 ..= r` given at `0`, at rest at `end` from `t_f` on; a
/// polynomial of degree `2r + 1` in `tau = t / t_f`, kept as its expansions about both ends so
/// that it is evaluated about the nearer one (no cancellation of the large alternating
/// coefficients near `t_f`, and exactly at rest there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Segment {
    /// `t_f`, s.
    pub(super) tf: f64,
    /// The rest value after `t_f`.
    pub(super) end: f64,
    /// Coefficients of `tau^i` (about 0) and of `w^i`, `w = 1 - tau` (about 1).
    c0: [f64; CAP],
    c1: [f64; CAP],
    /// Number of coefficients, `2r + 2`.
    len: usize,
}

impl Segment {
    /// At rest at `value` (before any plan).
    pub(super) fn rest(value: f64) -> Self {
        let mut c = [0.0; CAP];
        c[0] = value;
        Segment {
            tf: 0.0,
            end: value,
            c0: c,
            c1: c,
            len: 1,
        }
    }

    /// From the normalised start derivatives `a[j] = y^(j)(0) t_f^j` (`j = 0 ..= r`) to rest at
    /// `end` at `tf`.
    pub(super) fn new(basis: &Basis, a: &[f64], end: f64, tf: f64) -> Self {
        let r = basis.r;
        let len = 2 * r + 2;
        let mut c0 = [0.0; CAP];
        let mut c1 = [0.0; CAP];
        c0[0] = end;
        c1[0] = end;
        for (j, &aj) in a.iter().enumerate().take(r + 1) {
            let w = if j == 0 { aj - end } else { aj };
            if w == 0.0 {
                continue;
            }
            for i in 0..len {
                c0[i] += w * basis.at0[j][i];
                c1[i] += w * basis.at1[j][i];
            }
        }
        Segment {
            tf,
            end,
            c0,
            c1,
            len,
        }
    }

    /// The [`Table`] of derivatives `0 .. kmax` (at most [`KCAP`]).
    #[cfg(test)]
    pub(super) fn table(&self, kmax: usize) -> Table {
        let mut t = Table::EMPTY;
        self.fill(kmax, &mut t);
        t
    }

    /// Writes the [`Table`] of derivatives `0 .. kmax` (at most [`KCAP`]) into `t`.
    #[inline]
    pub(super) fn fill(&self, kmax: usize, t: &mut Table) {
        let kmax = kmax.min(KCAP);
        let n = self.len;
        let inv = if self.tf > 0.0 { 1.0 / self.tf } else { 0.0 };
        // d_k[i] = c[i + k] (i + k)! / i! t_f^-k (and (-1)^k about the end); zero beyond.
        for i in 0..n {
            let (r0, r1) = (&mut t.d0[i], &mut t.d1[i]);
            *r0 = [0.0; KCAP];
            *r1 = [0.0; KCAP];
            let mut falling = 1.0; // (i + k)! / i!
            let mut scale = 1.0; // t_f^-k
            for k in 0..kmax {
                if i + k >= n {
                    break;
                }
                let f = falling * scale;
                r0[k] = self.c0[i + k] * f;
                r1[k] = if k % 2 == 1 {
                    -self.c1[i + k] * f
                } else {
                    self.c1[i + k] * f
                };
                falling *= (i + k + 1) as f64;
                scale *= inv;
            }
        }
        t.tf = self.tf;
        t.inv_tf = inv;
        t.end = self.end;
        t.kmax = kmax;
        t.n = n;
    }

    /// `y^(k)(t)` into `out[k]`, `k = 0 .. out.len()` (at most [`CAP`]); after `t_f` at rest,
    /// before `0` the start.
    #[inline]
    pub(super) fn eval(&self, t: f64, out: &mut [f64]) {
        if !(t < self.tf) {
            out.fill(0.0);
            if let Some(o) = out.first_mut() {
                *o = self.end;
            }
            return;
        }
        let tau = if t > 0.0 { t / self.tf } else { 0.0 };
        let (c, x, flip) = if tau <= 0.5 {
            (&self.c0, tau, false)
        } else {
            (&self.c1, 1.0 - tau, true)
        };
        let n = self.len;
        let k_max = out.len().min(n);
        // Taylor shift: b[k] = y_tau^(k)(x) / k! after pass k.
        let mut b = [0.0; CAP];
        b[..n].copy_from_slice(&c[..n]);
        for k in 0..k_max {
            for i in (k..n - 1).rev() {
                b[i] += x * b[i + 1];
            }
        }
        let inv = 1.0 / self.tf;
        let mut scale = 1.0;
        for (k, o) in out.iter_mut().enumerate() {
            if k >= n {
                *o = 0.0;
                continue;
            }
            let v = b[k] * scale;
            *o = if flip && k % 2 == 1 { -v } else { v };
            scale *= (k + 1) as f64 * inv;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_with_its_derivatives_and_ends_at_rest() {
        let basis = Basis::new(5);
        let tf = 0.7;
        let phys = [0.3, -2.0, 15.0, 40.0, -300.0, 1000.0];
        let a: Vec<f64> = phys
            .iter()
            .enumerate()
            .map(|(j, v)| v * tf_pow(tf, j))
            .collect();
        let s = Segment::new(&basis, &a, 1.2, tf);
        let mut out = [0.0; 6];
        s.eval(0.0, &mut out);
        for (o, p) in out.iter().zip(&phys) {
            assert!((o - p).abs() < 1e-10 * p.abs().max(1.0), "{out:?}");
        }
        s.eval(tf * (1.0 - 1e-9), &mut out);
        assert!(
            (out[0] - 1.2).abs() < 1e-12 && out[1].abs() < 1e-6,
            "{out:?}"
        );
        s.eval(tf, &mut out);
        assert_eq!(out, [1.2, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // The two expansions agree in the middle, derivatives included.
        let (mut lo, mut hi) = ([0.0; 6], [0.0; 6]);
        s.eval(0.5 * tf, &mut lo);
        s.eval(0.5 * tf * (1.0 + 1e-12), &mut hi);
        for (x, y) in lo.iter().zip(&hi) {
            assert!((x - y).abs() < 1e-8 * x.abs().max(1.0), "{lo:?} {hi:?}");
        }
        // The table gives the same derivatives.
        let table = s.table(6);
        for t in [0.0, 0.1, 0.35, 0.5, 0.69, 0.7, 0.9] {
            let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
            s.eval(t, &mut a);
            table.eval(t, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                    "t {t}: {a:?} vs {b:?}"
                );
            }
        }
    }

    fn tf_pow(tf: f64, j: usize) -> f64 {
        (0..j).fold(1.0, |a, _| a * tf)
    }
}
