//! `flat_robot!`: a thin proc macro over [`flatarm_codegen`].
//!
//! It resolves the path literal against the invoking crate's `CARGO_MANIFEST_DIR`, asks the
//! generator for the robot's items, and turns every generator error into a `compile_error!` at the
//! literal's span. All the work (and its tests) lives in `flatarm-codegen`.

use proc_macro::TokenStream;
use quote::quote;
use syn::LitStr;
use syn::parse::{Parse, ParseStream};

/// `"path/to/robot.yaml"` optionally followed by `, parametric`.
struct Args {
    path: LitStr,
    options: flatarm_codegen::Options,
}

impl Parse for Args {
    fn parse(input: ParseStream<'_>) -> syn::Result<Self> {
        let path: LitStr = input.parse()?;
        let mut options = flatarm_codegen::Options::default();
        while input.parse::<Option<syn::Token![,]>>()?.is_some() {
            if input.is_empty() {
                break;
            }
            let word: syn::Ident = input.parse()?;
            match word.to_string().as_str() {
                "parametric" => options.parametric = true,
                other => {
                    return Err(syn::Error::new(
                        word.span(),
                        format!("unknown option `{other}`; the only option is `parametric`"),
                    ));
                }
            }
        }
        Ok(Args { path, options })
    }
}

/// Expands a robot YAML file into a flat robot type with straight-line dynamics.
///
/// ```ignore
/// flatarm::flat_robot!("robots/4dof.yaml");
/// let m = Paper4dof::mass_matrix(&[0.1, 0.2, 0.3, 0.0]);
/// ```
///
/// `flat_robot!("robots/4dof.yaml", parametric)` makes the geometry and masses run-time
/// parameters (`Paper4dof::new(links, passive_joints)` checks the balance and returns a `Result`).
///
/// The path is relative to the crate's manifest directory, or, when it starts with `./` or
/// `../`, to the source file that invokes the macro (as for `include_str!`). An unbalanced design, an invalid
/// field or an unreadable file fails the build with a message naming the file, the field and what
/// would be valid. Editing the YAML file makes cargo expand the macro again.
#[proc_macro]
pub fn flat_robot(input: TokenStream) -> TokenStream {
    let (lit, options) = match syn::parse::<Args>(input) {
        Ok(Args { path, options }) => (path, options),
        Err(e) => {
            let msg = format!(
                "{e}; flat_robot! takes the path of a robot YAML file, e.g. flat_robot!(\"robots/4dof.yaml\")"
            );
            return syn::Error::new(e.span(), msg).to_compile_error().into();
        }
    };
    expand(&lit, options)
        .unwrap_or_else(|e| e.to_compile_error())
        .into()
}

fn expand(
    lit: &LitStr,
    options: flatarm_codegen::Options,
) -> Result<proc_macro2::TokenStream, syn::Error> {
    let rel = lit.value();
    // Like askama, a plain path is relative to the crate's manifest directory; like
    // `include_str!`, a path starting with `./` or `../` is relative to the invoking source file.
    let source_relative = rel.starts_with("./") || rel.starts_with("../");
    let base = if source_relative {
        proc_macro::Span::call_site()
            .local_file()
            .and_then(|f| f.parent().map(std::path::Path::to_path_buf))
            .unwrap_or_default()
    } else {
        std::path::PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default())
    };
    let path = base.join(&rel);
    let model = flatarm_codegen::load_with(&path, &rel, options).map_err(|err| {
        let text = err.to_string();
        let mut errors = text.lines().map(|line| syn::Error::new(lit.span(), line));
        let mut first = errors
            .next()
            .unwrap_or_else(|| syn::Error::new(lit.span(), "invalid robot description"));
        for e in errors {
            first.combine(e);
        }
        first
    })?;
    let items = flatarm_codegen::generate(&model);
    // Stable proc macros cannot emit warnings directly; the use of a deprecated item makes rustc
    // print the message as a warning at the path literal, and the build goes on.
    let warnings = model.warnings.iter().enumerate().map(|(i, w)| {
        let name = quote::format_ident!("FLATARM_WARNING_{}", i, span = lit.span());
        let note = format!("flatarm: {w}");
        quote::quote_spanned! {lit.span()=>
            const _: () = {
                #[deprecated(note = #note)]
                #[allow(non_upper_case_globals)]
                const #name: () = ();
                #name
            };
        }
    });
    // Cargo re-expands the macro when the YAML file changes because the expansion reads it with
    // `include_str!`. The path is either source-relative (as written) or built from the crate's
    // manifest dir at compile time, so no absolute path of this machine is baked into the output.
    let track = if source_relative || std::path::Path::new(&rel).is_absolute() {
        quote!(include_str!(#rel))
    } else {
        let rooted = format!("/{rel}");
        quote!(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), #rooted)))
    };
    Ok(quote! {
        const _: &str = #track;
        #(#warnings)*
        #items
    })
}
