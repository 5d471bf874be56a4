//! Emission: the problem's type, its inherent API and its `Problem` implementation, every body
//! straight-line code from the graph. Paths are fully qualified and the output depends only on
//! the input, so the same problem always expands to the same tokens.
#![allow(non_snake_case)]

mod body;

use crate::differentiate::Derived;
use crate::graph::{Graph, Id};
use crate::lower::{Constraint, Kind, Model};
use body::local;
use body::{float, lets, value};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use syn::Visibility;

/// Where one output goes: `out[i]`, `out[(i, j)]` or `out[i][j]`.
struct Write {
    target: TokenStream,
    id: Id,
    /// A value (not a derivative): always written, even where it is a structural zero, so that
    /// a caller may reuse the buffer of a value without zeroing it.
    value: bool,
}

/// A body computing `writes` (structural zeros of derivatives skipped when `skip_zeros`) and
/// then `tail`.
fn body(
    g: &Graph,
    writes: &[Write],
    extra_roots: &[Id],
    skip_zeros: bool,
    tail: TokenStream,
) -> TokenStream {
    let writes: Vec<&Write> = writes
        .iter()
        .filter(|w| w.value || !(skip_zeros && g.is_const(w.id, 0.0)))
        .collect();
    let mut roots: Vec<Id> = writes.iter().map(|w| w.id).collect();
    roots.extend_from_slice(extra_roots);
    let lets = lets(g, &roots);
    let stores = writes.iter().map(|w| {
        let t = &w.target;
        let v = value(g, w.id);
        quote!(#t = #v;)
    });
    quote! { #lets #(#stores)* #tail }
}

/// Derivative entries `name[i]` (a gradient), structural zeros skipped.
fn vector(name: &str, ids: &[Id]) -> Vec<Write> {
    let n = local(name);
    ids.iter()
        .enumerate()
        .map(|(i, &id)| Write {
            target: quote!(#n[#i]),
            id,
            value: false,
        })
        .collect()
}

/// Values `name[i]` (the next state, constraint values, bounds), every entry written.
fn values(name: &str, ids: &[Id]) -> Vec<Write> {
    let mut w = vector(name, ids);
    for e in &mut w {
        e.value = true;
    }
    w
}

fn matrix(name: &str, rows: &[Vec<Id>]) -> Vec<Write> {
    let n = local(name);
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        for (j, &id) in r.iter().enumerate() {
            out.push(Write {
                target: quote!(#n[(#i, #j)]),
                id,
                value: false,
            });
        }
    }
    out
}

fn nested(name: &str, rows: &[Vec<Id>]) -> Vec<Write> {
    let n = local(name);
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        for (j, &id) in r.iter().enumerate() {
            out.push(Write {
                target: quote!(#n[#i][#j]),
                id,
                value: false,
            });
        }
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

fn kinds(cs: &[Constraint]) -> TokenStream {
    let k = cs.iter().map(|c| match c.kind {
        Kind::Control => quote!(::ocp_runtime::ConstraintKind::Control),
        Kind::State => quote!(::ocp_runtime::ConstraintKind::State),
        Kind::Mixed => quote!(::ocp_runtime::ConstraintKind::Mixed),
    });
    quote!([#(#k),*])
}

fn simple(g: &Graph, cs: &[Constraint]) -> TokenStream {
    use crate::graph::{Node, Var};
    let k = cs.iter().map(|c| match g.node(c.g) {
        Node::Var(Var::X(i)) => quote!(::ocp_runtime::SimpleBound::State(#i)),
        Node::Var(Var::U(i)) => quote!(::ocp_runtime::SimpleBound::Control(#i)),
        _ => quote!(::ocp_runtime::SimpleBound::No),
    });
    quote!([#(#k),*])
}

fn names(list: &[String]) -> TokenStream {
    quote!([#(#list),*])
}

/// Everything the macro generates for one problem. With `derived == None` (the problem has
/// errors) every body is a stub, so that the user sees the macro's errors and no others.
pub fn emit(m: &Model, derived: Option<&Derived>) -> TokenStream {
    let g = &m.graph;
    let name = &m.name;
    let (nx, nu, np) = (m.states.len(), m.controls.len(), m.params.len());
    let (nc, nt) = (m.constraints.len(), m.terminal_constraints.len());
    let n = m.horizon;
    let dt = float(m.dt);
    let f64_ = quote!(::core::primitive::f64);
    let usize_ = quote!(::core::primitive::usize);
    let na = quote!(::ocp_runtime::nalgebra);
    let X = quote!(#na::SVector<#f64_, #nx>);
    let U = quote!(#na::SVector<#f64_, #nu>);
    let P = quote!(#na::SVector<#f64_, #np>);
    let G = quote!(#na::SVector<#f64_, #nc>);
    let T = quote!(#na::SVector<#f64_, #nt>);
    let mat = |r: usize, c: usize| quote!(#na::SMatrix<#f64_, #r, #c>);
    let (Mxx, Mxu, Mux, Muu, Mcx, Mcu, Mtx) = (
        mat(nx, nx),
        mat(nx, nu),
        mat(nu, nx),
        mat(nu, nu),
        mat(nc, nx),
        mat(nc, nu),
        mat(nt, nx),
    );
    let solver_ty = quote!(::ocp_runtime::Solver<#name, #nx, #nu, #np, #nc, #nt>);
    let [
        x,
        u,
        p,
        next,
        A,
        B,
        gx,
        gu,
        Q,
        S,
        R,
        gv,
        Cx,
        Cu,
        lo,
        hi,
        a,
        b,
        options,
        lam,
        mu,
        mu_t,
    ] = [
        "x", "u", "p", "next", "A", "B", "gx", "gu", "Q", "S", "R", "g", "Cx", "Cu", "lo", "hi",
        "a", "b", "options", "lam", "mu", "mu_t",
    ]
    .map(local);

    let docs = if m.docs.is_empty() {
        let d = format!(" Optimal control problem `{name}`, generated by `ocp!`.");
        quote!(#[doc = #d])
    } else {
        let d = &m.docs;
        quote!(#(#d)*)
    };
    let state_names = names(&m.states);
    let control_names = names(&m.controls);
    let param_names = names(&m.params);
    let kinds_c = kinds(&m.constraints);
    let simple_c = simple(g, &m.constraints);
    let simple_t = simple(g, &m.terminal_constraints);

    let stub = quote!(::core::unreachable!(
        "`ocp!` reported errors for this problem"
    ));
    let Some(d) = derived else {
        let z = |r: usize, c: usize| {
            let row = vec![quote!(false); c];
            let rows = vec![quote!([#(#row),*]); r];
            quote!([#(#rows),*])
        };
        let (pa, pb, pcx, pcu) = (z(nx, nx), z(nx, nu), z(nc, nx), z(nc, nu));
        let impls = quote! {
            #[allow(unused_variables, non_snake_case, dead_code, clippy::all)]
            impl #name {
                #[doc = " Number of states."] pub const NX: #usize_ = #nx;
                #[doc = " Number of controls."] pub const NU: #usize_ = #nu;
                #[doc = " Number of params."] pub const NP: #usize_ = #np;
                #[doc = " Number of shooting intervals."] pub const N: #usize_ = #n;
                #[doc = " Interval length in seconds."] pub const DT: #f64_ = #dt;
                #[doc = " Number of path constraint rows."] pub const NC: #usize_ = #nc;
                #[doc = " Number of terminal constraint rows."] pub const NT: #usize_ = #nt;
                #[doc = " Stub."] pub fn ode(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]) -> [#f64_; #nx] { #stub }
                #[doc = " Stub."] pub fn discrete_dynamics(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]) -> [#f64_; #nx] { #stub }
                #[doc = " Stub."] pub fn discrete_dynamics_jacobian(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]) -> ([[#f64_; #nx]; #nx], [[#f64_; #nu]; #nx]) { #stub }
                #[doc = " Stub."] pub fn solver() -> #solver_ty { #stub }
                #[doc = " Stub."] pub fn solver_with(#options: ::ocp_runtime::SqpOptions) -> #solver_ty { #stub }
            }
            #[allow(unused_variables, non_snake_case, clippy::all)]
            impl ::ocp_runtime::Problem<#nx, #nu, #np, #nc, #nt> for #name {
                const N: #usize_ = #n;
                const DT: #f64_ = #dt;
                const STATE_NAMES: [&'static ::core::primitive::str; #nx] = #state_names;
                const CONTROL_NAMES: [&'static ::core::primitive::str; #nu] = #control_names;
                const PARAM_NAMES: [&'static ::core::primitive::str; #np] = #param_names;
                const CONSTRAINT_KINDS: [::ocp_runtime::ConstraintKind; #nc] = #kinds_c;
                const SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; #nc] = #simple_c;
                const TERMINAL_SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; #nt] = #simple_t;
                const A_PATTERN: [[::core::primitive::bool; #nx]; #nx] = #pa;
                const B_PATTERN: [[::core::primitive::bool; #nu]; #nx] = #pb;
                const CX_PATTERN: [[::core::primitive::bool; #nx]; #nc] = #pcx;
                const CU_PATTERN: [[::core::primitive::bool; #nu]; #nc] = #pcu;
                const CONSTANT_COST_HESSIAN: bool = false;
                fn dynamics(#x: &#X, #u: &#U, #p: &#P) -> #X { #stub }
                fn dynamics_sens(#x: &#X, #u: &#U, #p: &#P, #next: &mut #X, #A: &mut #Mxx, #B: &mut #Mxu) { #stub }
                fn stage_cost(#x: &#X, #u: &#U, #p: &#P) -> #f64_ { #stub }
                fn stage_cost_grad(#x: &#X, #u: &#U, #p: &#P, #gx: &mut #X, #gu: &mut #U) -> #f64_ { #stub }
                fn stage_cost_hess(#x: &#X, #u: &#U, #p: &#P, #Q: &mut #Mxx, #S: &mut #Mux, #R: &mut #Muu) { #stub }
                fn terminal_cost(#x: &#X, #p: &#P) -> #f64_ { #stub }
                fn terminal_cost_grad(#x: &#X, #p: &#P, #gx: &mut #X) -> #f64_ { #stub }
                fn terminal_cost_hess(#x: &#X, #p: &#P, #Q: &mut #Mxx) { #stub }
                fn constraints(#x: &#X, #u: &#U, #p: &#P, #gv: &mut #G) { #stub }
                fn constraints_jac(#x: &#X, #u: &#U, #p: &#P, #gv: &mut #G, #Cx: &mut #Mcx, #Cu: &mut #Mcu) { #stub }
                fn constraint_bounds(#p: &#P, #lo: &mut #G, #hi: &mut #G) { #stub }
                fn terminal_constraints(#x: &#X, #p: &#P, #gv: &mut #T) { #stub }
                fn terminal_constraints_jac(#x: &#X, #p: &#P, #gv: &mut #T, #Cx: &mut #Mtx) { #stub }
                fn terminal_constraint_bounds(#p: &#P, #lo: &mut #T, #hi: &mut #T) { #stub }
            }
        };
        return wrap(m, &docs, &solver_ty, impls);
    };

    // Inherent API on plain arrays.
    let ode_vals: Vec<TokenStream> = m.ode.iter().map(|&id| value(g, id)).collect();
    let ode_body = body(g, &[], &m.ode, false, quote!([#(#ode_vals),*]));
    let f_vals: Vec<TokenStream> = d.f.iter().map(|&id| value(g, id)).collect();
    let dd_body = body(g, &[], &d.f, false, quote!([#(#f_vals),*]));
    let mut jac_writes = nested("a", &d.a);
    jac_writes.extend(nested("b", &d.b));
    let jac_body = body(g, &jac_writes, &[], true, quote!((#a, #b)));

    // Problem implementation on nalgebra types.
    let dyn_body = body(
        g,
        &[],
        &d.f,
        false,
        quote!(<#X as ::core::convert::From<[#f64_; #nx]>>::from([#(#f_vals),*])),
    );
    let mut sens = values("next", &d.f);
    sens.extend(matrix("A", &d.a));
    sens.extend(matrix("B", &d.b));
    let sens_body = body(g, &sens, &[], true, quote!());

    let l = value(g, m.stage_cost);
    let l_body = body(g, &[], &[m.stage_cost], false, quote!(#l));
    let mut lg = vector("gx", &d.lx);
    lg.extend(vector("gu", &d.lu));
    let lg_body = body(g, &lg, &[m.stage_cost], true, quote!(#l));
    let mut lh = matrix("Q", &d.lxx);
    lh.extend(matrix("S", &d.lux));
    lh.extend(matrix("R", &d.luu));
    let lh_body = body(g, &lh, &[], true, quote!());

    let mt = value(g, m.terminal_cost);
    let m_body = body(g, &[], &[m.terminal_cost], false, quote!(#mt));
    let mg_body = body(
        g,
        &vector("gx", &d.mx),
        &[m.terminal_cost],
        true,
        quote!(#mt),
    );
    let mh_body = body(g, &matrix("Q", &d.mxx), &[], true, quote!());

    let gs: Vec<Id> = m.constraints.iter().map(|c| c.g).collect();
    let c_body = body(g, &values("g", &gs), &[], false, quote!());
    let mut cj = values("g", &gs);
    cj.extend(matrix("Cx", &d.cx));
    cj.extend(matrix("Cu", &d.cu));
    let cj_body = body(g, &cj, &[], true, quote!());
    let mut cb = values(
        "lo",
        &m.constraints.iter().map(|c| c.lo).collect::<Vec<_>>(),
    );
    cb.extend(values(
        "hi",
        &m.constraints.iter().map(|c| c.hi).collect::<Vec<_>>(),
    ));
    let cb_body = body(g, &cb, &[], false, quote!());

    let ts: Vec<Id> = m.terminal_constraints.iter().map(|c| c.g).collect();
    let t_body = body(g, &values("g", &ts), &[], false, quote!());
    let mut tj = values("g", &ts);
    tj.extend(matrix("Cx", &d.tx));
    let tj_body = body(g, &tj, &[], true, quote!());
    let mut tb = values(
        "lo",
        &m.terminal_constraints
            .iter()
            .map(|c| c.lo)
            .collect::<Vec<_>>(),
    );
    tb.extend(values(
        "hi",
        &m.terminal_constraints
            .iter()
            .map(|c| c.hi)
            .collect::<Vec<_>>(),
    ));
    let tb_body = body(g, &tb, &[], false, quote!());

    let pa = pattern(g, &d.a);
    let pb = pattern(g, &d.b);
    let pcx = pattern(g, &d.cx);
    let pcu = pattern(g, &d.cu);
    // Hessian sparsity: of the Lagrangian with `hessian exact;`, else of the cost.
    let (hq, hs, hr, hn) = match &d.lagrangian {
        Some(h) => (&h.qxx, &h.qux, &h.quu, &h.nxx),
        None => (&d.lxx, &d.lux, &d.luu, &d.mxx),
    };
    let (pq, ps, pr, pn) = (
        pattern(g, hq),
        pattern(g, hs),
        pattern(g, hr),
        pattern(g, hn),
    );
    let lagrangian_items = match &d.lagrangian {
        None => quote!(),
        Some(h) => {
            let mut w = matrix("Q", &h.qxx);
            w.extend(matrix("S", &h.qux));
            w.extend(matrix("R", &h.quu));
            let stage = body(g, &w, &[], true, quote!());
            let terminal = body(g, &matrix("Q", &h.nxx), &[], true, quote!());
            let Lam = quote!(#na::SVector<#f64_, #nx>);
            quote! {
                const EXACT_HESSIAN: ::core::primitive::bool = true;
                #[inline]
                fn stage_lagrangian_hess(
                    #x: &#X, #u: &#U, #p: &#P, #lam: &#Lam, #mu: &#G,
                    #Q: &mut #Mxx, #S: &mut #Mux, #R: &mut #Muu,
                ) {
                    #stage
                }
                #[inline]
                fn terminal_lagrangian_hess(#x: &#X, #p: &#P, #mu: &#G, #mu_t: &#T, #Q: &mut #Mxx) {
                    #terminal
                }
            }
        }
    };
    let constant_hessian = d
        .lxx
        .iter()
        .chain(&d.lux)
        .chain(&d.luu)
        .chain(&d.mxx)
        .flatten()
        .all(|&id| g.as_const(id).is_some());

    let dims = format!(
        " {nx} states, {nu} controls, {np} params, horizon {n}, {nc} path and {nt} terminal constraint rows."
    );
    let docs = quote! {
        #docs
        #[doc = ""]
        #[doc = #dims]
    };
    let impls = quote! {
        #[allow(unused_variables, unused_mut, non_snake_case, dead_code, clippy::all)]
        impl #name {
            #[doc = " Number of states."]
            pub const NX: #usize_ = #nx;
            #[doc = " Number of controls."]
            pub const NU: #usize_ = #nu;
            #[doc = " Number of params (per stage)."]
            pub const NP: #usize_ = #np;
            #[doc = " Number of shooting intervals."]
            pub const N: #usize_ = #n;
            #[doc = " Interval length in seconds."]
            pub const DT: #f64_ = #dt;
            #[doc = " Number of path constraint rows."]
            pub const NC: #usize_ = #nc;
            #[doc = " Number of terminal constraint rows."]
            pub const NT: #usize_ = #nt;

            #[doc = " The continuous-time dynamics `dx/dt = f(x, u, p)`."]
            pub fn ode(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]) -> [#f64_; #nx] {
                #ode_body
            }

            #[doc = " The state after one interval `DT` with the declared integrator."]
            pub fn discrete_dynamics(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]) -> [#f64_; #nx] {
                #dd_body
            }

            #[doc = " The exact Jacobians of `discrete_dynamics`, row-major: `a[i][j]` = d next_i / d x_j, `b[i][j]` = d next_i / d u_j."]
            pub fn discrete_dynamics_jacobian(
                #x: &[#f64_; #nx],
                #u: &[#f64_; #nu],
                #p: &[#f64_; #np],
            ) -> ([[#f64_; #nx]; #nx], [[#f64_; #nu]; #nx]) {
                let mut #a = [[0.0; #nx]; #nx];
                let mut #b = [[0.0; #nu]; #nx];
                #jac_body
            }

            #[doc = " A solver with default options."]
            pub fn solver() -> #solver_ty {
                ::ocp_runtime::Solver::new(<::ocp_runtime::SqpOptions as ::core::default::Default>::default())
            }

            #[doc = " A solver with the given options (checked when the solver is used)."]
            pub fn solver_with(#options: ::ocp_runtime::SqpOptions) -> #solver_ty {
                ::ocp_runtime::Solver::new(#options)
            }
        }

        #[allow(unused_variables, unused_mut, non_snake_case, clippy::all)]
        impl ::ocp_runtime::Problem<#nx, #nu, #np, #nc, #nt> for #name {
            const N: #usize_ = #n;
            const DT: #f64_ = #dt;
            const STATE_NAMES: [&'static ::core::primitive::str; #nx] = #state_names;
            const CONTROL_NAMES: [&'static ::core::primitive::str; #nu] = #control_names;
            const PARAM_NAMES: [&'static ::core::primitive::str; #np] = #param_names;
            const CONSTRAINT_KINDS: [::ocp_runtime::ConstraintKind; #nc] = #kinds_c;
            const SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; #nc] = #simple_c;
            const TERMINAL_SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; #nt] = #simple_t;
            const A_PATTERN: [[::core::primitive::bool; #nx]; #nx] = #pa;
            const B_PATTERN: [[::core::primitive::bool; #nu]; #nx] = #pb;
            const CX_PATTERN: [[::core::primitive::bool; #nx]; #nc] = #pcx;
            const CU_PATTERN: [[::core::primitive::bool; #nu]; #nc] = #pcu;
            const CONSTANT_COST_HESSIAN: bool = #constant_hessian;
            const Q_PATTERN: [[::core::primitive::bool; #nx]; #nx] = #pq;
            const S_PATTERN: [[::core::primitive::bool; #nx]; #nu] = #ps;
            const R_PATTERN: [[::core::primitive::bool; #nu]; #nu] = #pr;
            const QN_PATTERN: [[::core::primitive::bool; #nx]; #nx] = #pn;
            #lagrangian_items

            #[inline]
            fn dynamics(#x: &#X, #u: &#U, #p: &#P) -> #X {
                #dyn_body
            }
            #[inline]
            fn dynamics_sens(#x: &#X, #u: &#U, #p: &#P, #next: &mut #X, #A: &mut #Mxx, #B: &mut #Mxu) {
                #sens_body
            }
            #[inline]
            fn stage_cost(#x: &#X, #u: &#U, #p: &#P) -> #f64_ {
                #l_body
            }
            #[inline]
            fn stage_cost_grad(#x: &#X, #u: &#U, #p: &#P, #gx: &mut #X, #gu: &mut #U) -> #f64_ {
                #lg_body
            }
            #[inline]
            fn stage_cost_hess(#x: &#X, #u: &#U, #p: &#P, #Q: &mut #Mxx, #S: &mut #Mux, #R: &mut #Muu) {
                #lh_body
            }
            #[inline]
            fn terminal_cost(#x: &#X, #p: &#P) -> #f64_ {
                #m_body
            }
            #[inline]
            fn terminal_cost_grad(#x: &#X, #p: &#P, #gx: &mut #X) -> #f64_ {
                #mg_body
            }
            #[inline]
            fn terminal_cost_hess(#x: &#X, #p: &#P, #Q: &mut #Mxx) {
                #mh_body
            }
            #[inline]
            fn constraints(#x: &#X, #u: &#U, #p: &#P, #gv: &mut #G) {
                #c_body
            }
            #[inline]
            fn constraints_jac(#x: &#X, #u: &#U, #p: &#P, #gv: &mut #G, #Cx: &mut #Mcx, #Cu: &mut #Mcu) {
                #cj_body
            }
            #[inline]
            fn constraint_bounds(#p: &#P, #lo: &mut #G, #hi: &mut #G) {
                #cb_body
            }
            #[inline]
            fn terminal_constraints(#x: &#X, #p: &#P, #gv: &mut #T) {
                #t_body
            }
            #[inline]
            fn terminal_constraints_jac(#x: &#X, #p: &#P, #gv: &mut #T, #Cx: &mut #Mtx) {
                #tj_body
            }
            #[inline]
            fn terminal_constraint_bounds(#p: &#P, #lo: &mut #T, #hi: &mut #T) {
                #tb_body
            }
        }
    };
    wrap(m, &docs, &solver_ty, impls)
}

/// Puts the problem's items in a private module of their own and re-exports the type and its
/// solver alias. Inside the module nothing that the user declares around the invocation is in
/// scope, so no `const R`, `struct A`, `static x` or shadowed prelude name can capture or break
/// a name of the generated code (a parameter named like a constant would be a constant pattern).
fn wrap(m: &Model, docs: &TokenStream, solver_ty: &TokenStream, impls: TokenStream) -> TokenStream {
    let name = &m.name;
    let alias = format_ident!("{}Solver", name);
    let module = format_ident!("__ocp_{}", name);
    let (inner, outer) = visibilities(&m.vis);
    quote! {
        #[doc(hidden)]
        #[allow(non_snake_case, dead_code, clippy::all)]
        mod #module {
            #docs
            #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::default::Default)]
            #inner struct #name;

            #[doc = " The solver type of this problem, as returned by its `solver()`."]
            #inner type #alias = #solver_ty;

            #impls
        }
        #[allow(unused_imports)]
        #outer use #module::{#name, #alias};
    }
}

/// The visibility of the items inside the problem's module, and of their re-export beside the
/// invocation, for the visibility the user wrote: the re-export gets the user's, the items one
/// level more, since they sit one module deeper.
fn visibilities(vis: &Visibility) -> (TokenStream, TokenStream) {
    match vis {
        Visibility::Public(_) => (quote!(pub), quote!(pub)),
        Visibility::Inherited => (quote!(pub(super)), quote!()),
        Visibility::Restricted(r) => {
            let path = &r.path;
            let first = path.segments.first().map(|s| s.ident.to_string());
            match first.as_deref() {
                Some("crate") => (quote!(#vis), quote!(#vis)),
                Some("self") if path.segments.len() == 1 => (quote!(pub(super)), quote!()),
                Some("self") => {
                    let rest = path.segments.iter().skip(1);
                    (quote!(pub(in super #(::#rest)*)), quote!(#vis))
                }
                _ => (quote!(pub(in super::#path)), quote!(#vis)),
            }
        }
    }
}
