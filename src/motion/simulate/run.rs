//! [`simulate`]: the model integrated from an initial state under a [`TorqueInput`]; the options,
//! output grid and samples it shares with [`simulate_prescribed`](super::simulate_prescribed).

use std::cell::RefCell;

use super::dynamics::{Contact, Dynamics};
use super::error::{MassMatrixProblem, SimError, check_len};
use super::friction::{Contacts, DryEvents};
use super::input::TorqueInput;
use super::integrator::{IntegratorOptions, Stats, integrate, integrate_with_events};
use crate::FlatRobot;

/// Options of [`simulate`] and [`simulate_prescribed`](super::simulate_prescribed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Integrator tolerances and limits.
    pub integrator: IntegratorOptions,
    /// Output sample step, s (default `1e-3`): samples at `t = i * output_dt` up to `t_end`,
    /// plus `t_end` itself if it is not on that grid.
    pub output_dt: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            integrator: IntegratorOptions::default(),
            output_dt: 1e-3,
        }
    }
}

/// The most output samples a simulation will produce.
pub const MAX_SAMPLES: usize = 100_000_000;

/// One output sample of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Joint angles (length `n`), rad.
    pub q: Vec<f64>,
    /// Joint velocities (length `n`), rad/s.
    pub qd: Vec<f64>,
    /// Motor torques at `t` (length `n - p`), N m, as the input gives them at `t` and the
    /// sample's state (for a prescribed motion: the torques that realise it).
    pub tau: Vec<f64>,
    /// Motor work `∫ tau . qd_motor dt` from the start, J.
    pub motor_work: f64,
    /// Energy dissipated by the dampers, `∫ sum c_j qd_j^2 dt`, J.
    pub damper_dissipation: f64,
    /// `∫ qd . g(q) dt` with the robot's gravity vector, J: the rise of gravitational potential
    /// energy as the robot's `g` implies it.
    pub gravity_work: f64,
    /// Energy dissipated by the passive joints' dry friction, `∫ sum F_j |qd_j| dt` while they
    /// slip (0 without dry friction), J.
    pub friction_dissipation: f64,
}

/// The result of [`simulate`] or [`simulate_prescribed`](super::simulate_prescribed).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Output samples at the requested times.
    pub samples: Vec<Sample>,
    /// Integrator work.
    pub stats: Stats,
}

impl Trajectory {
    /// Sample times.
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }

    /// The time series of joint `j` (0-based) angle; empty if there is no such joint.
    pub fn joint(&self, j: usize) -> Vec<f64> {
        self.samples
            .iter()
            .filter_map(|s| s.q.get(j).copied())
            .collect()
    }
}

/// The output times of a simulation: `i * dt` for `i = 0, 1, ...` up to `t_end`, and `t_end`.
pub(super) fn output_times(t_end: f64, dt: f64) -> Result<Vec<f64>, SimError> {
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(SimError::InvalidArgument {
            what: "t_end (finite, >= 0)",
            value: t_end,
        });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::InvalidArgument {
            what: "output_dt (finite, > 0)",
            value: dt,
        });
    }
    let steps = (t_end / dt * (1.0 + 1e-12)).floor();
    if steps.is_nan() || steps >= MAX_SAMPLES as f64 {
        return Err(SimError::TooManyOutputs { t_end, dt });
    }
    let mut times: Vec<f64> = (0..=steps as usize)
        .map(|i| (i as f64 * dt).min(t_end))
        .collect();
    if let Some(&last) = times.last()
        && t_end - last > 1e-9 * dt
    {
        times.push(t_end);
    }
    Ok(times)
}

/// The initial ODE state: the parts (positions, velocities) followed by the three ledger
/// integrals at zero; every value must be finite.
pub(super) fn initial_state(parts: &[&[f64]]) -> Result<Vec<f64>, SimError> {
    let mut y0: Vec<f64> = parts.iter().flat_map(|p| p.iter().copied()).collect();
    if let Some(bad) = y0.iter().find(|v| !v.is_finite()) {
        return Err(SimError::InvalidArgument {
            what: "initial state (finite)",
            value: *bad,
        });
    }
    y0.extend_from_slice(&[0.0; 3]);
    Ok(y0)
}

/// Rates of the ledger integrals `[W_motor, D_damper, W_gravity]`: `tau . qd_motor`,
/// `sum c_j qd_j^2` and `g . qd` (`qd` and `damping`, `gravity` over all joints).
pub(super) fn ledger_rates(tau: &[f64], qd: &[f64], damping: &[f64], gravity: &[f64]) -> [f64; 3] {
    [
        tau.iter().zip(qd).map(|(a, b)| a * b).sum(),
        damping.iter().zip(qd).map(|(c, v)| c * v * v).sum(),
        gravity.iter().zip(qd).map(|(g, v)| g * v).sum(),
    ]
}

/// The error for an unusable mass matrix at time `t`.
pub(super) fn mass_matrix_at(t: f64) -> impl Fn(MassMatrixProblem) -> SimError {
    move |problem| SimError::MassMatrix {
        t: Some(t),
        problem,
    }
}

/// Simulates `robot` from `(q0, qd0)` at `t = 0` to `t_end` under the motor torques of `input`,
/// with samples every `options.output_dt` (and at `t_end`).
///
/// `q0` and `qd0` have length `n`; the input provides `n - p` torques (checked when it reports
/// [`TorqueInput::motors`]) and is evaluated with the state
/// ([`TorqueInput::torques_with_state`]), so feedback laws work. See the
/// [module documentation](crate::motion::simulate) for the model and the energy ledger.
pub fn simulate<R: FlatRobot + ?Sized, I: TorqueInput + ?Sized>(
    robot: &R,
    input: &I,
    q0: &[f64],
    qd0: &[f64],
    t_end: f64,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    let mut model = Dynamics::new(robot)?;
    let (n, motors) = (model.n, model.motors);
    check_len("q0", n, q0.len())?;
    check_len("qd0", n, qd0.len())?;
    if let Some(m) = input.motors() {
        check_len("input torques", motors, m)?;
    }
    if !model.dry.is_empty() {
        return simulate_dry(model, input, (q0, qd0), t_end, options);
    }
    let times = output_times(t_end, options.output_dt)?;
    let y0 = initial_state(&[q0, qd0])?;
    let mut tau = vec![0.0; motors];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), SimError> {
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        tau.fill(0.0);
        input.torques_with_state(t, q, qd, &mut tau);
        let (dq, rest) = dy.split_at_mut(n);
        let (dqd, ledger) = rest.split_at_mut(n);
        model.accel(q, qd, &tau, dqd).map_err(mass_matrix_at(t))?;
        dq.copy_from_slice(qd);
        ledger.copy_from_slice(&ledger_rates(&tau, qd, &model.c, &model.g));
        if dy.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SimError::NonFinite { t })
        }
    };
    let mut samples = Vec::with_capacity(times.len());
    let observer = |t: f64, y: &[f64]| {
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let mut tau = vec![0.0; motors];
        input.torques_with_state(t, q, qd, &mut tau);
        samples.push(Sample {
            t,
            q: q.to_vec(),
            qd: qd.to_vec(),
            tau,
            motor_work: y[2 * n],
            damper_dissipation: y[2 * n + 1],
            gravity_work: y[2 * n + 2],
            friction_dissipation: 0.0,
        });
    };
    let stats = integrate(
        rhs,
        0.0,
        &y0,
        &times,
        input.breakpoints(),
        &options.integrator,
        observer,
    )?;
    Ok(Trajectory { samples, stats })
}

/// [`simulate`] of an arm with dry friction at its passive joints: the stick-slip switches
/// located as state events ([`super::friction`]), the friction's dissipation as a fourth ledger
/// integral.
fn simulate_dry<R: FlatRobot + ?Sized, I: TorqueInput + ?Sized>(
    model: Dynamics<'_, R>,
    input: &I,
    (q0, qd0): (&[f64], &[f64]),
    t_end: f64,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    let (n, motors) = (model.n, model.motors);
    let times = output_times(t_end, options.output_dt)?;
    let mut y0 = initial_state(&[q0, qd0])?;
    y0.push(0.0);
    let joints = model.dry.clone();
    let contacts = RefCell::new(Contacts::initial(&joints, |j| qd0[j]));
    let model = RefCell::new(model);
    let torques = |t: f64, q: &[f64], qd: &[f64]| {
        let mut tau = vec![0.0; motors];
        input.torques_with_state(t, q, qd, &mut tau);
        tau
    };
    let mut hold_all = vec![0.0; joints.len()];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), SimError> {
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let tau = torques(t, q, qd);
        let contacts = &contacts.borrow().0;
        let mut model = model.borrow_mut();
        let (dq, rest) = dy.split_at_mut(n);
        let (dqd, ledger) = rest.split_at_mut(n);
        model
            .accel_dry((q, qd, &tau), contacts, dqd, &mut hold_all)
            .map_err(mass_matrix_at(t))?;
        dq.copy_from_slice(qd);
        for (d, c) in model.dry.iter().zip(contacts) {
            if *c == Contact::Stuck {
                dq[d.joint] = 0.0;
            }
        }
        let rates = ledger_rates(&tau, qd, &model.c, &model.g);
        ledger[..3].copy_from_slice(&rates);
        ledger[3] = model.friction_power(qd, contacts);
        if dy.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SimError::NonFinite { t })
        }
    };
    let hold = |t: f64, y: &[f64], contacts: &[Contact], out: &mut [f64]| {
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let tau = torques(t, q, qd);
        let mut qdd = vec![0.0; n];
        model
            .borrow_mut()
            .accel_dry((q, qd, &tau), contacts, &mut qdd, out)
            .map_err(mass_matrix_at(t))
    };
    let velocity = joints.iter().map(|d| n + d.joint).collect();
    let mut events = DryEvents::new(&contacts, &joints, velocity, hold);
    let mut samples = Vec::with_capacity(times.len());
    let observer = |t: f64, y: &[f64]| {
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        samples.push(Sample {
            t,
            q: q.to_vec(),
            qd: qd.to_vec(),
            tau: torques(t, q, qd),
            motor_work: y[2 * n],
            damper_dissipation: y[2 * n + 1],
            gravity_work: y[2 * n + 2],
            friction_dissipation: y[2 * n + 3],
        });
    };
    let stats = integrate_with_events(
        rhs,
        (0.0, &y0),
        (&times, input.breakpoints()),
        &options.integrator,
        observer,
        &mut events,
    )?;
    Ok(Trajectory { samples, stats })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FlatRobot;
    use crate::motion::simulate::test_util::{linear_arm, three_link_vertical, zero_crossings};
    use crate::motion::simulate::{
        AfterEnd, SampledProfile, TorqueInput, WithBreakpoints, ZeroTorque, forward_dynamics,
    };

    #[test]
    fn linear_two_dof_natural_frequency() {
        let (r, j1, j2, k) = linear_arm(0.0);
        let w = (k * (j1 + j2) / (j1 * j2)).sqrt();
        let t_end = 12.0 * 2.0 * std::f64::consts::PI / w;
        let traj = simulate(
            &r,
            &ZeroTorque,
            &[0.0, 0.1],
            &[0.0, 0.0],
            t_end,
            &Default::default(),
        )
        .unwrap();
        let t = traj.times();
        let x = traj.joint(1);
        let xd: Vec<f64> = traj.samples.iter().map(|s| s.qd[1]).collect();
        let z = zero_crossings(&t, &x, &xd);
        assert!(z.len() >= 20);
        let half_period = (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
        let w_meas = std::f64::consts::PI / half_period;
        let rel = (w_meas - w).abs() / w;
        assert!(rel < 1e-6, "frequency {w_meas} vs {w}: {rel:e}");
        // And the whole motion is the cosine; link 1 counter-rotates (zero total momentum).
        for s in &traj.samples {
            let exact = 0.1 * (w * s.t).cos();
            assert!(
                (s.q[1] - exact).abs() < 1e-9,
                "t {}: {} vs {exact}",
                s.t,
                s.q[1]
            );
            // (J1+J2) qd1 + J2 qd2 = 0  =>  q1 = -J2/(J1+J2) q2 + const.
            let q1_exact = -j2 / (j1 + j2) * (s.q[1] - 0.1);
            assert!((s.q[0] - q1_exact).abs() < 1e-9);
        }
    }

    #[test]
    fn linear_two_dof_damped_decay() {
        let c = 4e-3;
        let (r, j1, j2, k) = linear_arm(c);
        let mu = j1 * j2 / (j1 + j2);
        let wn = (k / mu).sqrt();
        let sigma = c / (2.0 * mu);
        let zeta = sigma / wn;
        let wd = (wn * wn - sigma * sigma).sqrt();
        let t_end = 8.0 * 2.0 * std::f64::consts::PI / wd;
        let opts = SimOptions {
            output_dt: 2e-3,
            ..Default::default()
        };
        let traj = simulate(&r, &ZeroTorque, &[0.0, 0.1], &[0.0, 0.0], t_end, &opts).unwrap();
        for s in &traj.samples {
            let exact =
                0.1 * (-sigma * s.t).exp() * ((wd * s.t).cos() + sigma / wd * (wd * s.t).sin());
            assert!(
                (s.q[1] - exact).abs() < 1e-9,
                "t {}: {} vs {exact}",
                s.t,
                s.q[1]
            );
        }
        // Peaks of q2: zeros of qd2 (Hermite with qdd2 from the forward dynamics).
        let t = traj.times();
        let v: Vec<f64> = traj.samples.iter().map(|s| s.qd[1]).collect();
        let a: Vec<f64> = traj
            .samples
            .iter()
            .map(|s| {
                let mut qdd = [0.0; 2];
                forward_dynamics(&r, &s.q, &s.qd, &[0.0], &mut qdd).unwrap();
                qdd[1]
            })
            .collect();
        let peaks_t = zero_crossings(&t, &v, &a);
        // Peak values from the samples' Hermite interpolant of q2 at the peak times.
        let q2 = traj.joint(1);
        let value_at = |tp: f64| {
            let i = t.partition_point(|&x| x <= tp) - 1;
            let (h, s) = (t[i + 1] - t[i], (tp - t[i]) / (t[i + 1] - t[i]));
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * q2[i]
                + (s3 - 2.0 * s2 + s) * h * v[i]
                + (-2.0 * s3 + 3.0 * s2) * q2[i + 1]
                + (s3 - s2) * h * v[i + 1]
        };
        let maxima: Vec<f64> = peaks_t
            .iter()
            .map(|&tp| value_at(tp))
            .filter(|x| *x > 0.0)
            .collect();
        assert!(maxima.len() >= 6);
        let delta_exact = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
        for pair in maxima.windows(2) {
            let delta = (pair[0] / pair[1]).ln();
            let rel = (delta - delta_exact).abs() / delta_exact;
            assert!(
                rel < 1e-6,
                "log decrement {delta} vs {delta_exact}: {rel:e}"
            );
        }
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
        let last = traj.samples.last().unwrap();
        assert!(last.damper_dissipation > 0.0 && last.motor_work == 0.0);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let r = three_link_vertical();
        let o = SimOptions::default();
        let z = ZeroTorque;
        assert!(matches!(
            simulate(&r, &z, &[0.0; 2], &[0.0; 3], 1.0, &o),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "q0",
                ..
            }))
        ));
        assert!(matches!(
            simulate(&r, &z, &[0.0; 3], &[0.0; 3], -1.0, &o),
            Err(SimError::InvalidArgument { .. })
        ));
        assert!(matches!(
            simulate(&r, &z, &[0.0; 3], &[f64::NAN; 3], 1.0, &o),
            Err(SimError::InvalidArgument { .. })
        ));
        let tiny = SimOptions {
            output_dt: 1e-12,
            ..o
        };
        assert!(simulate(&r, &z, &[0.0; 3], &[0.0; 3], 1e6, &tiny).is_err());
        let p = SampledProfile::new(0.1, 3, vec![0.0; 3], AfterEnd::Zero).unwrap();
        assert!(matches!(
            simulate(&r, &p, &[0.0; 3], &[0.0; 3], 1.0, &o),
            Err(SimError::Length(flatarm_core::WrongLength {
                what: "input torques",
                expected: 2,
                found: 3,
            }))
        ));
        let nan_input = |_: f64, tau: &mut [f64]| tau[0] = f64::NAN;
        assert!(matches!(
            simulate(&r, &nan_input, &[0.0; 3], &[0.0; 3], 1.0, &o),
            Err(SimError::NonFinite { .. })
        ));
        let mut qdd = [0.0; 3];
        assert!(forward_dynamics(&r, &[0.0; 3], &[0.0; 3], &[0.0; 3], &mut qdd).is_err());
        // t_end = 0: just the initial sample; a t_end off the output grid is still sampled.
        let t0 = simulate(&r, &z, &[0.0; 3], &[0.0; 3], 0.0, &o).unwrap();
        assert_eq!(t0.samples.len(), 1);
        let odd = simulate(&r, &z, &[0.0; 3], &[0.0; 3], 0.0105, &o).unwrap();
        assert_eq!(odd.times().last(), Some(&0.0105));
        assert_eq!(odd.samples.len(), 12);
    }

    #[test]
    fn works_through_trait_objects_and_close_breakpoints() {
        let r = three_link_vertical();
        let robot: &dyn FlatRobot = &r;
        let f = |t: f64, tau: &mut [f64]| tau[0] = if t < 0.2 { 5.0 } else { 0.0 };
        let w = WithBreakpoints::new(f, &[0.2, 0.2 + 1e-15, 0.2 + 3e-16, 0.1]);
        let input: &dyn TorqueInput = &w;
        let opts = SimOptions {
            output_dt: 0.01,
            ..Default::default()
        };
        let traj = simulate(robot, input, &[-1.0, 0.3, 0.0], &[0.0; 3], 0.4, &opts).unwrap();
        assert_eq!(traj.samples.len(), 41);
        assert!(traj.energy_balance(robot).relative() < 1e-9);
    }

    #[test]
    fn fine_output_costs_no_extra_steps() {
        // The damped linear arm against its closed form, sampled at 1 ms and at 10 us.
        let c = 4e-3;
        let (r, j1, j2, k) = linear_arm(c);
        let mu = j1 * j2 / (j1 + j2);
        let sigma = c / (2.0 * mu);
        let wd = (k / mu - sigma * sigma).sqrt();
        let run = |output_dt| {
            let opts = SimOptions {
                output_dt,
                ..Default::default()
            };
            simulate(&r, &ZeroTorque, &[0.0, 0.1], &[0.0, 0.0], 2.0, &opts).unwrap()
        };
        let (coarse, fine) = (run(1e-3), run(1e-5));
        assert_eq!(coarse.stats, fine.stats);
        assert_eq!(fine.samples.len(), 200_001);
        assert!(fine.stats.accepted * 100 < fine.samples.len());
        let mut worst = 0.0_f64;
        for s in &fine.samples {
            let e = 0.1 * (-sigma * s.t).exp();
            let q2 = e * ((wd * s.t).cos() + sigma / wd * (wd * s.t).sin());
            let qd2 = -e * (wd + sigma * sigma / wd) * (wd * s.t).sin();
            worst = worst
                .max((s.q[1] - q2).abs())
                .max((s.qd[1] - qd2).abs() / wd);
        }
        assert!(worst < 1e-10, "worst error {worst:e}");
        assert!(fine.energy_balance(&r).relative() < 1e-9);
    }
}
