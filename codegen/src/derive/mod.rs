//! The derivation: from a checked robot to expressions for its mass matrix, Coriolis and gravity
//! vectors, kinematics, the balanced tail's torque laws and the motor-torque recursion.
//!
//! It follows docs/physics.md: in absolute angles `th_k = q_1 + ... + q_k`, row k of the equations
//! of motion is `sum_j h_kj cos(th_k - th_j) thdd_j + sum_j h_kj sin(th_k - th_j) thd_j^2 + g S_k
//! cos(th_k) = tau_k - tau_{k+1}`, with `h_kk = J_k` and `h_ij = a_i S_j` (i < j). In relative
//! angles `M = T^T H T`, so `M_ij = sum_{k >= i, l >= j} H_kl`, and the joint torques come from the
//! tip inward, `tau_k = tau_{k+1} + row_k` (the paper's Newton-Euler recursion, eqs. 6 and 15).
//!
//! The steps, one file each: `symbols` (the named constants), `dynamics` (M, b, g, the
//! passive torques, the tip), `motor_torques` (the motor torques from the tip inward),
//! `recursive_form` (M, b and the motor torques' rows as unrolled recursions, for long coupled
//! chains: see [`Form`]), `laws` (every torque law, derived by `flatarm-core`'s `tail` on this
//! crate's expression graph) and `checks` (values that overflow, designs that look wrong).

mod checks;
mod dynamics;
mod laws;
mod motor_torques;
mod names;
mod recursive_form;
mod symbols;

pub use checks::PLAUSIBLE_FREQUENCY_HZ;
pub use flatarm_core::law::{Law, Mode};
use flatarm_core::mass::LinkMass;
use flatarm_core::tail::TailLaw;
pub use names::Derived;
pub(crate) use symbols::Ingredients;

use crate::balance::{self, LinkBalance};
use crate::error::Error;
use crate::expr::{Graph, Id};
use crate::model::Robot;

/// How the generated mass matrix, Coriolis vector and motor-torque recursion are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// The paper's closed form: one term per coupled pair `h_ij = a_i S_j` (i < j), with the
    /// trigonometry of the relative angle (`M_11 = J_1 + ... + 2 H_1_2 cos(q2)`).
    Closed,
    /// The unrolled recursion over the links: one `sin_cos` per absolute angle, O(n) work for b
    /// and the motor torques, O(1) per entry of M (composite inertias), code linear in n.
    Recursive,
}

impl Form {
    /// The most coupled pairs the closed form is used for, whatever the arm: with more, some
    /// link is coupled to several others and the recursion is cheaper.
    pub const MAX_CLOSED_PAIRS: usize = 3;

    /// The rule: the closed form while the arm has no more coupled pairs than coupled links
    /// (then it needs no more sines and cosines than the recursion, one per pair against one per
    /// link, and less arithmetic), the recursion beyond. For the usual arm, whose proximal links
    /// 2..=c+1 are unbalanced, that is c (c + 1) / 2 pairs among c + 1 links: the closed form for
    /// c <= 2 (at most [`Self::MAX_CLOSED_PAIRS`] pairs; the paper's 2-DOF and 4-DOF), the
    /// recursion from c = 3 (6 pairs among 4 links) on.
    pub fn choose(pairs: &[(usize, usize)]) -> Form {
        let mut links: Vec<usize> = pairs.iter().flat_map(|&(i, l)| [i, l]).collect();
        links.sort_unstable();
        links.dedup();
        if pairs.len() <= links.len() {
            Form::Closed
        } else {
            Form::Recursive
        }
    }

    /// A short note for the functions other than `mass_matrix`, whose doc says why.
    pub(crate) fn note(self) -> &'static str {
        match self {
            Form::Closed => "The paper's closed form (why: `mass_matrix`).",
            Form::Recursive => "An unrolled recursion (why: `mass_matrix`).",
        }
    }

    /// One sentence for the generated docs: which form and why.
    pub(crate) fn describe(self, pairs: &[(usize, usize)]) -> String {
        let mut links: Vec<usize> = pairs.iter().flat_map(|&(i, l)| [i, l]).collect();
        links.sort_unstable();
        links.dedup();
        let rule = "flatarm writes the closed form while an arm has no more coupled pairs than \
                    coupled links, the unrolled recursion beyond";
        match self {
            Form::Closed if pairs.is_empty() => {
                format!("Closed form: no two links of this arm are coupled ({rule}).")
            }
            Form::Closed => format!(
                "Closed form, the paper's pair terms: this arm has {} coupled pair{} among {} \
                 links ({rule}).",
                pairs.len(),
                if pairs.len() == 1 { "" } else { "s" },
                links.len()
            ),
            Form::Recursive => format!(
                "Unrolled recursion: this arm has {} coupled pairs among {} links ({rule}).",
                pairs.len(),
                links.len()
            ),
        }
    }
}

/// Shape of a function argument or result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A scalar.
    Scalar,
    /// `[f64; n]`.
    Vector(usize),
    /// `[[f64; c]; r]`.
    Matrix(usize, usize),
}

impl Shape {
    /// Number of scalars.
    pub fn len(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
        }
    }

    /// Whether it holds no scalar.
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// A function argument: its name, shape and the graph variables of its entries (row-major).
#[derive(Clone, Debug)]
pub struct Arg {
    /// Rust parameter name.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Variables, row-major.
    pub vars: Vec<Id>,
    /// What it is.
    pub doc: String,
}

/// One derived function.
#[derive(Clone, Debug)]
pub struct Function {
    /// Rust function name.
    pub name: String,
    /// Doc comment: what it computes, in which convention, which equation of the paper.
    pub doc: String,
    /// Arguments.
    pub args: Vec<Arg>,
    /// Result shape.
    pub result: Shape,
    /// Result entries, row-major.
    pub outputs: Vec<Id>,
    /// Emit the function as a call of others (same value as `outputs`).
    pub composed: Option<Composed>,
}

/// A function emitted as calls of others, so that each rule is written once in the output too.
#[derive(Clone, Debug)]
pub enum Composed {
    /// A law's motor torques:
    /// `Self::proximal_torques(proximal, Self::<tail>(<flat>), tail_angle)`.
    Recursion {
        /// The tail-torque function of the law.
        tail: String,
        /// The name of the argument holding the planned flat output's derivatives.
        flat: String,
        /// The tail's absolute angle from the flat output under the law, where gravity needs it.
        tail_angle: Option<Id>,
    },
    /// A robust law's pre-filter `w = (D(s) / D(0))^(R-1) z`, the exact law's input, from the
    /// polynomial's coefficients `F_0 ..= F_d`: `w^(i) = sum_m F_m z^(i+m)`, the coefficients a
    /// named constant `PREFILTER_<LAW>` (a parametric robot computes them in the function).
    Prefilter {
        /// `F_0 ..= F_d`, constant expressions (`F_0 = 1`).
        coefficients: Vec<Id>,
    },
    /// A robust law's tail torque or joint states: the exact law's function applied to the
    /// planned signal through the law's pre-filter,
    /// `Self::<callee>(&Self::<prefilter>(z)[, proximal])`.
    Filtered {
        /// The exact law's function.
        callee: String,
        /// The law's `prefilter_<law>` function ([`Composed::Prefilter`]).
        prefilter: String,
        /// Whether the callee takes `proximal` too.
        with_proximal: bool,
    },
    /// A robust law's flat outputs from a state: the exact law's `w = Self::<callee>(q, qd,
    /// tau)`, then the pre-filter undone from the top, `z^(j) = w^(j) - sum_(m >= 1) F_m
    /// z^(j+m)`, over the function's `free` highest derivatives, with the pre-filter's
    /// coefficients `F` named once (its constant, or their expression for a parametric robot).
    FromExact {
        /// The exact law's `flat_from_state_exact`.
        callee: String,
        /// The law's `prefilter_<law>`, whose coefficients these are.
        prefilter: String,
        /// The coefficients `F_0 ..= F_d`.
        coefficients: Vec<Id>,
        /// How many derivatives the exact law's `w` has.
        exact: usize,
    },
    /// The proximal flat outputs from a state by the forward dynamics:
    /// `::flatarm::math::proximal_from_state(M(q), b(q, qd), g(q), passive torques, q, qd, tau)`.
    ForwardDynamics,
}

/// The derived model of one robot.
#[derive(Clone, Debug)]
pub struct Model {
    /// The validated description.
    pub robot: Robot,
    /// Mass properties `D_k`, `S_k`, `J_k` of every link (index 0 is link 1).
    pub props: Vec<LinkMass>,
    /// Balance of every link.
    pub balance: Vec<LinkBalance>,
    /// The expression graph (symbols are the named constants).
    pub graph: Graph,
    /// The emitted laws' tails, as polynomials in `s` of graph nodes.
    pub tail: Vec<TailLaw<Id>>,
    /// The functions to emit or evaluate, in order.
    pub functions: Vec<Function>,
    /// Tail inertias `I*_k = J_k + ... + J_n` for `k = m0 ..= n` (paper eq. 2).
    pub tail_inertias: Vec<f64>,
    /// Natural frequency of the tail (paper eq. 19), rad/s; `p = 1` only.
    pub natural_frequency: Option<f64>,
    /// Things that build but look wrong (units off by 1000, an absurd natural frequency).
    pub warnings: Vec<String>,
    /// How M, b and the motor-torque recursion are written.
    pub form: Form,
    /// Whether the `coulomb` law is emitted (`tail_torque_coulomb`, `motor_torques_coulomb`):
    /// one passive joint with Coulomb friction, fixed parameters.
    pub coulomb: bool,
}

impl Model {
    /// The function called `name`.
    pub fn function(&self, name: &str) -> Option<&Function> {
        self.functions.iter().find(|f| f.name == name)
    }

    /// The emitted laws on a planned flat output, in emission order (the `coulomb` law, on the
    /// planned deflection, is [`Model::coulomb`]).
    pub fn laws(&self) -> impl Iterator<Item = Law> + '_ {
        self.tail.iter().map(|t| t.law)
    }

    /// The tail of `law`, if the model emits it.
    pub fn tail_law(&self, law: Law) -> Option<&TailLaw<Id>> {
        let law = law.normalized();
        self.tail.iter().find(|t| t.law == law)
    }
}

/// The laws emitted for `robot`: the paper's two, the exact law, and the robust laws of the
/// orders its file lists, in both actuation modes.
pub fn emitted_laws(robot: &Robot) -> Vec<Law> {
    let mut laws = vec![Law::Frictionless, Law::FirstOrder, Law::Exact];
    for &order in &robot.robust_orders {
        for mode in [Mode::Torque, Mode::Position] {
            laws.push(Law::Robust { order, mode });
        }
    }
    laws
}

/// `motor torques tau_1..=tau_m`, or `motor torque tau_1` for one motor.
pub(crate) fn motor_torques_text(motors: usize) -> String {
    if motors == 1 {
        "motor torque `tau_1`".into()
    } else {
        format!("motor torques `tau_1..=tau_{motors}`")
    }
}

/// `a + b`: a flat sum when both are constant (so the compiler folds it and the reader sees one
/// sum of named constants), else a kept two-term sum, so that a recursion computes each partial
/// sum once.
pub(crate) fn sum2(g: &mut Graph, a: Id, b: Id) -> Id {
    if g.is_constant(a) && g.is_constant(b) {
        g.add(&[a, b])
    } else {
        g.chain(a, b)
    }
}

/// `out_i = rows_i + out_(i+1)`: the sums from the tip inward, each computed once.
pub(crate) fn suffix_sums(g: &mut Graph, rows: &[Id]) -> Vec<Id> {
    let mut out = vec![g.zero(); rows.len()];
    let mut acc = g.zero();
    for i in (0..rows.len()).rev() {
        acc = sum2(g, rows[i], acc);
        out[i] = acc;
    }
    out
}

/// Checks `robot` (balance, derived values) and derives its model.
pub fn derive(robot: &Robot) -> Result<Model, Error> {
    let props = balance::check(robot)?;
    let balance = balance::report(robot, &props);
    let mut g = Graph::new();
    g.set_tail_start(robot.motors() - 1);
    let syms = symbols::Symbols::new(&mut g, robot, &props);
    let vars = dynamics::Joints::new(&mut g, robot.dof());
    let mut functions = dynamics::functions(&mut g, robot, &syms, &vars);
    let recursion = motor_torques::Recursion::new(&mut g, robot, &syms, &vars);
    functions.push(recursion.function(&mut g));
    let tail = laws::tails(&mut g, robot, &syms);
    for t in &tail {
        functions.extend(laws::functions(&mut g, robot, &syms, &vars, &recursion, t));
    }
    let coulomb = laws::emits_coulomb(robot);
    if coulomb {
        functions.extend(laws::coulomb_functions(&mut g, robot, &syms, &recursion));
    }
    let tau = laws::tau_arg(&mut g, robot);
    functions.push(laws::proximal_from_state(robot, &vars, &tau));
    let mut exact_state = None;
    for t in &tail {
        if let Some(f) = laws::flat_from_state(
            &mut g,
            robot,
            &syms,
            &vars,
            &recursion,
            t,
            &tau,
            &exact_state,
        ) {
            if t.law == Law::Exact {
                exact_state = Some(f.outputs.clone());
            }
            functions.push(f);
        }
    }
    let mut tail_inertias = vec![0.0; robot.passive_count() + 1];
    flatarm_core::mass::tail_inertias(&props, &mut tail_inertias);
    checks::finite(robot, &g, &tail, &tail_inertias)?;
    let natural_frequency = match tail_inertias[..] {
        [i1, i2] => Some(
            flatarm_core::mass::natural_frequency_squared(robot.passive[0].stiffness, [i1, i2])
                .sqrt(),
        ),
        _ => None,
    };
    let warnings = checks::plausibility(robot, &props, natural_frequency);
    Ok(Model {
        robot: robot.clone(),
        props,
        balance,
        graph: g,
        tail,
        functions,
        tail_inertias,
        natural_frequency,
        warnings,
        form: syms.form,
        coulomb,
    })
}

#[cfg(test)]
mod tests;
