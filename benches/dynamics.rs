//! Generated straight-line code against the best generic recursion that does not allocate.
//!
//!     cargo bench --bench dynamics
//!
//! The generic code is `benches/generic/mod.rs`: a planar recursive Newton-Euler (RNEA) and
//! composite-rigid-body algorithm (CRBA) over per-link rigid-body parameters, with fixed-capacity
//! arrays and a caller-provided output, for any arm. Groups (criterion 0.8,
//! `default-features = false`), for n = 2, 4, 8, 16, 32, 64 (`Paper2dof`, `Paper4dof` and the
//! benchmark arms of `benches/robots/`):
//! - `motor_torques`: `Robot::motor_torques_first_order(&y1, &proximal)` against the generic path
//!   that computes the same motor torques from the same flat outputs: the joint states from
//!   `Robot::joints_from_flat_first_order`, then the generic RNEA (its first `n - p` torques).
//!   `generic_rne_only` times the RNEA alone on precomputed joint states, `generic_fast_trig` the
//!   RNEA with flatarm's `sin_cos` instead of the platform's (how much of the difference is the
//!   trigonometry).
//! - `mass_matrix`, `coriolis`, `gravity`: generated `M(q)`, `b(q, qd)`, `g(q)` against the
//!   generic CRBA, the RNEA with `qdd = 0` and no gravity, and the RNEA with `qd = qdd = 0` (all
//!   the benchmark arms are horizontal, so the generated `g` is a constant zero), plus gravity
//!   for the vertical 3-DOF, where it is not. The generated M of the 32- and 64-link arms is
//!   `mass_matrix_into` a matrix the caller keeps, as the generic CRBA writes into its caller's
//!   slice; the smaller arms' is `mass_matrix`, built in the caller's stack slot.
//!
//! Every iteration evaluates a batch of [`BATCH`] different states (a smooth flat trajectory for
//! the torques, random states for M, b, g), so criterion's times are per batch; the tables printed
//! at the end divide by the batch and give nanoseconds per sample, the ratio generated/generic
//! and the growth exponent in n, once with criterion's slope estimate and once with the fastest
//! sample. Before timing, every generated result is checked against the generic one, and the
//! generic one against `flatarm::model::newton_euler` (the independent, allocating Newton-Euler), on the
//! same states (like with like).
//!
//! Times are this thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), not wall time: the machine's two
//! cores are shared with other builds, and wall time then counts the slices spent descheduled
//! (run-to-run differences of 2.5x were seen). `FLATARM_BENCH_WALL=1` switches to wall time.

#[path = "support/clock.rs"]
mod clock;
mod generic;
use clock::{Clock, use_wall_clock};

use std::collections::BTreeMap;
use std::hint::black_box;
use std::sync::Mutex;
use std::time::Duration;

use criterion::{BenchmarkGroup, BenchmarkId, Criterion, Throughput, measurement::WallTime};
use flatarm::FlatRobot;
use flatarm::model::newton_euler;

flatarm::flat_robot!("robots/2dof.yaml");
flatarm::flat_robot!("robots/4dof.yaml");
flatarm::flat_robot!("robots/3dof_vertical.yaml");
flatarm::flat_robot!("benches/robots/8dof.yaml");
flatarm::flat_robot!("benches/robots/16dof.yaml");
flatarm::flat_robot!("benches/robots/32dof.yaml");
flatarm::flat_robot!("benches/robots/64dof.yaml");

/// The sizes, in table order.
const SIZES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// States per iteration.
const BATCH: usize = 64;
/// Criterion samples per benchmark (the table uses exactly the last this many timings).
const SAMPLES: usize = 50;

// ---------------------------------------------------------------------------------------------
// Recording: every benchmark goes through `iter_custom`, which also stores (iters, elapsed). The
// measurement phase is the last SAMPLES calls; the estimate is criterion's own slope estimator,
// the least-squares line through the origin, sum(x y) / sum(x^2).

static TIMINGS: Mutex<BTreeMap<String, Vec<(u64, Duration)>>> = Mutex::new(BTreeMap::new());

fn record(key: &str, iters: u64, d: Duration) {
    TIMINGS
        .lock()
        .expect("timings")
        .entry(key.to_string())
        .or_default()
        .push((iters, d));
}

/// How the table estimates a time from the measurement samples.
#[derive(Clone, Copy, PartialEq)]
enum Estimator {
    /// Criterion's slope: least squares through the origin over the samples.
    Slope,
    /// The fastest sample (its time / its iterations): on a machine shared with other builds
    /// this is the least disturbed estimate, and the one docs/performance.md reports.
    Best,
}

static ESTIMATOR: Mutex<Estimator> = Mutex::new(Estimator::Best);

/// Nanoseconds per sample (per state of the batch) for `key`, if it ran.
fn ns_per_sample(key: &str) -> Option<f64> {
    let estimator = *ESTIMATOR.lock().expect("estimator");
    let t = TIMINGS.lock().expect("timings");
    let v = t.get(key)?;
    let last = &v[v.len().saturating_sub(SAMPLES)..];
    let per_batch = match estimator {
        Estimator::Slope => {
            let (sxy, sxx) = last.iter().fold((0.0, 0.0), |(sxy, sxx), &(x, y)| {
                let x = x as f64;
                (sxy + x * y.as_secs_f64() * 1e9, sxx + x * x)
            });
            (sxx > 0.0).then(|| sxy / sxx)?
        }
        Estimator::Best => last
            .iter()
            .filter(|(x, _)| *x > 0)
            .map(|&(x, y)| y.as_secs_f64() * 1e9 / x as f64)
            .reduce(f64::min)?,
    };
    Some(per_batch / BATCH as f64)
}

/// A criterion group that remembers its name for the recorded keys.
struct Group<'a> {
    name: String,
    inner: BenchmarkGroup<'a, WallTime>,
}

fn group<'a>(c: &'a mut Criterion, name: &str) -> Group<'a> {
    let mut inner = c.benchmark_group(name);
    inner.throughput(Throughput::Elements(BATCH as u64));
    Group {
        name: name.to_string(),
        inner,
    }
}

/// Benchmarks `f` (one batch per call) as `group/name/param`, recorded under the same key.
fn bench(group: &mut Group<'_>, name: &str, param: &str, mut f: impl FnMut()) {
    let key = format!("{}/{name}/{param}", group.name);
    group
        .inner
        .bench_function(BenchmarkId::new(name, param), |b| {
            b.iter_custom(|iters| {
                let clock = Clock::now();
                for _ in 0..iters {
                    f();
                }
                let d = clock.elapsed();
                record(&key, iters, d);
                d
            })
        });
}

// ---------------------------------------------------------------------------------------------
// States.

/// SplitMix64, for reproducible states.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn array<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        std::array::from_fn(|_| lo + (hi - lo) * self.unit())
    }
}

/// Flat outputs along a smooth motion, sampled at BATCH instants in 0.5 s: y1 = A sin(w t) + B t^2
/// with its derivatives 0..=5, and the P proximal outputs (with their first two derivatives)
/// sinusoids of different amplitudes, frequencies and phases.
fn flat_states<const P: usize>() -> Vec<([f64; 6], [[f64; 3]; P])> {
    (0..BATCH)
        .map(|i| {
            let t = 0.5 * i as f64 / BATCH as f64;
            let (a, w, b) = (1.2, 6.0, 3.0);
            let (s, c) = (w * t).sin_cos();
            let y1 = [
                a * s + b * t * t,
                a * w * c + 2.0 * b * t,
                -a * w.powi(2) * s + 2.0 * b,
                -a * w.powi(3) * c,
                a * w.powi(4) * s,
                a * w.powi(5) * c,
            ];
            let proximal = std::array::from_fn(|j| {
                let (amp, nu, phase) =
                    (0.8 - 0.05 * j as f64, 5.0 + j as f64, 0.3 + 0.7 * j as f64);
                let (s, c) = (nu * t + phase).sin_cos();
                [amp * s, amp * nu * c, -amp * nu * nu * s]
            });
            (y1, proximal)
        })
        .collect()
}

/// Random joint states (q in [-pi, pi), qd in [-3, 3) rad/s).
fn joint_states<const N: usize>(seed: u64) -> Vec<([f64; N], [f64; N])> {
    let mut rng = Rng(seed);
    let pi = std::f64::consts::PI;
    (0..BATCH)
        .map(|_| (rng.array(-pi, pi), rng.array(-3.0, 3.0)))
        .collect()
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(scale)
}

// ---------------------------------------------------------------------------------------------
// Benchmarks.

/// Checks, then benchmarks, the first-order motor torques of one generated robot type against
/// the generic path: joint states from the flat outputs, then the generic RNEA.
macro_rules! motor_torques_for {
    ($c:expr, $ty:ident, $n:literal) => {{
        const N: usize = $n;
        const P: usize = $ty::MOTORS - 1;
        let spec = $ty.spec();
        let arm = generic::Arm::new(&spec, generic::Trig::Std);
        let fast = generic::Arm::new(&spec, generic::Trig::Flatarm);
        let mut scratch = generic::Scratch::new();
        let flat = flat_states::<P>();
        let joints: Vec<([f64; N], [f64; N], [f64; N])> = flat
            .iter()
            .map(|(y1, prox)| {
                let j = $ty::joints_from_flat_first_order(y1, prox);
                (j.map(|r| r[0]), j.map(|r| r[1]), j.map(|r| r[2]))
            })
            .collect();

        // Like with like: the generic path gives the same motor torques, and so does the
        // reference.
        for ((y1, prox), (q, qd, qdd)) in flat.iter().zip(&joints) {
            let gen_tau = $ty::motor_torques_first_order(y1, prox);
            let (mut tau, mut tau_fast, mut tau_ref) = ([0.0; N], [0.0; N], [0.0; N]);
            arm.rnea(q, qd, qdd, true, &mut tau, &mut scratch);
            fast.rnea(q, qd, qdd, true, &mut tau_fast, &mut scratch);
            newton_euler::inverse_dynamics(&spec, q, qd, qdd, &mut tau_ref);
            let scale = tau_ref.iter().fold(1e-6_f64, |m, x| m.max(x.abs()));
            for i in 0..$ty::MOTORS {
                for (who, x) in [
                    ("generic", tau[i]),
                    ("generic, fast trig", tau_fast[i]),
                    ("reference", tau_ref[i]),
                ] {
                    assert!(
                        close(gen_tau[i], x, scale),
                        "{} tau_{}: generated {} vs {who} {}",
                        stringify!($ty),
                        i + 1,
                        gen_tau[i],
                        x
                    );
                }
            }
        }

        let param = format!("{}", N);
        let mut g = group($c, "motor_torques");
        bench(&mut g, "generated", &param, || {
            for (y1, prox) in black_box(&flat[..]) {
                black_box($ty::motor_torques_first_order(y1, prox));
            }
        });
        bench(&mut g, "generic", &param, || {
            let arm = black_box(&arm);
            for (y1, prox) in black_box(&flat[..]) {
                let j = $ty::joints_from_flat_first_order(y1, prox);
                let (q, qd, qdd) = (j.map(|r| r[0]), j.map(|r| r[1]), j.map(|r| r[2]));
                let mut tau = [0.0; N];
                arm.rnea(&q, &qd, &qdd, true, &mut tau, &mut scratch);
                black_box(&tau[..$ty::MOTORS]);
            }
        });
        bench(&mut g, "generic_rne_only", &param, || {
            let arm = black_box(&arm);
            for (q, qd, qdd) in black_box(&joints[..]) {
                let mut tau = [0.0; N];
                arm.rnea(q, qd, qdd, true, &mut tau, &mut scratch);
                black_box(&tau[..$ty::MOTORS]);
            }
        });
        bench(&mut g, "generic_fast_trig", &param, || {
            let fast = black_box(&fast);
            for (y1, prox) in black_box(&flat[..]) {
                let j = $ty::joints_from_flat_first_order(y1, prox);
                let (q, qd, qdd) = (j.map(|r| r[0]), j.map(|r| r[1]), j.map(|r| r[2]));
                let mut tau = [0.0; N];
                fast.rnea(&q, &qd, &qdd, true, &mut tau, &mut scratch);
                black_box(&tau[..$ty::MOTORS]);
            }
        });
        g.inner.finish();
    }};
}

fn motor_torques(c: &mut Criterion) {
    motor_torques_for!(c, Paper2dof, 2);
    motor_torques_for!(c, Paper4dof, 4);
    motor_torques_for!(c, Bench8dof, 8);
    motor_torques_for!(c, Bench16dof, 16);
    motor_torques_for!(c, Bench32dof, 32);
    motor_torques_for!(c, Bench64dof, 64);
}

/// The generated M of one state, kept where the caller can read it: by value (`mass_matrix`,
/// whose result the compiler builds in the caller's stack slot), or for the large arms straight
/// into a matrix the caller keeps (`mass_matrix_into`), as the generic CRBA writes into its
/// caller's slice.
macro_rules! generated_mass_matrix {
    (by_value, $ty:ident, $q:expr, $kept:expr) => {
        black_box(&$ty::mass_matrix($q))
    };
    (into, $ty:ident, $q:expr, $kept:expr) => {{
        $ty::mass_matrix_into($q, $kept);
        black_box(&**$kept)
    }};
}

/// Checks, then benchmarks, M, b and g of one generated robot type against the generic code
/// (checked in turn against the reference).
macro_rules! dynamics_for {
    ($c:expr, $ty:ident, $n:literal, $what:expr) => {
        dynamics_for!($c, $ty, $n, $what, by_value)
    };
    ($c:expr, $ty:ident, $n:literal, $what:expr, $mm:ident) => {{
        const N: usize = $n;
        let spec = $ty.spec();
        let arm = generic::Arm::new(&spec, generic::Trig::Std);
        let mut scratch = generic::Scratch::new();
        let states = joint_states::<N>(0x5eed + $n);
        let what: &[&str] = $what;
        let zero = [0.0; N];
        let mut m = vec![0.0; N * N];
        let mut m_ref = vec![0.0; N * N];
        let mut v = [0.0; N];
        let mut v_ref = [0.0; N];
        // (Unused by the `by_value` robots.)
        #[allow(unused_mut, unused_variables)]
        let mut kept = Box::new([[0.0; N]; N]);
        for (q, qd) in &states {
            let gm = *generated_mass_matrix!($mm, $ty, q, &mut kept);
            arm.crba(q, &mut m, &mut scratch);
            newton_euler::mass_matrix(&spec, q, &mut m_ref);
            let scale = m_ref.iter().fold(1e-6_f64, |a, x| a.max(x.abs()));
            for i in 0..N * N {
                for (who, x) in [("generic", m[i]), ("reference", m_ref[i])] {
                    assert!(
                        close(gm.as_flattened()[i], x, scale),
                        "{} M[{i}]: generated {} vs {who} {x}",
                        stringify!($ty),
                        gm.as_flattened()[i]
                    );
                }
            }
            let gb = $ty::coriolis(q, qd);
            arm.rnea(q, qd, &zero, false, &mut v, &mut scratch);
            newton_euler::coriolis(&spec, q, qd, &mut v_ref);
            let scale = v_ref.iter().fold(1e-6_f64, |a, x| a.max(x.abs()));
            for i in 0..N {
                for (who, x) in [("generic", v[i]), ("reference", v_ref[i])] {
                    assert!(
                        close(gb[i], x, scale),
                        "{} b[{i}]: generated {} vs {who} {x} at q {q:?} qd {qd:?}",
                        stringify!($ty),
                        gb[i]
                    );
                }
            }
            let gg = $ty::gravity(q);
            arm.rnea(q, &zero, &zero, true, &mut v, &mut scratch);
            newton_euler::gravity(&spec, q, &mut v_ref);
            let scale = v_ref.iter().fold(1e-6_f64, |a, x| a.max(x.abs()));
            for i in 0..N {
                for (who, x) in [("generic", v[i]), ("reference", v_ref[i])] {
                    assert!(
                        close(gg[i], x, scale),
                        "{} g[{i}] vs {who}",
                        stringify!($ty)
                    );
                }
            }
        }
        let param = if $ty::GRAVITY == 0.0 {
            format!("{}", $n)
        } else {
            format!("{}v", $n)
        };
        if what.contains(&"mass_matrix") {
            let mut g = group($c, "mass_matrix");
            bench(&mut g, "generated", &param, || {
                for (q, _) in black_box(&states[..]) {
                    generated_mass_matrix!($mm, $ty, q, &mut kept);
                }
            });
            bench(&mut g, "generic", &param, || {
                let arm = black_box(&arm);
                for (q, _) in black_box(&states[..]) {
                    arm.crba(q, &mut m, &mut scratch);
                    black_box(&mut m);
                }
            });
            g.inner.finish();
        }
        if what.contains(&"coriolis") {
            let mut g = group($c, "coriolis");
            bench(&mut g, "generated", &param, || {
                for (q, qd) in black_box(&states[..]) {
                    black_box($ty::coriolis(q, qd));
                }
            });
            bench(&mut g, "generic", &param, || {
                let arm = black_box(&arm);
                for (q, qd) in black_box(&states[..]) {
                    arm.rnea(q, qd, &zero, false, &mut v, &mut scratch);
                    black_box(&mut v);
                }
            });
            g.inner.finish();
        }
        if what.contains(&"gravity") {
            let mut g = group($c, "gravity");
            bench(&mut g, "generated", &param, || {
                for (q, _) in black_box(&states[..]) {
                    black_box($ty::gravity(q));
                }
            });
            bench(&mut g, "generic", &param, || {
                let arm = black_box(&arm);
                for (q, _) in black_box(&states[..]) {
                    arm.rnea(q, &zero, &zero, true, &mut v, &mut scratch);
                    black_box(&mut v);
                }
            });
            g.inner.finish();
        }
    }};
}

const ALL: &[&str] = &["mass_matrix", "coriolis", "gravity"];

fn dynamics(c: &mut Criterion) {
    dynamics_for!(c, Paper2dof, 2, ALL);
    dynamics_for!(c, Paper4dof, 4, ALL);
    dynamics_for!(c, Bench8dof, 8, ALL);
    dynamics_for!(c, Bench16dof, 16, ALL);
    dynamics_for!(c, Bench32dof, 32, ALL, into);
    dynamics_for!(c, Bench64dof, 64, ALL, into);
    dynamics_for!(c, Vertical3dof, 3, &["gravity"]);
}

// ---------------------------------------------------------------------------------------------
// The table.

fn fmt_ns(x: Option<f64>) -> String {
    match x {
        Some(x) if x < 10.0 => format!("{x:.2}"),
        Some(x) if x < 1000.0 => format!("{x:.1}"),
        Some(x) => format!("{x:.0}"),
        None => "-".to_string(),
    }
}

/// Nanoseconds per sample of one function at every size, in [`SIZES`] order.
type Row = [Option<f64>; 6];

/// Prints the tables with `estimator`'s times.
fn summary(estimator: Estimator) {
    *ESTIMATOR.lock().expect("estimator") = estimator;
    summary_heading(estimator);
    motor_torque_targets();
    let targets = [
        ("motor_torques", 3.0),
        ("mass_matrix", 2.0),
        ("coriolis", 3.0),
        ("gravity", 0.0),
    ];
    for (f, target) in targets {
        table(f, target);
    }
}

/// What the tables' times are.
fn summary_heading(estimator: Estimator) {
    println!();
    match estimator {
        Estimator::Best => {
            println!("Fastest of the {SAMPLES} samples (the least disturbed by other load):")
        }
        Estimator::Slope => println!("Criterion's slope estimate over the {SAMPLES} samples:"),
    }
    println!(
        "per sample (one state), ns of {}; ratio = generated / generic (smaller is better).",
        if use_wall_clock() {
            "wall time"
        } else {
            "thread CPU time"
        }
    );
    println!();
}

/// The 4-DOF motor torques against their targets (speed-up and time per sample).
fn motor_torque_targets() {
    let gen_t = ns_per_sample("motor_torques/generated/4");
    let ratio = gen_t
        .zip(ns_per_sample("motor_torques/generic/4"))
        .map(|(a, b)| a / b);
    if let (Some(t), Some(r)) = (gen_t, ratio) {
        println!(
            "4-DOF motor torques, targets: >= 3x faster: {} ({:.1}x); < 30 ns per sample: {} ({t:.1} ns)",
            if 1.0 / r >= 3.0 { "met" } else { "MISSED" },
            1.0 / r,
            if t < 30.0 { "met" } else { "MISSED" }
        );
    }
}

/// The table of function `f`, with its speed-up target (0: none).
fn table(f: &str, target: f64) {
    println!();
    let head: Vec<String> = SIZES.iter().map(|n| format!("n = {n}")).collect();
    println!(
        "| {f} | {} | growth 4 -> 16 | growth 16 -> 64 |",
        head.join(" | ")
    );
    println!("|---|{}---:|---:|", "---:|".repeat(SIZES.len()));
    let row = |who: &str| SIZES.map(|n| ns_per_sample(&format!("{f}/{who}/{n}")));
    let (generated, generic) = (row("generated"), row("generic"));
    table_line("generated", &generated);
    table_line("generic", &generic);
    if f == "motor_torques" {
        table_line("generic (RNEA only)", &row("generic_rne_only"));
        table_line("generic (flatarm sin_cos)", &row("generic_fast_trig"));
    }
    speedup_line(&generated, &generic);
    if target > 0.0 {
        target_line(target, &generated, &generic);
    }
    if f == "motor_torques"
        && let (Some(a), Some(b)) = (generated[3], generated[5])
    {
        let e = (b / a).ln() / 4f64.ln();
        println!(
            "target: torque cost growing no faster than n^1.2 from 16 to 64: {} (n^{e:.2})",
            if e <= 1.2 { "met" } else { "MISSED" }
        );
    }
    if f == "gravity" {
        vertical_gravity_line();
    }
}

/// The growth exponent of `v` from size `i` to size `j`.
fn growth(v: &Row, i: usize, j: usize) -> String {
    match (v[i], v[j]) {
        (Some(a), Some(b)) if a > 0.0 => {
            format!(
                "n^{:.2}",
                (b / a).ln() / (SIZES[j] as f64 / SIZES[i] as f64).ln()
            )
        }
        _ => "-".into(),
    }
}

/// One row of a table: the times and the growth from 4 to 16 and from 16 to 64.
fn table_line(label: &str, v: &Row) {
    let cells: Vec<String> = v.iter().map(|x| fmt_ns(*x)).collect();
    println!(
        "| {label} | {} | {} | {} |",
        cells.join(" | "),
        growth(v, 1, 3),
        growth(v, 3, 5)
    )
}

/// The speed-up row of a table.
fn speedup_line(generated: &Row, generic: &Row) {
    let speedups: Vec<String> = (0..SIZES.len())
        .map(|i| match (generated[i], generic[i]) {
            (Some(a), Some(b)) => format!("{:.1}x", b / a),
            _ => "-".into(),
        })
        .collect();
    println!(
        "| speed-up (generic / generated) | {} | | |",
        speedups.join(" | ")
    );
}

/// Whether the generated code is `target` times faster at every size.
fn target_line(target: f64, generated: &Row, generic: &Row) {
    let missed: Vec<String> = (0..SIZES.len())
        .filter_map(|i| match (generated[i], generic[i]) {
            (Some(a), Some(b)) if b / a < target => Some(format!("n = {}", SIZES[i])),
            _ => None,
        })
        .collect();
    println!(
        "target >= {target}x faster at every n: {}",
        if missed.is_empty() {
            "met".to_string()
        } else {
            format!("MISSED at {}", missed.join(", "))
        }
    );
}

/// The vertical 3-DOF's gravity, where the generated `g` is not zero.
fn vertical_gravity_line() {
    let (a, b) = (
        ns_per_sample("gravity/generated/3v"),
        ns_per_sample("gravity/generic/3v"),
    );
    println!(
        "vertical 3-DOF: generated {} generic {} speed-up {}",
        fmt_ns(a),
        fmt_ns(b),
        a.zip(b)
            .map_or("-".into(), |(a, b)| format!("{:.1}x", b / a))
    );
}

fn main() {
    let mut c = Criterion::default()
        .sample_size(SAMPLES)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500))
        .nresamples(20_000)
        .configure_from_args();
    motor_torques(&mut c);
    dynamics(&mut c);
    c.final_summary();
    summary(Estimator::Slope);
    summary(Estimator::Best);
}
