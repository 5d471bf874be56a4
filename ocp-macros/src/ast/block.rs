//! Statement blocks of `dynamics`, `minimize`, `subject_to` and `terminal_constraints`:
//! statements and `for` loops, nested freely. A statement is read by its shape (`a = b;`,
//! `a += b;`, `a in r;`, `a;` where `a` may be a comparison); what each section accepts is
//! decided when it is lowered. New statement forms (`let name = e;`, a constraint's trailing
//! `, soft(…)`) are parsed here.

use super::expr::{self, Spans};
use super::{Expr, semi, skip_item};
use crate::ctxt::Ctxt;
use proc_macro2::Span;
use syn::parse::ParseStream;
use syn::{Ident, Token, braced};

/// The statements of one block.
pub struct Body {
    pub stmts: Vec<Stmt>,
}

/// A loop variable with its range, `i in lo..hi` or `i in lo..=hi`.
pub struct ForVar {
    pub name: Ident,
    pub range: Expr,
}

/// One statement of a block.
pub enum Stmt {
    /// `for i in a..b, j in c..d { … }`.
    For { vars: Vec<ForVar>, body: Body },
    /// `lhs = rhs;` (equations).
    Assign { lhs: Expr, eq: Span, rhs: Expr },
    /// `lhs += rhs;` (cost terms).
    AddAssign { lhs: Expr, rhs: Expr },
    /// `expr;` (constraints, as comparisons).
    Expr(Expr),
    /// `expr in lo..=hi;`.
    In { expr: Expr, range: Expr },
    /// `let name = value;`, or `let name[i] = value;` (a member of a family) inside
    /// `for i in …`.
    Let {
        kw: Span,
        name: Ident,
        index: Option<Expr>,
        value: Expr,
    },
}

impl Stmt {
    /// The tokens of the statement, for errors about it as a whole.
    pub fn spans(&self) -> Spans {
        match self {
            Stmt::For { vars, .. } => {
                Spans::one(vars.first().map_or_else(Span::call_site, |v| v.name.span()))
            }
            Stmt::Assign { lhs, rhs, .. }
            | Stmt::AddAssign { lhs, rhs, .. }
            | Stmt::In {
                expr: lhs,
                range: rhs,
            } => Spans {
                lo: lhs.spans().lo,
                hi: rhs.spans().hi,
            },
            Stmt::Expr(e) => e.spans(),
            Stmt::Let { kw, value, .. } => Spans {
                lo: *kw,
                hi: value.spans().hi,
            },
        }
    }
}

/// Most `for` loops one block may nest (the parser and the unrolling recurse once per level).
pub const MAX_LOOP_DEPTH: usize = 64;

impl Body {
    /// Parses `{ … }`, collecting statement errors in `cx` and resuming after each.
    pub fn parse_braced(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        Self::nested(input, cx, 0)
    }

    fn nested(input: ParseStream, cx: &Ctxt, depth: usize) -> syn::Result<Self> {
        let content;
        braced!(content in input);
        Ok(Self::parse_stmts(&content, cx, depth))
    }

    fn parse_stmts(input: ParseStream, cx: &Ctxt, depth: usize) -> Self {
        let mut stmts = Vec::new();
        while !input.is_empty() {
            match Stmt::parse(input, cx, depth) {
                Ok(s) => stmts.push(s),
                Err(e) => {
                    cx.push(e);
                    skip_item(input);
                }
            }
        }
        Body { stmts }
    }
}

impl Stmt {
    /// Parses one statement (a `for` loop with its body, or a statement up to its `;`).
    pub(crate) fn parse(input: ParseStream, cx: &Ctxt, depth: usize) -> syn::Result<Self> {
        if input.peek(Token![let]) {
            let kw: Token![let] = input.parse()?;
            let name: Ident = input.parse()?;
            let index = if input.peek(syn::token::Bracket) {
                let content;
                syn::bracketed!(content in input);
                let ix = expr::parse(&content)?;
                if !content.is_empty() {
                    return Err(content.error("expected `]` after the index"));
                }
                Some(ix)
            } else {
                None
            };
            if !input.peek(Token![=]) || input.peek(Token![==]) {
                return Err(input.error(
                    "expected `=`: a `let` names an expression, as in `let name = expression;`",
                ));
            }
            input.parse::<Token![=]>()?;
            let value = expr::parse(input)?;
            semi(input, cx, |_| true)?;
            return Ok(Stmt::Let {
                kw: kw.span,
                name,
                index,
                value,
            });
        }
        if input.peek(Token![for]) {
            let kw: Token![for] = input.parse()?;
            if depth >= MAX_LOOP_DEPTH {
                return Err(syn::Error::new(
                    kw.span,
                    format!("`for` loops nest more than {MAX_LOOP_DEPTH} deep here"),
                ));
            }
            let mut vars = Vec::new();
            loop {
                let name: Ident = input.parse()?;
                input.parse::<Token![in]>()?;
                let range = expr::parse(input)?;
                vars.push(ForVar { name, range });
                if input.peek(Token![,]) {
                    input.parse::<Token![,]>()?;
                } else {
                    break;
                }
            }
            let body = Body::nested(input, cx, depth + 1)?;
            return Ok(Stmt::For { vars, body });
        }
        let lhs = expr::parse(input)?;
        let stmt = if input.peek(Token![+=]) {
            input.parse::<Token![+=]>()?;
            let rhs = expr::parse(input)?;
            Stmt::AddAssign { lhs, rhs }
        } else if input.peek(Token![=]) && !input.peek(Token![=>]) {
            let eq: Token![=] = input.parse()?;
            let rhs = expr::parse(input)?;
            Stmt::Assign {
                lhs,
                eq: eq.span,
                rhs,
            }
        } else if input.peek(Token![-=]) || input.peek(Token![*=]) || input.peek(Token![/=]) {
            return Err(input.error("expected `+=`: cost terms are summed, as in `stage += -e;`"));
        } else if input.peek(Token![in]) {
            input.parse::<Token![in]>()?;
            let range = expr::parse(input)?;
            Stmt::In { expr: lhs, range }
        } else {
            Stmt::Expr(lhs)
        };
        if input.peek(Token![,]) && input.peek2(crate::kw::soft) {
            input.parse::<Token![,]>()?;
            let soft: crate::kw::soft = input.parse()?;
            cx.error_at(
                soft.span,
                "soft constraints (`, soft(…)`) are not supported yet; write the constraint without it",
            );
            if input.peek(syn::token::Paren) {
                let _args: proc_macro2::TokenTree = input.parse()?;
            }
        }
        semi(input, cx, |_| true)?;
        Ok(stmt)
    }
}
