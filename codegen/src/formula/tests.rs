use super::*;
use crate::expr::Role;
use std::collections::HashMap;

/// The value of a printed formula, from the values of its names: a second evaluator, on the
/// printed tree rather than the graph.
fn value(f: &Formula, names: &HashMap<String, f64>) -> f64 {
    match f {
        Formula::Num(x) => *x,
        Formula::Sym(s) | Formula::Var(s) => names[s],
        Formula::Sin(x) => value(x, names).sin(),
        Formula::Cos(x) => value(x, names).cos(),
        Formula::Pow(x, k) => value(x, names).powi(*k as i32),
        Formula::Sum(ts) => ts
            .iter()
            .map(|(neg, t)| {
                if *neg {
                    -value(t, names)
                } else {
                    value(t, names)
                }
            })
            .sum(),
        Formula::Product {
            coefficient,
            numerator,
            denominator,
        } => {
            let top: f64 = numerator.iter().map(|x| value(x, names)).product();
            let bottom: f64 = denominator.iter().map(|x| value(x, names)).product();
            coefficient * top / bottom
        }
    }
}

/// Every name of the graph with a value: the symbols', and pseudo-random ones for variables.
fn names(g: &Graph) -> (HashMap<String, f64>, Vec<f64>) {
    let mut names: HashMap<String, f64> = g
        .symbols()
        .iter()
        .map(|s| (s.name.clone(), s.value))
        .collect();
    let vars: Vec<f64> = (0..g.vars().len())
        .map(|i| 0.3 + 0.7 * ((i as f64 + 1.0) * 1.618).sin())
        .collect();
    for (v, x) in g.vars().iter().zip(&vars) {
        names.insert(v.name.clone(), *x);
    }
    (names, vars)
}

#[test]
fn prints_with_parentheses_where_needed() {
    let mut g = Graph::new();
    let x = g.var("x");
    let y = g.var("y");
    let k = g.symbol("K", 2.0, "", Role::Other);
    let s = g.add(&[x, y]);
    let e = g.mul(&[k, s]);
    assert_eq!(formula(&g, e), "K (x + y)");
    let d = g.div(x, s);
    assert_eq!(formula(&g, d), "x/(x + y)");
    let ny = g.neg(y);
    let diff = g.add(&[x, ny]);
    assert_eq!(formula(&g, diff), "x - y");
    let kx = g.mul(&[k, x]);
    let q = g.div(y, kx);
    assert_eq!(formula(&g, q), "y/(K x)", "one fraction for 1/(K x)");
    let m = g.num(-2.0);
    let neg = g.mul(&[m, x, y]);
    assert_eq!(formula(&g, neg), "-2 x y");
}

#[test]
fn chains_are_flattened_and_like_terms_collected() {
    // The recursion's two-term chains share terms: (J_1 + h c) + (h c + J_2), and the outer
    // chain subtracts J_2 again.
    let mut g = Graph::new();
    let j1 = g.symbol("J_1", 2.0, "", Role::Inertia(0));
    let j2 = g.symbol("J_2", 3.0, "", Role::Inertia(1));
    let h = g.symbol("H_1_2", 0.5, "", Role::Coupling(0, 1));
    let q2 = g.var("q2");
    let c = g.cos(q2);
    let hc = g.mul(&[h, c]);
    let left = g.chain(j1, hc);
    let right = g.chain(hc, j2);
    let both = g.chain(left, right);
    let minus_j2 = g.neg(j2);
    let all = g.chain(both, minus_j2);
    assert_eq!(formula(&g, both), "J_1 + 2 H_1_2 cos(q2) + J_2");
    assert_eq!(formula(&g, all), "J_1 + 2 H_1_2 cos(q2)");
    let (names, vars) = names(&g);
    for id in [both, all] {
        let f = Formula::of(&g, id);
        assert!((value(&f, &names) - g.eval(id, &vars)).abs() < 1e-12);
    }
}

#[test]
fn mathml_of_a_small_case_is_the_hand_written_one() {
    let mut g = Graph::new();
    let j1 = g.symbol("J_1", 2.0, "", Role::Inertia(0));
    let h = g.symbol("H_1_2", 0.5, "", Role::Coupling(0, 1));
    let k = g.symbol("K_2", 3.0, "", Role::Stiffness(0));
    let q2 = g.var("q2");
    let qd2 = g.var("qd2");
    let y4 = g.var("y1_4");
    let c = g.cos(q2);
    let two = g.num(2.0);
    let t = g.mul(&[two, h, c]);
    let num = g.add(&[j1, t]);
    let frac = g.div(num, k);
    let m = g.mul(&[qd2, y4]);
    let e = g.sub(frac, m);
    assert_eq!(formula(&g, e), "(J_1 + 2 H_1_2 cos(q2))/K_2 - qd2 y1_4");
    let want = concat!(
        "<math xmlns=\"http://www.w3.org/1998/Math/MathML\"><mrow>",
        "<mfrac><mrow><mrow><mo>(</mo><mrow><msub><mi>J</mi><mn>1</mn></msub><mo>+</mo>",
        "<mrow><mn>2</mn><mo>&#x2062;</mo><msub><mi>h</mi><mn>12</mn></msub><mo>&#x2062;</mo>",
        "<mrow><mi>cos</mi><mo>&#x2061;</mo><mrow><mo>(</mo><msub><mi>q</mi><mn>2</mn></msub>",
        "<mo>)</mo></mrow></mrow></mrow></mrow><mo>)</mo></mrow></mrow>",
        "<mrow><msub><mi>k</mi><mn>2</mn></msub></mrow></mfrac>",
        "<mo>&#x2212;</mo><mrow>",
        "<msub><mover accent=\"true\"><mi>q</mi><mo>&#x2D9;</mo></mover><mn>2</mn></msub>",
        "<mo>&#x2062;</mo><msubsup><mi>y</mi><mn>1</mn><mrow><mo>(</mo><mn>4</mn><mo>)</mo></mrow></msubsup>",
        "</mrow></mrow></math>"
    );
    let got = mathml(&g, e);
    assert_eq!(got, want);
    well_formed(&got);
}

/// Parses `xml` and returns its elements' names, in document order.
fn well_formed(xml: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(xml).unwrap_or_else(|e| panic!("{e}: {xml}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "math");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/1998/Math/MathML")
    );
    root.descendants()
        .filter(|n| n.is_element())
        .map(|n| n.tag_name().name().to_string())
        .collect()
}

#[test]
fn names_in_the_papers_notation() {
    let cases = [
        ("J_1", "<msub><mi>J</mi><mn>1</mn></msub>"),
        (
            "H_10_12",
            "<msub><mi>h</mi><mrow><mn>10</mn><mo>,</mo><mn>12</mn></mrow></msub>",
        ),
        (
            "G_S_2",
            "<mrow><mi>g</mi><mo>&#x2062;</mo><msub><mi>S</mi><mn>2</mn></msub></mrow>",
        ),
        ("M", "<mi>M</mi>"),
    ];
    for (name, want) in cases {
        let got = name_mathml(name);
        assert_eq!(
            got,
            format!("<math xmlns=\"http://www.w3.org/1998/Math/MathML\">{want}</math>")
        );
        well_formed(&got);
    }
    assert_eq!(
        mathml::variable("qdd3"),
        "<msub><mover accent=\"true\"><mi>q</mi><mo>&#xA8;</mo></mover><mn>3</mn></msub>"
    );
    assert_eq!(mathml::variable("z_0"), "<mi>z</mi>");
    assert_eq!(
        mathml::variable("z_5"),
        "<msup><mi>z</mi><mrow><mo>(</mo><mn>5</mn><mo>)</mo></mrow></msup>"
    );
    assert_eq!(mathml::variable("tail_torque"), "<mi>tail_torque</mi>");
    assert_eq!(mathml::variable("a<b"), "<mi>a&lt;b</mi>");
}

#[test]
fn long_sums_break_into_lines() {
    let mut g = Graph::new();
    let terms: Vec<Id> = (1..=12)
        .map(|i| {
            let j = g.symbol(&format!("J_{i}"), 1.0, "", Role::Inertia(i - 1));
            let q = g.var(&format!("q{i}"));
            let c = g.cos(q);
            g.mul(&[j, c])
        })
        .collect();
    let s = g.add(&terms);
    let f = Formula::of(&g, s);
    let one = f.mathml_lines(1000);
    assert_eq!(well_formed(&one).iter().filter(|n| *n == "mtr").count(), 0);
    let lines = f.mathml_lines(40);
    let elements = well_formed(&lines);
    let rows = elements.iter().filter(|n| *n == "mtr").count();
    // Each term counts as `J_i cos(qi)` and its sign, 14 or 16 characters: two a line.
    assert_eq!(rows, 6, "{lines}");
    assert_eq!(
        elements.iter().filter(|n| *n == "mi").count(),
        one.matches("<mi>").count(),
        "the same terms"
    );
}

/// Every formula that the datasheet shows, for every robot in robots/: no term twice, and the
/// printed tree evaluates to the graph's value.
#[test]
fn robots_formulas_have_no_repeated_terms_and_keep_their_value() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut checked = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "yaml") {
            continue;
        }
        let model = crate::load(&path, &path.display().to_string()).unwrap();
        let g = &model.graph;
        let (names, vars) = names(g);
        for f in &model.functions {
            for &o in &f.outputs {
                let formula = Formula::of(g, o);
                let terms: Vec<String> = formula.terms().iter().map(|t| t.1.to_string()).collect();
                for (i, t) in terms.iter().enumerate() {
                    assert!(
                        !terms[..i].contains(t),
                        "{}: {} repeats {t}",
                        path.display(),
                        f.name
                    );
                }
                let (a, b) = (value(&formula, &names), g.eval(o, &vars));
                assert!(
                    (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                    "{}: {}: {a} != {b}",
                    path.display(),
                    f.name
                );
                well_formed(&formula.mathml_lines(80));
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} formulas");
}

#[test]
fn fractions_in_fractions_take_a_slash_and_subscripts_their_powers() {
    let mut g = Graph::new();
    let j1 = g.symbol("J_1", 2.0, "", Role::Inertia(0));
    let j2 = g.symbol("J_2", 3.0, "", Role::Inertia(1));
    let c = g.symbol("C_2", 0.1, "", Role::Damping(0));
    let k = g.symbol("K_2", 3.0, "", Role::Stiffness(0));
    let ck = g.div(c, k);
    let den = g.add(&[j2, ck]);
    let e = g.div(j1, den);
    assert_eq!(formula(&g, e), "J_1/(J_2 + C_2/K_2)");
    let m = mathml(&g, e);
    well_formed(&m);
    assert_eq!(m.matches("<mfrac>").count(), 1, "{m}");
    assert!(
        m.contains(concat!(
            "<mrow><mrow><msub><mi>c</mi><mn>2</mn></msub></mrow><mo>/</mo>",
            "<mrow><msub><mi>k</mi><mn>2</mn></msub></mrow></mrow>"
        )),
        "{m}"
    );
    let qd1 = g.var("qd1");
    let sq = g.mul(&[qd1, qd1]);
    assert_eq!(formula(&g, sq), "qd1^2");
    assert_eq!(
        mathml(&g, sq),
        concat!(
            "<math xmlns=\"http://www.w3.org/1998/Math/MathML\"><msubsup><mover accent=\"true\">",
            "<mi>q</mi><mo>&#x2D9;</mo></mover><mn>1</mn><mn>2</mn></msubsup></math>"
        )
    );
}
