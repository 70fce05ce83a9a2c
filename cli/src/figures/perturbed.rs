//! The true arm when the model's springs and dampers are off: the same links, every passive
//! joint's stiffness and damping scaled. The simulation reads them from the spec, so wrapping a
//! robot is all it takes to simulate the real arm under torques planned on the nominal one.

use flatarm::{FlatRobot, PassiveJoint, Spec};

/// `robot` with every stiffness scaled by `k_scale` and every damping coefficient by `c_scale`.
/// Its dynamics are the robot's; it emits no law of its own, so torques come from the plan of
/// the nominal robot.
#[derive(Debug)]
pub struct Perturbed<'r, R: FlatRobot + ?Sized> {
    robot: &'r R,
    passive: Vec<PassiveJoint>,
}

impl<'r, R: FlatRobot + ?Sized> Perturbed<'r, R> {
    /// The arm with `k = k_scale k_nominal` and `c = c_scale c_nominal` at every passive joint.
    pub fn new(robot: &'r R, k_scale: f64, c_scale: f64) -> Self {
        let passive = robot
            .spec()
            .passive
            .iter()
            .map(|p| PassiveJoint {
                stiffness: p.stiffness * k_scale,
                damping: p.damping * c_scale,
            })
            .collect();
        Perturbed { robot, passive }
    }
}

impl<R: FlatRobot + ?Sized> FlatRobot for Perturbed<'_, R> {
    fn spec(&self) -> Spec<'_> {
        Spec {
            passive: &self.passive,
            ..self.robot.spec()
        }
    }

    fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
        self.robot.mass_matrix(q, m);
    }

    fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
        self.robot.coriolis(q, qd, b);
    }

    fn gravity(&self, q: &[f64], g: &mut [f64]) {
        self.robot.gravity(q, g);
    }

    fn tip(&self, q: &[f64]) -> [f64; 2] {
        self.robot.tip(q)
    }

    fn motor_torques(
        &self,
        proximal: &[[f64; 3]],
        tail_torque: f64,
        tail_angle: f64,
        tau: &mut [f64],
    ) {
        self.robot
            .motor_torques(proximal, tail_torque, tail_angle, tau);
    }
}
