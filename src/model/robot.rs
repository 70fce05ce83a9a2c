//! The trait that generated robots implement, so that planning and simulation are written once
//! for all of them. The description types and conventions are `flatarm-core`'s ([`Spec`]).

pub use flatarm_core::{Law, MotorLimit, Spec};

/// How many points [`FlatRobot::law_motor_torques_lanes`] evaluates in one call: the online
/// planner's grids are filled this many times at once.
pub const LANES: usize = 8;

/// A differentially flat arm whose dynamics flatarm can evaluate.
///
/// Generated robots (`flat_robot!`) implement it with straight-line code; the command line
/// implements it by evaluating the same derived model at run time. Slices have the lengths the
/// [`Spec`] implies (`n` joints, `n-p` motors, `n-p-1` proximal flat outputs); implementations copy
/// what fits and never panic on a wrong length, so callers must pass the right lengths.
pub trait FlatRobot {
    /// The arm's physical description.
    fn spec(&self) -> Spec<'_>;

    /// Mass matrix `M(q)` in relative joint angles (paper eq. 1), row-major `n x n` into `m`.
    fn mass_matrix(&self, q: &[f64], m: &mut [f64]);

    /// Coriolis and centrifugal vector `b(q, qd)` (paper eq. 1), length `n`.
    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]);

    /// Gravity vector `g(q)` (paper eq. 1), length `n`; zero in a horizontal plane.
    fn gravity(&self, q: &[f64], g: &mut [f64]);

    /// End-effector (tip of the last link) position `[x, y]` in the base frame, m.
    fn tip(&self, q: &[f64]) -> [f64; 2];

    /// Motor torques `tau_1 ..= tau_{n-p}` through the recursion from the tip (paper eqs. 6, 15).
    ///
    /// `proximal[i] = [q, qd, qdd]` of joint `i+1` for the joints `1..=n-p-1` (the flat outputs
    /// `y_2 ..= y_{n-p}` and their first two derivatives); `tail_torque` is the torque that the
    /// last motor (joint `n-p`) passes to the balanced tail, `J_{n-p} thdd_{n-p} + tau_{n-p+1}`,
    /// as a torque law computes it from `y1`; `tail_angle` is the absolute angle `th_{n-p}`
    /// (used only by the gravity term `g S_(n-p) cos(th_(n-p))` of an unbalanced link 1 when
    /// `n-p = 1`, which implementations add to every motor torque).
    fn motor_torques(
        &self,
        proximal: &[[f64; 3]],
        tail_torque: f64,
        tail_angle: f64,
        tau: &mut [f64],
    );

    /// The limits of the motors of joints `1 ..= n-p`, as the description gives them (the YAML's
    /// `motors`); empty when the type knows none, which means no limit.
    fn motor_limits(&self) -> &[MotorLimit] {
        &[]
    }

    /// The torque laws this type evaluates with its own generated code. The runtime prefers them
    /// ([`FlatRobot::law_motor_torques`]) and derives any other law itself, from [`Spec`].
    fn emitted_laws(&self) -> &[Law] {
        &[]
    }

    /// The motor torques `tau_1 ..= tau_{n-p}` under `law` from its planned flat output `z`
    /// (`z[d]` its `d`-th derivative, `d = 0 ..= law.derivatives(p)`) and the proximal flat
    /// outputs, by the type's generated code. `false` (and `tau` untouched) when the type does not
    /// emit `law`.
    fn law_motor_torques(
        &self,
        law: Law,
        z: &[f64],
        proximal: &[[f64; 3]],
        tau: &mut [f64],
    ) -> bool {
        let _ = (law, z, proximal, tau);
        false
    }

    /// [`FlatRobot::law_motor_torques`] at [`LANES`] points at once, lane `l` of each array the
    /// `l`-th point's: `z[d][l]`, `proximal[k][o][l]` (`o` = 0, 1, 2: angle, speed and
    /// acceleration) into `tau[i][l]`. One call and one look-up of `law` for all of them, where
    /// `law_motor_torques` costs a call through the law table per point. `false` (and `tau`
    /// untouched) when the type does not emit `law` this way; the caller then takes the points
    /// one at a time.
    fn law_motor_torques_lanes(
        &self,
        law: Law,
        z: &[[f64; LANES]],
        proximal: &[[[f64; LANES]; 3]],
        tau: &mut [[f64; LANES]],
    ) -> bool {
        let _ = (law, z, proximal, tau);
        false
    }

    /// `[q, qd, qdd]` of every joint under `law` from the same inputs as
    /// [`FlatRobot::law_motor_torques`], by the type's generated code; `false` when the type does
    /// not emit `law`.
    fn law_joints(
        &self,
        law: Law,
        z: &[f64],
        proximal: &[[f64; 3]],
        joints: &mut [[f64; 3]],
    ) -> bool {
        let _ = (law, z, proximal, joints);
        false
    }

    /// The planned flat output's derivatives `0 ..= law.derivatives(p)` under `law` from a
    /// measured state (`q`, `qd`: length `n`; `tau`: the `n - p` motor torques now) into `z`, by
    /// the type's generated `flat_from_state_<law>` (docs/physics.md, "From a measured state to
    /// the flat outputs"). `free` holds the `2p (R - 1)` highest derivatives that a robust law's
    /// state leaves free (empty for the exact law). `false` (and `z` untouched) when the type
    /// does not emit the law's inverse (the paper's truncated laws have none).
    fn law_flat_from_state(
        &self,
        law: Law,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        free: &[f64],
        z: &mut [f64],
    ) -> bool {
        let _ = (law, q, qd, tau, free, z);
        false
    }

    /// The proximal flat outputs `[q, qd, qdd]` of joints `1 ..= n-p-1` of a measured state, the
    /// accelerations by the forward dynamics under the torques `tau`, by the type's generated
    /// `proximal_from_state`; `false` when the type has none.
    fn proximal_from_state(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        proximal: &mut [[f64; 3]],
    ) -> bool {
        let _ = (q, qd, tau, proximal);
        false
    }
}
