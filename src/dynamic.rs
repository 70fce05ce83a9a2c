//! A robot loaded at run time from any YAML file: the same derived model that `flat_robot!`
//! emits as Rust, evaluated through compiled expression tapes, so the command line needs no
//! recompilation.

use crate::{FlatRobot, Link, PassiveJoint, Spec};
use flatarm_codegen::derive::Function;
use flatarm_codegen::expr::{Node, Tape};
use flatarm_codegen::{Error, Model};
use std::cell::RefCell;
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
pub struct DynamicRobot {
    model: Model,
    links: Vec<Link>,
    passive: Vec<PassiveJoint>,
    mass_matrix: Compiled,
    coriolis: Compiled,
    gravity: Compiled,
    tip: Compiled,
    proximal_torques: Compiled,
    work: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl DynamicRobot {
    /// Loads, checks and derives the robot in `path` (`display` names it in messages).
    pub fn load(path: &Path, display: &str) -> Result<Self, Error> {
        Ok(Self::new(flatarm_codegen::load(path, display)?))
    }

    /// Wraps a derived model.
    pub fn new(model: Model) -> Self {
        let r = &model.robot;
        let links = r
            .links
            .iter()
            .map(|l| Link {
                mass: l.mass,
                inertia: l.inertia,
                length: l.length,
                com: l.com,
                counterweight_mass: l.counterweight_mass,
                counterweight_distance: l.counterweight_distance,
            })
            .collect();
        let passive = r
            .passive
            .iter()
            .map(|p| PassiveJoint {
                stiffness: p.stiffness,
                damping: p.damping,
            })
            .collect();
        let compile = |name: &str| {
            let f = model
                .function(name)
                .unwrap_or_else(|| unreachable!("the generator always derives `{name}`"));
            Compiled::new(&model, f)
        };
        let (mass_matrix, coriolis, gravity, tip, proximal_torques) = (
            compile("mass_matrix"),
            compile("coriolis"),
            compile("gravity"),
            compile("tip"),
            compile("proximal_torques"),
        );
        let nvars = model.graph.vars().len();
        DynamicRobot {
            model,
            links,
            passive,
            mass_matrix,
            coriolis,
            gravity,
            tip,
            proximal_torques,
            work: RefCell::new((vec![0.0; nvars], Vec::new())),
        }
    }

    /// The derived model (balance report, constants, formulas).
    pub fn model(&self) -> &Model {
        &self.model
    }

    fn run(&self, f: &Compiled, args: &[&[f64]], out: &mut [f64]) {
        let mut work = self.work.borrow_mut();
        let (vars, scratch) = &mut *work;
        for (slots, values) in f.slots.iter().zip(args) {
            for (&s, &v) in slots.iter().zip(values.iter()) {
                if let Some(x) = vars.get_mut(s) {
                    *x = v;
                }
            }
        }
        f.tape.eval(vars, scratch, out);
    }
}

impl FlatRobot for DynamicRobot {
    fn spec(&self) -> Spec<'_> {
        Spec {
            name: &self.model.robot.name,
            links: &self.links,
            passive: &self.passive,
            gravity: self.model.robot.gravity,
        }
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
}
