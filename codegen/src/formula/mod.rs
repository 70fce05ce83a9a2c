//! The derived expressions as human-readable formulas, for reports and datasheets: plain text
//! ([`formula`]) and MathML ([`mathml`]).
//!
//! Both print one tree ([`Formula`]), built from the graph with every sum flattened and its like
//! terms collected. The graph collects like terms when it builds a sum, but two-term chains
//! ([`Graph::chain`], the tip-inward recursion `tau_k = row_k + tau_(k+1)`) are kept apart on
//! purpose, so that each partial sum is computed once: printed as they stand, the terms that two
//! links of a chain share would appear twice (`J_1 + H_1_2 cos(q2) + H_1_2 cos(q2) + J_2`).

mod mathml;
mod text;

pub use mathml::{mathml, name_mathml};
pub use text::formula;

use crate::expr::{Graph, Id, Node};

/// An expression ready to print: sums flattened and collected, products split into a
/// coefficient, numerator and denominator factors.
#[derive(Clone, Debug, PartialEq)]
pub enum Formula {
    /// A nonnegative literal.
    Num(f64),
    /// A named constant of the robot (`J_1`, `H_1_2`, `K_4`, ...).
    Sym(String),
    /// An input variable (`q2`, `qd1`, `y1_4`, ...).
    Var(String),
    /// `sin(x)`.
    Sin(Box<Formula>),
    /// `cos(x)`.
    Cos(Box<Formula>),
    /// `x^k`, `k >= 2`: a factor repeated in a product.
    Pow(Box<Formula>, u32),
    /// A sum of terms, each with its sign (`true`: subtracted); a single negative term is a
    /// negation.
    Sum(Vec<(bool, Formula)>),
    /// `coefficient * numerator / denominator`, the coefficient positive (1 is not printed) and
    /// no factor a product itself.
    Product {
        /// The numeric coefficient, > 0.
        coefficient: f64,
        /// The factors above the fraction bar (none: 1).
        numerator: Vec<Formula>,
        /// The factors below it (none: no fraction).
        denominator: Vec<Formula>,
    },
}

impl Formula {
    /// The formula of node `id`.
    pub fn of(g: &Graph, id: Id) -> Formula {
        match g.node(id) {
            Node::Const(b) => number(f64::from_bits(*b)),
            Node::Sym(s) => Formula::Sym(g.symbols()[*s as usize].name.clone()),
            Node::Var(v) => Formula::Var(g.vars()[*v as usize].name.clone()),
            Node::Sin(x) => Formula::Sin(Box::new(Formula::of(g, *x))),
            Node::Cos(x) => Formula::Cos(Box::new(Formula::of(g, *x))),
            Node::Recip(_) | Node::Mul(_) => term(g, 1.0, &factors(g, id)),
            Node::Add(_) => sum(g, id),
        }
    }

    /// The top-level terms with their signs: a sum's terms, or the formula itself.
    pub fn terms(&self) -> Vec<(bool, &Formula)> {
        match self {
            Formula::Sum(ts) => ts.iter().map(|(neg, t)| (*neg, t)).collect(),
            other => vec![(false, other)],
        }
    }
}

/// A literal: negative ones as a negated number.
fn number(x: f64) -> Formula {
    if x < 0.0 {
        Formula::Sum(vec![(true, Formula::Num(-x))])
    } else {
        Formula::Num(x)
    }
}

/// The factors of a product, nested products flattened (a lone node is its own factor).
fn factors(g: &Graph, id: Id) -> Vec<Id> {
    match g.node(id) {
        Node::Mul(fs) => fs.iter().flat_map(|&f| factors(g, f)).collect(),
        _ => vec![id],
    }
}

/// The terms of a sum, nested sums (the chains) flattened.
fn summands(g: &Graph, id: Id, out: &mut Vec<Id>) {
    match g.node(id) {
        Node::Add(ts) => ts.iter().for_each(|&t| summands(g, t, out)),
        _ => out.push(id),
    }
}

/// A term as its numeric coefficient and its other factors, sorted so that equal terms have
/// equal factor lists.
fn split(g: &Graph, id: Id) -> (f64, Vec<Id>) {
    let mut coefficient = 1.0;
    let mut rest = Vec::new();
    for f in factors(g, id) {
        match g.const_value(f) {
            Some(c) => coefficient *= c,
            None => rest.push(f),
        }
    }
    rest.sort_unstable();
    (coefficient, rest)
}

/// A flattened sum with like terms collected, in the order of their first appearance (numbers
/// first).
fn sum(g: &Graph, id: Id) -> Formula {
    let mut flat = Vec::new();
    summands(g, id, &mut flat);
    let mut number = 0.0;
    let mut collected: Vec<(Vec<Id>, f64)> = Vec::new();
    for t in flat {
        let (c, key) = split(g, t);
        if key.is_empty() {
            number += c;
        } else if let Some((_, acc)) = collected.iter_mut().find(|(k, _)| *k == key) {
            *acc += c;
        } else {
            collected.push((key, c));
        }
    }
    let mut terms = Vec::new();
    if number != 0.0 {
        terms.push((number < 0.0, Formula::Num(number.abs())));
    }
    for (key, c) in collected {
        if c != 0.0 {
            terms.push((c < 0.0, term(g, c.abs(), &key)));
        }
    }
    match terms.len() {
        0 => Formula::Num(0.0),
        1 if !terms[0].0 => terms.pop().map_or(Formula::Num(0.0), |t| t.1),
        _ => Formula::Sum(terms),
    }
}

/// `coefficient` times the product of `ids` (reciprocals go below the fraction bar).
fn term(g: &Graph, coefficient: f64, ids: &[Id]) -> Formula {
    let mut c = coefficient;
    let (mut numerator, mut denominator) = (Vec::new(), Vec::new());
    for &f in ids {
        if let Some(v) = g.const_value(f) {
            c *= v;
            continue;
        }
        match g.node(f) {
            Node::Recip(x) => denominator.extend(product_parts(Formula::of(g, *x))),
            _ => numerator.push(Formula::of(g, f)),
        }
    }
    let (mut numerator, denominator) = (powers(numerator), powers(denominator));
    let negative = c < 0.0;
    let c = c.abs();
    let t = if denominator.is_empty() && numerator.len() == 1 && c == 1.0 {
        numerator.remove(0)
    } else if numerator.is_empty() && denominator.is_empty() {
        Formula::Num(c)
    } else {
        Formula::Product {
            coefficient: c,
            numerator,
            denominator,
        }
    };
    if negative {
        Formula::Sum(vec![(true, t)])
    } else {
        t
    }
}

/// Equal factors as one power, in the order of their first appearance.
fn powers(factors: Vec<Formula>) -> Vec<Formula> {
    let mut counted: Vec<(Formula, u32)> = Vec::new();
    for f in factors {
        let (f, n) = match f {
            Formula::Pow(x, k) => (*x, k),
            other => (other, 1),
        };
        match counted.iter_mut().find(|(g, _)| *g == f) {
            Some((_, k)) => *k += n,
            None => counted.push((f, n)),
        }
    }
    counted
        .into_iter()
        .map(|(f, k)| {
            if k == 1 {
                f
            } else {
                Formula::Pow(Box::new(f), k)
            }
        })
        .collect()
}

/// The factors of a denominator: a product's own factors (so that `1/(a b)` is one fraction).
fn product_parts(f: Formula) -> Vec<Formula> {
    match f {
        Formula::Product {
            coefficient,
            mut numerator,
            denominator,
        } if denominator.is_empty() => {
            if coefficient != 1.0 {
                numerator.insert(0, Formula::Num(coefficient));
            }
            numerator
        }
        other => vec![other],
    }
}

#[cfg(test)]
mod tests;
