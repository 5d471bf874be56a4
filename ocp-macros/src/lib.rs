//! The `ocp!` macro: a nonlinear optimal control problem written symbolically, compiled to
//! straight-line Rust with exact derivatives. Use it through `ocp-runtime`, which re-exports it
//! and documents the language.

mod ast;
mod ctxt;
mod differentiate;
mod discretize;
mod emit;
mod expand;
#[cfg(test)]
mod fuzz;
mod graph;
mod kw;
mod lower;

/// Declares one or more optimal control problems; see the `ocp-runtime` crate for the language.
#[proc_macro]
pub fn ocp(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand::expand(input.into()).into()
}
