//! The parser: a shunting-yard over the token trees, with explicit stacks of operators,
//! operands and open groups.

use super::{BinOp, Expr, Kind, MAX_DEPTH, Node, Num, Spans};
use proc_macro2::{Delimiter, Ident, Literal, Span, TokenTree};
use std::rc::Rc;
use syn::buffer::Cursor;
use syn::parse::ParseStream;

/// Parses one expression from `input`, stopping before the first token that cannot continue it
/// (`;`, `,`, `=`, `+=`, `in`, a `{ … }` block, …).
pub fn parse(input: ParseStream) -> syn::Result<Expr> {
    input.step(|cursor| {
        let mut p = Parser::default();
        let rest = p.run(*cursor)?;
        let root = p.vals.pop().expect("a parsed expression has a root") as u32;
        Ok((
            Expr {
                nodes: Rc::new(p.nodes),
                root,
            },
            rest,
        ))
    })
}

/// A pending operator.
enum Op {
    Neg(Span),
    Bin(BinOp, Spans),
    /// A range; `lo` is whether it has a start.
    Range {
        closed: bool,
        op: Spans,
        lo: bool,
    },
}

impl Op {
    fn precedence(&self) -> u8 {
        match self {
            Op::Neg(_) => 5,
            Op::Bin(b, _) => b.precedence(),
            Op::Range { .. } => 1,
        }
    }
}

/// What an open group is.
enum Group {
    Top,
    Paren(Span),
    Args {
        func: Ident,
        paren: Span,
        method: bool,
        args: Vec<u32>,
    },
    Index {
        name: Ident,
        bracket: Span,
    },
}

struct Frame<'a> {
    group: Group,
    /// Where parsing goes on after the group.
    after: Option<Cursor<'a>>,
    ops: Vec<Op>,
}

/// An operand that is not there: the end of `lo..`, the arguments of `f()`.
const NONE: usize = usize::MAX;

#[derive(Default)]
struct Parser {
    nodes: Vec<Node>,
    /// Operand stack: roots of finished subtrees.
    vals: Vec<usize>,
}

/// What the next tokens are, in infix position.
enum Infix<'a> {
    Bin(BinOp, Spans, Cursor<'a>),
    Range(bool, Spans, Cursor<'a>),
    Method(Ident, Cursor<'a>),
    Comma(Cursor<'a>),
    /// A token that ends the expression (at the top) or is out of place (in a group).
    End,
}

pub fn found(c: Cursor) -> String {
    match c.token_tree() {
        None => String::new(),
        Some((TokenTree::Group(g), _)) => match g.delimiter() {
            Delimiter::Brace => ", found `{ … }`".into(),
            Delimiter::Bracket => ", found `[ … ]`".into(),
            Delimiter::Parenthesis => ", found `( … )`".into(),
            Delimiter::None => String::new(),
        },
        Some((t, _)) => format!(", found `{t}`"),
    }
}

/// Reads an operator made of punctuation at `c`, with its spans and the cursor after it.
fn infix(c: Cursor) -> Infix {
    // Up to three joint punctuation characters, with their spans and what follows each.
    let mut chars: Vec<(char, Span, Cursor)> = Vec::with_capacity(3);
    let mut at = c;
    while chars.len() < 3 {
        let Some((p, next)) = at.punct() else { break };
        chars.push((p.as_char(), p.span(), next));
        if p.spacing() != proc_macro2::Spacing::Joint {
            break;
        }
        at = next;
    }
    let Some(&(first, lo, next)) = chars.first() else {
        return Infix::End;
    };
    let second = chars.get(1).map(|&(ch, _, _)| ch);
    let upto = |k: usize| {
        let (_, hi, n) = chars[k];
        (Spans { lo, hi }, n)
    };
    let one = |op| Infix::Bin(op, Spans::one(lo), next);
    let two = |op| {
        let (s, n) = upto(1);
        Infix::Bin(op, s, n)
    };
    match (first, second) {
        // `+=`, `-=`, `*=`, `/=`, `%=` and `->` end the expression.
        ('+' | '-' | '*' | '/' | '%', Some('=')) | ('-', Some('>')) => Infix::End,
        ('+', _) => one(BinOp::Add),
        ('-', _) => one(BinOp::Sub),
        ('*', _) => one(BinOp::Mul),
        ('/', _) => one(BinOp::Div),
        ('%', _) => one(BinOp::Rem),
        ('>', Some('=')) => two(BinOp::Ge),
        ('<', Some('=')) => two(BinOp::Le),
        ('=', Some('=')) => two(BinOp::Eq),
        ('!', Some('=')) => two(BinOp::Ne),
        ('>', Some('>')) | ('<', Some('<')) => Infix::End,
        ('>', _) => one(BinOp::Gt),
        ('<', _) => one(BinOp::Lt),
        ('.', Some('.')) => {
            if chars.get(2).is_some_and(|&(ch, _, _)| ch == '=') {
                let (s, n) = upto(2);
                Infix::Range(true, s, n)
            } else {
                let (s, n) = upto(1);
                Infix::Range(false, s, n)
            }
        }
        ('.', _) => match next.ident() {
            Some((method, n)) => Infix::Method(method, n),
            None => Infix::End,
        },
        (',', _) => Infix::Comma(next),
        _ => Infix::End,
    }
}

impl Parser {
    fn push(&mut self, kind: Kind, spans: Spans, first: Option<usize>) -> usize {
        let i = self.nodes.len();
        self.nodes.push(Node {
            kind,
            spans,
            first: first.unwrap_or(i) as u32,
        });
        self.vals.push(i);
        i
    }

    fn spans(&self, i: usize) -> Spans {
        self.nodes[i].spans
    }

    fn first(&self, i: usize) -> usize {
        self.nodes[i].first as usize
    }

    fn reduce(&mut self, op: Op) {
        match op {
            Op::Neg(span) => {
                let a = self.vals.pop().expect("operand");
                let s = Spans {
                    lo: span,
                    hi: self.spans(a).hi,
                };
                let f = self.first(a);
                self.push(Kind::Neg(a as u32), s, Some(f));
            }
            Op::Bin(op, op_span) => {
                let r = self.vals.pop().expect("operand");
                let l = self.vals.pop().expect("operand");
                let s = Spans {
                    lo: self.spans(l).lo,
                    hi: self.spans(r).hi,
                };
                let f = self.first(l);
                self.push(
                    Kind::Binary {
                        op,
                        op_span,
                        l: l as u32,
                        r: r as u32,
                    },
                    s,
                    Some(f),
                );
            }
            Op::Range { closed, op, lo } => {
                // The end is always on the operand stack, [`NONE`] where it is missing.
                let hi = self.vals.pop().filter(|&h| h != NONE);
                let lo = if lo { self.vals.pop() } else { None };
                let lo_span = lo.map_or(op.lo, |l| self.spans(l).lo);
                let hi_span = hi.map_or(op.hi, |h| self.spans(h).hi);
                let first = lo.or(hi).map(|i| self.first(i));
                self.push(
                    Kind::Range {
                        closed,
                        op,
                        lo: lo.map(|l| l as u32),
                        hi: hi.map(|h| h as u32),
                    },
                    Spans {
                        lo: lo_span,
                        hi: hi_span,
                    },
                    first,
                );
            }
        }
    }

    fn run<'a>(&mut self, start: Cursor<'a>) -> syn::Result<Cursor<'a>> {
        let mut frames = vec![Frame {
            group: Group::Top,
            after: None,
            ops: Vec::new(),
        }];
        let mut c = start;
        let mut operand = true;
        loop {
            if frames.len() + frames.last().map_or(0, |f| f.ops.len()) > MAX_DEPTH {
                return Err(syn::Error::new(
                    c.span(),
                    format!("this expression nests more than {MAX_DEPTH} levels deep"),
                ));
            }
            let frame = frames.last_mut().expect("the top frame stays");
            if operand {
                if let Some((p, next)) = c.punct() {
                    match p.as_char() {
                        '-' => {
                            frame.ops.push(Op::Neg(p.span()));
                            c = next;
                            continue;
                        }
                        '.' => {
                            if let Infix::Range(closed, op, n) = infix(c) {
                                frame.ops.push(Op::Range {
                                    closed,
                                    op,
                                    lo: false,
                                });
                                c = n;
                                continue;
                            }
                        }
                        '!' | '*' | '&' => {
                            return Err(syn::Error::new(p.span(), "only unary `-` is supported"));
                        }
                        _ => {}
                    }
                }
                if let Some((lit, next)) = c.literal() {
                    let num = number(&lit);
                    self.push(Kind::Num(num), Spans::one(lit.span()), None);
                    c = next;
                    operand = false;
                    continue;
                }
                if let Some((ident, next)) = c.ident() {
                    if let Some((inside, span, after)) = next.group(Delimiter::Parenthesis) {
                        frames.push(Frame {
                            group: Group::Args {
                                func: ident,
                                paren: span.join(),
                                method: false,
                                args: Vec::new(),
                            },
                            after: Some(after),
                            ops: Vec::new(),
                        });
                        c = inside;
                        if c.eof() {
                            operand = false;
                            self.vals.push(NONE);
                        }
                        continue;
                    }
                    if let Some((inside, span, after)) = next.group(Delimiter::Bracket) {
                        frames.push(Frame {
                            group: Group::Index {
                                name: ident,
                                bracket: span.join(),
                            },
                            after: Some(after),
                            ops: Vec::new(),
                        });
                        c = inside;
                        continue;
                    }
                    self.push(Kind::Name(ident.clone()), Spans::one(ident.span()), None);
                    c = next;
                    operand = false;
                    continue;
                }
                let group = c
                    .group(Delimiter::Parenthesis)
                    .or_else(|| c.group(Delimiter::None));
                if let Some((inside, span, after)) = group {
                    frames.push(Frame {
                        group: Group::Paren(span.join()),
                        after: Some(after),
                        ops: Vec::new(),
                    });
                    c = inside;
                    continue;
                }
                // A range may lack its end (`lo..`) where the expression ends, and a call its
                // last argument after a trailing comma.
                let ends = matches!(infix(c), Infix::End | Infix::Comma(_));
                let trailing = c.eof()
                    && frame.ops.is_empty()
                    && matches!(&frame.group, Group::Args { args, .. } if !args.is_empty());
                if (ends && matches!(frame.ops.last(), Some(Op::Range { .. }))) || trailing {
                    self.vals.push(NONE);
                    operand = false;
                    continue;
                }
                let msg = format!("expected an expression{}", found(c));
                return Err(match (c.eof(), &frame.group) {
                    (true, Group::Paren(s) | Group::Index { bracket: s, .. }) => {
                        syn::Error::new(*s, msg)
                    }
                    _ => syn::Error::new(c.span(), msg),
                });
            }
            // Infix position: an operand has just been read.
            if let Some((_, span, _)) = c.group(Delimiter::Bracket) {
                let last = *self.vals.last().expect("operand");
                let s = if last == NONE {
                    Spans::one(span.join())
                } else {
                    self.spans(last)
                };
                return Err(s.error("only declared families can be indexed"));
            }
            if c.group(Delimiter::Parenthesis).is_some() || c.literal().is_some() {
                return Err(syn::Error::new(
                    c.span(),
                    format!("expected an operator{}", found(c)),
                ));
            }
            let op = infix(c);
            match op {
                Infix::Bin(b, spans, next) => {
                    self.operator(frame, Op::Bin(b, spans))?;
                    c = next;
                    operand = true;
                }
                Infix::Range(closed, spans, next) => {
                    self.operator(
                        frame,
                        Op::Range {
                            closed,
                            op: spans,
                            lo: true,
                        },
                    )?;
                    c = next;
                    operand = true;
                }
                Infix::Method(method, next) => {
                    if let Some((p, _)) = next.punct()
                        && p.as_char() == ':'
                    {
                        return Err(syn::Error::new(
                            p.span(),
                            "type arguments are not supported",
                        ));
                    }
                    let Some((inside, span, after)) = next.group(Delimiter::Parenthesis) else {
                        return Err(syn::Error::new(
                            method.span(),
                            format!("expected a method call such as `x.{method}()`"),
                        ));
                    };
                    let receiver = self.vals.pop().expect("operand");
                    frames.push(Frame {
                        group: Group::Args {
                            func: method,
                            paren: span.join(),
                            method: true,
                            args: vec![receiver as u32],
                        },
                        after: Some(after),
                        ops: Vec::new(),
                    });
                    c = inside;
                    if c.eof() {
                        self.vals.push(NONE);
                    } else {
                        operand = true;
                    }
                }
                Infix::Comma(next) if matches!(frame.group, Group::Args { .. }) => {
                    while let Some(op) = frame.ops.pop() {
                        self.reduce(op);
                    }
                    let a = self.vals.pop().expect("operand");
                    if let Group::Args { args, .. } = &mut frame.group {
                        args.push(a as u32);
                    }
                    c = next;
                    operand = true;
                }
                Infix::Comma(_) | Infix::End => {
                    let frame = frames.pop().expect("the top frame stays");
                    let Some(after) = frame.after else {
                        // The end of the whole expression.
                        let mut ops = frame.ops;
                        while let Some(op) = ops.pop() {
                            self.reduce(op);
                        }
                        return Ok(c);
                    };
                    if !c.eof() {
                        let what = match frame.group {
                            Group::Args { .. } => "expected `,` or `)`",
                            Group::Index { .. } => "expected `]`",
                            _ => "expected `)`",
                        };
                        return Err(syn::Error::new(c.span(), format!("{what}{}", found(c))));
                    }
                    self.close(frame)?;
                    c = after;
                }
            }
        }
    }

    /// Pushes a binary or range operator, first reducing those that bind at least as tightly.
    fn operator(&mut self, frame: &mut Frame, op: Op) -> syn::Result<()> {
        let prec = op.precedence();
        while let Some(top) = frame.ops.last() {
            if top.precedence() < prec {
                break;
            }
            if top.precedence() == prec && prec <= 2 {
                let (Op::Bin(_, s) | Op::Range { op: s, .. }) = &op else {
                    unreachable!("only binary operators and ranges have this precedence")
                };
                let what = if prec == 2 {
                    "comparison operators cannot be chained; write each comparison as its own constraint"
                } else {
                    "ranges cannot be chained"
                };
                return Err(s.error(what));
            }
            let top = frame.ops.pop().expect("checked");
            self.reduce(top);
        }
        frame.ops.push(op);
        Ok(())
    }

    /// Finishes a group whose last token has been read.
    fn close(&mut self, mut frame: Frame) -> syn::Result<()> {
        while let Some(op) = frame.ops.pop() {
            self.reduce(op);
        }
        let last = self.vals.pop().expect("operand");
        match frame.group {
            Group::Top => unreachable!("the top frame is not closed"),
            Group::Paren(span) => {
                let f = self.first(last);
                self.push(Kind::Paren(last as u32), Spans::one(span), Some(f));
            }
            Group::Index { name, bracket } => {
                let f = self.first(last);
                let s = Spans {
                    lo: name.span(),
                    hi: bracket,
                };
                self.push(
                    Kind::Index {
                        name,
                        index: last as u32,
                    },
                    s,
                    Some(f),
                );
            }
            Group::Args {
                func,
                paren,
                method,
                mut args,
            } => {
                if last != NONE {
                    args.push(last as u32);
                }
                let lo = match (method, args.first()) {
                    (true, Some(&r)) => self.spans(r as usize).lo,
                    _ => func.span(),
                };
                let first = args.first().map(|&a| self.first(a as usize));
                self.push(
                    Kind::Call {
                        func,
                        args,
                        paren,
                        method,
                    },
                    Spans { lo, hi: paren },
                    first,
                );
            }
        }
        Ok(())
    }
}

/// Reads a number literal.
fn number(lit: &Literal) -> Num {
    match syn::Lit::new(lit.clone()) {
        syn::Lit::Int(i) => Num {
            lit: lit.clone(),
            value: i.base10_parse::<f64>().ok().filter(|v| v.is_finite()),
            int: Some(i.base10_parse::<i64>().map_err(|_| ())),
        },
        syn::Lit::Float(f) => Num {
            lit: lit.clone(),
            value: f.base10_parse::<f64>().ok().filter(|v| v.is_finite()),
            int: None,
        },
        _ => Num {
            lit: lit.clone(),
            value: None,
            int: None,
        },
    }
}
