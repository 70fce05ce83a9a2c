//! Trajectories for the flat outputs: rest-to-rest polynomials (paper section 4, eq. 31) and
//! piecewise polynomials through via points.
//!
//! A rest-to-rest polynomial of degree `2r + 1` goes from `y0` at `t = 0` to `yf` at `t = t_f`
//! with derivatives `1 ..= r` zero at both ends ([`RestToRest`]). Its coefficients come from the
//! linear system of the boundary conditions (the paper's eq. 31), set up and solved (LU,
//! nalgebra) in normalised time `tau = t / t_f`, where the system stays well conditioned for
//! degree 15, 21 and more; in seconds it is badly conditioned from degree 11 on. Derivatives with
//! respect to `t` are the normalised ones times `t_f^-k`.
//!
//! Through via points ([`Piecewise`]) each segment is a polynomial of the same degree in its own
//! normalised time; pass-through joins them smoothly up to derivative `2r`, stop-and-go stops at
//! each via point.
//!
//! A [`Plan`] holds the flat outputs of an arm with `p` passive joints (see docs/physics.md,
//! "Flat outputs"): `y1 = th_n = q_1 + ... + q_n` and `y_i = q_{i-1}` for `i = 2 ..= n-p`.

mod curve;
mod error;
mod hermite;
mod piecewise;
mod rest_to_rest;

pub use curve::Curve;
pub use error::{End, PlanError};
pub use piecewise::{Piecewise, ViaKind};
pub use rest_to_rest::RestToRest;

/// Degree of the proximal flat outputs `y_2 ..= y_{n-p}` when none is given: quintic, so that
/// `q`, `qd` and `qdd` of the proximal joints are continuous and at rest at both ends.
pub const DEFAULT_PROXIMAL_DEGREE: usize = 5;

pub use flatarm_core::law::MAX_DEGREE;

/// A passive joint angle at either end larger than this (rad) is not "at rest".
pub const REST_TOLERANCE: f64 = 1e-12;

/// Shortest motion time a plan accepts, s (1 ms): a shorter point-to-point motion of a physical
/// arm needs torques and speeds beyond any motor, and is a unit or typing error.
pub const MIN_DURATION: f64 = 1e-3;

/// Longest motion time a plan accepts, s (1000 s, about 17 min): a point-to-point motion slower
/// than that is a unit error (milliseconds given as seconds), and the tail's linear model, which
/// a replay estimate integrates over the motion, would take millions of steps.
pub const MAX_DURATION: f64 = 1000.0;

/// Largest joint angle a plan accepts, rad: 100 turns. Larger angles are a unit or typing error
/// (and far beyond them the torques stop being finite numbers).
pub const MAX_ANGLE: f64 = 200.0 * core::f64::consts::PI;

/// Most via points of one plan.
pub const MAX_WAYPOINTS: usize = 64;

/// A via point: the joint angles the arm's flat outputs pass (or stop at) and when.
///
/// The angles are given for every joint, the passive ones 0, like the start and end: the via
/// point prescribes the flat outputs of that configuration, the proximal joints `q_1 ..=
/// q_{n-p-1}` and the last link's absolute angle `th_n = q_1 + ... + q_n`. Stop-and-go reaches the
/// configuration itself, at rest. Passing through, the passive joints are deflected (their
/// springs carry the acceleration) and the last motor joint makes up for it, so that `th_n` and
/// the proximal joints still pass exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoint {
    /// `q_1 ..= q_n`, rad (passive joints 0).
    pub angles: Vec<f64>,
    /// When, s from the start of the motion (strictly between 0 and `t_f`).
    pub time: f64,
}

/// The flat outputs of a motion of an arm with `n` joints, `p` of them passive:
/// `y1 = th_n = q_1 + ... + q_n` (the absolute angle of the last link) and `y_i = q_{i-1}` for
/// `i = 2 ..= n-p` (the proximal motor joints `1 ..= n-p-1`). The joint `n-p` (the last motor)
/// and the passive joints follow from `y1` through a torque law (see [`crate::motion::laws`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    joints: usize,
    passive: usize,
    tf: f64,
    start: Vec<f64>,
    end: Vec<f64>,
    via: Vec<Waypoint>,
    kind: ViaKind,
    y1: Curve,
    proximal: Vec<Curve>,
}

/// Checks one configuration: length, finite, within [`MAX_ANGLE`], passive joints at 0.
fn check_angles(what: &str, q: &[f64], joints: usize, passive: usize) -> Result<(), String> {
    if q.len() != joints {
        return Err(format!(
            "{what} has {} joint angles, but the arm has {joints} joints",
            q.len()
        ));
    }
    for (i, &angle) in q.iter().enumerate() {
        if !angle.is_finite() {
            return Err(format!("{what}: angle of joint {} is {angle}", i + 1));
        }
        if i >= joints - passive && angle.abs() > REST_TOLERANCE {
            return Err(format!(
                "{what}: passive joint {} must be given as 0 (got {angle} rad); a via point \
                 names the flat outputs of the configuration with the springs unloaded",
                i + 1
            ));
        }
    }
    Ok(())
}

impl Plan {
    /// A plan from `start` to `end` (joint angles `q_1 ..= q_n`, rad) in `tf` seconds for an arm
    /// whose last `passive` joints are passive, with a degree-`y1_degree` polynomial for `y1`
    /// and degree-[`DEFAULT_PROXIMAL_DEGREE`] polynomials for the proximal outputs.
    ///
    /// # Errors
    /// As [`Plan::with_degrees`].
    pub fn new(
        start: &[f64],
        end: &[f64],
        passive: usize,
        tf: f64,
        y1_degree: usize,
    ) -> Result<Self, PlanError> {
        Self::with_degrees(start, end, passive, tf, y1_degree, DEFAULT_PROXIMAL_DEGREE)
    }

    /// A plan with an explicit degree for the proximal outputs `y_2 ..= y_{n-p}` too.
    ///
    /// # Errors
    /// [`PlanError::NoMotor`] if `passive >= start.len()`, [`PlanError::WrongLength`] if `end`
    /// has a different length, [`PlanError::NonFinite`] for a NaN or infinite angle,
    /// [`PlanError::AngleTooLarge`] beyond [`MAX_ANGLE`], [`PlanError::PassiveNotAtRest`] if a
    /// passive joint is not at 0 at either end, [`PlanError::TooShort`] below [`MIN_DURATION`],
    /// [`PlanError::TooLong`] above [`MAX_DURATION`],
    /// [`PlanError::BadDuration`] and [`PlanError::BadDegree`] as [`RestToRest::new`].
    pub fn with_degrees(
        start: &[f64],
        end: &[f64],
        passive: usize,
        tf: f64,
        y1_degree: usize,
        proximal_degree: usize,
    ) -> Result<Self, PlanError> {
        Self::through(
            start,
            &[],
            end,
            ViaKind::PassThrough,
            passive,
            tf,
            (y1_degree, proximal_degree),
        )
    }

    /// A plan from `start` through the via points `via` (in order of their times) to `end` at
    /// `tf`, passed as `kind` says; `degrees` = (`y1`'s, the proximal outputs'). Without via
    /// points it is [`Plan::with_degrees`]: one rest-to-rest polynomial per flat output.
    ///
    /// # Errors
    /// As [`Plan::with_degrees`], and [`PlanError::Waypoint`] for a via point with the wrong
    /// number of angles, a passive angle that is not 0, or a time that is not strictly between
    /// the previous via point (or 0) and the next (or `tf`) by at least [`MIN_DURATION`];
    /// [`PlanError::TooManyWaypoints`] above [`MAX_WAYPOINTS`].
    pub fn through(
        start: &[f64],
        via: &[Waypoint],
        end: &[f64],
        kind: ViaKind,
        passive: usize,
        tf: f64,
        degrees: (usize, usize),
    ) -> Result<Self, PlanError> {
        let joints = start.len();
        Self::check_ends(start, end, passive, tf)?;
        Self::check_via(via, joints, passive, tf)?;
        let (y1_degree, proximal_degree) = degrees;
        let points: Vec<&[f64]> = std::iter::once(start)
            .chain(via.iter().map(|w| w.angles.as_slice()))
            .chain(std::iter::once(end))
            .collect();
        let knots: Vec<f64> = std::iter::once(0.0)
            .chain(via.iter().map(|w| w.time))
            .chain(std::iter::once(tf))
            .collect();
        let curve = |values: Vec<f64>, degree: usize, what: &'static str| {
            let rename = |e: PlanError| match e {
                PlanError::BadDegree { degree, .. } => PlanError::BadDegree { what, degree },
                other => other,
            };
            if via.is_empty() {
                RestToRest::new(values[0], values[1], tf, degree)
                    .map(Curve::RestToRest)
                    .map_err(rename)
            } else {
                Piecewise::new(&knots, &values, degree, kind)
                    .map(Curve::Piecewise)
                    .map_err(rename)
            }
        };
        let y1 = curve(
            points.iter().map(|q| q.iter().sum()).collect(),
            y1_degree,
            "y1",
        )?;
        let proximal = (0..joints - passive - 1)
            .map(|i| {
                curve(
                    points.iter().map(|q| q[i]).collect(),
                    proximal_degree,
                    "proximal output",
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Plan {
            joints,
            passive,
            tf,
            start: start.to_vec(),
            end: end.to_vec(),
            via: via.to_vec(),
            kind,
            y1,
            proximal,
        })
    }

    fn check_ends(start: &[f64], end: &[f64], passive: usize, tf: f64) -> Result<(), PlanError> {
        let joints = start.len();
        if passive >= joints {
            return Err(PlanError::NoMotor { joints, passive });
        }
        if end.len() != joints {
            return Err(PlanError::WrongLength {
                end: End::End,
                expected: joints,
                found: end.len(),
            });
        }
        if !(tf.is_finite() && tf > 0.0) {
            return Err(PlanError::BadDuration { tf });
        }
        if tf < MIN_DURATION {
            return Err(PlanError::TooShort { tf });
        }
        if tf > MAX_DURATION {
            return Err(PlanError::TooLong { tf });
        }
        for (which, q) in [(End::Start, start), (End::End, end)] {
            for (i, &angle) in q.iter().enumerate() {
                let what = || format!("{which} angle of joint {}", i + 1);
                if !angle.is_finite() {
                    return Err(PlanError::NonFinite {
                        what: what(),
                        value: angle,
                    });
                }
                if angle.abs() > MAX_ANGLE {
                    return Err(PlanError::AngleTooLarge {
                        what: what(),
                        value: angle,
                    });
                }
            }
            for (i, &angle) in q.iter().enumerate().skip(joints - passive) {
                if angle.abs() > REST_TOLERANCE {
                    return Err(PlanError::PassiveNotAtRest {
                        end: which,
                        joint: i + 1,
                        angle,
                    });
                }
            }
        }
        Ok(())
    }

    fn check_via(
        via: &[Waypoint],
        joints: usize,
        passive: usize,
        tf: f64,
    ) -> Result<(), PlanError> {
        if via.len() > MAX_WAYPOINTS {
            return Err(PlanError::TooManyWaypoints { count: via.len() });
        }
        let mut previous = 0.0;
        for (i, w) in via.iter().enumerate() {
            let bad = |reason: String| PlanError::Waypoint {
                index: i + 1,
                reason,
            };
            check_angles("its configuration", &w.angles, joints, passive).map_err(bad)?;
            if let Some(a) = w.angles.iter().find(|a| a.abs() > MAX_ANGLE) {
                return Err(bad(format!(
                    "angle {a:e} rad is beyond +-{MAX_ANGLE:.0} rad (100 turns)"
                )));
            }
            let next = via.get(i + 1).map_or(tf, |n| n.time);
            if !(w.time.is_finite()
                && w.time - previous >= MIN_DURATION
                && next - w.time >= MIN_DURATION)
            {
                return Err(bad(format!(
                    "time {} s must lie after {previous} s and before {next} s (the previous and \
                     next points), at least {MIN_DURATION} s from each",
                    w.time
                )));
            }
            previous = w.time;
        }
        Ok(())
    }

    /// This plan with `y1`'s polynomial passing `values` (one per via point) at the via points'
    /// times instead of the sum of their angles: for a law whose planned flat output is not `y1`
    /// itself, the values that make `y1 = th_n` pass the via points ([`crate::motion::laws::Motion`]'s
    /// via-point correction).
    ///
    /// # Errors
    /// [`PlanError::Waypoint`] if `values` has the wrong length or a value is not finite.
    pub fn with_y1_via(&self, values: &[f64]) -> Result<Plan, PlanError> {
        let Curve::Piecewise(y1) = &self.y1 else {
            return Ok(self.clone());
        };
        if values.len() != self.via.len() {
            return Err(PlanError::Waypoint {
                index: values.len().min(self.via.len()) + 1,
                reason: format!("{} values for {} via points", values.len(), self.via.len()),
            });
        }
        let mut all = vec![y1.start()];
        all.extend_from_slice(values);
        all.push(y1.end());
        let y1 = Piecewise::new(y1.knots(), &all, y1.degree(), y1.kind())?;
        Ok(Plan {
            y1: Curve::Piecewise(y1),
            ..self.clone()
        })
    }

    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.joints
    }

    /// Number of passive joints `p`.
    pub fn passive_count(&self) -> usize {
        self.passive
    }

    /// Number of motors `n - p`.
    pub fn motors(&self) -> usize {
        self.joints - self.passive
    }

    /// Planned motion time `t_f`, s.
    pub fn duration(&self) -> f64 {
        self.tf
    }

    /// Start configuration `q_1 ..= q_n`, rad.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// End configuration `q_1 ..= q_n`, rad.
    pub fn end(&self) -> &[f64] {
        &self.end
    }

    /// The via points, in order (empty for a single rest-to-rest motion).
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.via
    }

    /// How the via points are passed.
    pub fn via_kind(&self) -> ViaKind {
        self.kind
    }

    /// The trajectory of `y1 = th_n`.
    pub fn y1(&self) -> &Curve {
        &self.y1
    }

    /// The trajectories of the proximal joints `q_1 ..= q_{n-p-1}` (flat outputs
    /// `y_2 ..= y_{n-p}`).
    pub fn proximal(&self) -> &[Curve] {
        &self.proximal
    }

    /// `y1^(k)(t)` into `out[k]` for `k = 0 .. out.len()`.
    pub fn y1_derivatives(&self, t: f64, out: &mut [f64]) {
        self.y1.eval(t, out);
    }

    /// `y1` and its derivatives `0 ..= max_order` at `t`.
    pub fn y1_at(&self, t: f64, max_order: usize) -> Vec<f64> {
        let mut out = vec![0.0; max_order + 1];
        self.y1.eval(t, &mut out);
        out
    }

    /// `[q, qd, qdd]` of the proximal joints `1 ..= n-p-1` at `t`, into `out` (as far as both
    /// reach; `out.len()` should be `n - p - 1`).
    pub fn proximal_into(&self, t: f64, out: &mut [[f64; 3]]) {
        for (o, y) in out.iter_mut().zip(&self.proximal) {
            y.eval(t, o);
        }
    }

    /// `[q, qd, qdd]` of the proximal joints `1 ..= n-p-1` at `t`, the form
    /// [`crate::FlatRobot::motor_torques`] takes.
    pub fn proximal_at(&self, t: f64) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.proximal.len()];
        self.proximal_into(t, &mut out);
        out
    }
}

#[cfg(test)]
mod tests;
