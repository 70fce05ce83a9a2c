//! Emission: the derived model as Rust items, built as token trees (never as text), with
//! explicit parenthesisation by precedence, shared subexpressions bound once with `let`, and
//! float literals that round-trip exactly.

use crate::balance::fmt_num;
use crate::derive::{Composed, Function, Model, Shape};
use crate::expr::{Graph, Id, Node, Role};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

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

/// `#[doc = ...]` attributes, one per line, so that they print as `///` comments.
fn doc_attrs(doc: &str) -> TokenStream {
    // A bare carriage return (or any other control character) is not allowed in a doc comment.
    let doc: String = doc
        .chars()
        .map(|c| if c.is_control() && c != '\n' { ' ' } else { c })
        .collect();
    let lines = doc.lines().map(|l| {
        if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        }
    });
    quote!(#(#[doc = #lines])*)
}

/// An unsuffixed integer literal (`4`, not `4usize`).
fn int(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

fn ident(name: &str) -> Ident {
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
    /// reciprocals printed as divisions.
    fn product(&self, id: Id) -> (bool, TokenStream) {
        let Node::Mul(fs) = self.g.node(id) else {
            return (false, self.operand(id, Prec::Product));
        };
        let mut neg = false;
        let mut out = TokenStream::new();
        let mut first = true;
        for &f in fs {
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

/// The `let` bindings and result expression of one function.
fn body(g: &Graph, f: &Function, n: usize, parametric: bool) -> TokenStream {
    let reach = g.reachable(&f.outputs);
    let mut uses: HashMap<Id, usize> = HashMap::new();
    for &id in &reach {
        for o in g.operands(id) {
            *uses.entry(o).or_default() += 1;
        }
    }
    for &o in &f.outputs {
        *uses.entry(o).or_default() += 1;
    }
    let wide = n >= 10;
    let mut p = Printer {
        g,
        bound: HashMap::new(),
        parametric,
    };
    let mut lets = TokenStream::new();
    let mut temp = 0;
    let mut taken = std::collections::HashSet::new();
    let mut uses_trig = (false, false);
    let mut size: HashMap<Id, usize> = HashMap::new();
    for &id in &reach {
        let node = g.node(id);
        if matches!(node, Node::Sin(_)) {
            uses_trig.0 = true;
        }
        if matches!(node, Node::Cos(_)) {
            uses_trig.1 = true;
        }
        // Printed size (leaves) of the node inline, bound operands counting one.
        let own: usize = match node {
            Node::Const(_) | Node::Sym(_) | Node::Var(_) => 1,
            _ => g
                .operands(id)
                .iter()
                .map(|o| if p.bound.contains_key(o) { 1 } else { size[o] })
                .sum(),
        };
        size.insert(id, own);
        if matches!(node, Node::Const(_) | Node::Sym(_) | Node::Var(_)) {
            continue; // already named
        }
        let used = uses.get(&id).copied().unwrap_or(0);
        // A small constant expression stays inline, so the reader sees the formula and the
        // compiler folds it; a large one used twice is bound once, or printing it at every use
        // would grow the code exponentially (the tail's coefficients for several passive joints).
        if g.is_constant(id) && !(used >= 2 && own > SMALL_CONSTANT) {
            continue;
        }
        let trig = matches!(node, Node::Sin(_) | Node::Cos(_));
        if !trig && used < 2 {
            continue;
        }
        let mut name = match node {
            _ if g.hint(id).is_some() => g.hint(id).unwrap_or_default().to_string(),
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
        };
        if name.is_empty() || !taken.insert(name.clone()) {
            temp += 1;
            name = format!("t{temp}");
            taken.insert(name.clone());
        }
        let (e, _) = p.node(id);
        let nm = ident(&name);
        lets.extend(quote!(let #nm = #e;));
        p.bound.insert(id, nm);
    }
    let outs: Vec<TokenStream> = f.outputs.iter().map(|&o| p.expr(o).0).collect();
    let result = match f.result {
        Shape::Scalar => outs.into_iter().next().unwrap_or_else(|| quote!(0.0)),
        Shape::Vector(_) => quote!([#(#outs),*]),
        Shape::Matrix(_, c) => {
            let rows = outs.chunks(c.max(1)).map(|r| quote!([#(#r),*]));
            quote!([#(#rows),*])
        }
    };
    let trig_use = match uses_trig {
        (true, true) => quote!(
            use ::flatarm::math::{cos, sin};
        ),
        (true, false) => quote!(
            use ::flatarm::math::sin;
        ),
        (false, true) => quote!(
            use ::flatarm::math::cos;
        ),
        (false, false) => quote!(),
    };
    // Destructure the arguments, naming only the entries that are used.
    let used: std::collections::HashSet<Id> = reach.iter().copied().collect();
    let mut binds = TokenStream::new();
    for a in &f.args {
        let name = ident(&a.name);
        let pat = |v: &Id| {
            if used.contains(v) {
                let Node::Var(i) = g.node(*v) else {
                    return quote!(_);
                };
                let nm = ident(&g.vars()[*i as usize].name);
                quote!(#nm)
            } else {
                quote!(_)
            }
        };
        match a.shape {
            Shape::Scalar => {}
            Shape::Vector(_) => {
                if a.vars.iter().any(|v| used.contains(v)) {
                    let pats = a.vars.iter().map(pat);
                    binds.extend(quote!(let [#(#pats),*] = *#name;));
                }
            }
            Shape::Matrix(_, c) => {
                if a.vars.iter().any(|v| used.contains(v)) {
                    let rows = a.vars.chunks(c.max(1)).map(|r| {
                        let pats = r.iter().map(pat);
                        quote!([#(#pats),*])
                    });
                    binds.extend(quote!(let [#(#rows),*] = *#name;));
                }
            }
        }
    }
    quote!(#trig_use #binds #lets #result)
}

fn ty(shape: Shape) -> TokenStream {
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

/// `proximal_torques(proximal, tail_torque_<law>(y1), th_m0)`: the recursion written once, in
/// `proximal_torques`, and the law's tail torque in its own function, both inlined by the compiler.
fn composed(g: &Graph, f: &Function, c: &Composed, n: usize, parametric: bool) -> TokenStream {
    let tail = ident(&c.tail);
    let recv = if parametric {
        quote!(self)
    } else {
        quote!(Self)
    };
    let call = |name: TokenStream, args: TokenStream| {
        if parametric {
            quote!(#recv.#name(#args))
        } else {
            quote!(#recv::#name(#args))
        }
    };
    let tail_call = call(quote!(#tail), quote!(y1));
    let angle = match c.tail_angle {
        Some(id) => {
            // The tail angle from y1 alone, in a block of its own bindings.
            let y1_only = Function {
                name: String::new(),
                doc: String::new(),
                args: f.args.iter().filter(|a| a.name == "y1").cloned().collect(),
                result: Shape::Scalar,
                outputs: vec![id],
                composed: None,
            };
            let b = body(g, &y1_only, n, parametric);
            quote!({ #b })
        }
        None => return call(quote!(proximal_torques), quote!(proximal, #tail_call, 0.0)),
    };
    let prox = call(
        quote!(proximal_torques),
        quote!(proximal, #tail_call, tail_angle),
    );
    quote! {
        let tail_angle = #angle;
        #prox
    }
}

fn function(g: &Graph, f: &Function, n: usize, parametric: bool) -> TokenStream {
    let name = ident(&f.name);
    let reach: std::collections::HashSet<Id> = g.reachable(&f.outputs).into_iter().collect();
    let params = f.args.iter().map(|a| {
        let used = f.composed.is_some() || a.vars.iter().any(|v| reach.contains(v));
        let pname = if used {
            ident(&a.name)
        } else {
            format_ident!("_{}", a.name)
        };
        match a.shape {
            Shape::Scalar => quote!(#pname: f64),
            s => {
                let t = ty(s);
                quote!(#pname: &#t)
            }
        }
    });
    let ret = ty(f.result);
    let mut doc = f.doc.clone();
    for a in &f.args {
        doc.push_str(&format!("\n\n`{}`: {}.", a.name, a.doc));
    }
    let body = match &f.composed {
        None => body(g, f, n, parametric),
        Some(c) => composed(g, f, c, n, parametric),
    };
    let receiver = if parametric { quote!(&self,) } else { quote!() };
    let doc = doc_attrs(&doc);
    quote! {
        #doc
        #[inline]
        #[must_use]
        pub fn #name(#receiver #(#params),*) -> #ret {
            #body
        }
    }
}

/// The items for one robot: the type, its constants and functions, and its `FlatRobot` impl.
pub fn items(model: &Model) -> TokenStream {
    let r = &model.robot;
    let g = &model.graph;
    let n = r.dof();
    let p = r.passive_count();
    let motors = r.motors();
    let m0 = motors - 1;
    let ty_name = ident(&r.type_name);
    let name = &r.name;
    let plane = match r.plane {
        crate::model::Plane::Horizontal => "a horizontal plane".to_string(),
        crate::model::Plane::Vertical => {
            format!("a vertical plane (g = {} m/s^2)", fmt_num(r.gravity))
        }
    };
    let mut type_doc = format!(
        "`{name}`: a planar arm of {n} links with {motors} motor(s) and {p} passive joint(s), moving in {plane}.\n\n\
         Generated by flatarm from `{}`; every number below comes from that file.",
        r.file
    );
    if !r.description.is_empty() {
        type_doc = format!("{}\n\n{type_doc}", r.description.trim());
    }
    let links = r.links.iter().map(|l| {
        let (m, i, len, com, cm, cd) = (
            float_lit(l.mass),
            float_lit(l.inertia),
            float_lit(l.length),
            float_lit(l.com),
            float_lit(l.counterweight_mass),
            float_lit(l.counterweight_distance),
        );
        quote!(::flatarm::Link { mass: #m, inertia: #i, length: #len, com: #com, counterweight_mass: #cm, counterweight_distance: #cd })
    });
    let passive = r.passive.iter().map(|pj| {
        let (k, c) = (float_lit(pj.stiffness), float_lit(pj.damping));
        quote!(::flatarm::PassiveJoint { stiffness: #k, damping: #c })
    });
    let grav = float_lit(r.gravity);
    let s_vals = model.props.static_moment.iter().map(|&x| float_lit(x));
    let tail_inertias = model.tail_inertias.iter().map(|&x| float_lit(x));
    let type_doc = doc_attrs(&type_doc);
    let (n_lit, p_lit, motors_lit, m0_lit, np1) =
        (int(n), int(p), int(motors), int(m0), int(p + 1));
    let symbols = g.symbols().iter().map(|s| {
        let nm = ident(&s.name);
        let v = float_lit(s.value);
        let doc = &s.doc;
        let doc = doc_attrs(doc);
        quote!(#doc pub const #nm: f64 = #v;)
    });
    let freq = model.natural_frequency.map(|w| {
        let v = float_lit(w);
        let doc = format!(
            "Natural frequency of the tail with the last motor's torque zero (paper eq. 19), rad/s: \
             `w_n = sqrt(k_n I*_(n-1) / (I*_n (I*_(n-1) - I*_n)))` = {} Hz.",
            fmt_num(w / std::f64::consts::TAU)
        );
        let doc = doc_attrs(&doc);
        quote!(#doc pub const NATURAL_FREQUENCY: f64 = #v;)
    });
    let fns: Vec<TokenStream> = model
        .functions
        .iter()
        .map(|f| function(g, f, n, r.parametric))
        .collect();
    let law_derivs = model.tail.iter().map(|t| {
        let c = format_ident!("{}_DERIVATIVES", t.law.snake().to_uppercase());
        let d = int(t.derivatives);
        let doc = doc_attrs(&format!(
            "Highest derivative of y1 that the {} law needs.",
            t.law.snake().replace('_', "-")
        ));
        quote!(#doc pub const #c: usize = #d;)
    });
    if r.parametric {
        let links: Vec<TokenStream> = links.collect();
        let passive: Vec<TokenStream> = passive.collect();
        let tol = float_lit(r.tolerance);
        let fields: Vec<Ident> = g
            .symbols()
            .iter()
            .map(|s| ident(&s.name.to_lowercase()))
            .collect();
        let field_docs = g.symbols().iter().map(|s| doc_attrs(&s.doc));
        let values = g.symbols().iter().map(|s| match s.role {
            Role::Inertia(k) => quote!(props.inertia[#k]),
            Role::Coupling(i, j) => quote!(links[#i].length * props.static_moment[#j]),
            Role::GravityMoment(k) => quote!(Self::GRAVITY * props.static_moment[#k]),
            Role::Length(k) => quote!(links[#k].length),
            Role::Stiffness(i) => quote!(passive_joints[#i].stiffness),
            Role::Damping(i) => quote!(passive_joints[#i].damping),
            Role::Other => quote!(0.0),
        });
        let tail_sums = (m0..n).map(|k| {
            let terms = (k..n).map(|l| quote!(props.inertia[#l]));
            quote!(#(#terms)+*)
        });
        let freq = (p == 1).then(|| {
            quote! {
                /// Natural frequency of the tail with the last motor's torque zero (paper eq. 19),
                /// rad/s: `w_n = sqrt(k_n I*_(n-1) / (I*_n (I*_(n-1) - I*_n)))`.
                #[must_use]
                pub fn natural_frequency(&self) -> f64 {
                    let [i1, i2] = self.tail_inertias;
                    ::flatarm::math::sqrt(self.passive_joints[0].stiffness * i1 / (i2 * (i1 - i2)))
                }
            }
        });
        let ty_doc = doc_attrs(&format!(
            "`{name}`, parametric: the geometry, masses, stiffnesses and damping are run-time values \
             (the description's are [`Self::nominal`]); the balance conditions are checked by [`Self::new`].\n\n\
             Generated by flatarm from `{}`.",
            r.file
        ));
        return quote! {
            #ty_doc
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct #ty_name {
                links: [::flatarm::Link; #n_lit],
                passive_joints: [::flatarm::PassiveJoint; #p_lit],
                static_moments: [f64; #n_lit],
                tail_inertias: [f64; #np1],
                #(#field_docs #fields: f64,)*
            }

            #[allow(dead_code, clippy::all, clippy::pedantic, clippy::nursery)]
            impl #ty_name {
                /// Number of joints `n`.
                pub const DOF: usize = #n_lit;
                /// Number of motors `n - p` (joints `1..=n-p`).
                pub const MOTORS: usize = #motors_lit;
                /// Number of passive joints `p` at the end of the chain.
                pub const PASSIVE: usize = #p_lit;
                /// Gravity along -y, m/s^2 (fixed by the plane of the description).
                pub const GRAVITY: f64 = #grav;
                /// How far (m) a balanced assembly's centre of mass may sit off its joint.
                pub const BALANCE_TOLERANCE: f64 = #tol;
                /// The links of the description.
                pub const NOMINAL_LINKS: [::flatarm::Link; #n_lit] = [#(#links),*];
                /// The passive joints of the description.
                pub const NOMINAL_PASSIVE_JOINTS: [::flatarm::PassiveJoint; #p_lit] = [#(#passive),*];
                #(#law_derivs)*

                /// The robot with the description's parameters.
                pub fn nominal() -> ::core::result::Result<Self, ::flatarm::params::ParamError> {
                    Self::new(Self::NOMINAL_LINKS, Self::NOMINAL_PASSIVE_JOINTS)
                }

                /// A robot with these parameters, if they are physical and keep the arm
                /// differentially flat (the tail balanced within [`Self::BALANCE_TOLERANCE`]).
                /// Balanced static moments are taken as exactly zero, as in the paper.
                pub fn new(
                    links: [::flatarm::Link; #n_lit],
                    passive_joints: [::flatarm::PassiveJoint; #p_lit],
                ) -> ::core::result::Result<Self, ::flatarm::params::ParamError> {
                    let props = ::flatarm::params::check(&links, &passive_joints, Self::GRAVITY, Self::BALANCE_TOLERANCE)?;
                    Ok(Self {
                        static_moments: props.static_moment,
                        tail_inertias: [#(#tail_sums),*],
                        #(#fields: #values,)*
                        links,
                        passive_joints,
                    })
                }

                /// The links.
                pub fn links(&self) -> &[::flatarm::Link; #n_lit] {
                    &self.links
                }

                /// The passive joints.
                pub fn passive_joints(&self) -> &[::flatarm::PassiveJoint; #p_lit] {
                    &self.passive_joints
                }

                /// Static moments `S_k`, kg m, as given (the tail's are within tolerance).
                pub fn static_moments(&self) -> &[f64; #n_lit] {
                    &self.static_moments
                }

                /// Tail inertias `I*_k = J_k + ... + J_n` for the last p+1 links, kg m^2.
                pub fn tail_inertias(&self) -> &[f64; #np1] {
                    &self.tail_inertias
                }

                #freq
                #(#fns)*
            }

            impl ::flatarm::FlatRobot for #ty_name {
                fn spec(&self) -> ::flatarm::Spec<'_> {
                    ::flatarm::Spec { name: #name, links: &self.links, passive: &self.passive_joints, gravity: Self::GRAVITY }
                }
                fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
                    ::flatarm::math::copy_into(m, self.mass_matrix(&::flatarm::math::array(q)).as_flattened());
                }
                fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
                    ::flatarm::math::copy_into(b, &self.coriolis(&::flatarm::math::array(q), &::flatarm::math::array(qd)));
                }
                fn gravity(&self, q: &[f64], g: &mut [f64]) {
                    ::flatarm::math::copy_into(g, &self.gravity(&::flatarm::math::array(q)));
                }
                fn tip(&self, q: &[f64]) -> [f64; 2] {
                    self.tip(&::flatarm::math::array(q))
                }
                fn motor_torques(&self, proximal: &[[f64; 3]], tail_torque: f64, tail_angle: f64, tau: &mut [f64]) {
                    let prox: [[f64; 3]; #m0_lit] = ::flatarm::math::rows(proximal);
                    ::flatarm::math::copy_into(tau, &self.proximal_torques(&prox, tail_torque, tail_angle));
                }
            }
        };
    }
    quote! {
        #type_doc
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty_name;

        #[allow(dead_code, clippy::all, clippy::pedantic, clippy::nursery)]
        impl #ty_name {
            /// Number of joints `n`.
            pub const DOF: usize = #n_lit;
            /// Number of motors `n - p` (joints `1..=n-p`).
            pub const MOTORS: usize = #motors_lit;
            /// Number of passive joints `p` at the end of the chain.
            pub const PASSIVE: usize = #p_lit;
            /// The links as described, from the base out.
            pub const LINKS: [::flatarm::Link; #n_lit] = [#(#links),*];
            /// The passive joints `n-p+1 ..= n`.
            pub const PASSIVE_JOINTS: [::flatarm::PassiveJoint; #p_lit] = [#(#passive),*];
            /// Gravity along -y, m/s^2.
            pub const GRAVITY: f64 = #grav;
            /// Static moments `S_k = m_k a_Gk - m_ck a_ck + D_k a_k` as described, kg m: the balance
            /// residuals (the tail's are within tolerance and taken as zero in the model).
            pub const STATIC_MOMENTS: [f64; #n_lit] = [#(#s_vals),*];
            /// Tail inertias `I*_k = J_k + ... + J_n` for the last p+1 links (paper eq. 2:
            /// `I*_(n-1)`, `I*_n` for one passive joint), kg m^2.
            pub const TAIL_INERTIAS: [f64; #np1] = [#(#tail_inertias),*];
            #freq
            #(#law_derivs)*
            #(#symbols)*
            #(#fns)*
        }

        impl ::flatarm::FlatRobot for #ty_name {
            fn spec(&self) -> ::flatarm::Spec<'_> {
                ::flatarm::Spec { name: #name, links: &Self::LINKS, passive: &Self::PASSIVE_JOINTS, gravity: Self::GRAVITY }
            }
            fn mass_matrix(&self, q: &[f64], m: &mut [f64]) {
                ::flatarm::math::copy_into(m, Self::mass_matrix(&::flatarm::math::array(q)).as_flattened());
            }
            fn coriolis(&self, q: &[f64], qd: &[f64], b: &mut [f64]) {
                ::flatarm::math::copy_into(b, &Self::coriolis(&::flatarm::math::array(q), &::flatarm::math::array(qd)));
            }
            fn gravity(&self, q: &[f64], g: &mut [f64]) {
                ::flatarm::math::copy_into(g, &Self::gravity(&::flatarm::math::array(q)));
            }
            fn tip(&self, q: &[f64]) -> [f64; 2] {
                Self::tip(&::flatarm::math::array(q))
            }
            fn motor_torques(&self, proximal: &[[f64; 3]], tail_torque: f64, tail_angle: f64, tau: &mut [f64]) {
                let prox: [[f64; 3]; #m0_lit] = ::flatarm::math::rows(proximal);
                ::flatarm::math::copy_into(tau, &Self::proximal_torques(&prox, tail_torque, tail_angle));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::float_lit;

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
}
