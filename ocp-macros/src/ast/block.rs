//! Statement blocks of `dynamics`, `minimize`, `subject_to` and `terminal_constraints`:
//! statements and `for` loops, nested freely.

use crate::ctxt::Ctxt;
use syn::parse::ParseStream;
use syn::{Expr, Ident, Token, braced};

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
    /// `expr;` (equations, cost terms, constraints).
    Expr(Expr),
    /// `expr in lo..=hi;`.
    In { expr: Expr, range: Expr },
}

impl Body {
    /// Parses `{ … }`, collecting statement errors in `cx` and resuming after each.
    pub fn parse_braced(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let content;
        braced!(content in input);
        Ok(Self::parse_stmts(&content, cx))
    }

    fn parse_stmts(input: ParseStream, cx: &Ctxt) -> Self {
        let mut stmts = Vec::new();
        while !input.is_empty() {
            match Stmt::parse(input, cx) {
                Ok(s) => stmts.push(s),
                Err(e) => {
                    cx.push(e);
                    crate::ast::skip_item(input);
                }
            }
        }
        Body { stmts }
    }
}

impl Stmt {
    fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        if input.peek(Token![for]) {
            input.parse::<Token![for]>()?;
            let mut vars = Vec::new();
            loop {
                let name: Ident = input.parse()?;
                input.parse::<Token![in]>()?;
                let range = Expr::parse_without_eager_brace(input)?;
                vars.push(ForVar { name, range });
                if input.peek(Token![,]) {
                    input.parse::<Token![,]>()?;
                } else {
                    break;
                }
            }
            let body = Body::parse_braced(input, cx)?;
            return Ok(Stmt::For { vars, body });
        }
        let expr: Expr = input.parse()?;
        let stmt = if input.peek(Token![in]) {
            input.parse::<Token![in]>()?;
            let range: Expr = input.parse()?;
            Stmt::In { expr, range }
        } else {
            Stmt::Expr(expr)
        };
        crate::ast::semi(input, cx, |_| true)?;
        Ok(stmt)
    }
}
