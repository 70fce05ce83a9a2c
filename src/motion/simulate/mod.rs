//! Forward dynamics and simulation of the full nonlinear model of any [`FlatRobot`].
//!
//! The model is
//!
//! ```text
//! M(q) qdd = tau - b(q, qd) - g(q) - K q - C qd
//! ```
//!
//! with `tau` holding the motor torques in entries `0..n-p` and zero in the passive entries, and
//! `K`, `C` diagonal with the stiffness and damping of the passive joints (the last `p` joints)
//! and zero elsewhere. `M`, `b` and `g` come from the robot's own [`FlatRobot`] functions, so a
//! simulation exercises exactly the code being checked; the passive joints come from
//! [`FlatRobot::spec`]. The accelerations are solved with a Cholesky factorisation of `M`
//! (`nalgebra`), never an inverse; an `M` that is not finite, not symmetric or not positive
//! definite is an error ([`SimError::MassMatrix`]).
//!
//! [`integrate`] is an adaptive Dormand-Prince 5(4) integrator (the 5th-order solution is
//! propagated, the embedded 4th-order one estimates the error) whose step follows the error
//! control alone: output times between steps are filled in by its 4th-order dense output, so
//! finer output costs no extra steps. It never steps across a breakpoint of the input (it stops
//! there exactly and restarts with a fresh derivative) and ends exactly at the last output time.
//! [`simulate`] uses it on the state `[q, qd, W_motor, D_damper, W_gravity]`: the energy
//! integrals are integrated as extra ODE states, so they are as accurate as the motion itself.
//!
//! # Dry friction
//! A passive joint with Coulomb friction `F` (and stiction `F_s >= F`, [`crate::PassiveJoint`])
//! adds `-F sgn(qd_j)` to its row while it slips, and sticks (`qd_j = qdd_j = 0`, held by up to
//! `F_s`) while the rest of the arm pulls on it with less. Both simulators integrate each mode as
//! a smooth ODE and locate the switches as state events on the dense output: a slipping joint
//! that stops sticks or reverses, a stuck one breaks away when its holding torque exceeds `F_s`
//! (docs/friction.md, "How the simulator models it"). The friction's dissipation
//! `D_friction = ∫ sum F_j |qd_j| dt` is a fourth ledger integral.
//!
//! # Feedback and prescribed motion
//! An input may depend on the state: the simulator asks for torques through
//! [`TorqueInput::torques_with_state`]. [`Servo`] is such an input, a PD loop on the motor joints
//! around a feedforward torque that follows a [`MotorReference`] (`q`, `qd`, `qdd` of the motor
//! joints as functions of time). [`simulate_prescribed`] is the limit of an infinitely stiff
//! servo, ideal position control: the motor joints follow the reference exactly, the passive
//! joints are solved from the passive rows of the model ([`hybrid_dynamics`]), and the motor
//! torques that realise the motion are recorded in the same [`Trajectory`] as a simulation under
//! torques, so everything that reads trajectories works on both.
//!
//! # Energy ledger
//! Along any solution of the model,
//!
//! ```text
//! d/dt (T + V_el + V_g) = tau . qd - sum c_j qd_j^2        (T = 1/2 qd^T M qd)
//! ```
//!
//! (less `sum F_j |qd_j|` with dry friction), so `W_motor - D_damper - D_friction =
//! Δ(T + V_el + V_g)` with `W_motor = ∫ tau . qd dt` over the motors and
//! `D_damper = ∫ sum c_j qd_j^2 dt` over the passive joints. [`Trajectory::energies`] evaluates
//! `T` with the robot's own `M`, `V_el = 1/2 sum k_j q_j^2`, and `V_g` with
//! [`newton_euler::potential_energy`] computed from the [`Spec`] (the trait exposes `g = dV/dq`,
//! not `V`). The integrated `W_gravity = ∫ qd . g(q) dt` uses the robot's `g` and must equal
//! `ΔV_g`: [`EnergyBalance::gravity_mismatch`] flags a `g` that is not the gradient of the spec's
//! potential. The balance as a whole holds only if `b` is consistent with `M` (`qd . b = 1/2
//! qd^T Mdot qd`), so it is a check of the robot's dynamics as well as of the integrator.
//!
//! [`FlatRobot`]: crate::FlatRobot
//! [`FlatRobot::spec`]: crate::FlatRobot::spec
//! [`Spec`]: crate::Spec
//! [`newton_euler::potential_energy`]: crate::model::newton_euler::potential_energy

mod dynamics;
mod energy;
mod error;
mod friction;
mod input;
mod integrator;
mod prescribed;
mod run;
mod sampled_reference;
mod servo;
#[cfg(test)]
mod test_util;

pub use dynamics::{forward_dynamics, hybrid_dynamics};
pub use energy::{Energy, EnergyBalance, elastic_energy, kinetic_energy, potential_energy};
pub use error::{MassMatrixProblem, SimError};
pub use input::{
    AfterEnd, MotorReference, SampledProfile, TorqueInput, WithBreakpoints, ZeroTorque,
};
pub use integrator::{IntegratorOptions, Stats, integrate};
pub use prescribed::simulate_prescribed;
pub use run::{MAX_SAMPLES, Sample, SimOptions, Trajectory, simulate};
pub use sampled_reference::SampledReference;
pub use servo::Servo;
