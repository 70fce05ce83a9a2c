//! A `#![no_std]` crate that uses a generated robot, as firmware would.
//!
//! It defines its own `#[panic_handler]`. A panic handler may exist only once in a crate graph, and
//! `std` brings its own, so this crate fails to build ("found duplicate lang item `panic_impl`")
//! as soon as anything it depends on (flatarm, or a dependency of flatarm) links `std`: building
//! it at all shows that `flatarm` with `default-features = false` is `no_std`. The
//! `tripwire-std` feature pulls `std` in on purpose, to show that the check fires.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "tripwire-std")]
extern crate std;

use flatarm::FlatRobot;

// Source-relative path (it starts with `../`): from tests/nostd/src/ to the workspace's robots/.
flatarm::flat_robot!("../../../robots/4dof.yaml");

/// The 4-DOF mass matrix at `q` (paper eq. 1).
pub fn mass_matrix(q: &[f64; 4]) -> [[f64; 4]; 4] {
    Paper4dof::mass_matrix(q)
}

/// The 4-DOF open-loop motor torques from the flat outputs, with first-order friction
/// compensation (paper eqs. 14-15).
pub fn motor_torques(y1: &[f64; 6], proximal: &[[f64; 3]; 2]) -> [f64; 3] {
    Paper4dof::motor_torques_first_order(y1, proximal)
}

/// The same robot through the `FlatRobot` trait, with slices (the `no_std` runtime's interface):
/// the Coriolis vector into `b`, and the end-effector position.
pub fn coriolis_and_tip(q: &[f64], qd: &[f64], b: &mut [f64]) -> [f64; 2] {
    Paper4dof.coriolis(q, qd, b);
    Paper4dof.tip(q)
}

/// Natural frequency of the tail (paper eq. 19), rad/s, recomputed from the tail inertias and the
/// spring with `flatarm::math::sqrt` (libm: there is no `f64::sqrt` without std).
pub fn natural_frequency() -> f64 {
    let [i1, i2] = Paper4dof::TAIL_INERTIAS;
    let k = Paper4dof::PASSIVE_JOINTS[0].stiffness;
    flatarm::math::sqrt(k * i1 / (i2 * (i1 - i2)))
}

/// An online replan of the 4-DOF from a measured state, a stop from half-way, and its torques
/// half-way through the stop (no_std, no allocation: `flatarm::motion::online`).
pub fn replan_and_stop(
    q: [f64; 4],
    qd: [f64; 4],
    tau: [f64; 3],
    target: [f64; 4],
) -> Option<[f64; 3]> {
    let mut online =
        flatarm::motion::online::Online::<_, 4, 3>::new(&Paper4dof, flatarm::Law::Exact, 11, 5).ok()?;
    online
        .replan(&flatarm::motion::online::State { q, qd, tau }, &target, 1.0)
        .ok()?;
    let stop = online
        .stop(flatarm::motion::online::Start::Plan(0.5), &Paper4dof::MOTOR_LIMITS)
        .ok()?;
    online.sample(stop / 2.0).ok().map(|s| s.tau)
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
