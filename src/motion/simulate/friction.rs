//! Dry friction at the passive joints: stick-slip by event location.
//!
//! Each joint with dry friction is in one of two modes ([`Contact`]): slipping in a known
//! direction, where its friction is the constant `-F sign` and the right-hand side is smooth, or
//! stuck, where its velocity and acceleration are zero and the model's rows give the torque
//! that holds it. The integrator locates the switches ([`Events`]): a slipping joint whose
//! velocity crosses zero stops, and then sticks if the torque needed to hold it is within `F_s`,
//! else it slips the other way at once (a reversal); a stuck joint breaks away when that torque
//! exceeds `F_s`, in the direction the rest of the arm pulls it. At the start and at every
//! breakpoint of the input (a torque step), the stuck joints are checked again.
//!
//! This is the switching model with event location rather than Karnopp's velocity dead band: on
//! an adaptive Dormand-Prince integrator each mode is a smooth ODE, the switches are found to
//! rounding on the dense output, a stuck joint does not creep, and no dead-band width trades
//! accuracy against step size (docs/friction.md).

use std::cell::RefCell;

use super::dynamics::{Contact, DryJoint};
use super::error::SimError;
use super::integrator::Events;

/// The modes of the joints with dry friction, shared by the right-hand side and [`DryEvents`].
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Contacts(pub(super) Vec<Contact>);

impl Contacts {
    /// Every joint slipping the way it moves, stuck where it is at rest.
    pub(super) fn initial(joints: &[DryJoint], velocity: impl Fn(usize) -> f64) -> Self {
        Contacts(
            joints
                .iter()
                .map(|d| {
                    let v = velocity(d.joint);
                    if v == 0.0 {
                        Contact::Stuck
                    } else {
                        Contact::Slip(v.signum())
                    }
                })
                .collect(),
        )
    }
}

/// The torque that holds each stuck joint at `(t, y)` in the given modes (0 for slipping ones).
pub(super) trait Hold {
    fn hold(
        &mut self,
        t: f64,
        y: &[f64],
        contacts: &[Contact],
        out: &mut [f64],
    ) -> Result<(), SimError>;
}

impl<F> Hold for F
where
    F: FnMut(f64, &[f64], &[Contact], &mut [f64]) -> Result<(), SimError>,
{
    fn hold(
        &mut self,
        t: f64,
        y: &[f64],
        contacts: &[Contact],
        out: &mut [f64],
    ) -> Result<(), SimError> {
        self(t, y, contacts, out)
    }
}

/// The stick-slip switches of the joints with dry friction, for the integrator.
pub(super) struct DryEvents<'a, H: Hold> {
    pub(super) contacts: &'a RefCell<Contacts>,
    pub(super) joints: &'a [DryJoint],
    /// Where each dry joint's velocity is in the ODE state.
    pub(super) velocity: Vec<usize>,
    pub(super) hold: H,
    work: Vec<f64>,
}

impl<'a, H: Hold> DryEvents<'a, H> {
    pub(super) fn new(
        contacts: &'a RefCell<Contacts>,
        joints: &'a [DryJoint],
        velocity: Vec<usize>,
        hold: H,
    ) -> Self {
        DryEvents {
            contacts,
            joints,
            velocity,
            hold,
            work: vec![0.0; joints.len()],
        }
    }

    /// Releases the stuck joints that their holding torque would pull past `F_s`, the most
    /// overloaded first, until every stuck joint holds.
    fn release(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        for _ in 0..=self.joints.len() {
            let contacts = self.contacts.borrow().0.clone();
            if !contacts.contains(&Contact::Stuck) {
                return Ok(());
            }
            self.hold.hold(t, y, &contacts, &mut self.work)?;
            let worst = self
                .joints
                .iter()
                .zip(&contacts)
                .zip(&self.work)
                .enumerate()
                .filter(|(_, ((_, c), _))| **c == Contact::Stuck)
                .map(|(i, ((d, _), h))| (i, h.abs() - d.stiction, *h))
                .filter(|(_, excess, _)| *excess > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match worst {
                Some((i, _, h)) => self.contacts.borrow_mut().0[i] = Contact::Slip(-h.signum()),
                None => return Ok(()),
            }
        }
        Ok(())
    }
}

impl<H: Hold> Events for DryEvents<'_, H> {
    fn count(&self) -> usize {
        self.joints.len()
    }

    fn values(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SimError> {
        let contacts = self.contacts.borrow().0.clone();
        if contacts.contains(&Contact::Stuck) {
            self.hold.hold(t, y, &contacts, &mut self.work)?;
        }
        for (i, c) in contacts.iter().enumerate() {
            g[i] = match c {
                Contact::Slip(sign) => sign * y[self.velocity[i]],
                Contact::Stuck => self.joints[i].stiction - self.work[i].abs(),
            };
        }
        Ok(())
    }

    fn switch(&mut self, t: f64, y: &mut [f64], fired: Option<usize>) -> Result<(), SimError> {
        if let Some(i) = fired {
            let now = self.contacts.borrow().0[i];
            match now {
                Contact::Slip(_) => {
                    // It stops: at rest exactly, then held if the friction can hold it.
                    y[self.velocity[i]] = 0.0;
                    self.contacts.borrow_mut().0[i] = Contact::Stuck;
                }
                Contact::Stuck => {
                    let contacts = self.contacts.borrow().0.clone();
                    self.hold.hold(t, y, &contacts, &mut self.work)?;
                    let h = self.work[i];
                    let sign = if h > 0.0 { -1.0 } else { 1.0 };
                    self.contacts.borrow_mut().0[i] = Contact::Slip(sign);
                }
            }
        }
        self.release(t, y)
    }
}

#[cfg(test)]
mod tests {
    use crate::motion::simulate::test_util::coulomb_arm;
    use crate::motion::simulate::{SimOptions, WithBreakpoints, ZeroTorque, simulate};
    use std::f64::consts::PI;

    /// The turning points of a free Coulomb oscillator `mu q'' = -k q - F sgn(q')` from rest at
    /// `a0`: each half cycle takes `pi sqrt(mu / k)` and takes `2 F / k` off the amplitude (so
    /// `4 F / k` per cycle), until a turning point lies within the stick band `F_s / k`.
    fn turning_points(a0: f64, band: f64, stick: f64) -> Vec<f64> {
        let mut out = vec![a0];
        let mut a = a0;
        while a.abs() > stick {
            a = -(a - a.signum() * 2.0 * band);
            out.push(a);
        }
        out
    }

    #[test]
    fn free_coulomb_oscillator_loses_4f_over_k_per_cycle_and_stops_in_the_band() {
        let (f, a0) = (0.056, 1.0);
        let (r, mu, k) = coulomb_arm(f, f);
        let (band, half) = (f / k, PI * (mu / k).sqrt());
        let want = turning_points(a0, band, band);
        // 1, -0.86, 0.72, ... -0.02: eight turning points, the last inside the band.
        assert_eq!(want.len(), 8);
        assert!((want[7] + 0.02).abs() < 1e-12, "{want:?}");
        let opts = SimOptions {
            output_dt: 1e-4,
            ..Default::default()
        };
        let t_end = (want.len() as f64 + 2.0) * half;
        let traj = simulate(&r, &ZeroTorque, &[0.0, a0], &[0.0, 0.0], t_end, &opts).unwrap();
        // The turning points: samples nearest each k * half.
        for (i, a) in want.iter().enumerate() {
            let t = i as f64 * half;
            let s = traj
                .samples
                .iter()
                .min_by(|x, y| (x.t - t).abs().total_cmp(&(y.t - t).abs()))
                .unwrap();
            // The velocity is 0 at a turning point: the position there is flat to 2nd order,
            // with a curvature of at most (k |a| + F) / mu.
            let slack = 0.5 * (k / mu) * (s.t - t).powi(2) * (a.abs() + band) + 1e-9;
            assert!(
                (s.q[1] - a).abs() < slack,
                "turning point {i} at t {t}: {} vs {a}",
                s.q[1]
            );
        }
        // Per cycle: 4 F / k, the closed form's linear decay.
        let cycle = |i: usize| want[2 * i].abs() - want[2 * i + 2].abs();
        assert!((cycle(0) - 4.0 * band).abs() < 1e-12);
        // At rest in the band from the last turning point on, exactly.
        let rest_from = (want.len() - 1) as f64 * half + 1e-3;
        for s in traj.samples.iter().filter(|s| s.t > rest_from) {
            assert!((s.q[1] - want[7]).abs() < 1e-8, "t {}: {}", s.t, s.q[1]);
            assert_eq!(s.qd[1], 0.0, "stuck exactly");
        }
        // The ledger closes with the friction's dissipation: F times the path slid.
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
        let last = traj.samples.last().unwrap();
        let path: f64 = want.windows(2).map(|w| (w[0] - w[1]).abs()).sum();
        assert!(
            (last.friction_dissipation - f * path).abs() < 1e-9 * f * path,
            "{} vs {}",
            last.friction_dissipation,
            f * path
        );
        assert!((0.5 * k * (a0 * a0 - want[7] * want[7]) - f * path).abs() < 1e-12);
    }

    #[test]
    fn stiction_holds_within_its_band_and_breaks_away_beyond() {
        let (f, fs) = (0.056, 0.08);
        let (r, mu, k) = coulomb_arm(f, fs);
        let opts = SimOptions::default();
        // Inside F_s / k (0.1 rad) but outside F / k: it never moves.
        let held = simulate(&r, &ZeroTorque, &[0.0, 0.09], &[0.0; 2], 2.0, &opts).unwrap();
        assert!(
            held.samples
                .iter()
                .all(|s| s.q[1] == 0.09 && s.qd[1] == 0.0)
        );
        // Beyond F_s / k: it breaks away at once, swings to -(a0 - 2 F / k) and sticks there
        // (inside the static band).
        let a0 = 0.15;
        let half = PI * (mu / k).sqrt();
        let free = simulate(&r, &ZeroTorque, &[0.0, a0], &[0.0; 2], 3.0 * half, &opts).unwrap();
        let end = free.samples.last().unwrap();
        assert!((end.q[1] + (a0 - 2.0 * f / k)).abs() < 1e-9, "{}", end.q[1]);
        assert_eq!(end.qd[1], 0.0);
        // A torque step on the motor breaks a stuck joint away when the pull it passes on exceeds
        // F_s: with link 1 driven by tau, the joint's holding torque is J2 / (J1 + J2) tau (the
        // spring unloaded). Below the level it stays stuck, above it slips.
        let level = fs;
        let j2_share = {
            let (_, j1, j2, _) = crate::motion::simulate::test_util::linear_arm(0.0);
            j2 / (j1 + j2)
        };
        for (tau, slips) in [
            (0.95 * level / j2_share, false),
            (1.05 * level / j2_share, true),
        ] {
            let step = move |t: f64, out: &mut [f64]| out[0] = if t >= 0.5 { tau } else { 0.0 };
            let input = WithBreakpoints::new(step, &[0.5]);
            let traj = simulate(&r, &input, &[0.0; 2], &[0.0; 2], 0.6, &opts).unwrap();
            let moved = traj.samples.iter().any(|s| s.q[1] != 0.0);
            assert_eq!(moved, slips, "tau {tau}");
            let bal = traj.energy_balance(&r);
            assert!(bal.relative() < 1e-9, "{bal:?}");
        }
    }

    #[test]
    fn a_clamped_motor_joint_leaves_the_passive_link_a_coulomb_oscillator() {
        // Ideal position control holding joint 1: the passive link alone, inertia J2.
        let f = 0.05;
        let (r, _, k) = coulomb_arm(f, f);
        let (_, _, j2, _) = crate::motion::simulate::test_util::linear_arm(0.0);
        let hold = crate::motion::simulate::test_util::Cubic::new(&[0.3], &[0.3], 0.1);
        let half = PI * (j2 / k).sqrt();
        let want = turning_points(0.8, f / k, f / k);
        let t_end = (want.len() as f64 + 1.0) * half;
        let traj = crate::motion::simulate::simulate_prescribed(
            &r,
            &hold,
            &[0.8],
            &[0.0],
            t_end,
            &SimOptions::default(),
        )
        .unwrap();
        let end = traj.samples.last().unwrap();
        assert!(
            (end.q[1] - want[want.len() - 1]).abs() < 1e-8,
            "{} vs {want:?}",
            end.q[1]
        );
        assert_eq!(end.qd[1], 0.0);
        let bal = traj.energy_balance(&r);
        assert!(bal.relative() < 1e-9, "{bal:?}");
    }
}
