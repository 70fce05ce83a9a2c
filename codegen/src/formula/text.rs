//! Formulas as plain text: `J_1 + J_2 + 2 H_1_2 cos(q2)`, `x/(x + y)`.

use super::Formula;
use crate::expr::{Graph, Id};
use flatarm_core::fmt::Sig;

/// Prints `id` as a formula, e.g. `J_1 + J_2 + 2 H_1_2 cos(q2)`, with like terms collected.
pub fn formula(g: &Graph, id: Id) -> String {
    Formula::of(g, id).to_string()
}

/// How tightly a printed formula binds: sums (and negations) 0, products 1, powers 2, atoms 3.
pub(super) fn precedence(f: &Formula) -> u8 {
    match f {
        Formula::Sum(_) => 0,
        Formula::Product { .. } => 1,
        Formula::Pow(..) => 2,
        _ => 3,
    }
}

impl std::fmt::Display for Formula {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&text(self))
    }
}

fn text(f: &Formula) -> String {
    match f {
        Formula::Num(x) => Sig(*x).to_string(),
        Formula::Sym(s) | Formula::Var(s) => s.clone(),
        Formula::Sin(x) => format!("sin({})", text(x)),
        Formula::Cos(x) => format!("cos({})", text(x)),
        Formula::Pow(x, k) => format!("{}^{k}", paren(x, 3)),
        Formula::Sum(ts) => {
            let mut out = String::new();
            for (i, (negative, t)) in ts.iter().enumerate() {
                out.push_str(match (i, negative) {
                    (0, false) => "",
                    (0, true) => "-",
                    (_, false) => " + ",
                    (_, true) => " - ",
                });
                out.push_str(&paren(t, 1));
            }
            out
        }
        Formula::Product {
            coefficient,
            numerator,
            denominator,
        } => {
            let mut parts: Vec<String> = Vec::new();
            if *coefficient != 1.0 || numerator.is_empty() {
                parts.push(Sig(*coefficient).to_string());
            }
            parts.extend(numerator.iter().map(|x| paren(x, 2)));
            let mut out = parts.join(" ");
            if !denominator.is_empty() {
                out.push('/');
                if let [one] = denominator.as_slice() {
                    out.push_str(&paren(one, 2));
                } else {
                    let d: Vec<String> = denominator.iter().map(|x| paren(x, 2)).collect();
                    out.push_str(&format!("({})", d.join(" ")));
                }
            }
            out
        }
    }
}

/// `f` in parentheses unless it binds at least as tightly as `min`.
fn paren(f: &Formula, min: u8) -> String {
    if precedence(f) >= min {
        text(f)
    } else {
        format!("({})", text(f))
    }
}
