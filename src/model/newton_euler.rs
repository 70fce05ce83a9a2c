//! The independent numeric truth: a plain recursive Newton-Euler model of the planar serial chain.
//!
//! This module deliberately does **not** use the closed-form `h_ij`, `S_k`, `J_k` formulas of
//! docs/physics.md (those are what the code generator emits); it exists so that the generated
//! dynamics can be checked against something derived another way. Every quantity here comes from
//! the rigid bodies themselves:
//!
//! - each link `k` is a rigid body made of the link proper (mass `m_k` at `a_Gk` along the link
//!   from joint `k`, barycentric inertia `I_Gk`) and an optional point counterweight (mass `m_ck`
//!   at `-a_ck` along the link, no inertia of its own);
//! - the forward pass accumulates absolute angles, angular velocities and accelerations, and the
//!   linear acceleration of each joint (2-D vectors in the base frame) from the fixed base out;
//! - the backward pass runs from the tip in, collecting for each link the force that the previous
//!   link exerts on it at its joint (Newton) and the moment about that joint (Euler, taken about
//!   the moving joint with inertial accelerations), which is the torque transmitted across the
//!   joint.
//!
//! Gravity acts along `-y` with magnitude [`Spec::gravity`]. Joint conventions are those of
//! [`crate::FlatRobot`]: `q[0]` from the base x axis, `q[i]` relative to the previous link.
//!
//! The torques are rigid-body torques only, `tau = M(q) qdd + b(q, qd) + g(q)`: the springs and
//! dampers of the passive joints are *not* included (add `k q + c qd` yourself, or see
//! `crate::motion::simulate`).
//!
//! # Bad input
//! Nothing here panics. [`validate`] and [`ReferenceRobot::new`] reject a [`Spec`] that makes no
//! physical sense, and [`inverse_dynamics_checked`] rejects slices of the wrong length. The
//! slice-filling functions follow the [`crate::FlatRobot`] contract instead: a missing input entry
//! reads as `0`, extra entries are ignored, and outputs are written as far as both the output
//! slice and `n` (or `n x n`) reach.

use crate::{FlatRobot, Spec};
use crate::{Link, PassiveJoint};
use flatarm_core::WrongLength;

/// Why a [`Spec`] or a state was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The chain has no links.
    #[error("the arm has no links")]
    NoLinks,
    /// More passive joints than joints.
    #[error(
        "{passive} passive joints but only {links} joints: the passive joints are the last p \
         joints of the chain, so p must not exceed n"
    )]
    TooManyPassive {
        /// Number of passive joints in the spec.
        passive: usize,
        /// Number of links (joints) in the spec.
        links: usize,
    },
    /// A parameter breaks one of flatarm's rules ([`flatarm_core::rules`]).
    #[error("{0}")]
    Param(flatarm_core::ParamError),
    /// A slice has the wrong length for the spec.
    #[error(transparent)]
    Length(#[from] WrongLength),
}

/// Checks that `spec` describes a physical arm: at least one link, `p <= n`, and every value
/// within the ranges of [`flatarm_core::rules`]. (It does not check balancing: the reference model
/// is valid for any design.)
pub fn validate(spec: &Spec) -> Result<(), ReferenceError> {
    if spec.links.is_empty() {
        return Err(ReferenceError::NoLinks);
    }
    if spec.passive.len() > spec.links.len() {
        return Err(ReferenceError::TooManyPassive {
            passive: spec.passive.len(),
            links: spec.links.len(),
        });
    }
    // The value rules every model shares; not the structure or the balance, which the
    // reference model does not need.
    if let Some(e) = flatarm_core::rules::violations(spec).next() {
        return Err(ReferenceError::Param(e));
    }
    Ok(())
}

/// [`flatarm_core::check_len`], as a reference-model error.
fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ReferenceError> {
    Ok(flatarm_core::check_len(what, expected, got)?)
}

/// Entry `i` of `s`, or `0` past its end (the "copy what fits" contract).
#[inline]
fn at(s: &[f64], i: usize) -> f64 {
    s.get(i).copied().unwrap_or(0.0)
}

#[inline]
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Kinematic state of one link from the forward pass.
#[derive(Clone, Copy, Debug, Default)]
struct LinkKin {
    /// Unit vector along the link, `(cos th, sin th)`.
    e: [f64; 2],
    /// Absolute angular velocity.
    w: f64,
    /// Absolute angular acceleration.
    al: f64,
    /// Position of the link's joint.
    p: [f64; 2],
    /// Velocity of the link's joint.
    v: [f64; 2],
    /// Linear acceleration of the link's joint.
    a: [f64; 2],
}

impl LinkKin {
    /// Unit normal to the link (`e` turned by +90 degrees).
    #[inline]
    fn n(&self) -> [f64; 2] {
        [-self.e[1], self.e[0]]
    }

    /// Position of the point at distance `r` along the link from its joint.
    #[inline]
    fn pos(&self, r: f64) -> [f64; 2] {
        [self.p[0] + r * self.e[0], self.p[1] + r * self.e[1]]
    }

    /// Velocity of the point at distance `r` along the link.
    #[inline]
    fn vel(&self, r: f64) -> [f64; 2] {
        let n = self.n();
        [self.v[0] + self.w * r * n[0], self.v[1] + self.w * r * n[1]]
    }

    /// Acceleration of the point at distance `r` along the link (tangential plus centripetal).
    #[inline]
    fn acc(&self, r: f64) -> [f64; 2] {
        let n = self.n();
        let w2 = self.w * self.w;
        [
            self.a[0] + self.al * r * n[0] - w2 * r * self.e[0],
            self.a[1] + self.al * r * n[1] - w2 * r * self.e[1],
        ]
    }
}

/// The rigid parts of a link: `(mass, distance along the link from the joint, own inertia)`.
#[inline]
fn bodies(l: &Link) -> [(f64, f64, f64); 2] {
    [
        (l.mass, l.com, l.inertia),
        (l.counterweight_mass, -l.counterweight_distance, 0.0),
    ]
}

/// Forward pass: positions, velocities and accelerations of every link from the base out.
fn forward(links: &[Link], q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<LinkKin> {
    let mut out = Vec::with_capacity(links.len());
    let (mut th, mut w, mut al) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut p, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for (k, l) in links.iter().enumerate() {
        th += at(q, k);
        w += at(qd, k);
        al += at(qdd, k);
        let (s, c) = th.sin_cos();
        let kin = LinkKin {
            e: [c, s],
            w,
            al,
            p,
            v,
            a,
        };
        // The next joint is the point at distance `length` along this link.
        p = kin.pos(l.length);
        v = kin.vel(l.length);
        a = kin.acc(l.length);
        out.push(kin);
    }
    out
}

/// Recursive Newton-Euler for the chain with gravity `grav` along -y; writes joint torques.
fn rne(links: &[Link], grav: f64, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
    let kin = forward(links, q, qd, qdd);
    // Force and moment that link k exerts on link k+1 at joint k+1 (zero beyond the tip).
    let mut f_next = [0.0_f64; 2];
    let mut n_next = 0.0_f64;
    for (k, (l, kk)) in links.iter().zip(&kin).enumerate().rev() {
        // Newton: f_k - f_{k+1} + sum(-m g y) = sum(m a)  =>  f_k = f_{k+1} + sum m (a + g y).
        // Euler about the (moving) joint k, with inertial accelerations:
        //   n_k - n_{k+1} - r_{k,k+1} x f_{k+1} + sum r_b x (-m_b g y)
        //       = sum (I_b al + r_b x m_b a_b)
        let mut f = f_next;
        let r_next = [l.length * kk.e[0], l.length * kk.e[1]];
        let mut n = n_next + cross(r_next, f_next);
        for (m, r, inertia) in bodies(l) {
            let acc = kk.acc(r);
            let load = [m * acc[0], m * (acc[1] + grav)];
            f[0] += load[0];
            f[1] += load[1];
            n += cross([r * kk.e[0], r * kk.e[1]], load) + inertia * kk.al;
        }
        if let Some(t) = tau.get_mut(k) {
            *t = n;
        }
        f_next = f;
        n_next = n;
    }
}

/// Joint torques `tau = M(q) qdd + b(q, qd) + g(q)` that produce `qdd` at `(q, qd)`, by
/// recursive Newton-Euler; rigid bodies only (no springs or dampers). `tau[i]` is the moment that
/// link `i` transmits to link `i+1` across joint `i+1`.
pub fn inverse_dynamics(spec: &Spec, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
    rne(spec.links, spec.gravity, q, qd, qdd, tau);
}

/// [`inverse_dynamics`] with the spec validated and every slice required to have length `n`;
/// returns the torques.
pub fn inverse_dynamics_checked(
    spec: &Spec,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Vec<f64>, ReferenceError> {
    validate(spec)?;
    let n = spec.dof();
    check_len("q", n, q.len())?;
    check_len("qd", n, qd.len())?;
    check_len("qdd", n, qdd.len())?;
    let mut tau = vec![0.0; n];
    inverse_dynamics(spec, q, qd, qdd, &mut tau);
    Ok(tau)
}

/// Mass matrix `M(q)`, row-major `n x n` into `m`: column `j` is the inverse dynamics with
/// `qdd = e_j`, `qd = 0` and no gravity.
pub fn mass_matrix(spec: &Spec, q: &[f64], m: &mut [f64]) {
    let n = spec.dof();
    let zero = vec![0.0; n];
    let mut unit = vec![0.0; n];
    let mut col = vec![0.0; n];
    for j in 0..n {
        unit[j] = 1.0;
        rne(spec.links, 0.0, q, &zero, &unit, &mut col);
        unit[j] = 0.0;
        for (i, c) in col.iter().enumerate() {
            if let Some(x) = m.get_mut(i * n + j) {
                *x = *c;
            }
        }
    }
}

/// Coriolis and centrifugal vector `b(q, qd)`: the inverse dynamics with `qdd = 0` and no
/// gravity.
pub fn coriolis(spec: &Spec, q: &[f64], qd: &[f64], b: &mut [f64]) {
    let zero = vec![0.0; spec.dof()];
    rne(spec.links, 0.0, q, qd, &zero, b);
}

/// Gravity vector `g(q)` (the generalised gravity force, `dV/dq`): the inverse dynamics with
/// `qd = qdd = 0`.
pub fn gravity(spec: &Spec, q: &[f64], g: &mut [f64]) {
    let zero = vec![0.0; spec.dof()];
    rne(spec.links, spec.gravity, q, &zero, &zero, g);
}

/// Kinetic energy `sum over bodies of 1/2 m v^2 + 1/2 I_G w^2`, from the body velocities
/// (not from `M`).
pub fn kinetic_energy(spec: &Spec, q: &[f64], qd: &[f64]) -> f64 {
    let kin = forward(spec.links, q, qd, &[]);
    let mut t = 0.0;
    for (l, kk) in spec.links.iter().zip(&kin) {
        for (m, r, inertia) in bodies(l) {
            let v = kk.vel(r);
            t += 0.5 * m * (v[0] * v[0] + v[1] * v[1]) + 0.5 * inertia * kk.w * kk.w;
        }
    }
    t
}

/// Gravitational potential energy `sum over bodies of m g y`, zero when every body is at `y = 0`
/// (that is, with the arm stretched along the base x axis).
pub fn potential_energy(spec: &Spec, q: &[f64]) -> f64 {
    let kin = forward(spec.links, q, &[], &[]);
    let mut v = 0.0;
    for (l, kk) in spec.links.iter().zip(&kin) {
        for (m, r, _) in bodies(l) {
            v += m * spec.gravity * kk.pos(r)[1];
        }
    }
    v
}

/// Elastic energy `1/2 sum k_j q_j^2` of the springs of the passive joints (the last `p`
/// joints).
pub fn elastic_energy(spec: &Spec, q: &[f64]) -> f64 {
    let first = spec.dof().saturating_sub(spec.passive_count());
    spec.passive
        .iter()
        .enumerate()
        .filter(|(i, _)| first + i < spec.dof())
        .map(|(i, pj)| {
            let qj = at(q, first + i);
            0.5 * pj.stiffness * qj * qj
        })
        .sum()
}

/// Positions of the `n + 1` joints: the base (joint 1, at the origin), joints `2..=n`, and the
/// tip of the last link.
pub fn joint_positions(spec: &Spec, q: &[f64]) -> Vec<[f64; 2]> {
    let kin = forward(spec.links, q, &[], &[]);
    let mut out: Vec<[f64; 2]> = kin.iter().map(|k| k.p).collect();
    match (spec.links.last(), kin.last()) {
        (Some(l), Some(k)) => out.push(k.pos(l.length)),
        _ => out.push([0.0, 0.0]),
    }
    out
}

/// Forward kinematics of the tip (end of the last link), `[x, y]` in the base frame.
pub fn tip(spec: &Spec, q: &[f64]) -> [f64; 2] {
    let kin = forward(spec.links, q, &[], &[]);
    match (spec.links.last(), kin.last()) {
        (Some(l), Some(k)) => k.pos(l.length),
        _ => [0.0, 0.0],
    }
}

/// Motor torques by Newton-Euler with the balanced tail at rest; see
/// [`ReferenceRobot`]'s [`FlatRobot::motor_torques`] for the reasoning.
pub fn motor_torques(
    spec: &Spec,
    proximal: &[[f64; 3]],
    tail_torque: f64,
    tail_angle: f64,
    tau: &mut [f64],
) {
    let n = spec.dof();
    let motors = spec.motors();
    if motors == 0 {
        return;
    }
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let (mut th, mut thd, mut thdd) = (0.0, 0.0, 0.0);
    for i in 0..motors - 1 {
        let [a, b, c] = proximal.get(i).copied().unwrap_or([0.0; 3]);
        q[i] = a;
        qd[i] = b;
        qdd[i] = c;
        th += a;
        thd += b;
        thdd += c;
    }
    // Link n-p and everything beyond it: absolute angle tail_angle, at rest; passive joints at 0.
    q[motors - 1] = tail_angle - th;
    qd[motors - 1] = -thd;
    qdd[motors - 1] = -thdd;
    let mut rest = vec![0.0; n];
    rne(spec.links, spec.gravity, &q, &qd, &qdd, &mut rest);
    for (t, r) in tau.iter_mut().zip(&rest[..motors]) {
        *t = r + tail_torque;
    }
}

/// An arm that owns its description and evaluates every [`FlatRobot`] function by the
/// Newton-Euler reference model of this module.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceRobot {
    /// The robot's name.
    pub name: String,
    /// Links from the base outward.
    pub links: Vec<Link>,
    /// The passive joints (the last `passive.len()` joints).
    pub passive: Vec<PassiveJoint>,
    /// Gravitational acceleration along -y, m/s^2.
    pub gravity: f64,
    /// Balance tolerance, m (the reference model does not need balance; laws planned on it do).
    pub balance_tolerance: f64,
}

impl ReferenceRobot {
    /// Copies `spec` after checking it with [`validate`].
    pub fn new(spec: &Spec) -> Result<Self, ReferenceError> {
        validate(spec)?;
        Ok(Self {
            name: spec.name.to_string(),
            links: spec.links.to_vec(),
            passive: spec.passive.to_vec(),
            gravity: spec.gravity,
            balance_tolerance: spec.balance_tolerance,
        })
    }
}

impl TryFrom<&Spec<'_>> for ReferenceRobot {
    type Error = ReferenceError;

    /// Same as [`ReferenceRobot::new`].
    fn try_from(spec: &Spec<'_>) -> Result<Self, ReferenceError> {
        Self::new(spec)
    }
}

impl FlatRobot for ReferenceRobot {
    fn spec(&self) -> Spec<'_> {
        Spec {
            name: &self.name,
            links: &self.links,
            passive: &self.passive,
            gravity: self.gravity,
            balance_tolerance: self.balance_tolerance,
        }
    }

    fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
        mass_matrix(&self.spec(), q, m);
    }

    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
        coriolis(&self.spec(), q, qd, b);
    }

    fn gravity(&self, q: &[f64], g: &mut [f64]) {
        gravity(&self.spec(), q, g);
    }

    fn tip(&self, q: &[f64]) -> [f64; 2] {
        tip(&self.spec(), q)
    }

    /// Newton-Euler with the tail held rigid and at rest.
    ///
    /// For a flat design the centre of mass of links `j..=n` sits on joint `j` for every
    /// `j >= n-p`, so the tail loads the proximal links only through its total mass at joint
    /// `n-p`, whatever it does. The proximal torques therefore follow from an RNE pass with the
    /// given proximal `q, qd, qdd`, link `n-p` at absolute angle `tail_angle` with zero absolute
    /// velocity and acceleration, and the passive joints at zero. That pass gives at joint `n-p`
    /// only the gravity part `RNE_{n-p}` (nonzero only for an unbalanced link 1 in a vertical
    /// plane); the true torque there is `tail_torque + RNE_{n-p}`, and every proximal torque
    /// shifts by the same amount, so `tau_k = RNE_k + tail_torque` for `k = 1..=n-p`.
    ///
    /// For an unbalanced tail this is not the true dynamics (the proximal rows would then depend
    /// on the tail's motion, which these arguments do not carry).
    fn motor_torques(
        &self,
        proximal: &[[f64; 3]],
        tail_torque: f64,
        tail_angle: f64,
        tau: &mut [f64],
    ) {
        motor_torques(&self.spec(), proximal, tail_torque, tail_angle, tau);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    /// Deterministic pseudo-random numbers (SplitMix64) for reproducible random states.
    struct Rng(u64);
    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in [lo, hi).
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        }
        fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
            (0..n).map(|_| self.uniform(lo, hi)).collect()
        }
    }

    fn link(mass: f64, inertia: f64, length: f64, com: f64, mc: f64, ac: f64) -> Link {
        Link {
            mass,
            inertia,
            length,
            com,
            counterweight_mass: mc,
            counterweight_distance: ac,
        }
    }

    /// A generic, unbalanced arm of `n` links with counterweights on some of them.
    fn random_links(rng: &mut Rng, n: usize) -> Vec<Link> {
        (0..n)
            .map(|k| {
                let length = rng.uniform(0.1, 0.6);
                let (mc, ac) = if k % 2 == 1 {
                    (rng.uniform(0.05, 0.5), rng.uniform(0.02, 0.2))
                } else {
                    (0.0, 0.0)
                };
                link(
                    rng.uniform(0.2, 2.0),
                    rng.uniform(1e-3, 2e-2),
                    length,
                    rng.uniform(0.0, 1.0) * length,
                    mc,
                    ac,
                )
            })
            .collect()
    }

    fn spec<'a>(links: &'a [Link], passive: &'a [PassiveJoint], gravity: f64) -> Spec<'a> {
        Spec {
            name: "test",
            links,
            passive,
            gravity,
            balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
        }
    }

    fn mat(spec: &Spec, q: &[f64]) -> Vec<f64> {
        let n = spec.dof();
        let mut m = vec![0.0; n * n];
        mass_matrix(spec, q, &mut m);
        m
    }

    fn rel_err(a: f64, b: f64, scale: f64) -> f64 {
        (a - b).abs() / scale
    }

    /// Cholesky in plain Rust (tests only): `Some` iff the matrix is positive definite.
    fn cholesky_ok(m: &[f64], n: usize) -> bool {
        let mut l = vec![0.0; n * n];
        for j in 0..n {
            let mut d = m[j * n + j];
            for k in 0..j {
                d -= l[j * n + k] * l[j * n + k];
            }
            if d <= 0.0 {
                return false;
            }
            l[j * n + j] = d.sqrt();
            for i in j + 1..n {
                let mut s = m[i * n + j];
                for k in 0..j {
                    s -= l[i * n + k] * l[j * n + k];
                }
                l[i * n + j] = s / l[j * n + j];
            }
        }
        true
    }

    #[test]
    fn mass_matrix_symmetric_positive_definite() {
        let mut rng = Rng(1);
        for n in 1..=5 {
            let links = random_links(&mut rng, n);
            let s = spec(&links, &[], G);
            for _ in 0..20 {
                let q = rng.vec(n, -3.2, 3.2);
                let m = mat(&s, &q);
                let scale = m.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
                for i in 0..n {
                    for j in 0..n {
                        assert!(
                            (m[i * n + j] - m[j * n + i]).abs() <= 1e-14 * scale,
                            "asymmetric M, n={n}"
                        );
                    }
                }
                assert!(cholesky_ok(&m, n), "M not positive definite, n={n}");
            }
        }
    }

    #[test]
    fn pendulum_closed_form() {
        // One link with a counterweight: J = I + m aG^2 + mc ac^2, static moment S = m aG - mc ac.
        let links = [link(1.3, 0.02, 0.5, 0.3, 0.4, 0.1)];
        let s = spec(&links, &[], G);
        let (m, ig, ag, mc, ac) = (1.3, 0.02, 0.3, 0.4, 0.1);
        let j = ig + m * ag * ag + mc * ac * ac;
        let st = m * ag - mc * ac;
        for &(q, qd, qdd) in &[(0.3, -1.2, 2.5), (2.0, 0.7, -4.0), (-1.0, 3.0, 0.0)] {
            let mut tau = [0.0];
            inverse_dynamics(&s, &[q], &[qd], &[qdd], &mut tau);
            let expect = j * qdd + G * st * f64::cos(q);
            assert!(rel_err(tau[0], expect, expect.abs().max(1.0)) < 1e-13);
            let t = kinetic_energy(&s, &[q], &[qd]);
            assert!(rel_err(t, 0.5 * j * qd * qd, t.abs().max(1e-3)) < 1e-13);
            let v = potential_energy(&s, &[q]);
            assert!((v - G * st * q.sin()).abs() < 1e-13);
        }
        let mut b = [1.0];
        coriolis(&s, &[0.4], &[5.0], &mut b);
        assert!(b[0].abs() < 1e-14);
        assert!((tip(&s, &[0.3])[0] - 0.5 * 0.3_f64.cos()).abs() < 1e-15);
    }

    /// Spong, Hutchinson, Vidyasagar, "Robot modeling and control", the planar elbow arm.
    /// A counterweight is a point mass, so the test lumps each link's two bodies into one with
    /// mass `m + mc`, centre of mass `lc = (m aG - mc ac)/(m + mc)` and inertia about it by the
    /// parallel axis theorem, and uses the textbook formulas for that arm.
    #[test]
    fn two_link_spong() {
        let mut rng = Rng(7);
        for case in 0..40 {
            let with_cw = case % 2 == 1;
            let mut l = random_links(&mut rng, 2);
            if !with_cw {
                for x in &mut l {
                    x.counterweight_mass = 0.0;
                    x.counterweight_distance = 0.0;
                }
            } else {
                l[0].counterweight_mass = 0.3;
                l[0].counterweight_distance = 0.05;
            }
            let lump = |x: &Link| {
                let mt = x.mass + x.counterweight_mass;
                let lc = (x.mass * x.com - x.counterweight_mass * x.counterweight_distance) / mt;
                let i = x.inertia
                    + x.mass * (x.com - lc).powi(2)
                    + x.counterweight_mass * (x.counterweight_distance + lc).powi(2);
                (mt, lc, i)
            };
            let (m1, lc1, i1) = lump(&l[0]);
            let (m2, lc2, i2) = lump(&l[1]);
            let l1 = l[0].length;
            let s = spec(&l, &[], G);
            let q = rng.vec(2, -3.2, 3.2);
            let qd = rng.vec(2, -4.0, 4.0);
            let (c2, s2) = (q[1].cos(), q[1].sin());
            let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
            let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
            let d22 = m2 * lc2 * lc2 + i2;
            let m = mat(&s, &q);
            let ms = d11.abs().max(d22.abs());
            for (got, want) in m.iter().zip([d11, d12, d12, d22]) {
                assert!(rel_err(*got, want, ms) < 1e-12, "M {got} vs {want}");
            }
            let h = -m2 * l1 * lc2 * s2;
            let b_want = [
                h * qd[1] * qd[1] + 2.0 * h * qd[0] * qd[1],
                -h * qd[0] * qd[0],
            ];
            let mut b = [0.0; 2];
            coriolis(&s, &q, &qd, &mut b);
            let bs = (h.abs() * 16.0).max(1e-12);
            for (got, want) in b.iter().zip(b_want) {
                assert!(rel_err(*got, want, bs) < 1e-12, "b {got} vs {want}");
            }
            let th2 = q[0] + q[1];
            let g_want = [
                (m1 * lc1 + m2 * l1) * G * q[0].cos() + m2 * lc2 * G * th2.cos(),
                m2 * lc2 * G * th2.cos(),
            ];
            let mut g = [0.0; 2];
            gravity(&s, &q, &mut g);
            let gs = G * (m1 * lc1.abs() + m2 * (l1 + lc2.abs()));
            for (got, want) in g.iter().zip(g_want) {
                assert!(rel_err(*got, want, gs) < 1e-12, "g {got} vs {want}");
            }
            let p = tip(&s, &q);
            let l2 = l[1].length;
            assert!((p[0] - (l1 * q[0].cos() + l2 * th2.cos())).abs() < 1e-14);
            assert!((p[1] - (l1 * q[0].sin() + l2 * th2.sin())).abs() < 1e-14);
        }
    }

    #[test]
    fn superposition_tau_is_m_qdd_plus_b_plus_g() {
        let mut rng = Rng(3);
        let n = 4;
        let links = random_links(&mut rng, n);
        let s = spec(&links, &[], G);
        for _ in 0..10 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -3.0, 3.0);
            let qdd = rng.vec(n, -10.0, 10.0);
            let tau = inverse_dynamics_checked(&s, &q, &qd, &qdd).unwrap();
            let m = mat(&s, &q);
            let mut b = vec![0.0; n];
            let mut g = vec![0.0; n];
            coriolis(&s, &q, &qd, &mut b);
            gravity(&s, &q, &mut g);
            for i in 0..n {
                let mq: f64 = (0..n).map(|j| m[i * n + j] * qdd[j]).sum();
                let want = mq + b[i] + g[i];
                assert!((tau[i] - want).abs() < 1e-12 * want.abs().max(1.0));
            }
        }
    }

    /// T = 1/2 qd^T M qd at random qd, and each M_ij by polarisation of T.
    #[test]
    fn mass_matrix_matches_kinetic_energy() {
        let mut rng = Rng(11);
        for n in 1..=5 {
            let links = random_links(&mut rng, n);
            let s = spec(&links, &[], G);
            for _ in 0..10 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -3.0, 3.0);
                let m = mat(&s, &q);
                let quad: f64 = (0..n)
                    .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
                    .sum();
                let t = kinetic_energy(&s, &q, &qd);
                assert!(rel_err(t, 0.5 * quad, t) < 1e-13, "T {t} vs {}", 0.5 * quad);
                let scale = m.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
                for i in 0..n {
                    for j in 0..n {
                        let mut e = vec![0.0; n];
                        e[i] += 1.0;
                        e[j] += 1.0;
                        let mut ei = vec![0.0; n];
                        ei[i] = 1.0;
                        let mut ej = vec![0.0; n];
                        ej[j] = 1.0;
                        let tij = kinetic_energy(&s, &q, &e);
                        let mij = if i == j {
                            2.0 * kinetic_energy(&s, &q, &ei)
                        } else {
                            tij - kinetic_energy(&s, &q, &ei) - kinetic_energy(&s, &q, &ej)
                        };
                        assert!(rel_err(mij, m[i * n + j], scale) < 1e-13);
                    }
                }
            }
        }
    }

    /// g = dV/dq by central differences of the potential energy.
    #[test]
    fn gravity_is_gradient_of_potential() {
        let mut rng = Rng(5);
        let n = 4;
        let links = random_links(&mut rng, n);
        let s = spec(&links, &[], G);
        let h = 1e-5;
        for _ in 0..10 {
            let q = rng.vec(n, -3.2, 3.2);
            let mut g = vec![0.0; n];
            gravity(&s, &q, &mut g);
            let scale = g.iter().fold(1e-3_f64, |a, x| a.max(x.abs()));
            for i in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[i] += h;
                qm[i] -= h;
                let fd = (potential_energy(&s, &qp) - potential_energy(&s, &qm)) / (2.0 * h);
                assert!(rel_err(fd, g[i], scale) < 1e-8, "g {} vs {fd}", g[i]);
            }
        }
    }

    /// Power balance: along q(t) = q0 + qd0 t + qdd0 t^2 / 2, dT/dt at t = 0 (central
    /// differences) equals qd . (tau - g).
    #[test]
    fn kinetic_energy_rate_is_power() {
        let mut rng = Rng(13);
        for n in 1..=5 {
            let links = random_links(&mut rng, n);
            let s = spec(&links, &[], G);
            for _ in 0..5 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -3.0, 3.0);
                let qdd = rng.vec(n, -10.0, 10.0);
                let tau = inverse_dynamics_checked(&s, &q, &qd, &qdd).unwrap();
                let mut g = vec![0.0; n];
                gravity(&s, &q, &mut g);
                let power: f64 = (0..n).map(|i| qd[i] * (tau[i] - g[i])).sum();
                let t_at = |t: f64| {
                    let qt: Vec<f64> = (0..n)
                        .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                        .collect();
                    let qdt: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
                    kinetic_energy(&s, &qt, &qdt)
                };
                let h = 1e-5;
                let fd = (t_at(h) - t_at(-h)) / (2.0 * h);
                let scale = (0..n)
                    .map(|i| (qd[i] * tau[i]).abs() + (qd[i] * g[i]).abs())
                    .sum::<f64>();
                assert!(rel_err(fd, power, scale) < 1e-8, "dT/dt {fd} vs {power}");
            }
        }
    }

    /// b from the Christoffel symbols of numerical derivatives of M.
    #[test]
    fn coriolis_matches_christoffel_symbols() {
        let mut rng = Rng(17);
        for n in 2..=4 {
            let links = random_links(&mut rng, n);
            let s = spec(&links, &[], G);
            let h = 1e-5;
            for _ in 0..5 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -3.0, 3.0);
                // dm[k][i*n+j] = dM_ij / dq_k
                let dm: Vec<Vec<f64>> = (0..n)
                    .map(|k| {
                        let mut qp = q.clone();
                        let mut qm = q.clone();
                        qp[k] += h;
                        qm[k] -= h;
                        let (mp, mm) = (mat(&s, &qp), mat(&s, &qm));
                        mp.iter()
                            .zip(&mm)
                            .map(|(a, b)| (a - b) / (2.0 * h))
                            .collect()
                    })
                    .collect();
                let mut b = vec![0.0; n];
                coriolis(&s, &q, &qd, &mut b);
                let mut scale = 1e-6_f64;
                for i in 0..n {
                    let mut bi = 0.0;
                    for j in 0..n {
                        for k in 0..n {
                            let c = 0.5 * (dm[k][i * n + j] + dm[j][i * n + k] - dm[i][j * n + k]);
                            bi += c * qd[j] * qd[k];
                            scale = scale.max((c * qd[j] * qd[k]).abs());
                        }
                    }
                    assert!(rel_err(bi, b[i], scale) < 1e-6, "b {} vs {bi}", b[i]);
                }
            }
        }
    }

    /// A flat arm: links `n-p ..= n` balanced so that the centre of mass of links `j..=n` is on
    /// joint `j` for `j >= n-p`. Link `n-p` and the last link are balanced by counterweights,
    /// intermediate tail links by com = 0 plus a counterweight.
    fn flat_links(rng: &mut Rng, n: usize, p: usize) -> Vec<Link> {
        let mut links = random_links(rng, n);
        // 0-based index of link n-p; link 1 (index 0) is left unbalanced, as the paper allows.
        let first_balanced = (n - p).saturating_sub(1);
        let mut distal = 0.0;
        for k in (0..n).rev() {
            if k >= first_balanced && k > 0 {
                // S_k = m aG - mc ac + D a = 0  =>  mc = (m aG + D a) / ac
                let l = &mut links[k];
                l.com = rng.uniform(0.0, 0.5) * l.length;
                l.counterweight_distance = rng.uniform(0.03, 0.15);
                l.counterweight_mass =
                    (l.mass * l.com + distal * l.length) / l.counterweight_distance;
            }
            distal += links[k].mass + links[k].counterweight_mass;
        }
        links
    }

    /// Static moment about joint k of links k..n (test-only; the module never uses it).
    fn static_moment(links: &[Link], k: usize) -> f64 {
        let d: f64 = links[k + 1..]
            .iter()
            .map(|l| l.mass + l.counterweight_mass)
            .sum();
        let l = &links[k];
        l.mass * l.com - l.counterweight_mass * l.counterweight_distance + d * l.length
    }

    /// Inertia of link k about joint k with the distal mass at joint k+1 (test-only).
    fn lumped_inertia(links: &[Link], k: usize) -> f64 {
        let d: f64 = links[k + 1..]
            .iter()
            .map(|l| l.mass + l.counterweight_mass)
            .sum();
        let l = &links[k];
        l.inertia
            + l.mass * l.com * l.com
            + l.counterweight_mass * l.counterweight_distance * l.counterweight_distance
            + d * l.length * l.length
    }

    /// motor_torques against full inverse dynamics at states consistent with a tail motion:
    /// any q, qd, qdd of all joints; the passive joint torques are whatever the full inverse
    /// dynamics says (a spring/damper law would fix them, but the recursion does not care).
    #[test]
    fn motor_torques_match_full_inverse_dynamics() {
        let mut rng = Rng(19);
        let pj = PassiveJoint::new(2.0, 0.1);
        for &(n, p, grav) in &[
            (3, 1, G),
            (3, 1, 0.0),
            (2, 1, G),
            (2, 1, 0.0),
            (4, 2, G),
            (4, 1, G),
            (3, 0, G),
            (1, 0, G),
            (1, 1, G),
        ] {
            let links = flat_links(&mut rng, n, p);
            let passive = vec![pj; p];
            let s = spec(&links, &passive, grav);
            let m = n - p;
            for k in (m.max(1) - 1)..n {
                if k > 0 {
                    assert!(static_moment(&links, k).abs() < 1e-12, "test arm not flat");
                }
            }
            let robot = ReferenceRobot::new(&s).unwrap();
            for _ in 0..10 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -3.0, 3.0);
                let qdd = rng.vec(n, -10.0, 10.0);
                let full = inverse_dynamics_checked(&s, &q, &qd, &qdd).unwrap();
                if m == 0 {
                    let mut tau = [7.0];
                    robot.motor_torques(&[], 1.0, 0.0, &mut tau);
                    assert_eq!(tau[0], 7.0, "no motors: nothing written");
                    continue;
                }
                let proximal: Vec<[f64; 3]> = (0..m - 1).map(|i| [q[i], qd[i], qdd[i]]).collect();
                let th: f64 = q[..m].iter().sum();
                let thdd: f64 = qdd[..m].iter().sum();
                let tau_next = if m < n { full[m] } else { 0.0 };
                let tail_torque = lumped_inertia(&links, m - 1) * thdd + tau_next;
                let mut tau = vec![0.0; m];
                robot.motor_torques(&proximal, tail_torque, th, &mut tau);
                let scale = full.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
                for i in 0..m {
                    assert!(
                        rel_err(tau[i], full[i], scale) < 1e-12,
                        "n={n} p={p} g={grav} joint {}: {} vs {}",
                        i + 1,
                        tau[i],
                        full[i]
                    );
                }
            }
        }
    }

    /// A genuine flat motion of a 3-link arm with p = 1 and an undamped spring: choose the flat
    /// outputs y1(t) = th_3 and y2(t) = q_1, reconstruct the tail from the passive row
    /// (`-k q3 = J3 y1''`, so `q3 = -(J3/k) y1''`), take `tail_torque = J2 th2'' + J3 y1''` as
    /// the torque law of physics.md would, and compare with the full inverse dynamics, which
    /// must also return the spring torque `-k q3` at the passive joint.
    #[test]
    fn motor_torques_along_a_flat_motion() {
        let mut rng = Rng(31);
        let k = 1.7;
        let pj = [PassiveJoint::new(k, 0.0)];
        for grav in [G, 0.0] {
            let links = flat_links(&mut rng, 3, 1);
            let s = spec(&links, &pj, grav);
            let robot = ReferenceRobot::try_from(&s).unwrap();
            let (j2, j3) = (lumped_inertia(&links, 1), lumped_inertia(&links, 2));
            let (a, w, b, c, nu) = (0.8, 2.3, 0.4, 0.6, 1.7);
            for i in 0..20 {
                let t = 0.05 * i as f64;
                // y1 = a sin(w t) + b t^2 and derivatives 0..=4
                let (sw, cw) = (w * t).sin_cos();
                let y1 = [
                    a * sw + b * t * t,
                    a * w * cw + 2.0 * b * t,
                    -a * w * w * sw + 2.0 * b,
                    -a * w.powi(3) * cw,
                    a * w.powi(4) * sw,
                ];
                let (sn, cn) = (nu * t).sin_cos();
                let y2 = [c * cn, -c * nu * sn, -c * nu * nu * cn];
                let q3 = [-j3 / k * y1[2], -j3 / k * y1[3], -j3 / k * y1[4]];
                let th2 = [y1[0] - q3[0], y1[1] - q3[1], y1[2] - q3[2]];
                let q = [y2[0], th2[0] - y2[0], q3[0]];
                let qd = [y2[1], th2[1] - y2[1], q3[1]];
                let qdd = [y2[2], th2[2] - y2[2], q3[2]];
                let full = inverse_dynamics_checked(&s, &q, &qd, &qdd).unwrap();
                let scale = full.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
                assert!(rel_err(full[2], -k * q3[0], scale) < 1e-12, "passive row");
                let tail_torque = j2 * th2[2] + j3 * y1[2];
                let mut tau = [0.0; 2];
                robot.motor_torques(&[y2], tail_torque, th2[0], &mut tau);
                for j in 0..2 {
                    assert!(
                        rel_err(tau[j], full[j], scale) < 1e-12,
                        "g={grav} t={t} joint {}: {} vs {}",
                        j + 1,
                        tau[j],
                        full[j]
                    );
                }
            }
        }
    }

    /// Balanced tail: the proximal rows do not depend on the tail angles (any passive q).
    #[test]
    fn balanced_tail_decouples() {
        let mut rng = Rng(23);
        let links = flat_links(&mut rng, 4, 2);
        let s = spec(&links, &[], G);
        let q = rng.vec(4, -3.0, 3.0);
        let qd = rng.vec(4, -3.0, 3.0);
        let mut g0 = vec![0.0; 4];
        gravity(&s, &q, &mut g0);
        // The balanced tail (links 2..4) feels no gravity and exerts none on joint 2 and beyond.
        for gi in &g0[1..] {
            assert!(gi.abs() < 1e-12);
        }
        let m0 = mat(&s, &q);
        let mut b0 = vec![0.0; 4];
        coriolis(&s, &q, &qd, &mut b0);
        let mut q2 = q.clone();
        q2[2] += 0.7;
        q2[3] -= 1.1;
        let m2 = mat(&s, &q2);
        // Columns and rows of the last p+1 = 3 joints are constant in relative coordinates.
        for i in 0..4 {
            for j in 0..4 {
                if i >= 1 || j >= 1 {
                    assert!((m0[i * 4 + j] - m2[i * 4 + j]).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn elastic_energy_uses_last_joints() {
        let links = [link(1.0, 0.1, 1.0, 0.5, 0.0, 0.0); 3];
        let passive = [PassiveJoint::new(2.0, 0.0), PassiveJoint::new(4.0, 0.0)];
        let s = spec(&links, &passive, G);
        let e = elastic_energy(&s, &[10.0, 0.5, -0.25]);
        assert!((e - (0.5 * 2.0 * 0.25 + 0.5 * 4.0 * 0.0625)).abs() < 1e-15);
        // Short q reads as zero; never panics.
        assert_eq!(elastic_energy(&s, &[1.0]), 0.0);
    }

    #[test]
    fn joint_positions_end_at_tip() {
        let mut rng = Rng(29);
        let links = random_links(&mut rng, 3);
        let s = spec(&links, &[], G);
        let q = rng.vec(3, -3.0, 3.0);
        let p = joint_positions(&s, &q);
        assert_eq!(p.len(), 4);
        assert_eq!(p[0], [0.0, 0.0]);
        assert_eq!(p[3], tip(&s, &q));
        let d = ((p[2][0] - p[1][0]).powi(2) + (p[2][1] - p[1][1]).powi(2)).sqrt();
        assert!((d - links[1].length).abs() < 1e-14);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let good = link(1.0, 0.1, 1.0, 0.5, 0.0, 0.0);
        let pj = PassiveJoint::new(1.0, 0.0);
        assert_eq!(
            ReferenceRobot::new(&spec(&[], &[], G)),
            Err(ReferenceError::NoLinks)
        );
        assert!(matches!(
            ReferenceRobot::new(&spec(&[good], &[pj, pj], G)),
            Err(ReferenceError::TooManyPassive {
                passive: 2,
                links: 1
            })
        ));
        let mut bad = good;
        bad.mass = -1.0;
        let e = ReferenceRobot::new(&spec(&[good, bad], &[], G)).unwrap_err();
        assert!(matches!(e, ReferenceError::Param(_)));
        assert_eq!(e.to_string(), "link 2 mass: must be > 0 kg (got -1)");
        bad = good;
        bad.inertia = f64::NAN;
        assert!(matches!(
            validate(&spec(&[bad], &[], G)),
            Err(ReferenceError::Param(_))
        ));
        let neg_k = PassiveJoint::new(-1.0, 0.0);
        let e = validate(&spec(&[good, good], &[neg_k], G)).unwrap_err();
        assert!(e.to_string().contains("joint 2 stiffness"), "{e}");
        assert!(matches!(
            validate(&spec(&[good], &[], f64::INFINITY)),
            Err(ReferenceError::Param(_))
        ));
        let two = [good, good];
        let s = spec(&two, &[], G);
        assert_eq!(
            inverse_dynamics_checked(&s, &[0.0], &[0.0, 0.0], &[0.0, 0.0]),
            Err(ReferenceError::Length(WrongLength {
                what: "q",
                expected: 2,
                found: 1,
            }))
        );
        // Unchecked functions with wrong lengths: no panic, missing inputs read as zero.
        let mut tau = [0.0; 1];
        inverse_dynamics(&s, &[], &[1.0, 2.0, 3.0], &[], &mut tau);
        let mut m = [0.0; 3];
        mass_matrix(&s, &[0.1], &mut m);
        let mut big = [0.0; 9];
        mass_matrix(&s, &[0.1, 0.0, 5.0], &mut big);
        assert_eq!(&m[..], &big[..3]);
        let empty = spec(&[], &[], G);
        assert_eq!(tip(&empty, &[1.0]), [0.0, 0.0]);
        assert_eq!(kinetic_energy(&empty, &[], &[]), 0.0);
        let r = ReferenceRobot::new(&spec(&[good, good], &[pj], G)).unwrap();
        let mut t = [0.0; 0];
        r.motor_torques(&[], 0.0, 0.0, &mut t);
        let mut t = [0.0; 5];
        r.motor_torques(&[[1.0; 3]; 4], 2.0, 0.0, &mut t);
        assert_eq!(&t[1..], &[0.0; 4]);
    }
}
