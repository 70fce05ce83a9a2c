//! The robot's named constants (`J_k`, `H_i_j` or `S_k`, `G_S_k`, `A_k`, `K_j`, `C_j`): each
//! becomes an associated constant of the generated type (or a field of a parametric robot), so the
//! emitted formulas read like the paper. Which of `H_i_j` (the closed form's pair constants) and
//! `S_k` (the recursion's per-link static moments) a robot gets depends on its [`Form`].

use flatarm_core::balance::model_static_moment;
use flatarm_core::mass::LinkMass;

use super::Form;
use crate::expr::{Graph, Id, Role};
use crate::model::Robot;
use flatarm_core::fmt::Sig;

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
    /// `S_k` of every link as the model uses it (what `s` stands for).
    s_eff: Vec<f64>,
    /// `J_k` of every link, kg m^2.
    inertias: Vec<f64>,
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
        let inertias: Vec<f64> = props.iter().map(|p| p.inertia).collect();
        let d = &mut Described {
            robot,
            inertias: &inertias,
            s_eff: &s_eff,
        };
        let j = self::inertias(g, d);
        let h = couplings(g, d, &j, form, &pairs);
        let s = static_moments(g, d, form);
        Symbols {
            gs: gravity_moments(g, d),
            a: lengths(g, d),
            stiffness: stiffnesses(g, d),
            damping: dampings(g, d),
            zero: g.zero(),
            j,
            h,
            s,
            form,
            pairs,
            s_eff,
            inertias,
        }
    }

    /// A named constant of `robot` for `role`, its value from [`Role::value`].
    pub(crate) fn named(
        &self,
        g: &mut Graph,
        robot: &Robot,
        name: &str,
        doc: &str,
        role: Role,
    ) -> Id {
        let d = &mut Described {
            robot,
            inertias: &self.inertias,
            s_eff: &self.s_eff,
        };
        named(g, d, name, doc, role)
    }
}

/// What the named constants are made of, as numbers or as code: [`Role::value`] writes each
/// constant's formula once, and runs on a fixed robot's numbers ([`Described`]) and on a
/// parametric robot's run-time fields (the emitter's `new`).
pub(crate) trait Ingredients {
    /// A number, or an expression.
    type V;
    /// `J_k` (0-based link).
    fn inertia(&mut self, k: usize) -> Self::V;
    /// `S_k` as the model uses it.
    fn static_moment(&mut self, k: usize) -> Self::V;
    /// `a_k`.
    fn length(&mut self, k: usize) -> Self::V;
    /// `g`.
    fn gravity(&mut self) -> Self::V;
    /// `k_j` of the `i`-th passive joint.
    fn stiffness(&mut self, i: usize) -> Self::V;
    /// `c_j` of the `i`-th passive joint.
    fn damping(&mut self, i: usize) -> Self::V;
    /// `F_j` of the `i`-th passive joint.
    fn coulomb(&mut self, i: usize) -> Self::V;
    /// `0`.
    fn zero(&mut self) -> Self::V;
    /// `a b`.
    fn mul(&mut self, a: Self::V, b: Self::V) -> Self::V;
}

impl Role {
    /// The value of the constant with this role: the one formula per constant.
    pub(crate) fn value<I: Ingredients>(self, i: &mut I) -> I::V {
        match self {
            Role::Inertia(k) => i.inertia(k),
            Role::Coupling(k, l) => {
                let a = i.length(k);
                let s = i.static_moment(l);
                i.mul(a, s)
            }
            Role::StaticMoment(k) => i.static_moment(k),
            Role::GravityMoment(k) => {
                let g = i.gravity();
                let s = i.static_moment(k);
                i.mul(g, s)
            }
            Role::Length(k) => i.length(k),
            Role::Stiffness(j) => i.stiffness(j),
            Role::Damping(j) => i.damping(j),
            Role::Coulomb(j) => i.coulomb(j),
            Role::Other => i.zero(),
        }
    }
}

/// A fixed robot's numbers, with the static moments as the model uses them
/// ([`model_static_moment`]: exactly 0 for the balanced tail).
pub(crate) struct Described<'a> {
    robot: &'a Robot,
    inertias: &'a [f64],
    s_eff: &'a [f64],
}

impl Ingredients for Described<'_> {
    type V = f64;
    fn inertia(&mut self, k: usize) -> f64 {
        self.inertias[k]
    }
    fn static_moment(&mut self, k: usize) -> f64 {
        self.s_eff[k]
    }
    fn length(&mut self, k: usize) -> f64 {
        self.robot.links[k].length
    }
    fn gravity(&mut self) -> f64 {
        self.robot.gravity
    }
    fn stiffness(&mut self, i: usize) -> f64 {
        self.robot.passive[i].stiffness
    }
    fn damping(&mut self, i: usize) -> f64 {
        self.robot.passive[i].damping
    }
    fn coulomb(&mut self, i: usize) -> f64 {
        self.robot.passive[i].coulomb
    }
    fn zero(&mut self) -> f64 {
        0.0
    }
    fn mul(&mut self, a: f64, b: f64) -> f64 {
        a * b
    }
}

/// The named constant `name` for `role`, its value from [`Role::value`].
fn named(g: &mut Graph, d: &mut Described<'_>, name: &str, doc: &str, role: Role) -> Id {
    let value = role.value(d);
    g.symbol(name, value, doc, role)
}

/// `J_k` of every link.
fn inertias(g: &mut Graph, d: &mut Described<'_>) -> Vec<Id> {
    (0..d.robot.dof())
        .map(|k| {
            named(
                g,
                d,
                &format!("J_{}", k + 1),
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
    d: &mut Described<'_>,
    j: &[Id],
    form: Form,
    pairs: &[(usize, usize)],
) -> Vec<Vec<Id>> {
    let n = d.robot.dof();
    let zero = g.zero();
    let mut h = vec![vec![zero; n]; n];
    for i in 0..n {
        h[i][i] = j[i];
    }
    if form == Form::Closed {
        for &(i, l) in pairs {
            let doc = format!(
                "`h_{0}{1} = a_{0} S_{1}`: coupling of links {0} and {1} (S_{1} = {2} kg m), kg m^2.",
                i + 1,
                l + 1,
                Sig(d.s_eff[l])
            );
            let id = named(
                g,
                d,
                &format!("H_{}_{}", i + 1, l + 1),
                &doc,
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
fn static_moments(g: &mut Graph, d: &mut Described<'_>, form: Form) -> Vec<Id> {
    let (robot, n) = (d.robot, d.robot.dof());
    let zero = g.zero();
    (0..n)
        .map(|k| {
            if form == Form::Closed || k == 0 || !kept(robot, d.s_eff, k) {
                zero
            } else {
                named(
                    g,
                    d,
                    &format!("S_{}", k + 1),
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
fn gravity_moments(g: &mut Graph, d: &mut Described<'_>) -> Vec<Id> {
    let (robot, n) = (d.robot, d.robot.dof());
    let zero = g.zero();
    let required = |k: usize| flatarm_core::balance::must_balance(robot.motors(), k);
    (0..n)
        .map(|k| {
            let structurally_zero = Role::GravityMoment(k).value(d) == 0.0
                && !(robot.parametric && robot.gravity != 0.0 && !required(k));
            if structurally_zero {
                zero
            } else {
                named(
                    g,
                    d,
                    &format!("G_S_{}", k + 1),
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
fn lengths(g: &mut Graph, d: &mut Described<'_>) -> Vec<Id> {
    (0..d.robot.dof())
        .map(|k| {
            named(
                g,
                d,
                &format!("A_{}", k + 1),
                &format!("`a_{}`: length of link {}, m.", k + 1, k + 1),
                Role::Length(k),
            )
        })
        .collect()
}

/// `K_j` of the passive joints.
fn stiffnesses(g: &mut Graph, d: &mut Described<'_>) -> Vec<Id> {
    (0..d.robot.passive_count())
        .map(|i| {
            let joint = d.robot.passive_joint(i);
            named(
                g,
                d,
                &format!("K_{joint}"),
                &format!("`k_{joint}`: stiffness of passive joint {joint}, N m/rad."),
                Role::Stiffness(i),
            )
        })
        .collect()
}

/// `C_j` of the passive joints, where not zero (always in a parametric robot).
fn dampings(g: &mut Graph, d: &mut Described<'_>) -> Vec<Option<Id>> {
    (0..d.robot.passive_count())
        .map(|i| {
            let joint = d.robot.passive_joint(i);
            (Role::Damping(i).value(d) != 0.0 || d.robot.parametric).then(|| {
                named(
                    g,
                    d,
                    &format!("C_{joint}"),
                    &format!("`c_{joint}`: viscous damping of passive joint {joint}, N m s/rad."),
                    Role::Damping(i),
                )
            })
        })
        .collect()
}
