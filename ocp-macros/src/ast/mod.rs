//! The DSL's syntax tree, with spans. Expressions stay `syn::Expr`; what the DSL accepts of them
//! is decided when they are lowered.

mod block;

pub use block::{Body, ForVar, Stmt};

use crate::ctxt::Ctxt;
use crate::kw;
use proc_macro2::{Span, TokenTree};
use syn::parse::ParseStream;
use syn::{Attribute, Expr, Ident, Token, Visibility, bracketed, parenthesized};

/// Everything inside one `ocp! { … }`.
pub struct Input {
    pub problems: Vec<ProblemDef>,
}

/// One `problem Name { … }`.
pub struct ProblemDef {
    pub docs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub items: Vec<Item>,
}

/// Which kind of variable a declaration introduces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarKind {
    State,
    Control,
    Param,
}

impl VarKind {
    /// Singular noun, for messages.
    pub fn noun(self) -> &'static str {
        match self {
            VarKind::State => "state",
            VarKind::Control => "control",
            VarKind::Param => "param",
        }
    }
}

/// A `states`/`controls`/`params` declaration: `[a, b]` or the family `[a, b; K]`.
pub struct VarDecl {
    pub kind: VarKind,
    pub names: Vec<Ident>,
    pub count: Option<Expr>,
}

/// One section of a problem.
pub enum Item {
    Const {
        name: Ident,
        value: Expr,
    },
    Vars(VarDecl),
    Horizon {
        kw: Span,
        value: Expr,
    },
    Dt {
        kw: Span,
        value: Expr,
    },
    Integrator {
        kw: Span,
        method: Ident,
        steps: Option<Expr>,
    },
    Dynamics {
        kw: Span,
        body: Body,
    },
    Minimize {
        body: Body,
    },
    SubjectTo {
        body: Body,
    },
    TerminalConstraints {
        body: Body,
    },
}

impl Input {
    /// Parses the macro input, collecting errors in `cx` and recovering at item boundaries.
    pub fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let mut problems = Vec::new();
        while !input.is_empty() {
            problems.push(ProblemDef::parse(input, cx)?);
        }
        if problems.is_empty() {
            return Err(input.error("expected `problem Name { … }`"));
        }
        Ok(Input { problems })
    }
}

impl ProblemDef {
    fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let mut docs = Vec::new();
        for attr in attrs {
            if attr.path().is_ident("doc") {
                docs.push(attr);
            } else {
                cx.error(&attr, "only doc comments are supported on a problem");
            }
        }
        let vis: Visibility = input.parse()?;
        input
            .parse::<kw::problem>()
            .map_err(|e| syn::Error::new(e.span(), "expected `problem Name { … }`"))?;
        let name: Ident = input.parse()?;
        let content;
        syn::braced!(content in input);
        let mut items = Vec::new();
        while !content.is_empty() {
            match Item::parse(&content, cx) {
                Ok(item) => items.push(item),
                Err(e) => {
                    cx.push(e);
                    skip_item(&content);
                }
            }
        }
        Ok(ProblemDef {
            docs,
            vis,
            name,
            items,
        })
    }
}

/// Skips tokens up to and including the next `;` or braced group, to resume after an error.
pub(crate) fn skip_item(input: ParseStream) {
    let _ = input.step(|cursor| {
        let mut rest = *cursor;
        while let Some((tt, next)) = rest.token_tree() {
            rest = next;
            match &tt {
                TokenTree::Punct(p) if p.as_char() == ';' => break,
                TokenTree::Group(g) if g.delimiter() == proc_macro2::Delimiter::Brace => break,
                _ => {}
            }
        }
        Ok(((), rest))
    });
}

impl Item {
    fn parse(input: ParseStream, cx: &Ctxt) -> syn::Result<Self> {
        let la = input.lookahead1();
        if la.peek(Token![const]) {
            input.parse::<Token![const]>()?;
            let name: Ident = input.parse()?;
            if input.peek(Token![:]) {
                input.parse::<Token![:]>()?;
                input.parse::<syn::Type>()?;
            }
            input.parse::<Token![=]>()?;
            let value: Expr = input.parse()?;
            input.parse::<Token![;]>()?;
            Ok(Item::Const { name, value })
        } else if la.peek(kw::states) || la.peek(kw::controls) || la.peek(kw::params) {
            let kind = if input.peek(kw::states) {
                input.parse::<kw::states>()?;
                VarKind::State
            } else if input.peek(kw::controls) {
                input.parse::<kw::controls>()?;
                VarKind::Control
            } else {
                input.parse::<kw::params>()?;
                VarKind::Param
            };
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
                    count = Some(content.parse::<Expr>()?);
                    if !content.is_empty() {
                        return Err(content.error("expected `]` after the family size"));
                    }
                } else if !content.is_empty() {
                    return Err(content.error("expected `,`, `;` or `]`"));
                }
            }
            input.parse::<Token![;]>()?;
            Ok(Item::Vars(VarDecl { kind, names, count }))
        } else if la.peek(kw::horizon) {
            let kw = input.parse::<kw::horizon>()?.span;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            Ok(Item::Horizon { kw, value })
        } else if la.peek(kw::dt) {
            let kw = input.parse::<kw::dt>()?.span;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            Ok(Item::Dt { kw, value })
        } else if la.peek(kw::integrator) {
            let kw = input.parse::<kw::integrator>()?.span;
            let method: Ident = input.parse()?;
            let mut steps = None;
            if input.peek(syn::token::Paren) {
                let content;
                parenthesized!(content in input);
                content
                    .parse::<kw::steps>()
                    .map_err(|e| syn::Error::new(e.span(), "expected `steps = M`"))?;
                content.parse::<Token![=]>()?;
                steps = Some(content.parse::<Expr>()?);
                if !content.is_empty() {
                    return Err(content.error("expected `)` after `steps = M`"));
                }
            }
            input.parse::<Token![;]>()?;
            Ok(Item::Integrator { kw, method, steps })
        } else if la.peek(kw::dynamics) {
            let kw = input.parse::<kw::dynamics>()?.span;
            Ok(Item::Dynamics {
                kw,
                body: Body::parse_braced(input, cx)?,
            })
        } else if la.peek(kw::minimize) {
            input.parse::<kw::minimize>()?;
            Ok(Item::Minimize {
                body: Body::parse_braced(input, cx)?,
            })
        } else if la.peek(kw::subject_to) {
            input.parse::<kw::subject_to>()?;
            Ok(Item::SubjectTo {
                body: Body::parse_braced(input, cx)?,
            })
        } else if la.peek(kw::terminal_constraints) {
            input.parse::<kw::terminal_constraints>()?;
            Ok(Item::TerminalConstraints {
                body: Body::parse_braced(input, cx)?,
            })
        } else {
            let span = input.span();
            let found = input.fork().parse::<TokenTree>().ok();
            if let Some(TokenTree::Ident(word)) = &found {
                let word = word.to_string();
                let best = kw::SECTION_NAMES
                    .iter()
                    .map(|k| (strsim::levenshtein(k, &word), *k))
                    .filter(|(d, k)| *d <= 2.max(word.len() / 3) && *d < k.len().max(word.len()))
                    .min();
                if let Some((_, k)) = best {
                    return Err(syn::Error::new(
                        span,
                        format!("unknown section `{word}`; did you mean `{k}`?"),
                    ));
                }
            }
            let found = match found {
                Some(TokenTree::Group(g)) => match g.delimiter() {
                    proc_macro2::Delimiter::Brace => ", found `{ … }`".to_string(),
                    proc_macro2::Delimiter::Parenthesis => ", found `( … )`".to_string(),
                    proc_macro2::Delimiter::Bracket => ", found `[ … ]`".to_string(),
                    proc_macro2::Delimiter::None => String::new(),
                },
                Some(t) => format!(", found `{t}`"),
                None => String::new(),
            };
            Err(syn::Error::new(
                span,
                format!("expected a section: {}{found}", kw::SECTIONS),
            ))
        }
    }
}
