//! The generic recursions the generated code is measured against: the best planar recursive
//! Newton-Euler (RNEA) and composite-rigid-body algorithm (CRBA) I can write for any arm, without
//! allocating (fixed-capacity arrays on the stack, the output in a caller-provided slice).
//!
//! Like any dynamics library, [`Arm::new`] turns the description into per-link rigid-body
//! parameters once: the link's mass with its counterweight, its first moment along the link about
//! its joint and its inertia about the joint. Each call then loops over the links with the
//! platform's `sin_cos` (or, for comparison, flatarm's, [`Trig`]), keeping the per-link values of
//! its forward pass in a [`Scratch`] the caller owns (so that no call clears kilobytes of arrays
//! it does not use). Nothing here knows about balance or flatness: every link is treated alike,
//! the balanced tail included.
//!
//! `flatarm::model::newton_euler` stays the independent check (it is written for clarity and allocates);
//! the benchmark checks this module against it before timing.

use flatarm::Spec;

/// The most links (the format's limit).
pub const MAX: usize = 64;

/// Which sine and cosine the generic code calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trig {
    /// `f64::sin_cos` (the platform's `sin` and `cos`).
    Std,
    /// `flatarm::math::sin_cos`, the generated code's.
    Flatarm,
}

impl Trig {
    #[inline(always)]
    fn sin_cos(self, x: f64) -> (f64, f64) {
        match self {
            Trig::Std => x.sin_cos(),
            Trig::Flatarm => flatarm::math::sin_cos(x),
        }
    }
}

/// Working memory for [`Arm::rnea`] and [`Arm::crba`], reused from call to call.
#[derive(Clone, Debug)]
pub struct Scratch {
    e: [[f64; 2]; MAX],
    u: [[f64; 2]; MAX],
    acc: [[f64; 2]; MAX],
    alpha: [f64; MAX],
    px: [f64; MAX],
    py: [f64; MAX],
    hx: [f64; MAX],
    hy: [f64; MAX],
    row1: [f64; MAX],
    diag: [f64; MAX],
}

impl Scratch {
    /// Fresh working memory.
    pub fn new() -> Box<Self> {
        Box::new(Scratch {
            e: [[0.0; 2]; MAX],
            u: [[0.0; 2]; MAX],
            acc: [[0.0; 2]; MAX],
            alpha: [0.0; MAX],
            px: [0.0; MAX],
            py: [0.0; MAX],
            hx: [0.0; MAX],
            hy: [0.0; MAX],
            row1: [0.0; MAX],
            diag: [0.0; MAX],
        })
    }
}

/// Per-link rigid-body parameters.
#[derive(Clone, Debug)]
pub struct Arm {
    n: usize,
    /// `a_k`, m.
    length: [f64; MAX],
    /// `m_k + m_ck`, kg.
    mass: [f64; MAX],
    /// `m_k a_Gk - m_ck a_ck`: first moment along the link about joint k, kg m.
    moment: [f64; MAX],
    /// `I_Gk + m_k a_Gk^2 + m_ck a_ck^2`: inertia about joint k, kg m^2.
    inertia: [f64; MAX],
    /// Gravity along -y, m/s^2.
    gravity: f64,
    /// Which `sin_cos`.
    pub trig: Trig,
}

impl Arm {
    /// The parameters of `spec` (at most [`MAX`] links; more are ignored).
    pub fn new(spec: &Spec, trig: Trig) -> Self {
        let mut arm = Arm {
            n: spec.links.len().min(MAX),
            length: [0.0; MAX],
            mass: [0.0; MAX],
            moment: [0.0; MAX],
            inertia: [0.0; MAX],
            gravity: spec.gravity,
            trig,
        };
        for (k, l) in spec.links.iter().take(MAX).enumerate() {
            arm.length[k] = l.length;
            arm.mass[k] = l.mass + l.counterweight_mass;
            arm.moment[k] = l.mass * l.com - l.counterweight_mass * l.counterweight_distance;
            arm.inertia[k] = l.inertia
                + l.mass * l.com * l.com
                + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance;
        }
        arm
    }

    /// Joint torques `tau = M(q) qdd + b(q, qd) + g(q)` (with `gravity`) by the RNEA: forward,
    /// the absolute angles, velocities and accelerations and each joint's linear acceleration
    /// in the base frame (gravity as an upward acceleration of the base); backward, the force and
    /// the moment about its joint that each link receives from the previous one.
    #[inline(never)]
    pub fn rnea(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: bool,
        tau: &mut [f64],
        scratch: &mut Scratch,
    ) {
        let n = self
            .n
            .min(q.len())
            .min(qd.len())
            .min(qdd.len())
            .min(tau.len());
        let Scratch {
            e, u, acc, alpha, ..
        } = scratch;
        let (mut th, mut w, mut al) = (0.0, 0.0, 0.0);
        let mut a = [0.0, if gravity { self.gravity } else { 0.0 }];
        for k in 0..n {
            th += q[k];
            w += qd[k];
            al += qdd[k];
            let (s, c) = self.trig.sin_cos(th);
            let w2 = w * w;
            // The acceleration of the unit vector along the link, al e' - w^2 e.
            let uk = [-al * s - w2 * c, al * c - w2 * s];
            e[k] = [c, s];
            u[k] = uk;
            acc[k] = a;
            alpha[k] = al;
            a = [a[0] + self.length[k] * uk[0], a[1] + self.length[k] * uk[1]];
        }
        let (mut f, mut m) = ([0.0, 0.0], 0.0);
        for k in (0..n).rev() {
            let (ek, uk, ak) = (e[k], u[k], acc[k]);
            // Moment about joint k: the next joint's moment and force, this link's inertia.
            m += self.length[k] * (ek[0] * f[1] - ek[1] * f[0])
                + self.moment[k] * (ek[0] * ak[1] - ek[1] * ak[0])
                + self.inertia[k] * alpha[k];
            f = [
                f[0] + self.mass[k] * ak[0] + self.moment[k] * uk[0],
                f[1] + self.mass[k] * ak[1] + self.moment[k] * uk[1],
            ];
            tau[k] = m;
        }
    }

    /// The mass matrix by the CRBA, row-major `n x n` into `m`: composite mass, first moment
    /// and inertia of links `k..n` about joint k from the tip in, `M_kk` the composite inertia
    /// and `M_ik = M_kk + (p_k - p_i)·h_k` for `i < k` (`p` the joint positions, `h` the composite
    /// first moment). Both triangles are written row by row (contiguous, so the compiler
    /// vectorises them).
    #[inline(never)]
    pub fn crba(&self, q: &[f64], out: &mut [f64], scratch: &mut Scratch) {
        let n = self.n.min(q.len());
        if out.len() < n * n {
            return;
        }
        let Scratch {
            e,
            px,
            py,
            hx,
            hy,
            row1,
            diag,
            ..
        } = scratch;
        let (mut th, mut x, mut y) = (0.0, 0.0, 0.0);
        for k in 0..n {
            th += q[k];
            let (s, c) = self.trig.sin_cos(th);
            e[k] = [c, s];
            px[k] = x;
            py[k] = y;
            x += self.length[k] * c;
            y += self.length[k] * s;
        }
        // Composites from the tip in; row1[k] = M_kk + p_k·h_k.
        let (mut mc, mut h, mut ic) = (0.0, [0.0, 0.0], 0.0);
        for k in (0..n).rev() {
            let d = [self.length[k] * e[k][0], self.length[k] * e[k][1]];
            ic = self.inertia[k]
                + ic
                + 2.0 * (d[0] * h[0] + d[1] * h[1])
                + mc * self.length[k] * self.length[k];
            h = [
                self.moment[k] * e[k][0] + h[0] + mc * d[0],
                self.moment[k] * e[k][1] + h[1] + mc * d[1],
            ];
            mc += self.mass[k];
            hx[k] = h[0];
            hy[k] = h[1];
            diag[k] = ic;
            row1[k] = ic + px[k] * h[0] + py[k] * h[1];
        }
        for i in 0..n {
            let row = &mut out[i * n..(i + 1) * n];
            let (pxi, pyi) = (px[i], py[i]);
            // Below the diagonal: M_ik = M_ii + (p_i - p_k)·h_i for k < i.
            let (r, hxi, hyi) = (row1[i], hx[i], hy[i]);
            for k in 0..i {
                row[k] = r - (px[k] * hxi + py[k] * hyi);
            }
            row[i] = diag[i];
            // Above: M_ik = row1[k] - p_i·h_k for k > i.
            for k in i + 1..n {
                row[k] = row1[k] - (pxi * hx[k] + pyi * hy[k]);
            }
        }
    }
}
