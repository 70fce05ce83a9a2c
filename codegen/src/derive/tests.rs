//! Unit tests of the derivation.

use crate::from_yaml;

const TWO_DOF: &str = "name: t\nplane: horizontal\nlinks:\n  - { mass: 0.0255, inertia: 4.5e-5, length: 0.13, com: 0.071 }\n  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }\n";

/// The generated code divides only by passive-joint stiffnesses and by the robust laws' sum of
/// tail inertias `J_m0 + ... + J_n`, which validation keeps strictly positive (and a parametric
/// robot's `new` checks again), and takes no square root.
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
        let outputs: Vec<_> = m
            .functions
            .iter()
            .flat_map(|f| f.outputs.iter().copied())
            .collect();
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
