//! Unit tests of the derivation.

use crate::from_yaml;

const TWO_DOF: &str = "name: t\nplane: horizontal\nlinks:\n  - { mass: 0.0255, inertia: 4.5e-5, length: 0.13, com: 0.071 }\n  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }\n";

/// The generated code divides only by passive-joint stiffnesses and by the robust laws' sum of
/// tail inertias `J_m0 + ... + J_n`, which validation keeps strictly positive (and a parametric
/// robot's `new` checks again), and takes no square root; the inverse maps from a state divide
/// only by constants.
#[test]
fn generated_code_divides_only_by_stiffnesses() {
    use crate::expr::{Node, Role};
    let p2 = "name: t\nplane: vertical\nlinks:\n  - { mass: 0.03, inertia: 4.0e-5, length: 0.12, com: 0.06 }\n  - { mass: 0.02, inertia: 3.0e-5, length: 0.10, com: 0.05, counterweight: { mass: 0.2, distance: 0.01 } }\n  - { mass: 0.01, inertia: 2.0e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 5.0e-3, damping: 2.0e-5 }\n  - { joint: 3, stiffness: 2.0e-3, damping: 1.0e-5 }\nrobust_orders: [2]\n";
    for (text, parametric) in [(TWO_DOF, false), (p2, false), (p2, true)] {
        let text = if parametric {
            text.replace("plane:", "parametric: true\nplane:")
        } else {
            text.to_string()
        };
        let m = from_yaml(&text, "t.yaml").unwrap();
        let g = &m.graph;
        let (inverses, forward): (Vec<_>, Vec<_>) = m
            .functions
            .iter()
            .partition(|f| f.name.starts_with("flat_from_state_"));
        let outputs: Vec<_> = forward
            .iter()
            .flat_map(|f| f.outputs.iter().copied())
            .collect();
        // The inverse maps also divide by inertias and by the constants of their triangular
        // solve (docs/physics.md, "From a measured state to the flat outputs"), never by a
        // variable of the state.
        let inverse_outputs: Vec<_> = inverses
            .iter()
            .flat_map(|f| f.outputs.iter().copied())
            .collect();
        assert!(!inverse_outputs.is_empty());
        for id in g.reachable(&inverse_outputs) {
            if let Node::Recip(x) = g.node(id) {
                assert!(g.is_constant(*x), "1/{:?} depends on the state", g.node(*x));
            }
        }
        let mut recips = 0;
        for id in g.reachable(&outputs) {
            if let Node::Recip(x) = g.node(id) {
                recips += 1;
                let is = |id: &crate::expr::Id, want: fn(Role) -> bool| matches!(g.node(*id), Node::Sym(s) if want(g.symbols()[*s as usize].role));
                match g.node(*x) {
                    Node::Sym(_) => assert!(is(x, |r| matches!(r, Role::Stiffness(_))), "1/{x:?}"),
                    Node::Add(terms) => assert!(
                        terms
                            .iter()
                            .all(|t| is(t, |r| matches!(r, Role::Inertia(_)))),
                        "1/{:?}",
                        g.node(*x)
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

/// A horizontal arm of `c + 3` links: the paper's proximal link repeated `c + 1` times (links
/// 2..=c+1 unbalanced, so links 1..=c+1 are coupled pairwise) in front of robots/4dof.yaml's
/// balanced two-link tail.
fn arm(c: usize) -> String {
    let mut s = String::from("name: t\nplane: horizontal\nlinks:\n");
    for _ in 0..=c {
        s += "  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }\n";
    }
    s += "  - { mass: 2.8e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2, counterweight: { mass: 0.425, distance: 1.0e-2 } }\n";
    s += "  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }\n";
    s += &format!(
        "passive_joints:\n  - {{ joint: {}, stiffness: 2.6e-3, damping: 1.87e-5 }}\n",
        c + 3
    );
    s
}

/// The closed form while an arm has no more coupled pairs than coupled links, the recursion
/// beyond; the generated docs say which and why.
#[test]
fn the_form_follows_the_coupled_pairs() {
    use super::Form;
    // c unbalanced links 2..=c+1 couple links 1..=c+1 pairwise: c (c + 1) / 2 pairs.
    for (c, form) in [
        (0, Form::Closed),
        (1, Form::Closed),
        (2, Form::Closed),
        (3, Form::Recursive),
        (6, Form::Recursive),
    ] {
        let m = from_yaml(&arm(c), "t.yaml").unwrap();
        assert_eq!(m.form, form, "c = {c}");
        let doc = &m.function("mass_matrix").unwrap().doc;
        let pairs = c * (c + 1) / 2;
        let why = match form {
            Form::Closed if pairs == 0 => "no two links of this arm are coupled".to_string(),
            Form::Closed => format!("this arm has {pairs} coupled pair"),
            Form::Recursive => format!("this arm has {pairs} coupled pairs among {} links", c + 1),
        };
        assert!(doc.contains(&why), "c = {c}: {doc}");
        assert!(
            doc.contains("no more coupled pairs than coupled links"),
            "{doc}"
        );
        // The recursive form names the static moments, the closed form the pair constants.
        let names: Vec<&str> = m.graph.symbols().iter().map(|s| s.name.as_str()).collect();
        let (h, s) = (
            names.iter().any(|n| n.starts_with("H_")),
            names.iter().any(|n| n.starts_with("S_")),
        );
        assert_eq!(
            (h, s),
            (form == Form::Closed && pairs > 0, form == Form::Recursive)
        );
    }
    assert_eq!(Form::choose(&[(0, 1), (0, 2), (1, 2)]), Form::Closed);
    assert_eq!(Form::MAX_CLOSED_PAIRS, 3);
    // The robots of robots/ keep the paper's closed form.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for file in [
        "robots/2dof.yaml",
        "robots/4dof.yaml",
        "robots/3dof_vertical.yaml",
    ] {
        let m = crate::load(&root.join(file), file).unwrap();
        assert_eq!(m.form, Form::Closed, "{file}");
    }
    let m = crate::load(&root.join("benches/robots/8dof.yaml"), "8dof").unwrap();
    assert_eq!(m.form, Form::Recursive);
}

/// The emitted text of the function `name` in the token stream of a model.
fn emitted(text: &str, name: &str) -> String {
    let start = text
        .find(&format!("fn {name} ("))
        .unwrap_or_else(|| panic!("{name} is emitted"));
    let end = text[start + 1..]
        .find("pub fn ")
        .map_or(text.len(), |e| start + 1 + e);
    text[start..end].to_string()
}

/// In the recursive form the motor-torque recursion and b grow linearly in n (so does the mass
/// matrix's code beyond 16 links: its n^2 entries are one loop), and no function binds more than a few hundred
/// names, far from the nesting depth that overflowed LLVM's debug-info pass (about 2,900 nested
/// `let`s in a debug build).
#[test]
fn recursive_code_is_linear_in_n() {
    let sizes: Vec<(usize, Vec<usize>)> = [16, 32, 64]
        .into_iter()
        .map(|n| {
            let m = from_yaml(&arm(n - 3), "t.yaml").unwrap();
            assert_eq!(m.form, super::Form::Recursive);
            let text = crate::generate(&m).to_string();
            // Beyond 16 links the mass matrix's work is in `mass_matrix_parts`, which both
            // `mass_matrix` and `mass_matrix_into` call.
            let mass_matrix = if n > super::recursive_form::STRAIGHT_LINE_ENTRIES {
                for f in ["mass_matrix", "mass_matrix_into"] {
                    let wrapper = emitted(&text, f);
                    assert!(
                        wrapper.contains("Self :: mass_matrix_parts (q)"),
                        "{wrapper}"
                    );
                }
                "mass_matrix_parts"
            } else {
                "mass_matrix"
            };
            let per: Vec<usize> = ["proximal_torques", "coriolis", mass_matrix]
                .iter()
                .map(|f| {
                    let body = emitted(&text, f);
                    let lets = body.matches("let ").count();
                    assert!(lets < 8 * n + 100, "{f} at n = {n} binds {lets} names");
                    body.len()
                })
                .collect();
            (n, per)
        })
        .collect();
    for w in sizes.windows(2) {
        for (f, (a, b)) in w[0].1.iter().zip(&w[1].1).enumerate() {
            if f == 2 && w[0].0 <= super::recursive_form::STRAIGHT_LINE_ENTRIES {
                continue; // up to 16 links the mass matrix's n^2 entries are straight-line,
                // and from 16 to 32 it changes function
            }
            let ratio = *b as f64 / *a as f64;
            assert!(
                (1.8..2.3).contains(&ratio),
                "function {f}: {a} bytes at n = {} but {b} at n = {}",
                w[0].0,
                w[1].0
            );
        }
    }
}

/// Every function the generator derives for the robots of `robots/` is named by [`Derived`], so
/// that a consumer finds each through [`Model::derived`]; and each of a robot's laws has its
/// motor torques there.
#[test]
fn every_derived_function_is_named_by_what_it_computes() {
    use super::{Derived, Law};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for file in [
        "2dof",
        "2dof_coulomb",
        "3dof_two_springs",
        "3dof_vertical",
        "4dof",
    ] {
        let text = std::fs::read_to_string(root.join(format!("{file}.yaml"))).unwrap();
        let m = from_yaml(&text, file).unwrap();
        let laws: Vec<Law> = m.laws().chain(m.coulomb.then_some(Law::Coulomb)).collect();
        let fixed = [
            Derived::MassMatrix,
            Derived::Coriolis,
            Derived::Gravity,
            Derived::PassiveTorques,
            Derived::Tip,
            Derived::ProximalTorques,
            Derived::ProximalFromState,
            Derived::Deflection,
        ];
        let per_law = [
            Derived::TailTorque as fn(Law) -> Derived,
            Derived::MotorTorques,
            Derived::JointsFromFlat,
            Derived::FlatFromState,
            Derived::Prefilter,
        ];
        let kinds: Vec<Derived> = fixed
            .into_iter()
            .chain(laws.iter().flat_map(|&l| per_law.iter().map(move |k| k(l))))
            .collect();
        for f in &m.functions {
            assert!(
                kinds.iter().any(|k| k.name() == f.name),
                "{file}: `{}` has no Derived kind",
                f.name
            );
        }
        for &l in &laws {
            assert!(m.derived(Derived::MotorTorques(l)).is_some(), "{file}: {l}");
        }
        assert!(m.derived(Derived::MassMatrix).is_some());
    }
}
