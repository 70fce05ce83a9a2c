//! The motor limits of a replanned motion at their true extrema, and the shortest time within
//! them: a grid brackets every local maximum of each torque and speed, Brent's method refines the
//! candidates (as `flatarm::motion::limits::extrema`), and the time is bracketed and then found by
//! regula falsi on the logarithm of the peak-to-limit ratio against the logarithm of the time
//! (where a motion from rest is a straight line: torques go as `1 / t_f^2`, speeds as `1 / t_f`).

use super::grid_basis::{ORDERS, Scaled, Times};
use super::segment::{Segment, Table};
use super::{CAP, End, MAX_DURATION, MIN_DURATION, Online, OnlineError};
use crate::FlatRobot;
use crate::math::{brent_max, brent_max_seeded, brent_min_seeded};
use flatarm_core::MotorLimit;

/// Grid intervals over a replanned motion: its torques are polynomials of degree at most 21 in
/// normalised time (smooth functions of them on a proximal chain), whose extrema are farther
/// apart than `1 / GRID`.
pub const GRID: usize = 64;

/// Grid intervals while a search decides (half of [`GRID`]).
pub(super) const DECIDE_GRID: usize = GRID / 2;

/// The search stops when the bracket `[lo, hi]` has `hi / lo - 1` below this (0.01 %, as
/// `limits::TIME_TOLERANCE`); the time returned is `hi`, which is within the limits.
pub const TIME_TOLERANCE: f64 = 1e-4;

/// Grid values below this share of a channel's largest cannot hold its maximum (as
/// `limits::extrema`).
const CANDIDATE_SHARE: f64 = 0.8;

/// The scan of times where a stop's local search found nothing (the shortest-time search): this
/// many, evenly in `ln t_f` (about five to a decade) from [`SCAN_FROM`] to [`SCAN_TO`] s.
pub const SCAN_POINTS: usize = 24;
/// The scan's shortest time, s.
pub const SCAN_FROM: f64 = 0.005;
/// The scan's longest time, s.
pub const SCAN_TO: f64 = 200.0;

/// A probe whose every other grid time already has a channel this far beyond its limit is
/// infeasible without a closer look ([`Online::far_beyond`]).
const FAR: f64 = 1.25;

/// Most candidate maxima refined per channel: the highest on the grid.
const CANDIDATES: usize = 4;

/// The share of the time's tolerance within which the crossing's estimate closes the bracket
/// with one step from the nearer end.
const CLOSE: f64 = 0.95;

/// The width in `ln t_f` to which [`dip`] narrows a dip in the ratio that holds no feasible
/// point.
const DIP_WIDTH: f64 = 1e-2;

/// [`dip`] stops sooner where its bracket is narrower than the first of a pair (in `ln t_f`)
/// and the least ratio found is above the limit by more than the second (in `ln`: 2 %, 10 %).
/// A feasible dip hiding between the points left would have to fall that much that steeply.
/// The second pair took the calls of over 60 probes on the benchmark's first 32,768 states
/// from 63 to 16 (the 4-DOF's shortest replans) and from 88 to 27 (the 2-DOF's), and changed 46
/// times of 131,072, 45 of them shorter (a later family found a shorter motion).
const DIP_STOPS: [(f64, f64); 2] = [(10.0 * DIP_WIDTH, 0.02), (0.5, 0.1)];

/// How a shortest-time search looks for its first feasible time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Look {
    /// The march from the last search's time ([`march`]).
    March,
    /// The scan of times alone ([`scan`]): for a stop's second pass, where the march from the
    /// same state and the same first guess found nothing already.
    Scan,
    /// The march, then the scan where it finds nothing: a search new to the stop's second pass.
    Both,
}

impl Look {
    /// The look of a stop's family in its first pass (`false`) or its second.
    pub(super) fn of_pass(second: bool) -> Look {
        if second { Look::Scan } else { Look::March }
    }
}

/// How exactly [`Online::usage_of`] finds the peaks.
#[derive(Clone, Copy, Debug)]
pub(super) struct Accuracy {
    /// Grid intervals.
    grid: usize,
    /// Channels whose grid peak is below this share of their limit are not refined (0: all
    /// are): between grid points a smooth signal rises by far less than the remaining tenth.
    decide: f64,
    /// Brent's tolerance, as a share of the bracket.
    tol: f64,
}

impl Accuracy {
    /// A search's last check: every channel that may reach its limit refined to rounding.
    const CONFIRM: Accuracy = Accuracy {
        grid: GRID,
        decide: 0.9,
        tol: 1e-8,
    };
    /// The exact usage: every candidate refined to rounding.
    pub(super) const EXACT: Accuracy = Accuracy {
        grid: GRID,
        decide: 0.0,
        tol: 1e-10,
    };
    /// While searching: what decides feasibility near the limits. Half the grid, and the
    /// peaks to 1e-4 of their bracket in time, which puts their value within about 1e-8 (the
    /// time's tolerance moves the ratio by 2e-4).
    pub(super) const DECIDE: Accuracy = Accuracy {
        grid: DECIDE_GRID,
        decide: 0.9,
        tol: 3e-3,
    };
}

/// A peak of `|f|` and when, s since the replan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    /// `max |f|`.
    pub value: f64,
    /// Where.
    pub t: f64,
}

/// A plan's peaks against the limits, per motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Usage<const M: usize> {
    /// Largest `|tau|` of each motor, N m.
    pub torque: [Peak; M],
    /// Largest `|qd|` of each motor's joint, rad/s.
    pub speed: [Peak; M],
    /// The largest passive deflection among the joints with a range
    /// ([`Online::set_max_deflection`]), rad (0 when none has one).
    pub deflection: Peak,
    /// Its joint, 1-based (0: no joint has a range).
    pub deflection_joint: usize,
    /// The motors' largest peak-to-limit ratio.
    pub motor_ratio: f64,
    /// The largest passive deflection over its range.
    pub deflection_ratio: f64,
    /// The largest of the two ratios (at most 1 within the limits and ranges).
    pub ratio: f64,
    /// The motor of `motor_ratio`, 0-based.
    pub motor: usize,
}

impl<const M: usize> Usage<M> {
    /// The peaks of a plan made of this one and `later`, which starts `shift` s after it.
    pub(super) fn merge(&self, later: &Usage<M>, shift: f64) -> Usage<M> {
        let pick = |a: Peak, b: Peak| {
            if b.value > a.value {
                Peak {
                    value: b.value,
                    t: b.t + shift,
                }
            } else {
                a
            }
        };
        let mut u = *self;
        for k in 0..M {
            u.torque[k] = pick(self.torque[k], later.torque[k]);
            u.speed[k] = pick(self.speed[k], later.speed[k]);
        }
        if later.deflection_ratio > self.deflection_ratio {
            u.deflection = pick(Peak::default(), later.deflection);
            u.deflection_joint = later.deflection_joint;
            u.deflection_ratio = later.deflection_ratio;
        }
        if later.motor_ratio > self.motor_ratio {
            u.motor_ratio = later.motor_ratio;
            u.motor = later.motor;
        }
        u.ratio = u.motor_ratio.max(u.deflection_ratio);
        u
    }
}

/// At least one limit, every limit finite and `> 0`.
pub(super) fn check_limits<const M: usize>(limits: &[MotorLimit; M]) -> Result<(), OnlineError> {
    let mut any = false;
    for (i, l) in limits.iter().enumerate() {
        for v in [l.max_torque, l.max_speed].into_iter().flatten() {
            if !(v.is_finite() && v > 0.0) {
                return Err(OnlineError::BadLimits { motor: i + 1 });
            }
            any = true;
        }
    }
    if any {
        Ok(())
    } else {
        Err(OnlineError::BadLimits { motor: 0 })
    }
}

/// `1 / limit`, 0 without a limit.
fn inverse(l: Option<f64>) -> f64 {
    l.map_or(0.0, |v| 1.0 / v)
}
/// The channels' values on the grid: each motor's torque and speed, each passive deflection.
pub(super) struct Grid<const N: usize, const M: usize> {
    torque: [[f64; M]; GRID + 1],
    speed: [[f64; M]; GRID + 1],
    deflection: [[f64; N]; GRID + 1],
}

impl<const N: usize, const M: usize> Grid<N, M> {
    /// Zeros (a search keeps one and reuses it).
    pub(super) const ZERO: Self = Grid {
        torque: [[0.0; M]; GRID + 1],
        speed: [[0.0; M]; GRID + 1],
        deflection: [[0.0; N]; GRID + 1],
    };
}

/// A motion under test: each output's weights over `tf` and, where the tabulated bases cover
/// the law, their scaled form, from which the grid is filled; the polynomial tables only once a
/// peak's refinement (or a law the bases do not cover) needs them.
pub(super) struct Trial<const M: usize> {
    tf: f64,
    weights: Weights<M>,
    scaled: [Scaled; M],
    /// Whether `scaled` holds the motion (not for a trial set from segments).
    has_scaled: bool,
    tabs: [Table; M],
    /// Which of `tabs` hold the motion.
    filled: [bool; M],
}

impl<const M: usize> Trial<M> {
    /// No motion yet (a search keeps one and reuses it).
    pub(super) const EMPTY: Self = Trial {
        tf: 0.0,
        weights: [([0.0; CAP], 0.0); M],
        scaled: [Scaled::ZERO; M],
        has_scaled: false,
        tabs: [Table::EMPTY; M],
        filled: [false; M],
    };

    /// Each output's end value.
    pub(super) fn ends(&self) -> [f64; M] {
        core::array::from_fn(|k| self.weights[k].1)
    }
}

/// Which value a channel is.
#[derive(Clone, Copy, Debug)]
enum Channel {
    Torque(usize),
    Speed(usize),
    Deflection(usize),
}

/// Why a search failed: its worst ratio at the longest time tried, and what it belongs to.
#[derive(Clone, Copy, Debug, Default)]
struct Worst {
    ratio: f64,
    motor: usize,
    /// The passive joint (0-based) when a deflection bound it.
    joint: Option<usize>,
}

impl Worst {
    fn of<const M: usize>(u: &Usage<M>) -> Self {
        if u.deflection_ratio > u.motor_ratio {
            Worst {
                ratio: u.deflection_ratio,
                motor: u.motor,
                joint: u.deflection_joint.checked_sub(1),
            }
        } else {
            Worst {
                ratio: u.motor_ratio,
                motor: u.motor,
                joint: None,
            }
        }
    }

    fn error(self) -> OnlineError {
        match self.joint {
            Some(j) => OnlineError::DeflectionInfeasible {
                joint: j + 1,
                ratio: self.ratio,
            },
            None => OnlineError::Infeasible {
                motor: self.motor + 1,
                ratio: self.ratio,
            },
        }
    }
}

/// One search's inputs and scratch: the start, the end, the limits, the tables, and the worst
/// ratio seen last.
struct Probe<'s, const N: usize, const M: usize> {
    starts: &'s [[f64; CAP]; M],
    end: End<'s, M>,
    limits: &'s [MotorLimit; M],
    trial: Trial<M>,
    /// Two grids: the next probe's, and the last feasible probe's (which the last check can
    /// build on when it looks at the same time).
    grids: [Grid<N, M>; 2],
    /// The grid the next probe fills.
    live: usize,
    /// The time of the last feasible probe, whose grid is the other one (NaN: none yet).
    kept: f64,
    worst: Worst,
}

/// Each output's normalised start derivatives and end value ([`Online::weights_into`]).
pub(super) type Weights<const M: usize> = [([f64; CAP], f64); M];

/// A point of the search: `(ln t_f, ln ratio)`.
pub(super) type Point = (f64, f64);

/// `ln t_f`'s bounds.
pub(super) fn x_range() -> (f64, f64) {
    (libm::log(MIN_DURATION), libm::log(MAX_DURATION))
}

/// The highest of a grid's `|values|` and its index.
fn grid_top(g: &[f64]) -> (usize, f64) {
    let (mut best, mut top) = (0, 0.0);
    for (i, v) in g.iter().enumerate() {
        if v.abs() > top {
            (best, top) = (i, v.abs());
        }
    }
    (best, top)
}

/// The grid's candidate maxima of `|g|`: interior local maxima and an end that is higher than
/// its neighbour (the start of a replan from a moving state often is: its torque keeps rising
/// from the state's), at least [`CANDIDATE_SHARE`] of the top: the [`CANDIDATES`] highest (a
/// motion that swings many times has many about as high; a lower one cannot beat the highest
/// by more than the grid's error). `usize::MAX` marks an empty slot.
fn candidates(g: &[f64], top: f64) -> [(f64, usize); CANDIDATES] {
    let last = g.len() - 1;
    let a = |i: usize| g[i].abs();
    let mut cands = [(0.0f64, usize::MAX); CANDIDATES];
    for i in 0..=last {
        let left = if i == 0 { 0.0 } else { a(i - 1) };
        let right = if i == last { 0.0 } else { a(i + 1) };
        if !(a(i) >= left && a(i) >= right && a(i) >= CANDIDATE_SHARE * top) {
            continue;
        }
        // Replace the lowest kept (an empty slot first) if this one is higher.
        let mut slot = 0;
        for j in 1..CANDIDATES {
            let key = |c: (f64, usize)| if c.1 == usize::MAX { -1.0 } else { c.0 };
            if key(cands[j]) < key(cands[slot]) {
                slot = j;
            }
        }
        if cands[slot].1 == usize::MAX || a(i) > cands[slot].0 {
            cands[slot] = (a(i), i);
        }
    }
    cands
}

/// The parabola through the grid's three values about interior point `i`: its top and where
/// (in grid steps from `i`).
fn parabola(g: &[f64], i: usize) -> (f64, f64) {
    let (a, b, c) = (g[i - 1].abs(), g[i].abs(), g[i + 1].abs());
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        (b - 0.125 * (a - c) * (a - c) / den, 0.5 * (a - c) / den)
    } else {
        (b, 0.0)
    }
}

impl<R: FlatRobot + ?Sized, const N: usize, const M: usize> Online<'_, R, N, M> {
    /// The peaks of `segs` against `limits` (and the passive joints' ranges): every channel on
    /// the grid, then the candidate local maxima refined as `acc` says.
    pub(super) fn usage_of(
        &self,
        segs: &[Segment; M],
        limits: &[MotorLimit; M],
        acc: Accuracy,
        trial: &mut Trial<M>,
        grid: &mut Grid<N, M>,
    ) -> Usage<M> {
        self.fill_tables(segs, &mut trial.tabs);
        trial.tf = segs[0].tf;
        trial.has_scaled = false;
        trial.filled = [true; M];
        self.usage_in(trial, limits, acc, grid, false)
    }

    /// `trial` set to the motion from `starts` to `end` over `tf`: its weights, and their
    /// scaled form where the tabulated bases cover the law; its tables are filled when needed
    /// ([`Online::tables`]).
    pub(super) fn set_trial(
        &self,
        starts: &[[f64; CAP]; M],
        end: End<'_, M>,
        tf: f64,
        trial: &mut Trial<M>,
    ) {
        self.weights_into(starts, end, tf, &mut trial.weights);
        trial.tf = tf;
        trial.has_scaled = self.grid_basis.usable();
        if trial.has_scaled {
            for (k, (w, sc)) in trial.weights.iter().zip(&mut trial.scaled).enumerate() {
                self.grid_basis.scale_into(k, &w.0, w.1, tf, sc);
            }
        }
        trial.filled = [false; M];
    }

    /// `trial`'s tables, the first `outputs` of them filled where they are not yet since it was
    /// set (a deflection of the linear map needs only the planned signal's).
    fn tables<'t>(&self, trial: &'t mut Trial<M>, outputs: usize) -> &'t [Table; M] {
        // Segment by segment, each straight into its table (no array of segments to copy).
        for k in 0..outputs.min(M) {
            if !trial.filled[k] {
                self.segment_of(k, &trial.weights[k], trial.tf)
                    .fill(self.table_orders(k), &mut trial.tabs[k]);
                trial.filled[k] = true;
            }
        }
        &trial.tabs
    }

    /// As [`Online::usage_of`], for the motion in `trial`; with `halved`, `grid`'s first
    /// `acc.grid / 2 + 1` rows already hold it on the grid of half as many intervals, whose
    /// times are every other time of this grid, so only the others are computed.
    pub(super) fn usage_in(
        &self,
        trial: &mut Trial<M>,
        limits: &[MotorLimit; M],
        acc: Accuracy,
        grid: &mut Grid<N, M>,
        halved: bool,
    ) -> Usage<M> {
        let tf = trial.tf;
        let grid_n = acc.grid.clamp(2, GRID);
        let mut usage = Usage {
            torque: [Peak::default(); M],
            speed: [Peak::default(); M],
            deflection: Peak::default(),
            deflection_joint: 0,
            motor_ratio: 0.0,
            deflection_ratio: 0.0,
            ratio: 0.0,
            motor: 0,
        };
        if !self.fill_grid(trial, grid_n, grid, halved && grid_n.is_multiple_of(2)) {
            usage.ratio = f64::INFINITY;
            usage.motor_ratio = f64::INFINITY;
            return usage;
        }
        let dt = tf / grid_n as f64;
        let mut column = [0.0; GRID + 1];
        for k in 0..M {
            for channel in [Channel::Torque(k), Channel::Speed(k)] {
                let (inv, peak) = match channel {
                    Channel::Torque(_) => {
                        column_of(&grid.torque[..=grid_n], k, &mut column);
                        (inverse(limits[k].max_torque), &mut usage.torque[k])
                    }
                    _ => {
                        column_of(&grid.speed[..=grid_n], k, &mut column);
                        (inverse(limits[k].max_speed), &mut usage.speed[k])
                    }
                };
                *peak = self.channel_peak(trial, &column[..=grid_n], dt, channel, inv, acc);
                let ratio = peak.value * inv;
                if ratio > usage.motor_ratio {
                    usage.motor_ratio = ratio;
                    usage.motor = k;
                }
            }
        }
        for j in M..N {
            let inv = 1.0 / self.max_deflection[j];
            if inv == 0.0 {
                continue;
            }
            column_of(&grid.deflection[..=grid_n], j, &mut column);
            let peak = self.channel_peak(
                trial,
                &column[..=grid_n],
                dt,
                Channel::Deflection(j),
                inv,
                acc,
            );
            if peak.value * inv > usage.deflection_ratio {
                usage.deflection_ratio = peak.value * inv;
                usage.deflection = peak;
                usage.deflection_joint = j + 1;
            }
        }
        usage.ratio = usage.motor_ratio.max(usage.deflection_ratio);
        usage
    }

    /// Every channel at the grid's `grid_n + 1` times into `grid`; `false` where a value is not
    /// finite. With `halved`, rows `0 ..= grid_n / 2` hold the grid of `grid_n / 2` intervals
    /// (finite): they move to the even rows, whose times they are to the bit (`t_f i / n` with
    /// `i` and `n` both doubled), and only the odd rows are computed. From the trial's scaled
    /// weights and the tabulated bases ([`super::grid_basis`]) where they cover the grid; else
    /// from its tables.
    fn fill_grid(
        &self,
        trial: &mut Trial<M>,
        grid_n: usize,
        grid: &mut Grid<N, M>,
        halved: bool,
    ) -> bool {
        if halved {
            // From the top down, so that no row is overwritten before it has moved.
            for j in (1..=grid_n / 2).rev() {
                grid.torque[2 * j] = grid.torque[j];
                grid.speed[2 * j] = grid.speed[j];
                grid.deflection[2 * j] = grid.deflection[j];
            }
        }
        let sets: &[Times] = match (grid_n, halved) {
            (n, false) if n == GRID / 4 => &[Times::Coarse],
            (DECIDE_GRID, false) => &[Times::Coarse, Times::Between],
            (DECIDE_GRID, true) => &[Times::Between],
            (GRID, false) => &[Times::Coarse, Times::Between, Times::Odd],
            (GRID, true) => &[Times::Odd],
            _ => &[],
        };
        if trial.has_scaled && !sets.is_empty() {
            return sets
                .iter()
                .all(|&set| self.fill_set(&trial.scaled, set, grid_n, grid));
        }
        let tf = trial.tf;
        let tabs = self.tables(trial, M);
        let bounded = self.bounds_deflection();
        let mut finite = true;
        let stride = if halved { 2 } else { 1 };
        let first = stride - 1;
        for i in (first..=grid_n).step_by(stride) {
            let t = tf * i as f64 / grid_n as f64;
            let (mut tau, mut speed) = ([0.0; M], [0.0; M]);
            let z = self.limited_z(tabs, t, &mut tau, &mut speed);
            grid.torque[i] = tau;
            grid.speed[i] = speed;
            for k in 0..M {
                finite &= tau[k].is_finite() && speed[k].is_finite();
            }
            if bounded {
                self.deflections_from(tabs, t, &z, &mut grid.deflection[i]);
                finite &= grid.deflection[i][M..].iter().all(|v| v.is_finite());
            }
        }
        finite
    }

    /// The rows of `set` of the grid of `grid_n` intervals from a trial's `scaled` weights
    /// ([`Online::set_trial`]): the outputs' derivatives a few times at once, then the generated
    /// torques time by time. `false` where a value is not finite.
    fn fill_set(
        &self,
        scaled: &[Scaled; M],
        set: Times,
        grid_n: usize,
        grid: &mut Grid<N, M>,
    ) -> bool {
        // The generated torques take this many times in one call.
        const C: usize = crate::LANES;
        let gb = &self.grid_basis;
        let bounded = self.bounds_deflection();
        // `0 v` is 0 for a finite `v` and NaN for any other: one sum checks every value
        // without a branch per value.
        let mut spread = 0.0;
        let n = set.len();
        let mut z = [[0.0; C]; ORDERS];
        // The proximal outputs are outputs 1 .. M (their angle, speed and acceleration); the
        // last slot is unused.
        let mut prox = [[[0.0; C]; 3]; M];
        for m0 in (0..n).step_by(C) {
            gb.chunk::<C>(&scaled[0], set, m0, &mut z);
            for k in 1..M {
                gb.chunk::<C>(&scaled[k], set, m0, &mut prox[k - 1]);
            }
            // The torques of the chunk's times in one call where the robot's code takes them so
            // (one look-up of the law, not one per time); else time by time below.
            let mut taus = [[0.0; C]; M];
            let lanes = self.robot.law_motor_torques_lanes(
                self.law,
                z.get(..=self.d).unwrap_or(&z),
                &prox[..M - 1],
                &mut taus,
            );
            for q in 0..C.min(n - m0) {
                let i = set.row(m0 + q, grid_n);
                let zq: [f64; ORDERS] = core::array::from_fn(|o| z[o][q]);
                let pq: [[f64; 3]; M] =
                    core::array::from_fn(|k| [prox[k][0][q], prox[k][1][q], prox[k][2][q]]);
                let (mut tau, mut speed) = ([0.0; M], [0.0; M]);
                if lanes {
                    self.speeds_of(&zq, &pq, &mut speed);
                    tau = core::array::from_fn(|k| taus[k][q]);
                } else {
                    self.limited_of(&zq, &pq, &mut tau, &mut speed);
                }
                grid.torque[i] = tau;
                grid.speed[i] = speed;
                for k in 0..M {
                    spread += tau[k] * 0.0 + speed[k] * 0.0;
                }
                if bounded {
                    let row = &mut grid.deflection[i];
                    self.deflections_of(&zq, &pq, row);
                    for v in &row[M..] {
                        spread += v * 0.0;
                    }
                }
            }
        }
        spread == 0.0
    }

    /// One channel's value at `t`.
    #[inline]
    fn channel_at(&self, tabs: &[Table; M], t: f64, channel: Channel) -> f64 {
        match channel {
            Channel::Torque(k) | Channel::Speed(k) => {
                let (mut tau, mut speed) = ([0.0; M], [0.0; M]);
                self.limited_into(tabs, t, &mut tau, &mut speed);
                if matches!(channel, Channel::Torque(_)) {
                    tau[k]
                } else {
                    speed[k]
                }
            }
            Channel::Deflection(j) => {
                let mut q = [0.0; N];
                self.deflections_into(tabs, t, &mut q);
                q[j]
            }
        }
    }

    /// One channel's peak: the grid's largest `|value|`, and each candidate local maximum
    /// refined by Brent's method when it may matter.
    fn channel_peak(
        &self,
        trial: &mut Trial<M>,
        grid: &[f64],
        dt: f64,
        channel: Channel,
        inv: f64,
        acc: Accuracy,
    ) -> Peak {
        let last = grid.len() - 1;
        let (best, top) = grid_top(grid);
        let mut peak = Peak {
            value: top,
            t: best as f64 * dt,
        };
        if acc.decide > 0.0 && (inv == 0.0 || top * inv < acc.decide) {
            return peak;
        }
        for (_, i) in candidates(grid, top) {
            if i == usize::MAX {
                continue;
            }
            if acc.decide > 0.0 && i > 0 && i < last {
                // When the parabola through the three grid values is clearly on one side of
                // the limit, the decision needs no more.
                let (v, shift) = parabola(grid, i);
                if !(0.99..=1.01).contains(&(v * inv)) {
                    if v > peak.value {
                        peak = Peak {
                            value: v,
                            t: (i as f64 + shift) * dt,
                        };
                    }
                    continue;
                }
            }
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(last));
            let sign = grid[i].signum();
            // A deflection of the linear map is the planned signal's alone.
            let outputs = match channel {
                Channel::Deflection(_) if self.defl_linear => 1,
                _ => M,
            };
            let tabs = self.tables(trial, outputs);
            let f = |t| {
                let v = self.channel_at(tabs, t, channel);
                if v.is_finite() {
                    sign * v
                } else {
                    f64::NEG_INFINITY
                }
            };
            // An interior maximum starts from the grid's parabola; an end from a golden step.
            let (t, v) = if i > 0 && i < last {
                let at = |j: usize| (j as f64 * dt, sign * grid[j]);
                brent_max_seeded(f, at(lo), at(i), at(hi), acc.tol)
            } else {
                brent_max(f, lo as f64 * dt, hi as f64 * dt, acc.tol)
            };
            if v > peak.value {
                peak = Peak { value: v, t };
            }
        }
        peak
    }

    /// The trial's motion on every other time of the search's grid, into `grid`'s first
    /// rows: where a channel there is already [`FAR`] beyond its limit, the worst of them (a
    /// lower bound of the motion's, close enough to aim the search by); `None` otherwise, and
    /// the rest of the grid is to be filled (`halved`).
    fn far_beyond(
        &self,
        trial: &mut Trial<M>,
        limits: &[MotorLimit; M],
        grid: &mut Grid<N, M>,
    ) -> Option<Worst> {
        let n = DECIDE_GRID / 2;
        if !self.fill_grid(trial, n, grid, false) {
            return Some(Worst {
                ratio: f64::INFINITY,
                motor: 0,
                joint: None,
            });
        }
        let mut worst = Worst::default();
        // The limits' inverses once, not a division per time.
        let inv: [(f64, f64); M] =
            core::array::from_fn(|k| (inverse(limits[k].max_torque), inverse(limits[k].max_speed)));
        for i in 0..=n {
            for k in 0..M {
                let r = (grid.torque[i][k].abs() * inv[k].0).max(grid.speed[i][k].abs() * inv[k].1);
                if r > worst.ratio {
                    (worst.ratio, worst.motor) = (r, k);
                }
            }
        }
        if self.bounds_deflection() {
            let motor = worst.motor;
            for i in 0..=n {
                for j in M..N {
                    let r = grid.deflection[i][j].abs() / self.max_deflection[j];
                    if r > worst.ratio {
                        worst = Worst {
                            ratio: r,
                            motor,
                            joint: Some(j),
                        };
                    }
                }
            }
        }
        (worst.ratio >= FAR).then_some(worst)
    }

    /// `ln` of the largest peak-to-limit ratio of the motion from `p`'s start over `exp(x)`
    /// (while searching), and its worst kept in `p`.
    fn probe(&self, p: &mut Probe<'_, N, M>, x: f64) -> f64 {
        if !self.charge() {
            return f64::INFINITY;
        }
        let tf = libm::exp(x);
        self.set_trial(p.starts, p.end, tf, &mut p.trial);
        let grid = &mut p.grids[p.live];
        if let Some(far) = self.far_beyond(&mut p.trial, p.limits, grid) {
            p.worst = far;
            return libm::log(far.ratio);
        }
        let u = self.usage_in(&mut p.trial, p.limits, Accuracy::DECIDE, grid, true);
        p.worst = Worst::of(&u);
        if u.ratio <= 1.0 {
            p.kept = tf;
            p.live = 1 - p.live;
        }
        if u.ratio > 0.0 {
            libm::log(u.ratio)
        } else {
            -700.0
        }
    }

    /// The state's own torque, speed and deflection are the motion's at `t = 0`, whatever
    /// `t_f`: beyond a limit, no motion is within it.
    fn check_now(&self, p: &mut Probe<'_, N, M>) -> Result<(), OnlineError> {
        // Over 1 s the normalised start derivatives are the derivatives themselves (the free
        // ones of a stop chosen): the motion at `t = 0` with no polynomial to evaluate.
        let w = &mut p.trial.weights;
        self.weights_into(p.starts, p.end, 1.0, w);
        (p.trial.tf, p.trial.filled, p.trial.has_scaled) = (1.0, [false; M], false);
        let z = &w[0].0[..=self.d];
        let prox: [[f64; 3]; M] = core::array::from_fn(|k| match w.get(k + 1) {
            Some((a, _)) => [a[0], a[1], a[2]],
            None => [0.0; 3],
        });
        let (mut tau, mut speed, mut q) = ([0.0; M], [0.0; M], [0.0; N]);
        self.limited_of(z, &prox, &mut tau, &mut speed);
        for k in 0..M {
            let r = (tau[k].abs() * inverse(p.limits[k].max_torque))
                .max(speed[k].abs() * inverse(p.limits[k].max_speed));
            if r > 1.0 {
                return Err(OnlineError::Infeasible {
                    motor: k + 1,
                    ratio: r,
                });
            }
        }
        if self.bounds_deflection() {
            self.deflections_of(z, &prox, &mut q);
            for j in M..N {
                let r = q[j].abs() / self.max_deflection[j];
                if r > 1.0 {
                    return Err(OnlineError::DeflectionInfeasible {
                        joint: j + 1,
                        ratio: r,
                    });
                }
            }
        }
        Ok(())
    }

    /// The shortest motion from `starts` (to `end`) within `limits` and the passive
    /// joints' ranges; the planner keeps it.
    ///
    /// The peak-to-limit ratio against `t_f` falls steeply for short motions (torques as
    /// `t_f^-2`) and, from a moving state, rises again for long ones (the state's acceleration
    /// carried over a long time swings the arm far): the feasible times are an interval, and the
    /// search finds its lower end. In `x = ln t_f`, `f = ln ratio`: a feasible point first
    /// ([`Online::feasible_point`]), then an infeasible one to its left
    /// ([`Online::left_bracket`]), the crossing between them by regula falsi
    /// ([`Online::crossing`]) to [`TIME_TOLERANCE`], and a last check at full accuracy
    /// ([`Online::confirm`]). Where that local search finds no feasible point (the ratio can
    /// have a dip that holds the march short of a lower one), a scan of the times
    /// ([`Online::scan_feasible`]) looks again as `look` says: for a stop, which a reachable
    /// state always has, a miss is the search's.
    pub(super) fn shortest(
        &mut self,
        starts: &[[f64; CAP]; M],
        end: End<'_, M>,
        limits: &[MotorLimit; M],
        look: Look,
    ) -> Result<f64, OnlineError> {
        check_limits(limits)?;
        if self.last_probes() >= self.budget {
            return Err(OnlineError::OverBudget {
                budget: self.budget,
            });
        }
        let mut p = Probe {
            starts,
            end,
            limits,
            trial: Trial::EMPTY,
            grids: [Grid::ZERO; 2],
            live: 0,
            kept: f64::NAN,
            worst: Worst::default(),
        };
        self.check_now(&mut p)?;
        let (x_min, x_max) = x_range();
        let x0 = libm::log(self.guess[self.slot]).max(x_min).min(x_max);
        if let Some((ratio, joint)) = self.screen(starts, end, x0) {
            return Err(OnlineError::DeflectionInfeasible {
                joint: joint + 1,
                ratio,
            });
        }
        let (high, left) = match look {
            Look::March => self.feasible_point(&mut p, x0)?,
            Look::Scan => self.scan_feasible(&mut p).ok_or_else(|| p.worst.error())?,
            Look::Both => match self.feasible_point(&mut p, x0) {
                Err(e) => self.scan_feasible(&mut p).ok_or(e)?,
                found => found?,
            },
        };
        let low = match left {
            Some(l) if l.0 < high.0 => Some((l, high)),
            _ => self.left_bracket(&mut p, high),
        };
        let Some((low, high)) = low else {
            // Feasible at the shortest time a replan makes.
            return self.confirm(&mut p, MIN_DURATION);
        };
        let xh = self.crossing(&mut p, low, high);
        self.confirm(&mut p, libm::exp(xh))
    }

    /// A feasible `(x, f)` from `x0` and an infeasible point to its left when the way there
    /// passed one ([`march`]).
    fn feasible_point(
        &self,
        p: &mut Probe<'_, N, M>,
        x0: f64,
    ) -> Result<(Point, Option<Point>), OnlineError> {
        let found = march(&mut |x| self.probe(p, x), x0);
        found.ok_or_else(|| p.worst.error())
    }

    /// A feasible point on a scan of [`SCAN_POINTS`] times from [`SCAN_FROM`] to [`SCAN_TO`] s
    /// ([`scan`]).
    fn scan_feasible(&self, p: &mut Probe<'_, N, M>) -> Option<(Point, Option<Point>)> {
        let (from, to) = (libm::log(SCAN_FROM), libm::log(SCAN_TO));
        scan::<SCAN_POINTS>(&mut |x| self.probe(p, x), from, to)
    }

    /// An infeasible point to the left of the feasible `high`, and the feasible point next to
    /// it: marching left by the torques' `t_f^-2` slope, a little beyond the crossing it
    /// predicts (the least step growing). `None`: feasible down to [`MIN_DURATION`].
    fn left_bracket(
        &self,
        p: &mut Probe<'_, N, M>,
        high: (f64, f64),
    ) -> Option<((f64, f64), (f64, f64))> {
        let (x_min, _) = x_range();
        let (mut xa, mut fa) = high;
        let mut least = 0.02;
        // The local slope once two points are known (torques fall as t_f^-2, speeds as t_f^-1:
        // between -1 and -2 in these coordinates), the torques' before.
        let mut slope = -2.0f64;
        loop {
            let step = (fa / slope).clamp(least, 2.0_f64.max(least)) * 1.1;
            least *= 1.6;
            let xn = (xa - step).max(x_min);
            if xn >= xa {
                return None;
            }
            let fnew = self.probe(p, xn);
            if fnew > 0.0 {
                return Some(((xn, fnew), (xa, fa)));
            }
            let local = (fa - fnew) / (xa - xn);
            slope = if local < -0.5 { local.max(-4.0) } else { -2.0 };
            (xa, fa) = (xn, fnew);
        }
    }

    /// The crossing in `[low, high]` (`f(low) > 0 >= f(high)`) to [`TIME_TOLERANCE`]: regula
    /// falsi (inverse quadratic interpolation once a third point is known), each point nudged
    /// by a little under half the tolerance towards the end that did not move last, so that,
    /// the function being nearly straight in these coordinates, the bracket closes from both
    /// sides; where the estimate is within the tolerance of an end, one step of most of the
    /// tolerance from that end ([`CLOSE`]) closes it; bisection where the estimate does not
    /// halve the bracket in two steps (the ratio jumps where the binding peak changes). Returns
    /// the feasible end.
    fn crossing(&self, p: &mut Probe<'_, N, M>, low: (f64, f64), high: (f64, f64)) -> f64 {
        let ((mut xl, mut fl), (mut xh, mut fh)) = (low, high);
        let tol = libm::log(1.0 + TIME_TOLERANCE);
        let mut side = 0i8;
        let mut widths = [f64::INFINITY; 2];
        let mut third: Option<(f64, f64)> = None;
        for _ in 0..60 {
            let width = xh - xl;
            if width < tol {
                break;
            }
            let mut secant = xh - fh * width / (fh - fl);
            if let Some((xc, fc)) = third {
                // Inverse quadratic interpolation through the bracket and the point it dropped:
                // the ratio's curvature, where the binding peak moves with t_f.
                let (fa, fb) = (fl, fh);
                if fc != fa && fc != fb && fa != fb {
                    let q = xl * fb * fc / ((fa - fb) * (fa - fc))
                        + xh * fa * fc / ((fb - fa) * (fb - fc))
                        + xc * fa * fb / ((fc - fa) * (fc - fb));
                    if q > xl && q < xh {
                        secant = q;
                    }
                }
            }
            let x = if xh - secant < CLOSE * tol {
                // The crossing is within the tolerance of the feasible end: one step left of it
                // closes the bracket if the estimate is right, and moves that end by most of
                // the tolerance if not.
                xh - CLOSE * tol
            } else if secant - xl < CLOSE * tol {
                xl + CLOSE * tol
            } else {
                let x = secant
                    + match side {
                        1 => -0.4 * tol,
                        -1 => 0.4 * tol,
                        _ => 0.0,
                    };
                if !(x > xl + 0.05 * tol && x < xh - 0.05 * tol) || width > 0.5 * widths[0] {
                    0.5 * (xl + xh)
                } else {
                    x
                }
            };
            widths = [widths[1], width];
            let fx = self.probe(p, x);
            if fx <= 0.0 {
                third = Some((xh, fh));
                (xh, fh) = (x, fx);
                side = 1;
            } else {
                third = Some((xl, fl));
                (xl, fl) = (x, fx);
                side = -1;
            }
        }
        xh
    }

    /// `tf` confirmed with every candidate refined to rounding; where the search's coarser look
    /// was a little optimistic, a little longer (doubling steps from the tolerance). The planner
    /// keeps the motion. The first check is made even where the search's budget has run out
    /// ([`Online::set_probe_budget`]): `tf` is the shortest time the search has found within
    /// the limits, and one probe more makes it a plan rather than a refusal.
    fn confirm(&mut self, p: &mut Probe<'_, N, M>, tf: f64) -> Result<f64, OnlineError> {
        let mut step = TIME_TOLERANCE;
        let mut tf = self.on_grid(tf);
        for check in 0..24 {
            if !self.charge() && check > 0 {
                return Err(OnlineError::OverBudget {
                    budget: self.budget,
                });
            }
            self.set_trial(p.starts, p.end, tf, &mut p.trial);
            // The last feasible probe at this very time has every other row of the grid.
            let halved = tf == p.kept && Accuracy::CONFIRM.grid == 2 * DECIDE_GRID;
            let grid = &mut p.grids[if halved { 1 - p.live } else { p.live }];
            let acc = Accuracy::CONFIRM;
            let u = self.usage_in(&mut p.trial, p.limits, acc, grid, halved);
            p.kept = f64::NAN;
            if u.ratio <= 1.0 {
                self.guess[self.slot] = tf;
                return self.keep(self.segments_of(&p.trial.weights, tf), tf);
            }
            p.worst = Worst::of(&u);
            tf = self.on_grid(tf * (1.0 + step)).max(tf + self.period);
            step *= 2.0;
            if tf > MAX_DURATION {
                break;
            }
        }
        Err(p.worst.error())
    }

    fn keep(&mut self, segs: [Segment; M], tf: f64) -> Result<f64, OnlineError> {
        self.segs = segs;
        self.then = None;
        self.planned = true;
        Ok(tf)
    }
}

/// A feasible `(x, f)` (`f <= 0`) from `(x0, f(x0))`, and an infeasible point to its left
/// when the way there passed one: marching downhill (aimed at the crossing by the local slope,
/// the least step growing so that a flat ratio is crossed in a few steps); Brent's
/// search for the least ratio when the march passes it. `None`: the least ratio it found is
/// above the limit.
pub(super) fn march(f: &mut impl FnMut(f64) -> f64, x0: f64) -> Option<(Point, Option<Point>)> {
    let (x_min, x_max) = x_range();
    let f0 = f(x0);
    if f0 <= 0.0 {
        return Some(((x0, f0), None));
    }
    // Torques fall as t_f^-2: aim at the crossing by that slope, a little beyond.
    let x1 = (x0 + (0.5 * f0 * 1.05).clamp(0.1, 2.0)).min(x_max);
    let f1 = f(x1);
    let dir = if f1 < f0 { 1.0 } else { -1.0 };
    let (mut xa, mut fa) = if dir > 0.0 { (x1, f1) } else { (x0, f0) };
    let (mut xp, mut fp) = if dir > 0.0 { (x0, f0) } else { (x1, f1) };
    if fa <= 0.0 {
        return Some(((xa, fa), Some((xp, fp))));
    }
    let mut least = 0.05;
    loop {
        let slope = (fa - fp) / (xa - xp);
        let step = if slope * dir < 0.0 {
            (fa / -(slope * dir)).clamp(least, 2.0_f64.max(least))
        } else {
            0.5_f64.max(least)
        };
        least *= 1.6;
        let xn = (xa + dir * step * 1.05).max(x_min).min(x_max);
        if xn == xa {
            return None;
        }
        let fnew = f(xn);
        if fnew <= 0.0 {
            let left = (dir > 0.0).then_some((xa, fa));
            return Some(((xn, fnew), left));
        }
        if fnew >= fa {
            // Past the least ratio: find it between xp and xn.
            let (a, b) = if dir > 0.0 {
                ((xp, fp), (xn, fnew))
            } else {
                ((xn, fnew), (xp, fp))
            };
            return dip(f, a, (xa, fa), b).map(|found| (found, None));
        }
        (xp, fp, xa, fa) = (xa, fa, xn, fnew);
    }
}

/// A feasible point on a scan of `P` times evenly in `x` from `from` to `to` (with the
/// infeasible one before it), or in the dip about one of the scan's three lowest local minima
/// (by [`dip`]).
pub(super) fn scan<const P: usize>(
    f: &mut impl FnMut(f64) -> f64,
    from: f64,
    to: f64,
) -> Option<(Point, Option<Point>)> {
    let mut pts = [(0.0, 0.0); P];
    for i in 0..P {
        let x = from + (to - from) * i as f64 / (P - 1) as f64;
        let v = f(x);
        pts[i] = (x, v);
        if v <= 0.0 {
            return Some(((x, v), i.checked_sub(1).map(|j| pts[j])));
        }
    }
    let mut dips = [usize::MAX; 3];
    for i in 1..P - 1 {
        if !(pts[i].1 <= pts[i - 1].1 && pts[i].1 <= pts[i + 1].1) {
            continue;
        }
        // Keep the three lowest, lowest first.
        let mut at = i;
        for slot in &mut dips {
            if *slot == usize::MAX || pts[at].1 < pts[*slot].1 {
                core::mem::swap(slot, &mut at);
                if at == usize::MAX {
                    break;
                }
            }
        }
    }
    dips.iter()
        .filter(|&&i| i != usize::MAX)
        .find_map(|&i| dip(f, pts[i - 1], pts[i], pts[i + 1]))
        .map(|found| (found, None))
}

/// A feasible point in `[a, b]` by Brent's search for the least ratio (to [`DIP_WIDTH`] in
/// `ln t_f`), if there is one, where `f(x)` is below `f(a)` and `f(b)`. Its parabolic steps find
/// the least ratio of a smooth dip in fewer probes than golden sections: on the benchmark's
/// states, a dip that holds no feasible point is ruled out in about 40 % fewer probes.
fn dip(f: &mut impl FnMut(f64) -> f64, a: Point, x: Point, b: Point) -> Option<Point> {
    // The search stops at the first feasible point, which is then its least. Else: narrow
    // enough, and the least ratio clearly above the limit: no dip below it fits between the
    // points left.
    let least = brent_min_seeded(f, a, x, b, 0.25 * DIP_WIDTH, |width, least| {
        least <= 0.0 || DIP_STOPS.iter().any(|&(w, l)| width < w && least > l)
    });
    (least.1 <= 0.0).then_some(least)
}

/// Column `k` of a grid's rows into `out`.
fn column_of<const K: usize>(rows: &[[f64; K]], k: usize, out: &mut [f64; GRID + 1]) {
    for (o, row) in out.iter_mut().zip(rows) {
        *o = row[k];
    }
}

#[cfg(test)]
mod tests {
    use super::{DIP_STOPS, DIP_WIDTH, Point, dip, march};

    /// Golden sections on `[a, b]` until `DIP_STOPS` or `DIP_WIDTH` end them, or a value
    /// `<= 0`: the search `dip` replaced, counted in evaluations.
    fn golden_evaluations(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> usize {
        let g = 0.381_966_011_250_105;
        let (mut c, mut d) = (a + g * (b - a), b - g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        let mut n = 2;
        loop {
            let least = fc.min(fd);
            let w = b - a;
            if least <= 0.0 || w < DIP_WIDTH || DIP_STOPS.iter().any(|&(sw, l)| w < sw && least > l)
            {
                return n;
            }
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = a + g * (b - a);
                fc = f(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = b - g * (b - a);
                fd = f(d);
            }
            n += 1;
        }
    }

    /// [`dip`] on `[-1, 1.5]` from `0.6`, checked to take fewer evaluations than golden
    /// sections.
    fn counted_dip(f: impl Fn(f64) -> f64 + Copy) -> Option<Point> {
        let mut n = 0;
        let at = |x: f64| (x, f(x));
        let (a, x, b) = (at(-1.0), at(0.6), at(1.5));
        let found = dip(
            &mut |x| {
                n += 1;
                f(x)
            },
            a,
            x,
            b,
        );
        let golden = golden_evaluations(f, -1.0, 1.5);
        assert!(
            n < golden,
            "{n} evaluations against golden sections' {golden}"
        );
        found
    }

    /// A narrow dip below the limit (the least ratio 4e-3 below it, the feasible window 0.063
    /// wide in `ln t_f`) is found, at a point that is feasible, in fewer evaluations than
    /// golden sections take.
    #[test]
    fn a_dip_below_the_limit_is_found() {
        let f = |x: f64| 4.0 * (x - 0.3) * (x - 0.3) - 4e-3;
        let (x, v) = counted_dip(f).expect("a feasible point");
        assert!(v <= 0.0 && (x - 0.3).abs() < 0.032, "{x} {v}");
    }

    /// A dip whose least ratio is 15 % above the limit holds no feasible point, and the search
    /// says so in fewer evaluations than golden sections take to rule it out.
    #[test]
    fn a_dip_above_the_limit_is_ruled_out_soon() {
        let f = |x: f64| (x - 0.3) * (x - 0.3) + 0.15;
        assert!(counted_dip(f).is_none());
    }

    /// The march from a plateau over a narrow feasible dip (the shape of the ratio from a
    /// moving state: flat for short motions, a dip, then steep for long ones) finds a feasible
    /// point, and the ratio there is what the function says.
    #[test]
    fn the_march_finds_a_narrow_dip_past_a_plateau() {
        let f = |x: f64| {
            let plateau = 0.4 - 0.02 * x;
            let dip = 0.45 * libm::exp(-((x - 0.5) / 0.15) * ((x - 0.5) / 0.15));
            let wall = if x > 0.7 { 3.0 * (x - 0.7) } else { 0.0 };
            plateau - dip + wall
        };
        let mut seen = Vec::new();
        let found = march(
            &mut |x| {
                seen.push((x, f(x)));
                f(x)
            },
            -0.5,
        );
        let ((x, v), _) = found.unwrap_or_else(|| panic!("no feasible point: {seen:?}"));
        assert!(v <= 0.0 && v == f(x), "{x} {v}");
    }
}
