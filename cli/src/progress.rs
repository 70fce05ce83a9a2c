//! Progress bars for long sweeps and long simulations: drawn on stderr once the work has run for
//! a second, hidden when stderr is not a terminal (indicatif's rule), cleared at the end.

use flatarm::simulate::TorqueInput;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How long a sweep or a simulation runs before its bar appears.
const DELAY: Duration = Duration::from_secs(1);

/// Counts the finished runs of any number of sweeps against one total.
pub struct SweepBar {
    bar: ProgressBar,
    start: Instant,
    shown: AtomicBool,
    done: AtomicU64,
}

impl SweepBar {
    /// A bar for `total` runs, labelled `what`; not drawn yet.
    pub fn new(what: &str, total: u64) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} simulations, {eta} left")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        SweepBar {
            bar,
            start: Instant::now(),
            shown: AtomicBool::new(false),
            done: AtomicU64::new(0),
        }
    }

    /// The sweeps' progress callback: `done > 0` means one more run has finished.
    pub fn update(&self, done: usize, _total: usize) {
        if done == 0 {
            return;
        }
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if self.start.elapsed() >= DELAY && !self.shown.swap(true, Ordering::Relaxed) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_position(n);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A simulation's torque input that also shows how far the simulation has got: the simulator
/// asks for the torques at every evaluation of the model, at the time it has reached, so the
/// bar follows the simulated time (back to 0 when another simulation starts with it).
pub struct SimulationBar<'a> {
    input: &'a dyn TorqueInput,
    bar: ProgressBar,
    start: Instant,
    shown: AtomicBool,
    /// Evaluations since the clock was last read (reading it at every one would cost more
    /// than a small arm's model).
    calls: Cell<u32>,
}

/// The bar is updated every this many evaluations.
const EVERY: u32 = 256;

impl<'a> SimulationBar<'a> {
    /// Wraps `input` for a simulation to `t_end` s; not drawn yet.
    pub fn new(input: &'a dyn TorqueInput, t_end: f64) -> Self {
        let len = (t_end * 1e3).ceil().max(1.0) as u64;
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} ms of simulated time, {elapsed} so far",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message("simulating");
        SimulationBar {
            input,
            bar,
            start: Instant::now(),
            shown: AtomicBool::new(false),
            calls: Cell::new(0),
        }
    }

    /// Changes the bar's label (for the next simulation run with this input).
    pub fn set_message(&self, what: &'static str) {
        self.bar.set_message(what);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }

    fn tick(&self, t: f64) {
        let calls = self.calls.get().wrapping_add(1);
        self.calls.set(calls);
        if !calls.is_multiple_of(EVERY) {
            return;
        }
        if self.start.elapsed() >= DELAY && !self.shown.swap(true, Ordering::Relaxed) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_position((t.max(0.0) * 1e3) as u64);
    }
}

impl TorqueInput for SimulationBar<'_> {
    fn torques(&self, t: f64, tau: &mut [f64]) {
        self.tick(t);
        self.input.torques(t, tau);
    }

    fn torques_with_state(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        self.tick(t);
        self.input.torques_with_state(t, q, qd, tau);
    }

    fn breakpoints(&self) -> &[f64] {
        self.input.breakpoints()
    }

    fn motors(&self) -> Option<usize> {
        self.input.motors()
    }
}

#[cfg(test)]
mod tests {
    use super::SimulationBar;
    use flatarm::simulate::{AfterEnd, SampledProfile, TorqueInput};

    /// The bar passes the input through unchanged: torques, with and without the state, its
    /// breakpoints and its number of motors.
    #[test]
    fn the_simulation_bar_is_transparent() {
        let profile = SampledProfile::from_samples(
            0.1,
            &[vec![0.0, 1.0], vec![2.0, -1.0], vec![4.0, 0.5]],
            AfterEnd::Zero,
        )
        .expect("profile");
        let bar = SimulationBar::new(&profile, 1.0);
        assert_eq!(bar.breakpoints(), profile.breakpoints());
        assert_eq!(bar.motors(), profile.motors());
        for i in 0..1000 {
            let t = 0.3 * f64::from(i) / 1000.0;
            let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
            bar.torques_with_state(t, &[0.1, 0.2, 0.0], &[0.0; 3], &mut a);
            profile.torques_with_state(t, &[0.1, 0.2, 0.0], &[0.0; 3], &mut b);
            assert_eq!(a, b, "t {t}");
            bar.torques(t, &mut a);
            profile.torques(t, &mut b);
            assert_eq!(a, b, "t {t}");
        }
        bar.finish();
    }
}
