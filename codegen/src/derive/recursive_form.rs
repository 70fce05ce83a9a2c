//! The recursive form ([`Form::Recursive`](super::Form)): the mass matrix, the Coriolis vector and
//! the proximal rows of the motor-torque recursion as unrolled recursions over the links, for arms
//! whose closed form would have more coupled pairs than coupled links.
//!
//! They compute exactly docs/physics.md's model (the lumped `J_k`, `a_k`, model `S_k`, the balanced
//! tail's static moments exactly 0). With `e_k = (cos th_k, sin th_k)`, `e_k' = (-sin th_k, cos
//! th_k)` and `u_j = thdd_j e_j' - thd_j^2 e_j` (the acceleration of `e_j`), `e_k'·u_j = cos(th_k -
//! th_j) thdd_j + sin(th_k - th_j) thd_j^2`, so row k, `sum_j h_kj (cos(th_k - th_j) thdd_j +
//! sin(th_k - th_j) thd_j^2)` with `h_kk = J_k` and `h_kj = a_j S_k` (j < k), `a_k S_j` (j > k), is
//!
//! ```text
//! row_k = J_k thdd_k + S_k e_k'·p_k'' + a_k e_k'·f_(k+1)
//! p_(k+1)'' = p_k'' + a_k u_k      (the acceleration of joint k+1, from the base out)
//! f_k = f_(k+1) + S_k u_k          (from the tip in; zero over the balanced tail)
//! ```
//!
//! O(1) work per link: one `sin_cos` and a few products. The mass matrix uses the composite
//! inertias of the distal links (the CRBA): with the joint positions `p_(k+1) = p_k + a_k e_k`
//! and the first moments `v_k = v_(k+1) + S_k e_k`,
//! `M_ik = sum_(l >= i, m >= k) h_lm cos(th_l - th_m) = M_kk + (p_k - p_i)·v_k` for i <= k and
//! `M_kk = M_(k+1)(k+1) + J_k + 2 a_k e_k·v_(k+1)`: O(1) work per entry.

use super::dynamics::Joints;
use super::names::Derived;
use super::symbols::Symbols;
use super::{Function, Shape, suffix_sums, sum2};
use crate::expr::{Graph, Id, SymmetricFill};
use crate::model::Robot;

/// A planar vector of graph nodes.
type Vec2 = [Id; 2];

/// Names the sines and cosines of every absolute angle `c5`, `s5` (1-based link numbers), so
/// that every function of a recursive robot reads the same.
pub(crate) fn name_trig(g: &mut Graph, v: &Joints) {
    for (k, &th) in v.th.iter().enumerate() {
        let (c, s) = (g.cos(th), g.sin(th));
        g.name_hint(c, &format!("c{}", k + 1));
        g.name_hint(s, &format!("s{}", k + 1));
    }
}

/// `(e_k, e_k')`: `(cos th_k, sin th_k)` and `(-sin th_k, cos th_k)`.
fn unit(g: &mut Graph, v: &Joints, k: usize) -> (Vec2, Vec2) {
    let (c, s) = (g.cos(v.th[k]), g.sin(v.th[k]));
    let ns = g.neg(s);
    ([c, s], [ns, c])
}

/// `x·y`.
fn dot(g: &mut Graph, x: Vec2, y: Vec2) -> Id {
    let a = g.mul(&[x[0], y[0]]);
    let b = g.mul(&[x[1], y[1]]);
    g.add(&[a, b])
}

/// `c x` for a scalar `c`.
fn scale(g: &mut Graph, c: Id, x: Vec2) -> Vec2 {
    [g.mul(&[c, x[0]]), g.mul(&[c, x[1]])]
}

/// `x + y`, kept as a recursion step (each partial sum computed once).
fn step(g: &mut Graph, x: Vec2, y: Vec2) -> Vec2 {
    [g.chain(x[0], y[0]), g.chain(x[1], y[1])]
}

fn hint(g: &mut Graph, x: Vec2, name: &str, k: usize) {
    g.name_hint(x[0], &format!("{name}x{}", k + 1));
    g.name_hint(x[1], &format!("{name}y{}", k + 1));
}

/// Rows `k < m0` of the equations of motion in absolute angles: with `accelerations`, the full
/// rows with `J_k thdd_k` and gravity (the motor-torque recursion); without, the velocity terms
/// alone (`thdd = 0`, no gravity: the Coriolis vector).
pub(crate) fn rows(
    g: &mut Graph,
    syms: &Symbols,
    v: &Joints,
    m0: usize,
    accelerations: bool,
) -> Vec<Id> {
    let zero = syms.zero;
    let units: Vec<(Vec2, Vec2)> = (0..m0).map(|k| unit(g, v, k)).collect();
    // u_k = thdd_k e_k' - thd_k^2 e_k.
    let u: Vec<Vec2> = (0..m0)
        .map(|k| {
            let (e, ep) = units[k];
            let w2 = [
                g.mul(&[v.w[k], v.w[k], e[0]]),
                g.mul(&[v.w[k], v.w[k], e[1]]),
            ];
            let u = if accelerations {
                let t = scale(g, v.wd[k], ep);
                [g.sub(t[0], w2[0]), g.sub(t[1], w2[1])]
            } else {
                [g.neg(w2[0]), g.neg(w2[1])]
            };
            hint(g, u, "u", k);
            u
        })
        .collect();
    // p_k'' from the base out (p_1'' = 0).
    let mut acc = vec![[zero; 2]; m0.max(1)];
    for k in 1..m0 {
        let t = scale(g, syms.a[k - 1], u[k - 1]);
        acc[k] = step(g, acc[k - 1], t);
        hint(g, acc[k], "a", k);
    }
    // f_k from the tip in (f_m0 = 0: the tail is balanced).
    let mut f = vec![[zero; 2]; m0 + 1];
    for k in (1..m0).rev() {
        let t = scale(g, syms.s[k], u[k]);
        f[k] = step(g, f[k + 1], t);
        hint(g, f[k], "f", k);
    }
    (0..m0)
        .map(|k| {
            let (e, ep) = units[k];
            let mut terms = Vec::with_capacity(4);
            if accelerations {
                terms.push(g.mul(&[syms.j[k], v.wd[k]]));
            }
            if syms.s[k] != zero {
                let d = dot(g, ep, acc[k]);
                terms.push(g.mul(&[syms.s[k], d]));
            }
            let d = dot(g, ep, f[k + 1]);
            terms.push(g.mul(&[syms.a[k], d]));
            if accelerations && syms.gs[k] != zero {
                terms.push(g.mul(&[syms.gs[k], e[0]]));
            }
            g.add(&terms)
        })
        .collect()
}

/// What the recursion's `let` names mean, for the doc comments.
const ROW_DOC: &str = "`row_k = J_k thdd_k + S_k e_k'·p_k'' + a_k e_k'·f_(k+1) + g S_k cos th_k`, \
     which is row k of docs/physics.md's equations, `sum_j h_kj (cos(th_k - th_j) thdd_j + \
     sin(th_k - th_j) thd_j^2) + g S_k cos th_k` with `h_kj = a_j S_k` (j < k) and `a_k S_j` \
     (j > k): `e_k = (cos th_k, sin th_k)` (`c5`, `s5`), `e_k' = (-sin th_k, cos th_k)`, \
     `u_k = thdd_k e_k' - thd_k^2 e_k` (`ux5`, `uy5`), the joint accelerations \
     `p_(k+1)'' = p_k'' + a_k u_k` from the base out (`ax5`, `ay5`) and \
     `f_k = f_(k+1) + S_k u_k` from the tip in (`fx5`, `fy5`; zero over the balanced tail)";

/// The doc of the motor-torque recursion in the recursive form.
pub(crate) fn torques_doc() -> String {
    format!("Unrolled over the proximal links, O(n): `tau_k = tau_(k+1) + row_k` with {ROW_DOC}.")
}

/// `b(q, qd)`: the velocity rows, summed from the tip inward.
pub(crate) fn coriolis(g: &mut Graph, robot: &Robot, syms: &Symbols, v: &Joints) -> Function {
    let n = robot.dof();
    let m0 = robot.motors() - 1;
    let mut rows = rows(g, syms, v, m0, false);
    rows.resize(n, syms.zero);
    Function {
        name: Derived::Coriolis.name(),
        doc: format!(
            "Coriolis and centrifugal vector `b(q, qd)` in relative joint angles (paper eq. 1): \
             `b_i = sum_{{k >= i}} row_k` with `row_k = sum_l h_kl sin(th_k - th_l) thd_l^2`; zero \
             in the balanced tail. By the recursion over the links, O(n): {}, here with \
             `thdd = 0` and no gravity.\n\n{}",
            ROW_DOC,
            syms.form.note()
        ),
        args: vec![v.q_arg(), v.qd_arg()],
        result: Shape::Vector(n),
        outputs: suffix_sums(g, &rows),
        composed: None,
    }
}

/// Up to this many links the mass matrix's entries are straight-line expressions; beyond, one
/// loop (`::flatarm::math::symmetric_fill`, or `symmetric_fill_into` the caller's matrix in
/// `mass_matrix_into`, which `FlatRobot::mass_matrix` calls on its slice) writes them from the
/// O(n) parts that `mass_matrix_parts` computes: n^2 straight-line entries cost the optimiser
/// seconds in a long arm's release rebuild, while for short arms they run faster than the loop
/// (docs/performance.md, "Build time: a user's crate after a YAML edit").
pub(crate) const STRAIGHT_LINE_ENTRIES: usize = 16;

/// `M(q)` through the composite inertias of the distal links.
pub(crate) fn mass_matrix(g: &mut Graph, robot: &Robot, syms: &Symbols, v: &Joints) -> Function {
    let n = robot.dof();
    let m0 = robot.motors() - 1;
    let zero = syms.zero;
    let units: Vec<Vec2> = (0..m0).map(|k| unit(g, v, k).0).collect();
    // First moments v_k = v_(k+1) + S_k e_k of links k.. (zero from the balanced tail on).
    let mut first = vec![[zero; 2]; n + 1];
    for k in (1..m0).rev() {
        let t = scale(g, syms.s[k], units[k]);
        first[k] = step(g, first[k + 1], t);
        hint(g, first[k], "v", k);
    }
    // Joint positions p_(k+1) = p_k + a_k e_k (p_1 = 0), where a first moment needs them.
    let mut pos = vec![[zero; 2]; m0.max(1)];
    for k in 1..m0 {
        let t = scale(g, syms.a[k - 1], units[k - 1]);
        pos[k] = step(g, pos[k - 1], t);
        hint(g, pos[k], "p", k);
    }
    // The diagonal from the tip in: M_kk = M_(k+1)(k+1) + J_k + 2 a_k e_k·v_(k+1).
    let mut diag = vec![zero; n + 1];
    for k in (0..n).rev() {
        let mut own = syms.j[k];
        if k < m0 && first[k + 1] != [zero; 2] {
            let d = dot(g, units[k], first[k + 1]);
            let two = g.num(2.0);
            let t = g.mul(&[two, syms.a[k], d]);
            own = g.add(&[own, t]);
        }
        diag[k] = sum2(g, own, diag[k + 1]);
        g.name_hint(diag[k], &format!("m{0}_{0}", k + 1));
    }
    // Row 1: M_1k = M_kk + p_k·v_k; below it M_ik = M_1k - p_i·v_k.
    let row1: Vec<Id> = (0..n)
        .map(|k| {
            if k == 0 || first[k] == [zero; 2] {
                diag[k]
            } else {
                let d = dot(g, pos[k], first[k]);
                let e = g.sum(&[diag[k], d]);
                g.name_hint(e, &format!("m1_{}", k + 1));
                e
            }
        })
        .collect();
    if n > STRAIGHT_LINE_ENTRIES {
        g.set_fill(
            "mass_matrix",
            SymmetricFill {
                diag: diag[..n].to_vec(),
                row1: row1.clone(),
                px: (0..n).map(|i| pos.get(i).map_or(zero, |p| p[0])).collect(),
                py: (0..n).map(|i| pos.get(i).map_or(zero, |p| p[1])).collect(),
                vx: (0..n).map(|k| first[k][0]).collect(),
                vy: (0..n).map(|k| first[k][1]).collect(),
            },
        );
    }
    let mm = entries(g, &diag, &row1, &pos, &first, zero);
    Function {
        name: Derived::MassMatrix.name(),
        doc: mass_matrix_doc(n, syms),
        args: vec![v.q_arg()],
        result: Shape::Matrix(n, n),
        outputs: mm,
        composed: None,
    }
}

/// The entries of M, row-major: `M_kk` on the diagonal, `M_1k` in row 1, `M_1k - p_i·v_k` below.
fn entries(
    g: &mut Graph,
    diag: &[Id],
    row1: &[Id],
    pos: &[Vec2],
    first: &[Vec2],
    zero: Id,
) -> Vec<Id> {
    let n = row1.len();
    let mut mm = vec![zero; n * n];
    for k in 0..n {
        for i in 0..=k {
            let e = if i == k {
                diag[k]
            } else if i == 0 || first[k] == [zero; 2] {
                row1[k]
            } else {
                let x = g.mul(&[pos[i][0], first[k][0]]);
                let y = g.mul(&[pos[i][1], first[k][1]]);
                let (nx, ny) = (g.neg(x), g.neg(y));
                g.sum(&[row1[k], nx, ny])
            };
            mm[i * n + k] = e;
            mm[k * n + i] = e;
        }
    }
    mm
}

/// The generated `mass_matrix`'s doc: the recursion, the names of its bindings, and the form.
fn mass_matrix_doc(n: usize, syms: &Symbols) -> String {
    format!(
        "Mass matrix `M(q)` in relative joint angles (paper eq. 1), `M_ij = sum_{{k >= i, l >= j}} \
         h_kl cos(th_k - th_l)`, through the composite inertias of the distal links (the CRBA \
         unrolled), O(1) per entry: with `e_k = (cos th_k, sin th_k)` (`c5`, `s5`), the joint \
         positions `p_(k+1) = p_k + a_k e_k` (`px5`, `py5`; `p_1 = 0`) and the first moments \
         `v_k = v_(k+1) + S_k e_k` (`vx5`, `vy5`), the diagonal is `M_kk = M_(k+1)(k+1) + J_k + \
         2 a_k e_k·v_(k+1)` (`m5_5`) and above it `M_ik = M_kk + (p_k - p_i)·v_k`, written \
         `M_1k - p_i·v_k` with `M_1k = M_kk + p_k·v_k` (`m1_5`){}. Symmetric; its last p+1 \
         rows and columns are constant (paper eq. 2).\n\n{}",
        if n > STRAIGHT_LINE_ENTRIES {
            format!(
                ", entry by entry in `::flatarm::math::symmetric_fill` from \
                 `mass_matrix_parts` (more than {STRAIGHT_LINE_ENTRIES} links; \
                 `mass_matrix_into` writes into the caller's matrix)"
            )
        } else {
            String::new()
        },
        syms.form.describe(&syms.pairs)
    )
}
