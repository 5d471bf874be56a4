//! The stage functions of a fixed nonuniform grid: each body reads the interval `dt[0]` (the
//! graph's [`Var::Dt`](crate::graph::Var::Dt)), bound to the grid's entry for stage `k` in the
//! `*_at` forms and to interval 0 in the plain forms, which call them.

use super::body::local;
use super::signature::Types;
use crate::lower::Model;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use syn::punctuated::Punctuated;

/// The trait's stage functions that have a form for stage `k`.
const STAGE_FNS: [&str; 7] = [
    "dynamics",
    "dynamics_sens",
    "dynamics_failure",
    "stage_cost",
    "stage_cost_grad",
    "stage_cost_hess",
    "stage_lagrangian_hess",
];

/// Whether the model is on a fixed nonuniform grid.
pub fn nonuniform(m: &Model) -> bool {
    !m.grid.is_empty()
}

/// The `Problem` constants of the grid: `GRID` on a nonuniform one, `DT_PARAM` with `dt h;`.
pub fn consts(m: &Model) -> Vec<(&'static str, TokenStream, TokenStream)> {
    let mut out = Vec::new();
    if nonuniform(m) {
        let v = m.grid.iter().map(|&v| super::body::float(v));
        out.push((
            "GRID",
            quote!(&'static [::core::primitive::f64]),
            quote!(&[#(#v),*]),
        ));
    }
    if let Some(j) = m.dt_param {
        out.push((
            "DT_PARAM",
            quote!(::core::option::Option<::core::primitive::usize>),
            quote!(::core::option::Option::Some(#j)),
        ));
    }
    out
}

/// The binding of the interval that a body of a nonuniform grid reads: stage `k`'s, or with
/// `k == None` interval 0.
pub fn prelude(problem: &TokenStream, k: Option<&syn::Ident>) -> TokenStream {
    let dt = local("dt");
    let at = match k {
        Some(k) => quote!(#k),
        None => quote!(0),
    };
    quote!(let #dt: [::core::primitive::f64; 1] = [<Self as #problem>::GRID[#at]];)
}

/// The trait's function `name` with its `params` and `ret` and `body`: on a nonuniform grid
/// its `*_at` form with the body and the plain form calling it for interval 0 (or, for the
/// other functions, the body as is).
pub fn trait_fn(
    m: &Model,
    problem: &TokenStream,
    name: &str,
    (params, ret): (TokenStream, TokenStream),
    body: TokenStream,
) -> TokenStream {
    let f = format_ident!("{}", name);
    if !nonuniform(m) || !STAGE_FNS.contains(&name) {
        return quote! {
            #[inline]
            fn #f(#params) -> #ret { #body }
        };
    }
    let at = format_ident!("{}_at", name);
    let k = local("k");
    let args = arg_names(&params);
    let prelude = prelude(problem, Some(&k));
    quote! {
        #[inline]
        fn #at(#k: ::core::primitive::usize, #params) -> #ret { #prelude #body }
        #[inline]
        fn #f(#params) -> #ret { <Self as #problem>::#at(0, #(#args),*) }
    }
}

/// Without `hessian exact;` the Lagrangian Hessian of stage `k` is its weighted cost Hessian.
pub fn gauss_newton_lagrangian(m: &Model, t: &Types, exact: bool) -> TokenStream {
    if !nonuniform(m) || exact {
        return TokenStream::new();
    }
    let Types {
        X,
        U,
        P,
        G,
        Mxx,
        Mux,
        Muu,
        problem,
        ..
    } = t;
    let (k, x, u, p, lam, mu) = (
        local("k"),
        local("x"),
        local("u"),
        local("p"),
        local("lam"),
        local("mu"),
    );
    let (q, s, r) = (local("Q"), local("S"), local("R"));
    quote! {
        #[inline]
        fn stage_lagrangian_hess_at(
            #k: ::core::primitive::usize,
            #x: &#X,
            #u: &#U,
            #p: &#P,
            #lam: &#X,
            #mu: &#G,
            #q: &mut #Mxx,
            #s: &mut #Mux,
            #r: &mut #Muu,
        ) {
            let _ = (#lam, #mu);
            <Self as #problem>::stage_cost_hess_at(#k, #x, #u, #p, #q, #s, #r)
        }
    }
}

/// The names of a parameter list `a: A, b: B`.
fn arg_names(params: &TokenStream) -> Vec<TokenStream> {
    let parser = Punctuated::<syn::FnArg, syn::Token![,]>::parse_terminated;
    let args = syn::parse::Parser::parse2(parser, params.clone())
        .expect("generated parameter lists parse");
    args.iter()
        .map(|a| match a {
            syn::FnArg::Typed(t) => {
                let pat = &t.pat;
                quote!(#pat)
            }
            syn::FnArg::Receiver(_) => quote!(self),
        })
        .collect()
}
