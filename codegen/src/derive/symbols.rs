//! The robot's named constants (`J_k`, `H_i_j` or `S_k`, `G_S_k`, `A_k`, `K_j`, `C_j`): each
//! becomes an associated constant of the generated type (or a field of a parametric robot), so the
//! emitted formulas read like the paper. Which of `H_i_j` (the closed form's pair constants) and
//! `S_k` (the recursion's per-link static moments) a robot gets depends on its [`Form`].

use flatarm_core::balance::model_static_moment;
use flatarm_core::mass::LinkMass;

use super::Form;
use flatarm_core::fmt::Sig;
use crate::expr::{Graph, Id, Role};
use crate::model::Robot;

/// The named constants, as graph nodes (`zero` where a constant is structurally zero).
pub(crate) struct Symbols {
    /// `J_k` of every link.
    pub j: Vec<Id>,
    /// `h_kl` for every pair (`J_k` on the diagonal, `a_k S_l` above and mirrored below); in the
    /// recursive form only the diagonal (the recursion uses `s` instead).
    pub h: Vec<Vec<Id>>,
    /// `S_k` of every link as the model uses it (zero for link 1 and the balanced tail); symbols
    /// only in the recursive form, else zero.
    pub s: Vec<Id>,
    /// The form of the dynamics, from the coupled pairs.
    pub form: Form,
    /// The coupled pairs `(i, l)`, `i < l`, 0-based: `h_il = a_i S_l` not structurally zero.
    pub pairs: Vec<(usize, usize)>,
    /// `g S_k` of every link.
    pub gs: Vec<Id>,
    /// `a_k` of every link.
    pub a: Vec<Id>,
    /// `k_j` of the passive joints.
    pub stiffness: Vec<Id>,
    /// `c_j` of the passive joints (`None` when zero in a non-parametric robot).
    pub damping: Vec<Option<Id>>,
    /// The node `0`.
    pub zero: Id,
}

impl Symbols {
    /// The constants of `robot`. A static moment that the balance check accepted is taken as
    /// exactly zero (the paper's ideal design), so the terms it multiplies are not emitted; a
    /// parametric robot keeps every coupling the balance conditions do not force to zero.
    pub(crate) fn new(g: &mut Graph, robot: &Robot, props: &[LinkMass]) -> Self {
        let motors = robot.motors();
        let s_eff: Vec<f64> = (0..robot.dof())
            .map(|k| model_static_moment(motors, k, &props[k]))
            .collect();
        let pairs = coupled_pairs(robot, &s_eff);
        let form = Form::choose(&pairs);
        let j = inertias(g, props);
        let h = couplings(g, robot, &s_eff, &j, form, &pairs);
        let s = static_moments(g, robot, &s_eff, form);
        Symbols {
            gs: gravity_moments(g, robot, &s_eff),
            a: lengths(g, robot),
            stiffness: stiffnesses(g, robot),
            damping: dampings(g, robot),
            zero: g.zero(),
            j,
            h,
            s,
            form,
            pairs,
        }
    }
}

/// `J_k` of every link.
fn inertias(g: &mut Graph, props: &[LinkMass]) -> Vec<Id> {
    props
        .iter()
        .enumerate()
        .map(|(k, p)| {
            g.symbol(
                &format!("J_{}", k + 1),
                p.inertia,
                &format!(
                    "`J_{0} = I_G{0} + m_{0} a_G{0}^2 + m_c{0} a_c{0}^2 + D_{0} a_{0}^2`: inertia of link {0} about joint {0} \
                     with the distal mass lumped at its far joint, kg m^2.",
                    k + 1
                ),
                Role::Inertia(k),
            )
        })
        .collect()
}

/// Whether the static moment `S_l` enters the model: when it is not zero, and in a parametric
/// robot whenever the balance conditions do not force it to zero (the parameters may change).
fn kept(robot: &Robot, s_eff: &[f64], l: usize) -> bool {
    s_eff[l] != 0.0 || free(robot, l)
}

/// A parametric robot's static moment that the balance conditions leave free.
fn free(robot: &Robot, l: usize) -> bool {
    robot.parametric && !flatarm_core::balance::must_balance(robot.motors(), l)
}

/// The coupled pairs `(i, l)`, `i < l`, 0-based: `h_il = a_i S_l` not structurally zero.
fn coupled_pairs(robot: &Robot, s_eff: &[f64]) -> Vec<(usize, usize)> {
    let n = robot.dof();
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |l| (i, l)))
        .filter(|&(i, l)| robot.links[i].length * s_eff[l] != 0.0 || free(robot, l))
        .collect()
}

/// `h_kl`: `J_k` on the diagonal; in the closed form also `H_k_l = a_k S_l` above it for every
/// coupled pair, mirrored (the recursion uses the per-link `S_l` instead).
fn couplings(
    g: &mut Graph,
    robot: &Robot,
    s_eff: &[f64],
    j: &[Id],
    form: Form,
    pairs: &[(usize, usize)],
) -> Vec<Vec<Id>> {
    let n = robot.dof();
    let zero = g.zero();
    let mut h = vec![vec![zero; n]; n];
    for i in 0..n {
        h[i][i] = j[i];
    }
    if form == Form::Closed {
        for &(i, l) in pairs {
            let id = g.symbol(
                &format!("H_{}_{}", i + 1, l + 1),
                robot.links[i].length * s_eff[l],
                &format!(
                    "`h_{0}{1} = a_{0} S_{1}`: coupling of links {0} and {1} (S_{1} = {2} kg m), kg m^2.",
                    i + 1,
                    l + 1,
                    Sig(s_eff[l])
                ),
                Role::Coupling(i, l),
            );
            h[i][l] = id;
            h[l][i] = id;
        }
    }
    h
}

/// `S_k`, the static moments the recursion multiplies (zero for link 1, the balanced tail and
/// every robot in the closed form).
fn static_moments(g: &mut Graph, robot: &Robot, s_eff: &[f64], form: Form) -> Vec<Id> {
    let n = robot.dof();
    let zero = g.zero();
    (0..n)
        .map(|k| {
            if form == Form::Closed || k == 0 || !kept(robot, s_eff, k) {
                zero
            } else {
                g.symbol(
                    &format!("S_{}", k + 1),
                    s_eff[k],
                    &format!(
                        "`S_{0} = m_{0} a_G{0} - m_c{0} a_c{0} + D_{0} a_{0}`: static moment of links {0}..{n} about joint {0}, kg m.",
                        k + 1
                    ),
                    Role::StaticMoment(k),
                )
            }
        })
        .collect()
}

/// `G_S_k = g S_k`, where gravity and the static moment are not zero.
fn gravity_moments(g: &mut Graph, robot: &Robot, s_eff: &[f64]) -> Vec<Id> {
    let n = robot.dof();
    let zero = g.zero();
    let required = |k: usize| flatarm_core::balance::must_balance(robot.motors(), k);
    (0..n)
        .map(|k| {
            let v = robot.gravity * s_eff[k];
            if v == 0.0 && !(robot.parametric && robot.gravity != 0.0 && !required(k)) {
                zero
            } else {
                g.symbol(
                    &format!("G_S_{}", k + 1),
                    v,
                    &format!(
                        "`g S_{0}`: gravity moment of links {0}..{n} about joint {0}, N m.",
                        k + 1
                    ),
                    Role::GravityMoment(k),
                )
            }
        })
        .collect()
}

/// `A_k`, the link lengths.
fn lengths(g: &mut Graph, robot: &Robot) -> Vec<Id> {
    (0..robot.dof())
        .map(|k| {
            g.symbol(
                &format!("A_{}", k + 1),
                robot.links[k].length,
                &format!("`a_{}`: length of link {}, m.", k + 1, k + 1),
                Role::Length(k),
            )
        })
        .collect()
}

/// `K_j` of the passive joints.
fn stiffnesses(g: &mut Graph, robot: &Robot) -> Vec<Id> {
    robot
        .passive
        .iter()
        .enumerate()
        .map(|(i, pj)| {
            let joint = robot.passive_joint(i);
            g.symbol(
                &format!("K_{joint}"),
                pj.stiffness,
                &format!("`k_{joint}`: stiffness of passive joint {joint}, N m/rad."),
                Role::Stiffness(i),
            )
        })
        .collect()
}

/// `C_j` of the passive joints, where not zero (always in a parametric robot).
fn dampings(g: &mut Graph, robot: &Robot) -> Vec<Option<Id>> {
    robot
        .passive
        .iter()
        .enumerate()
        .map(|(i, pj)| {
            let joint = robot.passive_joint(i);
            (pj.damping != 0.0 || robot.parametric).then(|| {
                g.symbol(
                    &format!("C_{joint}"),
                    pj.damping,
                    &format!("`c_{joint}`: viscous damping of passive joint {joint}, N m s/rad."),
                    Role::Damping(i),
                )
            })
        })
        .collect()
}
