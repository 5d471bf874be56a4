//! The DSL's syntax tree, with spans: the problem and its attributes here, the declarations in
//! `decl`, the statement blocks in `block` and the expressions in `expr`. Parsing recovers at
//! item and statement boundaries, so that one invocation reports all its mistakes.

mod attr;
mod block;
mod decl;
pub mod expr;

pub use attr::Attrs;
pub use block::{Body, ForVar, Soft, Stmt};
pub use decl::{VarDecl, VarKind};
pub use expr::Expr;

use crate::ctxt::Ctxt;
use crate::kw::{self, Section};
use proc_macro2::{Span, TokenTree};
use syn::parse::ParseStream;
use syn::{Ident, Token, Visibility};

/// Everything inside one `ocp! { … }`.
pub struct Input {
    pub problems: Vec<ProblemDef>,
}

/// One `problem Name { … }`.
pub struct ProblemDef {
    pub attrs: Attrs,
    pub vis: Visibility,
    pub name: Ident,
    pub items: Vec<Item>,
}

/// The value of `dt`.
pub enum DtValue {
    /// A number, `geometric(first, ratio)` or a param.
    Expr(Expr),
    /// `[v0, v1, …]`, one interval per entry, with the brackets' span.
    List(Vec<Expr>, Span),
}

/// One item of a problem, opened by its section keyword.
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
    /// `dt value;`, or `dt [v0, v1, …];` for a grid.
    Dt {
        kw: Span,
        value: DtValue,
    },
    Hessian {
        kw: Span,
        method: Ident,
    },
    /// `integrator method` with optional `(name = value, …)` settings (`steps`, `stages`),
    /// checked in lowering.
    Integrator {
        kw: Span,
        method: Ident,
        settings: Vec<(Ident, Expr)>,
    },
    /// `dynamics { … }`, or `dynamics discrete { … }` (a map, `discrete` the keyword's span).
    Dynamics {
        kw: Span,
        discrete: Option<Span>,
        body: Body,
    },
    /// `time free in lo..=hi;`: the final time `T` is a variable with these bounds.
    Time {
        kw: Span,
        range: Expr,
    },
    Minimize {
        body: Body,
    },
    SubjectTo {
        body: Body,
    },
    InitialConstraints {
        body: Body,
    },
    TerminalConstraints {
        body: Body,
    },
    /// A problem-level `let name = e;`, or a `for` loop of them (defining families).
    Let(Stmt),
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
        let attrs = Attrs::parse(input, cx)?;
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
            attrs,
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
        if input.peek(Token![let]) || input.peek(Token![for]) {
            return Ok(Item::Let(Stmt::parse(input, cx, 0)?));
        }
        let kw = input.span();
        let section = section_keyword(input, cx)?;
        let item = match section {
            Section::Const => decl::constant(input)?,
            Section::States => Item::Vars(decl::vars(input, VarKind::State)?),
            Section::Controls => Item::Vars(decl::vars(input, VarKind::Control)?),
            Section::Params => Item::Vars(decl::vars(input, VarKind::Param)?),
            Section::Globals => Item::Vars(decl::vars(input, VarKind::Global)?),
            Section::Time => decl::time(input, kw, cx)?,
            Section::Horizon => Item::Horizon {
                kw,
                value: expr::parse(input)?,
            },
            Section::Dt => decl::dt(input, kw)?,
            Section::Integrator => decl::integrator(input, kw)?,
            Section::Hessian => Item::Hessian {
                kw,
                method: input.parse()?,
            },
            Section::Dynamics => {
                let discrete = if input.peek(kw::discrete) {
                    Some(input.parse::<kw::discrete>()?.span)
                } else {
                    None
                };
                return Ok(Item::Dynamics {
                    kw,
                    discrete,
                    body: Body::parse_braced(input, cx)?,
                });
            }
            Section::Minimize => {
                return Ok(Item::Minimize {
                    body: Body::parse_braced(input, cx)?,
                });
            }
            Section::SubjectTo => {
                return Ok(Item::SubjectTo {
                    body: Body::parse_braced(input, cx)?,
                });
            }
            Section::InitialConstraints => {
                return Ok(Item::InitialConstraints {
                    body: Body::parse_braced(input, cx)?,
                });
            }
            Section::TerminalConstraints => {
                return Ok(Item::TerminalConstraints {
                    body: Body::parse_braced(input, cx)?,
                });
            }
        };
        semi(input, cx, starts_item)?;
        Ok(item)
    }
}

/// Consumes the keyword that opens a section. A misspelt keyword close to one of the DSL's is
/// reported with the suggestion and then read as that section, so that its contents are still
/// checked and no "missing section" error follows.
fn section_keyword(input: ParseStream, cx: &Ctxt) -> syn::Result<Section> {
    let span = input.span();
    let known = kw::SECTIONS.iter().find(|(_, _, peek)| peek(input));
    let Some((_, _)) = input.cursor().ident() else {
        return Err(syn::Error::new(
            span,
            format!(
                "expected a section: {}{}",
                kw::sections(),
                expr::found(input.cursor())
            ),
        ));
    };
    let section = match known {
        Some(&(s, _, _)) => s,
        None => {
            let text = input.cursor().ident().map(|(i, _)| i.to_string());
            let text = text.unwrap_or_default();
            let names = kw::SECTIONS.iter().map(|(s, name, _)| (*s, *name));
            let Some((s, name)) = closest(&text, names) else {
                return Err(syn::Error::new(
                    span,
                    format!("expected a section: {}, found `{text}`", kw::sections()),
                ));
            };
            cx.error_at(
                span,
                format!("unknown section `{text}`; did you mean `{name}`?"),
            );
            s
        }
    };
    input.step(|cursor| match cursor.ident() {
        Some((_, rest)) => Ok(((), rest)),
        None => Err(cursor.error("expected a section")),
    })?;
    Ok(section)
}

/// The candidate closest to `word` in spelling, if it is close enough to be a slip.
pub(crate) fn closest<'a, T>(
    word: &str,
    candidates: impl IntoIterator<Item = (T, &'a str)>,
) -> Option<(T, &'a str)> {
    candidates
        .into_iter()
        .map(|(t, c)| (strsim::levenshtein(c, word), t, c))
        .filter(|(d, _, c)| *d <= 2.max(word.len() / 3) && *d < c.len().max(word.len()))
        .min_by(|a, b| (a.0, a.2).cmp(&(b.0, b.2)))
        .map(|(_, t, c)| (t, c))
}

/// Whether `word` can open the next section, so that a `;` missing before it is reported
/// without losing that section.
fn starts_item(word: &Ident) -> bool {
    let w = word.to_string();
    kw::SECTIONS.iter().any(|(_, name, _)| *name == w)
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
