//! The one list of what the generated type offers: its constants and the signatures of its
//! functions, inherent and of the runtime's `Problem` trait. The real implementation and the
//! stubs emitted after an error both take their items from here, so they cannot drift apart.
#![allow(non_snake_case)]

use crate::lower::Model;
use proc_macro2::TokenStream;
use quote::quote;

use super::body::local;

/// The types the signatures are written in, for one problem.
pub struct Types {
    pub rt: TokenStream,
    pub f64_: TokenStream,
    pub usize_: TokenStream,
    pub X: TokenStream,
    pub U: TokenStream,
    pub P: TokenStream,
    pub G: TokenStream,
    pub T: TokenStream,
    pub Mxx: TokenStream,
    pub Mxu: TokenStream,
    pub Mux: TokenStream,
    pub Muu: TokenStream,
    pub Mcx: TokenStream,
    pub Mcu: TokenStream,
    pub Mtx: TokenStream,
    pub solver: TokenStream,
    /// The runtime's `Problem` trait for these dimensions.
    pub problem: TokenStream,
    /// The dimensions as const-generic arguments: `NX, NU, NP, NC, NT`.
    pub dim_args: TokenStream,
    pub dims: (usize, usize, usize, usize, usize),
}

impl Types {
    pub fn new(m: &Model) -> Self {
        let rt = m.runtime.clone();
        let (nx, nu, np) = (m.states.len(), m.controls.len(), m.params.len());
        let (nc, nt) = (m.constraints.len(), m.terminal_constraints.len());
        let f64_ = quote!(::core::primitive::f64);
        let na = quote!(#rt::nalgebra);
        let vec = |n: usize| quote!(#na::SVector<#f64_, #n>);
        let mat = |r: usize, c: usize| quote!(#na::SMatrix<#f64_, #r, #c>);
        let dim_args = quote!(#nx, #nu, #np, #nc, #nt);
        Types {
            solver: quote!(#rt::Solver<Self, #dim_args>),
            problem: quote!(#rt::Problem<#dim_args>),
            dim_args,
            usize_: quote!(::core::primitive::usize),
            X: vec(nx),
            U: vec(nu),
            P: vec(np),
            G: vec(nc),
            T: vec(nt),
            Mxx: mat(nx, nx),
            Mxu: mat(nx, nu),
            Mux: mat(nu, nx),
            Muu: mat(nu, nu),
            Mcx: mat(nc, nx),
            Mcu: mat(nc, nu),
            Mtx: mat(nt, nx),
            dims: (nx, nu, np, nc, nt),
            f64_,
            rt,
        }
    }
}

/// One function: its doc (inherent functions only), name, parameters and return type.
pub struct Sig {
    pub doc: &'static str,
    pub name: &'static str,
    pub params: TokenStream,
    pub ret: TokenStream,
}

fn sig(doc: &'static str, name: &'static str, params: TokenStream, ret: TokenStream) -> Sig {
    Sig {
        doc,
        name,
        params,
        ret,
    }
}

/// The parameter names the bodies use, with the hygiene of generated locals.
pub struct Names {
    pub x: syn::Ident,
    pub u: syn::Ident,
    pub p: syn::Ident,
    pub next: syn::Ident,
    pub A: syn::Ident,
    pub B: syn::Ident,
    pub gx: syn::Ident,
    pub gu: syn::Ident,
    pub Q: syn::Ident,
    pub S: syn::Ident,
    pub R: syn::Ident,
    pub g: syn::Ident,
    pub Cx: syn::Ident,
    pub Cu: syn::Ident,
    pub lo: syn::Ident,
    pub hi: syn::Ident,
    pub options: syn::Ident,
    pub lam: syn::Ident,
    pub mu: syn::Ident,
    pub mu_t: syn::Ident,
    pub l1: syn::Ident,
    pub l2: syn::Ident,
}

impl Names {
    pub fn new() -> Self {
        Names {
            x: local("x"),
            u: local("u"),
            p: local("p"),
            next: local("next"),
            A: local("A"),
            B: local("B"),
            gx: local("gx"),
            gu: local("gu"),
            Q: local("Q"),
            S: local("S"),
            R: local("R"),
            g: local("g"),
            Cx: local("Cx"),
            Cu: local("Cu"),
            lo: local("lo"),
            hi: local("hi"),
            options: local("options"),
            lam: local("lam"),
            mu: local("mu"),
            mu_t: local("mu_t"),
            l1: local("l1"),
            l2: local("l2"),
        }
    }
}

/// The inherent functions of the problem's type, on plain arrays (without `ode` for a
/// discrete map).
pub fn inherent(t: &Types, n: &Names, method: crate::lower::Method) -> Vec<Sig> {
    let discrete = method == crate::lower::Method::Discrete;
    let Types {
        f64_, rt, solver, ..
    } = t;
    let (nx, nu, np, ..) = t.dims;
    let Names {
        x, u, p, options, ..
    } = n;
    let args = quote!(#x: &[#f64_; #nx], #u: &[#f64_; #nu], #p: &[#f64_; #np]);
    let step = if discrete {
        " The next state: the declared map `next(x, u, p)`."
    } else if method.implicit_stages().is_some() {
        " The state after one interval `DT` with the declared implicit integrator; NaN where its Newton iteration fails (`Problem::dynamics_failure` says why)."
    } else {
        " The state after one interval `DT` with the declared integrator."
    };
    let mut out = vec![
        sig(
            " The continuous-time dynamics `dx/dt = f(x, u, p)`.",
            "ode",
            args.clone(),
            quote!([#f64_; #nx]),
        ),
        sig(
            step,
            "discrete_dynamics",
            args.clone(),
            quote!([#f64_; #nx]),
        ),
        sig(
            " The state after one interval, or why the step fails: `Error::IntegratorFailed` where the Newton iteration of an implicit integrator (`gauss`, `radau`) does not converge, `Error::ModelNonFinite` where a value is not finite (`stage` 0: one interval).",
            "try_discrete_dynamics",
            args.clone(),
            quote!(::core::result::Result<[#f64_; #nx], #rt::Error>),
        ),
        sig(
            " The exact Jacobians of `discrete_dynamics`, row-major: `a[i][j]` = d next_i / d x_j, `b[i][j]` = d next_i / d u_j.",
            "discrete_dynamics_jacobian",
            args,
            quote!(([[#f64_; #nx]; #nx], [[#f64_; #nu]; #nx])),
        ),
        sig(
            " A solver with default options.",
            "solver",
            quote!(),
            solver.clone(),
        ),
        sig(
            " A solver with the given options (checked when the solver is used).",
            "solver_with",
            quote!(#options: #rt::SqpOptions),
            solver.clone(),
        ),
        sig(
            " A solver with the given options, or the error of the first invalid one.",
            "try_solver_with",
            quote!(#options: #rt::SqpOptions),
            quote!(::core::result::Result<#solver, #rt::Error>),
        ),
    ];
    if discrete {
        out.retain(|s| s.name != "ode");
    }
    out
}

/// Which optional functions a `Problem` implementation has.
pub struct Optional {
    /// The Lagrangian Hessians (`hessian exact;`).
    pub exact: bool,
    /// The weights of the soft rows.
    pub soft: bool,
    /// The report of a failed implicit step (which the trait otherwise provides).
    pub implicit: bool,
    /// The rows' Hessians (some row is not linear).
    pub curved: bool,
}

/// The functions of the `Problem` implementation, on nalgebra types, with the `optional` ones.
pub fn problem(t: &Types, n: &Names, optional: Optional) -> Vec<Sig> {
    let Optional {
        exact,
        soft,
        implicit,
        curved,
    } = optional;
    let mut out = dynamics_and_costs(t, n);
    out.extend(constraint_functions(t, n));
    if exact {
        out.extend(lagrangian_hessians(t, n));
    }
    if curved {
        out.extend(rows_hessians(t, n));
    }
    if implicit {
        let Types { X, U, P, rt, .. } = t;
        let Names { x, u, p, .. } = n;
        out.push(sig(
            "",
            "dynamics_failure",
            quote!(#x: &#X, #u: &#U, #p: &#P),
            quote!(::core::option::Option<#rt::integrator::StepFailure>),
        ));
    }
    if soft {
        out.extend(soft_weights(t, n));
    }
    out
}

/// The `Problem` functions of the dynamics and the costs, with their derivatives.
fn dynamics_and_costs(t: &Types, n: &Names) -> Vec<Sig> {
    let Types {
        f64_,
        X,
        U,
        P,
        Mxx,
        Mxu,
        Mux,
        Muu,
        ..
    } = t;
    let Names {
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
        ..
    } = n;
    let none = quote!(());
    vec![
        sig(
            "",
            "dynamics",
            quote!(#x: &#X, #u: &#U, #p: &#P),
            quote!(#X),
        ),
        sig(
            "",
            "dynamics_sens",
            quote!(#x: &#X, #u: &#U, #p: &#P, #next: &mut #X, #A: &mut #Mxx, #B: &mut #Mxu),
            none.clone(),
        ),
        sig(
            "",
            "stage_cost",
            quote!(#x: &#X, #u: &#U, #p: &#P),
            quote!(#f64_),
        ),
        sig(
            "",
            "stage_cost_grad",
            quote!(#x: &#X, #u: &#U, #p: &#P, #gx: &mut #X, #gu: &mut #U),
            quote!(#f64_),
        ),
        sig(
            "",
            "stage_cost_hess",
            quote!(#x: &#X, #u: &#U, #p: &#P, #Q: &mut #Mxx, #S: &mut #Mux, #R: &mut #Muu),
            none.clone(),
        ),
        sig("", "terminal_cost", quote!(#x: &#X, #p: &#P), quote!(#f64_)),
        sig(
            "",
            "terminal_cost_grad",
            quote!(#x: &#X, #p: &#P, #gx: &mut #X),
            quote!(#f64_),
        ),
        sig(
            "",
            "terminal_cost_hess",
            quote!(#x: &#X, #p: &#P, #Q: &mut #Mxx),
            none,
        ),
    ]
}

/// The `Problem` functions of the path and terminal constraints: values, Jacobians, bounds.
fn constraint_functions(t: &Types, n: &Names) -> Vec<Sig> {
    let Types {
        X,
        U,
        P,
        G,
        T,
        Mcx,
        Mcu,
        Mtx,
        ..
    } = t;
    let Names {
        x,
        u,
        p,
        g,
        Cx,
        Cu,
        lo,
        hi,
        ..
    } = n;
    let none = quote!(());
    vec![
        sig(
            "",
            "constraints",
            quote!(#x: &#X, #u: &#U, #p: &#P, #g: &mut #G),
            none.clone(),
        ),
        sig(
            "",
            "constraints_jac",
            quote!(#x: &#X, #u: &#U, #p: &#P, #g: &mut #G, #Cx: &mut #Mcx, #Cu: &mut #Mcu),
            none.clone(),
        ),
        sig(
            "",
            "constraint_bounds",
            quote!(#p: &#P, #lo: &mut #G, #hi: &mut #G),
            none.clone(),
        ),
        sig(
            "",
            "terminal_constraints",
            quote!(#x: &#X, #p: &#P, #g: &mut #T),
            none.clone(),
        ),
        sig(
            "",
            "terminal_constraints_jac",
            quote!(#x: &#X, #p: &#P, #g: &mut #T, #Cx: &mut #Mtx),
            none.clone(),
        ),
        sig(
            "",
            "terminal_constraint_bounds",
            quote!(#p: &#P, #lo: &mut #T, #hi: &mut #T),
            none,
        ),
    ]
}

/// The `Problem` functions of the Lagrangian Hessians (`hessian exact;`).
fn lagrangian_hessians(t: &Types, n: &Names) -> [Sig; 2] {
    hessians(
        t,
        n,
        ["stage_lagrangian_hess", "terminal_lagrangian_hess"],
        true,
    )
}

/// The `Problem` functions of the rows' Hessians (some row is not linear).
fn rows_hessians(t: &Types, n: &Names) -> [Sig; 2] {
    hessians(t, n, ["stage_rows_hess", "terminal_rows_hess"], false)
}

/// A stage and a terminal Hessian function named `names`: the stage's with the dynamics'
/// multipliers `lam` if `dynamics`, both with the rows' `mu` (and `mu_t` at the last node).
fn hessians(t: &Types, n: &Names, names: [&'static str; 2], dynamics: bool) -> [Sig; 2] {
    let Types {
        X,
        U,
        P,
        G,
        T,
        Mxx,
        Mux,
        Muu,
        ..
    } = t;
    let Names {
        x,
        u,
        p,
        Q,
        S,
        R,
        lam,
        mu,
        mu_t,
        ..
    } = n;
    let lam = if dynamics {
        quote!(#lam: &#X,)
    } else {
        quote!()
    };
    let none = quote!(());
    [
        sig(
            "",
            names[0],
            quote!(
                #x: &#X, #u: &#U, #p: &#P, #lam #mu: &#G,
                #Q: &mut #Mxx, #S: &mut #Mux, #R: &mut #Muu
            ),
            none.clone(),
        ),
        sig(
            "",
            names[1],
            quote!(#x: &#X, #p: &#P, #mu: &#G, #mu_t: &#T, #Q: &mut #Mxx),
            none,
        ),
    ]
}

/// The `Problem` functions of the weights of the soft rows, path and terminal.
fn soft_weights(t: &Types, n: &Names) -> [Sig; 2] {
    let Types { P, G, T, .. } = t;
    let Names { p, l1, l2, .. } = n;
    let none = quote!(());
    [
        sig(
            "",
            "soft_weights",
            quote!(#p: &#P, #l1: &mut #G, #l2: &mut #G),
            none.clone(),
        ),
        sig(
            "",
            "terminal_soft_weights",
            quote!(#p: &#P, #l1: &mut #T, #l2: &mut #T),
            none,
        ),
    ]
}

/// The constants of the problem's type, `(doc, name, type, value)`.
pub fn constants(t: &Types, m: &Model) -> Vec<(String, syn::Ident, TokenStream, TokenStream)> {
    let Types { f64_, usize_, .. } = t;
    let (nx, nu, np, nc, nt) = t.dims;
    let n = m.horizon;
    let dt = super::body::float(m.dt);
    let id = |s: &str| syn::Ident::new(s, proc_macro2::Span::call_site());
    let mut out = vec![
        (
            " Number of states.".to_string(),
            id("NX"),
            usize_.clone(),
            quote!(#nx),
        ),
        (
            " Number of controls.".into(),
            id("NU"),
            usize_.clone(),
            quote!(#nu),
        ),
        (
            " Number of params (per stage).".into(),
            id("NP"),
            usize_.clone(),
            quote!(#np),
        ),
        (
            " Number of shooting intervals.".into(),
            id("N"),
            usize_.clone(),
            quote!(#n),
        ),
        (
            " Interval length in seconds.".into(),
            id("DT"),
            f64_.clone(),
            dt,
        ),
        (
            " Number of path constraint rows.".into(),
            id("NC"),
            usize_.clone(),
            quote!(#nc),
        ),
        (
            " Number of terminal constraint rows.".into(),
            id("NT"),
            usize_.clone(),
            quote!(#nt),
        ),
    ];
    let mut taken: Vec<String> = out.iter().map(|(_, c, _, _)| c.to_string()).collect();
    taken.extend(
        inherent(t, &Names::new(), m.method)
            .iter()
            .map(|s| s.name.to_string()),
    );
    for c in &m.consts {
        // A constant named like a generated item (`N`, `DT`, `solver`…) stays internal.
        let name = c.name.to_string();
        if taken.contains(&name) {
            continue;
        }
        let v = super::body::float(c.value);
        out.push((
            format!(" The problem's constant `{}`.", c.name),
            c.name.clone(),
            f64_.clone(),
            v,
        ));
    }
    out
}
