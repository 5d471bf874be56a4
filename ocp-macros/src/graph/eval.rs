//! Numeric evaluation of a node, the oracle that the engine's own tests compare against.

use super::{Graph, Id, Node, Var};

/// Evaluates `root` at the given state, control and param values.
pub fn eval(g: &Graph, root: Id, x: &[f64], u: &[f64], p: &[f64]) -> f64 {
    let top = root.0 as usize;
    let reach = g.reachable(&[root], top + 1);
    let mut v = vec![0.0; top + 1];
    for i in 0..=top {
        if !reach[i] {
            continue;
        }
        let val = |c: Id| v[c.0 as usize];
        v[i] = match g.node(Id(i as u32)) {
            Node::Const(bits) => f64::from_bits(bits),
            Node::Var(Var::X(j)) => x[j],
            Node::Var(Var::U(j)) => u[j],
            Node::Var(Var::P(j)) => p[j],
            // Multipliers only appear in Lagrangian Hessians, which these tests do not evaluate.
            Node::Var(Var::Lam(_) | Var::Mu(_) | Var::MuT(_) | Var::Tau | Var::Dt) => f64::NAN,
            Node::Add(a, b) => val(a) + val(b),
            Node::Sub(a, b) => val(a) - val(b),
            Node::Mul(a, b) => val(a) * val(b),
            Node::Div(a, b) => val(a) / val(b),
            Node::Neg(a) => -val(a),
            Node::Powi(a, n) => val(a).powi(n),
            Node::Powf(a, b) => val(a).powf(val(b)),
            Node::F1(f, a) => f.apply(val(a)),
            Node::F2(f, a, b) => f.apply(val(a), val(b)),
        };
    }
    v[top]
}
