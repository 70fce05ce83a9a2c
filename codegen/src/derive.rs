//! The derivation: from a checked robot to expressions for its mass matrix, Coriolis and gravity
//! vectors, kinematics, the balanced tail's torque laws and the motor-torque recursion.
//!
//! It follows physics.md: in absolute angles `th_k = q_1 + ... + q_k`, row k of the equations of
//! motion is `sum_j h_kj cos(th_k - th_j) thdd_j + sum_j h_kj sin(th_k - th_j) thd_j^2 + g S_k
//! cos(th_k) = tau_k - tau_{k+1}`, with `h_kk = J_k` and `h_ij = a_i S_j` (i < j). In relative
//! angles `M = T^T H T`, so `M_ij = sum_{k >= i, l >= j} H_kl`, and the joint torques come from the
//! tip inward, `tau_k = tau_{k+1} + row_k` (the paper's Newton-Euler recursion, eqs. 6 and 15).

use crate::balance::{self, LinkBalance, MassProperties};
use crate::error::Error;
use crate::expr::{Graph, Id, Role};
use crate::model::Robot;

/// A torque law that the generator emits as straight-line code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// `c = 0` in the inversion (paper eqs. 4, 5, 6).
    Frictionless,
    /// First order in the passive joints' damping (paper eqs. 14, 15).
    FirstOrder,
}

impl Law {
    /// Both laws, in emission order.
    pub const ALL: [Law; 2] = [Law::Frictionless, Law::FirstOrder];

    /// Order of the expansion in the damping coefficients.
    pub fn order(self) -> usize {
        match self {
            Law::Frictionless => 0,
            Law::FirstOrder => 1,
        }
    }

    /// snake_case name used in function names.
    pub fn snake(self) -> &'static str {
        match self {
            Law::Frictionless => "frictionless",
            Law::FirstOrder => "first_order",
        }
    }

    /// The paper's equations for the law.
    pub fn equations(self) -> &'static str {
        match self {
            Law::Frictionless => "eqs. 4, 5 and 6",
            Law::FirstOrder => "eqs. 14 and 15",
        }
    }
}

/// Shape of a function argument or result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A scalar.
    Scalar,
    /// `[f64; n]`.
    Vector(usize),
    /// `[[f64; c]; r]`.
    Matrix(usize, usize),
}

impl Shape {
    /// Number of scalars.
    pub fn len(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
        }
    }

    /// Whether it holds no scalar.
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// A function argument: its name, shape and the graph variables of its entries (row-major).
#[derive(Clone, Debug)]
pub struct Arg {
    /// Rust parameter name.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Variables, row-major.
    pub vars: Vec<Id>,
    /// What it is.
    pub doc: String,
}

/// One derived function.
#[derive(Clone, Debug)]
pub struct Function {
    /// Rust function name.
    pub name: String,
    /// Doc comment: what it computes, in which convention, which equation of the paper.
    pub doc: String,
    /// Arguments.
    pub args: Vec<Arg>,
    /// Result shape.
    pub result: Shape,
    /// Result entries, row-major.
    pub outputs: Vec<Id>,
    /// Emit the function as a call of others (same value as `outputs`): `Some` for the motor
    /// torques of a law, which are `proximal_torques(proximal, tail_torque_<law>(y1), th_m0)`.
    pub composed: Option<Composed>,
}

/// A function emitted as `Self::proximal_torques(proximal, Self::<tail>(y1), tail_angle)`.
#[derive(Clone, Debug)]
pub struct Composed {
    /// The tail-torque function of the law.
    pub tail: String,
    /// The tail's absolute angle from y1 under the law, where gravity needs it.
    pub tail_angle: Option<Id>,
}

/// The tail's transfer functions for one law, as polynomials in `s` acting on `y1`:
/// `value(t) = sum_d coef[d] * y1^(d)(t)`.
#[derive(Clone, Debug)]
pub struct TailLaw {
    /// The law.
    pub law: Law,
    /// Torque that the last motor passes to the tail (without gravity), by derivative order.
    pub torque: Vec<Id>,
    /// Absolute angles `th_k` of the tail links `k = m0 ..= n` (index 0 is link m0).
    pub angles: Vec<Vec<Id>>,
    /// Highest derivative of y1 the torque needs.
    pub derivatives: usize,
}

/// The derived model of one robot.
#[derive(Clone, Debug)]
pub struct Model {
    /// The validated description.
    pub robot: Robot,
    /// Mass properties `D_k`, `S_k`, `J_k`.
    pub props: MassProperties,
    /// Balance of every link.
    pub balance: Vec<LinkBalance>,
    /// The expression graph (symbols are the named constants).
    pub graph: Graph,
    /// The tail laws.
    pub tail: Vec<TailLaw>,
    /// The functions to emit or evaluate, in order.
    pub functions: Vec<Function>,
    /// Tail inertias `I*_k = J_k + ... + J_n` for `k = m0 ..= n` (paper eq. 2).
    pub tail_inertias: Vec<f64>,
    /// Natural frequency of the tail (paper eq. 19), rad/s; `p = 1` only.
    pub natural_frequency: Option<f64>,
    /// Things that build but look wrong (units off by 1000, an absurd natural frequency).
    pub warnings: Vec<String>,
}

impl Model {
    /// The function called `name`.
    pub fn function(&self, name: &str) -> Option<&Function> {
        self.functions.iter().find(|f| f.name == name)
    }

    /// The tail law `law`.
    pub fn tail_law(&self, law: Law) -> &TailLaw {
        // `derive` builds every law in `Law::ALL`.
        self.tail
            .iter()
            .find(|t| t.law == law)
            .unwrap_or(&self.tail[0])
    }
}

/// A truncated double series `sum_{a <= order} sum_d c[a][d] eps^a s^d`, where `eps` counts powers
/// of the damping coefficients: the tail's transfer functions acting on `Y1(s)`.
#[derive(Clone, Debug)]
struct Series {
    c: Vec<Vec<Id>>,
}

impl Series {
    fn zero(order: usize) -> Self {
        Series {
            c: vec![Vec::new(); order + 1],
        }
    }

    fn one(g: &mut Graph, order: usize) -> Self {
        let mut s = Self::zero(order);
        s.c[0].push(g.one());
        s
    }

    fn get(&self, a: usize, d: usize, g: &mut Graph) -> Id {
        self.c[a].get(d).copied().unwrap_or_else(|| g.zero())
    }

    fn add(&self, other: &Series, g: &mut Graph) -> Series {
        let mut out = Series::zero(self.c.len() - 1);
        for a in 0..self.c.len() {
            let len = self.c[a].len().max(other.c[a].len());
            out.c[a] = (0..len)
                .map(|d| {
                    let (x, y) = (self.get(a, d, g), other.get(a, d, g));
                    g.add(&[x, y])
                })
                .collect();
        }
        out
    }

    fn scale(&self, k: Id, g: &mut Graph) -> Series {
        let c = self
            .c
            .iter()
            .map(|row| row.iter().map(|&x| g.mul(&[k, x])).collect())
            .collect();
        Series { c }
    }

    /// Multiplies by `s^2` (two derivatives).
    fn s2(&self, g: &mut Graph) -> Series {
        let z = g.zero();
        let c = self
            .c
            .iter()
            .map(|row| {
                if row.is_empty() {
                    Vec::new()
                } else {
                    [vec![z, z], row.clone()].concat()
                }
            })
            .collect();
        Series { c }
    }

    /// Multiplies by `1 / (k + c s) = sum_m (-c s)^m / k^(m+1)`, truncated at the series order.
    fn over_spring(&self, k: Id, c: Option<Id>, g: &mut Graph) -> Series {
        let order = self.c.len() - 1;
        let mut out = Series::zero(order);
        let rk = g.recip(k);
        // factor_m = (-c/k)^m / k
        let mut factor = rk;
        for m in 0..=order {
            if m > 0 {
                let Some(c) = c else { break };
                let nc = g.neg(c);
                factor = g.mul(&[factor, nc, rk]);
            }
            for a in 0..=order - m {
                for (d, &x) in self.c[a].iter().enumerate() {
                    let term = g.mul(&[factor, x]);
                    let row = &mut out.c[a + m];
                    if row.len() <= d + m {
                        let z = g.zero();
                        row.resize(d + m + 1, z);
                    }
                    row[d + m] = g.add(&[row[d + m], term]);
                }
            }
        }
        out
    }

    /// Sums the orders: the polynomial in `s`.
    fn collapse(&self, g: &mut Graph) -> Vec<Id> {
        let len = self.c.iter().map(Vec::len).max().unwrap_or(0);
        let mut out: Vec<Id> = (0..len)
            .map(|d| {
                let terms: Vec<Id> = (0..self.c.len()).map(|a| self.get(a, d, g)).collect();
                g.add(&terms)
            })
            .collect();
        while out.last().is_some_and(|&x| g.const_value(x) == Some(0.0)) {
            out.pop();
        }
        out
    }
}

/// `a + b`: a flat sum when both are constant (so the compiler folds it and the reader sees one
/// sum of named constants), else a kept two-term sum, so that a recursion computes each partial
/// sum once.
fn sum2(g: &mut Graph, a: Id, b: Id) -> Id {
    if g.is_constant(a) && g.is_constant(b) {
        g.add(&[a, b])
    } else {
        g.chain(a, b)
    }
}

/// `out_i = rows_i + out_(i+1)`: the sums from the tip inward, each computed once.
fn suffix_sums(g: &mut Graph, rows: &[Id]) -> Vec<Id> {
    let mut out = vec![g.zero(); rows.len()];
    let mut acc = g.zero();
    for i in (0..rows.len()).rev() {
        acc = sum2(g, rows[i], acc);
        out[i] = acc;
    }
    out
}

/// Every named constant, tail coefficient and tail inertia must be a finite number: values that
/// pass validation one by one can still overflow (`com: 1e200` makes `J_1` infinite) or underflow
/// (masses of 1e-308 kg make `J_k` zero) when combined, and then no law can be emitted.
fn finite(robot: &Robot, g: &Graph, tail: &[TailLaw], tail_inertias: &[f64]) -> Result<(), Error> {
    let fail = |what: String| {
        Err(Error::single(
            &robot.file,
            "",
            None,
            format!(
                "{what}: the description's numbers overflow or underflow double precision when combined; \
                 flatarm expects SI units (kg, m, kg m^2, N m/rad, N m s/rad) of a physical arm"
            ),
        ))
    };
    for s in g.symbols() {
        if !s.value.is_finite() {
            return fail(format!("the derived constant {} is {}", s.name, s.value));
        }
    }
    for t in tail {
        for (d, &c) in t.torque.iter().enumerate() {
            let v = g.eval(c, &[]);
            if !v.is_finite() {
                return fail(format!(
                    "the {} law's coefficient of y1^({d}) is {v}",
                    t.law.snake()
                ));
            }
        }
    }
    for (i, w) in tail_inertias.windows(2).enumerate() {
        if !(w[0].is_finite() && w[0] - w[1] > 0.0 && w[1] > 0.0) {
            return fail(format!(
                "the tail inertias I*_{} = {:e} and I*_{} = {:e} must be finite with I*_{} > I*_{} > 0 (eq. 19)",
                robot.motors() + i,
                w[0],
                robot.motors() + i + 1,
                w[1],
                robot.motors() + i,
                robot.motors() + i + 1
            ));
        }
    }
    Ok(())
}

/// Natural frequencies outside this band (Hz) are reported as implausible.
pub const PLAUSIBLE_FREQUENCY_HZ: (f64, f64) = (0.01, 1000.0);

/// Warnings for a design that builds but looks wrong: the usual cause is units off by 1000
/// (mm for m, g for kg, N mm for N m).
fn plausibility(
    robot: &Robot,
    props: &MassProperties,
    natural_frequency: Option<f64>,
) -> Vec<String> {
    let mut out = Vec::new();
    let units = "flatarm expects SI units (kg, m, kg m^2, N m/rad, N m s/rad): are some values in g, mm or N mm?";
    let (lo, hi) = PLAUSIBLE_FREQUENCY_HZ;
    let n = robot.dof();
    let mut frequencies: Vec<(String, f64)> = Vec::new();
    if let Some(w) = natural_frequency {
        frequencies.push(("the tail's natural frequency (eq. 19)".into(), w));
    }
    for pj in &robot.passive {
        let j = props.inertia[pj.joint - 1];
        frequencies.push((
            format!(
                "passive joint {}'s frequency with the motors locked",
                pj.joint
            ),
            (pj.stiffness / j).sqrt(),
        ));
    }
    for (what, w) in frequencies {
        let hz = w / std::f64::consts::TAU;
        if !(lo..=hi).contains(&hz) {
            out.push(format!(
                "{}: {what} is {} Hz, outside the plausible {lo} to {hi} Hz; {units}",
                robot.file,
                balance::fmt_num(hz)
            ));
        }
    }
    for (k, l) in robot.links.iter().enumerate().take(n) {
        if l.length > 10.0 {
            out.push(format!(
                "{}: links[{k}].length is {} m; {units}",
                robot.file,
                balance::fmt_num(l.length)
            ));
        }
        if l.mass > 1000.0 {
            out.push(format!(
                "{}: links[{k}].mass is {} kg; {units}",
                robot.file,
                balance::fmt_num(l.mass)
            ));
        }
    }
    out
}

/// Checks `robot` (balance, law feasibility) and derives its model.
pub fn derive(robot: &Robot) -> Result<Model, Error> {
    let props = balance::check(robot)?;
    let balance = balance::report(robot, &props);
    let n = robot.dof();
    let p = robot.passive_count();
    let m0 = n - p - 1; // 0-based index of the last motor's link: the tail is links m0..n
    if props.inertia[n - 1] <= 0.0 {
        return Err(Error::single(
            &robot.file,
            &format!("links[{}]", n - 1),
            None,
            format!(
                "the last link has no rotational inertia about its joint (J_{n} = 0: inertia, com and \
                 counterweight are all zero), so its passive joint has no dynamics; give it inertia > 0"
            ),
        ));
    }

    let mut g = Graph::new();
    // Named constants. A static moment that the balance check accepted is taken as exactly zero
    // (the paper's ideal design), so the terms it multiplies are not emitted.
    let zero = g.zero();
    let s_eff: Vec<f64> = (0..n)
        .map(|k| {
            if balance[k].required {
                0.0
            } else {
                props.static_moment[k]
            }
        })
        .collect();
    let j: Vec<Id> = (0..n)
        .map(|k| {
            g.symbol(
                &format!("J_{}", k + 1),
                props.inertia[k],
                &format!(
                    "`J_{0} = I_G{0} + m_{0} a_G{0}^2 + m_c{0} a_c{0}^2 + D_{0} a_{0}^2`: inertia of link {0} about joint {0} \
                     with the distal mass lumped at its far joint, kg m^2.",
                    k + 1
                ),
                Role::Inertia(k),
            )
        })
        .collect();
    let mut h = vec![vec![zero; n]; n];
    for i in 0..n {
        h[i][i] = j[i];
        for l in i + 1..n {
            let v = robot.links[i].length * s_eff[l];
            // A parametric robot keeps every coupling the balance conditions do not force to zero.
            if v != 0.0 || (robot.parametric && !balance[l].required) {
                let id = g.symbol(
                    &format!("H_{}_{}", i + 1, l + 1),
                    v,
                    &format!(
                        "`h_{0}{1} = a_{0} S_{1}`: coupling of links {0} and {1} (S_{1} = {2} kg m), kg m^2.",
                        i + 1,
                        l + 1,
                        balance::fmt_num(s_eff[l])
                    ),
                    Role::Coupling(i, l),
                );
                h[i][l] = id;
                h[l][i] = id;
            }
        }
    }
    let gs: Vec<Id> = (0..n)
        .map(|k| {
            let v = robot.gravity * s_eff[k];
            if v == 0.0 && !(robot.parametric && robot.gravity != 0.0 && !balance[k].required) {
                zero
            } else {
                g.symbol(
                    &format!("G_S_{}", k + 1),
                    v,
                    &format!(
                        "`g S_{0}`: gravity moment of links {0}..{n} about joint {0}, N m.",
                        k + 1
                    ),
                    Role::GravityMoment(k),
                )
            }
        })
        .collect();
    let a: Vec<Id> = (0..n)
        .map(|k| {
            g.symbol(
                &format!("A_{}", k + 1),
                robot.links[k].length,
                &format!("`a_{}`: length of link {}, m.", k + 1, k + 1),
                Role::Length(k),
            )
        })
        .collect();
    let stiff: Vec<Id> = robot
        .passive
        .iter()
        .enumerate()
        .map(|(i, pj)| {
            g.symbol(
                &format!("K_{}", pj.joint),
                pj.stiffness,
                &format!(
                    "`k_{}`: stiffness of passive joint {}, N m/rad.",
                    pj.joint, pj.joint
                ),
                Role::Stiffness(i),
            )
        })
        .collect();
    let damp: Vec<Option<Id>> = robot
        .passive
        .iter()
        .enumerate()
        .map(|(i, pj)| {
            (pj.damping != 0.0 || robot.parametric).then(|| {
                g.symbol(
                    &format!("C_{}", pj.joint),
                    pj.damping,
                    &format!(
                        "`c_{}`: viscous damping of passive joint {}, N m s/rad.",
                        pj.joint, pj.joint
                    ),
                    Role::Damping(i),
                )
            })
        })
        .collect();

    // Joint variables.
    let q: Vec<Id> = (0..n).map(|k| g.var(&format!("q{}", k + 1))).collect();
    let qd: Vec<Id> = (0..n).map(|k| g.var(&format!("qd{}", k + 1))).collect();
    let qdd: Vec<Id> = (0..n).map(|k| g.var(&format!("qdd{}", k + 1))).collect();
    // Absolute angles and angular velocities; angle(k, l) = th_l - th_k for k < l.
    // Prefix sums th_k = th_(k-1) + q_k (and the same for velocities and accelerations): one
    // addition each, bound as `th3`, `w3`, `wd3` where they are used twice.
    let prefix = |g: &mut Graph, xs: &[Id], name: &str| -> Vec<Id> {
        let mut out: Vec<Id> = Vec::with_capacity(xs.len());
        for (k, &x) in xs.iter().enumerate() {
            let v = if k == 0 { x } else { g.chain(out[k - 1], x) };
            if k > 0 {
                g.name_hint(v, &format!("{name}{}", k + 1));
            }
            out.push(v);
        }
        out
    };
    let th = prefix(&mut g, &q, "th");
    let w = prefix(&mut g, &qd, "w");
    let wd = prefix(&mut g, &qdd, "wd");
    let rel = |g: &mut Graph, k: usize, l: usize| -> Id { g.add(&q[k.min(l) + 1..=k.max(l)]) };
    // cos(th_k - th_l) and sin(th_k - th_l). With few coupled pairs each is one call on the
    // relative angle (`cos(q2)`, as the paper writes it); with more pairs than coupled links
    // (a long unbalanced proximal chain) they come from the links' absolute angles, so that the
    // code makes one sin and one cos per link instead of one per pair:
    // cos(th_k - th_l) = c_k c_l + s_k s_l, sin(th_k - th_l) = s_k c_l - c_k s_l.
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|k| (k + 1..n).map(move |l| (k, l)))
        .filter(|&(k, l)| h[k][l] != zero)
        .collect();
    let coupled = {
        let mut links: Vec<usize> = pairs.iter().flat_map(|&(k, l)| [k, l]).collect();
        links.sort_unstable();
        links.dedup();
        links.len()
    };
    let by_identity = pairs.len() > coupled;
    let abs_sc = |g: &mut Graph, k: usize| -> (Id, Id) { (g.sin(th[k]), g.cos(th[k])) };
    let cos_kl = |g: &mut Graph, k: usize, l: usize| {
        if by_identity {
            let ((sk, ck), (sl, cl)) = (abs_sc(g, k), abs_sc(g, l));
            let (a, b) = (g.mul(&[ck, cl]), g.mul(&[sk, sl]));
            g.add(&[a, b])
        } else {
            let r = rel(g, k, l);
            g.cos(r)
        }
    };
    let sin_kl = |g: &mut Graph, k: usize, l: usize| {
        if by_identity {
            let ((sk, ck), (sl, cl)) = (abs_sc(g, k), abs_sc(g, l));
            let (a, b) = (g.mul(&[sk, cl]), g.mul(&[ck, sl]));
            g.sub(a, b)
        } else {
            let r = rel(g, k, l);
            let s = g.sin(r);
            if k > l { s } else { g.neg(s) }
        }
    };

    let mut functions = Vec::new();
    let qv = Arg {
        name: "q".into(),
        shape: Shape::Vector(n),
        vars: q.clone(),
        doc: "joint angles, rad".into(),
    };
    let qdv = Arg {
        name: "qd".into(),
        shape: Shape::Vector(n),
        vars: qd.clone(),
        doc: "joint velocities, rad/s".into(),
    };

    // Mass matrix.
    let hq = |g: &mut Graph, k: usize, l: usize| -> Id {
        if k == l || h[k][l] == zero {
            h[k][l]
        } else {
            let c = cos_kl(g, k, l);
            g.mul(&[h[k][l], c])
        }
    };
    // M_ij = sum_{k >= i} sum_{l >= j} H_kl, computed in O(n^2) through suffix sums:
    // R_kj = H_kj + R_k(j+1) along each row, then M_ij = R_ij + M_(i+1)j down each column.
    let mut r = vec![vec![zero; n + 1]; n + 1];
    for k in (0..n).rev() {
        for jj in (0..n).rev() {
            let hkj = hq(&mut g, k, jj);
            r[k][jj] = sum2(&mut g, hkj, r[k][jj + 1]);
        }
    }
    // Upper triangle only: M_(i+1)i = M_i(i+1) by symmetry, so M_ii = R_ii + M_i(i+1).
    let mut mm = vec![zero; n * n];
    for i in (0..n).rev() {
        for jj in (i..n).rev() {
            let below = if i + 1 == n {
                zero
            } else if jj == i {
                mm[i * n + i + 1]
            } else {
                mm[(i + 1) * n + jj]
            };
            let e = sum2(&mut g, r[i][jj], below);
            mm[i * n + jj] = e;
            mm[jj * n + i] = e;
        }
    }
    functions.push(Function {
        name: "mass_matrix".into(),
        doc: "Mass matrix `M(q)` in relative joint angles (paper eq. 1): `M = T^T H T` with \
              `H_kl = h_kl cos(th_k - th_l)`. Symmetric; its last p+1 rows and columns are constant \
              (paper eq. 2)."
            .into(),
        args: vec![qv.clone()],
        result: Shape::Matrix(n, n),
        outputs: mm,
        composed: None,
    });

    // Coriolis and centrifugal vector, and gravity.
    let rows_b: Vec<Id> = (0..n)
        .map(|k| {
            let terms: Vec<Id> = (0..n)
                .filter(|&l| l != k && h[k][l] != zero)
                .map(|l| {
                    let s = sin_kl(&mut g, k, l);
                    g.mul(&[h[k][l], s, w[l], w[l]])
                })
                .collect();
            g.add(&terms)
        })
        .collect();
    let b = suffix_sums(&mut g, &rows_b);
    functions.push(Function {
        name: "coriolis".into(),
        doc: "Coriolis and centrifugal vector `b(q, qd)` in relative joint angles (paper eq. 1): \
              `b_i = sum_{k >= i} sum_l h_kl sin(th_k - th_l) thd_l^2`; zero in the balanced tail."
            .into(),
        args: vec![qv.clone(), qdv.clone()],
        result: Shape::Vector(n),
        outputs: b,
        composed: None,
    });
    let rows_g: Vec<Id> = (0..n)
        .map(|k| {
            if gs[k] == zero {
                zero
            } else {
                let c = g.cos(th[k]);
                g.mul(&[gs[k], c])
            }
        })
        .collect();
    let gv = suffix_sums(&mut g, &rows_g);
    functions.push(Function {
        name: "gravity".into(),
        doc: "Gravity vector `g(q)` in relative joint angles (paper eq. 1): `g_i = sum_{k >= i} g S_k \
              cos(th_k)`, gravity along -y; zero in a horizontal plane and in the balanced tail."
            .into(),
        args: vec![qv.clone()],
        result: Shape::Vector(n),
        outputs: gv,
        composed: None,
    });

    // The passive joints' torques on their links.
    let spring_damper: Vec<Id> = robot
        .passive
        .iter()
        .enumerate()
        .map(|(i, pj)| {
            let j = pj.joint - 1;
            let ks = g.mul(&[stiff[i], q[j]]);
            let spring = g.neg(ks);
            match damp[i] {
                Some(c) => {
                    let cd = g.mul(&[c, qd[j]]);
                    g.sub(spring, cd)
                }
                None => spring,
            }
        })
        .collect();
    functions.push(Function {
        name: "passive_torques".into(),
        doc: "Torques of the passive joints' springs and dampers on their links, \
              `tau_j = -k_j q_j - c_j qd_j` (paper eq. 1's `-K q - C qd`), N m."
            .into(),
        args: vec![qv.clone(), qdv.clone()],
        result: Shape::Vector(p),
        outputs: spring_damper,
        composed: None,
    });

    // Forward kinematics of the tip.
    let xs: Vec<Id> = (0..n)
        .map(|k| {
            let c = g.cos(th[k]);
            g.mul(&[a[k], c])
        })
        .collect();
    let ys: Vec<Id> = (0..n)
        .map(|k| {
            let s = g.sin(th[k]);
            g.mul(&[a[k], s])
        })
        .collect();
    let tip = vec![g.add(&xs), g.add(&ys)];
    functions.push(Function {
        name: "tip".into(),
        doc: "End-effector position `[x, y]` (tip of the last link) in the base frame, m: \
              `x = sum_k a_k cos(th_k)`, `y = sum_k a_k sin(th_k)`."
            .into(),
        args: vec![qv.clone()],
        result: Shape::Vector(2),
        outputs: tip,
        composed: None,
    });

    // Proximal rows k < m0 of the absolute-angle equations, which do not involve the tail.
    let prox_row = |g: &mut Graph, k: usize| -> Id {
        let mut terms = vec![g.mul(&[j[k], wd[k]])];
        for l in 0..m0 {
            if l != k && h[k][l] != zero {
                let c = cos_kl(g, k, l);
                terms.push(g.mul(&[h[k][l], c, wd[l]]));
                let s = sin_kl(g, k, l);
                terms.push(g.mul(&[h[k][l], s, w[l], w[l]]));
            }
        }
        if gs[k] != zero {
            let c = g.cos(th[k]);
            terms.push(g.mul(&[gs[k], c]));
        }
        g.add(&terms)
    };
    let rows_p: Vec<Id> = (0..m0).map(|k| prox_row(&mut g, k)).collect();
    let prox_vars: Vec<Id> = (0..m0).flat_map(|k| [q[k], qd[k], qdd[k]]).collect();
    let prox_arg = Arg {
        name: "proximal".into(),
        shape: Shape::Matrix(m0, 3),
        vars: prox_vars,
        doc: format!(
            "`[q, qd, qdd]` of joints 1..={m0}: the flat outputs y_2..=y_{} and their first two derivatives",
            m0 + 1
        ),
    };
    // tau_k = tail + g S_m0 cos(th_m0) + sum_{l = k}^{m0-1} row_l
    let motor_torques = |g: &mut Graph, tail: Id, tail_angle: Id| -> Vec<Id> {
        let grav = if gs[m0] == zero {
            zero
        } else {
            let c = g.cos(tail_angle);
            g.mul(&[gs[m0], c])
        };
        let mut out = vec![zero; m0 + 1];
        out[m0] = g.add(&[tail, grav]);
        g.name_hint(out[m0], &format!("tau{}", m0 + 1));
        for k in (0..m0).rev() {
            out[k] = sum2(g, rows_p[k], out[k + 1]);
            g.name_hint(out[k], &format!("tau{}", k + 1));
        }
        out
    };
    let tail_torque_var = g.var("tail_torque");
    let tail_angle_var = g.var("tail_angle");
    let outputs = motor_torques(&mut g, tail_torque_var, tail_angle_var);
    functions.push(Function {
        name: "proximal_torques".into(),
        doc: format!(
            "Motor torques `tau_1..=tau_{}` by the recursion from the tip (paper eqs. 6, 15), given the \
             torque that motor {} passes to the balanced tail (`tail_torque`, from any torque law) and \
             the tail's absolute angle `th_{}` (`tail_angle`, used only by gravity on an unbalanced link 1).",
            m0 + 1,
            m0 + 1,
            m0 + 1
        ),
        args: vec![
            prox_arg.clone(),
            Arg { name: "tail_torque".into(), shape: Shape::Scalar, vars: vec![tail_torque_var], doc: "N m".into() },
            Arg { name: "tail_angle".into(), shape: Shape::Scalar, vars: vec![tail_angle_var], doc: "rad".into() },
        ],
        result: Shape::Vector(m0 + 1),
        outputs,
        composed: None,
    });

    // The tail, from the tip inward (physics.md, "The tail").
    let mut tail = Vec::new();
    for law in Law::ALL {
        let order = law.order();
        let mut th_k = Series::one(&mut g, order); // TH_n = Y1
        let mut tau_next = Series::zero(order);
        let mut angles = vec![Vec::new(); p + 1];
        let mut torque = Series::zero(order);
        for k in (m0..n).rev() {
            angles[k - m0] = th_k.collapse(&mut g);
            let inertial = th_k.s2(&mut g).scale(j[k], &mut g);
            let tau_k = tau_next.add(&inertial, &mut g);
            if k > m0 {
                let pi = k - m0 - 1; // passive joint k+1 (1-based)
                let neg = g.num(-1.0);
                let qk = tau_k
                    .over_spring(stiff[pi], damp[pi], &mut g)
                    .scale(neg, &mut g);
                th_k = th_k.add(&qk.scale(neg, &mut g), &mut g); // TH_{k-1} = TH_k - Q_k
                tau_next = tau_k;
            } else {
                torque = tau_k;
            }
        }
        let torque = torque.collapse(&mut g);
        let derivatives = torque.len().saturating_sub(1);
        tail.push(TailLaw {
            law,
            torque,
            angles,
            derivatives,
        });
    }

    for tl in &tail {
        let d = tl.derivatives;
        let y1: Vec<Id> = (0..=d).map(|i| g.var(&format!("y1_{i}"))).collect();
        let y1_arg = Arg {
            name: "y1".into(),
            shape: Shape::Vector(d + 1),
            vars: y1.clone(),
            doc: format!(
                "`[y1, y1', ..., y1^({d})]`: the flat output `y1 = q_1 + ... + q_n` and its derivatives"
            ),
        };
        let apply = |g: &mut Graph, poly: &[Id], shift: usize| -> Id {
            let terms: Vec<Id> = poly
                .iter()
                .enumerate()
                .filter(|(i, _)| i + shift <= d)
                .map(|(i, &c)| g.mul(&[c, y1[i + shift]]))
                .collect();
            g.add(&terms)
        };
        let torque = apply(&mut g, &tl.torque, 0);
        let tail_angle = apply(&mut g, &tl.angles[0], 0);
        let name = tl.law.snake();
        functions.push(Function {
            name: format!("tail_torque_{name}"),
            doc: format!(
                "Torque motor {} passes to the balanced tail under the {} law (paper {}), as a linear \
                 function of the derivatives of y1.",
                m0 + 1,
                name.replace('_', "-"),
                tl.law.equations()
            ),
            args: vec![y1_arg.clone()],
            result: Shape::Scalar,
            outputs: vec![torque],
            composed: None,
        });
        let outputs = motor_torques(&mut g, torque, tail_angle);
        functions.push(Function {
            name: format!("motor_torques_{name}"),
            doc: format!(
                "Open-loop motor torques `tau_1..=tau_{}` from the flat outputs under the {} law \
                 (paper {}): the tail torque, then the recursion from the tip.",
                m0 + 1,
                name.replace('_', "-"),
                tl.law.equations()
            ),
            args: vec![y1_arg.clone(), prox_arg.clone()],
            result: Shape::Vector(m0 + 1),
            outputs,
            composed: Some(Composed {
                tail: format!("tail_torque_{name}"),
                tail_angle: (gs[m0] != zero).then_some(tail_angle),
            }),
        });
        // Joint states from the flat outputs: proximal joints are y_2.., the tail from y1.
        let mut states = Vec::with_capacity(3 * n);
        let mut th_prev = [zero; 3];
        for k in 0..m0 {
            states.extend([q[k], qd[k], qdd[k]]);
            for (o, v) in [q[k], qd[k], qdd[k]].into_iter().enumerate() {
                th_prev[o] = g.add(&[th_prev[o], v]);
            }
        }
        for k in m0..n {
            let mut entry = [zero; 3];
            for (o, e) in entry.iter_mut().enumerate() {
                let thk = apply(&mut g, &tl.angles[k - m0], o);
                *e = g.sub(thk, th_prev[o]);
                th_prev[o] = thk;
            }
            states.extend(entry);
        }
        functions.push(Function {
            name: format!("joints_from_flat_{name}"),
            doc: format!(
                "Joint states `[q, qd, qdd]` of every joint from the flat outputs under the {} law: the \
                 proximal joints are the flat outputs y_2..=y_{}, the tail follows from y1 (paper eq. 4 and \
                 its damped form).",
                name.replace('_', "-"),
                m0 + 1
            ),
            args: vec![y1_arg, prox_arg.clone()],
            result: Shape::Matrix(n, 3),
            outputs: states,
            composed: None,
        });
    }

    let tail_inertias: Vec<f64> = (m0..n).map(|k| props.inertia[k..].iter().sum()).collect();
    finite(robot, &g, &tail, &tail_inertias)?;
    let natural_frequency = (p == 1).then(|| {
        let (i1, i2) = (tail_inertias[0], tail_inertias[1]);
        (robot.passive[0].stiffness * i1 / (i2 * (i1 - i2))).sqrt()
    });

    let warnings = plausibility(robot, &props, natural_frequency);
    Ok(Model {
        robot: robot.clone(),
        props,
        balance,
        graph: g,
        tail,
        functions,
        tail_inertias,
        natural_frequency,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use crate::from_yaml;

    const TWO_DOF: &str = "name: t\nplane: horizontal\nlinks:\n  - { mass: 0.0255, inertia: 4.5e-5, length: 0.13, com: 0.071 }\n  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }\n";

    /// The generated code divides only by passive-joint stiffnesses, which validation keeps
    /// strictly positive (and a parametric robot's `new` checks again), and takes no square root.
    #[test]
    fn generated_code_divides_only_by_stiffnesses() {
        use crate::expr::{Node, Role};
        let p2 = "name: t\nplane: vertical\nlinks:\n  - { mass: 0.03, inertia: 4.0e-5, length: 0.12, com: 0.06 }\n  - { mass: 0.02, inertia: 3.0e-5, length: 0.10, com: 0.05, counterweight: { mass: 0.2, distance: 0.01 } }\n  - { mass: 0.01, inertia: 2.0e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 5.0e-3, damping: 2.0e-5 }\n  - { joint: 3, stiffness: 2.0e-3, damping: 1.0e-5 }\n";
        for (text, parametric) in [(TWO_DOF, false), (p2, false), (p2, true)] {
            let text = if parametric {
                text.replace("plane:", "parametric: true\nplane:")
            } else {
                text.to_string()
            };
            let m = from_yaml(&text, "t.yaml").unwrap();
            let g = &m.graph;
            let outputs: Vec<_> = m
                .functions
                .iter()
                .flat_map(|f| f.outputs.iter().copied())
                .collect();
            let mut recips = 0;
            for id in g.reachable(&outputs) {
                if let Node::Recip(x) = g.node(id) {
                    recips += 1;
                    match g.node(*x) {
                        Node::Sym(s) => assert!(
                            matches!(g.symbols()[*s as usize].role, Role::Stiffness(_)),
                            "1/{}",
                            g.symbols()[*s as usize].name
                        ),
                        other => panic!("division by {other:?}"),
                    }
                }
            }
            assert!(recips > 0, "the tail laws divide by k");
        }
    }

    #[test]
    fn a_plausible_design_has_no_warning() {
        assert!(from_yaml(TWO_DOF, "t.yaml").unwrap().warnings.is_empty());
    }

    #[test]
    fn lengths_in_millimetres_get_a_units_warning() {
        // Every length in mm (the inertias left in kg m^2): the lengths give it away.
        let mm = TWO_DOF
            .replace("length: 0.13, com: 0.071", "length: 130, com: 71")
            .replace("length: 0.08", "length: 80");
        let w = from_yaml(&mm, "t.yaml").unwrap().warnings;
        assert!(
            w.iter().any(|w| w.contains("links[0].length is 130 m")),
            "{w:?}"
        );
        assert!(w.iter().all(|w| w.contains("SI units")), "{w:?}");
    }

    #[test]
    fn stiffness_in_n_mm_gets_a_frequency_warning() {
        let stiff = TWO_DOF.replace("stiffness: 2.6e-3", "stiffness: 2.6e4");
        let w = from_yaml(&stiff, "t.yaml").unwrap().warnings;
        assert!(
            w.iter().any(|w| w.contains("outside the plausible")),
            "{w:?}"
        );
    }
}
