//! The checked-in generated code is honest: it is what the generator writes for every robot in
//! robots/ today, it is what `flat_robot!` expands to, and it compiles and runs here.

mod common;
use common::{Rng, root};

/// The checked-in copies, compiled as part of this test.
mod checked_in {
    pub mod paper_2dof {
        include!("../generated/2dof.rs");
    }
    pub mod paper_4dof {
        include!("../generated/4dof.rs");
    }
    pub mod vertical_3dof {
        include!("../generated/3dof_vertical.rs");
    }
    pub mod vertical_2dof {
        include!("../generated/2dof_vertical.rs");
    }
    pub mod coulomb_2dof {
        include!("../generated/2dof_coulomb.rs");
    }
    pub mod two_springs_3dof {
        include!("../generated/3dof_two_springs.rs");
    }
}

/// The same robots through the proc macro.
mod expanded {
    pub mod paper_2dof {
        flatarm::flat_robot!("robots/2dof.yaml");
    }
    pub mod paper_4dof {
        flatarm::flat_robot!("robots/4dof.yaml");
    }
    pub mod vertical_3dof {
        flatarm::flat_robot!("robots/3dof_vertical.yaml");
    }
    pub mod vertical_2dof {
        flatarm::flat_robot!("robots/2dof_vertical.yaml");
    }
    pub mod coulomb_2dof {
        flatarm::flat_robot!("robots/2dof_coulomb.yaml");
    }
    pub mod two_springs_3dof {
        flatarm::flat_robot!("robots/3dof_two_springs.yaml");
    }
}

#[test]
fn generated_files_are_up_to_date() {
    let mut stale = Vec::new();
    let mut robots: Vec<_> = std::fs::read_dir(root().join("robots"))
        .expect("robots/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    robots.sort();
    assert!(
        robots.len() >= 3,
        "robots/ should hold the paper's robots and more"
    );
    for path in robots {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let display = format!("robots/{stem}.yaml");
        let model = flatarm_codegen::load(&path, &display).unwrap_or_else(|e| panic!("{e}"));
        let want = flatarm_codegen::generate_file(&model).unwrap_or_else(|e| panic!("{e}"));
        let out = root().join("generated").join(format!("{stem}.rs"));
        let have = std::fs::read_to_string(&out).unwrap_or_default();
        if have != want {
            let diff = similar::TextDiff::from_lines(&have, &want)
                .unified_diff()
                .context_radius(3)
                .header(
                    &format!("generated/{stem}.rs (checked in)"),
                    "generator output",
                )
                .to_string();
            stale.push(format!("generated/{stem}.rs was not up to date:\n{diff}"));
        }
    }
    assert!(
        stale.is_empty(),
        "{}\n\nRefresh with `{}` and commit the result.",
        stale.join("\n"),
        flatarm_codegen::REFRESH_COMMAND
    );
}

#[test]
fn generation_is_deterministic() {
    let path = root().join("robots/4dof.yaml");
    let a =
        flatarm_codegen::generate_file(&flatarm_codegen::load(&path, "robots/4dof.yaml").unwrap())
            .unwrap();
    let b =
        flatarm_codegen::generate_file(&flatarm_codegen::load(&path, "robots/4dof.yaml").unwrap())
            .unwrap();
    assert_eq!(a, b);
}

/// Evaluates every generated function of the checked-in and the expanded type at random states
/// and requires bit-identical results: the macro and the file are the same code.
macro_rules! identical {
    ($test:ident, $module:ident, $ty:ident, $n:literal, $m:literal, $d0:literal, $d1:literal) => {
        #[test]
        fn $test() {
            use checked_in::$module::$ty as C;
            use expanded::$module::$ty as E;
            assert_eq!(C::LINKS, E::LINKS);
            assert_eq!(C::STATIC_MOMENTS, E::STATIC_MOMENTS);
            assert_eq!(C::TAIL_INERTIAS, E::TAIL_INERTIAS);
            let mut rng = Rng::new(7);
            for _ in 0..200 {
                let q: [f64; $n] = rng.array(-3.0, 3.0);
                let qd: [f64; $n] = rng.array(-5.0, 5.0);
                let prox: [[f64; 3]; $m - 1] = std::array::from_fn(|_| rng.array(-4.0, 4.0));
                let y0: [f64; $d0 + 1] = rng.array(-10.0, 10.0);
                let y1: [f64; $d1 + 1] = rng.array(-10.0, 10.0);
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(C::mass_matrix(&q).as_flattened()),
                    bits(E::mass_matrix(&q).as_flattened())
                );
                assert_eq!(bits(&C::coriolis(&q, &qd)), bits(&E::coriolis(&q, &qd)));
                assert_eq!(bits(&C::gravity(&q)), bits(&E::gravity(&q)));
                assert_eq!(bits(&C::tip(&q)), bits(&E::tip(&q)));
                assert_eq!(
                    bits(&C::motor_torques_frictionless(&y0, &prox)),
                    bits(&E::motor_torques_frictionless(&y0, &prox))
                );
                assert_eq!(
                    bits(&C::motor_torques_first_order(&y1, &prox)),
                    bits(&E::motor_torques_first_order(&y1, &prox))
                );
            }
        }
    };
}

identical!(
    paper_2dof_macro_equals_file,
    paper_2dof,
    Paper2dof,
    2,
    1,
    4,
    5
);
identical!(
    paper_4dof_macro_equals_file,
    paper_4dof,
    Paper4dof,
    4,
    3,
    4,
    5
);
identical!(
    vertical_3dof_macro_equals_file,
    vertical_3dof,
    Vertical3dof,
    3,
    2,
    4,
    5
);
identical!(
    coulomb_2dof_macro_equals_file,
    coulomb_2dof,
    Paper2dofCoulomb,
    2,
    1,
    4,
    5
);
identical!(
    vertical_2dof_macro_equals_file,
    vertical_2dof,
    Paper2dofVertical,
    2,
    1,
    4,
    5
);

/// The generated documentation reads as a reviewer expects: no empty ranges (`joints 1..=0`,
/// `y_2..=y_1` for an arm with one motor), no rounding noise where a balanced static moment is
/// zero by definition, and no sentence built for several motors on a one-motor arm.
#[test]
fn generated_docs_have_no_empty_ranges_or_noise() {
    for entry in std::fs::read_dir(root().join("generated")).expect("generated/ exists") {
        let path = entry.expect("readable entry").path();
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.display();
        for line in text.lines().filter(|l| l.trim_start().starts_with("///")) {
            for bad in [
                "1..=0",
                "y_2..=y_1",
                "tau_1..=tau_1",
                "motor(s)",
                "joint(s)",
            ] {
                assert!(!line.contains(bad), "{name}: {bad:?} in {line}");
            }
            // A number like 4.336808689942018e-19 in a doc is rounding noise, not a design value.
            assert!(
                !line
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-'))
                    .any(|w| w.contains("e-1")
                        && w.parse::<f64>().is_ok_and(|x| x.abs() < 1e-12 && x != 0.0)),
                "{name}: rounding noise in {line}"
            );
        }
    }
    // The balanced tail's static moments are exactly 0 in the model (links n-p..n, but link 1).
    use checked_in::*;
    let tails: [(&[f64], usize); 5] = [
        (&paper_2dof::Paper2dof::STATIC_MOMENTS, 1),
        (&paper_4dof::Paper4dof::STATIC_MOMENTS, 1),
        (&vertical_3dof::Vertical3dof::STATIC_MOMENTS, 1),
        (&vertical_2dof::Paper2dofVertical::STATIC_MOMENTS, 1),
        (&two_springs_3dof::TwoSprings3dof::STATIC_MOMENTS, 2),
    ];
    for (s, p) in tails {
        let n = s.len();
        for (k, v) in s.iter().enumerate().skip((n - p - 1).max(1)) {
            assert_eq!(*v, 0.0, "S_{} = {v} in {s:?}", k + 1);
        }
    }
}
