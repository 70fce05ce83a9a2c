//! What `flat_robot!` costs at build time, measured on the generator library directly.
//!
//! For each robot (n = 2, 4, 8, 16, 32, 64) this times what the proc macro does, `flatarm_codegen::load`
//! (read the YAML, validate, balance check, derive the expression graph) and then
//! `flatarm_codegen::generate` (emit the token stream), and reports the size of the code it emits
//! (`flatarm_codegen::generate_file`, the prettyplease-formatted text that `generated/` holds).
//!
//!     cargo bench --bench expansion
//!     cargo bench --bench expansion --profile dev   # unoptimised
//!
//! The second form is the closer one to a user's build: cargo compiles proc macros and their
//! dependencies without optimisation (`build-override` opt-level 0) in both the dev and the
//! release profile, unless the user's workspace says otherwise. `--write DIR` also writes each
//! robot's formatted code to `DIR/<stem>.rs` for inspection.
//!
//! Targets: the 4-DOF under 50 ms, the 16-DOF under 1 s, the 64-link arm under 1 s unoptimised.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The robots, smallest first: (stem, path relative to the workspace root, target).
const ROBOTS: [(&str, &str, Option<Duration>); 6] = [
    ("2dof", "robots/2dof.yaml", None),
    ("4dof", "robots/4dof.yaml", Some(Duration::from_millis(50))),
    ("8dof", "benches/robots/8dof.yaml", None),
    (
        "16dof",
        "benches/robots/16dof.yaml",
        Some(Duration::from_secs(1)),
    ),
    ("32dof", "benches/robots/32dof.yaml", None),
    (
        "64dof",
        "benches/robots/64dof.yaml",
        Some(Duration::from_secs(1)),
    ),
];

/// One robot's expansion times and code sizes.
struct Row {
    stem: &'static str,
    n: usize,
    runs: usize,
    load: Duration,
    emit: Duration,
    total_min: Duration,
    total_median: Duration,
    tokens: usize,
    bytes: usize,
    lines: usize,
    /// Formatted bytes of `proximal_torques`, `coriolis` and `mass_matrix`.
    functions: [usize; 3],
    target: Option<Duration>,
}

/// The functions whose size the table shows.
const FUNCTIONS: [&str; 3] = ["proximal_torques", "coriolis", "mass_matrix"];

/// Formatted bytes of `pub fn name` in `text`, from its signature to the next item's doc.
fn function_bytes(text: &str, name: &str) -> usize {
    let Some(start) = text.find(&format!("pub fn {name}(")) else {
        return 0;
    };
    let rest = &text[start..];
    rest.find("\n    /// ").unwrap_or(rest.len())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // `cargo bench` passes `--bench`; ignore it and anything else we do not know.
    let write_dir = args
        .iter()
        .position(|a| a == "--write")
        .and_then(|i| args.get(i + 1))
        .map(PathBuf::from);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let profile = if cfg!(debug_assertions) {
        "unoptimised (debug assertions on)"
    } else {
        "optimised"
    };
    println!("flat_robot! expansion, generator library called directly ({profile} build)");
    let rows: Vec<Row> = ROBOTS
        .into_iter()
        .map(|(stem, rel, target)| measure(root, stem, rel, target, write_dir.as_deref()))
        .collect();
    print_times(&rows);
    print_growth(&rows);
}

/// Times `load` and `generate` of one robot and measures its emitted code.
fn measure(
    root: &Path,
    stem: &'static str,
    rel: &str,
    target: Option<Duration>,
    write_dir: Option<&Path>,
) -> Row {
    let path = root.join(rel);
    // One untimed run so that the file is in the page cache and allocator pools are warm.
    let model = flatarm_codegen::load(&path, rel).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let n = model.robot.dof();
    let text = flatarm_codegen::generate_file(&model).unwrap_or_else(|e| panic!("{rel}: {e}"));
    // The unformatted token text (what `TokenStream`'s Display gives), for scale.
    let tokens = flatarm_codegen::generate(&model).to_string().len();
    if let Some(dir) = write_dir {
        std::fs::create_dir_all(dir).expect("create --write dir");
        std::fs::write(dir.join(format!("{stem}.rs")), &text).expect("write generated code");
    }
    // Repeat for at least 2 s of work or 50 runs, at least 5 runs.
    let mut loads = Vec::new();
    let mut emits = Vec::new();
    let mut totals = Vec::new();
    let start = Instant::now();
    while (totals.len() < 50 && start.elapsed() < Duration::from_secs(2)) || totals.len() < 5 {
        let t0 = Instant::now();
        let model = flatarm_codegen::load(black_box(&path), rel).expect("loads");
        let t1 = Instant::now();
        let items = flatarm_codegen::generate(black_box(&model));
        let t2 = Instant::now();
        black_box(items);
        loads.push(t1 - t0);
        emits.push(t2 - t1);
        totals.push(t2 - t0);
    }
    Row {
        stem,
        n,
        runs: totals.len(),
        load: median(&mut loads),
        emit: median(&mut emits),
        total_min: *totals.iter().min().expect("runs"),
        total_median: median(&mut totals),
        tokens,
        bytes: text.len(),
        lines: text.lines().count(),
        functions: FUNCTIONS.map(|f| function_bytes(&text, f)),
        target,
    }
}

/// The expansion times against their targets, and the sizes of the emitted code.
fn print_times(rows: &[Row]) {
    println!();
    println!(
        "| robot | n | runs | load+derive (median) | emit (median) | total (median) | total (min) | target | token text (bytes) | formatted (bytes) | formatted (lines) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|");
    for r in rows {
        let target = match r.target {
            Some(t) if r.total_median <= t => format!("< {} ok", ms(t)),
            Some(t) => format!(
                "< {} MISSED x{:.1}",
                ms(t),
                r.total_median.as_secs_f64() / t.as_secs_f64()
            ),
            None => "-".to_string(),
        };
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.stem,
            r.n,
            r.runs,
            ms(r.load),
            ms(r.emit),
            ms(r.total_median),
            ms(r.total_min),
            target,
            r.tokens,
            r.bytes,
            r.lines
        );
    }
    println!();
    println!("| robot | n | proximal_torques (bytes) | coriolis (bytes) | mass_matrix (bytes) |");
    println!("|---|---:|---:|---:|---:|");
    for r in rows {
        println!(
            "| {} | {} | {} | {} | {} |",
            r.stem, r.n, r.functions[0], r.functions[1], r.functions[2]
        );
    }
}

/// Growth between consecutive sizes: the exponent e in cost ~ n^e.
fn print_growth(rows: &[Row]) {
    println!();
    println!(
        "growth exponents (log ratio / log 2 between consecutive n): time, bytes, and the bytes \
         of proximal_torques, coriolis, mass_matrix"
    );
    for w in rows.windows(2) {
        let e = |a: f64, b: f64| (b / a).ln() / (w[1].n as f64 / w[0].n as f64).ln();
        let f = |i: usize| e(w[0].functions[i] as f64, w[1].functions[i] as f64);
        println!(
            "  n {:>2} -> {:>2}: time n^{:.2}, code n^{:.2}; functions n^{:.2}, n^{:.2}, n^{:.2}",
            w[0].n,
            w[1].n,
            e(
                w[0].total_median.as_secs_f64(),
                w[1].total_median.as_secs_f64()
            ),
            e(w[0].bytes as f64, w[1].bytes as f64),
            f(0),
            f(1),
            f(2)
        );
    }
}

fn median(v: &mut [Duration]) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn ms(d: Duration) -> String {
    let x = d.as_secs_f64() * 1e3;
    if x < 10.0 {
        format!("{x:.2} ms")
    } else {
        format!("{x:.0} ms")
    }
}
