//! One derived function as a Rust `fn`: its signature, doc comment and body, or for a law's motor
//! torques the call of the recursion on the law's tail torque.

use super::printer::{body, doc_attrs, ident, ty};
use crate::derive::{Composed, Function, Shape};
use crate::expr::{Graph, Id};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// `proximal_torques(proximal, tail_torque_<law>(z), th_m0)`: the recursion written once, in
/// `proximal_torques`, and the law's tail torque in its own function, both inlined by the compiler.
fn composed(g: &Graph, f: &Function, c: &Composed, n: usize, parametric: bool) -> TokenStream {
    let call = |name: TokenStream, args: TokenStream| {
        if parametric {
            quote!(self.#name(#args))
        } else {
            quote!(Self::#name(#args))
        }
    };
    let (tail, flat, tail_angle) = match c {
        Composed::Recursion {
            tail,
            flat,
            tail_angle,
        } => (ident(tail), ident(flat), *tail_angle),
        Composed::Prefilter { coefficients } => {
            return prefilter(g, f, coefficients, n, parametric);
        }
        Composed::Filtered {
            callee,
            prefilter,
            with_proximal,
        } => {
            let (callee, prefilter) = (ident(callee), ident(prefilter));
            let w = call(quote!(#prefilter), quote!(z));
            let args = if *with_proximal {
                quote!(&#w, proximal)
            } else {
                quote!(&#w)
            };
            return call(quote!(#callee), args);
        }
        Composed::FromExact { callee, w, outputs } => {
            // The robust law's signal over the exact law's outputs `w` and the free derivatives.
            let over_w = Function {
                name: String::new(),
                doc: String::new(),
                args: std::iter::once(w.clone())
                    .chain(f.args.iter().skip(3).cloned())
                    .collect(),
                result: f.result,
                outputs: outputs.clone(),
                composed: None,
            };
            let b = body(g, &over_w, n, parametric);
            let callee = ident(callee);
            let c = call(quote!(#callee), quote!(q, qd, tau));
            return quote! {
                // w: the exact law's flat output, (D(s) / D(0))^(R-1) z.
                let w = &#c;
                #b
            };
        }
        Composed::ForwardDynamics => {
            let m = call(quote!(mass_matrix), quote!(q));
            let b = call(quote!(coriolis), quote!(q, qd));
            let gr = call(quote!(gravity), quote!(q));
            let s = call(quote!(passive_torques), quote!(q, qd));
            return quote! {
                ::flatarm::math::proximal_from_state(#m, &#b, &#gr, &#s, q, qd, tau)
            };
        }
    };
    let tail_call = call(quote!(#tail), quote!(#flat));
    let angle = match tail_angle {
        Some(id) => {
            // The tail angle from the flat output alone, in a block of its own bindings.
            let flat_only = Function {
                name: String::new(),
                doc: String::new(),
                args: f.args.iter().filter(|a| flat == a.name).cloned().collect(),
                result: Shape::Scalar,
                outputs: vec![id],
                composed: None,
            };
            let b = body(g, &flat_only, n, parametric);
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

/// The name of the constant that holds a pre-filter's coefficients.
fn prefilter_const(f: &Function) -> proc_macro2::Ident {
    ident(&f.name.to_uppercase())
}

/// The coefficients `[F_0, ..., F_d]` of a pre-filter as one array expression (with the `let`s
/// of their shared parts).
fn coefficients_expr(g: &Graph, coefficients: &[Id], n: usize, parametric: bool) -> TokenStream {
    let f = Function {
        name: String::new(),
        doc: String::new(),
        args: Vec::new(),
        result: Shape::Vector(coefficients.len()),
        outputs: coefficients.to_vec(),
        composed: None,
    };
    body(g, &f, n, parametric)
}

/// A pre-filter's body: `w^(i) = z^(i) + F_1 z^(i+1) + ... + F_d z^(i+d)` for every `i`, the
/// coefficients `F` named once.
fn prefilter(
    g: &Graph,
    f: &Function,
    coefficients: &[Id],
    n: usize,
    parametric: bool,
) -> TokenStream {
    let coefficients_of = if parametric {
        let c = coefficients_expr(g, coefficients, n, parametric);
        quote!({ #c })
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
        match g.const_value(c) {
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

/// The constant `PREFILTER_<LAW>` of a fixed robot's pre-filter, emitted before its function.
fn prefilter_constant(g: &Graph, f: &Function, n: usize) -> Option<TokenStream> {
    let Some(Composed::Prefilter { coefficients }) = &f.composed else {
        return None;
    };
    let name = prefilter_const(f);
    let len = proc_macro2::Literal::usize_unsuffixed(coefficients.len());
    let value = coefficients_expr(g, coefficients, n, false);
    let doc = doc_attrs(&format!(
        "The coefficients `F_0 ..= F_{}` of [`Self::{}`]: the polynomial `(D(s) / D(0))^(R-1)` in \
         `s`, lowest power first.",
        coefficients.len() - 1,
        f.name
    ));
    // A block only when shared parts are bound first.
    let value = if value.to_string().starts_with("let ") {
        quote!({ #value })
    } else {
        value
    };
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
    let body = match &f.composed {
        None => body(g, f, n, parametric),
        Some(c) => composed(g, f, c, n, parametric),
    };
    let receiver = if parametric { quote!(&self,) } else { quote!() };
    if let Some(filled) = filled_matrix(g, f, &doc, parametric) {
        // The body computes the O(n) parts: `<name>_parts` holds it, two functions write the entries.
        let params: Vec<TokenStream> = params.collect();
        return filled.emit(&name, receiver, &params, ret, body);
    }
    let doc = doc_attrs(&doc);
    let constant = (!parametric).then(|| prefilter_constant(g, f, n)).flatten();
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
