//! The energy ledger: kinetic, elastic and gravitational energy of a trajectory, and how well the
//! integrated work terms balance them.

use super::run::Trajectory;
use crate::model::newton_euler;
use crate::{FlatRobot, Spec};

/// The energies of the arm at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// Time, s.
    pub t: f64,
    /// Kinetic energy `1/2 qd^T M qd` with the robot's `M`, J.
    pub kinetic: f64,
    /// Spring energy `1/2 sum k_j q_j^2`, J.
    pub elastic: f64,
    /// Gravitational potential energy from the spec ([`newton_euler::potential_energy`]), J.
    pub potential: f64,
    /// Motor work since the start, J.
    pub motor_work: f64,
    /// Damper dissipation since the start, J.
    pub damper_dissipation: f64,
    /// `∫ qd . g dt` since the start, J.
    pub gravity_work: f64,
    /// Dry-friction dissipation since the start, J.
    pub friction_dissipation: f64,
}

impl Energy {
    /// `kinetic + elastic + potential`.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.elastic + self.potential
    }
}

/// How well a trajectory satisfies the energy ledger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyBalance {
    /// Largest `|(W_motor - D_damper - D_friction) - Δ(T + V_el + V_g)|` over the samples, J.
    pub max_residual: f64,
    /// Largest `|ΔV_g - W_gravity|` over the samples, J.
    pub gravity_mismatch: f64,
    /// Energy scale: the largest `|T| + |V_el| + |ΔV_g| + |W_motor| + |D_damper| +
    /// |D_friction|` over the samples, J.
    pub scale: f64,
}

impl EnergyBalance {
    /// `max_residual / scale` (0 when nothing moves).
    pub fn relative(&self) -> f64 {
        if self.scale > 0.0 {
            self.max_residual / self.scale
        } else {
            0.0
        }
    }
}

impl Trajectory {
    /// The energies at every sample; `robot` must be the simulated one.
    pub fn energies<R: FlatRobot + ?Sized>(&self, robot: &R) -> Vec<Energy> {
        let spec = robot.spec();
        self.samples
            .iter()
            .map(|s| Energy {
                t: s.t,
                kinetic: kinetic_energy(robot, &s.q, &s.qd),
                elastic: elastic_energy(&spec, &s.q),
                potential: potential_energy(&spec, &s.q),
                motor_work: s.motor_work,
                damper_dissipation: s.damper_dissipation,
                gravity_work: s.gravity_work,
                friction_dissipation: s.friction_dissipation,
            })
            .collect()
    }

    /// Checks `W_motor - D_damper - D_friction = Δ(T + V_el + V_g)` over the whole trajectory.
    pub fn energy_balance<R: FlatRobot + ?Sized>(&self, robot: &R) -> EnergyBalance {
        let e = self.energies(robot);
        let mut out = EnergyBalance {
            max_residual: 0.0,
            gravity_mismatch: 0.0,
            scale: 0.0,
        };
        let Some(e0) = e.first().copied() else {
            return out;
        };
        for x in &e {
            let dv = x.potential - e0.potential;
            let r = (x.motor_work - x.damper_dissipation - x.friction_dissipation)
                - (x.mechanical() - e0.mechanical());
            out.max_residual = out.max_residual.max(r.abs());
            out.gravity_mismatch = out.gravity_mismatch.max((dv - x.gravity_work).abs());
            let s = x.kinetic.abs()
                + x.elastic.abs()
                + dv.abs()
                + x.motor_work.abs()
                + x.damper_dissipation.abs()
                + x.friction_dissipation.abs();
            out.scale = out.scale.max(s);
        }
        out
    }
}
/// Kinetic energy `1/2 qd^T M(q) qd` with the robot's own mass matrix (lengths as the robot
/// implies; missing entries read as zero).
pub fn kinetic_energy<R: FlatRobot + ?Sized>(robot: &R, q: &[f64], qd: &[f64]) -> f64 {
    let n = robot.spec().dof();
    let mut m = vec![0.0; n * n];
    robot.mass_matrix(q, &mut m);
    let v = |i: usize| qd.get(i).copied().unwrap_or(0.0);
    let mut t = 0.0;
    for i in 0..n {
        for j in 0..n {
            t += v(i) * m[i * n + j] * v(j);
        }
    }
    0.5 * t
}

/// Spring energy `1/2 sum k_j q_j^2` of the passive joints ([`newton_euler::elastic_energy`]).
pub fn elastic_energy(spec: &Spec, q: &[f64]) -> f64 {
    newton_euler::elastic_energy(spec, q)
}

/// Gravitational potential energy computed from the spec's bodies
/// ([`newton_euler::potential_energy`]).
pub fn potential_energy(spec: &Spec, q: &[f64]) -> f64 {
    newton_euler::potential_energy(spec, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::simulate::test_util::three_link_vertical;
    use crate::motion::simulate::{
        AfterEnd, SampledProfile, SimOptions, forward_dynamics, simulate,
    };

    #[test]
    fn energy_balance_three_link_vertical() {
        let r = three_link_vertical();
        let input = |t: f64, tau: &mut [f64]| {
            tau[0] = 6.0 + 2.0 * (3.0 * t).sin();
            tau[1] = 1.0 * (5.0 * t).cos();
        };
        let traj = simulate(
            &r,
            &input,
            &[-1.2, 0.4, 0.2],
            &[0.5, 0.0, -1.0],
            3.0,
            &Default::default(),
        )
        .unwrap();
        assert_eq!(traj.samples.len(), 3001);
        assert_eq!(traj.samples[3000].t, 3.0);
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-8, "{bal:?} rel {:e}", bal.relative());
        assert!(bal.gravity_mismatch < 1e-8 * bal.scale, "{bal:?}");
        let last = traj.samples.last().unwrap();
        assert!(last.motor_work.abs() > 0.1 && last.damper_dissipation > 1e-3);
        assert_eq!(last.tau, vec![6.0 + 2.0 * 9.0f64.sin(), 15.0f64.cos()]);
        // The equations of motion hold at every sample: ID(q, qd, qdd) + K q + C qd = tau.
        let spec = r.spec();
        for s in traj.samples.iter().step_by(97) {
            let mut qdd = [0.0; 3];
            forward_dynamics(&r, &s.q, &s.qd, &s.tau, &mut qdd).unwrap();
            let id = newton_euler::inverse_dynamics_checked(&spec, &s.q, &s.qd, &qdd).unwrap();
            let want = [s.tau[0], s.tau[1], -3.0 * s.q[2] - 0.02 * s.qd[2]];
            for (a, b) in id.iter().zip(want) {
                assert!((a - b).abs() < 1e-11 * (1.0 + b.abs()));
            }
        }
    }

    #[test]
    fn energy_balance_with_sampled_profile_that_switches_off() {
        let r = three_link_vertical();
        let dt = 0.01;
        let samples: Vec<[f64; 2]> = (0..=50)
            .map(|i| {
                let t = i as f64 * dt;
                [8.0 * (4.0 * t).sin() + 3.0, -1.5 * (6.0 * t).sin()]
            })
            .collect();
        let profile = SampledProfile::from_samples(dt, &samples, AfterEnd::Zero).unwrap();
        let opts = SimOptions {
            output_dt: 0.004,
            ..Default::default()
        };
        let traj = simulate(&r, &profile, &[-1.0, 0.3, 0.0], &[0.0; 3], 1.0, &opts).unwrap();
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-8, "{bal:?} rel {:e}", bal.relative());
        // After the profile ends the motors do no work.
        let w_end = traj.samples.iter().find(|s| s.t >= 0.5).unwrap().motor_work;
        assert!((traj.samples.last().unwrap().motor_work - w_end).abs() < 1e-13);
        assert!(traj.samples.last().unwrap().tau == vec![0.0, 0.0]);
    }
}
