//! The residual of a planned motion on the balanced tail's linear model, for any stiffness and
//! damping in the uncertainty box: the fast screen of the shortest-motion search.
//!
//! The tail links `m0 ..= n` of a flat arm are balanced, so in absolute angles their equations
//! are `J_k thdd_k = T_k - T_(k+1)` with `T_j = -k_j q_j - c_j qd_j` at the passive joints and
//! `T_(n+1) = 0`: linear, and free of the proximal links. What drives them is the last motor's
//! torque `T_m0` in torque mode, or the last motor link's prescribed angle `th_m0` in position
//! mode. So the residual that a true arm with other `k` and `c` is left with is that of this
//! linear system driven by the planned input, exactly, up to the integration: a fixed-step RK4
//! over samples of the input taken once per motion and shared by every point of the box.
//!
//! After `t_f` the proximal links are at rest and stay there (nothing reaches them from a
//! balanced tail), and every tail link lies along the same line (the passive joints at rest), so
//! the end effector's distance from its target is `|sum_k L_k (th_k - th_k(target))|` to first
//! order in the deflections, `L_k` the tail links' lengths.

use flatarm_core::tail::TailSymbols;
use flatarm_core::{Mode, Settle, Uncertainty};

use crate::FlatRobot;
use crate::motion::laws::{LawError, ModeInfo, Motion};

/// RK4 steps over the motion: the input is a polynomial of degree up to about 30 (or a shaped
/// rigid command, smooth between its breakpoints), sampled at every half step.
const MOTION_STEPS: usize = 2000;

/// RK4 steps per period of the fastest free mode after `t_f`.
const FREE_STEPS_PER_PERIOD: f64 = 120.0;

/// Periods of the slowest free mode watched after `t_f`: the free response of a lightly damped
/// tail peaks within the first; two modes of a longer tail can beat, so three are watched.
const WATCHED_PERIODS: f64 = 3.0;

/// One point of the uncertainty box, in units of its half-widths: joint `j`'s stiffness is
/// `k_j (1 + k u_k_j)` with `u_k_j` its band, and likewise its damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxPoint {
    /// The stiffness, from -1 (every `k_j` at the bottom of its band) to 1.
    pub k: f64,
    /// The damping, from -1 to 1.
    pub c: f64,
}

impl BoxPoint {
    /// The nominal arm.
    pub const NOMINAL: BoxPoint = BoxPoint { k: 0.0, c: 0.0 };

    /// The relative errors `(k, c)` of a joint with the band `u` at this point.
    pub fn errors(&self, u: &Uncertainty) -> (f64, f64) {
        (self.k * u.stiffness, self.c * u.damping)
    }
}

/// One RK4 step of the motion: its length and the input at its start, middle and end.
#[derive(Clone, Copy, Debug)]
struct Step {
    h: f64,
    u: [[f64; 2]; 3],
}

/// A motion's tail input, sampled once.
pub(crate) struct TailInput {
    mode: Mode,
    /// The RK4 steps over `[0, t_f]`, with the input: `T_m0` (torque mode) or `[th_m0, thd_m0]`
    /// relative to the start (position mode).
    steps: Vec<Step>,
    /// The planned `th_m0` at `t_f`, relative to the start: where every tail link ends.
    end_angle: f64,
    /// The largest planned `|q_j|` of each passive joint over the samples, rad.
    pub(crate) deflection: Vec<f64>,
}

/// RK4 steps over `[0, tf]`, about [`MOTION_STEPS`] in all, none straddling a time of
/// `breakpoints` (where the input may jump): each piece between breakpoints gets its share, and
/// its input is taken on its own side of them. `at(t)` gives `[T_m0, th_m0, thd_m0]`.
fn steps(
    mode: Mode,
    tf: f64,
    breakpoints: &[f64],
    at: &mut dyn FnMut(f64) -> [f64; 3],
) -> Vec<Step> {
    let mut knots: Vec<f64> = std::iter::once(0.0)
        .chain(breakpoints.iter().copied().filter(|b| *b > 0.0 && *b < tf))
        .chain(std::iter::once(tf))
        .collect();
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let start = at(0.0)[1];
    let eps = 1e-12 * tf;
    let mut u = |t: f64| {
        let [tau, th, thd] = at(t);
        match mode {
            Mode::Torque => [tau, 0.0],
            Mode::Position => [th - start, thd],
        }
    };
    let mut out = Vec::with_capacity(MOTION_STEPS + knots.len());
    for w in knots.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = (((b - a) / tf) * MOTION_STEPS as f64).ceil().max(1.0) as usize;
        let h = (b - a) / n as f64;
        for i in 0..n {
            let t0 = a + h * i as f64;
            let first = if i == 0 { t0 + eps } else { t0 };
            let last = if i + 1 == n { b - eps } else { t0 + h };
            out.push(Step {
                h,
                u: [u(first), u(t0 + 0.5 * h), u(last)],
            });
        }
    }
    out
}

impl TailInput {
    /// Samples `motion`'s tail input for `mode`.
    pub(crate) fn of<R: FlatRobot + ?Sized>(motion: &Motion<'_, R>, mode: Mode) -> Self {
        let tf = motion.end_time();
        let p = motion.robot().spec().passive_count();
        let mut deflection = vec![0.0f64; p];
        let mut at = |t: f64| {
            let s = motion.tail_state(t);
            for (d, q) in deflection.iter_mut().zip(&s.passive) {
                *d = d.max(q[0].abs());
            }
            [s.torque, s.theta[0][0], s.theta[0][1]]
        };
        let steps = steps(mode, tf, &[], &mut at);
        let start = motion.tail_state(0.0).theta[0][0];
        TailInput {
            mode,
            steps,
            end_angle: motion.tail_state(tf).theta[0][0] - start,
            deflection,
        }
    }

    /// Samples any command over `[0, tf]`, whose input may jump at `breakpoints`: `at(t)` gives
    /// the last motor's torque, the last motor link's absolute angle `th_m0` and its rate. The
    /// planned deflection is not known (a rigid command plans none): it is left at 0 for each of
    /// the `passive` joints.
    pub(crate) fn sampled(
        mode: Mode,
        tf: f64,
        passive: usize,
        breakpoints: &[f64],
        at: impl Fn(f64) -> [f64; 3],
    ) -> Self {
        let start = at(0.0)[1];
        let end_angle = at(tf)[1] - start;
        let mut at = at;
        TailInput {
            mode,
            steps: steps(mode, tf, breakpoints, &mut at),
            end_angle,
            deflection: vec![0.0; passive],
        }
    }
}

/// The nominal tail and what is measured of it.
pub(crate) struct LinearTail {
    sym: TailSymbols<f64>,
    /// Each passive joint's band.
    bands: Vec<Uncertainty>,
    /// The tail links' lengths `L_m0 ..= L_n`, m.
    lengths: Vec<f64>,
    settle: Settle,
    /// The nominal free modes in the mode of the input.
    slowest: f64,
    fastest: f64,
}

impl LinearTail {
    /// The tail of `robot`, with the bands of its passive joints and what settled means.
    pub(crate) fn new<R: FlatRobot + ?Sized>(
        robot: &R,
        bands: &[Uncertainty],
        settle: Settle,
        modes: &[ModeInfo],
    ) -> Result<Self, LawError> {
        let spec = robot.spec();
        let sym = crate::motion::laws::tail_symbols(&spec)?;
        let m0 = spec.motors() - 1;
        let w: Vec<f64> = modes
            .iter()
            .map(|m| m.natural)
            .filter(|w| *w > 0.0)
            .collect();
        Ok(LinearTail {
            lengths: spec.links[m0..].iter().map(|l| l.length).collect(),
            sym,
            bands: bands.to_vec(),
            settle,
            slowest: w.iter().copied().fold(f64::INFINITY, f64::min),
            fastest: w.iter().copied().fold(0.0, f64::max),
        })
    }

    /// The period of the slowest nominal mode, s.
    pub(crate) fn slowest_period(&self) -> f64 {
        std::f64::consts::TAU / self.slowest
    }

    /// The largest deviation after `t_f` on the arm at `point` of the box: rad of the worst
    /// passive joint, or m of the end effector, as [`Settle`] says.
    pub(crate) fn residual(&self, input: &TailInput, point: BoxPoint) -> f64 {
        let links = self.sym.j.len();
        let (k, c): (Vec<f64>, Vec<f64>) = self
            .sym
            .k
            .iter()
            .zip(&self.sym.c)
            .zip(&self.bands)
            .map(|((k, c), u)| {
                let (ek, ec) = point.errors(u);
                (k * (1.0 + ek), c.unwrap_or(0.0) * (1.0 + ec))
            })
            .unzip();
        let tail = System {
            j: &self.sym.j,
            k: &k,
            c: &c,
            mode: input.mode,
        };
        let mut y = vec![0.0; 2 * links];
        let mut scratch = Scratch::new(2 * links);
        for st in &input.steps {
            tail.step(&mut y, st.u, st.h, &mut scratch);
        }
        // The free response: the input at rest (no torque, or the last link held at its end).
        let rest = match input.mode {
            Mode::Torque => [0.0, 0.0],
            Mode::Position => [input.end_angle, 0.0],
        };
        // A softer true spring is slower: watch its periods, not the nominal ones.
        let soft = self
            .bands
            .iter()
            .map(|u| (1.0 - point.k.abs() * u.stiffness).max(1e-3))
            .fold(1.0, f64::min)
            .sqrt();
        let (slowest, fastest) = (self.slowest * soft, self.fastest * (2.0 - soft));
        let watch = WATCHED_PERIODS * std::f64::consts::TAU / slowest;
        let steps = ((watch * fastest / std::f64::consts::TAU) * FREE_STEPS_PER_PERIOD)
            .ceil()
            .clamp(100.0, 1e6) as usize;
        let h = watch / steps as f64;
        let mut worst = self.deviation(&y, input.end_angle, input.mode);
        for _ in 0..steps {
            tail.step(&mut y, [rest, rest, rest], h, &mut scratch);
            worst = worst.max(self.deviation(&y, input.end_angle, input.mode));
        }
        worst
    }

    /// The deviation of the state `y` from rest at the target.
    fn deviation(&self, y: &[f64], end: f64, mode: Mode) -> f64 {
        let links = self.sym.j.len();
        let th = &y[..links];
        // In position mode link m0 is held at its end; its entries of `y` are not integrated.
        let at = |i: usize| {
            if i == 0 && mode == Mode::Position {
                end
            } else {
                th[i]
            }
        };
        match self.settle {
            Settle::Passive(_) => (1..links)
                .map(|i| (at(i) - at(i - 1)).abs())
                .fold(0.0, f64::max),
            Settle::Tip(_) => (0..links)
                .map(|i| self.lengths[i] * (at(i) - end))
                .sum::<f64>()
                .abs(),
        }
    }
}

/// The tail's linear system with one set of springs and dampers.
struct System<'a> {
    j: &'a [f64],
    k: &'a [f64],
    c: &'a [f64],
    mode: Mode,
}

/// RK4's stage buffers.
struct Scratch {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Scratch {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }
}

impl System<'_> {
    /// `dy` of `y = [th_m0 ..= th_n, thd_m0 ..= thd_n]` under the input `u`: `[T_m0, _]` in torque
    /// mode, `[th_m0, thd_m0]` in position mode (link `m0` then follows it, and its own entries
    /// of `y` are not used).
    fn rates(&self, u: [f64; 2], y: &[f64], dy: &mut [f64]) {
        let links = self.j.len();
        let (th, thd) = y.split_at(links);
        let angle = |i: usize| match (self.mode, i) {
            (Mode::Position, 0) => (u[0], u[1]),
            _ => (th[i], thd[i]),
        };
        // T_k, the torque on link k at its joint (k = 0: the motor's).
        let torque = |k: usize| -> f64 {
            if k == 0 {
                return u[0];
            }
            if k == links {
                return 0.0;
            }
            let (a, ad) = angle(k);
            let (b, bd) = angle(k - 1);
            -(self.k[k - 1] * (a - b) + self.c[k - 1] * (ad - bd))
        };
        dy[..links].copy_from_slice(thd);
        let first = if self.mode == Mode::Position { 1 } else { 0 };
        dy[0] = if first == 1 { 0.0 } else { thd[0] };
        dy[links] = 0.0;
        for k in first..links {
            dy[links + k] = (torque(k) - torque(k + 1)) / self.j[k];
        }
    }

    /// One RK4 step of `h` with the input at its start, middle and end.
    fn step(&self, y: &mut [f64], u: [[f64; 2]; 3], h: f64, s: &mut Scratch) {
        let stage = |tmp: &mut [f64], y: &[f64], k: &[f64], w: f64| {
            for ((t, y), k) in tmp.iter_mut().zip(y).zip(k) {
                *t = y + w * k;
            }
        };
        self.rates(u[0], y, &mut s.k1);
        stage(&mut s.tmp, y, &s.k1, 0.5 * h);
        self.rates(u[1], &s.tmp, &mut s.k2);
        stage(&mut s.tmp, y, &s.k2, 0.5 * h);
        self.rates(u[1], &s.tmp, &mut s.k3);
        stage(&mut s.tmp, y, &s.k3, h);
        self.rates(u[2], &s.tmp, &mut s.k4);
        for (i, y) in y.iter_mut().enumerate() {
            *y += h / 6.0 * (s.k1[i] + 2.0 * s.k2[i] + 2.0 * s.k3[i] + s.k4[i]);
        }
    }
}
