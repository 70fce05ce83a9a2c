//! The emitted torque laws: `flatarm-core`'s one derivation of each law ([`flatarm_core::tail`])
//! run on the expression graph, then for each law its tail torque, its motor torques (the tail
//! torque through the recursion) and the joint states from the flat outputs.

use super::names::Derived;
use flatarm_core::tail::{
    TailLaw, TailMeasurement, TailSymbols, exact_from_measurement, free_derivatives,
    robust_from_exact, robust_prefilter, tail_law,
};

use super::dynamics::Joints;
use super::motor_torques::Recursion;
use super::symbols::Symbols;
use super::{Arg, Composed, Function, Law, Shape, emitted_laws};
use crate::expr::{Graph, Id};
use crate::model::Robot;

/// The tail's named constants `J_m0 ..= J_n`, `K_j`, `C_j`.
fn tail_symbols(robot: &Robot, syms: &Symbols) -> TailSymbols<Id> {
    let m0 = robot.motors() - 1;
    TailSymbols {
        j: syms.j[m0..].to_vec(),
        k: syms.stiffness.clone(),
        c: syms.damping.clone(),
    }
}

/// The tails of every law emitted for `robot`.
pub(crate) fn tails(g: &mut Graph, robot: &Robot, syms: &Symbols) -> Vec<TailLaw<Id>> {
    let sym = tail_symbols(robot, syms);
    emitted_laws(robot)
        .into_iter()
        .map(|law| tail_law(g, &sym, law))
        .collect()
}

/// What a law plans, and where it comes from, for doc comments.
struct LawText {
    /// The argument's name: `y1` or `z`.
    arg: &'static str,
    /// The argument's doc.
    arg_doc: String,
    /// The law, with its source.
    source: String,
}

fn law_text(law: Law, robot: &Robot) -> LawText {
    let n = robot.dof();
    let d = law.derivatives(robot.passive_count());
    let joints: Vec<String> = (0..robot.passive_count())
        .map(|i| robot.passive_joint(i).to_string())
        .collect();
    let factors: Vec<String> = joints
        .iter()
        .map(|j| format!("(k_{j} + c_{j} s)"))
        .collect();
    let stiffnesses: Vec<String> = joints.iter().map(|j| format!("k_{j}")).collect();
    let damped = format!(
        "`[z, z', ..., z^({d})]`: the planned flat output `z = {} W`, where `W` is the damped flat \
         output, `TH_{n} = {} W` (docs/physics.md, \"The damped flat output\"); `z` starts and \
         ends at rest where `y1 = q_1 + ... + q_n` does",
        stiffnesses.join(" "),
        factors.join(" ")
    );
    match law.normalized() {
        Law::Frictionless => LawText {
            arg: "y1",
            arg_doc: format!(
                "`[y1, y1', ..., y1^({d})]`: the flat output `y1 = q_1 + ... + q_n` and its derivatives"
            ),
            source: "the frictionless law (paper eqs. 4, 5 and 6)".into(),
        },
        Law::FirstOrder => LawText {
            arg: "y1",
            arg_doc: format!(
                "`[y1, y1', ..., y1^({d})]`: the flat output `y1 = q_1 + ... + q_n` and its derivatives"
            ),
            source: "the first-order law (paper eqs. 14 and 15)".into(),
        },
        Law::Order(m) => LawText {
            arg: "y1",
            arg_doc: format!(
                "`[y1, y1', ..., y1^({d})]`: the flat output `y1 = q_1 + ... + q_n` and its derivatives"
            ),
            source: format!("the paper's damping series kept to order {m}"),
        },
        Law::Exact => LawText {
            arg: "z",
            arg_doc: damped,
            source: "the exact law: no truncation, for any damping (docs/physics.md, \"The damped \
                     flat output\")"
                .into(),
        },
        Law::Robust { order, mode } => LawText {
            arg: "z",
            arg_doc: format!(
                "{damped}; for this law `W = (D(s) / D(0))^{} V` and `z` plans `V`, so the exact \
                 law's functions run on the filtered `w = (D(s) / D(0))^{} z`",
                order - 1,
                order - 1
            ),
            source: format!(
                "the law robust of order {order} in {mode} mode: zeros of multiplicity {order} at the \
                 roots of the mode polynomial `D_{}` (docs/physics.md, \"Robustness orders\")",
                if matches!(mode, flatarm_core::Mode::Torque) {
                    "T"
                } else {
                    "P"
                }
            ),
        },
        // Not derived through the tail polynomials (`motor_torques_coulomb` is emitted on its
        // own); the text is for completeness.
        Law::Coulomb | Law::EquivalentViscous => LawText {
            arg: "z",
            arg_doc: damped,
            source:
                "the friction laws (docs/physics.md, \"Coulomb friction at the passive joint\")"
                    .into(),
        },
    }
}

/// `sum_i poly[i] z^(i + shift)` for the flat-output variables `z`.
fn apply(g: &mut Graph, poly: &[Id], z: &[Id], shift: usize) -> Id {
    let terms: Vec<Id> = poly
        .iter()
        .zip(z.iter().skip(shift))
        .map(|(&c, &v)| g.mul(&[c, v]))
        .collect();
    g.add(&terms)
}

/// For a robust law, `prefilter_<law>`: the exact law's input `w = (D(s) / D(0))^(R-1) z`, its
/// derivatives `0 ..= Law::Exact.derivatives(p)` as expressions of the planned `z` (the run-time
/// tape's outputs) and the filter's coefficients (what the emitted code names once).
fn prefilter(
    g: &mut Graph,
    robot: &Robot,
    syms: &Symbols,
    tl: &TailLaw<Id>,
    z_arg: &Arg,
) -> Option<Function> {
    let Law::Robust { order, mode } = tl.law else {
        return None;
    };
    let filter = robust_prefilter(g, &tail_symbols(robot, syms), order, mode);
    let d = Law::Exact.derivatives(robot.passive_count());
    let outputs = (0..=d).map(|i| apply(g, &filter, &z_arg.vars, i)).collect();
    let mode_poly = match mode {
        flatarm_core::Mode::Torque => "D_T",
        flatarm_core::Mode::Position => "D_P",
    };
    Some(Function {
        name: Derived::Prefilter(tl.law).name(),
        doc: format!(
            "The pre-filter of the law robust of order {order} in {mode} mode: the exact law's \
             input `w = ({mode_poly}(s) / {mode_poly}(0))^{} z` from the planned `z`, \
             `w^(i) = sum_m F_m z^(i+m)` for `i = 0 ..= {d}` (docs/physics.md, \"Robustness \
             orders\").",
            order - 1
        ),
        args: vec![z_arg.clone()],
        result: Shape::Vector(d + 1),
        outputs,
        composed: Some(Composed::Prefilter {
            coefficients: filter,
        }),
    })
}

/// The planned flat output's argument (`y1` or `z`) of a law that needs derivatives `0 ..= d`.
fn flat_arg(g: &mut Graph, text: &LawText, d: usize) -> Arg {
    Arg {
        name: text.arg.into(),
        shape: Shape::Vector(d + 1),
        vars: (0..=d)
            .map(|i| g.var(&format!("{}_{i}", text.arg)))
            .collect(),
        doc: text.arg_doc.clone(),
    }
}

/// `motor_torques_<suffix>`: the tail torque `torque` (the function `tail`) through the
/// recursion from the tip, on the argument `flat`; `what` says under which law and from what.
#[allow(clippy::too_many_arguments)]
fn motor_torques_function(
    g: &mut Graph,
    rec: &Recursion,
    law: Law,
    what: &str,
    flat: Arg,
    tail: &Function,
    torque: Id,
    tail_angle: Id,
) -> Function {
    let m0 = rec.m0();
    let outputs = rec.torques(g, torque, tail_angle);
    Function {
        name: Derived::MotorTorques(law).name(),
        doc: format!(
            "Open-loop {} {what}: the tail torque, then the recursion from the tip.",
            super::motor_torques_text(m0 + 1),
        ),
        composed: Some(Composed::Recursion {
            tail: tail.name.clone(),
            flat: flat.name.clone(),
            tail_angle: rec.needs_tail_angle().then_some(tail_angle),
        }),
        args: vec![flat, rec.proximal.clone()],
        result: Shape::Vector(m0 + 1),
        outputs,
    }
}

/// `joints_from_flat_<law>`: the joint states from the flat outputs (`states`, from
/// [`joint_states`]), through the exact law's function on the pre-filtered signal for a robust
/// law (`filtered`).
fn joints_function(
    robot: &Robot,
    text: &LawText,
    law: Law,
    args: Vec<Arg>,
    states: Vec<Id>,
    filtered: Option<Composed>,
) -> Function {
    let m0 = robot.motors() - 1;
    let proximal_joints = if m0 == 0 {
        "there are no proximal joints".to_string()
    } else {
        format!(
            "the proximal joints 1..={m0} are the flat outputs y_2..=y_{}",
            m0 + 1
        )
    };
    Function {
        name: Derived::JointsFromFlat(law).name(),
        doc: format!(
            "Joint states `[q, qd, qdd]` of every joint from the flat outputs under {}: {proximal_joints}, \
             the tail follows from `{}`.",
            text.source, text.arg
        ),
        args,
        result: Shape::Matrix(robot.dof(), 3),
        outputs: states,
        composed: filtered,
    }
}

/// `tail_torque_<law>`, `motor_torques_<law>` and `joints_from_flat_<law>` (and a robust law's
/// `prefilter_<law>` first).
pub(crate) fn functions(
    g: &mut Graph,
    robot: &Robot,
    syms: &Symbols,
    v: &Joints,
    rec: &Recursion,
    tl: &TailLaw<Id>,
) -> Vec<Function> {
    let m0 = rec.m0();
    let text = law_text(tl.law, robot);
    let z_arg = flat_arg(g, &text, tl.derivatives);
    let z = z_arg.vars.clone();
    let torque = apply(g, &tl.torque, &z, 0);
    let tail_angle = apply(g, &tl.angles[0], &z, 0);
    let prefilter = prefilter(g, robot, syms, tl, &z_arg);
    let filter_call = |callee: &str, with_proximal: bool| {
        prefilter.as_ref().map(|f| Composed::Filtered {
            callee: callee.into(),
            prefilter: f.name.clone(),
            with_proximal,
        })
    };
    let tail = Function {
        name: Derived::TailTorque(tl.law).name(),
        doc: format!(
            "Torque motor {} passes to the balanced tail under {}, as a linear function of the \
             derivatives of `{}`.",
            m0 + 1,
            text.source,
            text.arg
        ),
        args: vec![z_arg.clone()],
        result: Shape::Scalar,
        outputs: vec![torque],
        composed: filter_call("tail_torque_exact", false),
    };
    let what = format!("from the flat outputs under {}", text.source);
    let motors = motor_torques_function(
        g,
        rec,
        tl.law,
        &what,
        z_arg.clone(),
        &tail,
        torque,
        tail_angle,
    );
    let states = joint_states(g, v, tl, &z, m0, syms.zero);
    let joints = joints_function(
        robot,
        &text,
        tl.law,
        vec![z_arg, rec.proximal.clone()],
        states,
        filter_call("joints_from_flat_exact", true),
    );
    prefilter
        .into_iter()
        .chain([tail, motors, joints])
        .collect()
}

/// `[q, qd, qdd]` of every joint, row by row: the proximal joints are `y_2..`, the tail's
/// relative angles follow from the law's absolute ones.
fn joint_states(
    g: &mut Graph,
    v: &Joints,
    tl: &TailLaw<Id>,
    z: &[Id],
    m0: usize,
    zero: Id,
) -> Vec<Id> {
    let mut states = Vec::with_capacity(3 * (m0 + tl.angles.len()));
    let mut th_prev = [zero; 3];
    for k in 0..m0 {
        let entry = [v.q[k], v.qd[k], v.qdd[k]];
        states.extend(entry);
        for (o, x) in entry.into_iter().enumerate() {
            th_prev[o] = g.add(&[th_prev[o], x]);
        }
    }
    for angle in &tl.angles {
        for (o, prev) in th_prev.iter_mut().enumerate() {
            let thk = apply(g, angle, z, o);
            states.push(g.sub(thk, *prev));
            *prev = thk;
        }
    }
    states
}

/// Whether `robot` gets the `coulomb` law as straight-line code: one passive joint, with Coulomb
/// friction, in a robot with fixed parameters.
pub(crate) fn emits_coulomb(robot: &Robot) -> bool {
    robot.passive_count() == 1 && robot.passive[0].coulomb > 0.0 && !robot.parametric
}

/// `tail_torque_coulomb` and `motor_torques_coulomb`: the torque the last motor passes to the tail
/// under the `coulomb` law, `T_m0 = (I*_m0 / J_n) T_n - J_m0 qdd_n` with the passive joint's torque
/// `T_n = -(K_n q_n + C_n qd_n + F_n slip)`, from the planned deflection and the direction it
/// slips in (docs/physics.md, "Coulomb friction at the passive joint"); then the recursion. The
/// sign is an input, a factor of `F_n`: no branch.
pub(crate) fn coulomb_functions(
    g: &mut Graph,
    robot: &Robot,
    syms: &Symbols,
    rec: &Recursion,
) -> Vec<Function> {
    let m0 = rec.m0();
    let n = robot.dof();
    let joint = robot.passive_joint(0);
    let friction = syms.named(
        g,
        robot,
        &format!("F_{joint}"),
        &format!("`F_{joint}`: kinetic Coulomb friction of passive joint {joint}, N m."),
        crate::expr::Role::Coulomb(0),
    );
    let d: Vec<Id> = (0..5).map(|i| g.var(&format!("deflection_{i}"))).collect();
    let arg = Arg {
        name: Derived::Deflection.name(),
        shape: Shape::Vector(5),
        vars: d.clone(),
        doc: format!(
            "`[q_{n}, qd_{n}, qdd_{n}, slip, th_{m}]`: the planned deflection of passive joint {n} \
             and its derivatives, the direction it slips in (`+1.0`, `-1.0`, `0.0` at rest: the \
             sign of `qd_{n}` while it moves, and at a reversal the direction it moves next) and the \
             last motor link's absolute angle `th_{m} = {sum}`",
            m = m0 + 1,
            sum = if m0 == 0 {
                "q_1".to_string()
            } else {
                format!("q_1 + ... + q_{}", m0 + 1)
            }
        ),
    };
    let (j_m0, j_n, k) = (syms.j[m0], syms.j[n - 1], syms.stiffness[0]);
    let spring = g.mul(&[k, d[0]]);
    let kinetic = g.mul(&[friction, d[3]]);
    let mut terms = vec![spring, kinetic];
    if let Some(c) = syms.damping[0] {
        terms.push(g.mul(&[c, d[1]]));
    }
    let restoring = g.add(&terms);
    // T_m0 = -(J_m0 + J_n) / J_n (K q + C qd + F slip) - J_m0 qdd.
    let inertia = g.add(&[j_m0, j_n]);
    let ratio = g.div(inertia, j_n);
    let passed = g.mul(&[ratio, restoring]);
    let passed = g.neg(passed);
    let inertial = g.mul(&[j_m0, d[2]]);
    let torque = g.sub(passed, inertial);
    let tail = Function {
        name: Derived::TailTorque(Law::Coulomb).name(),
        doc: format!(
            "Torque motor {} passes to the balanced tail under the coulomb law (exact Coulomb \
             compensation, docs/physics.md, \"Coulomb friction at the passive joint\"): \
             `(I*_{} / J_{n}) T_{n} - J_{} qdd_{n}` with `T_{n} = -(K_{n} q + C_{n} qd + F_{n} slip)`; \
             it steps where `slip` changes.",
            m0 + 1,
            m0 + 1,
            m0 + 1
        ),
        args: vec![arg.clone()],
        result: Shape::Scalar,
        outputs: vec![torque],
        composed: None,
    };
    let what = "under the coulomb law from the planned deflection \
                (`flatarm::motion::laws::coulomb::CoulombTail`)";
    let motors = motor_torques_function(g, rec, Law::Coulomb, what, arg, &tail, torque, d[4]);
    vec![tail, motors]
}

/// The argument `tau: &[f64; n - p]`: the motor torques now.
pub(crate) fn tau_arg(g: &mut Graph, robot: &Robot) -> Arg {
    let m = robot.motors();
    Arg {
        name: "tau".into(),
        shape: Shape::Vector(m),
        vars: (0..m).map(|k| g.var(&format!("tau{}", k + 1))).collect(),
        doc: format!(
            "the {} applied now, N m (in position mode, the ones that realise the motor joints' \
             present accelerations)",
            super::motor_torques_text(m)
        ),
    }
}

/// `proximal_from_state(q, qd, tau)`: the proximal flat outputs `y_2 ..= y_(n-p)` of a state,
/// their accelerations by the forward dynamics (a solve of `M(q) qdd = ...`, which no
/// straight-line code of fixed size writes for every arm).
pub(crate) fn proximal_from_state(robot: &Robot, v: &Joints, tau: &Arg) -> Function {
    let m0 = robot.motors() - 1;
    let doc = if m0 == 0 {
        "The proximal flat outputs of a measured state: none, this arm has one motor (the \
         tail's flat output is `flat_from_state_<law>`)."
            .to_string()
    } else {
        format!(
            "The proximal flat outputs `y_2..=y_{}` of a measured state: `[q, qd, qdd]` of joints \
             1..={m0}, the angles and velocities as measured, the accelerations that the present \
             torques give by the forward dynamics `M(q) qdd = [tau; passive torques] - b(q, qd) - \
             g(q)` (a Cholesky solve, `::flatarm::math::proximal_from_state`). With \
             `flat_from_state_<law>` it inverts `joints_from_flat_<law>` and `motor_torques_<law>` \
             (docs/physics.md, \"From a measured state to the flat outputs\").",
            m0 + 1
        )
    };
    Function {
        name: Derived::ProximalFromState.name(),
        doc,
        args: vec![v.q_arg(), v.qd_arg(), tau.clone()],
        result: Shape::Matrix(m0, 3),
        outputs: Vec::new(),
        composed: (m0 > 0).then_some(Composed::ForwardDynamics),
    }
}

/// The head of `flat_from_state_<law>`'s doc: what it computes and how.
fn from_state_doc(tl: &TailLaw<Id>, text: &LawText, name: &str) -> String {
    format!(
        "The planned flat output's derivatives `[z, z', ..., z^({})]` under {} from a measured \
         state (the angles `q`, velocities `qd` and the motor torques now): the inverse of \
         `joints_from_flat_{name}` and `motor_torques_{name}` at one instant, for a replan from any \
         state (docs/physics.md, \"From a measured state to the flat outputs\"). From the tip \
         inward, each passive joint's deflection rate and the torque into the next link give two \
         more derivatives; the proximal flat outputs are `proximal_from_state`.",
        tl.derivatives, text.source
    )
}

/// A robust law's argument `free`: the derivatives `d_exact + 1 ..= derivatives` of `z` that a
/// state leaves free.
fn free_arg(free_vars: &[Id], d_exact: usize, derivatives: usize) -> Arg {
    let free = free_vars.len();
    Arg {
        name: "free".into(),
        shape: Shape::Vector(free),
        vars: free_vars.to_vec(),
        doc: format!(
            "`[z^({}), ..., z^({derivatives})]`: the {free} highest derivatives, which a state \
             leaves free (the pre-filter's own state): a running plan's to continue it smoothly, \
             or zeros",
            d_exact + 1,
        ),
    }
}

/// `flat_from_state_<law>(q, qd, tau[, free])` for the laws on the damped flat output: the
/// inverse of the tail's relations at one instant (`flatarm_core::tail::exact_from_measurement`,
/// docs/physics.md, "From a measured state to the flat outputs"); `None` for the paper's
/// truncated laws, whose relations do not hold on the damped arm. A robust law's is the exact
/// law's with the pre-filter undone (`exact` holds the exact law's outputs, derived first).
#[allow(clippy::too_many_arguments)]
pub(crate) fn flat_from_state(
    g: &mut Graph,
    robot: &Robot,
    syms: &Symbols,
    v: &Joints,
    rec: &Recursion,
    tl: &TailLaw<Id>,
    tau: &Arg,
    exact: &Option<Vec<Id>>,
) -> Option<Function> {
    let p = robot.passive_count();
    // Only the laws on the damped flat output have an inverse.
    free_derivatives(tl.law, p)?;
    let n = robot.dof();
    let m0 = rec.m0();
    let sym = tail_symbols(robot, syms);
    let text = law_text(tl.law, robot);
    let name = tl.law.suffix().to_string();
    let d_exact = Law::Exact.derivatives(p);
    let mut args = vec![v.q_arg(), v.qd_arg(), tau.clone()];
    let doc_head = from_state_doc(tl, &text, &name);
    let (outputs, composed, doc) = match tl.law {
        Law::Exact => {
            let gravity = rec.tail_gravity(g, v.th[m0]);
            let torque = g.sub(tau.vars[m0], gravity);
            let m = TailMeasurement {
                th_n: v.th[n - 1],
                thd_n: v.w[n - 1],
                q: v.q[m0 + 1..].to_vec(),
                qd: v.qd[m0 + 1..].to_vec(),
                torque,
            };
            (exact_from_measurement(g, &sym, &m), None, doc_head)
        }
        Law::Robust { order, mode } => {
            let exact = exact.as_ref()?;
            let free_vars: Vec<Id> = (d_exact + 1..=tl.derivatives)
                .map(|i| g.var(&format!("z_{i}")))
                .collect();
            args.push(free_arg(&free_vars, d_exact, tl.derivatives));
            let full = robust_from_exact(g, &sym, order, mode, exact, &free_vars);
            let composed = Composed::FromExact {
                callee: Derived::FlatFromState(Law::Exact).name(),
                prefilter: Derived::Prefilter(tl.law).name(),
                coefficients: robust_prefilter(g, &sym, order, mode),
                exact: d_exact + 1,
            };
            let doc = format!(
                "{doc_head} The exact law's `w = (D(s) / D(0))^{} z` comes from \
                 `flat_from_state_exact`; `z` then from `z^(j) = w^(j) - sum_(m >= 1) F_m \
                 z^(j+m)` downward, `F` the pre-filter.",
                order - 1
            );
            (full, Some(composed), doc)
        }
        _ => return None,
    };
    Some(Function {
        name: Derived::FlatFromState(tl.law).name(),
        doc,
        args,
        result: Shape::Vector(tl.derivatives + 1),
        outputs,
        composed,
    })
}
