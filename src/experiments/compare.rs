//! Methods side by side: the rigid rest-to-rest motion with no compensation, shaped with ZV, ZVD
//! and EI ([`crate::experiments::shaping`]), the paper's laws, the exact law and the robust ones, for one
//! point-to-point motion of one arm, all taking the same total time on the same full nonlinear
//! model, each judged by its sensitivity curves in `k` and `c` ([`crate::experiments::sweep`]) and its price:
//! the peak motor torque in torque mode, the peak acceleration `thdd_m0` of the last motor link
//! in position mode.
//!
//! The true arms are the numeric Newton-Euler model of the description
//! ([`ReferenceRobot`]), which also plans the laws (numerically) and the rigid torques.

use crate::experiments::shaping::{RigidMotion, RigidTorques, Shaper, ShaperKind, ShapingError};
use crate::experiments::sweep::{
    self, Command, Curve, Parameter, Progress, SweepError, SweepOptions, Trial,
};
use crate::model::newton_euler::{ReferenceError, ReferenceRobot};
use crate::motion::laws::{self, Law, LawError, Mode, Motion};
use crate::motion::plan::{DEFAULT_PROXIMAL_DEGREE, Plan, PlanError};
use crate::motion::simulate::{MotorReference, TorqueInput};
use crate::{FlatRobot, Spec};

/// One way of moving the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The motor joints planned as for a rigid arm, no compensation.
    Rigid,
    /// The rigid motion shaped for the actuation's modes.
    Shaped(ShaperKind),
    /// A torque law (its planned joint angles in position mode).
    Law(Law),
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Method::Rigid => f.write_str("rigid, no compensation"),
            Method::Shaped(k) => write!(f, "rigid, {k}-shaped"),
            Method::Law(l) => write!(f, "{l}"),
        }
    }
}

/// The methods of `flatarm compare` in `mode` for an arm with `p` passive joints: rigid, ZV,
/// ZVD, EI (V = 0.05), frictionless, first order, exact, and robust of order 2 and 3 in `mode`,
/// less the laws that cannot be planned with `p` passive joints ([`Law::plannable`]).
pub fn default_methods(mode: Mode, p: usize) -> Vec<Method> {
    let mut m = vec![
        Method::Rigid,
        Method::Shaped(ShaperKind::Zv),
        Method::Shaped(ShaperKind::Zvd),
        Method::Shaped(ShaperKind::Ei { tolerance: 0.05 }),
        Method::Law(Law::Frictionless),
        Method::Law(Law::FirstOrder),
        Method::Law(Law::Exact),
    ];
    m.extend((2..=3).map(|r| Method::Law(Law::Robust { order: r, mode })));
    m.retain(|method| match method {
        Method::Law(law) => law.plannable(p).is_ok(),
        _ => true,
    });
    m
}

/// The motion to compare the methods on.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// Start joint angles, rad (passive joints at 0).
    pub start: Vec<f64>,
    /// End joint angles, rad (passive joints at 0).
    pub end: Vec<f64>,
    /// The total time every method takes, s.
    pub time: f64,
    /// How the motors are driven: torques (the methods' torques, open loop), or position (ideal
    /// position control along the methods' motor joint angles).
    pub mode: Mode,
    /// Relative errors in `k` for the sensitivity curve.
    pub k_errors: Vec<f64>,
    /// Relative errors in `c` for the sensitivity curve.
    pub c_errors: Vec<f64>,
    /// Degree of the rigid rest-to-rest polynomials (odd; 7: jerk continuous and zero at the
    /// ends, as industrial S-curves are).
    pub rigid_degree: usize,
    /// Window and simulation options of the sweeps.
    pub options: SweepOptions,
}

/// Why a comparison could not run.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The arm is not a valid description.
    #[error(transparent)]
    Arm(#[from] ReferenceError),
    /// A plan could not be built.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A law could not be set up.
    #[error(transparent)]
    Law(#[from] LawError),
    /// A shaper or the rigid motion could not be built (other than not fitting).
    #[error(transparent)]
    Shaping(#[from] ShapingError),
    /// A sweep failed.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The configurations do not fit the arm.
    #[error("{0}")]
    Invalid(String),
}

/// How one method did.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The method.
    pub method: Method,
    /// Why it could not run in the time given (a shaper longer than the motion), if so.
    pub does_not_fit: Option<String>,
    /// Residual against the error in `k` (empty curve when it does not fit).
    pub k_curve: Curve,
    /// Residual against the error in `c`.
    pub c_curve: Curve,
    /// The price: peak `|tau|` over the motors (N m) in torque mode, peak `|thdd_m0|` (rad/s^2)
    /// in position mode; NaN when it does not fit.
    pub peak: f64,
}

/// Samples of the price over `[0, T]`.
const PRICE_SAMPLES: usize = 4000;

/// The price of a command: peak motor torque (torque mode) or peak `|thdd_m0|` (position mode,
/// the sum of the motor joints' accelerations).
fn price(
    mode: Mode,
    torques: &dyn TorqueInput,
    reference: &dyn MotorReference,
    motors: usize,
    time: f64,
) -> f64 {
    let mut peak = 0.0f64;
    let (mut a, mut b, mut c) = (vec![0.0; motors], vec![0.0; motors], vec![0.0; motors]);
    for i in 0..=PRICE_SAMPLES {
        let t = time * i as f64 / PRICE_SAMPLES as f64;
        match mode {
            Mode::Torque => {
                a.fill(0.0);
                torques.torques(t, &mut a);
                peak = a.iter().fold(peak, |p, x| p.max(x.abs()));
            }
            Mode::Position => {
                for v in [&mut a, &mut b, &mut c] {
                    v.fill(0.0);
                }
                reference.motor_state(t, &mut a, &mut b, &mut c);
                peak = peak.max(c.iter().sum::<f64>().abs());
            }
        }
    }
    peak
}

/// Both sensitivity curves of a command.
fn curves(
    trial: &Trial<ReferenceRobot>,
    setup: &Setup,
    progress: Progress,
) -> Result<(Curve, Curve), SweepError> {
    Ok((
        sweep::curve(trial, Parameter::Stiffness, &setup.k_errors, progress)?,
        sweep::curve(trial, Parameter::Damping, &setup.c_errors, progress)?,
    ))
}

/// One rigid or shaped method.
fn rigid_row(
    arm: &ReferenceRobot,
    setup: &Setup,
    method: Method,
    shaper: Option<Shaper>,
    progress: Progress,
) -> Result<Row, CompareError> {
    let spec = arm.spec();
    let m = spec.motors();
    let motion = match RigidMotion::new(
        &setup.start[..m],
        &setup.end[..m],
        setup.time,
        setup.rigid_degree,
        shaper,
    ) {
        Ok(motion) => motion,
        Err(e @ ShapingError::DoesNotFit { .. }) => {
            let empty = |parameter| Curve {
                parameter,
                errors: Vec::new(),
                residuals: Vec::new(),
            };
            return Ok(Row {
                method,
                does_not_fit: Some(e.to_string()),
                k_curve: empty(Parameter::Stiffness),
                c_curve: empty(Parameter::Damping),
                peak: f64::NAN,
            });
        }
        Err(e) => return Err(e.into()),
    };
    let torques = RigidTorques::new(&spec, &motion)?;
    let command = match setup.mode {
        Mode::Torque => Command::Torques(&torques),
        Mode::Position => Command::Positions(&motion),
    };
    let trial = Trial {
        robot: arm,
        command,
        start: &setup.start,
        target: &setup.end,
        end_time: setup.time,
        options: setup.options,
    };
    let (k_curve, c_curve) = curves(&trial, setup, progress)?;
    Ok(Row {
        method,
        does_not_fit: None,
        k_curve,
        c_curve,
        peak: price(setup.mode, &torques, &motion, m, setup.time),
    })
}

/// One law.
fn law_row(
    arm: &ReferenceRobot,
    setup: &Setup,
    law: Law,
    progress: Progress,
) -> Result<Row, CompareError> {
    let p = arm.spec().passive_count();
    let plan = Plan::with_degrees(
        &setup.start,
        &setup.end,
        p,
        setup.time,
        law.default_degree(p),
        DEFAULT_PROXIMAL_DEGREE,
    )?;
    let motion = Motion::new(arm, plan, law)?;
    let k_curve = sweep::sensitivity_curve(
        &motion,
        setup.mode,
        Parameter::Stiffness,
        &setup.k_errors,
        &setup.options,
        progress,
    )?;
    let c_curve = sweep::sensitivity_curve(
        &motion,
        setup.mode,
        Parameter::Damping,
        &setup.c_errors,
        &setup.options,
        progress,
    )?;
    let m = arm.spec().motors();
    Ok(Row {
        method: Method::Law(law),
        does_not_fit: None,
        k_curve,
        c_curve,
        peak: price(setup.mode, &motion, &motion, m, setup.time),
    })
}

/// Runs every method of `methods` on `spec`'s arm (see the module's documentation). Shapers are
/// designed for the tail's modes in `setup.mode` ([`laws::modes`]); one that does not fit in
/// `setup.time` gives a row that says so. `progress` is called by every sweep.
///
/// # Errors
/// [`CompareError::Invalid`] for configurations that do not fit the arm, and the errors of the
/// laws, plans, shapers and sweeps.
pub fn compare(
    spec: &Spec,
    setup: &Setup,
    methods: &[Method],
    progress: Progress,
) -> Result<Vec<Row>, CompareError> {
    let arm = ReferenceRobot::new(spec)?;
    let n = spec.dof();
    if setup.start.len() != n || setup.end.len() != n {
        return Err(CompareError::Invalid(format!(
            "the start and end configurations need {n} joint angles each (got {} and {})",
            setup.start.len(),
            setup.end.len()
        )));
    }
    let modes = laws::modes(spec, setup.mode)?;
    methods
        .iter()
        .map(|&method| match method {
            Method::Rigid => rigid_row(&arm, setup, method, None, progress),
            Method::Shaped(kind) => {
                let shaper = Shaper::for_modes(kind, &modes)?;
                rigid_row(&arm, setup, method, Some(shaper), progress)
            }
            Method::Law(law) => law_row(&arm, setup, law, progress),
        })
        .collect()
}

/// The largest residual (rad) of `curve` over the errors within `[-span, span]`.
pub fn worst_within(curve: &Curve, span: f64) -> f64 {
    curve
        .errors
        .iter()
        .zip(&curve.residuals)
        .filter(|(e, _)| e.abs() <= span + 1e-12)
        .map(|(_, r)| r.passive)
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_leaves_out_the_laws_that_cannot_be_planned() {
        let robust = |order| {
            Method::Law(Law::Robust {
                order,
                mode: Mode::Position,
            })
        };
        let one = default_methods(Mode::Position, 1);
        assert!(one.contains(&robust(2)) && one.contains(&robust(3)));
        // Two passive joints: R = 3 needs degree 29 > 25; R = 2 needs 21.
        let two = default_methods(Mode::Position, 2);
        assert!(two.contains(&robust(2)) && !two.contains(&robust(3)));
        assert_eq!(one.len(), two.len() + 1);
    }
}
