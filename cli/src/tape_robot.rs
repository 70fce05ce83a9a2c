//! A robot loaded at run time from any YAML file: the same derived model that `flat_robot!`
//! emits as Rust, evaluated through compiled expression tapes, so the command line needs no
//! recompilation.

use flatarm::{FlatRobot, Law, Spec};
use flatarm_codegen::derive::{Derived, Function};
use flatarm_codegen::expr::{Node, Tape};
use flatarm_codegen::{Error, Model};
use std::cell::RefCell;

thread_local! {
    /// The tapes' variables and scratch, per thread, so that a run-time model is `Sync` (the
    /// parallel sweeps share one between threads) and evaluates without allocating.
    static WORK: RefCell<(Vec<f64>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}
use std::path::Path;

/// One derived function ready to evaluate.
#[derive(Clone, Debug)]
struct Compiled {
    tape: Tape,
    /// For each argument, the variable slot of each of its entries.
    slots: Vec<Vec<usize>>,
}

impl Compiled {
    fn new(model: &Model, f: &Function) -> Self {
        let slots = f
            .args
            .iter()
            .map(|a| {
                a.vars
                    .iter()
                    .map(|v| match model.graph.node(*v) {
                        Node::Var(i) => *i as usize,
                        _ => usize::MAX,
                    })
                    .collect()
            })
            .collect();
        Compiled {
            tape: Tape::compile(&model.graph, &f.outputs),
            slots,
        }
    }
}

/// A robot whose dynamics are evaluated from its derived model at run time.
#[derive(Debug)]
pub struct TapeRobot {
    model: Model,
    mass_matrix: Compiled,
    coriolis: Compiled,
    gravity: Compiled,
    tip: Compiled,
    proximal_torques: Compiled,
    /// The emitted laws, with their `motor_torques_<law>` and `joints_from_flat_<law>` (the
    /// `coulomb` law, last when emitted, has no joint states).
    laws: Vec<Law>,
    law_torques: Vec<Compiled>,
    law_joints: Vec<Compiled>,
    /// `flat_from_state_<law>` of the laws that have one (the exact and robust laws).
    law_states: Vec<Option<Compiled>>,
    /// Number of tape variables.
    nvars: usize,
}

impl TapeRobot {
    /// Loads, checks and derives the robot in `path` (`display` names it in messages); the file
    /// is read within [`crate::io::read_text`]'s bounds.
    pub fn load(path: &Path, display: &str) -> Result<Self, Error> {
        let text = crate::io::read_text(path).map_err(|e| {
            Error::single(
                display,
                "",
                e.line().map(|l| (l, 1)),
                format!("cannot read the robot description: {}", e.reason()),
            )
        })?;
        Ok(Self::new(flatarm_codegen::from_yaml(&text, display)?))
    }

    /// Wraps a derived model.
    pub fn new(model: Model) -> Self {
        let compile = |which: Derived| {
            let f = model
                .derived(which)
                .unwrap_or_else(|| unreachable!("the generator always derives {which:?}"));
            Compiled::new(&model, f)
        };
        let mut laws: Vec<Law> = model.laws().collect();
        let law_joints = laws
            .iter()
            .map(|&l| compile(Derived::JointsFromFlat(l)))
            .collect();
        // The coulomb law has motor torques from the planned deflection, and no joint states.
        if model.coulomb {
            laws.push(Law::Coulomb);
        }
        let law_torques = laws
            .iter()
            .map(|&l| compile(Derived::MotorTorques(l)))
            .collect();
        // The coulomb law has no flat_from_state (its planned signal is the deflection).
        let law_states = laws
            .iter()
            .map(|&l| (model.derived(Derived::FlatFromState(l))).map(|f| Compiled::new(&model, f)))
            .collect();
        let nvars = model.graph.vars().len();
        TapeRobot {
            mass_matrix: compile(Derived::MassMatrix),
            coriolis: compile(Derived::Coriolis),
            gravity: compile(Derived::Gravity),
            tip: compile(Derived::Tip),
            proximal_torques: compile(Derived::ProximalTorques),
            laws,
            law_torques,
            law_joints,
            law_states,
            nvars,
            model,
        }
    }

    /// The derived model (balance report, constants, formulas).
    pub fn model(&self) -> &Model {
        &self.model
    }

    fn run(&self, f: &Compiled, args: &[&[f64]], out: &mut [f64]) {
        WORK.with_borrow_mut(|(vars, scratch)| {
            // Entries this call does not set are left from an earlier call (of this model or
            // another): the tape reads only the variables of its own arguments.
            if vars.len() < self.nvars {
                vars.resize(self.nvars, 0.0);
            }
            for (slots, values) in f.slots.iter().zip(args) {
                for (&s, &v) in slots.iter().zip(values.iter()) {
                    if let Some(x) = vars.get_mut(s) {
                        *x = v;
                    }
                }
            }
            f.tape.eval(vars, scratch, out);
        });
    }

    fn law_index(&self, law: Law) -> Option<usize> {
        let law = law.normalized();
        self.laws.iter().position(|l| *l == law)
    }
}

impl FlatRobot for TapeRobot {
    fn spec(&self) -> Spec<'_> {
        self.model.robot.spec()
    }

    fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
        self.run(&self.mass_matrix, &[q], m);
    }

    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
        self.run(&self.coriolis, &[q, qd], b);
    }

    fn gravity(&self, q: &[f64], g: &mut [f64]) {
        self.run(&self.gravity, &[q], g);
    }

    fn tip(&self, q: &[f64]) -> [f64; 2] {
        let mut out = [0.0; 2];
        self.run(&self.tip, &[q], &mut out);
        out
    }

    fn motor_torques(
        &self,
        proximal: &[[f64; 3]],
        tail_torque: f64,
        tail_angle: f64,
        tau: &mut [f64],
    ) {
        let flat = proximal.as_flattened();
        self.run(
            &self.proximal_torques,
            &[flat, &[tail_torque], &[tail_angle]],
            tau,
        );
    }

    fn motor_limits(&self) -> &[flatarm::MotorLimit] {
        &self.model.robot.motor_limits
    }

    fn emitted_laws(&self) -> &[Law] {
        &self.laws
    }

    fn law_motor_torques(
        &self,
        law: Law,
        z: &[f64],
        proximal: &[[f64; 3]],
        tau: &mut [f64],
    ) -> bool {
        let Some(i) = self.law_index(law) else {
            return false;
        };
        self.run(&self.law_torques[i], &[z, proximal.as_flattened()], tau);
        true
    }

    fn law_joints(
        &self,
        law: Law,
        z: &[f64],
        proximal: &[[f64; 3]],
        joints: &mut [[f64; 3]],
    ) -> bool {
        let Some(i) = self.law_index(law) else {
            return false;
        };
        let Some(f) = self.law_joints.get(i) else {
            return false;
        };
        self.run(f, &[z, proximal.as_flattened()], joints.as_flattened_mut());
        true
    }

    fn law_flat_from_state(
        &self,
        law: Law,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        free: &[f64],
        z: &mut [f64],
    ) -> bool {
        let Some(Some(f)) = self.law_index(law).map(|i| &self.law_states[i]) else {
            return false;
        };
        self.run(f, &[q, qd, tau, free], z);
        true
    }

    /// The forward dynamics by the model's M, b, g (the tapes) and a Cholesky solve.
    fn proximal_from_state(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        proximal: &mut [[f64; 3]],
    ) -> bool {
        let mut qdd = vec![0.0; q.len()];
        if flatarm::motion::simulate::forward_dynamics(self, q, qd, tau, &mut qdd).is_err() {
            qdd.fill(f64::NAN);
        }
        for (k, row) in proximal.iter_mut().enumerate() {
            *row = [q[k], qd[k], qdd[k]];
        }
        true
    }
}
