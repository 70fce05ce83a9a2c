//! One derived function as a Rust `fn`: its signature, doc comment and body, or for a law's motor
//! torques the call of the recursion on the law's tail torque.

use super::printer::{body, doc_attrs, ident, ty};
use crate::derive::{Arg, Composed, Function, Shape};
use crate::expr::{Graph, Id};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// What every emitted body needs: the graph, the arm's size and whether the named constants are
/// fields of `self`.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    g: &'a Graph,
    n: usize,
    parametric: bool,
}

impl Ctx<'_> {
    /// `self.name(args)` or `Self::name(args)`.
    fn call(self, name: &str, args: TokenStream) -> TokenStream {
        let name = ident(name);
        if self.parametric {
            quote!(self.#name(#args))
        } else {
            quote!(Self::#name(#args))
        }
    }

    /// The bindings and result expression that compute `outputs` from `args` alone.
    fn body_of(self, args: Vec<Arg>, result: Shape, outputs: Vec<Id>) -> TokenStream {
        let f = Function {
            name: String::new(),
            doc: String::new(),
            args,
            result,
            outputs,
            composed: None,
        };
        body(self.g, &f, self.n, self.parametric)
    }
}

/// The body of a function written as calls of others.
fn composed(cx: Ctx<'_>, f: &Function, c: &Composed) -> TokenStream {
    match c {
        Composed::Recursion {
            tail,
            flat,
            tail_angle,
        } => recursion(cx, f, tail, flat, *tail_angle),
        Composed::Prefilter { coefficients } => prefilter(cx, f, coefficients),
        Composed::Filtered {
            callee,
            prefilter,
            with_proximal,
        } => {
            let w = cx.call(prefilter, quote!(z));
            let args = if *with_proximal {
                quote!(&#w, proximal)
            } else {
                quote!(&#w)
            };
            cx.call(callee, args)
        }
        Composed::FromExact {
            callee,
            prefilter,
            coefficients,
            exact,
        } => from_exact(cx, f, callee, (prefilter, coefficients), *exact),
        Composed::ForwardDynamics => {
            let m = cx.call("mass_matrix", quote!(q));
            let b = cx.call("coriolis", quote!(q, qd));
            let gr = cx.call("gravity", quote!(q));
            let s = cx.call("passive_torques", quote!(q, qd));
            quote! {
                ::flatarm::math::proximal_from_state(#m, &#b, &#gr, &#s, q, qd, tau)
            }
        }
    }
}

/// `proximal_torques(proximal, tail_torque_<law>(z), th_m0)`: the recursion written once, in
/// `proximal_torques`, and the law's tail torque in its own function, both inlined by the
/// compiler; the tail angle only where gravity needs it.
fn recursion(
    cx: Ctx<'_>,
    f: &Function,
    tail: &str,
    flat: &str,
    tail_angle: Option<Id>,
) -> TokenStream {
    let flat_arg = ident(flat);
    let tail_call = cx.call(tail, quote!(#flat_arg));
    let Some(id) = tail_angle else {
        return cx.call("proximal_torques", quote!(proximal, #tail_call, 0.0));
    };
    // The tail angle from the flat output alone, in a block of its own bindings.
    let args = f.args.iter().filter(|a| a.name == flat).cloned().collect();
    let angle = cx.body_of(args, Shape::Scalar, vec![id]);
    let prox = cx.call("proximal_torques", quote!(proximal, #tail_call, tail_angle));
    quote! {
        let tail_angle = { #angle };
        #prox
    }
}

/// The name of the constant that holds a pre-filter's coefficients.
fn prefilter_const(f: &Function) -> proc_macro2::Ident {
    ident(&f.name.to_uppercase())
}

/// The coefficients `[F_0, ..., F_d]` of a pre-filter as one array expression (with the `let`s
/// of their shared parts).
fn coefficients_expr(cx: Ctx<'_>, coefficients: &[Id]) -> TokenStream {
    let value = cx.body_of(
        Vec::new(),
        Shape::Vector(coefficients.len()),
        coefficients.to_vec(),
    );
    // A block only when shared parts are bound first.
    if value.to_string().starts_with("let ") {
        quote!({ #value })
    } else {
        value
    }
}

/// A pre-filter's body: `w^(i) = z^(i) + F_1 z^(i+1) + ... + F_d z^(i+d)` for every `i`, the
/// coefficients `F` named once.
fn prefilter(cx: Ctx<'_>, f: &Function, coefficients: &[Id]) -> TokenStream {
    let coefficients_of = if cx.parametric {
        coefficients_expr(cx, coefficients)
    } else {
        let name = prefilter_const(f);
        quote!(Self::#name)
    };
    let terms = coefficients.iter().enumerate().filter_map(|(m, &c)| {
        let at = if m == 0 {
            quote!(z[i])
        } else {
            let m = proc_macro2::Literal::usize_unsuffixed(m);
            quote!(z[i + #m])
        };
        match cx.g.const_value(c) {
            Some(0.0) => None,
            Some(1.0) => Some(at),
            _ => {
                let m = proc_macro2::Literal::usize_unsuffixed(m);
                Some(quote!(f[#m] * #at))
            }
        }
    });
    quote! {
        let f = #coefficients_of;
        ::core::array::from_fn(|i| #(#terms)+*)
    }
}

/// A robust law's flat outputs from a state: the exact law's `w`, then the pre-filter undone
/// from the top over the `free` highest derivatives, `z^(j) = w^(j) - sum_(m >= 1) F_m z^(j+m)`.
fn from_exact(
    cx: Ctx<'_>,
    f: &Function,
    callee: &str,
    (prefilter, coefficients): (&str, &[Id]),
    exact: usize,
) -> TokenStream {
    let coefficients_of = if cx.parametric {
        coefficients_expr(cx, coefficients)
    } else {
        let name = ident(&prefilter.to_uppercase());
        quote!(Self::#name)
    };
    let terms = coefficients
        .iter()
        .enumerate()
        .skip(1)
        .filter_map(|(m, &c)| {
            let m = proc_macro2::Literal::usize_unsuffixed(m);
            match cx.g.const_value(c) {
                Some(0.0) => None,
                Some(1.0) => Some(quote!(- z[j + #m])),
                _ => Some(quote!(- f[#m] * z[j + #m])),
            }
        });
    let len = match f.result {
        Shape::Vector(len) => len,
        _ => exact,
    };
    let len = proc_macro2::Literal::usize_unsuffixed(len);
    let low = proc_macro2::Literal::usize_unsuffixed(exact);
    let w = cx.call(callee, quote!(q, qd, tau));
    quote! {
        // w: the exact law's flat output, (D(s) / D(0))^(R-1) z.
        let w = #w;
        let f = #coefficients_of;
        let mut z = [0.0; #len];
        z[#low..].copy_from_slice(free);
        for j in (0..#low).rev() {
            z[j] = w[j] #(#terms)*;
        }
        z
    }
}

/// The constant `PREFILTER_<LAW>` of a fixed robot's pre-filter, emitted before its function.
fn prefilter_constant(cx: Ctx<'_>, f: &Function) -> Option<TokenStream> {
    let Some(Composed::Prefilter { coefficients }) = &f.composed else {
        return None;
    };
    let name = prefilter_const(f);
    let len = proc_macro2::Literal::usize_unsuffixed(coefficients.len());
    let value = coefficients_expr(cx, coefficients);
    let doc = doc_attrs(&format!(
        "The coefficients `F_0 ..= F_{}` of [`Self::{}`]: the polynomial `(D(s) / D(0))^(R-1)` in \
         `s`, lowest power first.",
        coefficients.len() - 1,
        f.name
    ));
    Some(quote! {
        #doc
        pub const #name: [f64; #len] = #value;
    })
}

pub(crate) fn function(g: &Graph, f: &Function, n: usize, parametric: bool) -> TokenStream {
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
    let cx = Ctx { g, n, parametric };
    let body = match &f.composed {
        None => body(g, f, n, parametric),
        Some(c) => composed(cx, f, c),
    };
    let receiver = if parametric { quote!(&self,) } else { quote!() };
    if let Some(filled) = filled_matrix(g, f, &doc, parametric) {
        // The body computes the O(n) parts: `<name>_parts` holds it, two functions write the entries.
        let params: Vec<TokenStream> = params.collect();
        return filled.emit(&name, receiver, &params, ret, body);
    }
    let doc = doc_attrs(&doc);
    let constant = (!parametric).then(|| prefilter_constant(cx, f)).flatten();
    quote! {
        #constant
        #doc
        #[inline]
        #[must_use]
        pub fn #name(#receiver #(#params),*) -> #ret {
            #body
        }
    }
}

/// A symmetric matrix function whose entries a loop writes from O(n) parts (the mass matrix of
/// a large arm, through composite inertias): emitted as `<name>_parts(..) -> [[f64; N]; 6]`
/// with all the work of the derivation, then `<name>(..)`, by value through
/// `::flatarm::math::symmetric_fill`, and `<name>_into(.., m)` through `symmetric_fill_into`,
/// which the `FlatRobot` implementation calls on the caller's slice.
struct FilledMatrix {
    /// The by-value function's doc.
    doc: String,
    /// `N`.
    n: usize,
    /// `self.` or `Self::`.
    parametric: bool,
}

fn filled_matrix(g: &Graph, f: &Function, doc: &str, parametric: bool) -> Option<FilledMatrix> {
    match f.result {
        Shape::Matrix(r, c) if r == c && f.composed.is_none() && g.fill(&f.name).is_some() => {
            Some(FilledMatrix {
                doc: doc.to_string(),
                n: r,
                parametric,
            })
        }
        _ => None,
    }
}

impl FilledMatrix {
    fn emit(
        &self,
        name: &proc_macro2::Ident,
        receiver: TokenStream,
        params: &[TokenStream],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        let (parts, into) = (format_ident!("{name}_parts"), format_ident!("{name}_into"));
        let n = proc_macro2::Literal::usize_unsuffixed(self.n);
        let doc = doc_attrs(&self.doc);
        let parts_doc = doc_attrs(&format!(
            "The O(n) parts of [`Self::{name}`], one array each: `[M_kk, M_1k, px_k, py_k, vx_k, \
             vy_k]` for k = 1..={}; the entries are `M_ik = M_1k - px_i vx_k - py_i vy_k` above \
             the diagonal (`::flatarm::math::symmetric_fill`).",
            self.n
        ));
        let into_doc = doc_attrs(&format!(
            "[`Self::{name}`] written into `m` (every entry), without a new matrix."
        ));
        // The public functions forward their arguments by name (the first token of each).
        let args: Vec<TokenStream> = params
            .iter()
            .map(|p| p.clone().into_iter().take(1).collect())
            .collect();
        let call = if self.parametric {
            quote!(self.#parts(#(#args),*))
        } else {
            quote!(Self::#parts(#(#args),*))
        };
        quote! {
            #parts_doc
            #[inline]
            fn #parts(#receiver #(#params),*) -> [[f64; #n]; 6] {
                #body
            }
            #doc
            #[inline]
            #[must_use]
            pub fn #name(#receiver #(#params),*) -> #ret {
                ::flatarm::math::symmetric_fill(&#call)
            }
            #into_doc
            #[inline]
            pub fn #into(#receiver #(#params,)* m: &mut [[f64; #n]; #n]) {
                ::flatarm::math::symmetric_fill_into(m, &#call);
            }
        }
    }
}
