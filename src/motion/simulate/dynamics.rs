//! Forward dynamics: `M qdd = tau - b - g - K q - C qd`, solved by Cholesky.

use std::ops::Range;

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::error::{MassMatrixProblem, SimError, check_len};
use crate::FlatRobot;

/// Evaluation workspace for `M qdd = tau - b - g - K q - C qd`.
pub(super) struct Dynamics<'r, R: FlatRobot + ?Sized> {
    pub(super) robot: &'r R,
    pub(super) n: usize,
    pub(super) motors: usize,
    /// Stiffness per joint (0 for motor joints).
    pub(super) k: Vec<f64>,
    /// Damping per joint (0 for motor joints).
    pub(super) c: Vec<f64>,
    pub(super) m: Vec<f64>,
    pub(super) b: Vec<f64>,
    /// Gravity vector of the last evaluation.
    pub(super) g: Vec<f64>,
    /// The passive joints with dry friction.
    pub(super) dry: Vec<DryJoint>,
}

/// A passive joint with dry friction, as the simulator sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct DryJoint {
    /// Its index among all joints (0-based).
    pub(super) joint: usize,
    /// Kinetic friction `F`, N m.
    pub(super) kinetic: f64,
    /// Static friction `F_s`, N m.
    pub(super) stiction: f64,
}

/// What a joint with dry friction is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Contact {
    /// Slipping in the direction of the sign (`+1` or `-1`): friction `-F sign`.
    Slip(f64),
    /// Stuck: `qd = 0` and `qdd = 0`, held by whatever friction torque that takes (up to `F_s`).
    Stuck,
}

impl<'r, R: FlatRobot + ?Sized> Dynamics<'r, R> {
    pub(super) fn new(robot: &'r R) -> Result<Self, SimError> {
        let spec = robot.spec();
        let (n, p) = (spec.dof(), spec.passive_count());
        if p > n {
            return Err(SimError::TooManyPassive {
                passive: p,
                joints: n,
            });
        }
        let mut k = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut dry = Vec::new();
        for (i, pj) in spec.passive.iter().enumerate() {
            k[n - p + i] = pj.stiffness;
            c[n - p + i] = pj.damping;
            if pj.has_friction() {
                dry.push(DryJoint {
                    joint: n - p + i,
                    kinetic: pj.coulomb,
                    stiction: pj.stiction.max(pj.coulomb),
                });
            }
        }
        Ok(Self {
            robot,
            n,
            motors: n - p,
            k,
            c,
            m: vec![0.0; n * n],
            b: vec![0.0; n],
            g: vec![0.0; n],
            dry,
        })
    }

    /// Evaluates `M`, `b` and `g` at `(q, qd)` and checks that `M` is finite and symmetric.
    fn evaluate(&mut self, q: &[f64], qd: &[f64]) -> Result<(), MassMatrixProblem> {
        let n = self.n;
        self.robot.mass_matrix(q, &mut self.m);
        self.robot.coriolis(q, qd, &mut self.b);
        self.robot.gravity(q, &mut self.g);
        let mut scale = 0.0_f64;
        for x in &self.m {
            if !x.is_finite() {
                return Err(MassMatrixProblem::NotFinite);
            }
            scale = scale.max(x.abs());
        }
        for row in 0..n {
            for col in row + 1..n {
                if (self.m[row * n + col] - self.m[col * n + row]).abs() > 1e-9 * scale {
                    return Err(MassMatrixProblem::NotSymmetric { row, col });
                }
            }
        }
        Ok(())
    }

    /// Cholesky factorisation of the diagonal block `rows x rows` of the last `M`, with every
    /// pivot required to be clearly positive.
    fn factor(&self, rows: Range<usize>) -> Result<Cholesky<f64, Dyn>, MassMatrixProblem> {
        let (n, first, size) = (self.n, rows.start, rows.len());
        let mat = DMatrix::from_fn(size, size, |r, c| self.m[(first + r) * n + first + c]);
        let chol = Cholesky::new(mat).ok_or(MassMatrixProblem::NotPositiveDefinite)?;
        let l = chol.l_dirty();
        for j in 0..size {
            let pivot = l[(j, j)];
            if pivot.is_nan() || pivot * pivot <= 1e-12 * self.m[(first + j) * (n + 1)] {
                return Err(MassMatrixProblem::NotPositiveDefinite);
            }
        }
        Ok(chol)
    }

    /// Generalised force on joint `i` from gravity, Coriolis, spring and damper, moved to the
    /// right-hand side: `-b_i - g_i - k_i q_i - c_i qd_i`.
    fn passive_force(&self, i: usize, q: &[f64], qd: &[f64]) -> f64 {
        -self.b[i] - self.g[i] - self.k[i] * q[i] - self.c[i] * qd[i]
    }

    /// Accelerations into `qdd`; leaves `g(q)` in `self.g`. Slices must have the right lengths.
    pub(super) fn accel(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), MassMatrixProblem> {
        self.evaluate(q, qd)?;
        let chol = self.factor(0..self.n)?;
        let mut rhs = DVector::from_fn(self.n, |i, _| {
            let t = if i < self.motors { tau[i] } else { 0.0 };
            t + self.passive_force(i, q, qd)
        });
        chol.solve_mut(&mut rhs);
        qdd.copy_from_slice(rhs.as_slice());
        Ok(())
    }

    /// Hybrid dynamics: with the motor accelerations in `qdd[..n-p]`, the passive ones into
    /// `qdd[n-p..]` and the motor torques that realise them into `tau`; leaves `g(q)` in
    /// `self.g`. Slices must have the right lengths.
    pub(super) fn accel_prescribed(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
        tau: &mut [f64],
    ) -> Result<(), MassMatrixProblem> {
        self.evaluate(q, qd)?;
        let (n, m) = (self.n, self.motors);
        let row = |i: usize| &self.m[i * n..(i + 1) * n];
        if m < n {
            // M_pp qdd_p = -b_p - g_p - K q_p - C qd_p - M_pm qdd_m
            let chol = self.factor(m..n)?;
            let mut rhs = DVector::from_fn(n - m, |r, _| {
                let i = m + r;
                let coupling: f64 = row(i)[..m].iter().zip(&qdd[..m]).map(|(a, b)| a * b).sum();
                self.passive_force(i, q, qd) - coupling
            });
            chol.solve_mut(&mut rhs);
            qdd[m..].copy_from_slice(rhs.as_slice());
        }
        // tau_m = M_mm qdd_m + M_mp qdd_p + b_m + g_m
        for (i, t) in tau.iter_mut().enumerate().take(m) {
            let inertial: f64 = row(i).iter().zip(&*qdd).map(|(a, b)| a * b).sum();
            *t = inertial + self.b[i] + self.g[i];
        }
        Ok(())
    }

    /// The accelerations of the joints `first..n` from their rows of the model, `M_bb qdd_b =
    /// rhs`, with the dry friction of `contacts` (one per [`Dynamics::dry`] joint): a slipping
    /// joint adds `-F sign` to its row; a stuck one has `qdd = 0`, and the torque that holds it,
    /// `(M_bb qdd_b - rhs)_j`, goes to `hold` (0 for the slipping ones). `M` is the last
    /// evaluation's. Returns `qdd_b`.
    fn solve_dry(
        &self,
        first: usize,
        mut rhs: Vec<f64>,
        contacts: &[Contact],
        hold: &mut [f64],
    ) -> Result<Vec<f64>, MassMatrixProblem> {
        let n = self.n;
        let mut stuck = vec![false; n - first];
        for (d, c) in self.dry.iter().zip(contacts) {
            match c {
                Contact::Slip(sign) => rhs[d.joint - first] -= d.kinetic * sign,
                Contact::Stuck => stuck[d.joint - first] = true,
            }
        }
        let free: Vec<usize> = (0..n - first).filter(|&i| !stuck[i]).collect();
        let mut qdd = vec![0.0; n - first];
        if !free.is_empty() {
            let mat = DMatrix::from_fn(free.len(), free.len(), |r, c| {
                self.m[(first + free[r]) * n + first + free[c]]
            });
            let chol = Cholesky::new(mat).ok_or(MassMatrixProblem::NotPositiveDefinite)?;
            let mut x = DVector::from_fn(free.len(), |r, _| rhs[free[r]]);
            chol.solve_mut(&mut x);
            for (r, &i) in free.iter().enumerate() {
                qdd[i] = x[r];
            }
        }
        for ((d, c), h) in self.dry.iter().zip(contacts).zip(hold.iter_mut()) {
            *h = match c {
                Contact::Slip(_) => 0.0,
                Contact::Stuck => {
                    let row = &self.m[d.joint * n + first..(d.joint + 1) * n];
                    let inertial: f64 = row.iter().zip(&qdd).map(|(a, b)| a * b).sum();
                    inertial - rhs[d.joint - first]
                }
            };
        }
        Ok(qdd)
    }

    /// [`Dynamics::accel`] with the dry friction of `contacts`; the torques holding the stuck
    /// joints into `hold` (see [`Dynamics::solve_dry`]).
    pub(super) fn accel_dry(
        &mut self,
        (q, qd, tau): (&[f64], &[f64], &[f64]),
        contacts: &[Contact],
        qdd: &mut [f64],
        hold: &mut [f64],
    ) -> Result<(), MassMatrixProblem> {
        self.evaluate(q, qd)?;
        self.factor(0..self.n)?;
        let rhs = (0..self.n)
            .map(|i| {
                let t = if i < self.motors { tau[i] } else { 0.0 };
                t + self.passive_force(i, q, qd)
            })
            .collect();
        qdd.copy_from_slice(&self.solve_dry(0, rhs, contacts, hold)?);
        Ok(())
    }

    /// [`Dynamics::accel_prescribed`] with the dry friction of `contacts`; the torques holding the
    /// stuck joints into `hold`.
    pub(super) fn accel_prescribed_dry(
        &mut self,
        (q, qd): (&[f64], &[f64]),
        contacts: &[Contact],
        (qdd, tau): (&mut [f64], &mut [f64]),
        hold: &mut [f64],
    ) -> Result<(), MassMatrixProblem> {
        self.evaluate(q, qd)?;
        let (n, m) = (self.n, self.motors);
        let row = |i: usize| &self.m[i * n..(i + 1) * n];
        if m < n {
            self.factor(m..n)?;
            let rhs = (m..n)
                .map(|i| {
                    let coupling: f64 = row(i)[..m].iter().zip(&qdd[..m]).map(|(a, b)| a * b).sum();
                    self.passive_force(i, q, qd) - coupling
                })
                .collect();
            let passive = self.solve_dry(m, rhs, contacts, hold)?;
            qdd[m..].copy_from_slice(&passive);
        }
        for (i, t) in tau.iter_mut().enumerate().take(m) {
            let inertial: f64 = row(i).iter().zip(&*qdd).map(|(a, b)| a * b).sum();
            *t = inertial + self.b[i] + self.g[i];
        }
        Ok(())
    }

    /// The power the dry friction of `contacts` dissipates at the joint velocities `qd`,
    /// `sum F |qd_j|` over the slipping joints.
    pub(super) fn friction_power(&self, qd: &[f64], contacts: &[Contact]) -> f64 {
        self.dry
            .iter()
            .zip(contacts)
            .map(|(d, c)| match c {
                Contact::Slip(sign) => d.kinetic * sign * qd[d.joint],
                Contact::Stuck => 0.0,
            })
            .sum()
    }
}

/// Joint accelerations `qdd` (length `n`) of `robot` at `(q, qd)` (length `n`) under the motor
/// torques `tau_motor` (length `n - p`), from `M qdd = tau - b - g - K q - C qd`.
pub fn forward_dynamics<R: FlatRobot + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    tau_motor: &[f64],
    qdd: &mut [f64],
) -> Result<(), SimError> {
    let mut model = Dynamics::new(robot)?;
    check_len("q", model.n, q.len())?;
    check_len("qd", model.n, qd.len())?;
    check_len("tau_motor", model.motors, tau_motor.len())?;
    check_len("qdd", model.n, qdd.len())?;
    model
        .accel(q, qd, tau_motor, qdd)
        .map_err(|problem| SimError::MassMatrix { t: None, problem })
}

/// Hybrid dynamics of a prescribed motor motion: given the joint state `(q, qd)` (length `n`)
/// and the motor accelerations in `qdd[..n-p]`, writes the passive accelerations into
/// `qdd[n-p..]` and the motor torques that realise the motion into `tau_motor` (length `n - p`).
///
/// With `M` partitioned into motor (`m`) and passive (`p`) blocks, the passive rows of the model
/// give `M_pp qdd_p = -b_p - g_p - K q_p - C qd_p - M_pm qdd_m`, solved by Cholesky of `M_pp`,
/// and the motor rows `tau_m = M_mm qdd_m + M_mp qdd_p + b_m + g_m`. `M` must be finite and
/// symmetric and `M_pp` positive definite ([`SimError::MassMatrix`]).
pub fn hybrid_dynamics<R: FlatRobot + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    qdd: &mut [f64],
    tau_motor: &mut [f64],
) -> Result<(), SimError> {
    let mut model = Dynamics::new(robot)?;
    check_len("q", model.n, q.len())?;
    check_len("qd", model.n, qd.len())?;
    check_len("qdd", model.n, qdd.len())?;
    check_len("tau_motor", model.motors, tau_motor.len())?;
    model
        .accel_prescribed(q, qd, qdd, tau_motor)
        .map_err(|problem| SimError::MassMatrix { t: None, problem })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::newton_euler;
    use crate::motion::simulate::test_util::{link, robot};
    use crate::motion::simulate::{ZeroTorque, simulate};
    use crate::{Link, PassiveJoint, Spec};

    /// A robot whose mass matrix is whatever the test says.
    struct Bad(Vec<f64>, Vec<Link>);
    impl FlatRobot for Bad {
        fn spec(&self) -> Spec<'_> {
            Spec {
                name: "bad",
                links: &self.1,
                passive: &[],
                gravity: 0.0,
                balance_tolerance: crate::DEFAULT_BALANCE_TOLERANCE,
            }
        }
        fn mass_matrix(&self, _q: &[f64], m: &mut [f64]) {
            m.copy_from_slice(&self.0);
        }
        fn coriolis(&self, _q: &[f64], _qd: &[f64], b: &mut [f64]) {
            b.fill(0.0);
        }
        fn gravity(&self, _q: &[f64], g: &mut [f64]) {
            g.fill(0.0);
        }
        fn tip(&self, _q: &[f64]) -> [f64; 2] {
            [0.0; 2]
        }
        fn motor_torques(&self, _p: &[[f64; 3]], _tt: f64, _ta: f64, _tau: &mut [f64]) {}
    }

    #[test]
    fn unusable_mass_matrix_is_an_error() {
        let links = vec![link(1.0, 0.1, 1.0, 0.5, 0.0, 0.0); 2];
        let cases = [
            (
                vec![1.0, 2.0, 2.0, 1.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 0.0, 0.0, 0.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 1.0, 1.0, 1.0],
                MassMatrixProblem::NotPositiveDefinite,
            ),
            (
                vec![1.0, 0.5, 0.0, 1.0],
                MassMatrixProblem::NotSymmetric { row: 0, col: 1 },
            ),
            (vec![f64::NAN, 0.0, 0.0, 1.0], MassMatrixProblem::NotFinite),
        ];
        for (m, problem) in cases {
            let bad = Bad(m, links.clone());
            let mut qdd = [0.0; 2];
            assert_eq!(
                forward_dynamics(&bad, &[0.0; 2], &[0.0; 2], &[0.0; 2], &mut qdd),
                Err(SimError::MassMatrix { t: None, problem })
            );
            let e = simulate(
                &bad,
                &ZeroTorque,
                &[0.0; 2],
                &[0.0; 2],
                1.0,
                &Default::default(),
            )
            .unwrap_err();
            assert_eq!(
                e,
                SimError::MassMatrix {
                    t: Some(0.0),
                    problem
                }
            );
            assert!(!e.to_string().is_empty());
        }
        let good = Bad(vec![2.0, 1.0, 1.0, 2.0], links);
        let mut qdd = [0.0; 2];
        forward_dynamics(&good, &[0.0; 2], &[0.0; 2], &[3.0, 0.0], &mut qdd).unwrap();
        assert!((qdd[0] - 2.0).abs() < 1e-15 && (qdd[1] + 1.0).abs() < 1e-15);
    }

    #[test]
    fn hybrid_dynamics_agrees_with_newton_euler() {
        let links = [
            link(1.2, 0.02, 0.4, 0.18, 0.0, 0.0),
            link(0.8, 0.01, 0.3, 0.12, 0.3, 0.05),
            link(0.4, 0.004, 0.2, 0.07, 0.1, 0.03),
        ];
        let (k, c) = ([3.0, 1.5], [0.02, 0.05]);
        let springs = [PassiveJoint::new(k[0], c[0]), PassiveJoint::new(k[1], c[1])];
        let (q, qd) = ([0.3, -0.7, 0.4], [1.1, -0.4, 2.0]);
        // p = 0, 1, 2: fully actuated, one and two passive joints.
        for p in 0..=2 {
            let r = robot(&links, &springs[..p], 9.81);
            let m = 3 - p;
            let mut qdd = [2.5, -1.5, 0.7];
            let mut tau = vec![0.0; m];
            hybrid_dynamics(&r, &q, &qd, &mut qdd, &mut tau).unwrap();
            assert_eq!(
                &qdd[..m],
                &[2.5, -1.5, 0.7][..m],
                "motor accelerations are inputs"
            );
            // Newton-Euler at the completed accelerations: the motor torques, and on each
            // passive joint exactly the spring and damper torque.
            let id = newton_euler::inverse_dynamics_checked(&r.spec(), &q, &qd, &qdd).unwrap();
            for i in 0..3 {
                let want = if i < m {
                    tau[i]
                } else {
                    -k[i - m] * q[i] - c[i - m] * qd[i]
                };
                assert!(
                    (id[i] - want).abs() < 1e-12 * (1.0 + want.abs()),
                    "p {p} joint {i}"
                );
            }
            // The forward dynamics under those torques gives the same accelerations.
            let mut back = [0.0; 3];
            forward_dynamics(&r, &q, &qd, &tau, &mut back).unwrap();
            for (a, b) in back.iter().zip(&qdd) {
                assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "p {p}");
            }
        }
        let r = robot(&links, &springs[..1], 9.81);
        let (mut qdd, mut tau) = ([0.0; 3], [0.0; 2]);
        assert!(matches!(
            hybrid_dynamics(&r, &q, &qd, &mut qdd, &mut tau[..1]),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "tau_motor",
                ..
            }))
        ));
        let bad = Bad(vec![1.0, 0.5, 0.0, 1.0], vec![links[0]; 2]);
        assert_eq!(
            hybrid_dynamics(&bad, &[0.0; 2], &[0.0; 2], &mut [0.0; 2], &mut [0.0; 2]),
            Err(SimError::MassMatrix {
                t: None,
                problem: MassMatrixProblem::NotSymmetric { row: 0, col: 1 }
            })
        );
    }
}
