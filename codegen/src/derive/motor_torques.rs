//! The motor torques from the tip inward (the paper's Newton-Euler recursion, eqs. 6 and 15):
//! `tau_m0 = T_m0 + g S_m0 cos(th_m0)` from any torque law's tail torque `T_m0`, then
//! `tau_k = tau_(k+1) + row_k` over the proximal rows `k < m0`, which do not involve the tail.

use super::dynamics::Joints;
use super::names::Derived;
use super::symbols::Symbols;
use super::{Arg, Form, Function, Shape, sum2};
use crate::expr::{Graph, Id};
use crate::model::Robot;

/// The proximal rows and the recursion's inputs.
pub(crate) struct Recursion {
    /// 0-based index of the last motor's link: the tail is links `m0..n`.
    m0: usize,
    /// Row `k < m0` of the absolute-angle equations.
    rows: Vec<Id>,
    /// `g S_m0` (zero unless link `m0` is link 1 and unbalanced in a vertical plane).
    gs_m0: Id,
    zero: Id,
    /// How the rows are written, for the doc comment.
    doc: String,
    /// The argument `proximal: &[[f64; 3]; m0]`.
    pub proximal: Arg,
}

impl Recursion {
    /// The proximal rows of `robot`.
    pub(crate) fn new(g: &mut Graph, robot: &Robot, syms: &Symbols, v: &Joints) -> Self {
        let m0 = robot.motors() - 1;
        let rows = match syms.form {
            Form::Recursive => super::recursive_form::rows(g, syms, v, m0, true),
            Form::Closed => Self::closed_rows(g, syms, v, m0),
        };
        let vars: Vec<Id> = (0..m0).flat_map(|k| [v.q[k], v.qd[k], v.qdd[k]]).collect();
        let doc = if m0 == 0 {
            "none: every motor but the last drives a proximal joint, and this arm has one motor"
                .to_string()
        } else {
            format!(
                "`[q, qd, qdd]` of joints 1..={m0}: the flat outputs y_2..=y_{} and their first two derivatives",
                m0 + 1
            )
        };
        let form_doc = match syms.form {
            Form::Recursive => super::recursive_form::torques_doc(),
            Form::Closed => "Each row is the closed form `sum_j h_kj (cos(th_k - th_j) thdd_j + \
                             sin(th_k - th_j) thd_j^2) + g S_k cos th_k`."
                .to_string(),
        };
        Recursion {
            m0,
            rows,
            gs_m0: syms.gs[m0],
            zero: syms.zero,
            doc: format!("{form_doc}\n\n{}", syms.form.note()),
            proximal: Arg {
                name: "proximal".into(),
                shape: Shape::Matrix(m0, 3),
                vars,
                doc,
            },
        }
    }

    /// The closed form's rows `k < m0`, one term per coupled pair.
    fn closed_rows(g: &mut Graph, syms: &Symbols, v: &Joints, m0: usize) -> Vec<Id> {
        (0..m0)
            .map(|k| {
                let mut terms = vec![g.mul(&[syms.j[k], v.wd[k]])];
                for l in 0..m0 {
                    if l != k && syms.h[k][l] != syms.zero {
                        let c = v.cos_kl(g, k, l);
                        terms.push(g.mul(&[syms.h[k][l], c, v.wd[l]]));
                        let s = v.sin_kl(g, k, l);
                        terms.push(g.mul(&[syms.h[k][l], s, v.w[l], v.w[l]]));
                    }
                }
                if syms.gs[k] != syms.zero {
                    let c = g.cos(v.th[k]);
                    terms.push(g.mul(&[syms.gs[k], c]));
                }
                g.add(&terms)
            })
            .collect()
    }

    /// Whether gravity loads the last motor through the tail angle.
    pub(crate) fn needs_tail_angle(&self) -> bool {
        self.gs_m0 != self.zero
    }

    /// `g S_m0 cos(th_m0)`, the gravity that the last motor carries on top of the tail torque
    /// (zero unless link `m0` is link 1 and unbalanced in a vertical plane).
    pub(crate) fn tail_gravity(&self, g: &mut Graph, tail_angle: Id) -> Id {
        if self.needs_tail_angle() {
            let c = g.cos(tail_angle);
            g.mul(&[self.gs_m0, c])
        } else {
            self.zero
        }
    }

    /// `tau_1 ..= tau_(m0+1)` for the tail torque `tail` and tail angle `tail_angle`.
    pub(crate) fn torques(&self, g: &mut Graph, tail: Id, tail_angle: Id) -> Vec<Id> {
        let m0 = self.m0;
        let grav = self.tail_gravity(g, tail_angle);
        let mut out = vec![self.zero; m0 + 1];
        out[m0] = g.add(&[tail, grav]);
        g.name_hint(out[m0], &format!("tau{}", m0 + 1));
        for k in (0..m0).rev() {
            out[k] = sum2(g, self.rows[k], out[k + 1]);
            g.name_hint(out[k], &format!("tau{}", k + 1));
        }
        out
    }

    /// `proximal_torques(proximal, tail_torque, tail_angle)`: the recursion for any law.
    pub(crate) fn function(&self, g: &mut Graph) -> Function {
        let m0 = self.m0;
        let tail_torque = g.var("tail_torque");
        let tail_angle = g.var("tail_angle");
        let outputs = self.torques(g, tail_torque, tail_angle);
        Function {
            name: Derived::ProximalTorques.name(),
            doc: format!(
                "{1} by the recursion from the tip (paper eqs. 6, 15), given \
                 the torque that motor {0} passes to the balanced tail (`tail_torque`, from any torque \
                 law) and the tail's absolute angle `th_{0}` (`tail_angle`, used only by gravity on an \
                 unbalanced link 1). {2}",
                m0 + 1,
                capitalised(&super::motor_torques_text(m0 + 1)),
                self.doc
            ),
            args: vec![
                self.proximal.clone(),
                Arg {
                    name: "tail_torque".into(),
                    shape: Shape::Scalar,
                    vars: vec![tail_torque],
                    doc: "N m".into(),
                },
                Arg {
                    name: "tail_angle".into(),
                    shape: Shape::Scalar,
                    vars: vec![tail_angle],
                    doc: "rad".into(),
                },
            ],
            result: Shape::Vector(m0 + 1),
            outputs,
            composed: None,
        }
    }

    /// 0-based index of the last motor's link.
    pub(crate) fn m0(&self) -> usize {
        self.m0
    }
}

/// `text` with its first letter in upper case, to open a sentence.
fn capitalised(text: &str) -> String {
    let mut cs = text.chars();
    cs.next()
        .map(|c| c.to_uppercase().chain(cs).collect())
        .unwrap_or_default()
}
