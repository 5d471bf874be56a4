//! The bodies of the generated functions, from the model and its derivatives: which nodes each
//! function writes where, and the constants that describe the model's structure (names,
//! constraint kinds, sparsity patterns).
#![allow(non_snake_case)]

use super::body::{Temps, lets, local, value};
use super::signature::{Names, Types};
use crate::differentiate::Derived;
use crate::graph::{Graph, Id, Node, Var};
use crate::lower::{Constraint, Kind, Model};
use proc_macro2::TokenStream;
use quote::quote;

/// Where one output goes: `out[i]`, `out[(i, j)]` or `out[i][j]`.
pub(super) struct Write {
    target: TokenStream,
    id: Id,
    /// A value (not a derivative): always written, even where it is a structural zero, so that
    /// a caller may reuse the buffer of a value without zeroing it.
    value: bool,
}

/// A body computing `writes` (structural zeros of derivatives skipped when `skip_zeros`) and
/// then the expression `tail` makes of the values of `tail_roots`.
pub(super) fn body(
    g: &Graph,
    writes: &[Write],
    tail_roots: &[Id],
    skip_zeros: bool,
    tail: impl FnOnce(Vec<TokenStream>) -> TokenStream,
) -> TokenStream {
    let writes: Vec<&Write> = writes
        .iter()
        .filter(|w| w.value || !(skip_zeros && g.is_const(w.id, 0.0)))
        .collect();
    let mut roots: Vec<Id> = writes.iter().map(|w| w.id).collect();
    roots.extend_from_slice(tail_roots);
    let (lets, temps) = lets(g, &roots);
    let v = |id: Id, temps: &Temps| value(g, temps, id);
    let stores = writes.iter().map(|w| {
        let t = &w.target;
        let v = v(w.id, &temps);
        quote!(#t = #v;)
    });
    let stores: Vec<TokenStream> = stores.collect();
    let tail = tail(tail_roots.iter().map(|&id| v(id, &temps)).collect());
    quote! { #lets #(#stores)* #tail }
}

fn writes(ids: &[Id], value: bool, target: impl Fn(usize) -> TokenStream) -> Vec<Write> {
    ids.iter()
        .enumerate()
        .map(|(i, &id)| Write {
            target: target(i),
            id,
            value,
        })
        .collect()
}

/// Derivative entries `name[i]` (a gradient), structural zeros skipped.
fn vector(name: &str, ids: &[Id]) -> Vec<Write> {
    let n = local(name);
    writes(ids, false, |i| quote!(#n[#i]))
}

/// Values `name[i]` (the next state, constraint values, bounds), every entry written.
pub(super) fn values(name: &str, ids: &[Id]) -> Vec<Write> {
    let n = local(name);
    writes(ids, true, |i| quote!(#n[#i]))
}

/// Entries `name[(i, j)]` of a nalgebra matrix, or `name[i][j]` of nested arrays.
pub(super) fn matrix(name: &str, rows: &[Vec<Id>], nalgebra: bool) -> Vec<Write> {
    let n = local(name);
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        out.extend(writes(r, false, |j| {
            if nalgebra {
                quote!(#n[(#i, #j)])
            } else {
                quote!(#n[#i][#j])
            }
        }));
    }
    out
}

fn pattern(g: &Graph, rows: &[Vec<Id>]) -> TokenStream {
    let rows = rows.iter().map(|r| {
        let e = r.iter().map(|&id| !g.is_const(id, 0.0));
        quote!([#(#e),*])
    });
    quote!([#(#rows),*])
}

/// An all-false pattern of `r` rows and `c` columns (the stubs').
fn no_pattern(r: usize, c: usize) -> TokenStream {
    let row = vec![quote!(false); c];
    let rows = vec![quote!([#(#row),*]); r];
    quote!([#(#rows),*])
}

/// An all-true pattern of `r` rows and `c` columns.
fn dense(r: usize, c: usize) -> TokenStream {
    let row = vec![quote!(true); c];
    let rows = vec![quote!([#(#row),*]); r];
    quote!([#(#rows),*])
}

fn kinds(rt: &TokenStream, cs: &[Constraint]) -> TokenStream {
    let k = cs.iter().map(|c| match c.kind {
        Kind::Control => quote!(#rt::ConstraintKind::Control),
        Kind::State => quote!(#rt::ConstraintKind::State),
        Kind::Mixed => quote!(#rt::ConstraintKind::Mixed),
        Kind::Initial => quote!(#rt::ConstraintKind::Initial),
    });
    quote!([#(#k),*])
}

fn simple(rt: &TokenStream, g: &Graph, cs: &[Constraint]) -> TokenStream {
    let k = cs.iter().map(|c| match g.node(c.g) {
        Node::Var(Var::X(i)) => quote!(#rt::SimpleBound::State(#i)),
        Node::Var(Var::U(i)) => quote!(#rt::SimpleBound::Control(#i)),
        _ => quote!(#rt::SimpleBound::No),
    });
    quote!([#(#k),*])
}

/// An associated constant of the `Problem` implementation: name, type, value.
type Const = (&'static str, TokenStream, TokenStream);

/// The associated constants of the `Problem` implementation, `(name, type, value)`; `d` is
/// `None` for stubs.
pub fn problem_consts(m: &Model, d: Option<&Derived>, rt: &TokenStream) -> Vec<Const> {
    let mut out = model_consts(m, rt);
    let Some(d) = d else {
        let (nx, nu, nc) = (m.states.len(), m.controls.len(), m.constraints.len());
        let bool_ = quote!(::core::primitive::bool);
        let pat = |r: usize, c: usize| quote!([[#bool_; #c]; #r]);
        out.extend([
            ("A_PATTERN", pat(nx, nx), no_pattern(nx, nx)),
            ("B_PATTERN", pat(nx, nu), no_pattern(nx, nu)),
            ("CX_PATTERN", pat(nc, nx), no_pattern(nc, nx)),
            ("CU_PATTERN", pat(nc, nu), no_pattern(nc, nu)),
            ("CONSTANT_COST_HESSIAN", bool_, quote!(false)),
        ]);
        return out;
    };
    out.extend(derived_consts(m, d));
    out
}

/// The constants of the model as declared: horizon, names, constraint kinds and texts, the
/// simple bounds, and the free initial states, globals, free final time and discrete map.
fn model_consts(m: &Model, rt: &TokenStream) -> Vec<Const> {
    let g = &m.graph;
    let (nx, nu, np) = (m.states.len(), m.controls.len(), m.params.len());
    let (nc, nt) = (m.constraints.len(), m.terminal_constraints.len());
    let str_ = quote!(&'static ::core::primitive::str);
    let bool_ = quote!(::core::primitive::bool);
    let names = |l: &[String]| quote!([#(#l),*]);
    let (n, dt) = (m.horizon, super::body::float(m.dt));
    let mut out = vec![
        ("N", quote!(::core::primitive::usize), quote!(#n)),
        ("DT", quote!(::core::primitive::f64), dt),
        ("STATE_NAMES", quote!([#str_; #nx]), names(&m.states)),
        ("CONTROL_NAMES", quote!([#str_; #nu]), names(&m.controls)),
        ("PARAM_NAMES", quote!([#str_; #np]), names(&m.params)),
        (
            "CONSTRAINT_KINDS",
            quote!([#rt::ConstraintKind; #nc]),
            kinds(rt, &m.constraints),
        ),
        (
            "SIMPLE_BOUNDS",
            quote!([#rt::SimpleBound; #nc]),
            simple(rt, g, &m.constraints),
        ),
        (
            "TERMINAL_SIMPLE_BOUNDS",
            quote!([#rt::SimpleBound; #nt]),
            simple(rt, g, &m.terminal_constraints),
        ),
    ];
    let texts = |cs: &[Constraint]| {
        let t = cs.iter().map(|c| c.text.as_str());
        quote!([#(#t),*])
    };
    out.push((
        "CONSTRAINT_TEXT",
        quote!([#str_; #nc]),
        texts(&m.constraints),
    ));
    out.push((
        "TERMINAL_CONSTRAINT_TEXT",
        quote!([#str_; #nt]),
        texts(&m.terminal_constraints),
    ));
    if m.free_initial.contains(&true) {
        let f = &m.free_initial;
        out.push(("FREE_INITIAL", quote!([#bool_; #nx]), quote!([#(#f),*])));
    }
    if !m.globals.is_empty() {
        let g = &m.globals;
        out.push((
            "GLOBALS",
            quote!(&'static [::core::primitive::usize]),
            quote!(&[#(#g),*]),
        ));
    }
    if let Some(t) = m.time {
        out.push((
            "TIME",
            quote!(::core::option::Option<::core::primitive::usize>),
            quote!(::core::option::Option::Some(#t)),
        ));
    }
    if m.method == crate::lower::Method::Discrete {
        out.push(("DISCRETE", bool_, quote!(true)));
    }
    out
}

/// The constants of the derivatives' structure: the sparsity patterns of the Jacobians and
/// Hessians, whether the cost's Hessian is constant, and the exact Hessian and soft rows.
fn derived_consts(m: &Model, d: &Derived) -> Vec<Const> {
    let g = &m.graph;
    let (nx, nu) = (m.states.len(), m.controls.len());
    let (nc, nt) = (m.constraints.len(), m.terminal_constraints.len());
    let bool_ = quote!(::core::primitive::bool);
    let pat = |r: usize, c: usize| quote!([[#bool_; #c]; #r]);
    // Hessian sparsity: of the Lagrangian with `hessian exact;`, else of the cost.
    let (hq, hs, hr, hn) = match &d.lagrangian {
        Some(h) => (&h.qxx, &h.qux, &h.quu, &h.nxx),
        None => (&d.lxx, &d.lux, &d.luu, &d.mxx),
    };
    let constant_hessian = d
        .lxx
        .iter()
        .chain(&d.lux)
        .chain(&d.luu)
        .chain(&d.mxx)
        .flatten()
        .all(|&id| g.as_const(id).is_some());
    let (a_pattern, b_pattern) = dynamics_patterns(m, d);
    // The exact Hessian of an implicit step is dense in the states and controls.
    let implicit_exact = m.method.implicit_stages().is_some() && d.lagrangian.is_some();
    let (q_pattern, s_pattern, r_pattern) = if implicit_exact {
        (dense(nx, nx), dense(nu, nx), dense(nu, nu))
    } else {
        (pattern(g, hq), pattern(g, hs), pattern(g, hr))
    };
    let mut out = vec![
        ("A_PATTERN", pat(nx, nx), a_pattern),
        ("B_PATTERN", pat(nx, nu), b_pattern),
        ("CX_PATTERN", pat(nc, nx), pattern(g, &d.cx)),
        ("CU_PATTERN", pat(nc, nu), pattern(g, &d.cu)),
        (
            "CONSTANT_COST_HESSIAN",
            bool_.clone(),
            quote!(#constant_hessian),
        ),
        ("Q_PATTERN", pat(nx, nx), q_pattern),
        ("S_PATTERN", pat(nu, nx), s_pattern),
        ("R_PATTERN", pat(nu, nu), r_pattern),
        ("QN_PATTERN", pat(nx, nx), pattern(g, hn)),
    ];
    if d.lagrangian.is_some() {
        out.push(("EXACT_HESSIAN", bool_.clone(), quote!(true)));
    }
    if d.rows.is_some() {
        out.push(("ROW_CURVATURE", bool_.clone(), quote!(true)));
    }
    if m.has_soft() {
        let soft = |cs: &[Constraint]| {
            let s = cs.iter().map(|c| c.soft.is_some());
            quote!([#(#s),*])
        };
        out.push(("SOFT", quote!([#bool_; #nc]), soft(&m.constraints)));
        out.push((
            "TERMINAL_SOFT",
            quote!([#bool_; #nt]),
            soft(&m.terminal_constraints),
        ));
    }
    out
}

/// The sparsity patterns of the integrator map's Jacobians `A` and `B`. An implicit step's
/// `d.a`, `d.b` are the ODE's Jacobians: its own pattern is their reachability.
fn dynamics_patterns(m: &Model, d: &Derived) -> (TokenStream, TokenStream) {
    match m.method.implicit_stages() {
        Some(_) => {
            let (a, b) = super::implicit::patterns(m, d);
            let rows = |p: Vec<Vec<bool>>| {
                let r = p.into_iter().map(|r| quote!([#(#r),*]));
                quote!([#(#r),*])
            };
            (rows(a), rows(b))
        }
        None => (pattern(&m.graph, &d.a), pattern(&m.graph, &d.b)),
    }
}

/// The body of the generated function `name`.
pub fn real_body(name: &str, m: &Model, d: &Derived, n: &Names, t: &Types) -> TokenStream {
    if let Some(b) = super::implicit::real_body(name, m, d, n, t) {
        return b;
    }
    if let Some(b) = inherent_body(name, m, n, &t.problem) {
        return b;
    }
    problem_body(name, m, d, t)
}

/// The body of the inherent function `name`, `None` for a function of the `Problem` trait.
/// The inherent functions on arrays are the trait's on nalgebra types, converted: the
/// integrator map and its sensitivities are compiled once per problem.
fn inherent_body(name: &str, m: &Model, n: &Names, problem: &TokenStream) -> Option<TokenStream> {
    let b = match name {
        "ode" => body(&m.graph, &[], &m.ode, false, |v| quote!([#(#v),*])),
        "discrete_dynamics" => {
            let (args, x, u, p) = vectors(n);
            let next = &n.next;
            quote! {
                #args
                let #next = <Self as #problem>::dynamics(&#x, &#u, &#p);
                ::core::convert::From::from(#next)
            }
        }
        "try_discrete_dynamics" => {
            let (args, x, u, p) = vectors(n);
            let (next, rt) = (&n.next, &m.runtime);
            let (f, v) = (local("failure"), local("v"));
            quote! {
                #args
                let #next = <Self as #problem>::dynamics(&#x, &#u, &#p);
                if ::core::iter::Iterator::all(&mut #next.iter(), |#v| <::core::primitive::f64>::is_finite(*#v)) {
                    return ::core::result::Result::Ok(::core::convert::From::from(#next));
                }
                ::core::result::Result::Err(match <Self as #problem>::dynamics_failure(&#x, &#u, &#p) {
                    ::core::option::Option::Some(#f) => #rt::Error::IntegratorFailed {
                        stage: 0,
                        step: #f.step,
                        residual: #f.residual,
                        singular: #f.singular,
                    },
                    ::core::option::Option::None => #rt::Error::ModelNonFinite {
                        what: "dynamics",
                        stage: 0,
                    },
                })
            }
        }
        "discrete_dynamics_jacobian" => {
            let (args, x, u, p) = vectors(n);
            let (next, A, B, rt) = (&n.next, &n.A, &n.B, &m.runtime);
            // The matrices start at zero (nalgebra's `zero`: `Default` stops at 32 rows), and row
            // `i` of `A` is the `i`-th column of its transpose, the `i`-th array of its storage.
            quote! {
                #args
                let mut #next = #rt::nalgebra::zero();
                let mut #A = #rt::nalgebra::zero();
                let mut #B = #rt::nalgebra::zero();
                <Self as #problem>::dynamics_sens(&#x, &#u, &#p, &mut #next, &mut #A, &mut #B);
                (
                    ::core::convert::From::from(#A.transpose()),
                    ::core::convert::From::from(#B.transpose()),
                )
            }
        }
        "solver" => {
            let rt = &m.runtime;
            quote!(#rt::Solver::new(<#rt::SqpOptions as ::core::default::Default>::default()))
        }
        "solver_with" => {
            let (rt, o) = (&m.runtime, &n.options);
            quote!(#rt::Solver::new(#o))
        }
        "try_solver_with" => {
            let (rt, o) = (&m.runtime, &n.options);
            quote!(#rt::Solver::try_new(#o))
        }
        _ => return None,
    };
    Some(b)
}

/// The body of the `Problem` function `name`.
fn problem_body(name: &str, m: &Model, d: &Derived, t: &Types) -> TokenStream {
    let g = &m.graph;
    let (nx, ..) = t.dims;
    let f64_ = quote!(::core::primitive::f64);
    let none = |_: Vec<TokenStream>| quote!();
    let one = |mut v: Vec<TokenStream>| v.pop().unwrap_or_default();
    let gs: Vec<Id> = m.constraints.iter().map(|c| c.g).collect();
    let ts: Vec<Id> = m.terminal_constraints.iter().map(|c| c.g).collect();
    match name {
        "soft_weights" => soft_weights(g, &m.constraints),
        "terminal_soft_weights" => soft_weights(g, &m.terminal_constraints),
        "dynamics" => {
            let x = quote!(#f64_);
            body(g, &[], &d.f, false, |v| {
                let rt = &m.runtime;
                quote!(<#rt::nalgebra::SVector<#x, #nx> as ::core::convert::From<[#x; #nx]>>::from([#(#v),*]))
            })
        }
        "dynamics_sens" => {
            let mut w = values("next", &d.f);
            w.extend(matrix("A", &d.a, true));
            w.extend(matrix("B", &d.b, true));
            body(g, &w, &[], true, none)
        }
        "stage_cost" => body(g, &[], &[m.stage_cost], false, one),
        "stage_cost_grad" => {
            let mut w = vector("gx", &d.lx);
            w.extend(vector("gu", &d.lu));
            body(g, &w, &[m.stage_cost], true, one)
        }
        "stage_cost_hess" => {
            let mut w = matrix("Q", &d.lxx, true);
            w.extend(matrix("S", &d.lux, true));
            w.extend(matrix("R", &d.luu, true));
            body(g, &w, &[], true, none)
        }
        "terminal_cost" => body(g, &[], &[m.terminal_cost], false, one),
        "terminal_cost_grad" => body(g, &vector("gx", &d.mx), &[m.terminal_cost], true, one),
        "terminal_cost_hess" => body(g, &matrix("Q", &d.mxx, true), &[], true, none),
        "constraints" => body(g, &values("g", &gs), &[], false, none),
        "constraints_jac" => {
            let mut w = values("g", &gs);
            w.extend(matrix("Cx", &d.cx, true));
            w.extend(matrix("Cu", &d.cu, true));
            body(g, &w, &[], true, none)
        }
        "constraint_bounds" => body(g, &bounds(&m.constraints), &[], false, none),
        "terminal_constraints" => body(g, &values("g", &ts), &[], false, none),
        "terminal_constraints_jac" => {
            let mut w = values("g", &ts);
            w.extend(matrix("Cx", &d.tx, true));
            body(g, &w, &[], true, none)
        }
        "terminal_constraint_bounds" => body(g, &bounds(&m.terminal_constraints), &[], false, none),
        "stage_lagrangian_hess" | "terminal_lagrangian_hess" => {
            let h = d
                .lagrangian
                .as_ref()
                .expect("declared with `hessian exact;`");
            let terminal = name == "terminal_lagrangian_hess";
            hessian_body(g, [&h.qxx, &h.qux, &h.quu, &h.nxx], terminal)
        }
        "stage_rows_hess" | "terminal_rows_hess" => {
            let h = d.rows.as_ref().expect("emitted for curved rows only");
            let terminal = name == "terminal_rows_hess";
            hessian_body(g, [&h.qxx, &h.qux, &h.quu, &h.nxx], terminal)
        }
        other => unreachable!("no body for `{other}`"),
    }
}

/// The body writing Hessian blocks `Q`, `S`, `R` of a stage (`[qxx, qux, quu, _]`), or with
/// `terminal` the last node's `Q` (`nxx`).
fn hessian_body(g: &Graph, [qxx, qux, quu, nxx]: [&[Vec<Id>]; 4], terminal: bool) -> TokenStream {
    let none = |_: Vec<TokenStream>| quote!();
    if terminal {
        return body(g, &matrix("Q", nxx, true), &[], true, none);
    }
    let mut w = matrix("Q", qxx, true);
    w.extend(matrix("S", qux, true));
    w.extend(matrix("R", quu, true));
    body(g, &w, &[], true, none)
}

/// The writes of the rows' bounds, `lo[i]` then `hi[i]`.
fn bounds(cs: &[Constraint]) -> Vec<Write> {
    let mut w = values("lo", &cs.iter().map(|c| c.lo).collect::<Vec<_>>());
    w.extend(values("hi", &cs.iter().map(|c| c.hi).collect::<Vec<_>>()));
    w
}

/// The body writing the weights `l1[i]`, `l2[i]` of the soft rows; the hard rows' are 0.
fn soft_weights(g: &Graph, cs: &[Constraint]) -> TokenStream {
    let (l1, l2) = (local("l1"), local("l2"));
    let mut w = Vec::new();
    let mut zeros = Vec::new();
    for (i, c) in cs.iter().enumerate() {
        match c.soft {
            Some((a, b)) => {
                w.extend(writes(&[a], true, |_| quote!(#l1[#i])));
                w.extend(writes(&[b], true, |_| quote!(#l2[#i])));
            }
            None => zeros.push(quote!(#l1[#i] = 0.0; #l2[#i] = 0.0;)),
        }
    }
    let b = body(g, &w, &[], false, |_| quote!());
    quote!(#(#zeros)* #b)
}

/// The arguments `x`, `u`, `p` of an inherent function, arrays, rebound as the nalgebra vectors
/// that the `Problem` trait's function they are passed to takes.
fn vectors(n: &Names) -> (TokenStream, TokenStream, TokenStream, TokenStream) {
    let (x, u, p) = (&n.x, &n.u, &n.p);
    let args = quote! {
        let #x = ::core::convert::From::from(*#x);
        let #u = ::core::convert::From::from(*#u);
        let #p = ::core::convert::From::from(*#p);
    };
    (args, quote!(#x), quote!(#u), quote!(#p))
}
