//! Straight-line function bodies: one `let` per scheduled node, in arena order, then the writes
//! of the outputs. Constants are folded into the code, variables read from the arguments.

use crate::graph::{F1, Graph, Id, Node, Var};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// Tokens that read node `id`: a literal, an argument entry or a temporary.
pub fn value(g: &Graph, id: Id) -> TokenStream {
    match g.node(id) {
        Node::Const(bits) => float(f64::from_bits(bits)),
        Node::Var(Var::X(i)) => quote!(x[#i]),
        Node::Var(Var::U(i)) => quote!(u[#i]),
        Node::Var(Var::P(i)) => quote!(p[#i]),
        _ => {
            let t = format_ident!("t{}", id.0);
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

/// The `let` statements that compute every node `roots` need.
pub fn lets(g: &Graph, roots: &[Id]) -> TokenStream {
    let mut out = TokenStream::new();
    for id in g.schedule(roots) {
        let t = format_ident!("t{}", id.0);
        let v = |c: Id| value(g, c);
        let f64_ = quote!(::core::primitive::f64);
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
                let name = format_ident!("{}", f.name());
                let _: F1 = f;
                quote!(<#f64_>::#name(#a))
            }
            Node::F2(f, a, b) => {
                let (a, b) = (v(a), v(b));
                let name = format_ident!("{}", f.name());
                quote!(<#f64_>::#name(#a, #b))
            }
            Node::Const(_) | Node::Var(_) => continue,
        };
        out.extend(quote!(let #t: #f64_ = #rhs;));
    }
    out
}
