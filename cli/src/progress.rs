//! Progress of long sweeps and long simulations on stderr. On a terminal, a bar, drawn once the
//! work has run for a second and cleared at the end. Otherwise (a log, a pipe, CI) plain lines
//! such as `simulate: 42 % (1.3 of 3.0 s simulated)`, at most one every [`LINE_EVERY`] and none
//! in the first [`LINE_EVERY`] ([`Throttle`]), so that a short run prints nothing.

use flatarm::motion::simulate::TorqueInput;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::Cell;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How long a sweep or a simulation runs before its bar appears.
const DELAY: Duration = Duration::from_secs(1);

/// The least time between two plain progress lines, and before the first.
pub const LINE_EVERY: Duration = Duration::from_secs(5);

/// When a plain progress line is due: at [`LINE_EVERY`] after the start, then at most one every
/// [`LINE_EVERY`]. Shared between threads; the time is given, so that it can be tested.
#[derive(Debug, Default)]
pub struct Throttle {
    /// When the last line was printed, ms after the start (0: none yet).
    last_ms: AtomicU64,
}

impl Throttle {
    /// No line printed yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether a line is due `elapsed` after the start; a `true` counts as printed (only one of
    /// the threads that ask at the same moment gets it).
    pub fn due(&self, elapsed: Duration) -> bool {
        let now = u64::try_from(elapsed.as_millis()).unwrap_or(u64::MAX);
        let every = LINE_EVERY.as_millis() as u64;
        let last = self.last_ms.load(Ordering::Relaxed);
        now >= last.saturating_add(every)
            && self
                .last_ms
                .compare_exchange(last, now, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
    }
}

/// The plain progress line of a sweep: `compare: 42 % (120 of 286 simulations)`.
pub fn sweep_line(what: &str, done: u64, total: u64) -> String {
    let percent = (100 * done.min(total)).checked_div(total).unwrap_or(100);
    format!("{what}: {percent} % ({done} of {total} simulations)")
}

/// The plain progress line of a simulation at `t` of `t_end` s:
/// `simulate: 42 % (1.3 of 3.0 s simulated)`, with what it is doing beside `simulate` when it
/// is not the first run.
pub fn simulation_line(label: Option<&str>, t: f64, t_end: f64) -> String {
    let t = t.clamp(0.0, t_end.max(0.0));
    let percent = if t_end > 0.0 {
        (100.0 * t / t_end).floor()
    } else {
        100.0
    };
    let what = label.map_or("simulate".to_string(), |l| format!("simulate ({l})"));
    format!("{what}: {percent:.0} % ({t:.1} of {t_end:.1} s simulated)")
}

/// Counts the finished runs of any number of sweeps against one total.
pub struct SweepBar {
    bar: ProgressBar,
    what: String,
    total: u64,
    start: Instant,
    shown: AtomicBool,
    done: AtomicU64,
    /// Plain lines instead of the bar (stderr is not a terminal).
    lines: Option<Throttle>,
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
            what: what.to_string(),
            total,
            start: Instant::now(),
            shown: AtomicBool::new(false),
            done: AtomicU64::new(0),
            lines: (!std::io::stderr().is_terminal()).then(Throttle::new),
        }
    }

    /// The sweeps' progress callback: `done > 0` means one more run has finished.
    pub fn update(&self, done: usize, _total: usize) {
        if done == 0 {
            return;
        }
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(lines) = &self.lines {
            if lines.due(self.start.elapsed()) {
                eprintln!("{}", sweep_line(&self.what, n, self.total));
            }
            return;
        }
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
    t_end: f64,
    /// What the run is doing, once it is no longer the first simulation.
    label: Cell<Option<&'static str>>,
    start: Instant,
    shown: AtomicBool,
    /// Plain lines instead of the bar (stderr is not a terminal).
    lines: Option<Throttle>,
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
            t_end,
            label: Cell::new(None),
            start: Instant::now(),
            shown: AtomicBool::new(false),
            lines: (!std::io::stderr().is_terminal()).then(Throttle::new),
            calls: Cell::new(0),
        }
    }

    /// Changes the bar's label (for the next simulation run with this input).
    pub fn set_message(&self, what: &'static str) {
        self.label.set(Some(what));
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
        if let Some(lines) = &self.lines {
            if lines.due(self.start.elapsed()) {
                eprintln!("{}", simulation_line(self.label.get(), t, self.t_end));
            }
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
    use super::{LINE_EVERY, SimulationBar, Throttle, simulation_line, sweep_line};
    use std::time::Duration;

    /// With a clock given by hand: nothing in the first five seconds (a short run prints
    /// nothing), then at most one line every five seconds however often it is asked.
    #[test]
    fn plain_lines_are_throttled() {
        let throttle = Throttle::new();
        let ms = Duration::from_millis;
        let printed: Vec<u64> = (0..=23_000)
            .step_by(7)
            .filter(|&t| throttle.due(ms(t)))
            .collect();
        assert_eq!(LINE_EVERY, ms(5000));
        // 7 ms steps: the first ask at or after 5 s, then 5 s after each.
        assert_eq!(printed, [5005, 10010, 15015, 20020]);
        let short = Throttle::new();
        assert!((0..4900).all(|t| !short.due(ms(t))));
        // Several threads asking at once: one line.
        let shared = Throttle::new();
        let count = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4).map(|_| s.spawn(|| shared.due(ms(6000)))).collect();
            handles
                .into_iter()
                .filter_map(|h| h.join().ok())
                .filter(|&due| due)
                .count()
        });
        assert_eq!(count, 1);
    }

    #[test]
    fn plain_lines_say_how_far() {
        assert_eq!(
            simulation_line(None, 1.3, 3.0),
            "simulate: 43 % (1.3 of 3.0 s simulated)"
        );
        assert_eq!(
            simulation_line(Some("checking with looser tolerances"), 4.0, 3.0),
            "simulate (checking with looser tolerances): 100 % (3.0 of 3.0 s simulated)"
        );
        assert_eq!(
            sweep_line("compare", 120, 286),
            "compare: 41 % (120 of 286 simulations)"
        );
    }
    use flatarm::motion::simulate::{AfterEnd, SampledProfile, TorqueInput};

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
