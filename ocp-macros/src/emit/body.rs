//! Straight-line function bodies: one assignment per scheduled node, in arena order, then the
//! writes of the outputs. Constants are folded into the code, variables read from the
//! arguments. Temporaries are numbered per function (`t0`, `t1`, …) and declared in groups,
//! `let (t0, t1, …);`, before their assignments: one `let` per node would nest one scope per
//! node, which makes rustc's debug info superlinear in the function's size (and crash on large
//! models), while one group per [`GROUP`] temporaries keeps the nesting shallow.
//!
//! A body of more than [`CHUNK`] assignments is cut into chunks of at most that many, each a
//! nested `#[inline(never)]` function that reads the arguments as slices and passes the values
//! later chunks or the outputs need through one local array, `w`. rustc's checks and LLVM's
//! optimisation grow faster than linearly in the size of one function; with chunks of bounded
//! size, a large model's build time grows linearly in its size. Smaller bodies, the usual case,
//! are one function as before.

use crate::graph::{Graph, Id, Node, Var};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// Temporaries declared by one `let`.
pub const GROUP: usize = 256;

/// Assignments of one chunk, at most.
pub const CHUNK: usize = 2048;

/// An identifier local to the generated code (an argument or a temporary). Its mixed-site span
/// gives it `macro_rules!` hygiene, so that the user's own items (a `const x`, a `struct A`, a
/// `static t3`) can neither capture nor break it.
pub fn local(name: &str) -> Ident {
    Ident::new(name, Span::mixed_site())
}

/// The temporaries of one function: where the value of each node is read.
pub struct Temps {
    /// Node id to its temporary's number.
    number: Vec<u32>,
    /// Node id to its entry of `w`, for a value read outside the chunk that computes it.
    slot: Vec<u32>,
    /// Node id to the chunk that computes it.
    chunk: Vec<u32>,
    /// The chunk being written, or [`OUTSIDE`] for the function's own body.
    current: u32,
}

const NONE: u32 = u32::MAX;
const OUTSIDE: u32 = u32::MAX - 1;

impl Temps {
    fn temp(&self, id: Id) -> Ident {
        let n = self.number[id.0 as usize];
        debug_assert_ne!(n, NONE, "a scheduled node");
        local(&format!("t{n}"))
    }

    /// A read of scheduled node `id`: its temporary in the chunk that computes it (or in an
    /// unchunked body), its entry of `w` elsewhere.
    fn read(&self, id: Id) -> TokenStream {
        let i = id.0 as usize;
        let slot = self.slot.get(i).copied().unwrap_or(NONE);
        if slot != NONE && self.chunk[i] != self.current {
            let (w, slot) = (local("w"), slot as usize);
            quote!(#w[#slot])
        } else {
            let t = self.temp(id);
            quote!(#t)
        }
    }
}

/// The argument array a variable is read from.
fn array(var: Var) -> (&'static str, usize) {
    match var {
        Var::X(i) => ("x", i),
        Var::U(i) => ("u", i),
        Var::P(i) => ("p", i),
        Var::Lam(i) => ("lam", i),
        Var::Mu(i) => ("mu", i),
        Var::MuT(i) => ("mu_t", i),
        Var::Tau => ("tau", 0),
        Var::Dt => ("dt", 0),
    }
}

/// Tokens that read node `id`: a literal, an argument entry or a temporary.
pub fn value(g: &Graph, temps: &Temps, id: Id) -> TokenStream {
    match g.node(id) {
        Node::Const(bits) => float(f64::from_bits(bits)),
        // `tau` is replaced by a constant in every row before emission.
        Node::Var(Var::Tau) => float(0.0),
        Node::Var(var) => {
            let (array, i) = array(var);
            let array = local(array);
            quote!(#array[#i])
        }
        _ => temps.read(id),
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

/// The statements that compute every node `roots` need, and where the rest of the body reads
/// their values.
pub fn lets(g: &Graph, roots: &[Id]) -> (TokenStream, Temps) {
    let schedule = g.schedule(roots);
    let top = roots.iter().map(|r| r.0 as usize + 1).max().unwrap_or(0);
    let mut temps = Temps {
        number: vec![NONE; top],
        slot: Vec::new(),
        chunk: Vec::new(),
        current: OUTSIDE,
    };
    for (n, id) in schedule.iter().enumerate() {
        temps.number[id.0 as usize] = n as u32;
    }
    if schedule.len() <= CHUNK {
        return (assignments(g, &temps, &schedule, 0), temps);
    }
    let chunks = schedule.len().div_ceil(CHUNK);
    let size = schedule.len().div_ceil(chunks);
    temps.chunk = vec![NONE; top];
    for (k, id) in schedule.iter().enumerate() {
        temps.chunk[id.0 as usize] = (k / size) as u32;
    }
    // A value needs an entry of `w` if a later chunk or the body's own code reads it; an entry
    // is reused once the last chunk that reads its value has run, so `w` holds the values live
    // between two chunks, not every value that crosses one.
    let mut last = vec![NONE; top];
    let mut vars: Vec<&'static str> = Vec::new();
    for &id in &schedule {
        let here = temps.chunk[id.0 as usize];
        for c in g.node(id).children() {
            match g.node(c) {
                Node::Var(v) if v != Var::Tau => {
                    let name = array(v).0;
                    if !vars.contains(&name) {
                        vars.push(name);
                    }
                }
                Node::Const(_) | Node::Var(_) => {}
                _ if temps.chunk[c.0 as usize] != here => {
                    let l = &mut last[c.0 as usize];
                    *l = if *l == NONE { here } else { (*l).max(here) };
                }
                _ => {}
            }
        }
    }
    for &r in roots {
        if temps.number[r.0 as usize] != NONE {
            last[r.0 as usize] = OUTSIDE;
        }
    }
    temps.slot = vec![NONE; top];
    let mut free: Vec<u32> = Vec::new();
    let mut slots = 0u32;
    // Values by the chunk whose start frees their entry.
    let mut expiring: Vec<Vec<Id>> = vec![Vec::new(); chunks + 1];
    for (c, part) in schedule.chunks(size).enumerate() {
        free.extend(expiring[c].iter().map(|id| temps.slot[id.0 as usize]));
        // Reuse the lowest free entries first, so the expansion reads in order.
        free.sort_unstable_by(|a, b| b.cmp(a));
        for &id in part {
            let l = last[id.0 as usize];
            if l == NONE {
                continue;
            }
            temps.slot[id.0 as usize] = free.pop().unwrap_or_else(|| {
                slots += 1;
                slots - 1
            });
            if l != OUTSIDE {
                expiring[l as usize + 1].push(id);
            }
        }
    }
    // The argument arrays in a fixed order, so the expansion is deterministic.
    const ORDER: [&str; 7] = ["x", "u", "p", "dt", "lam", "mu", "mu_t"];
    let vars: Vec<Ident> = ORDER
        .iter()
        .filter(|n| vars.contains(n))
        .map(|n| local(n))
        .collect();
    let f64_ = quote!(::core::primitive::f64);
    let w = local("w");
    let slots = slots as usize;
    let mut out = quote!(let mut #w = [0.0; #slots];);
    for (c, part) in schedule.chunks(size).enumerate() {
        temps.current = c as u32;
        let body = assignments(g, &temps, part, c * size);
        let f = format_ident!("chunk{}", c, span = Span::mixed_site());
        out.extend(quote! {
            #[inline(never)]
            fn #f(#(#vars: &[#f64_],)* #w: &mut [#f64_; #slots]) { #body }
            #f(#(#vars.as_slice(),)* &mut #w);
        });
    }
    temps.current = OUTSIDE;
    (out, temps)
}

/// The assignments of `part`, whose first node is the `first`-th of the schedule: its
/// temporaries declared in groups, and the values that other chunks read stored in `w`.
fn assignments(g: &Graph, temps: &Temps, part: &[Id], first: usize) -> TokenStream {
    let f64_ = quote!(::core::primitive::f64);
    let mut out = TokenStream::new();
    for (k, &id) in part.iter().enumerate() {
        if k % GROUP == 0 {
            let names = (k..part.len().min(k + GROUP)).map(|n| local(&format!("t{}", first + n)));
            out.extend(quote!(let (#(#names,)*);));
        }
        let t = temps.temp(id);
        let v = |c: Id| value(g, temps, c);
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
        let slot = temps.slot.get(id.0 as usize).copied().unwrap_or(NONE);
        if slot != NONE {
            let (w, slot) = (local("w"), slot as usize);
            out.extend(quote!(#w[#slot] = #t;));
        }
    }
    out
}
