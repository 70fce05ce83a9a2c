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
    let flat = ident(&c.flat);
    let tail_call = call(quote!(#tail), quote!(#flat));
    let angle = match c.tail_angle {
        Some(id) => {
            // The tail angle from the flat output alone, in a block of its own bindings.
            let flat_only = Function {
                name: String::new(),
                doc: String::new(),
                args: f
                    .args
                    .iter()
                    .filter(|a| a.name == c.flat)
                    .cloned()
                    .collect(),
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
