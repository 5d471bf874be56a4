//! Expressions, parsed by hand into a flat arena in postfix order: every node's children come
//! before it and a node's subtree is the contiguous run of nodes that ends at it. The parser
//! keeps its own stacks (operators, operands, open groups) instead of recursing, so that no
//! input, however deep (`((((…))))`, `sin(sin(…))`, `- - - x`) or long (a sum of 100 000
//! terms), can overflow the compiler's stack; every later pass walks the arena forward.
//!
//! The grammar is Rust's, restricted to what the DSL means: numbers, names, `name[index]`,
//! calls `f(a, b)` and method calls `a.f(b)`, unary `-`, `* / %`, `+ -`, the comparisons
//! `>= <= == > < !=` (not chained) and the ranges `a..b`, `a..=b`, with Rust's precedences.

mod parse;
#[cfg(test)]
mod tests;

pub use parse::{found, parse};

use proc_macro2::{Ident, Literal, Span, TokenStream, TokenTree};
use std::rc::Rc;

/// Most operators and groups that may be open at once (nesting depth), far above any model.
pub const MAX_DEPTH: usize = 10_000;

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Ge,
    Le,
    Eq,
    Ne,
    Gt,
    Lt,
}

impl BinOp {
    fn precedence(self) -> u8 {
        match self {
            BinOp::Mul | BinOp::Div | BinOp::Rem => 4,
            BinOp::Add | BinOp::Sub => 3,
            _ => 2,
        }
    }

    /// Whether this is a comparison (`>=`, `<=`, `==`, `!=`, `>`, `<`).
    pub fn is_comparison(self) -> bool {
        self.precedence() == 2
    }

    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Rem => "%",
            BinOp::Ge => ">=",
            BinOp::Le => "<=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Gt => ">",
            BinOp::Lt => "<",
        }
    }
}

/// The first and last token of something, for errors that cover it.
#[derive(Clone, Copy)]
pub struct Spans {
    pub lo: Span,
    pub hi: Span,
}

impl Spans {
    /// The span of one token.
    pub fn one(s: Span) -> Self {
        Spans { lo: s, hi: s }
    }

    /// An error covering these tokens.
    pub fn error(self, msg: impl std::fmt::Display) -> syn::Error {
        syn::Error::new_spanned(self.tokens(), msg)
    }

    /// Two tokens carrying the spans, for `syn::Error::new_spanned`.
    pub fn tokens(self) -> TokenStream {
        let mut a = Ident::new("lo", self.lo);
        let mut b = Ident::new("hi", self.hi);
        a.set_span(self.lo);
        b.set_span(self.hi);
        [TokenTree::Ident(a), TokenTree::Ident(b)]
            .into_iter()
            .collect()
    }
}

/// A number literal.
#[derive(Clone)]
pub struct Num {
    pub lit: Literal,
    /// Its value, or `None` when it is too large for an `f64` or not a number.
    pub value: Option<f64>,
    /// Written as an integer: its value, or `Err` when it does not fit an `i64`.
    pub int: Option<Result<i64, ()>>,
}

/// What a node is.
#[derive(Clone)]
pub enum Kind {
    Num(Num),
    Name(Ident),
    /// `name[index]`.
    Index {
        name: Ident,
        index: u32,
    },
    /// `-arg`.
    Neg(u32),
    /// `l op r`; `op` spans the operator.
    Binary {
        op: BinOp,
        op_span: Spans,
        l: u32,
        r: u32,
    },
    /// `lo..hi` or `lo..=hi`, either end optional; `op` spans the dots.
    Range {
        closed: bool,
        op: Spans,
        lo: Option<u32>,
        hi: Option<u32>,
    },
    /// `func(args)`, or `args[0].func(args[1..])` when `method`; `paren` spans the parentheses.
    Call {
        func: Ident,
        args: Vec<u32>,
        paren: Span,
        method: bool,
    },
    /// `(inner)`.
    Paren(u32),
}

/// One node of an expression.
#[derive(Clone)]
pub struct Node {
    pub kind: Kind,
    /// The tokens the node covers.
    pub spans: Spans,
    /// The first node of this node's subtree.
    pub first: u32,
}

/// An expression: a node of a shared arena (a comparison's two sides are views of one arena).
#[derive(Clone)]
pub struct Expr {
    nodes: Rc<Vec<Node>>,
    pub root: u32,
}

impl Expr {
    /// The node at `i`.
    pub fn node(&self, i: u32) -> &Node {
        &self.nodes[i as usize]
    }

    /// The root node.
    pub fn top(&self) -> &Node {
        self.node(self.root)
    }

    /// The same arena seen from node `i`.
    pub fn at(&self, i: u32) -> Expr {
        Expr {
            nodes: Rc::clone(&self.nodes),
            root: i,
        }
    }

    /// The node indices of this expression's subtree, children before parents.
    pub fn range(&self) -> std::ops::RangeInclusive<u32> {
        self.top().first..=self.root
    }

    /// The tokens the expression covers.
    pub fn spans(&self) -> Spans {
        self.top().spans
    }

    /// An error covering the whole expression.
    pub fn error(&self, msg: impl std::fmt::Display) -> syn::Error {
        self.spans().error(msg)
    }

    /// The root without any parentheses around it.
    pub fn unparen(&self) -> Expr {
        let mut i = self.root;
        while let Kind::Paren(inner) = self.node(i).kind {
            i = inner;
        }
        self.at(i)
    }

    /// The expression as written, for messages (long ones shortened).
    pub fn text(&self) -> String {
        if self.range().end() - self.range().start() > 40 {
            return "…".to_string();
        }
        self.full_text()
    }

    /// The expression as written, however long (spacing normalised; up to 200 characters,
    /// then `…`).
    pub fn full_text(&self) -> String {
        const MAX: usize = 200;
        let range = self.range();
        let base = *range.start();
        let mut out: Vec<String> = Vec::new();
        for i in range {
            let s = |j: u32| out[(j - base) as usize].clone();
            let t = match &self.node(i).kind {
                Kind::Num(n) => n.lit.to_string(),
                Kind::Name(id) => id.to_string(),
                Kind::Index { name, index } => format!("{name}[{}]", s(*index)),
                Kind::Neg(a) => format!("-{}", s(*a)),
                Kind::Binary { op, l, r, .. } => format!("{} {} {}", s(*l), op.as_str(), s(*r)),
                Kind::Range { closed, lo, hi, .. } => format!(
                    "{}{}{}",
                    lo.map(s).unwrap_or_default(),
                    if *closed { "..=" } else { ".." },
                    hi.map(s).unwrap_or_default()
                ),
                Kind::Call {
                    func, args, method, ..
                } => {
                    let a: Vec<String> = args.iter().map(|&j| s(j)).collect();
                    if *method {
                        format!("{}.{func}({})", a[0], a[1..].join(", "))
                    } else {
                        format!("{func}({})", a.join(", "))
                    }
                }
                Kind::Paren(a) => format!("({})", s(*a)),
            };
            // Each node's text is bounded, so that a long expression costs linear time.
            let t = if t.len() > 2 * MAX {
                let cut = (0..=2 * MAX)
                    .rev()
                    .find(|&i| t.is_char_boundary(i))
                    .unwrap_or(0);
                t[..cut].to_string()
            } else {
                t
            };
            out.push(t);
        }
        let mut text = out.pop().unwrap_or_default();
        if text.chars().count() > MAX {
            text = text.chars().take(MAX - 1).collect::<String>() + "…";
        }
        text
    }
}
