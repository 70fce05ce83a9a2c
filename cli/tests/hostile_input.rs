//! The hostile-input suite: 120 bad inputs, run as a user runs the binary, across every command
//! and every input file type (robot YAML, motion file, torque profile, servo references, decay).
//! Each case asserts its exit code (1: refused by flatarm, 2: by the argument parser), that it did
//! not panic or abort, that the message names the field, flag or file at fault, and that nothing
//! non-finite reached standard output. The files are made here from the shipped robots.

use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod support;
use support::workspace;

/// `(command line with {d} for the scratch folder, exit code, what the message must name)`.
const CASES: &[(&str, i32, &str)] = &[
    (
        "check robots/none.yaml",
        1,
        "robots/none.yaml: cannot read the robot",
    ),
    (
        "check /dev/null",
        1,
        "/dev/null: the file is empty: a robot ne",
    ),
    ("check {d}/bad_mass.yaml", 1, "links[0].mass"),
    ("check {d}/bad_plane.yaml", 1, "plane"),
    ("check {d}/bad_joint.yaml", 1, "passive_joints"),
    ("check {d}/unbalanced.yaml", 1, "links[1]"),
    (
        "check {d}/unknown_key.yaml",
        1,
        "{d}/unknown_key.yaml:43:1: unknown field",
    ),
    ("check {d}/one_link.yaml", 1, "links"),
    ("check {d}/no_passive.yaml", 1, "passive_joints"),
    ("check {d}/neg_k.yaml", 1, "passive_joints[0].stiffness"),
    ("check {d}/nan_c.yaml", 1, "passive_joints[0].damping"),
    ("check {d}/huge_grav.yaml", 1, "gravity"),
    ("check {d}/k_unc.yaml", 1, "uncertainty.stiffness"),
    ("check {d}/settle0.yaml", 1, "settle.residual"),
    (
        "check {d}/maxdef0.yaml",
        1,
        "passive_joints[0].max_deflection",
    ),
    ("check {d}/robust9.yaml", 1, "robust_orders[0]"),
    ("check {d}/motors_neg.yaml", 1, "motors[0].max_torque"),
    (
        "check {d}/tabs.yaml",
        1,
        "{d}/tabs.yaml:2:1: found a tab character",
    ),
    ("check {d}/name_bad.yaml", 1, "name"),
    (
        "plan robots/2dof.yaml --from 0 --to 180,0 --time 0.6 --csv {d}/o.csv",
        1,
        "--from",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0,0 --time 0.6 --csv {d}/o.csv",
        1,
        "--to",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0 --csv {d}/o.csv",
        1,
        "motion time t_f = 0 s is not valid: it m",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time -1 --csv {d}/o.csv",
        1,
        "motion time t_f = -1 s is not valid: it",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time nan --csv {d}/o.csv",
        1,
        "motion time t_f = NaN s is not valid: it",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time inf --csv {d}/o.csv",
        1,
        "motion time t_f = inf s is not valid: it",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 1e9 --csv {d}/o.csv",
        1,
        "motion time t_f = 1e9 s is too long: fla",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time fast --csv {d}/o.csv",
        2,
        "--time",
    ),
    (
        "plan robots/2dof.yaml --from a,0 --to 180,0 --time 0.6 --csv {d}/o.csv",
        2,
        "--from",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,5 --time 0.6 --csv {d}/o.csv",
        1,
        "--to",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --degree 8 --csv {d}/o.csv",
        1,
        "degree 8 of the y1 polynomial is not val",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --degree 7 --csv {d}/o.csv",
        1,
        "the planned polynomial has degree 7, too",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --degree 99 --csv {d}/o.csv",
        1,
        "degree 99 of the y1 polynomial is not va",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --rate 0 --csv {d}/o.csv",
        1,
        "sampling rate 0 Hz is not valid: it must",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --rate -5 --csv {d}/o.csv",
        1,
        "sampling rate -5 Hz is not valid: it mus",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --rate 1e12 --csv {d}/o.csv",
        1,
        "sampling would produce 6.000e11 samples,",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --law warp --csv {d}/o.csv",
        2,
        "--law",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --law order:x --csv {d}/o.csv",
        2,
        "--law",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --law order:9 --csv {d}/o.csv",
        2,
        "--law",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --law robust:0 --csv {d}/o.csv",
        2,
        "--law",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --robust 0 --csv {d}/o.csv",
        1,
        "the robustness order R must be at least",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --robust 9 --csv {d}/o.csv",
        1,
        "robustness order 9 is too high: at most",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --law first-order --robust 2 --csv {d}/o.csv",
        1,
        "--robust",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --mode sideways --csv {d}/o.csv",
        2,
        "--mode",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --max-torque 0 --csv {d}/o.csv",
        1,
        "--max-torque",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --max-torque -1 --csv {d}/o.csv",
        1,
        "--max-torque",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --max-torque 1,2 --csv {d}/o.csv",
        1,
        "--max-torque",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --max-speed nan --csv {d}/o.csv",
        1,
        "--max-speed",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via 90@0.3 --csv {d}/o.csv",
        1,
        "via point 1 has 1 angles: give 2, in deg",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via 90,0@0.9 --csv {d}/o.csv",
        1,
        "via point 1: time 0.9 s must lie after 0",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via 90,0 --csv {d}/o.csv",
        2,
        "--via",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via 90,0@x --csv {d}/o.csv",
        2,
        "--via",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via 90,5@0.3 --csv {d}/o.csv",
        1,
        "via point 1: passive joint 2 is 5 deg; g",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time min --via 90,0@0.3 --csv {d}/o.csv",
        1,
        "--time",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --via-kind zigzag --csv {d}/o.csv",
        2,
        "--via-kind",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --csv robots/2dof.yaml",
        1,
        "--csv",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --csv {d}/o.csv --references {d}/o.csv",
        1,
        "--csv",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --csv {d}/nodir/o.csv",
        1,
        "cannot write {d}/nodir/o.csv: No such fi",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --csv {d}",
        1,
        "cannot write {d}: it is a folder (the fi",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --k-error 10% --csv {d}/o.csv",
        1,
        "--time",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time best --law first-order --csv {d}/o.csv",
        1,
        "--time",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time best --k-error 150% --csv {d}/o.csv",
        1,
        "--k-error",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time best --residual 0 --csv {d}/o.csv",
        1,
        "--residual",
    ),
    (
        "plan robots/2dof.yaml --from 0,0 --to 180,0 --time best --residual 1 --tip 1 --csv {d}/o.csv",
        2,
        "--residual",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/none.yaml --csv {d}/o.csv",
        1,
        "cannot read {d}/none.yaml: No such file",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/m_bad.yaml --csv {d}/o.csv",
        1,
        "{d}/m_bad.yaml: to: invalid type: intege",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/m_unknown.yaml --csv {d}/o.csv",
        1,
        "{d}/m_unknown.yaml: unknown field `tim`,",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/m_short.yaml --csv {d}/o.csv",
        1,
        "--from needs 2 joint angles in degrees f",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/m_kind.yaml --csv {d}/o.csv",
        1,
        "kind",
    ),
    (
        "plan robots/2dof.yaml --motion /dev/zero --csv {d}/o.csv",
        1,
        "/dev/zero:1: a line longer than 1 MiB, t",
    ),
    (
        "plan robots/2dof.yaml --motion {d}/m_ok.yaml --from 0,0 --csv {d}/o.csv",
        2,
        "--motion",
    ),
    (
        "plan {d}/bad_mass.yaml --from 0,0 --to 180,0 --time 0.6 --csv {d}/o.csv",
        1,
        "links[0].mass",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --window 0",
        1,
        "the watch window after t_f must be > 0 s",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --window -1",
        1,
        "the watch window after t_f must be > 0 s",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --window 1e9",
        1,
        "simulation",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --band -1",
        1,
        "the settling band must be > 0 mm (got -1",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo 1",
        1,
        "--servo",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo -1,2",
        1,
        "servo gain KP of motor joint 1 is -1: ga",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo a,b",
        2,
        "--servo",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --kp 1",
        2,
        "the following required arguments were no",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo 1,2 --kp 1 --kd 1",
        2,
        "--servo",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/none.csv",
        1,
        "cannot read {d}/none.csv: No such file o",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_header.csv",
        1,
        "{d}/p_header.csv:1: the header must be `",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_text.csv",
        1,
        "{d}/p_text.csv:2: every value must be a",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_nonuniform.csv",
        1,
        "{d}/p_nonuniform.csv:4: the time step mu",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_nan.csv",
        1,
        "{d}/p_nan.csv:3: every value must be a f",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_cols.csv",
        1,
        "{d}/p_cols.csv:1: the header must be `t,",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_empty.csv",
        1,
        "{d}/p_empty.csv:1: the header must be `t",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile /dev/zero",
        1,
        "/dev/zero:1: a line longer than 1 MiB, t",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile /dev/urandom",
        1,
        // Which line is the first that is not UTF-8 is up to the random bytes.
        "/dev/urandom: && : not UTF-8 text",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --profile {d}/p_ok.csv --mode position",
        1,
        "--profile",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time min --profile {d}/p_ok.csv",
        1,
        "--time",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --references {d}/r_ok.csv",
        1,
        "--references",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo 1,0.1 --references {d}/r_zero_qdd.csv",
        1,
        "{d}/r_zero_qdd.csv: the reference's qdd",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo 1,0.1 --references {d}/r_header.csv",
        1,
        "{d}/r_header.csv:1: the header must be `",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --mode position --references {d}/r_zero_qdd.csv",
        1,
        "{d}/r_zero_qdd.csv: the reference's qdd",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --servo 1,0.1 --references {d}/r_far.csv",
        1,
        "{d}/r_far.csv: the reference's angle 1e5",
    ),
    (
        "simulate robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --hold",
        1,
        "--hold",
    ),
    ("report robots/2dof.yaml --out {d}/o.csv", 1, "--out"),
    (
        "report robots/2dof.yaml --from 0,0 --to 180,0 --time 0 --out {d}/rep",
        1,
        "motion time t_f = 0 s is not valid: it m",
    ),
    (
        "report robots/2dof.yaml --from 0,0 --to 1e9,0 --time 0.6 --out {d}/rep",
        1,
        "--to",
    ),
    ("report {d}/unbalanced.yaml --out {d}/rep", 1, "links[1]"),
    (
        "compare robots/2dof.yaml --from 0,5 --to 180,0 --time 1.2 --out {d}/cmp",
        1,
        "--from: passive joint 2 is 5 deg; give it as 0",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 1.2 --via 90,0@0.5 --out {d}/cmp",
        1,
        "compare runs one rest-to-rest motion",
    ),
    (
        "compare robots/2dof.yaml --to 180,0 --time 1.2 --out {d}/cmp",
        1,
        "give --from",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --span 0 --out {d}/cmp",
        1,
        "--span",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --span 1.5 --out {d}/cmp",
        1,
        "--span",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --points 4 --out {d}/cmp",
        1,
        "--points",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --points 1 --out {d}/cmp",
        1,
        "--points",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time min --out {d}/cmp",
        1,
        "compare runs every method in one time: g",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.001 --out {d}/cmp",
        1,
        "--time",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --rigid-degree 4 --out {d}/cmp",
        1,
        "degree 4 of the trajectory polynomial is",
    ),
    (
        "compare robots/2dof.yaml --from 0 --to 180,0 --time 0.6 --out {d}/cmp",
        1,
        "--from",
    ),
    (
        "compare robots/2dof.yaml --from 0,0 --to 180,0 --time 0.6 --out {d}/o.csv",
        1,
        "--out",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/none.csv",
        1,
        "cannot read {d}/none.csv: No such file o",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_header.csv",
        1,
        "{d}/d_header.csv: the header is `time,an",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_short.csv",
        1,
        "20 samples: a decay needs at least 50 (a",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_flat.csv",
        1,
        "the record shows 0.0 periods of oscillat",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_nonuniform.csv",
        1,
        "the samples are not uniform in time: ste",
    ),
    (
        "identify robots/2dof.yaml --decay /dev/zero",
        1,
        "/dev/zero:1: a line longer than 1 MiB, t",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_ok.csv --joint 1",
        1,
        "joint 1 is not a passive joint of paper_",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_ok.csv --joint 9",
        1,
        "joint 9 is not a passive joint of paper_",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_ok.csv --force",
        2,
        "the following required arguments were no",
    ),
    (
        "identify robots/2dof.yaml --decay {d}/d_noise.csv",
        1,
        "the decay in {d}/d_noise.csv cannot supp",
    ),
    (
        "frobnicate robots/2dof.yaml",
        2,
        "unrecognized subcommand 'frobnicate'",
    ),
    ("plan", 2, "the following required arguments were no"),
];

/// A small seeded generator (xorshift64*) and Gaussian noise by Box-Muller.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.unit().max(1e-300), self.unit());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// A CSV of `rows` rows made by `row(i)`, under `header`.
fn csv(header: &str, rows: usize, row: impl Fn(usize) -> String) -> String {
    let mut s = format!("{header}\n");
    for i in 0..rows {
        s += &row(i);
        s.push('\n');
    }
    s
}

/// Every input file the cases name, in `dir`.
fn make_files(dir: &Path) {
    let base = fs::read_to_string(workspace().join("robots/2dof.yaml")).unwrap();
    let w = |name: &str, text: String| fs::write(dir.join(name), text).unwrap();
    let edit = |from: &str, to: &str| {
        assert!(base.contains(from), "{from}");
        base.replacen(from, to, 1)
    };
    w("bad_mass.yaml", edit("mass: 2.55e-2", "mass: -2.55e-2"));
    w(
        "bad_plane.yaml",
        edit("plane: horizontal", "plane: diagonal"),
    );
    w("bad_joint.yaml", edit("joint: 2", "joint: 7"));
    w("unbalanced.yaml", edit("com: 0.0 ", "com: 0.02 "));
    w("unknown_key.yaml", format!("{base}\ncolour: red\n"));
    w(
        "one_link.yaml",
        "name: one\nplane: horizontal\nlinks:\n  - { mass: 1, inertia: 1, length: 1, com: 0 }\n\
         passive_joints:\n  - { joint: 1, stiffness: 1, damping: 0 }\n"
            .into(),
    );
    let start = base.find("passive_joints:").unwrap();
    let end = start + base[start..].find("\nmotors").unwrap();
    w(
        "no_passive.yaml",
        format!("{}passive_joints: []{}", &base[..start], &base[end..]),
    );
    w(
        "neg_k.yaml",
        edit("stiffness: 2.6e-3", "stiffness: -2.6e-3"),
    );
    w("nan_c.yaml", edit("damping: 1.87e-5", "damping: .nan"));
    w(
        "huge_grav.yaml",
        edit("plane: horizontal", "plane: vertical\ngravity: 1e9"),
    );
    w("k_unc.yaml", edit("stiffness: 0.10", "stiffness: 1.0"));
    w("settle0.yaml", edit("residual: 0.1", "residual: 0"));
    w(
        "maxdef0.yaml",
        edit("max_deflection: 90", "max_deflection: 0"),
    );
    w(
        "robust9.yaml",
        edit("robust_orders: [2, 3]", "robust_orders: [9]"),
    );
    w(
        "motors_neg.yaml",
        edit("max_torque: 0.15", "max_torque: -0.15"),
    );
    w("tabs.yaml", "name: x\n\tplane: horizontal\n".into());
    w(
        "name_bad.yaml",
        edit("name: paper_2dof", "name: \"9 lives\""),
    );
    w("m_bad.yaml", "from: [0, 0]\nto: 180\ntime: 0.6\n".into());
    w(
        "m_unknown.yaml",
        "from: [0, 0]\nto: [180, 0]\ntim: 0.6\n".into(),
    );
    w(
        "m_short.yaml",
        "from: [0]\nto: [180, 0]\ntime: 0.6\n".into(),
    );
    w(
        "m_kind.yaml",
        "from: [0, 0]\nto: [180, 0]\ntime: 0.6\nkind: zigzag\n".into(),
    );
    w(
        "m_ok.yaml",
        "from: [0, 0]\nto: [180, 0]\ntime: 0.6\n".into(),
    );
    // An existing file where a folder is expected.
    w("o.csv", "t,tau_1\n0,0\n".into());
    w("p_header.csv", "time,torque\n0,0\n0.1,0\n".into());
    w("p_text.csv", "t,tau_1\n0,abc\n0.1,0\n".into());
    w(
        "p_nonuniform.csv",
        "t,tau_1\n0,0\n0.1,0\n0.3,0\n0.4,0\n".into(),
    );
    w("p_nan.csv", "t,tau_1\n0,0\n0.1,NaN\n0.2,0\n".into());
    w("p_cols.csv", "t,tau_1,tau_2\n0,0,0\n0.1,0,0\n".into());
    w("p_empty.csv", String::new());
    w(
        "p_ok.csv",
        csv("t,tau_1", 61, |i| format!("{},0", i as f64 / 100.0)),
    );
    // A cubic 0 -> pi in 0.6 s, its qdd column left at zero; and an angle of 1e5 rad.
    let cubic = |t: f64| {
        let s = t / 0.6;
        (
            PI * (3.0 * s * s - 2.0 * s.powi(3)),
            PI * (6.0 * s - 6.0 * s * s) / 0.6,
        )
    };
    let header = "t,q_1,qd_1,qdd_1";
    w(
        "r_ok.csv",
        csv(header, 601, |i| {
            let t = i as f64 / 1000.0;
            let (q, qd) = cubic(t);
            format!("{t},{q},{qd},{}", PI * (6.0 - 12.0 * t / 0.6) / 0.36)
        }),
    );
    w(
        "r_zero_qdd.csv",
        csv(header, 601, |i| {
            let t = i as f64 / 1000.0;
            let (q, qd) = cubic(t);
            format!("{t},{q},{qd},0")
        }),
    );
    w("r_header.csv", "t,q,qd\n0,0,0\n".into());
    w(
        "r_far.csv",
        csv(header, 601, |i| format!("{},1e5,0,0", i as f64 / 1000.0)),
    );
    w("d_header.csv", "time,angle\n0,0\n".into());
    let sine = |i: usize| (i as f64 * 0.1).sin();
    w(
        "d_short.csv",
        csv("t,q", 20, |i| format!("{},{}", i as f64 / 100.0, sine(i))),
    );
    w(
        "d_flat.csv",
        csv("t,q", 500, |i| format!("{},0.1", i as f64 / 100.0)),
    );
    w(
        "d_nonuniform.csv",
        csv("t,q", 500, |i| {
            let jitter = if i == 50 { 0.004 } else { 0.0 };
            format!("{},{}", i as f64 / 100.0 + jitter, sine(i))
        }),
    );
    // The file's own joint, decaying cleanly; and noise alone.
    let (j, k, c) = (3.5e-5, 2.6e-3, 1.87e-5);
    let wn = f64::sqrt(k / j);
    let zeta = c / (2.0 * f64::sqrt(k * j));
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    w(
        "d_ok.csv",
        csv("t,q", 1500, |i| {
            let t = i as f64 / 100.0;
            format!("{t},{}", 0.1 * (-zeta * wn * t).exp() * (wd * t).cos())
        }),
    );
    let noise = std::cell::RefCell::new(Rng(3));
    w(
        "d_noise.csv",
        csv("t,q", 1500, |i| {
            format!("{},{}", i as f64 / 100.0, 1e-3 * noise.borrow_mut().gauss())
        }),
    );
}

/// Each case: the command line, the exit code, and what the message must contain (every part of
/// it, where parts are separated by ` && `).
#[test]
fn hostile_inputs_are_refused_with_a_message_that_names_them() {
    assert!(CASES.len() >= 100, "{}", CASES.len());
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hostile_input");
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    make_files(&dir);
    let at = dir.to_str().unwrap();
    let mut failures = Vec::new();
    for (line, code, names) in CASES {
        let args: Vec<String> = line.split(' ').map(|a| a.replace("{d}", at)).collect();
        let o = Command::new(env!("CARGO_BIN_EXE_flatarm"))
            .args(&args)
            .current_dir(workspace())
            .output()
            .unwrap();
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        let ok = o.status.code() == Some(*code)
            && !err.contains("panicked")
            && !err.contains("memory allocation")
            && (names.split(" && ")).all(|n| err.contains(&n.replace("{d}", at)))
            && !out.contains("NaN")
            && !out.contains(" inf");
        if !ok {
            failures.push(format!(
                "{line}: exit {:?}, expected {code} naming {names:?}:\n{err}",
                o.status
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
