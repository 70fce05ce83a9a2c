//! The `coulomb` law: exact compensation of Coulomb friction at the one passive joint of a
//! balanced tail (docs/physics.md, "Coulomb friction at the passive joint").
//!
//! With links `m0 = n-1` and `n` balanced, the passive link obeys
//! `J_n thdd_n = T_n = -(k q + c qd + F sgn(qd))`. The law plans the deflection itself, in
//! `tau = t / t_f`,
//!
//! ```text
//! q(tau) = beta phi(tau) + tau^m (1 - tau)^m (a + b tau),   phi = tau^2 (1 - tau)^m / 2,
//! ```
//!
//! of degree `2m + 1` (`m >= 3`): `q`, `qd`, `qdd` are zero at both ends, except `qdd(0+) =
//! beta / t_f^2`, which the stiction margin sets (0 without stiction). `th_n` follows from two
//! integrations of `T_n / J_n`, and rest-to-rest is two integral conditions on `q`,
//!
//! ```text
//! k Q0 + F S0 = 0,    k Q1 + (c / t_f) Q0 + F S1 = -J_n Delta / t_f^2,
//! ```
//!
//! with `Q0 = ∫ q`, `Q1 = ∫ (1 - tau) q`, `S0 = ∫ s`, `S1 = ∫ (1 - tau) s` over `[0, 1]` and
//! `s = sgn(q')`: linear in `(a, b)` but for the sign integrals, which are piecewise linear in
//! the roots of `q'`. Newton's method on `(a, b)` from the frictionless solution solves them, with
//! the roots of `q'` on `(0, 1)` (by bracketing on a fine grid and bisection) at every step. Then
//! `th_(n-1) = th_n - q` and the torque the last motor passes to the tail is
//! `T_m0 = (I*_(n-1) / J_n) T_n - J_(n-1) qdd`, which steps by `(I*_(n-1) / J_n) 2F` at every
//! reversal of `q'` and by `(I*_(n-1) / J_n) F` (plus the margin) at the breakaway.

use flatarm_core::tail::TailSymbols;

use super::LawError;
use super::tail::tail_symbols;
use crate::Spec;

/// The least half-degree `m` of the planned deflection (degree `2m + 1 = 7`).
pub const MIN_HALF_DEGREE: usize = 3;

/// The default stiction margin: with `F_s > F`, the force that breaks the joint away at the start
/// and turns it at every reversal is planned at least `(1 + margin) F_s`.
pub const DEFAULT_STICTION_MARGIN: f64 = 0.1;

/// Ascending coefficients of a polynomial in `tau`.
type Poly = Vec<f64>;

fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

fn mul(a: &[f64], b: &[f64]) -> Poly {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn pow(p: &[f64], e: usize) -> Poly {
    (0..e).fold(vec![1.0], |acc, _| mul(&acc, p))
}

fn deriv(p: &[f64]) -> Poly {
    if p.len() <= 1 {
        return vec![0.0];
    }
    p.iter()
        .enumerate()
        .skip(1)
        .map(|(i, c)| i as f64 * c)
        .collect()
}

/// The antiderivative that is 0 at 0.
fn integ(p: &[f64]) -> Poly {
    std::iter::once(0.0)
        .chain(p.iter().enumerate().map(|(i, c)| c / (i + 1) as f64))
        .collect()
}

fn combine(terms: &[(f64, &Poly)]) -> Poly {
    let len = terms.iter().map(|(_, p)| p.len()).max().unwrap_or(1);
    let mut out = vec![0.0; len];
    for (w, p) in terms {
        for (o, c) in out.iter_mut().zip(p.iter()) {
            *o += w * c;
        }
    }
    out
}

/// The sign of `q'` on `[0, 1]`: breaks `0 = b_0 < ... < b_K = 1` and the sign on each interval,
/// with the running integrals `∫ s` and `∫∫ s` at each break.
#[derive(Clone, Debug, PartialEq)]
struct Signs {
    breaks: Vec<f64>,
    signs: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
}

impl Signs {
    /// From the roots of the velocity `qt` (in `tau`) on `(0, 1)`.
    fn of(qt: &[f64]) -> Signs {
        const GRID: usize = 4096;
        // The roots at 0 and 1 are known (q' vanishes there); the grid brackets the others.
        let f = |x: f64| eval(qt, x);
        if qt.iter().all(|c| *c == 0.0) {
            // No deflection (a motion that does not move the passive link): never slipping.
            return Signs::fixed(vec![0.0, 1.0], vec![0.0]);
        }
        let mut roots = Vec::new();
        let xs: Vec<f64> = (0..=GRID).map(|i| i as f64 / GRID as f64).collect();
        // Skip the ends, where q' is 0 to high order; the first and last grid points inside.
        let inner = &xs[1..GRID];
        for w in inner.windows(2) {
            let (a, b) = (f(w[0]), f(w[1]));
            if a == 0.0 {
                if roots.last() != Some(&w[0]) {
                    roots.push(w[0]);
                }
            } else if a.signum() != b.signum() && b != 0.0 {
                let (mut lo, mut hi) = (w[0], w[1]);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid).signum() == a.signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(0.5 * (lo + hi));
            }
        }
        let mut breaks = vec![0.0];
        breaks.extend(roots);
        breaks.push(1.0);
        breaks.dedup();
        let signs: Vec<f64> = breaks
            .windows(2)
            .map(|w| {
                let v = f(0.5 * (w[0] + w[1]));
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            })
            .collect();
        let mut s1 = vec![0.0];
        let mut s2 = vec![0.0];
        for (i, w) in breaks.windows(2).enumerate() {
            let h = w[1] - w[0];
            s2.push(s2[i] + s1[i] * h + 0.5 * signs[i] * h * h);
            s1.push(s1[i] + signs[i] * h);
        }
        Signs {
            breaks,
            signs,
            s1,
            s2,
        }
    }

    /// From given breaks (`0`, the reversals, `1`) and the sign on each interval.
    fn fixed(breaks: Vec<f64>, signs: Vec<f64>) -> Signs {
        let mut s1 = vec![0.0];
        let mut s2 = vec![0.0];
        for (i, w) in breaks.windows(2).enumerate() {
            let h = w[1] - w[0];
            s2.push(s2[i] + s1[i] * h + 0.5 * signs[i] * h * h);
            s1.push(s1[i] + signs[i] * h);
        }
        Signs {
            breaks,
            signs,
            s1,
            s2,
        }
    }

    /// The interval holding `x`: right-continuous (a break starts the interval after it), or
    /// left-continuous (a break ends the interval before it).
    fn interval(&self, x: f64, left: bool) -> usize {
        let i = if left {
            self.breaks.partition_point(|&b| b < x)
        } else {
            self.breaks.partition_point(|&b| b <= x)
        };
        i.saturating_sub(1).min(self.signs.len() - 1)
    }

    /// `[s, ∫ s, ∫∫ s]` at `x` (the sign's left limit with `left`).
    fn at(&self, x: f64, left: bool) -> [f64; 3] {
        let i = self.interval(x, left);
        let (b, s) = (self.breaks[i], self.signs[i]);
        let h = x - b;
        [
            s,
            self.s1[i] + s * h,
            self.s2[i] + self.s1[i] * h + 0.5 * s * h * h,
        ]
    }

    /// `S0 = ∫_0^1 s`, `S1 = ∫_0^1 (1 - tau) s`.
    fn integrals(&self) -> [f64; 2] {
        let last = self.breaks.len() - 1;
        [self.s1[last], self.s2[last]]
    }
}

/// What snapping the reversals to half-sample times needs of the plan.
struct Snap<'a> {
    k: f64,
    c: f64,
    f: f64,
    t_f: f64,
    rhs2: f64,
    beta: f64,
    phi: &'a Poly,
    psi0: &'a Poly,
}

impl Snap<'_> {
    /// The deflection whose reversals are those of `free` moved to the nearest midpoints between
    /// samples of step `h` (in `tau`: `(i + 1/2) h / t_f`), with one more coefficient per
    /// reversal: `q = beta phi + psi0 (a_0 + a_1 tau + ... + a_(K+1) tau^(K+1))` with
    /// `q'(r_i) = 0` at the moved reversals and the two rest-to-rest conditions, linear once the
    /// sign's breaks are fixed. The new deflection must have no other reversal.
    fn snapped(&self, free: &Signs, h: f64) -> Result<Poly, CoulombError> {
        let inner = &free.breaks[1..free.breaks.len() - 1];
        let cell = h / self.t_f;
        let moved: Vec<f64> = inner
            .iter()
            .map(|&r| ((r / cell - 0.5).round() + 0.5) * cell)
            .collect();
        if !(cell > 0.0 && cell < 1.0)
            || moved.windows(2).any(|w| w[1] <= w[0])
            || moved.iter().any(|&r| r <= 0.0 || r >= 1.0)
        {
            return Err(CoulombError::Snap { step: h });
        }
        let mut breaks = vec![0.0];
        breaks.extend(&moved);
        breaks.push(1.0);
        let signs = Signs::fixed(breaks.clone(), free.signs.clone());
        let [s0, s1] = signs.integrals();
        let unknowns = moved.len() + 2;
        let basis: Vec<Poly> = (0..unknowns)
            .map(|j| {
                let mut mono = vec![0.0; j + 1];
                mono[j] = 1.0;
                mul(self.psi0, &mono)
            })
            .collect();
        let wphi = weighted(self.phi);
        let (k, c, tf) = (self.k, self.c, self.t_f);
        let mut a = nalgebra::DMatrix::<f64>::zeros(unknowns, unknowns);
        let mut r = nalgebra::DVector::<f64>::zeros(unknowns);
        for (j, b) in basis.iter().enumerate() {
            let w = weighted(b);
            a[(0, j)] = k * w[0];
            a[(1, j)] = k * w[1] + c / tf * w[0];
            let bt = deriv(b);
            for (i, &x) in moved.iter().enumerate() {
                a[(2 + i, j)] = eval(&bt, x);
            }
        }
        r[0] = -(k * self.beta * wphi[0] + self.f * s0);
        r[1] = self.rhs2 - (k * self.beta * wphi[1] + c / tf * self.beta * wphi[0] + self.f * s1);
        let phit = deriv(self.phi);
        for (i, &x) in moved.iter().enumerate() {
            r[2 + i] = -self.beta * eval(&phit, x);
        }
        let sol = a.lu().solve(&r).ok_or(CoulombError::Snap { step: h })?;
        let mut q = combine(&[(self.beta, self.phi)]);
        for (j, b) in basis.iter().enumerate() {
            q = combine(&[(1.0, &q), (sol[j], b)]);
        }
        let check = Signs::of(&deriv(&q));
        let same = check.breaks.len() == breaks.len()
            && check.signs == signs.signs
            && check
                .breaks
                .iter()
                .zip(&breaks)
                .all(|(x, y)| (x - y).abs() < 1e-9);
        if same {
            Ok(q)
        } else {
            Err(CoulombError::Snap { step: h })
        }
    }
}

/// `[∫ p, ∫ (1 - tau) p]` over `[0, 1]`.
fn weighted(p: &Poly) -> [f64; 2] {
    let i1 = integ(p);
    [eval(&i1, 1.0), eval(&integ(&i1), 1.0)]
}

/// The solution of the 2 x 2 linear system `a x = r` (Cramer's rule).
fn solve2(a: [[f64; 2]; 2], r: [f64; 2]) -> [f64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (r[0] * a[1][1] - a[0][1] * r[1]) / det,
        (a[0][0] * r[1] - a[1][0] * r[0]) / det,
    ]
}

/// The residual's size: its larger component.
fn max_abs(r: [f64; 2]) -> f64 {
    r[0].abs().max(r[1].abs())
}

/// The two rest-to-rest conditions on the deflection `q = beta phi + a psi0 + b psi1`, as
/// functions of its free coefficients `x = (a, b)`.
struct Conditions {
    k: f64,
    c: f64,
    f: f64,
    t_f: f64,
    /// The second condition's right-hand side, `-J_n Delta / t_f^2`.
    rhs2: f64,
    /// The breakaway's coefficient of `phi` (0 until the breakaway is planned).
    beta: f64,
    phi: Poly,
    psi0: Poly,
    psi1: Poly,
    /// `[Q0, Q1]` of `psi0`, `psi1` and `phi`.
    w0: [f64; 2],
    w1: [f64; 2],
    wphi: [f64; 2],
}

impl Conditions {
    /// The conditions for the tail `(k, c, F)` over `t_f` with a deflection of half-degree `m`.
    fn new((k, c, f): (f64, f64, f64), t_f: f64, rhs2: f64, m: usize) -> Conditions {
        let one_minus = [1.0, -1.0];
        let psi0 = mul(&pow(&[0.0, 1.0], m), &pow(&one_minus, m));
        let psi1 = mul(&psi0, &[0.0, 1.0]);
        let phi = mul(&[0.0, 0.0, 0.5], &pow(&one_minus, m));
        let (w0, w1, wphi) = (weighted(&psi0), weighted(&psi1), weighted(&phi));
        Conditions {
            k,
            c,
            f,
            t_f,
            rhs2,
            beta: 0.0,
            phi,
            psi0,
            psi1,
            w0,
            w1,
            wphi,
        }
    }

    /// The conditions' part linear in `x` and `beta`: `[k Q0, k Q1 + (c / t_f) Q0]`.
    fn linear(&self, x: [f64; 2], beta: f64) -> [f64; 2] {
        let (w0, w1, wphi) = (self.w0, self.w1, self.wphi);
        let q0 = beta * wphi[0] + x[0] * w0[0] + x[1] * w1[0];
        let q1 = beta * wphi[1] + x[0] * w0[1] + x[1] * w1[1];
        [self.k * q0, self.k * q1 + self.c / self.t_f * q0]
    }

    /// The frictionless solution (no breakaway): a 2 x 2 linear system.
    fn frictionless(&self) -> [f64; 2] {
        let col0 = self.linear([1.0, 0.0], 0.0);
        let col1 = self.linear([0.0, 1.0], 0.0);
        let lin_mat = [[col0[0], col1[0]], [col0[1], col1[1]]];
        solve2(lin_mat, [0.0, self.rhs2])
    }

    /// The `beta` that breaks the joint away with `breakaway` in the direction the frictionless
    /// deflection `x` first goes.
    fn breakaway_beta(&self, x: [f64; 2], delta: f64, breakaway: f64, mu: f64) -> f64 {
        let start_sign = if x[0] != 0.0 {
            x[0].signum()
        } else {
            x[1].signum()
        };
        if delta == 0.0 || self.f == 0.0 && breakaway == 0.0 {
            0.0
        } else {
            start_sign * self.t_f * self.t_f * (breakaway - self.f) / mu
        }
    }

    /// The deflection `q` of coefficients `x`.
    fn deflection(&self, x: [f64; 2]) -> Poly {
        combine(&[
            (self.beta, &self.phi),
            (x[0], &self.psi0),
            (x[1], &self.psi1),
        ])
    }

    /// Both conditions' residuals at `x`, friction included.
    fn residual(&self, x: [f64; 2]) -> [f64; 2] {
        let signs = Signs::of(&deriv(&self.deflection(x)));
        let [s0, s1] = signs.integrals();
        let l = self.linear(x, self.beta);
        [l[0] + self.f * s0, l[1] + self.f * s1 - self.rhs2]
    }

    /// Newton's method from `x`: the root and the steps it took.
    fn newton(&self, mut x: [f64; 2]) -> Result<([f64; 2], usize), CoulombError> {
        let scale = self.rhs2.abs().max(self.f).max(f64::MIN_POSITIVE);
        let mut r = self.residual(x);
        let mut steps = 0;
        while max_abs(r) > 1e-13 * scale {
            if steps >= 100 {
                return Err(CoulombError::NoConvergence {
                    residual: max_abs(r) / scale,
                    steps,
                    f: self.f,
                });
            }
            steps += 1;
            let dx = solve2(self.jacobian(x), [-r[0], -r[1]]);
            (x, r) = self.damped(x, r, dx);
        }
        Ok((x, steps))
    }

    /// The residual's Jacobian at `x` by central differences (the sign integrals move with the
    /// roots of q').
    fn jacobian(&self, x: [f64; 2]) -> [[f64; 2]; 2] {
        let mut jac = [[0.0; 2]; 2];
        for col in 0..2 {
            let h = 1e-7 * (x[0].abs() + x[1].abs()).max(1e-12);
            let (mut xp, mut xm) = (x, x);
            xp[col] += h;
            xm[col] -= h;
            let (rp, rm) = (self.residual(xp), self.residual(xm));
            for row in 0..2 {
                jac[row][col] = (rp[row] - rm[row]) / (2.0 * h);
            }
        }
        jac
    }

    /// The Newton step `dx` from `x` (residual `r`), halved until the residual falls: the new
    /// point and its residual.
    fn damped(&self, x: [f64; 2], r: [f64; 2], dx: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let mut lambda = 1.0;
        loop {
            let trial = [x[0] + lambda * dx[0], x[1] + lambda * dx[1]];
            let rt = self.residual(trial);
            if max_abs(rt) < max_abs(r) || lambda < 1e-6 {
                return (trial, rt);
            }
            lambda *= 0.5;
        }
    }

    /// What snapping the reversals to half-sample times needs of these conditions.
    fn snap(&self) -> Snap<'_> {
        Snap {
            k: self.k,
            c: self.c,
            f: self.f,
            t_f: self.t_f,
            rhs2: self.rhs2,
            beta: self.beta,
            phi: &self.phi,
            psi0: &self.psi0,
        }
    }
}

/// A reversal of the planned deflection (a zero of `q'` inside the motion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reversal {
    /// When, s.
    pub t: f64,
    /// The deflection there, rad.
    pub q: f64,
    /// The force that turns the joint there, `mu |qdd| + F` (`mu = J_(n-1) J_n / I*_(n-1)`, the
    /// joint's reduced inertia), N m: the joint turns rather than sticks while it exceeds `F_s`.
    pub force: f64,
}

/// The planned tail of the `coulomb` law.
#[derive(Clone, Debug, PartialEq)]
pub struct CoulombTail {
    t_f: f64,
    m: usize,
    q: Poly,
    qt: Poly,
    qtt: Poly,
    qi1: Poly,
    qi2: Poly,
    signs: Signs,
    th0: f64,
    delta: f64,
    j_prev: f64,
    j_n: f64,
    k: f64,
    c: f64,
    f: f64,
    stiction: f64,
    breakaway: f64,
    newton_steps: usize,
}

/// The tail at one instant under the `coulomb` law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoulombState {
    /// `[q, qd, qdd]` of the passive joint.
    pub q: [f64; 3],
    /// The direction it slips in, `+1`, `-1`, or 0 at rest.
    pub slip: f64,
    /// `[th, thd, thdd]` of the last motor link `n-1` (absolute).
    pub th_prev: [f64; 3],
    /// `[th, thd, thdd]` of the passive link `n` (absolute).
    pub th_n: [f64; 3],
    /// The torque `T_m0` the last motor passes to the tail, N m.
    pub torque: f64,
}

/// Why the `coulomb` law cannot be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CoulombError {
    /// Not one passive joint.
    #[error(
        "the coulomb law compensates one passive joint at the tip; this arm has {passive} (with \
         several, each joint's sign switches couple through the chain: docs/physics.md)"
    )]
    PassiveJoints {
        /// Passive joints of the arm.
        passive: usize,
    },
    /// Newton's method did not converge.
    #[error(
        "the coulomb law's rest-to-rest conditions did not converge (residual {residual:e} after \
         {steps} Newton steps): the friction is too large for this motion (F = {f} N m); try a \
         shorter or a longer t_f"
    )]
    NoConvergence {
        /// The last residual, scaled.
        residual: f64,
        /// Steps taken.
        steps: usize,
        /// The friction, N m.
        f: f64,
    },
    /// The reversals cannot be moved to half-sample times.
    #[error(
        "the coulomb law cannot put its reversals half-way between samples {step} s apart (the \
         moved deflection reverses elsewhere too): sample faster, or plan without --rate"
    )]
    Snap {
        /// The sample step, s.
        step: f64,
    },
    /// The plan has via points.
    #[error("the coulomb law plans a single rest-to-rest motion: it takes no via points")]
    ViaPoints,
    /// The deflection's degree is not `2m + 1` with `m >= 3`.
    #[error("the coulomb law plans the deflection with an odd degree of 7 or more (got {degree})")]
    Degree {
        /// The degree asked for.
        degree: usize,
    },
}

/// How the `coulomb` law plans for static friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoulombOptions {
    /// With `F_s > F`: plan the breakaway and the reversals with at least `(1 + margin) F_s`;
    /// `None` plans as if `F_s = F` (the joint then sticks at the start until the torque builds
    /// up to `F_s`).
    pub stiction_margin: Option<f64>,
    /// Plan the torque steps half-way between the samples of a profile of this step, s (`None`:
    /// where they fall). A profile replayed with linear interpolation then ramps each step over
    /// the one sample interval centred on it, which keeps its impulse and its first moment: the
    /// reversals move to the nearest midpoints (the deflection gains one coefficient per
    /// reversal, its degree `2m + 1 + K`), and [`crate::motion::laws::Motion::coulomb`] brings the tail to
    /// rest at the midpoint before the last sample at or before `t_f`. The breakaway at 0 is on
    /// the first sample, which a replay applies from 0.
    pub sample_step: Option<f64>,
}

impl Default for CoulombOptions {
    fn default() -> Self {
        CoulombOptions {
            stiction_margin: Some(DEFAULT_STICTION_MARGIN),
            sample_step: None,
        }
    }
}

impl CoulombTail {
    /// Plans the tail of `spec` (one passive joint) from `th_n = th0` to `th0 + delta` in `t_f`
    /// with a deflection of degree `degree` (odd, `>= 7`).
    ///
    /// # Errors
    /// [`LawError::Param`] for a spec the rules reject, [`LawError::Coulomb`] for an arm with
    /// several passive joints, a degree that is not odd and `>= 7`, or rest-to-rest conditions
    /// that Newton's method cannot solve.
    pub fn plan(
        spec: &Spec,
        (th0, delta, t_f): (f64, f64, f64),
        degree: usize,
        options: CoulombOptions,
    ) -> Result<Self, LawError> {
        let sym = tail_symbols(spec)?;
        if sym.p() != 1 {
            return Err(CoulombError::PassiveJoints { passive: sym.p() }.into());
        }
        if degree < 2 * MIN_HALF_DEGREE + 1 || degree.is_multiple_of(2) {
            return Err(CoulombError::Degree { degree }.into());
        }
        let pj = spec.passive[0];
        Self::solve(
            &sym,
            (pj.coulomb, pj.stiction),
            (th0, delta, t_f),
            degree / 2,
            options,
        )
    }

    /// Solves the rest-to-rest conditions for a deflection of half-degree `m` and builds the tail.
    fn solve(
        sym: &TailSymbols<f64>,
        (f, stiction): (f64, f64),
        (th0, delta, t_f): (f64, f64, f64),
        m: usize,
        options: CoulombOptions,
    ) -> Result<Self, LawError> {
        let (j_prev, j_n, k) = (sym.j[0], sym.j[1], sym.k[0]);
        let c = sym.c[0].unwrap_or(0.0);
        let stiction = stiction.max(f);
        let mu = j_prev * j_n / (j_prev + j_n);
        let breakaway = match options.stiction_margin {
            Some(margin) if stiction > f => (1.0 + margin.max(0.0)) * stiction,
            _ => f,
        };
        let mut cond = Conditions::new((k, c, f), t_f, -j_n * delta / (t_f * t_f), m);
        let x = cond.frictionless();
        cond.beta = cond.breakaway_beta(x, delta, breakaway, mu);
        let (x, steps) = cond.newton(x)?;
        let mut q = cond.deflection(x);
        if let Some(h) = options.sample_step {
            q = cond.snap().snapped(&Signs::of(&deriv(&q)), h)?;
        }
        let qt = deriv(&q);
        let qtt = deriv(&qt);
        let qi1 = integ(&q);
        let qi2 = integ(&qi1);
        let signs = Signs::of(&qt);
        Ok(CoulombTail {
            t_f,
            m,
            q,
            qt,
            qtt,
            qi1,
            qi2,
            signs,
            th0,
            delta,
            j_prev,
            j_n,
            k,
            c,
            f,
            stiction,
            breakaway,
            newton_steps: steps,
        })
    }

    /// The motion time `t_f`, s.
    pub fn duration(&self) -> f64 {
        self.t_f
    }

    /// The planned deflection's degree (`2m + 1`, plus one per reversal moved to half-sample
    /// times).
    pub fn degree(&self) -> usize {
        self.q.len() - 1
    }

    /// Newton steps the rest-to-rest conditions took.
    pub fn newton_steps(&self) -> usize {
        self.newton_steps
    }

    /// The kinetic friction `F` compensated, N m.
    pub fn friction(&self) -> f64 {
        self.f
    }

    /// The force planned at the breakaway and looked for at the reversals, N m: `F`, or
    /// `(1 + margin) F_s` with a stiction margin.
    pub fn breakaway(&self) -> f64 {
        self.breakaway
    }

    /// The static friction the plan was made for, N m.
    pub fn stiction(&self) -> f64 {
        self.stiction
    }

    /// The deflection's reversals inside the motion, with the force that turns the joint at each.
    pub fn reversals(&self) -> Vec<Reversal> {
        let mu = self.j_prev * self.j_n / (self.j_prev + self.j_n);
        let b = &self.signs.breaks;
        b[1..b.len() - 1]
            .iter()
            .map(|&x| Reversal {
                t: x * self.t_f,
                q: eval(&self.q, x),
                force: mu * eval(&self.qtt, x).abs() / (self.t_f * self.t_f) + self.f,
            })
            .collect()
    }

    /// Where the torque steps: the start, every reversal and `t_f`, s.
    pub fn steps(&self) -> Vec<f64> {
        self.signs.breaks.iter().map(|x| x * self.t_f).collect()
    }

    /// The tail at time `t` (right-continuous at the steps; at rest before 0 and from `t_f` on).
    pub fn state(&self, t: f64) -> CoulombState {
        self.state_at(t, false)
    }

    /// The tail just before time `t` (left-continuous at the steps: at `t_f`, the motion's last
    /// instant, not the rest after it; at rest up to 0).
    pub fn state_before(&self, t: f64) -> CoulombState {
        self.state_at(t, true)
    }

    fn state_at(&self, t: f64, left: bool) -> CoulombState {
        let tf = self.t_f;
        let outside = if left {
            t > tf || t <= 0.0
        } else {
            t >= tf || t < 0.0
        };
        if outside {
            let th = if t >= tf {
                self.th0 + self.delta
            } else {
                self.th0
            };
            return CoulombState {
                q: [0.0; 3],
                slip: 0.0,
                th_prev: [th, 0.0, 0.0],
                th_n: [th, 0.0, 0.0],
                torque: 0.0,
            };
        }
        let x = t / tf;
        let q = [
            eval(&self.q, x),
            eval(&self.qt, x) / tf,
            eval(&self.qtt, x) / (tf * tf),
        ];
        let [s, s1, s2] = self.signs.at(x, left);
        let (k, c, f) = (self.k, self.c, self.f);
        let (qi1, qi2) = (eval(&self.qi1, x), eval(&self.qi2, x));
        let th_n = [
            self.th0 - tf * tf / self.j_n * (k * qi2 + c / tf * qi1 + f * s2),
            -tf / self.j_n * (k * qi1 + c / tf * q[0] + f * s1),
            -(k * q[0] + c * q[1] + f * s) / self.j_n,
        ];
        let th_prev = [th_n[0] - q[0], th_n[1] - q[1], th_n[2] - q[2]];
        CoulombState {
            q,
            slip: s,
            th_prev,
            th_n,
            torque: self.j_prev * th_prev[2] + self.j_n * th_n[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Link, PassiveJoint};

    fn paper(f: f64, fs: f64) -> (Vec<Link>, Vec<PassiveJoint>) {
        let link = |mass, inertia, length, com| Link {
            mass,
            inertia,
            length,
            com,
            counterweight_mass: 0.0,
            counterweight_distance: 0.0,
        };
        (
            vec![
                link(2.55e-2, 4.5e-5, 0.13, 7.1e-2),
                link(1.74e-2, 3.5e-5, 0.08, 0.0),
            ],
            vec![PassiveJoint::new(2.6e-3, 1.87e-5).with_friction(f, fs)],
        )
    }

    fn spec<'a>(links: &'a [Link], passive: &'a [PassiveJoint]) -> Spec<'a> {
        Spec {
            name: "t",
            links,
            passive,
            gravity: 0.0,
            balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
        }
    }

    #[test]
    fn rest_to_rest_with_two_reversals_and_exact_end_values() {
        let (links, passive) = paper(2e-4, 2e-4);
        let s = spec(&links, &passive);
        let pi = std::f64::consts::PI;
        let tail = CoulombTail::plan(&s, (0.0, pi, 1.0), 7, CoulombOptions::default()).unwrap();
        assert_eq!(tail.reversals().len(), 2, "{:?}", tail.reversals());
        // Integrating the passive link's equation numerically reproduces th_n, and it ends at
        // rest at the target.
        let end = tail.state(1.0 - 1e-12);
        assert!((end.th_n[0] - pi).abs() < 1e-9, "{end:?}");
        assert!(end.th_n[1].abs() < 1e-9 && end.q[0].abs() < 1e-12);
        // Composite Simpson on each piece between the torque steps: w(t_f) = ∫ a and
        // th(t_f) - th(0) = ∫ (t_f - t) a.
        let (mut th, mut w) = (0.0, 0.0);
        for piece in tail.steps().windows(2) {
            let (lo, hi) = (piece[0], piece[1]);
            // Inside the piece: the acceleration steps at its ends.
            let a = |t: f64| tail.state(t.clamp(lo + 1e-13, hi - 1e-13)).th_n[2];
            w += crate::math::simpson(lo, hi, 2000, a);
            th += crate::math::simpson(lo, hi, 2000, |t| (1.0 - t) * a(t));
        }
        assert!((th - pi).abs() < 1e-9 && w.abs() < 1e-9, "{th} {w}");
        // The torque steps by (I*/J_n) 2F at each reversal.
        let istar = tail.j_prev + tail.j_n;
        for r in tail.reversals() {
            let jump = tail.state(r.t + 1e-9).torque - tail.state(r.t - 1e-9).torque;
            assert!(
                (jump.abs() - istar / tail.j_n * 2.0 * 2e-4).abs() < 1e-6,
                "{jump} at {}",
                r.t
            );
        }
    }

    #[test]
    fn without_friction_it_is_a_viscous_rest_to_rest_law() {
        let (links, passive) = paper(0.0, 0.0);
        let s = spec(&links, &passive);
        let tail = CoulombTail::plan(&s, (0.2, -1.0, 0.8), 9, CoulombOptions::default()).unwrap();
        assert_eq!(tail.newton_steps(), 0);
        let end = tail.state(0.8 - 1e-12);
        assert!((end.th_n[0] - (0.2 - 1.0)).abs() < 1e-9, "{end:?}");
        assert!(tail.state(0.0).torque.abs() < 1e-15);
    }

    #[test]
    fn a_motion_that_does_not_move_the_passive_link_plans_nothing() {
        let (links, passive) = paper(2e-4, 2e-4);
        let s = spec(&links, &passive);
        let tail = CoulombTail::plan(&s, (0.3, 0.0, 1.0), 7, CoulombOptions::default()).unwrap();
        assert!(tail.reversals().is_empty());
        for i in 0..=10 {
            let st = tail.state(0.1 * i as f64);
            assert_eq!((st.q, st.slip, st.torque), ([0.0; 3], 0.0, 0.0));
        }
    }

    #[test]
    fn a_stiction_margin_breaks_away_at_the_start() {
        let (f, fs) = (2e-4, 2.6e-4);
        let (links, passive) = paper(f, fs);
        let s = spec(&links, &passive);
        let pi = std::f64::consts::PI;
        let tail = CoulombTail::plan(&s, (0.0, pi, 1.0), 7, CoulombOptions::default()).unwrap();
        assert!((tail.breakaway() - 1.1 * fs).abs() < 1e-15);
        let mu = tail.j_prev * tail.j_n / (tail.j_prev + tail.j_n);
        let start = tail.state(0.0);
        // The force on the joint at the start: mu |qdd| + F = (1 + margin) F_s.
        assert!(
            (mu * start.q[2].abs() + f - 1.1 * fs).abs() < 1e-12,
            "{start:?}"
        );
        let ignore = CoulombOptions {
            stiction_margin: None,
            sample_step: None,
        };
        let plain = CoulombTail::plan(&s, (0.0, pi, 1.0), 7, ignore).unwrap();
        assert_eq!(plain.state(0.0).q[2], 0.0);
        assert!(CoulombTail::plan(&s, (0.0, pi, 1.0), 8, ignore).is_err());
    }
}
