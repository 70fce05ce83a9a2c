//! The rigid-body dynamics in relative joint angles (paper eq. 1): the mass matrix, the Coriolis
//! and gravity vectors, the passive joints' spring and damper torques and the tip position.

use super::names::Derived;
use super::recursive_form;
use super::symbols::Symbols;
use super::{Arg, Form, Function, Shape, suffix_sums, sum2};
use crate::expr::{Graph, Id};
use crate::model::Robot;

/// The joint variables and their absolute-angle prefix sums.
pub(crate) struct Joints {
    /// `q_k`.
    pub q: Vec<Id>,
    /// `qd_k`.
    pub qd: Vec<Id>,
    /// `qdd_k`.
    pub qdd: Vec<Id>,
    /// `th_k = th_(k-1) + q_k`.
    pub th: Vec<Id>,
    /// `w_k = w_(k-1) + qd_k`.
    pub w: Vec<Id>,
    /// `wd_k = wd_(k-1) + qdd_k`.
    pub wd: Vec<Id>,
}

impl Joints {
    /// The variables `q1..`, `qd1..`, `qdd1..` of an `n`-joint arm, with the prefix sums bound
    /// as `th3`, `w3`, `wd3` where they are used twice.
    pub(crate) fn new(g: &mut Graph, n: usize) -> Self {
        let q: Vec<Id> = (0..n).map(|k| g.var(&format!("q{}", k + 1))).collect();
        let qd: Vec<Id> = (0..n).map(|k| g.var(&format!("qd{}", k + 1))).collect();
        let qdd: Vec<Id> = (0..n).map(|k| g.var(&format!("qdd{}", k + 1))).collect();
        let prefix = |g: &mut Graph, xs: &[Id], name: &str| -> Vec<Id> {
            let mut out: Vec<Id> = Vec::with_capacity(xs.len());
            for (k, &x) in xs.iter().enumerate() {
                let v = if k == 0 { x } else { g.chain(out[k - 1], x) };
                if k > 0 {
                    g.name_hint(v, &format!("{name}{}", k + 1));
                }
                out.push(v);
            }
            out
        };
        let th = prefix(g, &q, "th");
        let w = prefix(g, &qd, "w");
        let wd = prefix(g, &qdd, "wd");
        Joints {
            q,
            qd,
            qdd,
            th,
            w,
            wd,
        }
    }

    /// `th_l - th_k` for `k < l`: the relative angle `q_(k+1) + ... + q_l`.
    fn relative(&self, g: &mut Graph, k: usize, l: usize) -> Id {
        g.add(&self.q[k.min(l) + 1..=k.max(l)])
    }

    /// `cos(th_k - th_l)`, in the closed form: one call on the relative angle (`cos(q2)`, as the
    /// paper writes it).
    pub(crate) fn cos_kl(&self, g: &mut Graph, k: usize, l: usize) -> Id {
        let r = self.relative(g, k, l);
        g.cos(r)
    }

    /// `sin(th_k - th_l)`, on the relative angle.
    pub(crate) fn sin_kl(&self, g: &mut Graph, k: usize, l: usize) -> Id {
        let r = self.relative(g, k, l);
        let s = g.sin(r);
        if k > l { s } else { g.neg(s) }
    }

    /// The argument `q: &[f64; n]`.
    pub(crate) fn q_arg(&self) -> Arg {
        Arg {
            name: "q".into(),
            shape: Shape::Vector(self.q.len()),
            vars: self.q.clone(),
            doc: "joint angles, rad".into(),
        }
    }

    /// The argument `qd: &[f64; n]`.
    pub(crate) fn qd_arg(&self) -> Arg {
        Arg {
            name: "qd".into(),
            shape: Shape::Vector(self.qd.len()),
            vars: self.qd.clone(),
            doc: "joint velocities, rad/s".into(),
        }
    }
}

/// `M_ij = sum_{k >= i} sum_{l >= j} H_kl` through suffix sums, O(n^2): `R_kj = H_kj + R_k(j+1)`
/// along each row, then `M_ij = R_ij + M_(i+1)j` down each column, upper triangle only.
fn mass_matrix_closed(g: &mut Graph, syms: &Symbols, v: &Joints) -> Function {
    let n = v.q.len();
    let zero = syms.zero;
    let mut r = vec![vec![zero; n + 1]; n + 1];
    for k in (0..n).rev() {
        for jj in (0..n).rev() {
            let hkj = if k == jj || syms.h[k][jj] == zero {
                syms.h[k][jj]
            } else {
                let c = v.cos_kl(g, k, jj);
                g.mul(&[syms.h[k][jj], c])
            };
            r[k][jj] = sum2(g, hkj, r[k][jj + 1]);
        }
    }
    // M_(i+1)i = M_i(i+1) by symmetry, so M_ii = R_ii + M_i(i+1).
    let mut mm = vec![zero; n * n];
    for i in (0..n).rev() {
        for jj in (i..n).rev() {
            let below = if i + 1 == n {
                zero
            } else if jj == i {
                mm[i * n + i + 1]
            } else {
                mm[(i + 1) * n + jj]
            };
            let e = sum2(g, r[i][jj], below);
            mm[i * n + jj] = e;
            mm[jj * n + i] = e;
        }
    }
    Function {
        name: Derived::MassMatrix.name(),
        doc: format!(
            "Mass matrix `M(q)` in relative joint angles (paper eq. 1): `M = T^T H T` with \
             `H_kl = h_kl cos(th_k - th_l)`, so `M_ij = sum_{{k >= i, l >= j}} H_kl`. Symmetric; its \
             last p+1 rows and columns are constant (paper eq. 2).\n\n{}",
            syms.form.describe(&syms.pairs)
        ),
        args: vec![v.q_arg()],
        result: Shape::Matrix(n, n),
        outputs: mm,
        composed: None,
    }
}

fn coriolis_closed(g: &mut Graph, syms: &Symbols, v: &Joints) -> Function {
    let n = v.q.len();
    let rows: Vec<Id> = (0..n)
        .map(|k| {
            let terms: Vec<Id> = (0..n)
                .filter(|&l| l != k && syms.h[k][l] != syms.zero)
                .map(|l| {
                    let s = v.sin_kl(g, k, l);
                    g.mul(&[syms.h[k][l], s, v.w[l], v.w[l]])
                })
                .collect();
            g.add(&terms)
        })
        .collect();
    Function {
        name: Derived::Coriolis.name(),
        doc: format!(
            "Coriolis and centrifugal vector `b(q, qd)` in relative joint angles (paper eq. 1): \
             `b_i = sum_{{k >= i}} sum_l h_kl sin(th_k - th_l) thd_l^2`; zero in the balanced tail.\n\n{}",
            syms.form.note()
        ),
        args: vec![v.q_arg(), v.qd_arg()],
        result: Shape::Vector(n),
        outputs: suffix_sums(g, &rows),
        composed: None,
    }
}

fn gravity(g: &mut Graph, syms: &Symbols, v: &Joints) -> Function {
    let n = v.q.len();
    let rows: Vec<Id> = (0..n)
        .map(|k| {
            if syms.gs[k] == syms.zero {
                syms.zero
            } else {
                let c = g.cos(v.th[k]);
                g.mul(&[syms.gs[k], c])
            }
        })
        .collect();
    Function {
        name: Derived::Gravity.name(),
        doc: "Gravity vector `g(q)` in relative joint angles (paper eq. 1): `g_i = sum_{k >= i} g S_k \
              cos(th_k)`, gravity along -y; zero in a horizontal plane and in the balanced tail."
            .into(),
        args: vec![v.q_arg()],
        result: Shape::Vector(n),
        outputs: suffix_sums(g, &rows),
        composed: None,
    }
}

fn passive_torques(g: &mut Graph, robot: &Robot, syms: &Symbols, v: &Joints) -> Function {
    let outputs = (0..robot.passive_count())
        .map(|i| {
            let j = robot.passive_joint(i) - 1;
            let ks = g.mul(&[syms.stiffness[i], v.q[j]]);
            let spring = g.neg(ks);
            match syms.damping[i] {
                Some(c) => {
                    let cd = g.mul(&[c, v.qd[j]]);
                    g.sub(spring, cd)
                }
                None => spring,
            }
        })
        .collect();
    Function {
        name: Derived::PassiveTorques.name(),
        doc: "Torques of the passive joints' springs and dampers on their links, \
              `tau_j = -k_j q_j - c_j qd_j` (paper eq. 1's `-K q - C qd`), N m."
            .into(),
        args: vec![v.q_arg(), v.qd_arg()],
        result: Shape::Vector(robot.passive_count()),
        outputs,
        composed: None,
    }
}

fn tip(g: &mut Graph, syms: &Symbols, v: &Joints) -> Function {
    let n = v.q.len();
    let xs: Vec<Id> = (0..n)
        .map(|k| {
            let c = g.cos(v.th[k]);
            g.mul(&[syms.a[k], c])
        })
        .collect();
    let ys: Vec<Id> = (0..n)
        .map(|k| {
            let s = g.sin(v.th[k]);
            g.mul(&[syms.a[k], s])
        })
        .collect();
    Function {
        name: Derived::Tip.name(),
        doc: "End-effector position `[x, y]` (tip of the last link) in the base frame, m: \
              `x = sum_k a_k cos(th_k)`, `y = sum_k a_k sin(th_k)`."
            .into(),
        args: vec![v.q_arg()],
        result: Shape::Vector(2),
        outputs: vec![g.add(&xs), g.add(&ys)],
        composed: None,
    }
}

/// `mass_matrix`, `coriolis`, `gravity`, `passive_torques` and `tip`, in emission order.
pub(crate) fn functions(g: &mut Graph, robot: &Robot, syms: &Symbols, v: &Joints) -> Vec<Function> {
    if syms.form == Form::Recursive {
        recursive_form::name_trig(g, v);
    }
    let (mass_matrix, coriolis) = match syms.form {
        Form::Closed => (mass_matrix_closed(g, syms, v), coriolis_closed(g, syms, v)),
        Form::Recursive => (
            recursive_form::mass_matrix(g, robot, syms, v),
            recursive_form::coriolis(g, robot, syms, v),
        ),
    };
    vec![
        mass_matrix,
        coriolis,
        gravity(g, syms, v),
        passive_torques(g, robot, syms, v),
        tip(g, syms, v),
    ]
}
