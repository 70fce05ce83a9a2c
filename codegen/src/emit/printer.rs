//! Printing the expression graph as Rust token trees (never as text): explicit parentheses by
//! precedence, shared subexpressions bound once with `let`, and float literals that round-trip
//! exactly.

use crate::derive::{Function, Shape};
use crate::expr::{Graph, Id, Node, SymmetricFill};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::{HashMap, HashSet};

/// Operator precedence of a printed expression.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

/// A float literal that parses back to exactly `x` (Rust's shortest round-trip form).
pub fn float_lit(x: f64) -> TokenStream {
    // `derive` rejects non-finite constants; this keeps emission total all the same.
    if x.is_nan() {
        return quote!(f64::NAN);
    } else if x.is_infinite() {
        return if x > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let text = format!("{:?}", x.abs());
    let lit: Literal = text
        .parse()
        .unwrap_or_else(|_| Literal::f64_unsuffixed(x.abs()));
    if x.is_sign_negative() {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

/// The longest doc line the generator writes, in characters, without its `/// ` and indentation:
/// emitted items sit at most one level (4 spaces) deep, so their doc lines stay within 100.
pub(crate) const DOC_WIDTH: usize = 92;

/// `#[doc = ...]` attributes, one per line, so that they print as `///` comments. Prose lines
/// longer than [`DOC_WIDTH`] are wrapped ([`wrap_doc_line`]); indented lines, tables, headings
/// and fenced code are kept as they are.
pub(crate) fn doc_attrs(doc: &str) -> TokenStream {
    // A bare carriage return (or any other control character) is not allowed in a doc comment.
    let doc: String = doc
        .chars()
        .map(|c| if c.is_control() && c != '\n' { ' ' } else { c })
        .collect();
    let mut wrapped = Vec::new();
    let mut fenced = false;
    for l in doc.lines() {
        let fence = l.trim_start().starts_with("```") || l.trim_start().starts_with("~~~");
        if fenced || fence || l.starts_with(char::is_whitespace) || l.starts_with(['|', '#']) {
            wrapped.push(l.to_string());
        } else {
            wrapped.extend(wrap_doc_line(l, DOC_WIDTH));
        }
        fenced ^= fence;
    }
    let lines = wrapped.into_iter().map(|l| {
        if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        }
    });
    quote!(#(#[doc = #lines])*)
}

/// One line of Markdown prose broken at single spaces into lines of at most `width` characters
/// (a word longer than that stays whole). A break never puts at the start of a line a word that
/// Markdown would read as the start of a block (a list item, heading, quote, table row, fence or
/// HTML block), so the text renders as it did on one line. A list item's continuation lines are
/// indented by two spaces.
pub(crate) fn wrap_doc_line(line: &str, width: usize) -> Vec<String> {
    let indent = if ["- ", "* ", "+ "].iter().any(|m| line.starts_with(m)) {
        "  "
    } else {
        ""
    };
    let chars: Vec<char> = line.chars().collect();
    // Break candidates: a single space between two non-spaces, before a word that may start a line.
    let breaks: Vec<usize> = (1..chars.len().saturating_sub(1))
        .filter(|&i| chars[i] == ' ' && chars[i - 1] != ' ' && chars[i + 1] != ' ')
        .filter(|&i| may_start_line(&chars[i + 1..]))
        .collect();
    let text = |from: usize, to: usize| chars[from..to].iter().collect::<String>();
    let mut out = Vec::new();
    let (mut start, mut prefix) = (0, "");
    loop {
        let room = width.saturating_sub(prefix.len());
        if chars.len() - start <= room {
            break;
        }
        let mut after = breaks.iter().copied().filter(|&b| b > start);
        let fits = after.clone().take_while(|&b| b - start <= room).last();
        let Some(b) = fits.or_else(|| after.next()) else {
            break;
        };
        out.push(format!("{prefix}{}", text(start, b)));
        (start, prefix) = (b + 1, indent);
    }
    out.push(format!("{prefix}{}", text(start, chars.len())));
    out
}

/// Whether a line may start with `rest` without Markdown reading a new block there.
fn may_start_line(rest: &[char]) -> bool {
    let word: Vec<char> = rest.iter().copied().take_while(|&c| c != ' ').collect();
    let block = word.first().is_some_and(|c| "-+*#>|=<".contains(*c))
        || word.starts_with(&['`'; 3])
        || word.starts_with(&['~'; 3]);
    let ordered = word.len() > 1
        && word[..word.len() - 1].iter().all(char::is_ascii_digit)
        && matches!(word.last(), Some('.' | ')'));
    !(block || ordered)
}

/// The name of the constant `I*_(k+1) = J_(k+1) + ... + J_n` for the 0-based link `k`.
pub(crate) fn tail_inertia_name(k: usize) -> String {
    format!("I_STAR_{}", k + 1)
}

/// An unsuffixed integer literal (`4`, not `4usize`).
pub(crate) fn int(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

pub(crate) fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// Joint numbers in an angle sum `q_a + ... + q_b`, e.g. `"23"` (with `_` between numbers when
/// the arm has 10 or more joints).
fn angle_label(g: &Graph, id: Id, wide: bool) -> Option<String> {
    // The joint numbers of a (possibly nested) sum of joint angles.
    fn joints(g: &Graph, id: Id, out: &mut Vec<usize>) -> Option<()> {
        match g.node(id) {
            Node::Add(ts) => ts.iter().try_for_each(|&t| joints(g, t, out)),
            Node::Var(v) => {
                out.push(
                    g.vars()[*v as usize]
                        .name
                        .strip_prefix('q')?
                        .parse::<usize>()
                        .ok()?,
                );
                Some(())
            }
            _ => None,
        }
    }
    let mut nums = Vec::new();
    joints(g, id, &mut nums)?;
    nums.sort_unstable();
    // An absolute angle q1 + ... + qk of a long arm is `th{k}`; otherwise the joint numbers.
    if wide && nums.len() > 1 && nums.iter().enumerate().all(|(i, &j)| j == i + 1) {
        return Some(format!("_th{}", nums.len()));
    }
    let strs: Vec<String> = nums.iter().map(usize::to_string).collect();
    Some(if wide { strs.join("_") } else { strs.concat() })
}

fn velocity_label(g: &Graph, id: Id, wide: bool) -> Option<(String, String)> {
    let Node::Add(ts) = g.node(id) else {
        return None;
    };
    let mut nums = Vec::new();
    let mut prefix = None;
    for t in ts {
        let Node::Var(v) = g.node(*t) else {
            return None;
        };
        let name = &g.vars()[*v as usize].name;
        let (p, num) = if let Some(r) = name.strip_prefix("qdd") {
            ("wd", r)
        } else if let Some(r) = name.strip_prefix("qd") {
            ("w", r)
        } else {
            return None;
        };
        if prefix.is_some_and(|x| x != p) {
            return None;
        }
        prefix = Some(p);
        nums.push(num.to_string());
    }
    Some((
        prefix?.to_string(),
        if wide { nums.join("_") } else { nums.concat() },
    ))
}

/// Prints the body of one function.
struct Printer<'a> {
    g: &'a Graph,
    bound: HashMap<Id, Ident>,
    /// Named constants are fields of `self` (parametric robot) rather than associated consts.
    parametric: bool,
}

impl Printer<'_> {
    fn expr(&self, id: Id) -> (TokenStream, Prec) {
        if let Some(name) = self.bound.get(&id) {
            return (quote!(#name), Prec::Atom);
        }
        self.node(id)
    }

    fn node(&self, id: Id) -> (TokenStream, Prec) {
        let g = self.g;
        if let Some(k) = g.tail_inertia_sum(id) {
            return (self.tail_inertia(k), Prec::Atom);
        }
        match g.node(id) {
            Node::Const(b) => {
                let x = f64::from_bits(*b);
                (float_lit(x), if x < 0.0 { Prec::Unary } else { Prec::Atom })
            }
            Node::Sym(s) => {
                let name = &g.symbols()[*s as usize].name;
                if self.parametric {
                    let field = ident(&name.to_lowercase());
                    (quote!(self.#field), Prec::Atom)
                } else {
                    let name = ident(name);
                    (quote!(Self::#name), Prec::Atom)
                }
            }
            Node::Var(v) => {
                let name = ident(&g.vars()[*v as usize].name);
                (quote!(#name), Prec::Atom)
            }
            Node::Sin(x) => {
                let (a, _) = self.expr(*x);
                (quote!(sin(#a)), Prec::Atom)
            }
            Node::Cos(x) => {
                let (a, _) = self.expr(*x);
                (quote!(cos(#a)), Prec::Atom)
            }
            Node::Recip(x) => {
                let b = self.operand(*x, Prec::Atom);
                (quote!(1.0 / #b), Prec::Product)
            }
            Node::Mul(_) => {
                let (neg, body) = self.product(id);
                if neg {
                    (quote!(-#body), Prec::Unary.min(Prec::Product))
                } else {
                    (body, Prec::Product)
                }
            }
            Node::Add(ts) => {
                let mut out = TokenStream::new();
                for (i, &t) in ts.iter().enumerate() {
                    let (neg, body) = self.signed_term(t);
                    match (i, neg) {
                        (0, false) => out.extend(body),
                        (0, true) => out.extend(quote!(-#body)),
                        (_, false) => out.extend(quote!(+ #body)),
                        (_, true) => out.extend(quote!(- #body)),
                    }
                }
                (out, Prec::Sum)
            }
        }
    }

    /// The paper's `I*_(k+1)` for the 0-based tail link `k`: `Self::I_STAR_<k+1>`, or a parametric
    /// robot's `self.tail_inertias[k - m0]`.
    fn tail_inertia(&self, k: usize) -> TokenStream {
        let m0 = self.g.tail_start().unwrap_or(0);
        if self.parametric {
            let i = int(k - m0);
            quote!(self.tail_inertias[#i])
        } else {
            let name = ident(&tail_inertia_name(k));
            quote!(Self::#name)
        }
    }

    /// `x` parenthesised unless its precedence is at least `min`.
    fn operand(&self, id: Id, min: Prec) -> TokenStream {
        let (t, p) = self.expr(id);
        if p >= min { t } else { quote!((#t)) }
    }

    /// A term of a sum as (is negative, magnitude).
    fn signed_term(&self, id: Id) -> (bool, TokenStream) {
        if self.bound.contains_key(&id) {
            return (false, self.expr(id).0);
        }
        match self.g.node(id) {
            Node::Const(b) => {
                let x = f64::from_bits(*b);
                (x < 0.0, float_lit(x.abs()))
            }
            Node::Mul(_) => self.product(id),
            _ => (false, self.operand(id, Prec::Product)),
        }
    }

    /// A product as (is negative, magnitude): coefficient, then factors left to right, with
    /// reciprocals printed as divisions. Among the leading constant factors (which the compiler
    /// folds) the divisors go last, `C_2 (J_1 + J_2) / K_2` rather than `1.0 / K_2 * ...`.
    fn product(&self, id: Id) -> (bool, TokenStream) {
        let Node::Mul(fs) = self.g.node(id) else {
            return (false, self.operand(id, Prec::Product));
        };
        let is_recip =
            |f: &Id| matches!(self.g.node(*f), Node::Recip(_)) && !self.bound.contains_key(f);
        let constant = fs.iter().take_while(|f| self.g.is_constant(**f)).count();
        let (head, tail) = fs.split_at(constant);
        let ordered = (head.iter().filter(|f| !is_recip(f)))
            .chain(head.iter().filter(|f| is_recip(f)))
            .chain(tail);
        let mut neg = false;
        let mut out = TokenStream::new();
        let mut first = true;
        for &f in ordered {
            if let Some(c) = self.g.const_value(f) {
                neg = c < 0.0;
                if c.abs() != 1.0 {
                    out.extend(float_lit(c.abs()));
                    first = false;
                }
                continue;
            }
            let recip = match self.g.node(f) {
                Node::Recip(x) if !self.bound.contains_key(&f) => Some(*x),
                _ => None,
            };
            match (recip, first) {
                (Some(x), true) => {
                    let b = self.operand(x, Prec::Atom);
                    out.extend(quote!(1.0 / #b));
                }
                (Some(x), false) => {
                    let b = self.operand(x, Prec::Atom);
                    out.extend(quote!(/ #b));
                }
                (None, true) => out.extend(self.operand(f, Prec::Product)),
                (None, false) => {
                    let b = self.operand(f, Prec::Unary);
                    out.extend(quote!(* #b));
                }
            }
            first = false;
        }
        if first {
            out.extend(quote!(1.0));
        }
        (neg, out)
    }
}

/// Constant expressions of at most this many leaves are printed inline at every use.
const SMALL_CONSTANT: usize = 6;

/// An expression used only as an output, at several places (the symmetric entries of a mass
/// matrix), of at most this many leaves is printed at each place rather than bound: a `let` per
/// entry would nest thousands of scopes in a large arm's `mass_matrix`, which overflows the stack
/// of LLVM's debug-info pass in a debug build, and the compiler merges the copies.
const SMALL_OUTPUT: usize = 12;

/// A square matrix result of more entries than this is written entry by entry into a `mut`
/// array rather than as one array literal.
const LARGE_MATRIX: usize = 100;

/// A function that needs the sines and cosines of at least this many angles gets them from one
/// call, `sin_cos_all([...])`, which the compiler evaluates several angles at a time (SIMD);
/// fewer are `sin_cos(x)` (or `sin(x)`, `cos(x)`) each.
const TRIG_BATCH: usize = 5;

/// The `let` bindings and result expression of one function.
pub(crate) fn body(g: &Graph, f: &Function, n: usize, parametric: bool) -> TokenStream {
    // A mass matrix through composite inertias is one call on per-column arrays.
    let fill = g
        .fill(&f.name)
        .filter(|fill| matches!(f.result, Shape::Matrix(r, c) if r == c && fill.diag.len() == r));
    let roots = fill.map_or_else(|| f.outputs.clone(), SymmetricFill::nodes);
    let reach = g.reachable(&roots);
    let (bound, order) = plan_bindings(g, &reach, &roots, fill.is_some(), n >= 10);
    let p = Printer {
        g,
        bound,
        parametric,
    };
    let (lets, fns) = bindings(&p, &order);
    let result = match fill {
        Some(fill) => {
            // The O(n) parts, `[M_kk, M_1k, px, py, vx, vy]`, from which `function::FilledMatrix`
            // has the entries written.
            let args = [
                &fill.diag, &fill.row1, &fill.px, &fill.py, &fill.vx, &fill.vy,
            ]
            .map(|xs| {
                let es = xs.iter().map(|&x| p.expr(x).0);
                quote!([#(#es),*])
            });
            quote!([#(#args),*])
        }
        None => result(&p, f),
    };
    let math_use = match fns.as_slice() {
        [] => quote!(),
        [one] => {
            let one = ident(one);
            quote!(use ::flatarm::math::#one;)
        }
        many => {
            let names = many.iter().map(|f| ident(f));
            quote!(use ::flatarm::math::{#(#names),*};)
        }
    };
    let binds = destructure(g, f, &reach);
    quote!(#math_use #binds #lets #result)
}

/// Which nodes of `reach` (in creation, so topological, order) get a `let`, and their names.
fn plan_bindings(
    g: &Graph,
    reach: &[Id],
    roots: &[Id],
    fill: bool,
    wide: bool,
) -> (HashMap<Id, Ident>, Vec<Id>) {
    let mut uses: HashMap<Id, usize> = HashMap::new();
    for &id in reach {
        for o in g.operands(id) {
            *uses.entry(o).or_default() += 1;
        }
    }
    let mut output_uses: HashMap<Id, usize> = HashMap::new();
    for &o in roots {
        *output_uses.entry(o).or_default() += 1;
    }
    let mut bound: HashMap<Id, Ident> = HashMap::new();
    let mut temp = 0;
    let mut taken = std::collections::HashSet::new();
    let mut size: HashMap<Id, usize> = HashMap::new();
    let mut order: Vec<Id> = Vec::new();
    for &id in reach {
        let node = g.node(id);
        let leaf = matches!(node, Node::Const(_) | Node::Sym(_) | Node::Var(_));
        // Printed size (leaves) of the node inline, bound operands counting one.
        let own: usize = if leaf {
            1
        } else {
            g.operands(id)
                .iter()
                .map(|o| if bound.contains_key(o) { 1 } else { size[o] })
                .sum()
        };
        size.insert(id, own);
        if leaf {
            continue; // already named
        }
        let operand_uses = uses.get(&id).copied().unwrap_or(0);
        let used = operand_uses + output_uses.get(&id).copied().unwrap_or(0);
        // A small constant expression stays inline, so the reader sees the formula and the
        // compiler folds it; a large one used twice is bound once, or printing it at every use
        // would grow the code exponentially (the tail's coefficients for several passive joints).
        if g.is_constant(id) && !(used >= 2 && own > SMALL_CONSTANT) {
            continue;
        }
        let trig = matches!(node, Node::Sin(_) | Node::Cos(_));
        if !trig && (used < 2 || (!fill && operand_uses == 0 && own <= SMALL_OUTPUT)) {
            continue;
        }
        let mut name = binding_name(g, id, wide);
        if name.is_empty() || !taken.insert(name.clone()) {
            temp += 1;
            name = format!("t{temp}");
            taken.insert(name.clone());
        }
        bound.insert(id, ident(&name));
        order.push(id);
    }
    (bound, order)
}

/// The name a bound node reads best under: its hint, `s12`/`c12` for the sine and cosine of an
/// angle, `w12`-style for a velocity sum; empty for a temporary.
fn binding_name(g: &Graph, id: Id, wide: bool) -> String {
    let node = g.node(id);
    if let Some(hint) = g.hint(id) {
        return hint.to_string();
    }
    match node {
        Node::Sin(x) | Node::Cos(x) => {
            let s = if matches!(node, Node::Sin(_)) {
                "s"
            } else {
                "c"
            };
            match angle_label(g, *x, wide) {
                Some(l) => format!("{s}{l}"),
                None => match g.node(*x) {
                    Node::Var(v) => format!("{s}_{}", g.vars()[*v as usize].name),
                    _ => String::new(),
                },
            }
        }
        Node::Add(_) => velocity_label(g, id, wide)
            .map(|(p, l)| format!("{p}{l}"))
            .unwrap_or_default(),
        _ => String::new(),
    }
}

/// The result expression of a function written from its outputs: a scalar, an array, a matrix
/// literal, or a large matrix entry by entry.
fn result(p: &Printer<'_>, f: &Function) -> TokenStream {
    let outs: Vec<TokenStream> = f.outputs.iter().map(|&o| p.expr(o).0).collect();
    match f.result {
        Shape::Scalar => outs.into_iter().next().unwrap_or_else(|| quote!(0.0)),
        Shape::Vector(_) => quote!([#(#outs),*]),
        Shape::Matrix(r, c) if r == c && r * c > LARGE_MATRIX => entry_by_entry(f, &outs, r),
        Shape::Matrix(_, c) => {
            let rows = outs.chunks(c.max(1)).map(|r| quote!([#(#r),*]));
            quote!([#(#rows),*])
        }
    }
}

/// An `r x r` matrix written entry by entry into the result, each entry computed where it is first
/// stored and copied to its other places: in one array literal the compiler computes every entry
/// first and keeps them all live (spilled) until the result is assembled.
fn entry_by_entry(f: &Function, outs: &[TokenStream], r: usize) -> TokenStream {
    let mut places: HashMap<Id, Vec<usize>> = HashMap::new();
    for (k, &o) in f.outputs.iter().enumerate() {
        places.entry(o).or_default().push(k);
    }
    let mut stmts = TokenStream::new();
    for (k, (&o, e)) in f.outputs.iter().zip(outs).enumerate() {
        let at = places.get(&o).map_or(&[][..], Vec::as_slice);
        if at.first().is_some_and(|&first| first != k) {
            continue; // copied where it was computed
        }
        let (i, j) = (int(k / r), int(k % r));
        stmts.extend(quote!(m[#i][#j] = #e;));
        for &other in &at[1.min(at.len())..] {
            let (a, b) = (int(other / r), int(other % r));
            stmts.extend(quote!(m[#a][#b] = m[#i][#j];));
        }
    }
    let r = int(r);
    quote!({
        let mut m = [[0.0; #r]; #r];
        #stmts
        m
    })
}

/// Destructures the array arguments, naming only the entries that are used.
fn destructure(g: &Graph, f: &Function, reach: &[Id]) -> TokenStream {
    let used: std::collections::HashSet<Id> = reach.iter().copied().collect();
    let pat = |v: &Id| match g.node(*v) {
        Node::Var(i) if used.contains(v) => {
            let nm = ident(&g.vars()[*i as usize].name);
            quote!(#nm)
        }
        _ => quote!(_),
    };
    let mut binds = TokenStream::new();
    for a in &f.args {
        if !a.vars.iter().any(|v| used.contains(v)) {
            continue;
        }
        let name = ident(&a.name);
        match a.shape {
            Shape::Scalar => {}
            Shape::Vector(_) => {
                let pats = a.vars.iter().map(pat);
                binds.extend(quote!(let [#(#pats),*] = *#name;));
            }
            Shape::Matrix(_, c) => {
                let rows = a.vars.chunks(c.max(1)).map(|r| {
                    let pats = r.iter().map(pat);
                    quote!([#(#pats),*])
                });
                binds.extend(quote!(let [#(#rows),*] = *#name;));
            }
        }
    }
    binds
}

/// The `let` statements for the bound nodes `order` (in creation order), and the trigonometric
/// functions they call (sorted). The sine and cosine of one angle are one `sin_cos` call; with
/// [`TRIG_BATCH`] angles or more, all of them are one `sin_cos_all` call, placed after the bindings
/// its angles need.
fn bindings(p: &Printer<'_>, order: &[Id]) -> (TokenStream, Vec<&'static str>) {
    let g = p.g;
    let angles = trig_angles(g, order);
    // Batch only angles that do not themselves depend on a sine or cosine.
    let angle_ids: Vec<Id> = angles.iter().map(|(a, _)| *a).collect();
    let ancestors: HashSet<Id> = g.reachable(&angle_ids).into_iter().collect();
    let nested = ancestors
        .iter()
        .any(|&a| matches!(g.node(a), Node::Sin(_) | Node::Cos(_)));
    let (lets, mut fns) = if angles.len() >= TRIG_BATCH && !nested {
        batched(p, order, &angles, &ancestors)
    } else {
        paired(p, order, &angles)
    };
    fns.sort_unstable();
    fns.dedup();
    (lets, fns)
}

/// A sine and cosine, each bound or not.
type SinCos = [Option<Id>; 2];

/// The angles whose sine or cosine is bound, in order of first use, with their bound sine and
/// cosine.
fn trig_angles(g: &Graph, order: &[Id]) -> Vec<(Id, SinCos)> {
    let mut angles: Vec<(Id, SinCos)> = Vec::new();
    for &id in order {
        let (x, slot) = match g.node(id) {
            Node::Sin(x) => (*x, 0),
            Node::Cos(x) => (*x, 1),
            _ => continue,
        };
        match angles.iter_mut().find(|(a, _)| *a == x) {
            Some((_, sc)) => sc[slot] = Some(id),
            None => {
                let mut sc = [None, None];
                sc[slot] = Some(id);
                angles.push((x, sc));
            }
        }
    }
    angles
}

/// The pattern a bound node is destructured into (`_` if it is not bound).
fn bound_name(p: &Printer<'_>, id: Option<Id>) -> TokenStream {
    match id.and_then(|i| p.bound.get(&i)) {
        Some(nm) => quote!(#nm),
        None => quote!(_),
    }
}

/// `let name = expr;` for the bound node `id`.
fn emit_let(p: &Printer<'_>, lets: &mut TokenStream, id: Id) {
    let nm = &p.bound[&id];
    let (e, _) = p.node(id);
    lets.extend(quote!(let #nm = #e;));
}

/// The bindings with every sine and cosine from one `sin_cos_all` call: the angles' own
/// bindings first (creation order keeps them topological), then the call, then everything else.
fn batched(
    p: &Printer<'_>,
    order: &[Id],
    angles: &[(Id, SinCos)],
    ancestors: &HashSet<Id>,
) -> (TokenStream, Vec<&'static str>) {
    let g = p.g;
    let mut lets = TokenStream::new();
    for &id in order.iter().filter(|id| ancestors.contains(id)) {
        emit_let(p, &mut lets, id);
    }
    let pats = angles.iter().map(|(_, [s, c])| {
        let (s, c) = (bound_name(p, *s), bound_name(p, *c));
        quote!([#s, #c])
    });
    let args = angles.iter().map(|(a, _)| p.expr(*a).0);
    lets.extend(quote!(let [#(#pats),*] = sin_cos_all([#(#args),*]);));
    for &id in order.iter().filter(|id| !ancestors.contains(id)) {
        if !matches!(g.node(id), Node::Sin(_) | Node::Cos(_)) {
            emit_let(p, &mut lets, id);
        }
    }
    (lets, vec!["sin_cos_all"])
}

/// The bindings in order, the sine and cosine of one angle from one `sin_cos` call.
fn paired(
    p: &Printer<'_>,
    order: &[Id],
    angles: &[(Id, SinCos)],
) -> (TokenStream, Vec<&'static str>) {
    let g = p.g;
    let mut lets = TokenStream::new();
    let mut fns = Vec::new();
    let mut done = HashSet::new();
    for &id in order {
        if done.contains(&id) {
            continue;
        }
        let pair = match g.node(id) {
            Node::Sin(x) | Node::Cos(x) => angles.iter().find(|(a, _)| a == x).map(|(_, sc)| *sc),
            _ => None,
        };
        match pair {
            Some([Some(s), Some(c)]) => {
                let (sn, cn) = (bound_name(p, Some(s)), bound_name(p, Some(c)));
                let a = match g.node(s) {
                    Node::Sin(x) => p.expr(*x).0,
                    _ => quote!(0.0),
                };
                lets.extend(quote!(let (#sn, #cn) = sin_cos(#a);));
                done.insert(s);
                done.insert(c);
                fns.push("sin_cos");
            }
            Some(_) => {
                emit_let(p, &mut lets, id);
                fns.push(if matches!(g.node(id), Node::Sin(_)) {
                    "sin"
                } else {
                    "cos"
                });
            }
            None => emit_let(p, &mut lets, id),
        }
    }
    (lets, fns)
}

pub(crate) fn ty(shape: Shape) -> TokenStream {
    match shape {
        Shape::Scalar => quote!(f64),
        Shape::Vector(n) => {
            let n = int(n);
            quote!([f64; #n])
        }
        Shape::Matrix(r, c) => {
            let (r, c) = (int(r), int(c));
            quote!([[f64; #c]; #r])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{doc_attrs, float_lit, may_start_line, wrap_doc_line};

    #[test]
    fn float_literals_round_trip_exactly() {
        let mut x = 0.1_f64;
        for v in [
            0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            3.5e-5,
            1.87e-5,
            6.02214076e23,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            -2.5,
        ] {
            let text = float_lit(v).to_string().replace(' ', "");
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{v} printed as {text}"
            );
        }
        for _ in 0..10_000 {
            x = (x * 1.618_033_988_749_895 + 0.5).fract() * 10f64.powi((x * 40.0) as i32 - 20);
            let text = float_lit(x).to_string();
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} printed as {text}"
            );
        }
    }

    #[test]
    fn long_doc_lines_wrap_without_starting_markdown_blocks() {
        let line = "Torque motor 3 passes to the balanced tail under the law robust of order 2: \
                    `y1 = q_1 + ... + q_n`, `TH_4 = (k_4 + c_4 s) W` - and 1. then # - > | = \
                    <b> ```x``` 19) a word longer than the width: "
            .to_string()
            + &"x".repeat(120)
            + " end";
        for width in [40, 60, 92] {
            let lines = wrap_doc_line(&line, width);
            assert_eq!(lines.join(" "), line, "width {width}");
            for (i, l) in lines.iter().enumerate() {
                assert!(l.chars().count() <= width || !l.contains(' '), "{l:?}");
                if i > 0 {
                    let first = l.split(' ').next().unwrap();
                    assert!(may_start_line(&l.chars().collect::<Vec<_>>()), "{l:?}");
                    assert!(!first.is_empty(), "{l:?}");
                }
            }
        }
        // A list item's continuation is indented; short lines, tables and code stay as they are.
        let item = wrap_doc_line(&format!("- {}", "word ".repeat(30).trim_end()), 40);
        assert!(item.len() > 1 && item[1..].iter().all(|l| l.starts_with("  w")));
        assert_eq!(wrap_doc_line("short", 92), ["short"]);
        let kept = format!("| {} |\n    {}", "cell ".repeat(30), "code ".repeat(30));
        let printed = doc_attrs(&format!("```\n{}\n```\n{kept}", "fenced ".repeat(30)));
        assert_eq!(printed.to_string().matches("doc =").count(), 5);
    }
}
