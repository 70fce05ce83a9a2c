//! Bad input never hurts (docs/robustness.md): a property-test fuzz harness over the YAML front end
//! and the whole generator.
//!
//! `cargo fuzz` needs a nightly toolchain, so this is a proptest harness instead. Every input goes
//! through `from_yaml` (parse, validate, balance check, derive) and, when accepted, `generate`
//! (emit) and `generate_file` (which parses the emitted code with syn and formats it with
//! prettyplease). For every input:
//!
//! - nothing panics (a panic is caught on a worker thread and reported with the input);
//! - nothing hangs (each input has a wall-clock budget, [`TIME_LIMIT`]);
//! - memory stays bounded (a counting global allocator: a per-input budget, [`MEMORY_LIMIT`], and
//!   a hard process-wide cap, so that a blow-up fails the test instead of the machine);
//! - the result is `Ok`, or an `Err` every line of whose `Display` starts with the file name
//!   (`fuzz.yaml`), as `flat_robot!` shows each line as one compile error;
//! - an accepted model emits code that parses (`generate_file` is `Ok`), and the file it returns
//!   (what goes to generated/) parses back.
//!
//! Random *valid balanced* arms (n = 2..=10, p = 1..=3) must moreover be accepted.
//!
//! The tests here are a short deterministic run (`short_run`: fixed seed, a few hundred cases per
//! generator), a replay of every file in `tests/fuzz_corpus/` (files named `ok_*` must be
//! accepted; `crash_*` are what the fuzzer found), and the minimal failing inputs of what it found
//! (`found`), each of which fails until the generator is fixed. The same generators run for as long
//! as you like with
//!
//! ```text
//! cargo run --release -p flatarm-codegen --example fuzz_long -- CASES [SEED] [--minutes M]
//! ```
//!
//! which includes this file as a module and reports every kind of failure instead of stopping at
//! the first. `PROBE_FILE=inputs.txt cargo test -p flatarm-codegen --test fuzz inspect --
//! --nocapture` shows what the generator makes of each input in a file (separated by `===`).
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::strategy::BoxedStrategy;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The name every input is given; every diagnostic line must start with it.
pub const FILE: &str = "fuzz.yaml";
/// Wall-clock budget for one input (generous: the test profile is only lightly optimised, and
/// the machine is shared).
pub const TIME_LIMIT: Duration = Duration::from_secs(30);
/// Memory budget for one input: the most its worker thread may hold at once. A worker over it
/// aborts the process with the input (a thread cannot be stopped from outside).
pub const MEMORY_LIMIT: isize = 1 << 30;
/// Hard cap for the whole process: allocations beyond it fail (and abort), so a blow-up cannot
/// take the machine down, whichever thread it is on.
pub const HARD_LIMIT: usize = 3 << 30;
/// Stack of the worker thread: Rust's default for spawned threads, smaller than rustc's, so
/// what passes here does not overflow inside the proc macro.
pub const STACK: usize = 2 << 20;

// ---------------------------------------------------------------------------------------------
// Memory accounting.

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Bytes allocated minus bytes freed by this thread, and its peak.
    static THREAD_LIVE: Cell<isize> = const { Cell::new(0) };
    static THREAD_PEAK: Cell<isize> = const { Cell::new(0) };
    /// Whether this thread is a worker, held to [`MEMORY_LIMIT`].
    static BUDGETED: Cell<bool> = const { Cell::new(false) };
}

/// An excerpt of the input the worker is running, for the report when it blows its budget.
static CURRENT_INPUT: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

fn account(delta: isize) {
    let _ = THREAD_LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = THREAD_PEAK.try_with(|peak| {
            if now > peak.get() {
                peak.set(now);
            }
        });
        if delta > 0 && now > MEMORY_LIMIT && BUDGETED.try_with(Cell::get).unwrap_or(false) {
            over_budget(now);
        }
    });
}

/// A worker went over its memory budget: it cannot be stopped from outside, so say which input
/// did it and abort before it takes the machine's memory.
#[cold]
fn over_budget(now: isize) -> ! {
    use std::io::Write;
    let _ = BUDGETED.try_with(|b| b.set(false)); // what follows may allocate
    let input = CURRENT_INPUT.lock().map(|s| s.clone()).unwrap_or_default();
    let mut err = std::io::stderr();
    let _ = writeln!(
        err,
        "\nfuzz: memory blow-up: a worker holds {} MiB (budget {} MiB)\ninput: {input}",
        now >> 20,
        MEMORY_LIMIT >> 20
    );
    std::process::abort()
}

// SAFETY: every method forwards to `System` with the same arguments; the counters are plain
// atomics and const-initialised thread locals without destructors (no allocation in here).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size() > HARD_LIMIT {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        account(layout.size() as isize);
        // SAFETY: forwarded from the caller.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size() > HARD_LIMIT {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        account(layout.size() as isize);
        // SAFETY: forwarded from the caller.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        account(-(layout.size() as isize));
        // SAFETY: forwarded from the caller.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old {
            let grow = new_size - old;
            if LIVE.fetch_add(grow, Ordering::Relaxed) + grow > HARD_LIMIT {
                LIVE.fetch_sub(grow, Ordering::Relaxed);
                return std::ptr::null_mut();
            }
        } else {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        account(new_size as isize - old as isize);
        // SAFETY: forwarded from the caller.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

// ---------------------------------------------------------------------------------------------
// The property.

/// What the generator did with an input that broke no rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Derived, emitted, and the emitted code parses.
    Accepted,
    /// Rejected with diagnostics that name the file.
    Rejected,
}

/// What one input cost.
#[derive(Clone, Copy, Debug)]
pub struct Cost {
    /// Wall-clock time.
    pub time: Duration,
    /// Peak bytes held by the worker thread.
    pub peak: isize,
}

/// Everything the worker thread checks; `Err` describes a broken rule.
fn run_one(text: &str) -> Result<Outcome, String> {
    match flatarm_codegen::from_yaml(text, FILE) {
        Ok(model) => {
            let tokens = flatarm_codegen::generate(&model);
            if tokens.is_empty() {
                return Err("generate() returned no tokens for an accepted model".into());
            }
            match flatarm_codegen::generate_file(&model) {
                Ok(file) if file.contains("pub struct") => match syn::parse_file(&file) {
                    // What is written to generated/ must read back as Rust.
                    Ok(_) => Ok(Outcome::Accepted),
                    Err(e) => Err(format!("generate_file() output does not parse back: {e}")),
                },
                Ok(_) => Err("generate_file() returned a file without the robot type".into()),
                Err(e) => Err(format!(
                    "an accepted model's emitted code does not parse: {e}"
                )),
            }
        }
        Err(e) => {
            if e.diagnostics.is_empty() {
                return Err("an Err with no diagnostics".into());
            }
            let shown = e.to_string();
            for line in shown.lines() {
                if !line.starts_with(FILE) {
                    return Err(format!(
                        "a diagnostic line does not name the file: {line:?}"
                    ));
                }
            }
            if shown.lines().count() != e.diagnostics.len() {
                return Err(format!(
                    "{} diagnostics display as {} lines (a message contains a line break): {shown:?}",
                    e.diagnostics.len(),
                    shown.lines().count()
                ));
            }
            if shown.len() > 2 * text.len() + (64 << 10) {
                return Err(format!(
                    "the error message is {} bytes for a {}-byte input",
                    shown.len(),
                    text.len()
                ));
            }
            Ok(Outcome::Rejected)
        }
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string panic payload)".into())
}

/// A short, printable excerpt of an input for failure messages.
pub fn excerpt(text: &str) -> String {
    const MAX: usize = 600;
    if text.len() <= MAX {
        format!("{text:?}")
    } else {
        let mut cut = MAX;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        format!("{:?}... ({} bytes in all)", &text[..cut], text.len())
    }
}

thread_local! {
    /// Where the last panic on this thread happened.
    static PANIC_LOCATION: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// A panic hook that keeps the workers quiet (their panics are reported with the input) and
/// remembers where they panicked; other threads keep the default hook.
fn install_quiet_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if std::thread::current().name() == Some("fuzz-worker") {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()))
                    .unwrap_or_default();
                let _ = PANIC_LOCATION.try_with(|p| *p.borrow_mut() = at);
            } else {
                default(info);
            }
        }));
    });
}

/// Runs one input on a worker thread and checks every rule; `Err` says which one broke.
pub fn try_exercise(text: &str) -> Result<(Outcome, Cost), String> {
    install_quiet_hook();
    if let Ok(mut current) = CURRENT_INPUT.lock() {
        *current = excerpt(text);
    }
    let owned = text.to_string();
    let (tx, rx) = std::sync::mpsc::channel();
    let start = std::time::Instant::now();
    std::thread::Builder::new()
        .name("fuzz-worker".into())
        .stack_size(STACK)
        .spawn(move || {
            THREAD_LIVE.with(|l| l.set(0));
            THREAD_PEAK.with(|p| p.set(0));
            BUDGETED.with(|b| b.set(true));
            let result = std::panic::catch_unwind(|| run_one(&owned)).unwrap_or_else(|p| {
                let at = PANIC_LOCATION.with(|l| l.borrow().clone());
                Err(format!("panicked at {at}: {}", panic_message(&*p)))
            });
            drop(owned);
            let peak = THREAD_PEAK.with(Cell::get);
            let _ = tx.send((result, peak));
        })
        .map_err(|e| format!("cannot spawn the worker thread: {e}"))?;
    let (result, peak) = match rx.recv_timeout(TIME_LIMIT) {
        Ok(r) => r,
        Err(_) => return Err(format!("no result within {TIME_LIMIT:?} (hang)")),
    };
    let cost = Cost {
        time: start.elapsed(),
        peak,
    };
    let outcome = result?;
    if peak > MEMORY_LIMIT {
        return Err(format!(
            "peak memory {} MiB > {} MiB",
            peak >> 20,
            MEMORY_LIMIT >> 20
        ));
    }
    Ok((outcome, cost))
}

/// [`try_exercise`], panicking (with the input) when a rule breaks.
pub fn exercise(text: &str) -> Outcome {
    match try_exercise(text) {
        Ok((o, _)) => o,
        Err(e) => panic!("{e}\ninput: {}", excerpt(text)),
    }
}

/// [`exercise`] for an input that must be accepted.
pub fn exercise_valid(text: &str) {
    match try_exercise(text) {
        Ok((Outcome::Accepted, _)) => {}
        Ok((Outcome::Rejected, _)) => {
            let e = flatarm_codegen::from_yaml(text, FILE)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            panic!("a valid balanced arm was rejected:\n{e}\ninput:\n{text}")
        }
        Err(e) => panic!("{e}\ninput:\n{text}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Seeds: the valid robots of the workspace.

/// The robots in `robots/*.yaml`, as (file name, text).
pub fn robots() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
                .filter_map(|p| {
                    Some((
                        p.file_name()?.to_string_lossy().into_owned(),
                        std::fs::read_to_string(&p).ok()?,
                    ))
                })
                .collect()
        })
        .unwrap_or_default();
    out.sort();
    out.push(("builtin_2dof".into(), BUILTIN_2DOF.into()));
    out
}

/// A seed that does not depend on the files in robots/.
pub const BUILTIN_2DOF: &str = "\
name: paper_2dof
plane: horizontal
links:
  - mass: 2.55e-2
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0, counterweight: { mass: 0.0, distance: 0.01 } }
passive_joints:
  - joint: 2
    stiffness: 2.6e-3
    damping: 1.87e-5
";

/// The files in `tests/fuzz_corpus/`, as (file name, text), sorted.
pub fn corpus() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("tests/fuzz_corpus exists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let bytes = std::fs::read(&p).expect("corpus file readable");
            (name, String::from_utf8_lossy(&bytes).into_owned())
        })
        .collect();
    out.sort();
    out
}

// ---------------------------------------------------------------------------------------------
// Generator 1: arbitrary text.

/// Arbitrary strings: any Unicode, YAML punctuation soup, and YAML-looking lines.
pub fn arbitrary_text() -> BoxedStrategy<String> {
    let line = prop_oneof![
        "[a-z_]{1,12}: [-+0-9.eE]{0,8}",
        "  - \\{ ?[a-z]{1,8}: [-0-9.e]{1,6}(, [a-z]{1,8}: [-0-9.e]{1,6}){0,4} ?\\}",
        "[ -]{0,6}[a-z_]{1,14}:( [&*!][a-z]{0,4})?( [-~.a-z0-9\\[\\]{}\"']{0,10})?",
        "(---|\\.\\.\\.|%YAML 1\\.[0-9]|%TAG ! tag:x,2000:|#.*)",
        "\\PC{0,30}",
    ];
    prop_oneof![
        any::<String>(),
        "[\\[\\]{}:,\\-?&*!|>'\"%@`# \t\n.0-9a-z]{0,200}",
        proptest::collection::vec(line, 0..24).prop_map(|ls| ls.join("\n")),
        proptest::collection::vec(any::<u8>(), 0..200)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ]
    .boxed()
}

// ---------------------------------------------------------------------------------------------
// Generator 2: mutations of valid robots.

/// Replacements for a number: out of range, non-finite as YAML spells it, overflowing, other
/// types.
pub const NUMBER_SUBSTITUTES: &[&str] = &[
    ".nan",
    ".NaN",
    ".inf",
    "+.inf",
    "-.inf",
    ".Inf",
    "1e400",
    "-1e400",
    "1e-400",
    "1e308",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "1e-320",
    "5e-324",
    "4.9e-324",
    "1e154",
    "1e-160",
    "0",
    "-0",
    "-0.0",
    "0.0",
    "-1",
    "-1e-9",
    "1",
    "2",
    "3",
    "64",
    "65",
    "10000",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "0x10",
    "0o17",
    "0b101",
    "1_000",
    "1e3",
    "\"0.1\"",
    "'0.1'",
    "~",
    "null",
    "true",
    "false",
    "yes",
    "[]",
    "{}",
    "[1, 2]",
    "{ mass: 1 }",
    "!!str 1",
    "!!float 1",
    "!!int 1",
    "!!binary AAAA",
    "!Tag 1",
    "&a 1",
    "*a",
    "? x",
    "|\n  1",
    ">\n  1",
    "0.1 # comment",
    "0.1.2",
    "1e",
    ".",
    "-",
    "+",
    "0x",
    "NaN",
    "inf",
    "infinity",
    "-Infinity",
];

/// Replacements for a key: duplicates of other keys, typos, case changes, special keys.
pub const KEY_SUBSTITUTES: &[&str] = &[
    "name",
    "description",
    "plane",
    "gravity",
    "balance_tolerance",
    "links",
    "passive_joints",
    "mass",
    "inertia",
    "length",
    "com",
    "counterweight",
    "distance",
    "joint",
    "stiffness",
    "damping",
    "lenght",
    "Mass",
    "masses",
    "<<",
    "? mass",
    "\"mass\"",
    "'links'",
    "1",
    "~",
    "[a]",
    "{a: 1}",
    "!!str mass",
    "&k mass",
    "*k",
    "",
];

/// Whole values for a `key: value` line: other types and special strings.
pub const VALUE_SUBSTITUTES: &[&str] = &[
    "horizontal",
    "vertical",
    "Horizontal",
    "diagonal",
    "\"\"",
    "''",
    "self",
    "Self",
    "crate",
    "super",
    "_",
    "r#type",
    "a-",
    "-a",
    "9lives",
    "é",
    "名前",
    "\"a\\u0000b\"",
    "\"line\\nbreak\"",
    "[]",
    "{}",
    "~",
    "[[]]",
    "[{}]",
    "- a",
    "!!seq []",
    "!!map {}",
    "*missing",
    "&x [ *x ]",
    ".nan",
    "1e400",
    "-1",
    "0",
    "true",
];

/// One edit of a text.
#[derive(Clone, Debug)]
pub enum Mutation {
    /// Delete line `i` (mod the number of lines).
    DeleteLine(usize),
    /// Duplicate line `i`.
    DuplicateLine(usize),
    /// Swap two lines.
    SwapLines(usize, usize),
    /// Replace the `i`-th number.
    Number(usize, &'static str),
    /// Replace the `i`-th `key:`.
    Key(usize, &'static str),
    /// Replace the value after the `i`-th `key:`.
    Value(usize, &'static str),
    /// Indent or dedent line `i` by up to 4 spaces.
    Indent(usize, i8),
    /// Insert a text at a byte position (mod the length, on a char boundary).
    Insert(usize, String),
    /// Cut the text at a byte position.
    Truncate(usize),
    /// Repeat line `i` many times.
    Repeat(usize, usize),
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte spans of the numbers in `text` (digits with an optional sign, point and exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_word {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Byte spans of keys (`word:` followed by a space or line end) and of the values after them (to
/// the next `,` `}` or line end).
fn key_value_spans(text: &str) -> Vec<((usize, usize), (usize, usize))> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_alphabetic()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            if i < b.len()
                && b[i] == b':'
                && (i + 1 == b.len() || b[i + 1] == b' ' || b[i + 1] == b'\n')
            {
                let key = (s, i);
                let mut v = i + 1;
                while v < b.len() && b[v] == b' ' {
                    v += 1;
                }
                let mut e = v;
                let mut depth = 0i32;
                while e < b.len() && b[e] != b'\n' && b[e] != b'#' {
                    match b[e] {
                        b'{' | b'[' => depth += 1,
                        b'}' | b']' if depth == 0 => break,
                        b'}' | b']' => depth -= 1,
                        b',' if depth == 0 => break,
                        _ => {}
                    }
                    e += 1;
                }
                while e > v && b[e - 1] == b' ' {
                    e -= 1;
                }
                out.push((key, (v, e)));
            }
        } else {
            i += 1;
        }
    }
    out
}

fn replace_span(text: &str, (s, e): (usize, usize), with: &str) -> String {
    format!("{}{}{}", &text[..s], with, &text[e..])
}

/// Applies one mutation.
pub fn mutate(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.split('\n').collect();
    let n = lines.len().max(1);
    let join = |ls: Vec<String>| ls.join("\n");
    let owned = || lines.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    match m {
        Mutation::DeleteLine(i) => {
            let mut ls = owned();
            if !ls.is_empty() {
                ls.remove(i % n);
            }
            join(ls)
        }
        Mutation::DuplicateLine(i) => {
            let mut ls = owned();
            let l = ls[i % n].clone();
            ls.insert(i % n, l);
            join(ls)
        }
        Mutation::SwapLines(i, j) => {
            let mut ls = owned();
            ls.swap(i % n, j % n);
            join(ls)
        }
        Mutation::Repeat(i, times) => {
            let mut ls = owned();
            let l = ls[i % n].clone();
            for _ in 0..*times {
                ls.insert(i % n, l.clone());
            }
            join(ls)
        }
        Mutation::Indent(i, d) => {
            let mut ls = owned();
            let l = &mut ls[i % n];
            if *d >= 0 {
                *l = format!("{}{l}", " ".repeat(*d as usize));
            } else {
                let strip = l.len() - l.trim_start_matches(' ').len();
                *l = l[strip.min(d.unsigned_abs() as usize)..].to_string();
            }
            join(ls)
        }
        Mutation::Number(i, with) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                text.to_string()
            } else {
                replace_span(text, spans[i % spans.len()], with)
            }
        }
        Mutation::Key(i, with) => {
            let spans = key_value_spans(text);
            if spans.is_empty() {
                text.to_string()
            } else {
                replace_span(text, spans[i % spans.len()].0, with)
            }
        }
        Mutation::Value(i, with) => {
            let spans = key_value_spans(text);
            if spans.is_empty() {
                text.to_string()
            } else {
                replace_span(text, spans[i % spans.len()].1, with)
            }
        }
        Mutation::Insert(at, what) => {
            let at = floor_boundary(
                text,
                if text.is_empty() {
                    0
                } else {
                    at % (text.len() + 1)
                },
            );
            format!("{}{}{}", &text[..at], what, &text[at..])
        }
        Mutation::Truncate(at) => {
            let at = floor_boundary(
                text,
                if text.is_empty() {
                    0
                } else {
                    at % (text.len() + 1)
                },
            );
            text[..at].to_string()
        }
    }
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let idx = 0usize..4096;
    prop_oneof![
        1 => idx.clone().prop_map(Mutation::DeleteLine),
        1 => idx.clone().prop_map(Mutation::DuplicateLine),
        1 => (idx.clone(), idx.clone()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
        3 => (idx.clone(), prop::sample::select(NUMBER_SUBSTITUTES)).prop_map(|(i, s)| Mutation::Number(i, s)),
        2 => (idx.clone(), prop::sample::select(KEY_SUBSTITUTES)).prop_map(|(i, s)| Mutation::Key(i, s)),
        2 => (idx.clone(), prop::sample::select(VALUE_SUBSTITUTES)).prop_map(|(i, s)| Mutation::Value(i, s)),
        1 => (idx.clone(), -4i8..=4).prop_map(|(i, d)| Mutation::Indent(i, d)),
        1 => (idx.clone(), "([\\[\\]{}:,&*!|>'\"#\n\t -]|\\PC){1,4}").prop_map(|(i, s)| Mutation::Insert(i, s)),
        1 => idx.clone().prop_map(Mutation::Truncate),
        1 => (idx, 0usize..80).prop_map(|(i, t)| Mutation::Repeat(i, t)),
    ]
}

/// A valid robot (from robots/ or a random balanced arm) with 1 to 6 mutations.
pub fn mutated_robot() -> BoxedStrategy<String> {
    let seeds: Vec<String> = robots().into_iter().map(|(_, t)| t).collect();
    let base = prop_oneof![
        2 => prop::sample::select(seeds),
        1 => valid_arm().prop_map(|a| a.to_yaml()),
    ];
    (base, proptest::collection::vec(mutation(), 1..7))
        .prop_map(|(text, ms)| ms.iter().fold(text, |t, m| mutate(&t, m)))
        .boxed()
}

// ---------------------------------------------------------------------------------------------
// Generator 3: random valid balanced arms.

/// One link of a generated arm.
#[derive(Clone, Debug)]
pub struct ArmLink {
    /// kg
    pub mass: f64,
    /// kg m^2
    pub inertia: f64,
    /// m
    pub length: f64,
    /// m
    pub com: f64,
    /// (mass, distance)
    pub counterweight: Option<(f64, f64)>,
}

/// A generated arm description.
#[derive(Clone, Debug)]
pub struct Arm {
    /// `name`
    pub name: String,
    /// `description`, as YAML (quoted or a block scalar)
    pub description: Option<String>,
    /// `plane: vertical`
    pub vertical: bool,
    /// `gravity`
    pub gravity: Option<f64>,
    /// `balance_tolerance`
    pub tolerance: Option<f64>,
    /// Links from the base.
    pub links: Vec<ArmLink>,
    /// Passive joints (stiffness, damping), the last ones.
    pub passive: Vec<(f64, f64)>,
    /// Write links in flow style.
    pub flow: bool,
}

/// `x` as YAML that reads back as exactly `x`.
pub fn yaml_f64(x: f64) -> String {
    if x.is_nan() {
        ".nan".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            ".inf".into()
        } else {
            "-.inf".into()
        }
    } else {
        format!("{x:?}")
    }
}

impl Arm {
    /// The YAML text.
    pub fn to_yaml(&self) -> String {
        let mut s = format!("name: {}\n", self.name);
        if let Some(d) = &self.description {
            s += &format!("description: {d}\n");
        }
        s += if self.vertical {
            "plane: vertical\n"
        } else {
            "plane: horizontal\n"
        };
        if let Some(g) = self.gravity {
            s += &format!("gravity: {}\n", yaml_f64(g));
        }
        if let Some(t) = self.tolerance {
            s += &format!("balance_tolerance: {}\n", yaml_f64(t));
        }
        s += "links:\n";
        for l in &self.links {
            let cw = l.counterweight.map(|(m, d)| (yaml_f64(m), yaml_f64(d)));
            if self.flow {
                s += &format!(
                    "  - {{ mass: {}, inertia: {}, length: {}, com: {}",
                    yaml_f64(l.mass),
                    yaml_f64(l.inertia),
                    yaml_f64(l.length),
                    yaml_f64(l.com)
                );
                if let Some((m, d)) = cw {
                    s += &format!(", counterweight: {{ mass: {m}, distance: {d} }}");
                }
                s += " }\n";
            } else {
                s += &format!(
                    "  - mass: {}\n    inertia: {}\n    length: {}\n    com: {}\n",
                    yaml_f64(l.mass),
                    yaml_f64(l.inertia),
                    yaml_f64(l.length),
                    yaml_f64(l.com)
                );
                if let Some((m, d)) = cw {
                    s += &format!("    counterweight:\n      mass: {m}\n      distance: {d}\n");
                }
            }
        }
        s += "passive_joints:\n";
        let first = self.links.len() - self.passive.len() + 1;
        for (i, (k, c)) in self.passive.iter().enumerate() {
            s += &format!(
                "  - {{ joint: {}, stiffness: {}, damping: {} }}\n",
                first + i,
                yaml_f64(*k),
                yaml_f64(*c)
            );
        }
        s
    }

    /// Sets the counterweights of the links that must be balanced (links n-p..n, 1-based, except
    /// link 1) so that their static moments vanish, from the tip inward. `distances` gives the
    /// counterweight distance to use for each link.
    pub fn balance(&mut self, distances: &[f64]) {
        let n = self.links.len();
        let m0 = n - self.passive.len() - 1;
        for k in (0..n).rev() {
            if k < m0 || k == 0 {
                continue;
            }
            let distal: f64 = self.links[k + 1..]
                .iter()
                .map(|l| l.mass + l.counterweight.map_or(0.0, |c| c.0))
                .sum();
            let l = &mut self.links[k];
            let moment = l.mass * l.com + distal * l.length;
            if moment == 0.0 {
                l.counterweight = l.counterweight.map(|(_, d)| (0.0, d));
            } else {
                let d = distances[k % distances.len()];
                l.counterweight = Some((moment / d, d));
            }
        }
        let last = &mut self.links[n - 1];
        if last.inertia == 0.0 && last.com == 0.0 && last.counterweight.is_none_or(|c| c.0 == 0.0) {
            last.inertia = 1.0e-5;
        }
    }
}

/// A `description` value as YAML: free text, including escapes for control and separator
/// characters, comment-like text and block scalars.
pub fn description() -> impl Strategy<Value = String> {
    const PARTS: &[&str] = &[
        "a",
        " ",
        "Z9",
        "\\r",
        "\\n",
        "\\t",
        "\\0",
        "\\u2028",
        "\\u2029",
        "\\x7f",
        "\\e",
        "\\\"",
        "\\\\",
        "*/",
        "/*",
        "//",
        "#",
        "é",
        "\\u00e9",
        "\\U0001F600",
        "}",
        "{",
        "#[doc]",
        "```",
        "\\r\\n",
        "\\u0085",
        "\\ufeff",
    ];
    prop_oneof![
        "[ -~]{0,40}".prop_map(|s| format!("{s:?}")),
        proptest::collection::vec(prop::sample::select(PARTS), 0..12)
            .prop_map(|p| format!("\"{}\"", p.concat())),
        proptest::collection::vec("[ -~]{0,20}", 1..4).prop_map(|ls| format!(
            "|\n{}",
            ls.iter().map(|l| format!("  x{l}\n")).collect::<String>()
        )),
    ]
}

fn arm_link(
    mass: std::ops::Range<f64>,
    len: std::ops::Range<f64>,
) -> impl Strategy<Value = ArmLink> {
    let l = len.clone();
    (
        mass.clone(),
        prop_oneof![1 => Just(0.0), 4 => 0.0f64..1.0e-2],
        l,
        prop_oneof![1 => Just(0.0), 3 => 0.0f64..1.0],
        prop_oneof![2 => Just(None), 1 => (mass, 0.001f64..0.3).prop_map(Some)],
    )
        .prop_map(|(mass, inertia, length, com_frac, counterweight)| ArmLink {
            mass,
            inertia,
            length,
            com: com_frac * length,
            counterweight,
        })
}

/// A random arm of 2..=10 links with 1..=3 passive joints, balanced as the flatness check asks.
pub fn valid_arm() -> BoxedStrategy<Arm> {
    (2usize..=10)
        .prop_flat_map(|n| {
            (
                "[a-z][a-z0-9]{0,6}([_-][a-z0-9]{1,5}){0,2}",
                prop::option::of(description()),
                any::<bool>(),
                prop::option::of(0.5f64..30.0),
                prop::option::of(prop_oneof![Just(1.0e-4), 1.0e-6f64..1.0e-2]),
                proptest::collection::vec(arm_link(1.0e-3..5.0, 0.01..1.0), n),
                (1usize..n.min(4)).prop_flat_map(|p| {
                    proptest::collection::vec(
                        (1.0e-4f64..10.0, prop_oneof![Just(0.0), 0.0f64..1.0e-2]),
                        p,
                    )
                }),
                proptest::collection::vec(0.002f64..0.2, n),
                any::<bool>(),
            )
        })
        .prop_map(
            |(name, description, vertical, gravity, tolerance, links, passive, distances, flow)| {
                let mut arm = Arm {
                    // A valid arm's name is not one the generator rightly rejects (`self`, `box`).
                    name: if flatarm_codegen::model::is_reserved_name(&name) {
                        format!("arm_{name}")
                    } else {
                        name
                    },
                    description,
                    vertical,
                    gravity: if vertical { gravity } else { None },
                    tolerance,
                    links,
                    passive,
                    flow,
                };
                arm.balance(&distances);
                arm
            },
        )
        .boxed()
}

/// Arms of up to `max_links` links (the format allows 64; the long run goes to 66) and up to
/// `max_passive` passive joints, with finite values of any magnitude, balanced when they can be:
/// these must not crash, whether accepted or not. (Many passive joints make the emitted code blow
/// up, see `found::emitted_code_grows_polynomially_with_the_passive_joints`; until that is fixed
/// the runs keep p small so that they can look for other failures.)
pub fn extreme_arm(max_links: usize, max_passive: usize) -> BoxedStrategy<String> {
    let magnitude = prop_oneof![
        1 => Just(0.0),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(5e-324),
        1 => Just(f64::MAX),
        1 => Just(1e154),
        1 => Just(1e-154),
        6 => (-300i32..300, 1.0f64..10.0).prop_map(|(e, m)| m * 10f64.powi(e)),
        6 => (-3i32..3, 1.0f64..10.0).prop_map(|(e, m)| m * 10f64.powi(e)),
    ];
    (2usize..=max_links)
        .prop_flat_map(move |n| {
            (
                proptest::collection::vec(
                    (
                        magnitude.clone(),
                        magnitude.clone(),
                        magnitude.clone(),
                        magnitude.clone(),
                        prop::option::of((magnitude.clone(), magnitude.clone())),
                    ),
                    n,
                ),
                (1usize..n.min(max_passive + 1)).prop_flat_map({
                    let magnitude = magnitude.clone();
                    move |p| proptest::collection::vec((magnitude.clone(), magnitude.clone()), p)
                }),
                proptest::collection::vec(magnitude.clone(), n),
                any::<bool>(),
                prop::option::of(magnitude.clone()),
                prop::option::of(magnitude.clone()),
                any::<bool>(),
            )
        })
        .prop_map(
            |(links, passive, distances, vertical, gravity, tolerance, balance)| {
                let mut arm = Arm {
                    name: "extreme".into(),
                    description: None,
                    vertical,
                    gravity: if vertical { gravity } else { None },
                    tolerance,
                    links: links
                        .into_iter()
                        .map(|(mass, inertia, length, com, counterweight)| ArmLink {
                            mass,
                            inertia,
                            length,
                            com,
                            counterweight,
                        })
                        .collect(),
                    passive,
                    flow: true,
                };
                if balance {
                    let ds: Vec<f64> = distances
                        .into_iter()
                        .map(|d| if d > 0.0 { d } else { 1.0 })
                        .collect();
                    arm.balance(&ds);
                }
                arm.to_yaml()
            },
        )
        .boxed()
}

// ---------------------------------------------------------------------------------------------
// Generator 4: structural attacks.

/// `depth` nested flow sequences, as the value of `links` or as the whole document.
pub fn deep_nesting(depth: usize, open: &str, close: &str, as_links: bool) -> String {
    let nest = format!("{}{}", open.repeat(depth), close.repeat(depth));
    if as_links {
        format!("name: deep\nplane: horizontal\nlinks: {nest}\npassive_joints: []\n")
    } else {
        nest
    }
}

/// Deep block nesting (`- - - - ...` or indented maps).
pub fn deep_block(depth: usize, maps: bool) -> String {
    let mut s = String::from("links:\n");
    for i in 0..depth {
        s += &" ".repeat(i + 2);
        s += if maps { "a:\n" } else { "-\n" };
    }
    s
}

/// A "billion laughs" document: `levels` anchors, each aliasing the previous `fanout` times.
pub fn billion_laughs(levels: usize, fanout: usize, place: usize) -> String {
    let mut s = String::from("a0: &a0 [lol]\n");
    for i in 1..=levels {
        let refs: Vec<String> = (0..fanout).map(|_| format!("*a{}", i - 1)).collect();
        s += &format!("a{i}: &a{i} [{}]\n", refs.join(", "));
    }
    match place % 3 {
        0 => {
            s + &format!(
                "name: laughs\nplane: horizontal\nlinks: *a{levels}\npassive_joints: *a{levels}\n"
            )
        }
        1 => s + &format!("links: *a{levels}\n"),
        _ => s,
    }
}

/// Anchors and aliases used as intended (link templates, merge keys).
pub fn anchored_robot(copies: usize, merge: bool) -> String {
    let mut s = String::from(
        "name: anchored\nplane: horizontal\nlinks:\n  - &l { mass: 0.1, inertia: 1.0e-4, length: 0.1, com: 0.05 }\n",
    );
    for _ in 1..copies.saturating_sub(1) {
        if merge {
            s += "  - { <<: *l, com: 0.04 }\n";
        } else {
            s += "  - *l\n";
        }
    }
    s += "  - &tip { mass: 0.01, inertia: 1.0e-5, length: 0.05, com: 0.0 }\n";
    s += "passive_joints:\n  - &pj { joint: 2, stiffness: 1.0e-2, damping: 0.0 }\n";
    s
}

/// A robot with `n` links (each a copy of a balanced-looking line) and `p` passive joints.
pub fn many_links(n: usize, p: usize) -> String {
    let mut s = String::from("name: many\nplane: horizontal\nlinks:\n");
    for _ in 0..n {
        s += "  - { mass: 0.1, inertia: 1.0e-4, length: 0.1, com: 0.05 }\n";
    }
    s += "passive_joints:\n";
    for j in 0..p {
        s += &format!(
            "  - {{ joint: {}, stiffness: 1.0e-2, damping: 1.0e-5 }}\n",
            n.saturating_sub(p) + j + 1
        );
    }
    s
}

/// Structural attacks, as a strategy; flow collections nest up to `max_depth` levels (parsing
/// them takes time quadratic in the depth, see `found::deep_flow_nesting_is_rejected_quickly`).
pub fn structural(max_depth: usize) -> BoxedStrategy<String> {
    prop_oneof![
        (
            1usize..max_depth,
            prop::sample::select(vec![("[", "]"), ("{a: ", "}"), ("[{", "}]"), ("[", "")]),
            any::<bool>()
        )
            .prop_map(|(d, (o, c), l)| deep_nesting(d, o, c, l)),
        (1usize..400, any::<bool>()).prop_map(|(d, m)| deep_block(d, m)),
        (1usize..12, 1usize..12, 0usize..3).prop_map(|(l, f, p)| billion_laughs(l, f, p)),
        (2usize..80, any::<bool>()).prop_map(|(c, m)| anchored_robot(c, m)),
        (
            prop_oneof![8 => 0usize..70, 1 => 60usize..10_001],
            0usize..70
        )
            .prop_map(|(n, p)| many_links(n, p)),
    ]
    .boxed()
}

/// A balanced arm of `n` links with `p` passive joints and ordinary values (every proximal link
/// unbalanced, so the mass matrix is as full as it can be).
pub fn big_arm(n: usize, p: usize) -> String {
    let links = (0..n)
        .map(|k| ArmLink {
            mass: 0.05 + 0.001 * k as f64,
            inertia: 1.0e-4,
            length: 0.1 + 0.002 * k as f64,
            com: 0.04,
            counterweight: None,
        })
        .collect();
    let mut arm = Arm {
        name: format!("big_{n}_{p}"),
        description: None,
        vertical: true,
        gravity: None,
        tolerance: None,
        links,
        passive: vec![(0.01, 1.0e-4); p],
        flow: true,
    };
    arm.balance(&[0.02, 0.03, 0.05]);
    arm.to_yaml()
}

/// The structural attacks the brief names, at their full size.
pub fn named_attacks() -> Vec<(String, String)> {
    vec![
        (
            "nested_sequences_10000".into(),
            deep_nesting(10_000, "[", "]", false),
        ),
        (
            "nested_links_10000".into(),
            deep_nesting(10_000, "[", "]", true),
        ),
        (
            "nested_maps_10000".into(),
            deep_nesting(10_000, "{a: ", "}", true),
        ),
        (
            "unclosed_10000".into(),
            deep_nesting(10_000, "[", "", false),
        ),
        ("block_nesting_2000".into(), deep_block(2_000, false)),
        ("billion_laughs".into(), billion_laughs(9, 10, 0)),
        ("billion_laughs_top".into(), billion_laughs(9, 10, 2)),
        ("links_10000".into(), many_links(10_000, 1)),
        ("links_64_p1".into(), many_links(64, 1)),
        ("links_64_p63".into(), many_links(64, 63)),
        ("links_65".into(), many_links(65, 1)),
        ("passive_10000".into(), many_links(3, 10_000)),
    ]
}

/// The most links the short run's extreme arms have: the generator's cost grows fast with the
/// size of the arm (see `found::emitted_code_grows_polynomially_with_the_passive_joints`), and
/// the short run must stay short; the long run goes to the format's limit and past it.
pub const SHORT_MAX_LINKS: usize = 8;

/// The largest arms the format allows, balanced: too slow for the short run (seconds each, and
/// with many passive joints far more; see the `found` tests).
pub fn large_arms() -> Vec<(String, String)> {
    vec![
        ("balanced_16_p1".into(), big_arm(16, 1)),
        ("balanced_32_p1".into(), big_arm(32, 1)),
        ("balanced_64_p1".into(), big_arm(64, 1)),
        ("balanced_10_p8".into(), big_arm(10, 8)),
        ("balanced_64_p63".into(), big_arm(64, 63)),
    ]
}

/// The deepest flow nesting of the short run's structural attacks (the named attacks go to
/// 10,000 levels, the long run to 20,000).
pub const SHORT_MAX_DEPTH: usize = 2_000;

/// The runner configuration for a short deterministic run.
pub fn short_config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6_f1a7_a12e),
        max_shrink_iters: 400,
        max_shrink_time: 20_000,
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------------------------
// The short run.

#[cfg(test)]
mod short_run {
    use super::*;

    proptest! {
        #![proptest_config(short_config(300))]

        #[test]
        fn arbitrary_text_never_hurts(text in arbitrary_text()) {
            exercise(&text);
        }

        #[test]
        fn mutated_robots_never_hurt(text in mutated_robot()) {
            exercise(&text);
        }

        #[test]
        fn structural_attacks_never_hurt(text in structural(SHORT_MAX_DEPTH)) {
            exercise(&text);
        }
    }

    proptest! {
        #![proptest_config(short_config(150))]

        #[test]
        fn valid_balanced_arms_derive_and_emit(arm in valid_arm()) {
            exercise_valid(&arm.to_yaml());
        }

        #[test]
        fn extreme_arms_never_hurt(text in extreme_arm(SHORT_MAX_LINKS, 4)) {
            exercise(&text);
        }
    }

    /// `PROBE_FILE=path cargo test --test fuzz inspect -- --nocapture` shows what the generator
    /// does with each input in a file (inputs separated by lines `===`); without it, nothing.
    #[test]
    fn inspect() {
        for text in std::env::var("PROBE_FILE")
            .ok()
            .and_then(|f| std::fs::read_to_string(f).ok())
            .unwrap_or_default()
            .split("\n===\n")
            .filter(|t| !t.is_empty())
        {
            match flatarm_codegen::from_yaml(text, FILE) {
                Ok(m) => {
                    eprintln!(
                        "accepted: w = {:?}, tail = {:?}",
                        m.natural_frequency, m.tail_inertias
                    );
                    for s in m.graph.symbols() {
                        if !s.value.is_finite() {
                            eprintln!("  non-finite symbol {} = {}", s.name, s.value);
                        }
                    }
                    eprintln!(
                        "  S = {:?}",
                        m.props.iter().map(|p| p.static_moment).collect::<Vec<_>>()
                    );
                }
                Err(e) => eprintln!("rejected: {e}"),
            }
            eprintln!("exercise: {:?}", try_exercise(text));
        }
    }

    #[test]
    fn the_robots_are_accepted() {
        for (name, text) in robots() {
            assert_eq!(exercise(&text), Outcome::Accepted, "{name}");
        }
    }

    #[test]
    fn the_named_attacks_never_hurt() {
        for (name, text) in named_attacks() {
            if let Err(e) = try_exercise(&text) {
                panic!("{name}: {e}");
            }
        }
    }

    /// Every corpus file, replayed; `ok_*` files must be accepted. All failures are listed.
    #[test]
    fn the_corpus_replays() {
        let corpus = corpus();
        assert!(
            !corpus.is_empty() && corpus.len() < 30,
            "tests/fuzz_corpus holds {} files",
            corpus.len()
        );
        let mut failures = Vec::new();
        for (name, text) in &corpus {
            match try_exercise(text) {
                Ok((Outcome::Rejected, _)) if name.starts_with("ok_") => failures.push(format!(
                    "{name}: rejected: {}",
                    flatarm_codegen::from_yaml(text, FILE)
                        .err()
                        .map(|e| e.to_string())
                        .unwrap_or_default()
                )),
                Ok(_) => {}
                Err(e) => failures.push(format!("{name}: {e}")),
            }
        }
        assert!(
            failures.is_empty(),
            "{} of {} corpus files fail:\n{}",
            failures.len(),
            corpus.len(),
            failures.join("\n")
        );
    }
}

/// What the fuzzer found, as minimal inputs (the corpus keeps them as `crash_*.yaml`). Each test
/// fails until the generator is fixed; the message says what and where.
#[cfg(test)]
mod found {
    use super::*;

    /// A horizontal 2-DOF arm with the given links (flow mappings) and one passive joint.
    fn two_dof(head: &str, link1: &str, link2: &str) -> String {
        format!(
            "name: found\n{head}links:\n  - {{ {link1} }}\n  - {{ {link2} }}\npassive_joints:\n  - {{ joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }}\n"
        )
    }

    const LINK1: &str = "mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2";
    const LINK2: &str = "mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0";
    const HORIZONTAL: &str = "plane: horizontal\n";

    fn rules_hold(text: &str) {
        if let Err(e) = try_exercise(text) {
            panic!("{e}\ninput:\n{text}");
        }
    }

    /// `I*_1 - I*_2` cancels to 0 when `J_2` dwarfs `J_1`, so NATURAL_FREQUENCY is +inf and
    /// `emit::float_lit` panics in `proc_macro2::Literal::f64_unsuffixed` (it asserts a finite
    /// value). A finite, positive inertia of 1e13 kg m^2 is enough.
    #[test]
    fn a_huge_last_link_inertia_does_not_panic() {
        rules_hold(&two_dof(
            HORIZONTAL,
            LINK1,
            "mass: 1.74e-2, inertia: 1.0e13, length: 0.08, com: 0.0",
        ));
    }

    /// The same through underflow: with tiny values `J_1` is exactly 0.
    #[test]
    fn tiny_values_do_not_panic() {
        rules_hold(&two_dof(
            HORIZONTAL,
            "mass: 2.2250738585072014e-308, inertia: 0.0, length: 2.2250738585072014e-308, com: 1e-154",
            "mass: 2.2250738585072014e-308, inertia: 2.2250738585072014e-308, length: 2.2250738585072014e-308, com: 0.0",
        ));
    }

    /// Link 1 need not be balanced, so nothing bounds its static moment and inertia: `com: 1e200`
    /// overflows `J_1 = m a_G^2 + ...` to +inf, which panics in `emit::float_lit`.
    #[test]
    fn an_overflowing_link_1_inertia_does_not_panic() {
        rules_hold(&two_dof(
            HORIZONTAL,
            "mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 1e200",
            LINK2,
        ));
    }

    /// With `S_1` = +inf in a horizontal plane, `g S_1 = 0 * inf` is NaN, and `derive` keeps it
    /// (its `v == 0.0` test is false for NaN): a gravity symbol `G_S_1 = NaN` in a plane without
    /// gravity, then the panic in `emit::float_lit`.
    #[test]
    fn an_overflowing_link_1_static_moment_does_not_panic() {
        rules_hold(&two_dof(
            HORIZONTAL,
            "mass: 1e200, inertia: 4.5e-5, length: 1e200, com: 1e200",
            LINK2,
        ));
    }

    /// `gravity: 1.0e308` is finite and > 0, but `g S_1` overflows to +inf (`G_S_1`).
    #[test]
    fn a_huge_gravity_does_not_panic() {
        rules_hold(&two_dof(
            "plane: vertical\ngravity: 1.0e308\n",
            "mass: 10.0, inertia: 0.0, length: 1.0, com: 1.0",
            "mass: 1.0, inertia: 1.0, length: 1.0, com: 0.0",
        ));
    }

    /// `name: self` passed the name check, and `type_name` made it `Self`, a keyword: the emitted
    /// `pub struct Self;` did not parse (the macro failed with rustc's "expected identifier, found
    /// keyword `Self`"). Now rejected by the name check; kept as a regression test.
    #[test]
    fn name_self_is_rejected_or_emits_code_that_parses() {
        rules_hold(&two_dof(HORIZONTAL, LINK1, LINK2).replace("name: found", "name: self"));
    }

    /// A carriage return in `description` is copied into a `///` comment by prettyplease, and a
    /// bare CR is not allowed in a doc comment: the file `generate_file` writes does not parse
    /// (the proc macro is fine: there the doc is a string literal).
    #[test]
    fn a_carriage_return_in_the_description_reads_back() {
        rules_hold(&two_dof(
            &format!("description: \"a\\rb\"\n{HORIZONTAL}"),
            LINK1,
            LINK2,
        ));
    }

    /// The parser's message quotes the bad value with its line break, so the diagnostic shows as
    /// two lines, and `flat_robot!` turns the second into a compile error without the file name.
    #[test]
    fn a_line_break_in_an_unknown_variant_stays_on_one_line() {
        rules_hold(&two_dof("plane: \"horizontal\\nplane\"\n", LINK1, LINK2));
    }

    /// The same from an everyday mistake: the `links:` line forgotten before a blank line. The
    /// list folds into `plane`'s plain scalar (`horizontal\n- { mass`), and the message quotes it
    /// over two lines, the second of them empty.
    #[test]
    fn a_forgotten_links_key_stays_on_one_line() {
        rules_hold(&two_dof(HORIZONTAL, LINK1, LINK2).replace("links:\n", "\n"));
    }

    /// The same for an unknown field whose name holds a line break.
    #[test]
    fn a_line_break_in_an_unknown_field_stays_on_one_line() {
        rules_hold(&format!(
            "{}\"x\\ny\": 1\n",
            two_dof(HORIZONTAL, LINK1, LINK2)
        ));
    }

    /// Flow collections nested in a block mapping take the YAML parser (yaml_serde / libyaml-rs,
    /// inside `model::parse`) time that grows faster than quadratically with the depth, long before
    /// serde's recursion limit (128 levels) rejects them. Measured for `links: [{[{...}]}]` in the
    /// test profile: 5,000 levels (20 kB) 0.2 s, 10,000 1.0 s, 20,000 4.3 s, 40,000 (160 kB) 27 s;
    /// `{a: {a: ...` unclosed, 40,000 levels: 5.8 s. A megabyte of brackets hangs the build. Nothing
    /// deeper than the recursion limit can be valid, so it can be rejected before parsing.
    #[test]
    fn deep_flow_nesting_is_rejected_quickly() {
        let text = format!(
            "name: deep\nplane: horizontal\nlinks: {}{}\npassive_joints: []\n",
            "[{".repeat(20_000),
            "}]".repeat(20_000)
        );
        match try_exercise(&text) {
            Ok((Outcome::Rejected, cost)) => assert!(
                cost.time < Duration::from_secs(1),
                "20,000 levels of `[{{` (80 kB) took {:.1} s to reject",
                cost.time.as_secs_f64()
            ),
            other => panic!("{other:?}"),
        }
    }

    /// The emitted code grows exponentially with the number of passive joints p: the tail's
    /// coefficients are constant expressions, and `emit::body` never binds a constant node
    /// (`if g.is_constant(id) ... continue`), so their shared subexpressions are printed again at
    /// every use. Measured (n = p + 2): p = 4: 87 kB of tokens, p = 6: 0.64 MB, p = 8: 5.2 MB,
    /// p = 10: 42 MB (9 s to emit in a debug build), and p = 63 (allowed: up to 64 links) runs out
    /// of memory. This asserts at most cubic growth from p = 4 to p = 8.
    #[test]
    fn emitted_code_grows_polynomially_with_the_passive_joints() {
        let size = |p: usize| {
            let model =
                flatarm_codegen::from_yaml(&big_arm(p + 2, p), FILE).expect("a balanced arm");
            flatarm_codegen::generate(&model).to_string().len()
        };
        let (small, large) = (size(4), size(8));
        assert!(
            large < 8 * small,
            "p = 4: {small} bytes of tokens, p = 8: {large} bytes ({:.0} x for twice the passive joints)",
            large as f64 / small as f64
        );
    }

    /// The largest arm the format allows, with one passive joint: seconds and hundreds of MiB in
    /// a debug build, where the proc macro runs (the check is ignored by default: it is slow).
    #[test]
    #[ignore = "slow: run with --ignored"]
    fn the_largest_arms_stay_within_budget() {
        for (name, text) in large_arms() {
            match try_exercise(&text) {
                Ok((_, cost)) => eprintln!(
                    "{name}: {:.1} s, {} MiB",
                    cost.time.as_secs_f64(),
                    cost.peak >> 20
                ),
                Err(e) => panic!("{name}: {e}"),
            }
        }
    }
}
