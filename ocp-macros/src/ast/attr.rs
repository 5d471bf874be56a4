//! The attributes of a problem: its doc comments, and `#[ocp(crate = path)]`, the path by
//! which generated code names the runtime (serde's `#[serde(crate = "…")]`), for a crate that
//! re-exports `ocp!` from a macro of its own.

use crate::ctxt::Ctxt;
use proc_macro2::TokenStream;
use quote::{ToTokens, quote};
use syn::parse::ParseStream;
use syn::{Attribute, LitStr};

/// What the attributes of one problem say.
pub struct Attrs {
    pub docs: Vec<Attribute>,
    /// The path of the runtime crate as written, `None` for `::ocp_runtime`.
    pub runtime: Option<syn::Path>,
}

impl Attrs {
    /// Parses the outer attributes before `problem`, reporting those it does not know.
    pub fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let mut out = Attrs {
            docs: Vec::new(),
            runtime: None,
        };
        for attr in input.call(Attribute::parse_outer)? {
            if attr.path().is_ident("doc") {
                out.docs.push(attr);
            } else if attr.path().is_ident("ocp") {
                let parsed = attr.parse_nested_meta(|meta| {
                    if !meta.path.is_ident("crate") {
                        return Err(meta.error("expected `crate = path::to::ocp_runtime`"));
                    }
                    let value = meta.value()?;
                    let path = if value.peek(LitStr) {
                        value.parse::<LitStr>()?.parse::<syn::Path>()?
                    } else {
                        value.call(syn::Path::parse_mod_style)?
                    };
                    if out.runtime.is_some() {
                        return Err(meta.error("`crate` is given twice"));
                    }
                    out.runtime = Some(path);
                    Ok(())
                });
                if let Err(e) = parsed {
                    cx.push(e);
                }
            } else {
                cx.error(
                    &attr,
                    "only doc comments and `#[ocp(crate = …)]` are supported on a problem",
                );
            }
        }
        Ok(out)
    }

    /// The runtime's path as seen from `depth` modules below the invocation: a path relative
    /// to the invocation's module (`self::…`, `super::…`) gets that many `super::` more.
    pub fn runtime(&self, depth: usize) -> TokenStream {
        let Some(path) = &self.runtime else {
            return quote!(::ocp_runtime);
        };
        let relative = path.leading_colon.is_none()
            && path
                .segments
                .first()
                .is_some_and(|s| s.ident == "self" || s.ident == "super");
        if !relative {
            return path.to_token_stream();
        }
        let mut out = TokenStream::new();
        for _ in 0..depth {
            out.extend(quote!(super::));
        }
        let mut segments = path.segments.iter().peekable();
        if segments.peek().is_some_and(|s| s.ident == "self") {
            segments.next();
        }
        let rest: Vec<_> = segments.collect();
        out.extend(quote!(#(#rest)::*));
        out
    }
}
