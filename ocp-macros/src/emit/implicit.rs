//! The bodies of the dynamics for an implicit integrator (`gauss`, `radau`): the ODE and its
//! exact Jacobians as a closure, handed to the runtime's collocation step, which runs Newton's
//! method and takes the sensitivities from the implicit function theorem, and with `hessian
//! exact;` the Hessian of `lam' F` from the ODE's second derivatives. A step that fails returns
//! NaN, and `dynamics_failure` tells the solver why.
#![allow(non_snake_case)]

use super::body::{float, local};
use super::functions::{body, matrix, values};
use super::signature::{Names, Types};
use crate::differentiate::Derived;
use crate::discretize::Interval;
use crate::graph::Graph;
use crate::lower::{Method, Model};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The body of `dynamics`, `dynamics_sens`, `dynamics_failure` or `stage_lagrangian_hess`,
/// or `None` for another function. `d.f`, `d.a`, `d.b` are the ODE and its Jacobians.
pub fn real_body(name: &str, m: &Model, d: &Derived, n: &Names, t: &Types) -> Option<TokenStream> {
    let s = m.method.implicit_stages()?;
    let g = &m.graph;
    let (nx, nu, ..) = t.dims;
    let ns = nx * s;
    let (rt, f64_, X, Mxx, Mxu) = (&t.rt, &t.f64_, &t.X, &t.Mxx, &t.Mxu);
    let (x, ode, h) = (&n.x, local("ode"), local("h"));
    let (f, fx, fu) = (local("f"), local("fx"), local("fu"));
    let mut w = values("f", &d.f);
    w.extend(matrix("fx", &d.a, true));
    w.extend(matrix("fu", &d.b, true));
    let ode_body = body(g, &w, &[], true, |_| quote!());
    let interval = match m.interval {
        Interval::Fixed(v) => float(v),
        // The ODE is then `(T / N) f` (see `discretize`), over a unit interval.
        Interval::Free(_) => float(1.0),
    };
    let tableau = match m.method {
        Method::Gauss(_) => format_ident!("GAUSS_{}", s),
        _ => format_ident!("RADAU_{}", s),
    };
    let steps = m.steps;
    let setup = quote! {
        let #ode = |#x: &#X, #f: &mut #X, #fx: &mut #Mxx, #fu: &mut #Mxu| { #ode_body };
        let #h: #f64_ = { #interval };
    };
    let step = |sens: TokenStream| {
        quote! {
            #rt::integrator::collocation::<#nx, #nu, #s, #ns, _>(
                &#rt::integrator::#tableau, #h, #steps, #x, #ode, #sens,
            )
        }
    };
    let none = quote!(::core::option::Option::None);
    let v = local("v");
    let nan = quote!(<#f64_>::NAN);
    Some(match name {
        "dynamics" => {
            let call = step(none);
            quote! {
                #setup
                match #call {
                    ::core::result::Result::Ok(#v) => #v,
                    ::core::result::Result::Err(_) => <#X>::from_element(#nan),
                }
            }
        }
        "dynamics_failure" => {
            let call = step(none);
            quote! {
                #setup
                #call.err()
            }
        }
        "dynamics_sens" => {
            let (next, A, B, dh) = (&n.next, &n.A, &n.B, local("dh"));
            let call = step(quote!(::core::option::Option::Some(
                #rt::integrator::Sensitivities { A: &mut *#A, B: &mut *#B, dh: &mut #dh }
            )));
            quote! {
                #setup
                let mut #dh = <#X>::zeros();
                match #call {
                    ::core::result::Result::Ok(#v) => *#next = #v,
                    ::core::result::Result::Err(_) => {
                        #next.fill(#nan);
                        #A.fill(#nan);
                        #B.fill(#nan);
                    }
                }
            }
        }
        "stage_lagrangian_hess" => {
            let h_ = d.lagrangian.as_ref()?;
            let [oxx, oux, ouu] = h_.ode.as_ref()?;
            let (Q, S, R, lam) = (&n.Q, &n.S, &n.R, &n.lam);
            let (Mux, Muu) = (&t.Mux, &t.Muu);
            // `l + mu' g` from the graph, `lam' F` from the runtime.
            let mut w = matrix("Q", &h_.qxx, true);
            w.extend(matrix("S", &h_.qux, true));
            w.extend(matrix("R", &h_.quu, true));
            let own = body(g, &w, &[], true, |_| quote!());
            let (hxx, hux, huu) = (local("hxx"), local("hux"), local("huu"));
            let mut w = matrix("hxx", oxx, true);
            w.extend(matrix("hux", oux, true));
            w.extend(matrix("huu", ouu, true));
            let hess_body = body(g, &w, &[], true, |_| quote!());
            let (ode_hess, fq, fs, fr) = (local("ode_hess"), local("fq"), local("fs"), local("fr"));
            let done = local("done");
            quote! {
                #own
                #setup
                let #ode_hess = |#x: &#X, #lam: &#X, #hxx: &mut #Mxx, #hux: &mut #Mux, #huu: &mut #Muu| {
                    #hess_body
                };
                let mut #fq = <#Mxx>::zeros();
                let mut #fs = <#Mux>::zeros();
                let mut #fr = <#Muu>::zeros();
                let #done = #rt::integrator::collocation_hessian::<#nx, #nu, #s, #ns, #steps, _, _>(
                    &#rt::integrator::#tableau, #h, #x, #ode, #ode_hess, #lam,
                    &mut #fq, &mut #fs, &mut #fr,
                );
                match #done {
                    ::core::result::Result::Ok(()) => {
                        *#Q += #fq;
                        *#S += #fs;
                        *#R += #fr;
                    }
                    ::core::result::Result::Err(_) => {
                        #Q.fill(#nan);
                        #S.fill(#nan);
                        #R.fill(#nan);
                    }
                }
            }
        }
        _ => return None,
    })
}

/// The structural sparsity of `dF/dx` and `dF/du` of an implicit step: the state `i` reaches
/// state `j` through the ODE's dependencies (and itself; with free final time the ODE is
/// `(T / N) f`, which depends on `T`).
pub fn patterns(m: &Model, d: &Derived) -> (Vec<Vec<bool>>, Vec<Vec<bool>>) {
    let g: &Graph = &m.graph;
    let nx = d.a.len();
    let nz = |id| !g.is_const(id, 0.0);
    let mut reach: Vec<Vec<bool>> = (0..nx)
        .map(|i| (0..nx).map(|j| i == j || nz(d.a[i][j])).collect())
        .collect();
    // Transitive closure (Warshall).
    for k in 0..nx {
        for i in 0..nx {
            if reach[i][k] {
                for j in 0..nx {
                    if reach[k][j] {
                        reach[i][j] = true;
                    }
                }
            }
        }
    }
    let nu = d.b.first().map_or(0, Vec::len);
    let b = (0..nx)
        .map(|i| {
            (0..nu)
                .map(|c| (0..nx).any(|j| reach[i][j] && nz(d.b[j][c])))
                .collect()
        })
        .collect();
    (reach, b)
}
