//! Statement blocks of `dynamics`, `minimize`, `subject_to` and `terminal_constraints`:
//! statements and `for` loops, nested freely. A statement is read by its shape (`a = b;`,
//! `a += b;`, `a in r;`, `a;` where `a` may be a comparison); what each section accepts is
//! decided when it is lowered. A constraint's trailing options, `, soft(l1 = a, l2 = b)` and
//! `, between(M)` in either order, wrap the statement they follow.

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
    /// `stmt, soft(l1 = a, l2 = b);`: a constraint made soft.
    Soft { stmt: Box<Stmt>, soft: Soft },
    /// `stmt, between(M);`: a path constraint that also holds at M - 1 points inside each
    /// interval. `kw` is the `between` keyword, `m` the expression in the parentheses.
    Between { stmt: Box<Stmt>, kw: Span, m: Expr },
}

/// The weights of `soft(l1 = a, l2 = b)`; at least one is given.
pub struct Soft {
    /// The `soft` keyword.
    pub kw: Span,
    pub l1: Option<Expr>,
    pub l2: Option<Expr>,
}

impl Soft {
    /// Parses `soft(…)`, the `soft` keyword next. Mistakes inside the parentheses are
    /// recorded in `cx`; the weights read are kept.
    fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let kw: crate::kw::soft = input.parse()?;
        if !input.peek(syn::token::Paren) {
            return Err(input.error(
                "expected `(` after `soft`: give its weights, as in `soft(l1 = 100.0, l2 = 1.0)`",
            ));
        }
        let content;
        let paren = syn::parenthesized!(content in input);
        let mut soft = Soft {
            kw: kw.span,
            l1: None,
            l2: None,
        };
        while !content.is_empty() {
            let name: Ident = content.parse()?;
            content.parse::<Token![=]>()?;
            let value = expr::parse(&content)?;
            let slot = match name.to_string().as_str() {
                "l1" => Some(&mut soft.l1),
                "l2" => Some(&mut soft.l2),
                other => {
                    cx.error(
                        &name,
                        format!("unknown soft-constraint weight `{other}`; expected `l1` or `l2`"),
                    );
                    None
                }
            };
            if let Some(slot) = slot {
                if slot.is_some() {
                    cx.error(&name, format!("the weight `{name}` is given twice"));
                }
                *slot = Some(value);
            }
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>()?;
        }
        if soft.l1.is_none() && soft.l2.is_none() {
            cx.error_at(
                paren.span.join(),
                "`soft` needs a weight: `soft(l1 = a)`, `soft(l2 = b)` or `soft(l1 = a, l2 = b)`",
            );
        }
        Ok(soft)
    }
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
            Stmt::Soft { stmt, .. } | Stmt::Between { stmt, .. } => stmt.spans(),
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
            return Self::parse_let(input, cx);
        }
        if input.peek(Token![for]) {
            return Self::parse_for(input, cx, depth);
        }
        let stmt = Self::parse_shape(input)?;
        let stmt = Self::parse_options(stmt, input, cx)?;
        semi(input, cx, |_| true)?;
        Ok(stmt)
    }

    /// Parses `let name = value;` or `let name[index] = value;`, the `let` next.
    fn parse_let(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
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
        Ok(Stmt::Let {
            kw: kw.span,
            name,
            index,
            value,
        })
    }

    /// Parses `for i in a..b, j in c..d { … }`, the `for` next; the body is parsed at
    /// `depth + 1`.
    fn parse_for(input: ParseStream, cx: &Ctxt, depth: usize) -> syn::Result<Self> {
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
        Ok(Stmt::For { vars, body })
    }

    /// Parses a statement by its shape, `a += b`, `a = b`, `a in r` or `a`, up to its options.
    fn parse_shape(input: ParseStream) -> syn::Result<Self> {
        let lhs = expr::parse(input)?;
        Ok(if input.peek(Token![+=]) {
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
        })
    }

    /// Wraps `stmt` in the options that follow it, `, soft(…)` and `, between(M)` in either
    /// order; an option given twice is recorded in `cx` and skipped.
    fn parse_options(mut stmt: Self, input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let (mut soft_seen, mut between_seen) = (false, false);
        while input.peek(Token![,]) {
            if input.peek2(crate::kw::soft) {
                input.parse::<Token![,]>()?;
                let soft = Soft::parse(input, cx)?;
                if soft_seen {
                    cx.error_at(soft.kw, "`soft(…)` is given twice for this constraint");
                    continue;
                }
                soft_seen = true;
                stmt = Stmt::Soft {
                    stmt: Box::new(stmt),
                    soft,
                };
            } else if input.peek2(crate::kw::between) {
                input.parse::<Token![,]>()?;
                let (kw, m) = parse_between(input)?;
                if between_seen {
                    cx.error_at(kw, "`between(…)` is given twice for this constraint");
                    continue;
                }
                between_seen = true;
                stmt = Stmt::Between {
                    stmt: Box::new(stmt),
                    kw,
                    m,
                };
            } else {
                break;
            }
        }
        Ok(stmt)
    }
}

/// Parses `between(M)`, the `between` keyword next: the keyword's span and `M`.
fn parse_between(input: ParseStream) -> syn::Result<(Span, Expr)> {
    let kw: crate::kw::between = input.parse()?;
    if !input.peek(syn::token::Paren) {
        return Err(input.error(
            "expected `(` after `between`: give the number of sub-intervals, as in `between(4)`",
        ));
    }
    let content;
    syn::parenthesized!(content in input);
    let m = expr::parse(&content)?;
    if !content.is_empty() {
        return Err(content.error("expected `)` after the number of sub-intervals"));
    }
    Ok((kw.span, m))
}
