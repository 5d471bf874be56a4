//! Straight-line function bodies: one assignment per scheduled node, in arena order, then the
//! writes of the outputs. Constants are folded into the code, variables read from the
//! arguments. Temporaries are numbered per function (`t0`, `t1`, …) and declared in groups,
//! `let (t0, t1, …);`, before their assignments: one `let` per node would nest one scope per
//! node, which makes rustc's debug info superlinear in the function's size (and crash on large
//! models), while one group per [`GROUP`] temporaries keeps the nesting shallow.

use crate::graph::{Graph, Id, Node, Var};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// Temporaries declared by one `let`.
pub const GROUP: usize = 256;

/// An identifier local to the generated code (an argument or a temporary). Its mixed-site span
/// gives it `macro_rules!` hygiene, so that the user's own items (a `const x`, a `struct A`, a
/// `static t3`) can neither capture nor break it.
pub fn local(name: &str) -> Ident {
    Ident::new(name, Span::mixed_site())
}

/// The temporaries of one function: node id to its number.
pub struct Temps {
    number: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl Temps {
    fn temp(&self, id: Id) -> Ident {
        let n = self.number[id.0 as usize];
        debug_assert_ne!(n, NONE, "a scheduled node");
        local(&format!("t{n}"))
    }
}

/// Tokens that read node `id`: a literal, an argument entry or a temporary.
pub fn value(g: &Graph, temps: &Temps, id: Id) -> TokenStream {
    match g.node(id) {
        Node::Const(bits) => float(f64::from_bits(bits)),
        // `tau` is replaced by a constant in every row before emission.
        Node::Var(Var::Tau) => float(0.0),
        Node::Var(var) => {
            let (array, i) = match var {
                Var::X(i) => ("x", i),
                Var::U(i) => ("u", i),
                Var::P(i) => ("p", i),
                Var::Lam(i) => ("lam", i),
                Var::Mu(i) => ("mu", i),
                Var::MuT(i) => ("mu_t", i),
                Var::Tau => ("tau", 0),
            };
            let array = local(array);
            quote!(#array[#i])
        }
        _ => {
            let t = temps.temp(id);
            quote!(#t)
        }
    }
}

/// A float literal that survives any position (negative values are parenthesised).
pub fn float(v: f64) -> TokenStream {
    if v.is_nan() {
        quote!(::core::primitive::f64::NAN)
    } else if v == f64::INFINITY {
        quote!(::core::primitive::f64::INFINITY)
    } else if v == f64::NEG_INFINITY {
        quote!(::core::primitive::f64::NEG_INFINITY)
    } else if v < 0.0 {
        let lit = Literal::f64_suffixed(-v);
        quote!((-#lit))
    } else {
        let lit = Literal::f64_suffixed(v);
        quote!(#lit)
    }
}

/// The statements that compute every node `roots` need, and the numbering of their
/// temporaries for the rest of the body.
pub fn lets(g: &Graph, roots: &[Id]) -> (TokenStream, Temps) {
    let schedule = g.schedule(roots);
    let top = roots.iter().map(|r| r.0 as usize + 1).max().unwrap_or(0);
    let mut temps = Temps {
        number: vec![NONE; top],
    };
    for (n, id) in schedule.iter().enumerate() {
        temps.number[id.0 as usize] = n as u32;
    }
    let f64_ = quote!(::core::primitive::f64);
    let mut out = TokenStream::new();
    for (k, &id) in schedule.iter().enumerate() {
        if k % GROUP == 0 {
            let names = (k..schedule.len().min(k + GROUP)).map(|n| local(&format!("t{n}")));
            out.extend(quote!(let (#(#names,)*);));
        }
        let t = temps.temp(id);
        let v = |c: Id| value(g, &temps, c);
        let rhs = match g.node(id) {
            Node::Add(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a + #b)
            }
            Node::Sub(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a - #b)
            }
            Node::Mul(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = v(a);
                quote!(-#a)
            }
            Node::Powi(a, 2) => {
                let a = v(a);
                quote!(#a * #a)
            }
            Node::Powi(a, n) => {
                let a = v(a);
                quote!(<#f64_>::powi(#a, #n))
            }
            Node::Powf(a, b) => {
                let (a, b) = (v(a), v(b));
                quote!(<#f64_>::powf(#a, #b))
            }
            Node::F1(f, a) => {
                let a = v(a);
                let name = Ident::new(f.name(), Span::call_site());
                quote!(<#f64_>::#name(#a))
            }
            Node::F2(f, a, b) => {
                let (a, b) = (v(a), v(b));
                let name = Ident::new(f.name(), Span::call_site());
                quote!(<#f64_>::#name(#a, #b))
            }
            Node::Const(_) | Node::Var(_) => unreachable!("only interior nodes are scheduled"),
        };
        out.extend(quote!(#t = #rhs;));
    }
    (out, temps)
}
