//! The adaptive Dormand-Prince 5(4) integrator.

use super::error::SimError;

/// Options of the adaptive Dormand-Prince 5(4) integrator.
///
/// A step is accepted when the RMS over the components of `err_i / (atol + rtol * max(|y_i|,
/// |y_new_i|))` is at most 1, where `err_i` is the difference between the embedded 5th- and
/// 4th-order solutions: `rtol` and `atol` bound the local error per step, and the global error
/// is typically a modest multiple of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorOptions {
    /// Relative tolerance (default `1e-10`).
    pub rtol: f64,
    /// Absolute tolerance (default `1e-12`).
    pub atol: f64,
    /// Maximum number of step attempts, accepted and rejected (default `1_000_000`); exceeding it
    /// returns [`SimError::MaxSteps`] instead of running on.
    pub max_steps: usize,
    /// First step size; `None` (default) chooses it automatically (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Largest step size (default infinite).
    pub max_step: f64,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: f64::INFINITY,
        }
    }
}

impl IntegratorOptions {
    fn validate(&self) -> Result<(), SimError> {
        let bad = |what, value| Err(SimError::InvalidArgument { what, value });
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return bad("rtol (finite, >= 0)", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return bad("atol (finite, >= 0)", self.atol);
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return bad("tolerances (rtol and atol not both 0)", 0.0);
        }
        if let Some(h) = self.initial_step
            && !(h.is_finite() && h > 0.0)
        {
            return bad("initial_step (finite, > 0)", h);
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad("max_step (> 0)", self.max_step);
        }
        Ok(())
    }
}

/// Work done by an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The 5th-order weights: stage 7 is evaluated at the new point (FSAL).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Coefficients of the dense output: the 4th-order continuous extension of Dormand-Prince 5(4)
/// (Hairer, Norsett, Wanner, Solving ODEs I, II.6; `dopri5.f`, `contd5`), weights of `k_1..k_7`.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Integrates `y' = rhs(t, y)` from `(t0, y0)` and calls `observer(t, y)` at each of the sorted
/// `outputs` (times `>= t0`); the integration ends exactly at the last one.
///
/// The step size follows the error control alone, not the output spacing: an output inside a
/// step is interpolated with the 4th-order dense output of Dormand-Prince (Hairer's `contd5`),
/// whose error is of the order of the step's local error, so many outputs cost no extra steps.
/// An output that coincides with the end of a step that stopped at a breakpoint or at the last
/// output is the computed state there, not an interpolation.
///
/// The step never crosses a time in `breakpoints` (any order; those outside `(t0, t_last)` are
/// ignored): the integrator stops there and restarts with a fresh derivative, and on each interval
/// between stops it evaluates `rhs` only at times strictly inside (see
/// [`TorqueInput`](super::TorqueInput)), so a right-hand side that jumps at a breakpoint is
/// integrated as two smooth pieces. Errors from `rhs` are passed through; a step whose error
/// estimate is not finite is rejected and retried with a smaller step.
pub fn integrate<F, O>(
    rhs: F,
    t0: f64,
    y0: &[f64],
    outputs: &[f64],
    breakpoints: &[f64],
    options: &IntegratorOptions,
    observer: O,
) -> Result<Stats, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    O: FnMut(f64, &[f64]),
{
    integrate_with_events(
        rhs,
        (t0, y0),
        (outputs, breakpoints),
        options,
        observer,
        &mut NoEvents,
    )
}

/// State events: discontinuities of the right-hand side that depend on the state (a friction
/// joint that stops, or breaks away), located by the integrator.
///
/// Between events the right-hand side is smooth in the current *mode*, which the implementation
/// keeps. An event fires where one of the functions [`Events::values`] goes from `>= 0` to
/// `< 0` within a step: the integrator locates the earliest such time on the step's dense output
/// (bisection to rounding), takes a step that ends exactly there, and calls [`Events::switch`],
/// which may change the mode and the state; then it restarts with a fresh derivative, as at a
/// breakpoint. `switch` is also called (with no event) at the start and at every breakpoint, where
/// an input that jumps may change the mode (a torque step that breaks a stuck joint away).
pub(crate) trait Events {
    /// Number of event functions.
    fn count(&self) -> usize;
    /// The event functions of the current mode at `(t, y)` into `g` (length [`Events::count`]).
    fn values(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), SimError>;
    /// Switches the mode at `t` after event function `fired` crossed zero (`None`: the start or a
    /// breakpoint), and adjusts the state `y` if the new mode needs it.
    fn switch(&mut self, t: f64, y: &mut [f64], fired: Option<usize>) -> Result<(), SimError>;
}

/// No state events.
pub(crate) struct NoEvents;

impl Events for NoEvents {
    fn count(&self) -> usize {
        0
    }
    fn values(&mut self, _: f64, _: &[f64], _: &mut [f64]) -> Result<(), SimError> {
        Ok(())
    }
    fn switch(&mut self, _: f64, _: &mut [f64], _: Option<usize>) -> Result<(), SimError> {
        Ok(())
    }
}

/// Most state events one integration handles before it reports [`SimError::MaxSteps`] (a mode
/// that chatters).
const MAX_EVENTS: usize = 1_000_000;

/// [`integrate`] with state events ([`Events`]); `start` is `(t0, y0)`, `times` the outputs and
/// the breakpoints.
pub(crate) fn integrate_with_events<F, O, E>(
    mut rhs: F,
    (t0, y0): (f64, &[f64]),
    (outputs, breakpoints): (&[f64], &[f64]),
    options: &IntegratorOptions,
    mut observer: O,
    events: &mut E,
) -> Result<Stats, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    O: FnMut(f64, &[f64]),
    E: Events + ?Sized,
{
    options.validate()?;
    check_times(t0, outputs)?;
    let Some(&t_final) = outputs.last() else {
        return Ok(Stats::default());
    };
    let mut dp = Dopri::new(t0, y0, options);
    let mut out = Outputs {
        times: outputs,
        next: 0,
    };
    if events.count() > 0 {
        events.switch(t0, &mut dp.y, None)?;
    }
    // Outputs at the initial time (the checks above exclude earlier ones).
    while out.next < outputs.len() && outputs[out.next] <= t0 {
        observer(t0, &dp.y);
        out.next += 1;
    }
    if out.next < outputs.len() {
        for tb in hard_stops(t0, t_final, breakpoints) {
            dp.segment(&mut rhs, tb, &mut out, &mut observer, events)?;
        }
    }
    Ok(dp.stats)
}

fn check_times(t0: f64, outputs: &[f64]) -> Result<(), SimError> {
    if !t0.is_finite() {
        return Err(SimError::InvalidArgument {
            what: "initial time (finite)",
            value: t0,
        });
    }
    if outputs.iter().any(|t| !t.is_finite())
        || outputs.windows(2).any(|w| w[1] < w[0])
        || outputs.first().is_some_and(|&t| t < t0)
    {
        return Err(SimError::BadOutputTimes);
    }
    Ok(())
}

/// Where the integration must stop and restart: the breakpoints strictly inside
/// `(t0, t_final)`, sorted, then `t_final`.
fn hard_stops(t0: f64, t_final: f64, breakpoints: &[f64]) -> Vec<f64> {
    let mut stops: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| b.is_finite() && b > t0 && b < t_final)
        .collect();
    stops.sort_by(f64::total_cmp);
    stops.push(t_final);
    // Breakpoints closer than a few ulps are one.
    stops.dedup_by(|b, a| *b - *a <= 16.0 * f64::EPSILON * a.abs().max(b.abs()));
    if let Some(last) = stops.last_mut() {
        *last = t_final;
    }
    stops
}

/// The requested output times and the first one not yet delivered.
struct Outputs<'a> {
    times: &'a [f64],
    next: usize,
}

/// The interval `[lo, hi]` of times at which `rhs` may be evaluated on the current segment.
#[derive(Clone, Copy)]
struct Window {
    lo: f64,
    hi: f64,
}

impl Window {
    fn clamp(self, t: f64) -> f64 {
        t.clamp(self.lo, self.hi)
    }
}

/// The state of a Dormand-Prince integration between steps.
struct Dopri<'o> {
    options: &'o IntegratorOptions,
    t0: f64,
    t: f64,
    y: Vec<f64>,
    /// Stage derivatives; `k[0]` is `f(t, y)` (first same as last: `k[6]` of the previous step).
    k: [Vec<f64>; 7],
    ynew: Vec<f64>,
    ystage: Vec<f64>,
    /// Dense-output coefficients `r_2..r_5` of the last accepted step (`r_1` is `y`).
    dense: [Vec<f64>; 4],
    /// Proposed size of the next step (`None`: not chosen yet).
    h: Option<f64>,
    attempts: usize,
    /// State events handled.
    events: usize,
    last_rejected: bool,
    stats: Stats,
}

impl<'o> Dopri<'o> {
    fn new(t0: f64, y0: &[f64], options: &'o IntegratorOptions) -> Self {
        let dim = y0.len();
        Self {
            options,
            t0,
            t: t0,
            y: y0.to_vec(),
            k: std::array::from_fn(|_| vec![0.0; dim]),
            ynew: vec![0.0; dim],
            ystage: vec![0.0; dim],
            dense: std::array::from_fn(|_| vec![0.0; dim]),
            h: options.initial_step,
            attempts: 0,
            events: 0,
            last_rejected: false,
            stats: Stats::default(),
        }
    }

    /// Integrates from the current time to the stop `tb`, delivering the outputs on the way.
    fn segment<F, O, E>(
        &mut self,
        rhs: &mut F,
        tb: f64,
        out: &mut Outputs<'_>,
        observer: &mut O,
        events: &mut E,
    ) -> Result<(), SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
        O: FnMut(f64, &[f64]),
        E: Events + ?Sized,
    {
        let count = events.count();
        let (mut g_old, mut g_new) = (vec![0.0; count], vec![0.0; count]);
        let win = self.restart(rhs, tb, events, &mut g_old)?;
        let mut hprop = match self.h {
            Some(h) => h,
            None => self.initial_step(rhs, tb, win)?,
        };
        while self.t < tb {
            let (hs, landing) = self.next_step(hprop, tb)?;
            let err = self.attempt(rhs, hs, win)?;
            if !(err.is_finite() && err <= 1.0) {
                hprop = self.reject(hs, err);
                continue;
            }
            let hnext = hs * self.grow(err);
            // A step shortened to land on a stop says little about the right step size.
            hprop = if landing { hnext.max(hprop) } else { hnext };
            let t_new = if landing { tb } else { self.t + hs };
            if count > 0
                && self.step_events(
                    rhs,
                    (t_new, hs, win),
                    (out, observer),
                    events,
                    (&mut g_old, &mut g_new),
                )?
            {
                continue;
            }
            self.accept(t_new, hs, out, observer);
        }
        self.h = Some(hprop);
        Ok(())
    }

    /// Starts a segment towards the stop `tb`: the window `rhs` may be evaluated in, the mode
    /// switched at a breakpoint (where the input may have jumped), the event values into `g_old`
    /// and `f(t, y)` into `k[0]`.
    fn restart<F, E>(
        &mut self,
        rhs: &mut F,
        tb: f64,
        events: &mut E,
        g_old: &mut [f64],
    ) -> Result<Window, SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
        E: Events + ?Sized,
    {
        // Evaluate only inside (ta, tb): nudge by one ulp off each breakpoint.
        let lo = if self.t == self.t0 {
            self.t0
        } else {
            self.t.next_up()
        };
        let win = Window {
            lo,
            hi: tb.next_down().max(lo),
        };
        if !g_old.is_empty() {
            if self.t != self.t0 {
                events.switch(win.clamp(self.t), &mut self.y, None)?;
            }
            events.values(win.clamp(self.t), &self.y, g_old)?;
        }
        rhs(win.clamp(self.t), &self.y, &mut self.k[0])?;
        self.stats.evaluations += 1;
        Ok(win)
    }

    /// The size of the next attempt towards `tb` from the proposed `hprop`, and whether it lands
    /// on `tb`; an error when the attempts run out or the step is too small.
    #[inline]
    fn next_step(&mut self, hprop: f64, tb: f64) -> Result<(f64, bool), SimError> {
        let remaining = tb - self.t;
        let mut hs = hprop.min(self.options.max_step);
        let landing = hs * 1.01 >= remaining;
        if landing {
            hs = remaining;
        }
        self.attempts += 1;
        if self.attempts > self.options.max_steps {
            return Err(SimError::MaxSteps {
                t: self.t,
                steps: self.attempts - 1,
            });
        }
        // A step shortened to land on a stop may be as short as it likes.
        let t = self.t;
        if !landing && (hs <= 4.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE) || t + hs == t) {
            return Err(SimError::StepTooSmall { t, h: hs });
        }
        Ok((hs, landing))
    }

    /// Rejects the attempted step of size `hs` with error `err`: the size to try next.
    #[inline]
    fn reject(&mut self, hs: f64, err: f64) -> f64 {
        self.stats.rejected += 1;
        self.last_rejected = true;
        let fac = if err.is_finite() {
            (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, 1.0)
        } else {
            FAC_MIN
        };
        hs * fac
    }

    /// The state events of the accepted step of size `hs` to `t_new` (`g_old` at its start):
    /// whether one fired, the step then ended at it and the values restarted there; else the
    /// values at `t_new` move into `g_old`.
    #[inline]
    fn step_events<F, O, E>(
        &mut self,
        rhs: &mut F,
        (t_new, hs, win): (f64, f64, Window),
        (out, observer): (&mut Outputs<'_>, &mut O),
        events: &mut E,
        (g_old, g_new): (&mut [f64], &mut [f64]),
    ) -> Result<bool, SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
        O: FnMut(f64, &[f64]),
        E: Events + ?Sized,
    {
        events.values(win.clamp(t_new), &self.ynew, g_new)?;
        if let Some((theta, fired)) = self.locate(hs, win, events, g_old, g_new)? {
            self.event(rhs, (theta, hs, fired), win, (out, observer), events)?;
            events.values(win.clamp(self.t), &self.y, g_old)?;
            return Ok(true);
        }
        g_old.copy_from_slice(g_new);
        Ok(false)
    }

    /// The earliest zero crossing (`>= 0` to `< 0`) of an event function within the step of size
    /// `hs` just attempted (`g_old` at its start, `g_new` at its end): `(theta, function)` with
    /// `theta` in `(0, 1]` the fraction of the step, by bisection on the dense output.
    fn locate<E: Events + ?Sized>(
        &mut self,
        hs: f64,
        win: Window,
        events: &mut E,
        g_old: &[f64],
        g_new: &mut [f64],
    ) -> Result<Option<(f64, usize)>, SimError> {
        let crossed = |g: &[f64]| g_old.iter().zip(g).position(|(a, b)| *a >= 0.0 && *b < 0.0);
        if crossed(g_new).is_none() {
            return Ok(None);
        }
        self.prepare_dense(hs);
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut g = vec![0.0; g_old.len()];
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            self.interpolate(mid);
            let state = self.ystage.clone();
            events.values(win.clamp(self.t + mid * hs), &state, &mut g)?;
            if crossed(&g).is_some() {
                hi = mid;
                g_new.copy_from_slice(&g);
            } else {
                lo = mid;
            }
        }
        Ok(crossed(g_new).map(|i| (hi, i)))
    }

    /// Ends the step at the located event `theta` of the step of size `hs` (a new step from the
    /// same state, of size `theta hs`), delivers the outputs up to it, switches the mode and
    /// restarts with a fresh derivative.
    fn event<F, O, E>(
        &mut self,
        rhs: &mut F,
        (theta, hs, fired): (f64, f64, usize),
        win: Window,
        (out, observer): (&mut Outputs<'_>, &mut O),
        events: &mut E,
    ) -> Result<(), SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
        O: FnMut(f64, &[f64]),
        E: Events + ?Sized,
    {
        self.events += 1;
        if self.events > MAX_EVENTS {
            return Err(SimError::MaxSteps {
                t: self.t,
                steps: self.attempts,
            });
        }
        let h_event = theta * hs;
        let t_event = self.t + h_event;
        if t_event > self.t {
            self.attempt(rhs, h_event, win)?;
            self.accept(t_event, h_event, out, observer);
        }
        events.switch(win.clamp(self.t), &mut self.y, Some(fired))?;
        rhs(win.clamp(self.t), &self.y, &mut self.k[0])?;
        self.stats.evaluations += 1;
        Ok(())
    }

    /// Stages 2..7 of a step of size `hs` from `(t, y)`: the 5th-order solution into `ynew`, and
    /// the RMS of the scaled error estimate.
    fn attempt<F>(&mut self, rhs: &mut F, hs: f64, win: Window) -> Result<f64, SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    {
        let dim = self.y.len();
        for s in 1..7 {
            for i in 0..dim {
                let mut acc = 0.0;
                for (j, kj) in self.k.iter().enumerate().take(s) {
                    acc += A[s][j] * kj[i];
                }
                self.ystage[i] = self.y[i] + hs * acc;
            }
            if s == 6 {
                self.ynew.copy_from_slice(&self.ystage);
            }
            rhs(win.clamp(self.t + C[s] * hs), &self.ystage, &mut self.k[s])?;
            self.stats.evaluations += 1;
        }
        let (atol, rtol) = (self.options.atol, self.options.rtol);
        let mut sum = 0.0;
        for i in 0..dim {
            let mut e = 0.0;
            for (ej, kj) in E.iter().zip(&self.k) {
                e += ej * kj[i];
            }
            let sc = atol + rtol * self.y[i].abs().max(self.ynew[i].abs());
            // (An exactly zero error estimate is zero even where the scale is 0.)
            let r = if e == 0.0 { 0.0 } else { hs * e / sc };
            sum += r * r;
        }
        Ok(if dim == 0 {
            0.0
        } else {
            (sum / dim as f64).sqrt()
        })
    }

    /// Step-size factor after an accepted step with error `err`.
    fn grow(&mut self, err: f64) -> f64 {
        let fac = if err == 0.0 {
            FAC_MAX
        } else {
            (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
        };
        // No growth right after a rejection.
        let fac = if self.last_rejected {
            fac.min(1.0)
        } else {
            fac
        };
        self.last_rejected = false;
        fac
    }

    /// Takes the attempted step of size `hs` to `t_new`: delivers the outputs in `(t, t_new]`,
    /// then moves the state on.
    fn accept<O: FnMut(f64, &[f64])>(
        &mut self,
        t_new: f64,
        hs: f64,
        out: &mut Outputs<'_>,
        observer: &mut O,
    ) {
        self.stats.accepted += 1;
        let before = out.next;
        while out.next < out.times.len() && out.times[out.next] < t_new {
            if out.next == before {
                self.prepare_dense(hs);
            }
            let t_out = out.times[out.next];
            self.interpolate((t_out - self.t) / hs);
            observer(t_out, &self.ystage);
            out.next += 1;
        }
        // Exactly at the end of the step: the computed state itself.
        while out.next < out.times.len() && out.times[out.next] <= t_new {
            observer(out.times[out.next], &self.ynew);
            out.next += 1;
        }
        self.t = t_new;
        std::mem::swap(&mut self.y, &mut self.ynew);
        self.k.swap(0, 6);
    }

    /// The coefficients `r_2..r_5` of the dense output of the step of size `hs` from `y` to
    /// `ynew` (`k` holding its stages).
    fn prepare_dense(&mut self, hs: f64) {
        let [r2, r3, r4, r5] = &mut self.dense;
        for i in 0..self.y.len() {
            let dy = self.ynew[i] - self.y[i];
            let bspl = hs * self.k[0][i] - dy;
            r2[i] = dy;
            r3[i] = bspl;
            r4[i] = dy - hs * self.k[6][i] - bspl;
            let mut acc = 0.0;
            for (dj, kj) in D.iter().zip(&self.k) {
                acc += dj * kj[i];
            }
            r5[i] = hs * acc;
        }
    }

    /// The dense output at `theta` (0 at `t`, 1 at the end of the step) into `ystage`.
    fn interpolate(&mut self, theta: f64) {
        let theta1 = 1.0 - theta;
        let [r2, r3, r4, r5] = &self.dense;
        for i in 0..self.y.len() {
            self.ystage[i] =
                self.y[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
        }
    }

    /// Hairer's initial step heuristic (Hairer, Norsett, Wanner, Solving ODEs I, II.4), for a
    /// first step towards `tb`; `k[0]` holds `f(t, y)`.
    fn initial_step<F>(&mut self, rhs: &mut F, tb: f64, win: Window) -> Result<f64, SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    {
        let options = self.options;
        let (t, y, f0) = (self.t, &self.y, &self.k[0]);
        let dim = y.len();
        if dim == 0 {
            return Ok((tb - t).min(options.max_step));
        }
        let sc: Vec<f64> = y
            .iter()
            .map(|v| options.atol + options.rtol * v.abs())
            .collect();
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let s: f64 = v.map(|x| x * x).sum();
            (s / dim as f64).sqrt()
        };
        let d0 = rms(&mut y.iter().zip(&sc).map(|(a, s)| a / s));
        let d1 = rms(&mut f0.iter().zip(&sc).map(|(a, s)| a / s));
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 || !d1.is_finite() {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(tb - t).min(options.max_step);
        for i in 0..dim {
            self.ystage[i] = y[i] + h0 * f0[i];
        }
        // k[1] is free until the first step's stages overwrite it.
        rhs(win.clamp(t + h0), &self.ystage, &mut self.k[1])?;
        self.stats.evaluations += 1;
        let d2 = rms(&mut self.k[1]
            .iter()
            .zip(&self.k[0])
            .zip(&sc)
            .map(|((a, b), s)| (a - b) / s))
            / h0;
        let dm = d1.max(d2);
        let h1 = if !dm.is_finite() || dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        Ok((100.0 * h0).min(h1).min(options.max_step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::simulate::test_util::run_ode;

    #[test]
    fn exponential_growth_and_decay() {
        let outputs: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        for lambda in [1.0, -1.0, -20.0] {
            let (out, stats) = run_ode(
                |_, y, dy| {
                    dy[0] = lambda * y[0];
                    Ok(())
                },
                &[1.0],
                &outputs,
                &[],
                &IntegratorOptions::default(),
            )
            .unwrap();
            assert_eq!(out.len(), outputs.len());
            let mut worst = 0.0_f64;
            for ((t, y), want_t) in out.iter().zip(&outputs) {
                assert_eq!(t, want_t, "output times are exact");
                let exact = (lambda * t).exp();
                worst = worst.max((y[0] - exact).abs() / (exact + 1e-12 / 1e-10));
            }
            assert!(worst < 2e-9, "lambda {lambda}: relative error {worst:e}");
            assert!(stats.accepted > 0 && stats.evaluations > 6 * stats.accepted);
        }
    }

    #[test]
    fn harmonic_oscillator_twenty_periods() {
        let w = 2.0 * std::f64::consts::PI;
        let outputs: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
        let (out, _) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &outputs,
            &[],
            &IntegratorOptions::default(),
        )
        .unwrap();
        let worst = out
            .iter()
            .map(|(t, y)| {
                (y[0] - (w * t).cos())
                    .abs()
                    .max((y[1] / w + (w * t).sin()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "error {worst:e} after 20 periods");
        // Looser tolerance, looser answer, fewer steps: the tolerance is actually in control.
        let loose = IntegratorOptions {
            rtol: 1e-6,
            atol: 1e-8,
            ..Default::default()
        };
        let (out6, s6) = run_ode(
            |_, y, dy| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            },
            &[1.0, 0.0],
            &[20.0],
            &[],
            &loose,
        )
        .unwrap();
        let e6 = (out6[0].1[0] - 1.0).abs();
        assert!(e6 < 1e-4 && e6 > worst, "rtol 1e-6 error {e6:e}");
        assert!(s6.accepted < 2000);
    }

    #[test]
    fn breakpoints_are_not_stepped_across() {
        // y' = step(t - 0.5) + 2 |t - 0.7|: y(1) = 0.5 + (0.49 + 0.09).
        let f = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t >= 0.5 { 1.0 } else { 0.0 } + 2.0 * (t - 0.7).abs();
            Ok(())
        };
        let (out, stats) = run_ode(
            f,
            &[0.0],
            &[0.25, 1.0],
            &[0.7, 0.5, 3.0, -1.0],
            &Default::default(),
        )
        .unwrap();
        assert_eq!(out[0].0, 0.25);
        assert!((out[0].1[0] - 2.0 * (0.7 * 0.25 - 0.25 * 0.25 / 2.0)).abs() < 1e-15);
        assert!((out[1].1[0] - 1.08).abs() < 1e-14, "{}", out[1].1[0]);
        assert_eq!(stats.rejected, 0, "piecewise polynomial: no step rejected");
        // The value exactly at a breakpoint is never used: a spike there changes nothing.
        let spike = |t: f64, _: &[f64], dy: &mut [f64]| {
            dy[0] = if t == 0.5 { 1e9 } else { 1.0 };
            Ok(())
        };
        let (out, _) = run_ode(spike, &[0.0], &[1.0], &[0.5], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.0).abs() < 1e-14);
        // Without the breakpoint the step is still integrated, at the cost of rejections.
        let (out, stats) = run_ode(f, &[0.0], &[1.0], &[], &Default::default()).unwrap();
        assert!((out[0].1[0] - 1.08).abs() < 1e-8);
        assert!(stats.rejected > 0);
    }

    #[test]
    fn integrator_errors_instead_of_hanging() {
        let few = IntegratorOptions {
            max_steps: 10,
            ..Default::default()
        };
        let osc = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[100.0], &[], &few),
            Err(SimError::MaxSteps { steps: 10, .. })
        ));
        // Blow-up at t = 1.
        let blow = |_: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[0] * y[0];
            Ok(())
        };
        let e = run_ode(blow, &[1.0], &[2.0], &[], &Default::default()).unwrap_err();
        assert!(
            matches!(e, SimError::StepTooSmall { .. } | SimError::MaxSteps { .. }),
            "{e}"
        );
        let bad = IntegratorOptions {
            rtol: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            run_ode(osc, &[1.0, 0.0], &[1.0], &[], &bad),
            Err(SimError::InvalidArgument { .. })
        ));
        assert_eq!(
            run_ode(osc, &[1.0, 0.0], &[1.0, 0.5], &[], &Default::default()).unwrap_err(),
            SimError::BadOutputTimes
        );
        // rhs errors pass through.
        let failing = |t: f64, _: &[f64], _: &mut [f64]| Err(SimError::NonFinite { t });
        assert!(matches!(
            run_ode(failing, &[1.0], &[1.0], &[], &Default::default()),
            Err(SimError::NonFinite { .. })
        ));
        // No outputs: nothing to do.
        let (out, stats) = run_ode(osc, &[1.0, 0.0], &[], &[], &Default::default()).unwrap();
        assert!(out.is_empty() && stats.evaluations == 0);
    }

    /// `y'' + 2 sigma y' + w0^2 y = 0`, `y(0) = 1`, `y'(0) = 0`, as `[y, y']`.
    fn damped(w0: f64, sigma: f64) -> impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError> {
        move |_, y, dy| {
            dy[0] = y[1];
            dy[1] = -w0 * w0 * y[0] - 2.0 * sigma * y[1];
            Ok(())
        }
    }

    /// Its closed form, `[y, y']` at `t`.
    fn damped_exact(w0: f64, sigma: f64, t: f64) -> [f64; 2] {
        let wd = (w0 * w0 - sigma * sigma).sqrt();
        let e = (-sigma * t).exp();
        [
            e * ((wd * t).cos() + sigma / wd * (wd * t).sin()),
            -e * w0 * w0 / wd * (wd * t).sin(),
        ]
    }

    #[test]
    fn dense_output_follows_the_closed_form_between_steps() {
        let (w0, sigma) = (2.0 * std::f64::consts::PI, 0.3);
        let outputs: Vec<f64> = (0..=100_000).map(|i| i as f64 * 1e-4).collect();
        for rtol in [1e-6, 1e-8, 1e-10] {
            let options = IntegratorOptions {
                rtol,
                atol: 1e-2 * rtol,
                ..Default::default()
            };
            let (out, stats) =
                run_ode(damped(w0, sigma), &[1.0, 0.0], &outputs, &[], &options).unwrap();
            assert_eq!(out.len(), outputs.len());
            // Far fewer steps than outputs: nearly all outputs are interpolated.
            assert!(stats.accepted * 20 < outputs.len(), "{stats:?}");
            let mut worst = 0.0_f64;
            for ((t, y), want_t) in out.iter().zip(&outputs) {
                assert_eq!(t, want_t);
                let [x, v] = damped_exact(w0, sigma, *t);
                worst = worst.max((y[0] - x).abs()).max((y[1] - v).abs() / w0);
            }
            // The interpolant is as good as the steps (amplitude 1, so rtol is the error
            // scale); linear interpolation at this step size would be off by h^2 w0^2 / 8,
            // about 1e-3 at rtol = 1e-6.
            assert!(worst < 5.0 * rtol, "rtol {rtol:e}: worst error {worst:e}");
        }
    }

    #[test]
    fn dense_output_is_exact_for_quartics_and_fourth_order() {
        // One step over [0, 2]: the error estimate of a quadrature with a cubic integrand is 0.
        let one_step = IntegratorOptions {
            initial_step: Some(2.0),
            ..Default::default()
        };
        let outputs: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
        let (out, stats) = run_ode(
            |t, _, dy| {
                dy[0] = 4.0 * t * t * t - 3.0 * t * t + 1.0;
                Ok(())
            },
            &[0.0],
            &outputs,
            &[],
            &one_step,
        )
        .unwrap();
        assert_eq!(stats.accepted, 1);
        for (t, y) in &out {
            let exact = t.powi(4) - t.powi(3) + t;
            assert!((y[0] - exact).abs() < 1e-14, "t {t}: {} vs {exact}", y[0]);
        }
        // y' = 5 t^4: the step (5th order) is still exact, the interpolant (4th order) is
        // not, and its error scales as h^5.
        let mid_error = |h: f64| {
            let options = IntegratorOptions {
                initial_step: Some(h),
                max_step: h,
                rtol: 1.0,
                atol: 1.0,
                ..Default::default()
            };
            let (out, stats) = run_ode(
                |t, _, dy| {
                    dy[0] = 5.0 * t.powi(4);
                    Ok(())
                },
                &[0.0],
                &[0.5 * h, h],
                &[],
                &options,
            )
            .unwrap();
            assert_eq!(stats.accepted, 1);
            assert!((out[1].1[0] - h.powi(5)).abs() < 1e-15 * h.powi(5));
            (out[0].1[0] - (0.5 * h).powi(5)).abs()
        };
        let (e1, e2) = (mid_error(1.0), mid_error(0.5));
        assert!(e1 > 1e-4, "the interpolant is genuinely 4th order: {e1:e}");
        assert!((e1 / e2 - 32.0).abs() < 1e-6, "{e1:e} / {e2:e}");
    }

    #[test]
    fn output_spacing_does_not_change_the_steps() {
        let (w0, sigma) = (2.0 * std::f64::consts::PI, 0.3);
        let coarse: Vec<f64> = (0..=10_000).map(|i| i as f64 * 1e-3).collect();
        let fine: Vec<f64> = (0..=1_000_000).map(|i| i as f64 * 1e-5).collect();
        let opts = IntegratorOptions::default();
        let (out_c, s_c) = run_ode(damped(w0, sigma), &[1.0, 0.0], &coarse, &[], &opts).unwrap();
        let (out_f, s_f) = run_ode(damped(w0, sigma), &[1.0, 0.0], &fine, &[], &opts).unwrap();
        assert_eq!(s_c, s_f);
        // Same steps, same interpolant: the common output times agree to rounding.
        for (i, (t, y)) in out_c.iter().enumerate() {
            let (tf, yf) = &out_f[100 * i];
            assert!((t - tf).abs() < 1e-12);
            assert!((y[0] - yf[0]).abs() < 1e-14 && (y[1] - yf[1]).abs() < 1e-13);
        }
        let [x, _] = damped_exact(w0, sigma, 10.0);
        let end = &out_f.last().unwrap().1;
        assert!((end[0] - x).abs() < 1e-9);
    }

    #[test]
    fn outputs_at_stops_are_the_computed_states() {
        // Nonlinear, with an input that switches at t = 0.5.
        let f = |t: f64, y: &[f64], dy: &mut [f64]| {
            let u = if t < 0.5 { 1.0 } else { -2.0 };
            dy[0] = y[1];
            dy[1] = -y[0].sin() + u;
            Ok(())
        };
        let opts = IntegratorOptions::default();
        let all: Vec<f64> = (0..=40).map(|i| i as f64 * 0.025).collect();
        let (out, _) = run_ode(f, &[0.3, 0.0], &all, &[0.5], &opts).unwrap();
        // Integrating to the breakpoint as the final time takes the same steps to it and ends
        // with the computed state; an output at the breakpoint must be that state, bit for bit.
        let (to_bp, _) = run_ode(f, &[0.3, 0.0], &[0.5], &[0.5], &opts).unwrap();
        let at_bp = out.iter().find(|(t, _)| *t == 0.5).unwrap();
        assert_eq!(at_bp.1, to_bp[0].1);
        let last = out.last().unwrap();
        assert_eq!(last.0, 1.0, "the final time is reached exactly");
        // And the breakpoint is honoured: compare with two integrations joined at 0.5.
        let (second, _) = run_ode(
            |t, y, dy| f(t + 0.5, y, dy),
            &to_bp[0].1,
            &[0.5],
            &[],
            &opts,
        )
        .unwrap();
        for (a, b) in last.1.iter().zip(&second[0].1) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
