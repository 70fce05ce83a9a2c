//! Formulas as MathML Core (presentation markup), for browsers: subscripts as `<msub>`,
//! derivatives as dots or `(k)` superscripts, divisions as `<mfrac>`, products with invisible
//! times, functions with the function-application operator.
//!
//! The robot's constants are written in the paper's notation: `J_1` as J₁, `H_1_2` as h₁₂,
//! `A_1` as a₁, `K_4` as k₄, `C_4` as c₄, `G_S_2` as g S₂; the variables `q2`, `qd2`, `qdd2` as
//! q₂, q̇₂, q̈₂, and the planned flat output's derivatives `y1_4`, `z_3` as y₁⁽⁴⁾, z⁽³⁾.

use super::Formula;
use super::text::precedence;
use crate::expr::{Graph, Id};
use flatarm_core::fmt::Sig;
use std::fmt::Write;

/// The MathML namespace.
const NS: &str = "http://www.w3.org/1998/Math/MathML";
/// Invisible times, between the factors of a product.
const TIMES: &str = "<mo>&#x2062;</mo>";
/// Function application, between `cos` and its argument.
const APPLY: &str = "<mo>&#x2061;</mo>";

/// `id` as one `<math>` element on one line, like terms collected.
pub fn mathml(g: &Graph, id: Id) -> String {
    math(&Formula::of(g, id).mathml(), false)
}

/// A name (`M_1_2`, `tau_3`, `J_1`) as one `<math>` element: the part before the first `_` as
/// the base, the rest as its subscript.
pub fn name_mathml(name: &str) -> String {
    math(&symbol(name), false)
}

fn math(inner: &str, block: bool) -> String {
    let display = if block { " display=\"block\"" } else { "" };
    format!("<math xmlns=\"{NS}\"{display}>{inner}</math>")
}

impl Formula {
    /// The formula as MathML presentation markup (one `<mrow>`, no `<math>` around it).
    pub fn mathml(&self) -> String {
        let mut out = String::new();
        markup(self, 0, &mut out);
        out
    }

    /// The formula as one `<math display="block">` element; a sum whose plain text is longer
    /// than `width` characters is broken before a `+` or `-` into lines of about that length, the
    /// rows of a one-column `<mtable>`.
    pub fn mathml_lines(&self, width: usize) -> String {
        let terms = self.terms();
        let mut lines: Vec<Vec<(bool, &Formula)>> = vec![Vec::new()];
        let mut used = 0;
        for (negative, t) in terms {
            let len = t.to_string().chars().count() + 3;
            if used > 0 && used + len > width {
                lines.push(Vec::new());
                used = 0;
            }
            used += len;
            if let Some(line) = lines.last_mut() {
                line.push((negative, t));
            }
        }
        if lines.len() == 1 {
            return math(&self.mathml(), true);
        }
        let mut rows = String::from("<mtable>");
        for (i, line) in lines.iter().enumerate() {
            let mut row = String::from("<mrow>");
            for (j, (negative, t)) in line.iter().enumerate() {
                sign(*negative, i == 0 && j == 0, &mut row);
                paren(t, 1, 0, &mut row);
            }
            row.push_str("</mrow>");
            let _ = write!(rows, "<mtr><mtd>{row}</mtd></mtr>");
        }
        rows.push_str("</mtable>");
        math(&rows, true)
    }
}

fn sign(negative: bool, first: bool, out: &mut String) {
    match (negative, first) {
        (false, true) => {}
        (false, false) => out.push_str("<mo>+</mo>"),
        (true, _) => out.push_str("<mo>&#x2212;</mo>"),
    }
}

/// Writes `f`; `depth` counts the fraction bars above or below it: a fraction inside a fraction
/// is written with a slash, so that it keeps a readable size.
fn markup(f: &Formula, depth: usize, out: &mut String) {
    match f {
        Formula::Num(x) => number(*x, out),
        Formula::Sym(s) => out.push_str(&symbol(s)),
        Formula::Var(v) => out.push_str(&variable(v)),
        Formula::Sin(x) | Formula::Cos(x) => {
            let name = if matches!(f, Formula::Sin(_)) {
                "sin"
            } else {
                "cos"
            };
            let _ = write!(out, "<mrow><mi>{name}</mi>{APPLY}<mrow><mo>(</mo>");
            markup(x, depth, out);
            out.push_str("<mo>)</mo></mrow></mrow>");
        }
        Formula::Pow(x, k) => {
            let mut base = String::new();
            paren(x, 3, depth, &mut base);
            // A subscripted base takes its exponent beside the subscript: q₁², not (q₁)².
            match base
                .strip_prefix("<msub>")
                .and_then(|b| b.strip_suffix("</msub>"))
            {
                Some(inner) => {
                    let _ = write!(out, "<msubsup>{inner}<mn>{k}</mn></msubsup>");
                }
                None => {
                    let _ = write!(out, "<msup>{base}<mn>{k}</mn></msup>");
                }
            }
        }
        Formula::Sum(ts) => {
            out.push_str("<mrow>");
            for (i, (negative, t)) in ts.iter().enumerate() {
                sign(*negative, i == 0, out);
                paren(t, 1, depth, out);
            }
            out.push_str("</mrow>");
        }
        Formula::Product {
            coefficient,
            numerator,
            denominator,
        } => product(*coefficient, numerator, denominator, depth, out),
    }
}

/// `coefficient * numerator / denominator`: a fraction bar at the top level, a slash inside
/// another fraction.
fn product(
    coefficient: f64,
    numerator: &[Formula],
    denominator: &[Formula],
    depth: usize,
    out: &mut String,
) {
    let inner = depth + usize::from(!denominator.is_empty());
    let mut top = String::from("<mrow>");
    if coefficient != 1.0 || numerator.is_empty() {
        number(coefficient, &mut top);
    }
    for (i, x) in numerator.iter().enumerate() {
        if i > 0 || coefficient != 1.0 {
            top.push_str(TIMES);
        }
        paren(x, 2, inner, &mut top);
    }
    top.push_str("</mrow>");
    if denominator.is_empty() {
        out.push_str(&top);
        return;
    }
    let mut bottom = String::from("<mrow>");
    for (i, x) in denominator.iter().enumerate() {
        if i > 0 {
            bottom.push_str(TIMES);
        }
        paren(x, 2, inner, &mut bottom);
    }
    bottom.push_str("</mrow>");
    if depth == 0 {
        let _ = write!(out, "<mfrac>{top}{bottom}</mfrac>");
    } else {
        // `a b/(c d)`: the denominator in parentheses when it has more than one factor.
        let many = denominator.len() > 1;
        let (open, close) = if many {
            ("<mo>(</mo>", "<mo>)</mo>")
        } else {
            ("", "")
        };
        let _ = write!(out, "<mrow>{top}<mo>/</mo>{open}{bottom}{close}</mrow>");
    }
}

/// `f`, in parentheses unless it binds at least as tightly as `min`.
fn paren(f: &Formula, min: u8, depth: usize, out: &mut String) {
    if precedence(f) >= min {
        markup(f, depth, out);
    } else {
        out.push_str("<mrow><mo>(</mo>");
        markup(f, depth, out);
        out.push_str("<mo>)</mo></mrow>");
    }
}

/// A number as `<mn>`; `1.5e-3` as `1.5 × 10⁻³`.
fn number(x: f64, out: &mut String) {
    let s = Sig(x).to_string();
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let exp = exp.strip_prefix('-').map_or_else(
                || format!("<mn>{exp}</mn>"),
                |e| format!("<mrow><mo>&#x2212;</mo><mn>{e}</mn></mrow>"),
            );
            let _ = write!(
                out,
                "<mrow><mn>{mantissa}</mn><mo>&#xD7;</mo><msup><mn>10</mn>{exp}</msup></mrow>"
            );
        }
        None => {
            let _ = write!(out, "<mn>{s}</mn>");
        }
    }
}

/// An identifier or index as `<mi>` (letters) or `<mn>` (digits), escaped.
fn token(s: &str) -> String {
    let escaped = escape(s);
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()) {
        format!("<mn>{escaped}</mn>")
    } else {
        format!("<mi>{escaped}</mi>")
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `base` with the subscript `indices`: single digits run together (`h₁₂`), others separated
/// by commas.
fn subscripted(base: &str, indices: &[&str]) -> String {
    if indices.is_empty() {
        return base.to_string();
    }
    let sub = if indices.len() == 1 {
        token(indices[0])
    } else if indices
        .iter()
        .all(|i| i.len() == 1 && i.chars().all(|c| c.is_ascii_digit()))
    {
        token(&indices.concat())
    } else {
        let parts: Vec<String> = indices.iter().map(|i| token(i)).collect();
        format!("<mrow>{}</mrow>", parts.join("<mo>,</mo>"))
    };
    format!("<msub>{base}{sub}</msub>")
}

/// A constant's name in the paper's notation.
fn symbol(name: &str) -> String {
    let parts: Vec<&str> = name.split('_').collect();
    match parts.as_slice() {
        ["G", "S", rest @ ..] => format!(
            "<mrow><mi>g</mi>{TIMES}{}</mrow>",
            subscripted(&token("S"), rest)
        ),
        [base @ ("H" | "A" | "K" | "C"), rest @ ..] if !rest.is_empty() => {
            subscripted(&token(&base.to_ascii_lowercase()), rest)
        }
        [base, rest @ ..] => subscripted(&token(base), rest),
        [] => token(name),
    }
}

/// A variable's name: `q2`, `qd2`, `qdd2` (joint angle, rate, acceleration) and `y1_4`, `z_3`
/// (derivatives of a planned flat output); anything else as a plain identifier.
pub(super) fn variable(name: &str) -> String {
    let (head, derivative) = match name.rsplit_once('_') {
        Some((h, d)) if !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()) => {
            (h, d.parse::<usize>().unwrap_or(0))
        }
        _ => (name, 0),
    };
    let letters = head.trim_end_matches(|c: char| c.is_ascii_digit());
    let index = &head[letters.len()..];
    let (letter, dots) = match letters {
        "qd" => ("q", 1),
        "qdd" => ("q", 2),
        other => (other, derivative),
    };
    if letter.is_empty() || !letter.chars().all(|c| c.is_ascii_alphabetic()) {
        return token(name);
    }
    let base = token(letter);
    let indices: Vec<&str> = if index.is_empty() {
        vec![]
    } else {
        vec![index]
    };
    match dots {
        0 => subscripted(&base, &indices),
        1 | 2 => {
            let accent = if dots == 1 { "&#x2D9;" } else { "&#xA8;" };
            subscripted(
                &format!("<mover accent=\"true\">{base}<mo>{accent}</mo></mover>"),
                &indices,
            )
        }
        k => {
            let order = format!("<mrow><mo>(</mo><mn>{k}</mn><mo>)</mo></mrow>");
            match indices.first() {
                None => format!("<msup>{base}{order}</msup>"),
                Some(i) => format!("<msubsup>{base}{}{order}</msubsup>", token(i)),
            }
        }
    }
}
