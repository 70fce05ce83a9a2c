//! The limit of the race: the shortest torque command of any shape that meets the requirement,
//! for an arm whose one motor drives a linear tail (one motor, one passive joint, torque mode:
//! the paper's 2-DOF). Every method of the race is a torque command of some shape; none can be
//! faster.
//!
//! The torque is piecewise constant on `N` equal intervals. The tail (links 1 and 2 in absolute
//! angles, `J_1 thdd_1 = tau + k q + c qd`, `J_2 thdd_2 = -k q - c qd`, `q = th_2 - th_1`) is
//! linear, so its state at the end of every interval is linear in the torques, exactly (the
//! intervals' transition matrices are matrix exponentials). At one motion time `T`, the
//! requirement is a second-order cone program in the `N` torques:
//! - `|tau_i| <= tau_max`, and the motor joint's speed `|thd_1| <= qd_max` at every interval's end;
//! - the rigid motion ends at the target: the total angular momentum `sum J_k thd_k = int tau`
//!   is zero, and `sum J_k th_k = int int tau` is the target's (neither depends on `k` or `c`);
//! - for every `k`, `c` of a grid of the box, the free oscillation left at `T`, of amplitude
//!   `|(q, (qd + sigma q) / w_d)|` (`sigma + i w_d` its pole), is at most the tolerance: its largest
//!   `|q|` from `T` on is no more.
//!
//! The shortest feasible `T` is found by bisection, each `T` a feasibility problem for the
//! conic solver clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

use super::{BestError, BoxPoint, Requirement};
use crate::experiments::job::Job;
use crate::motion::laws::tail_symbols;
use crate::{FlatRobot, Mode, Settle};

/// Torque intervals of the limit's command.
pub const INTERVALS: usize = 400;

/// Intervals of the optimised torque of `--time best`: fewer than the limit's, so that the
/// choice stays quick (its time is within 0.3 % of the 400-interval one).
pub const OPTIMISED_INTERVALS: usize = 200;

/// Stiffnesses of the box's grid (each with the dampings at its ends and centre): the limit's,
/// and the optimised torque's (whose worst point between them the linear screen then finds).
const K_POINTS: usize = 21;
const K_POINTS_OPTIMISED: usize = 11;

/// The shortest command found.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// Its total time, s.
    pub tf: f64,
    /// Its shape.
    pub shape: Shape,
    /// Its torques, N m: one per interval of `tf / torques.len()` ([`Shape::Steps`]), or one per
    /// knot, `tf / (torques.len() - 1)` apart ([`Shape::Ramps`]).
    pub torques: Vec<f64>,
}

impl Limit {
    /// A [`Shape::Ramps`] command's knots as a sampled profile, `(t, tau)` one motor per row,
    /// that linear interpolation replays exactly (`None` for [`Shape::Steps`], which it does not).
    pub fn knots(&self) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        if self.shape != Shape::Ramps || self.torques.len() < 2 {
            return None;
        }
        let dt = self.tf / (self.torques.len() - 1) as f64;
        let t = (0..self.torques.len()).map(|i| i as f64 * dt).collect();
        Some((t, self.torques.iter().map(|x| vec![*x]).collect()))
    }

    /// The torque at `t` (0 outside the command).
    pub fn torque(&self, t: f64) -> f64 {
        let n = self.torques.len();
        if !(0.0..self.tf).contains(&t) || n == 0 {
            return 0.0;
        }
        match self.shape {
            Shape::Steps => self.torques[((t / self.tf * n as f64) as usize).min(n - 1)],
            Shape::Ramps => {
                let x = t / self.tf * (n - 1) as f64;
                let i = (x as usize).min(n - 2);
                let s = x - i as f64;
                self.torques[i] * (1.0 - s) + self.torques[i + 1] * s
            }
        }
    }
}

/// Why the limit does not apply to an arm or a requirement.
fn not_linear(why: &str) -> BestError {
    BestError::NotApplicable(format!(
        "the race's limit is computed for one motor driving one passive joint in torque mode, \
         with a torque limit and a tolerance on the passive joint: {why}"
    ))
}

/// The exact discretisation of `x' = A x + B u` over `h`, for an input that is constant or
/// linear over the step: `x(h) = Phi x(0) + G0 u(0) + G1 (u(h) - u(0))`.
fn discretise(a: &DMatrix<f64>, b: &[f64], h: f64) -> (DMatrix<f64>, Vec<f64>, Vec<f64>) {
    let n = a.nrows();
    // exp of [[A h, B h, 0], [0, 0, 1], [0, 0, 0]]: its last two columns hold G0 and G1.
    let mut aug = DMatrix::zeros(n + 2, n + 2);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    for i in 0..n {
        aug[(i, n)] = b[i] * h;
    }
    aug[(n, n + 1)] = 1.0;
    let e = aug.exp();
    let phi = e.view((0, 0), (n, n)).into_owned();
    let g0 = (0..n).map(|i| e[(i, n)]).collect();
    let g1 = (0..n).map(|i| e[(i, n + 1)]).collect();
    (phi, g0, g1)
}

/// The tail's `A` (state `[th_1, th_2, thd_1, thd_2]`) and `B` for stiffness `k` and damping `c`.
fn tail(j: [f64; 2], k: f64, c: f64) -> (DMatrix<f64>, Vec<f64>) {
    let mut a = DMatrix::zeros(4, 4);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    // J_1 thdd_1 = tau + k (th_2 - th_1) + c (thd_2 - thd_1); J_2 thdd_2 = -k (...) - c (...).
    for (row, sign, jj) in [(2, 1.0, j[0]), (3, -1.0, j[1])] {
        a[(row, 0)] = -sign * k / jj;
        a[(row, 1)] = sign * k / jj;
        a[(row, 2)] = -sign * c / jj;
        a[(row, 3)] = sign * c / jj;
    }
    (a, vec![0.0, 0.0, 1.0 / j[0], 0.0])
}

/// `Phi^m g` for `m = 0 .. n`: the effect on the state of an input `m` steps before.
fn responses(phi: &DMatrix<f64>, g: &[f64], n: usize) -> Vec<[f64; 4]> {
    let mut x = nalgebra::DVector::from_column_slice(g);
    (0..n)
        .map(|_| {
            let r = [x[0], x[1], x[2], x[3]];
            x = phi * &x;
            r
        })
        .collect()
}

/// The shape of a command of the program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Constant on each interval: any torque shape, the limit.
    Steps,
    /// Linear between knots, zero at both ends: a continuous torque that a drive replays
    /// exactly by linear interpolation of its samples at the knots.
    Ramps,
}

/// Whether some command of `shape` on `n` intervals in `tf` meets the requirement; its
/// torques if so (one per interval for [`Shape::Steps`], one per knot for [`Shape::Ramps`]).
///
/// The variables are the torques, then the nominal arm's state at the end of every interval
/// (4 each): the dynamics are sparse equalities, so that the speed limit costs two rows of one
/// entry per interval. Each point of the box sees the torques through its own (dense) response.
fn feasible(
    j: [f64; 2],
    box_points: &[(f64, f64)],
    (tau_max, speed_max): (f64, Option<f64>),
    (distance, tol): (f64, f64),
    (tf, n, shape): (f64, usize, Shape),
) -> Option<Vec<f64>> {
    let h = tf / n as f64;
    let mut program = Program::new(n, shape);
    // Zero cone: the nominal dynamics, the rigid motion's end, a ramp's zero ends.
    program.dynamics(j, box_points[0], h);
    program.rigid_end(j, distance);
    let zero = program.row;
    program.bounds(tau_max, speed_max);
    let nonnegative = program.row - zero;
    for &point in box_points {
        program.oscillation(j, point, h, tol);
    }
    program.solve(zero, nonnegative, box_points.len())
}

/// The conic program of [`feasible`] as it is built: the layout of its variables, the triplets
/// of its constraint matrix, its right-hand side and its rows so far.
struct Program {
    n: usize,
    shape: Shape,
    /// The torque variables: one per interval, or one per knot.
    inputs: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    b: Vec<f64>,
    row: usize,
}

impl Program {
    fn new(n: usize, shape: Shape) -> Program {
        let inputs = match shape {
            Shape::Steps => n,
            Shape::Ramps => n + 1,
        };
        Program {
            n,
            shape,
            inputs,
            rows: Vec::new(),
            cols: Vec::new(),
            vals: Vec::new(),
            b: Vec::new(),
            row: 0,
        }
    }

    /// The variable of the nominal state's `entry` at the end of interval `step`.
    fn state(&self, step: usize, entry: usize) -> usize {
        self.inputs + 4 * step + entry
    }

    /// Step i's input weights: (u_i, coefficient of the step's start), (u_(i+1), of its end).
    fn weights(&self, g0: &[f64], g1: &[f64], r: usize) -> [(f64, usize); 2] {
        match self.shape {
            Shape::Steps => [(g0[r], 0), (0.0, 0)],
            Shape::Ramps => [(g0[r] - g1[r], 0), (g1[r], 1)],
        }
    }

    /// Entry `(r, c)` of the constraint matrix (zeros are left out).
    fn push(&mut self, r: usize, c: usize, v: f64) {
        if v != 0.0 {
            self.rows.push(r);
            self.cols.push(c);
            self.vals.push(v);
        }
    }

    /// The nominal dynamics `x_(i+1) = Phi x_i + (input terms)` from `x_0 = 0`, at `(k, c)`.
    fn dynamics(&mut self, j: [f64; 2], (k, c): (f64, f64), h: f64) {
        let (a, bb) = tail(j, k, c);
        let (phi, g0, g1) = discretise(&a, &bb, h);
        for i in 0..self.n {
            let row = self.row;
            for r in 0..4 {
                self.push(row + r, self.state(i, r), 1.0);
                if i > 0 {
                    for c in 0..4 {
                        self.push(row + r, self.state(i - 1, c), -phi[(r, c)]);
                    }
                }
                for (w, shift) in self.weights(&g0, &g1, r) {
                    self.push(row + r, i + shift, -w);
                }
                self.b.push(0.0);
            }
            self.row += 4;
        }
    }

    /// The rigid motion ends at the target (its momentum and its mean angle, which no k or c
    /// changes); a ramped torque starts and ends at 0.
    fn rigid_end(&mut self, j: [f64; 2], distance: f64) {
        let (row, last) = (self.row, self.n - 1);
        self.push(row, self.state(last, 2), j[0]);
        self.push(row, self.state(last, 3), j[1]);
        self.push(row + 1, self.state(last, 0), j[0]);
        self.push(row + 1, self.state(last, 1), j[1]);
        self.b.extend([0.0, (j[0] + j[1]) * distance]);
        self.row += 2;
        if self.shape == Shape::Ramps {
            self.push(self.row, 0, 1.0);
            self.push(self.row + 1, self.n, 1.0);
            self.b.extend([0.0, 0.0]);
            self.row += 2;
        }
    }

    /// Nonnegative cone: the torque limit (a ramp's extremes are at its knots), and the speed
    /// limit at every interval's end.
    fn bounds(&mut self, tau_max: f64, speed_max: Option<f64>) {
        for i in 0..self.inputs {
            self.push(self.row, i, 1.0);
            self.push(self.row + 1, i, -1.0);
            self.b.extend([tau_max, tau_max]);
            self.row += 2;
        }
        if let Some(v) = speed_max {
            for i in 0..self.n {
                self.push(self.row, self.state(i, 2), 1.0);
                self.push(self.row + 1, self.state(i, 2), -1.0);
                self.b.extend([v, v]);
                self.row += 2;
            }
        }
    }

    /// The second-order cone of the box point `(k, c)`: (tol, q, (qd + sigma q) / w_d) at the
    /// end.
    fn oscillation(&mut self, j: [f64; 2], (k, c): (f64, f64), h: f64, tol: f64) {
        let (a, bb) = tail(j, k, c);
        let (phi, g0, g1) = discretise(&a, &bb, h);
        let w0: Vec<f64> = (0..4).map(|r| self.weights(&g0, &g1, r)[0].0).collect();
        let w1: Vec<f64> = (0..4).map(|r| self.weights(&g0, &g1, r)[1].0).collect();
        let n = self.n;
        let (r0, r1) = (responses(&phi, &w0, n), responses(&phi, &w1, n));
        let inertia = j[0] * j[1] / (j[0] + j[1]);
        let sigma = c / (2.0 * inertia);
        let wd = (k / inertia - sigma * sigma).max(1e-300).sqrt();
        self.b.extend([tol, 0.0, 0.0]);
        let mut coef = vec![[0.0; 4]; self.inputs];
        for i in 0..n {
            for r in 0..4 {
                coef[i][r] += r0[n - 1 - i][r];
                if self.shape == Shape::Ramps {
                    coef[i + 1][r] += r1[n - 1 - i][r];
                }
            }
        }
        let row = self.row;
        for (i, x) in coef.iter().enumerate() {
            let (q, qd) = (x[1] - x[0], x[3] - x[2]);
            self.push(row + 1, i, -q);
            self.push(row + 2, i, -(qd + sigma * q) / wd);
        }
        self.row += 3;
    }

    /// Solves the program (`zero` equality rows, then `nonnegative` inequality rows, then
    /// `second_order` cones of 3): the torques if it is feasible.
    fn solve(self, zero: usize, nonnegative: usize, second_order: usize) -> Option<Vec<f64>> {
        let vars = self.inputs + 4 * self.n;
        let a = CscMatrix::new_from_triplets(self.row, vars, self.rows, self.cols, self.vals);
        let p = CscMatrix::zeros((vars, vars));
        let mut cones = vec![
            SupportedConeT::ZeroConeT(zero),
            SupportedConeT::NonnegativeConeT(nonnegative),
        ];
        cones.extend((0..second_order).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .build()
            .ok()?;
        let mut solver =
            DefaultSolver::new(&p, &vec![0.0; vars], &a, &self.b, &cones, settings).ok()?;
        solver.solve();
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
        .then(|| solver.solution.x[..self.inputs].to_vec())
    }
}

/// The limit for `job`'s motion on `robot` under `requirement`, on `intervals` torque intervals,
/// searched below `upper` (s, a time known to be feasible, e.g. the fastest flat law's).
///
/// # Errors
/// [`BestError::NotApplicable`] when the arm or the requirement is not of the kind the limit is computed
/// for (see the module's documentation), and the tail's errors.
pub fn limit<R: FlatRobot + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    intervals: usize,
    upper: f64,
) -> Result<Limit, BestError> {
    shortest(robot, job, requirement, (intervals, Shape::Steps), upper)
}

/// The shortest command of `shape` on `intervals` intervals for `job`'s motion on `robot`
/// under `requirement`, searched below `upper` (s, a time known to be feasible): the limit for
/// [`Shape::Steps`], a continuous optimised torque for [`Shape::Ramps`].
///
/// # Errors
/// As [`limit`].
pub fn shortest<R: FlatRobot + ?Sized>(
    robot: &R,
    job: &Job,
    requirement: &Requirement,
    (intervals, shape): (usize, Shape),
    upper: f64,
) -> Result<Limit, BestError> {
    let spec = robot.spec();
    if spec.motors() != 1 || spec.passive_count() != 1 {
        return Err(not_linear(
            "this arm has another number of motors or passive joints",
        ));
    }
    if requirement.mode != Mode::Torque {
        return Err(not_linear("the requirement is in position mode"));
    }
    let Settle::Passive(tol) = requirement.settle else {
        return Err(not_linear("the tolerance is on the end effector"));
    };
    let Some(tau_max) = requirement.limits[0].max_torque else {
        return Err(not_linear("the motor has no torque limit"));
    };
    let sym = tail_symbols(&spec)?;
    let j = [sym.j[0], sym.j[1]];
    let (k, c) = (sym.k[0], sym.c[0].unwrap_or(0.0));
    let u = requirement.uncertainty[0];
    let mut box_points = vec![(k, c)];
    let dampings: &[f64] = if u.damping > 0.0 {
        &[-1.0, 0.0, 1.0]
    } else {
        &[0.0]
    };
    let k_points = match shape {
        Shape::Steps => K_POINTS,
        Shape::Ramps => K_POINTS_OPTIMISED,
    };
    for i in 0..k_points {
        let ek = -1.0 + 2.0 * i as f64 / (k_points - 1) as f64;
        for &ec in dampings {
            let (dk, dc) = BoxPoint { k: ek, c: ec }.errors(&u);
            box_points.push((k * (1.0 + dk), c * (1.0 + dc)));
        }
    }
    let distance = job.end[0] - job.start[0];
    let limits = (tau_max, requirement.limits[0].max_speed);
    let at = |t: f64| {
        feasible(
            j,
            &box_points,
            limits,
            (distance, tol),
            (t, intervals, shape),
        )
    };
    let (mut lo, mut hi) = (0.6 * upper, upper);
    let mut best =
        at(hi).ok_or_else(|| not_linear("no command meets it even at the upper time"))?;
    while hi / lo - 1.0 > 2e-3 {
        let mid = (lo * hi).sqrt();
        match at(mid) {
            Some(x) => {
                hi = mid;
                best = x;
            }
            None => lo = mid,
        }
    }
    Ok(Limit {
        tf: hi,
        shape,
        torques: best,
    })
}
