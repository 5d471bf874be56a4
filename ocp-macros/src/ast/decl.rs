//! Declarations and settings: `const`, `states`/`controls`/`params`, `integrator`. (`horizon`,
//! `dt` and `hessian` are one token or expression each, read in `Item::parse`.)

use super::{DtValue, Expr, Item, expr};
use crate::kw;
use proc_macro2::Span;
use syn::parse::ParseStream;
use syn::{Ident, Token, bracketed, parenthesized};

/// Which kind of variable a declaration introduces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarKind {
    State,
    Control,
    Param,
    /// A decision variable with one value for the whole horizon (`globals [..]`).
    Global,
}

impl VarKind {
    /// Singular noun, for messages.
    pub fn noun(self) -> &'static str {
        match self {
            VarKind::State => "state",
            VarKind::Control => "control",
            VarKind::Param => "param",
            VarKind::Global => "global",
        }
    }
}

/// A `states`/`controls`/`params` declaration: `[a, b]` or the family `[a, b; K]`.
pub struct VarDecl {
    pub kind: VarKind,
    pub names: Vec<Ident>,
    pub count: Option<Expr>,
}

/// `NAME = value` (an optional `: type` is read and ignored: every constant is a number).
pub fn constant(input: ParseStream) -> syn::Result<Item> {
    let name: Ident = input.parse()?;
    if input.peek(Token![:]) {
        input.parse::<Token![:]>()?;
        input.parse::<syn::Type>()?;
    }
    input.parse::<Token![=]>()?;
    let value = expr::parse(input)?;
    Ok(Item::Const { name, value })
}

/// `[a, b, c]` or `[a, b; K]`.
pub fn vars(input: ParseStream, kind: VarKind) -> syn::Result<VarDecl> {
    let content;
    bracketed!(content in input);
    let mut names = Vec::new();
    let mut count = None;
    while !content.is_empty() {
        names.push(content.parse::<Ident>()?);
        if content.peek(Token![,]) {
            content.parse::<Token![,]>()?;
        } else if content.peek(Token![;]) {
            content.parse::<Token![;]>()?;
            count = Some(expr::parse(&content)?);
            if !content.is_empty() {
                return Err(content.error("expected `]` after the family size"));
            }
        } else if !content.is_empty() {
            return Err(content.error("expected `,`, `;` or `]`"));
        }
    }
    Ok(VarDecl { kind, names, count })
}

/// The value of `dt`: an expression (`0.05`, `geometric(0.05, 1.1)`, a param), or a list
/// `[0.05, 0.1, …]`, one interval per entry.
pub fn dt(input: ParseStream, kw: Span) -> syn::Result<Item> {
    if !input.peek(syn::token::Bracket) {
        let value = DtValue::Expr(expr::parse(input)?);
        return Ok(Item::Dt { kw, value });
    }
    let content;
    let bracket = bracketed!(content in input);
    let mut values = Vec::new();
    while !content.is_empty() {
        values.push(expr::parse(&content)?);
        if content.peek(Token![,]) {
            content.parse::<Token![,]>()?;
        } else if !content.is_empty() {
            return Err(content.error("expected `,` or `]`"));
        }
    }
    let value = DtValue::List(values, bracket.span.join());
    Ok(Item::Dt { kw, value })
}

/// `free in lo..=hi` after `time`: the final time is a variable with these bounds.
/// A missing `free` is reported and the rest read, so that the problem's other checks (no
/// `dt` needed) still know the final time is free.
pub fn time(input: ParseStream, kw: Span, cx: &crate::ctxt::Ctxt) -> syn::Result<Item> {
    if input.peek(kw::free) {
        input.parse::<kw::free>()?;
    } else {
        cx.push(input.error("expected `time free in lo..=hi;`"));
    }
    input
        .parse::<Token![in]>()
        .map_err(|e| syn::Error::new(e.span(), "expected `in lo..=hi` after `time free`"))?;
    let range = expr::parse(input)?;
    Ok(Item::Time { kw, range })
}

/// `rk4`, `euler`, `gauss`, `radau`, with optional settings `(name = value, …)`: `steps = M`,
/// and `stages = s` for the implicit methods (checked in lowering).
pub fn integrator(input: ParseStream, kw: Span) -> syn::Result<Item> {
    let method: Ident = input.parse()?;
    let mut settings = Vec::new();
    if input.peek(syn::token::Paren) {
        let content;
        parenthesized!(content in input);
        while !content.is_empty() {
            let name: Ident = content
                .parse()
                .map_err(|e| syn::Error::new(e.span(), "expected `steps = M` or `stages = s`"))?;
            content
                .parse::<Token![=]>()
                .map_err(|e| syn::Error::new(e.span(), format!("expected `=` after `{name}`")))?;
            settings.push((name, expr::parse(&content)?));
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>().map_err(|e| {
                syn::Error::new(e.span(), "expected `,` or `)` after an integrator setting")
            })?;
        }
    }
    Ok(Item::Integrator {
        kw,
        method,
        settings,
    })
}
