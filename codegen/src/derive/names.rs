//! The derived functions by what they compute, and the one rule for their Rust names: the
//! generator names what it derives through [`Derived::name`], and a consumer (the command line's
//! run-time model, the datasheet's equations) finds a function by [`Model::derived`] rather than
//! by spelling its name.

use super::{Function, Law, Model};

/// A function the generator derives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derived {
    /// `M(q)`.
    MassMatrix,
    /// `b(q, qd)`.
    Coriolis,
    /// `g(q)`.
    Gravity,
    /// The passive joints' spring and damper torques.
    PassiveTorques,
    /// The end effector's position.
    Tip,
    /// The motor-torque recursion from the tip over the proximal flat outputs.
    ProximalTorques,
    /// The proximal flat outputs of a measured state.
    ProximalFromState,
    /// The coulomb law's planned deflection.
    Deflection,
    /// A law's torque into the tail.
    TailTorque(Law),
    /// A law's motor torques.
    MotorTorques(Law),
    /// A law's joint states from the flat outputs.
    JointsFromFlat(Law),
    /// A law's flat outputs from a measured state.
    FlatFromState(Law),
    /// A robust law's pre-filter.
    Prefilter(Law),
}

impl Derived {
    /// The Rust name of the function: `mass_matrix`, `motor_torques_exact`, ...
    pub fn name(self) -> String {
        let fixed = match self {
            Derived::MassMatrix => "mass_matrix",
            Derived::Coriolis => "coriolis",
            Derived::Gravity => "gravity",
            Derived::PassiveTorques => "passive_torques",
            Derived::Tip => "tip",
            Derived::ProximalTorques => "proximal_torques",
            Derived::ProximalFromState => "proximal_from_state",
            Derived::Deflection => "deflection",
            Derived::TailTorque(l) => return format!("tail_torque_{}", l.suffix()),
            Derived::MotorTorques(l) => return format!("motor_torques_{}", l.suffix()),
            Derived::JointsFromFlat(l) => return format!("joints_from_flat_{}", l.suffix()),
            Derived::FlatFromState(l) => return format!("flat_from_state_{}", l.suffix()),
            Derived::Prefilter(l) => return format!("prefilter_{}", l.suffix()),
        };
        fixed.to_string()
    }
}

impl Model {
    /// The derived function `which`, if the model has it (a law's functions exist only for the
    /// laws it emits).
    pub fn derived(&self, which: Derived) -> Option<&Function> {
        self.function(&which.name())
    }
}
