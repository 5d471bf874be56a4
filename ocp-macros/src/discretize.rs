//! Discretisation: the integrator map `F(x, u, p)` over one interval, built in the graph from
//! the ODE nodes, so that its exact Jacobian is the symbolic derivative of the map itself. With
//! free final time the interval is `T / N`, a node of the graph, so the map's derivatives with
//! respect to `T` are exact too; a discrete map is its own `F`.

use crate::graph::{Graph, Id, Var};
use crate::lower::Method;
use std::collections::HashMap;

/// The length of the time an integrator covers: a number, or a node of the graph (free final
/// time).
#[derive(Clone, Copy)]
pub enum Interval {
    Fixed(f64),
    Free(Id),
}

impl Interval {
    /// `self / d` as a node: for a fixed interval the constant computed as before, so that the
    /// generated code of a fixed-time problem is unchanged to the last bit.
    fn over(self, g: &mut Graph, d: f64) -> Id {
        match self {
            Interval::Fixed(h) => g.constant(h / d),
            Interval::Free(h) if d == 1.0 => h,
            Interval::Free(h) => {
                let c = g.constant(1.0 / d);
                g.mul(c, h)
            }
        }
    }

    /// `self * j / m` (the `j`-th of `m` sub-intervals).
    pub fn part(self, g: &mut Graph, j: usize, m: usize) -> Interval {
        match self {
            Interval::Fixed(dt) => Interval::Fixed(dt * j as f64 / m as f64),
            Interval::Free(h) => {
                let c = g.constant(j as f64 / m as f64);
                Interval::Free(g.mul(c, h))
            }
        }
    }
}

/// Nodes of `F(x, u, p)`: `steps` steps of `method` with `h = dt / steps`, or the map `ode`
/// itself for [`Method::Discrete`] and for the implicit methods (whose steps are solved at run
/// time from the ODE and its Jacobians).
pub fn discretize(
    g: &mut Graph,
    ode: &[Id],
    (nu, np): (usize, usize),
    method: Method,
    steps: usize,
    dt: Interval,
) -> Vec<Id> {
    // An implicit step is solved at run time: its map is the ODE itself, whose Jacobians the
    // collocation step is given. With free final time it is the ODE in the interval's own time,
    // `(T / N) f`, integrated over a unit interval: the same steps, and the derivatives in `T`
    // (first and second) are those of the graph.
    if method == Method::Discrete {
        return ode.to_vec();
    }
    if method.implicit_stages().is_some() {
        return match dt {
            Interval::Fixed(_) => ode.to_vec(),
            Interval::Free(h) => ode.iter().map(|&e| g.mul(h, e)).collect(),
        };
    }
    let h = match dt {
        Interval::Fixed(dt) => Interval::Fixed(dt / steps as f64),
        free => Interval::Free(free.over(g, steps as f64)),
    };
    let u: Vec<Id> = (0..nu).map(|i| g.var(Var::U(i))).collect();
    let p: Vec<Id> = (0..np).map(|i| g.var(Var::P(i))).collect();
    let zero = g.constant(0.0);
    let mut x: Vec<Id> = (0..ode.len()).map(|i| g.var(Var::X(i))).collect();
    let f = |g: &mut Graph, at: &[Id]| -> Vec<Id> {
        let map = |v: Var| match v {
            Var::X(i) => at[i],
            Var::U(i) => u[i],
            Var::P(i) => p[i],
            // Multipliers, `tau` and the grid's interval never appear in the ODE.
            Var::Lam(_) | Var::Mu(_) | Var::MuT(_) | Var::Tau | Var::Dt => zero,
        };
        let mut memo = HashMap::new();
        ode.iter()
            .map(|&e| g.substitute(e, &map, &mut memo))
            .collect()
    };
    for _ in 0..steps {
        x = match method {
            Method::Discrete | Method::Gauss(_) | Method::Radau(_) => {
                unreachable!("a map and an implicit step are not built in the graph")
            }
            Method::Euler => {
                let k1 = f(g, &x);
                let a = h.over(g, 1.0);
                axpy(g, &x, a, &k1)
            }
            Method::Rk4 => {
                let (half, whole, sixth) = (h.over(g, 2.0), h.over(g, 1.0), h.over(g, 6.0));
                let k1 = f(g, &x);
                let x2 = axpy(g, &x, half, &k1);
                let k2 = f(g, &x2);
                let x3 = axpy(g, &x, half, &k2);
                let k3 = f(g, &x3);
                let x4 = axpy(g, &x, whole, &k3);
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
                axpy(g, &x, sixth, &sum)
            }
        };
    }
    x
}

/// `x + a * k`, elementwise.
fn axpy(g: &mut Graph, x: &[Id], a: Id, k: &[Id]) -> Vec<Id> {
    x.iter()
        .zip(k)
        .map(|(&xi, &ki)| {
            let t = g.mul(a, ki);
            g.add(xi, t)
        })
        .collect()
}
