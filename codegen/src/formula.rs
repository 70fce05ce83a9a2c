//! The derived expressions as human-readable formulas, for reports and datasheets.

use crate::expr::{Graph, Id, Node};

/// Prints `id` as a formula, e.g. `J_1 + J_2 + 2 H_1_2 cos(q2)`.
pub fn formula(g: &Graph, id: Id) -> String {
    text(g, id).0
}

fn text(g: &Graph, id: Id) -> (String, u8) {
    match g.node(id) {
        Node::Const(b) => {
            let x = f64::from_bits(*b);
            (crate::balance::fmt_num(x), if x < 0.0 { 2 } else { 3 })
        }
        Node::Sym(s) => (g.symbols()[*s as usize].name.clone(), 3),
        Node::Var(v) => (g.vars()[*v as usize].name.clone(), 3),
        Node::Sin(x) => (format!("sin({})", text(g, *x).0), 3),
        Node::Cos(x) => (format!("cos({})", text(g, *x).0), 3),
        Node::Recip(x) => (format!("1/{}", paren(g, *x, 3)), 1),
        Node::Mul(fs) => {
            let mut out = String::new();
            let mut neg = false;
            for &f in fs {
                if let Some(c) = g.const_value(f) {
                    neg = c < 0.0;
                    if c.abs() != 1.0 {
                        out.push_str(&crate::balance::fmt_num(c.abs()));
                    }
                    continue;
                }
                match g.node(f) {
                    Node::Recip(x) => {
                        if out.is_empty() {
                            out.push('1');
                        }
                        out.push('/');
                        out.push_str(&paren(g, *x, 3));
                    }
                    _ => {
                        if !out.is_empty() {
                            out.push(' ');
                        }
                        out.push_str(&paren(g, f, 2));
                    }
                }
            }
            if neg {
                (format!("-{out}"), 1)
            } else {
                (out, 1)
            }
        }
        Node::Add(ts) => {
            let mut out = String::new();
            for (i, &t) in ts.iter().enumerate() {
                let (s, _) = text(g, t);
                match (i, s.strip_prefix('-')) {
                    (0, _) => out.push_str(&s),
                    (_, Some(rest)) => {
                        out.push_str(" - ");
                        out.push_str(rest);
                    }
                    (_, None) => {
                        out.push_str(" + ");
                        out.push_str(&s);
                    }
                }
            }
            (out, 0)
        }
    }
}

fn paren(g: &Graph, id: Id, min: u8) -> String {
    let (s, p) = text(g, id);
    if p >= min { s } else { format!("({s})") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_with_parentheses_where_needed() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let k = g.symbol("K", 2.0, "", crate::expr::Role::Other);
        let s = g.add(&[x, y]);
        let e = g.mul(&[k, s]);
        assert_eq!(formula(&g, e), "K (x + y)");
        let d = g.div(x, s);
        assert_eq!(formula(&g, d), "x/(x + y)");
        let ny = g.neg(y);
        let diff = g.add(&[x, ny]);
        assert_eq!(formula(&g, diff), "x - y");
    }
}
