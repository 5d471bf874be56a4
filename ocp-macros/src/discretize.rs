//! Discretisation: the integrator map `F(x, u, p)` over one interval, built in the graph from
//! the ODE nodes, so that its exact Jacobian is the symbolic derivative of the map itself.

use crate::graph::{Graph, Id, Var};
use crate::lower::Method;
use std::collections::HashMap;

/// Nodes of `F(x, u, p)`: `steps` steps of `method` with `h = dt / steps`.
pub fn discretize(
    g: &mut Graph,
    ode: &[Id],
    (nu, np): (usize, usize),
    method: Method,
    steps: usize,
    dt: f64,
) -> Vec<Id> {
    let h = dt / steps as f64;
    let u: Vec<Id> = (0..nu).map(|i| g.var(Var::U(i))).collect();
    let p: Vec<Id> = (0..np).map(|i| g.var(Var::P(i))).collect();
    let zero = g.constant(0.0);
    let mut x: Vec<Id> = (0..ode.len()).map(|i| g.var(Var::X(i))).collect();
    let f = |g: &mut Graph, at: &[Id]| -> Vec<Id> {
        let map = |v: Var| match v {
            Var::X(i) => at[i],
            Var::U(i) => u[i],
            Var::P(i) => p[i],
            // Multipliers and `tau` never appear in the dynamics.
            Var::Lam(_) | Var::Mu(_) | Var::MuT(_) | Var::Tau => zero,
        };
        let mut memo = HashMap::new();
        ode.iter()
            .map(|&e| g.substitute(e, &map, &mut memo))
            .collect()
    };
    for _ in 0..steps {
        x = match method {
            Method::Euler => {
                let k1 = f(g, &x);
                axpy(g, &x, h, &k1)
            }
            Method::Rk4 => {
                let k1 = f(g, &x);
                let x2 = axpy(g, &x, h / 2.0, &k1);
                let k2 = f(g, &x2);
                let x3 = axpy(g, &x, h / 2.0, &k2);
                let k3 = f(g, &x3);
                let x4 = axpy(g, &x, h, &k3);
                let k4 = f(g, &x4);
                let two = g.constant(2.0);
                let sum: Vec<Id> = (0..x.len())
                    .map(|i| {
                        let a = g.mul(two, k2[i]);
                        let b = g.mul(two, k3[i]);
                        let s = g.add(k1[i], a);
                        let s = g.add(s, b);
                        g.add(s, k4[i])
                    })
                    .collect();
                axpy(g, &x, h / 6.0, &sum)
            }
        };
    }
    x
}

/// `x + a * k`, elementwise.
fn axpy(g: &mut Graph, x: &[Id], a: f64, k: &[Id]) -> Vec<Id> {
    let a = g.constant(a);
    x.iter()
        .zip(k)
        .map(|(&xi, &ki)| {
            let t = g.mul(a, ki);
            g.add(xi, t)
        })
        .collect()
}
