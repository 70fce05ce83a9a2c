//! Robots and helpers shared by the simulator's unit tests.

use super::error::SimError;
use super::integrator::{IntegratorOptions, Stats, integrate};
use crate::model::newton_euler::ReferenceRobot;
use crate::{Link, PassiveJoint, Spec};

pub(super) fn link(mass: f64, inertia: f64, length: f64, com: f64, mc: f64, ac: f64) -> Link {
    Link {
        mass,
        inertia,
        length,
        com,
        counterweight_mass: mc,
        counterweight_distance: ac,
    }
}

pub(super) fn robot(links: &[Link], passive: &[PassiveJoint], gravity: f64) -> ReferenceRobot {
    ReferenceRobot::new(&Spec {
        name: "test",
        links,
        passive,
        gravity,
        balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
    })
    .unwrap()
}

pub(super) type Samples = Vec<(f64, Vec<f64>)>;

pub(super) fn run_ode(
    rhs: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    y0: &[f64],
    outputs: &[f64],
    breakpoints: &[f64],
    options: &IntegratorOptions,
) -> Result<(Samples, Stats), SimError> {
    let mut out = Vec::new();
    let stats = integrate(rhs, 0.0, y0, outputs, breakpoints, options, |t, y| {
        out.push((t, y.to_vec()))
    })?;
    Ok((out, stats))
}

/// Horizontal 2-link arm, link 2 balanced on its joint (com 0, no counterweight):
/// constant M = [[J1+J2, J2], [J2, J2]], b = g = 0, so the system is linear.
/// Returns the robot, J1, J2 and k.
pub(super) fn linear_arm(damping: f64) -> (ReferenceRobot, f64, f64, f64) {
    let (m1, i1, a1, ag1) = (0.4, 3e-3, 0.3, 0.12);
    let (m2, i2) = (0.15, 2e-3);
    let k = 0.8;
    let r = robot(
        &[
            link(m1, i1, a1, ag1, 0.0, 0.0),
            link(m2, i2, 0.2, 0.0, 0.0, 0.0),
        ],
        &[PassiveJoint::new(k, damping)],
        0.0,
    );
    let j1 = i1 + m1 * ag1 * ag1 + m2 * a1 * a1;
    let j2 = i2;
    (r, j1, j2, k)
}

/// [`linear_arm`] without viscous damping and with dry friction `F` (kinetic) and `F_s` (static)
/// at its passive joint. Returns the robot, the reduced inertia `mu = J1 J2 / (J1 + J2)` of the
/// joint's relative motion and `k`.
pub(super) fn coulomb_arm(kinetic: f64, stiction: f64) -> (ReferenceRobot, f64, f64) {
    let (_, j1, j2, k) = linear_arm(0.0);
    let (m1, i1, a1, ag1) = (0.4, 3e-3, 0.3, 0.12);
    let (m2, i2) = (0.15, 2e-3);
    let r = robot(
        &[
            link(m1, i1, a1, ag1, 0.0, 0.0),
            link(m2, i2, 0.2, 0.0, 0.0, 0.0),
        ],
        &[PassiveJoint::new(k, 0.0).with_friction(kinetic, stiction)],
        0.0,
    );
    (r, j1 * j2 / (j1 + j2), k)
}

/// Times where `x` crosses zero, from cubic Hermite interpolation between samples.
pub(super) fn zero_crossings(t: &[f64], x: &[f64], xd: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 0..t.len() - 1 {
        if x[i] == 0.0 || x[i].signum() == x[i + 1].signum() {
            continue;
        }
        let (t0, h) = (t[i], t[i + 1] - t[i]);
        let herm = |s: f64| {
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * x[i]
                + (s3 - 2.0 * s2 + s) * h * xd[i]
                + (-2.0 * s3 + 3.0 * s2) * x[i + 1]
                + (s3 - s2) * h * xd[i + 1]
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if herm(mid).signum() == x[i].signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out.push(t0 + 0.5 * (lo + hi) * h);
    }
    out
}
pub(super) fn three_link_vertical() -> ReferenceRobot {
    robot(
        &[
            link(1.2, 0.02, 0.4, 0.18, 0.0, 0.0),
            link(0.8, 0.01, 0.3, 0.12, 0.3, 0.05),
            link(0.4, 0.004, 0.2, 0.07, 0.1, 0.03),
        ],
        &[PassiveJoint::new(3.0, 0.02)],
        9.81,
    )
}

/// Rest-to-rest cubic motion of the motor joints from `start` to `end` over `[0, tf]`, then
/// held: `qdd` jumps at `tf` (its one breakpoint).
pub(super) struct Cubic {
    pub(super) start: Vec<f64>,
    pub(super) end: Vec<f64>,
    pub(super) tf: [f64; 1],
}

impl Cubic {
    pub(super) fn new(start: &[f64], end: &[f64], tf: f64) -> Self {
        Self {
            start: start.to_vec(),
            end: end.to_vec(),
            tf: [tf],
        }
    }

    /// `[q, qd, qdd]` of motor `j` at `t` (at `tf` itself: the end of the cubic piece).
    pub(super) fn joint(&self, j: usize, t: f64) -> [f64; 3] {
        let tf = self.tf[0];
        let d = self.end[j] - self.start[j];
        if t > tf {
            return [self.end[j], 0.0, 0.0];
        }
        let s = t.max(0.0) / tf;
        [
            self.start[j] + d * (3.0 * s * s - 2.0 * s * s * s),
            d * (6.0 * s - 6.0 * s * s) / tf,
            d * (6.0 - 12.0 * s) / (tf * tf),
        ]
    }
}

impl super::MotorReference for Cubic {
    fn motor_state(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for j in 0..self.start.len() {
            [q[j], qd[j], qdd[j]] = self.joint(j, t);
        }
    }

    fn breakpoints(&self) -> &[f64] {
        &self.tf
    }

    fn motors(&self) -> Option<usize> {
        Some(self.start.len())
    }
}

/// Classical fixed-step Runge-Kutta 4 from `t0` over `steps` steps of `h`: an integrator
/// independent of the one under test. Returns the state after every step (index 0: `y0`).
pub(super) fn rk4(
    f: impl Fn(f64, &[f64], &mut [f64]),
    t0: f64,
    y0: &[f64],
    h: f64,
    steps: usize,
) -> Vec<Vec<f64>> {
    let n = y0.len();
    let mut out = vec![y0.to_vec()];
    let mut y = y0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut tmp = vec![0.0; n];
    for i in 0..steps {
        let t = t0 + i as f64 * h;
        f(t, &y, &mut k1);
        tmp.iter_mut()
            .zip(&y)
            .zip(&k1)
            .for_each(|((x, y), k)| *x = y + 0.5 * h * k);
        f(t + 0.5 * h, &tmp, &mut k2);
        tmp.iter_mut()
            .zip(&y)
            .zip(&k2)
            .for_each(|((x, y), k)| *x = y + 0.5 * h * k);
        f(t + 0.5 * h, &tmp, &mut k3);
        tmp.iter_mut()
            .zip(&y)
            .zip(&k3)
            .for_each(|((x, y), k)| *x = y + h * k);
        f(t + h, &tmp, &mut k4);
        for j in 0..n {
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        out.push(y.clone());
    }
    out
}
