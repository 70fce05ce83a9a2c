//! `flat_robot!`: a thin proc macro over `flatarm-codegen` (work in progress).
use proc_macro::TokenStream;

/// Expands a robot YAML file into a flat robot type (work in progress).
#[proc_macro]
pub fn flat_robot(input: TokenStream) -> TokenStream {
    let _ = input;
    "compile_error!(\"flat_robot! is not implemented yet\");".parse().unwrap_or_default()
}
