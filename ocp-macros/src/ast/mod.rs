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
    Hessian {
        kw: Span,
        method: Ident,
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
        let (word, kw) = section_keyword(input, cx)?;
        match word {
            "const" => {
                let name: Ident = input.parse()?;
                if input.peek(Token![:]) {
                    input.parse::<Token![:]>()?;
                    input.parse::<syn::Type>()?;
                }
                input.parse::<Token![=]>()?;
                let value: Expr = input.parse()?;
                semi(input, cx, starts_item)?;
                Ok(Item::Const { name, value })
            }
            "states" | "controls" | "params" => {
                let kind = match word {
                    "states" => VarKind::State,
                    "controls" => VarKind::Control,
                    _ => VarKind::Param,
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
                semi(input, cx, starts_item)?;
                Ok(Item::Vars(VarDecl { kind, names, count }))
            }
            "horizon" => {
                let value = input.parse()?;
                semi(input, cx, starts_item)?;
                Ok(Item::Horizon { kw, value })
            }
            "dt" => {
                let value = input.parse()?;
                semi(input, cx, starts_item)?;
                Ok(Item::Dt { kw, value })
            }
            "integrator" => {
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
                semi(input, cx, starts_item)?;
                Ok(Item::Integrator { kw, method, steps })
            }
            "hessian" => {
                let method: Ident = input.parse()?;
                semi(input, cx, starts_item)?;
                Ok(Item::Hessian { kw, method })
            }
            "dynamics" => Ok(Item::Dynamics {
                kw,
                body: Body::parse_braced(input, cx)?,
            }),
            "minimize" => Ok(Item::Minimize {
                body: Body::parse_braced(input, cx)?,
            }),
            "subject_to" => Ok(Item::SubjectTo {
                body: Body::parse_braced(input, cx)?,
            }),
            _ => Ok(Item::TerminalConstraints {
                body: Body::parse_braced(input, cx)?,
            }),
        }
    }
}

/// Consumes the keyword that opens a section. A misspelt keyword close to one of the DSL's is
/// reported with the suggestion and then read as that section, so that its contents are still
/// checked and no "missing section" error follows.
fn section_keyword(input: ParseStream, cx: &Ctxt) -> syn::Result<(&'static str, Span)> {
    let span = input.span();
    let Some((word, _)) = input.cursor().ident() else {
        let found = match input.fork().parse::<TokenTree>().ok() {
            Some(TokenTree::Group(g)) => match g.delimiter() {
                proc_macro2::Delimiter::Brace => ", found `{ … }`".to_string(),
                proc_macro2::Delimiter::Parenthesis => ", found `( … )`".to_string(),
                proc_macro2::Delimiter::Bracket => ", found `[ … ]`".to_string(),
                proc_macro2::Delimiter::None => String::new(),
            },
            Some(t) => format!(", found `{t}`"),
            None => String::new(),
        };
        return Err(syn::Error::new(
            span,
            format!("expected a section: {}{found}", kw::SECTIONS),
        ));
    };
    let text = word.to_string();
    let known = kw::SECTION_NAMES.iter().find(|k| **k == text).copied();
    let section = match known {
        Some(k) => k,
        None => {
            let best = kw::SECTION_NAMES
                .iter()
                .map(|k| (strsim::levenshtein(k, &text), *k))
                .filter(|(d, k)| *d <= 2.max(text.len() / 3) && *d < k.len().max(text.len()))
                .min();
            let Some((_, k)) = best else {
                return Err(syn::Error::new(
                    span,
                    format!("expected a section: {}, found `{text}`", kw::SECTIONS),
                ));
            };
            cx.error_at(
                span,
                format!("unknown section `{text}`; did you mean `{k}`?"),
            );
            k
        }
    };
    input.step(|cursor| match cursor.ident() {
        Some((_, rest)) => Ok(((), rest)),
        None => Err(cursor.error("expected a section")),
    })?;
    Ok((section, span))
}

/// Whether `word` can open the next section, so that a `;` missing before it is reported
/// without losing that section.
fn starts_item(word: &Ident) -> bool {
    kw::SECTION_NAMES.contains(&word.to_string().as_str())
}

/// Consumes the `;` that ends an item or a statement. When it is missing before a token that
/// can start the next one (`resumes`), or at the end of the block, the error is recorded and
/// parsing goes on, so that the next item is still read.
pub(crate) fn semi(input: ParseStream, cx: &Ctxt, resumes: fn(&Ident) -> bool) -> syn::Result<()> {
    if input.peek(Token![;]) {
        input.parse::<Token![;]>()?;
        return Ok(());
    }
    if input.is_empty() {
        cx.push(input.error("expected `;`"));
        return Ok(());
    }
    match input.cursor().ident() {
        Some((next, _)) if resumes(&next) => {
            cx.error_at(next.span(), format!("expected `;`, found `{next}`"));
            Ok(())
        }
        _ => Err(input.error("expected `;`")),
    }
}
