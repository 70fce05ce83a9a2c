//! The fuzz harness of `tests/fuzz.rs`, for as long as you like:
//!
//! ```text
//! cargo run --release -p flatarm-codegen --example fuzz_long -- CASES [SEED] [--minutes M] [--large]
//! cargo run --release -p flatarm-codegen --example fuzz_long -- --arm N P
//! ```
//!
//! runs CASES generated inputs (stopping early after M minutes if given), cycling through the
//! generators (arbitrary text, mutated robots, structural attacks, random valid balanced arms,
//! extreme-valued arms), after replaying the corpus and the named attacks. Unlike the short test,
//! it does not stop at the first failure: it groups failures by kind, keeps the shortest input of
//! each, and prints them at the end. It exits non-zero if any input broke a rule. `--large` adds
//! the largest arms the format allows (`fuzz::large_arms`); `--arm N P` only measures the cost of
//! one balanced arm of N links and P passive joints.

#[path = "../tests/fuzz.rs"]
mod fuzz;

use fuzz::Outcome;
use proptest::strategy::{BoxedStrategy, Strategy, ValueTree};
use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// A failure kind: the broken rule with numbers and quoted text blanked out.
fn kind(error: &str) -> String {
    let first = error.lines().next().unwrap_or_default();
    let mut out = String::new();
    let mut quoted = false;
    for ch in first.chars() {
        match ch {
            '"' | '`' => {
                quoted = !quoted;
                out.push(ch);
            }
            _ if quoted => {}
            c if c.is_ascii_digit() => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            c => out.push(c),
        }
        if out.len() > 160 {
            break;
        }
    }
    out
}

struct Failure {
    count: u64,
    error: String,
    input: String,
    generator: String,
}

#[derive(Default)]
struct Tally {
    runs: u64,
    accepted: u64,
    rejected: u64,
    slowest: Duration,
    peak: isize,
}

/// Runs one input and records its outcome; `false` after a hang.
fn record(
    generator: &str,
    input: &str,
    must_accept: bool,
    tallies: &mut BTreeMap<String, Tally>,
    failures: &mut BTreeMap<String, Failure>,
) -> bool {
    let result = fuzz::try_exercise(input);
    let t = tallies.entry(generator.to_string()).or_default();
    t.runs += 1;
    let error = match result {
        Ok((outcome, cost)) => {
            t.slowest = t.slowest.max(cost.time);
            t.peak = t.peak.max(cost.peak);
            match outcome {
                Outcome::Accepted => {
                    t.accepted += 1;
                    None
                }
                Outcome::Rejected => {
                    t.rejected += 1;
                    must_accept.then(|| {
                        let e = flatarm_codegen::from_yaml(input, fuzz::FILE)
                            .err()
                            .map(|e| e.to_string())
                            .unwrap_or_default();
                        format!("a valid balanced arm was rejected: {e}")
                    })
                }
            }
        }
        Err(e) => Some(e),
    };
    if let Some(error) = error {
        let hang = error.contains("(hang)");
        let f = failures.entry(kind(&error)).or_insert_with(|| Failure {
            count: 0,
            error: error.clone(),
            input: input.to_string(),
            generator: generator.to_string(),
        });
        f.count += 1;
        if input.len() < f.input.len() {
            f.input = input.to_string();
            f.error = error;
            f.generator = generator.to_string();
        }
        if hang {
            // The worker is still running; nothing more can be measured reliably.
            return false;
        }
    }
    true
}

/// The command line: `CASES [SEED] [--minutes M] [--large]`, or `--arm N P`.
struct Args {
    cases: u64,
    seed: u64,
    minutes: Option<f64>,
    large: bool,
    arm: Option<(usize, usize)>,
}

fn parse_args() -> Args {
    let mut args = std::env::args().skip(1);
    let mut out = Args {
        cases: 10_000,
        seed: 1,
        minutes: None,
        large: false,
        arm: None,
    };
    let mut positional = 0;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--arm" => {
                let n = args.next().and_then(|v| v.parse().ok()).unwrap_or(64);
                let p = args.next().and_then(|v| v.parse().ok()).unwrap_or(1);
                out.arm = Some((n, p));
            }
            "--large" => out.large = true,
            "--minutes" => out.minutes = args.next().and_then(|m| m.parse().ok()),
            _ => match a.parse::<u64>() {
                Ok(v) if positional == 0 => {
                    out.cases = v;
                    positional += 1;
                }
                Ok(v) => {
                    out.seed = v;
                    positional += 1;
                }
                Err(_) => {
                    eprintln!("usage: fuzz_long CASES [SEED] [--minutes M] [--large] | --arm N P");
                    std::process::exit(2);
                }
            },
        }
    }
    out
}

/// The cost of one balanced arm of `n` links and `p` passive joints (`fuzz::big_arm`).
fn arm_cost(n: usize, p: usize) {
    let text = fuzz::big_arm(n, p);
    let t = Instant::now();
    let model = flatarm_codegen::from_yaml(&text, fuzz::FILE);
    let derived = t.elapsed();
    let size = model
        .as_ref()
        .map(|m| flatarm_codegen::generate(m).to_string().len());
    println!(
        "arm n = {n}, p = {p}: derive {:.2} s, {} nodes; emit: {:.2} s in all, {:?} bytes of tokens",
        derived.as_secs_f64(),
        model.as_ref().map(|m| m.graph.len()).unwrap_or(0),
        t.elapsed().as_secs_f64(),
        size.as_ref().map_err(ToString::to_string)
    );
    println!(
        "fuzz rules: {:?}",
        fuzz::try_exercise(&text).map(|(o, c)| (o, c.time, c.peak >> 20))
    );
}

/// The fixed inputs (corpus, named attacks, optionally the large arms, the robots), each with
/// whether it must be accepted.
fn fixed_inputs(large: bool) -> Vec<(String, String, bool)> {
    let mut fixed: Vec<(String, String, bool)> = Vec::new();
    for (name, text) in fuzz::corpus() {
        let ok = name.starts_with("ok_");
        fixed.push((format!("corpus/{name}"), text, ok));
    }
    for (name, text) in fuzz::named_attacks() {
        fixed.push((format!("attack/{name}"), text, false));
    }
    if large {
        for (name, text) in fuzz::large_arms() {
            fixed.push((format!("large/{name}"), text, false));
        }
    }
    for (name, text) in fuzz::robots() {
        fixed.push((format!("robot/{name}"), text, true));
    }
    fixed
}

/// Up to `cases` generated inputs, round robin over the generators, until the deadline.
fn run_generated(
    args: &Args,
    tallies: &mut BTreeMap<String, Tally>,
    failures: &mut BTreeMap<String, Failure>,
    start: Instant,
) -> u64 {
    let deadline = args
        .minutes
        .map(|m| Instant::now() + Duration::from_secs_f64(m * 60.0));
    let generators: Vec<(&str, BoxedStrategy<String>, bool)> = vec![
        ("arbitrary_text", fuzz::arbitrary_text(), false),
        ("mutated_robot", fuzz::mutated_robot(), false),
        ("mutated_robot", fuzz::mutated_robot(), false),
        ("structural", fuzz::structural(20_000), false),
        (
            "valid_arm",
            fuzz::valid_arm().prop_map(|a| a.to_yaml()).boxed(),
            true,
        ),
        ("extreme_arm", fuzz::extreme_arm(66, 6), false),
    ];
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&args.seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        fuzz::short_config(1),
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let mut last_report = Instant::now();
    let mut generated: u64 = 0;
    while generated < args.cases && deadline.is_none_or(|d| Instant::now() < d) {
        let (name, strategy, must_accept) =
            &generators[(generated % generators.len() as u64) as usize];
        let input = match strategy.new_tree(&mut runner) {
            Ok(tree) => tree.current(),
            Err(e) => {
                eprintln!("{name}: cannot generate: {e}");
                continue;
            }
        };
        generated += 1;
        if !record(name, &input, *must_accept, tallies, failures) {
            eprintln!("{name}: hang; stopping");
            break;
        }
        if last_report.elapsed() > Duration::from_secs(60) {
            last_report = Instant::now();
            let failed: u64 = failures.values().map(|f| f.count).sum();
            eprintln!(
                "[{:>6.0} s] {generated} generated inputs, {failed} failing, {} kinds of failure",
                start.elapsed().as_secs_f64(),
                failures.len()
            );
        }
    }
    generated
}

/// The tallies per generator and every kind of failure with its shortest input; `false` if any
/// input broke a rule.
fn summary(
    args: &Args,
    tallies: &BTreeMap<String, Tally>,
    failures: &BTreeMap<String, Failure>,
    generated: u64,
    start: Instant,
) -> bool {
    let total: u64 = tallies.values().map(|t| t.runs).sum();
    println!(
        "fuzz_long: seed {}: {total} inputs run ({generated} generated, {} fixed) in {:.1} s",
        args.seed,
        total - generated,
        start.elapsed().as_secs_f64()
    );
    for (g, t) in tallies {
        println!(
            "  {g:<16} {:>9} runs  {:>9} accepted  {:>9} rejected  slowest {:>8.1} ms  peak {:>7.1} MiB",
            t.runs,
            t.accepted,
            t.rejected,
            t.slowest.as_secs_f64() * 1e3,
            t.peak as f64 / (1 << 20) as f64
        );
    }
    if failures.is_empty() {
        println!("no input broke a rule");
        return true;
    }
    let failed: u64 = failures.values().map(|f| f.count).sum();
    println!("{failed} inputs broke a rule, {} kinds:", failures.len());
    for (k, f) in failures {
        println!(
            "\n== {} x {k}\n   from {}: {}\n   shortest input: {}",
            f.count,
            f.generator,
            f.error,
            fuzz::excerpt(&f.input)
        );
    }
    false
}

fn main() {
    let args = parse_args();
    if let Some((n, p)) = args.arm {
        arm_cost(n, p);
        return;
    }
    let mut failures: BTreeMap<String, Failure> = BTreeMap::new();
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let start = Instant::now();
    let mut stopped = false;
    for (name, text, ok) in &fixed_inputs(args.large) {
        let generator = name.split('/').next().unwrap_or("fixed");
        if !record(generator, text, *ok, &mut tallies, &mut failures) {
            eprintln!("{name}: hang; stopping");
            stopped = true;
            break;
        }
    }
    let generated = if stopped {
        0
    } else {
        run_generated(&args, &mut tallies, &mut failures, start)
    };
    if !summary(&args, &tallies, &failures, generated, start) {
        std::process::exit(1);
    }
}
