//! Constraints between the samples: a path row with `between(M)` also holds at the M - 1
//! points `t_k + j dt / M` inside each interval, on the state the declared integrator reaches
//! from `(x_k, u_k)` over `j dt / M` with `u_k` held. Each such point becomes one more row of
//! stage k (mixed, so it holds for k = 0..N-1), built in the graph from the partial
//! integrator map so that its derivatives are exact; `tau` is `j / M` in it and 0 at the node.

use crate::discretize::discretize;
use crate::graph::{Graph, Id, Var};
use crate::lower::{Constraint, Kind, Model};
use std::collections::HashMap;

/// Replaces each `between(M)` row of `model.constraints` by its node row followed by its
/// M - 1 intermediate rows; every other row is kept as it is.
pub fn expand(model: &mut Model) {
    if model.constraints.iter().all(|c| c.between.is_none()) {
        return;
    }
    let rows = std::mem::take(&mut model.constraints);
    let nu_np = (model.controls.len(), model.params.len());
    let dims = (model.states.len(), nu_np.0, nu_np.1);
    let mut out = Vec::with_capacity(rows.len());
    for c in rows {
        let Some(m) = c.between else {
            out.push(c);
            continue;
        };
        let g = &mut model.graph;
        let node = Constraint {
            between: None,
            ..at_point(g, &c, 0.0, None, dims)
        };
        out.push(node);
        for j in 1..m {
            let steps = (model.steps * j).div_ceil(m).max(1);
            let h = model.interval.part(g, j, m);
            let x = discretize(g, &model.ode, nu_np, model.method, steps, h);
            let row = at_point(g, &c, j as f64 / m as f64, Some(&x), dims);
            out.push(Constraint {
                kind: Kind::Mixed,
                between: None,
                ..row
            });
        }
    }
    model.constraints = out;
}

/// The row `c` with `tau` replaced by the constant `tau` and, when `x` is given, the states by
/// `x` (the nodes of the partial integrator map).
fn at_point(g: &mut Graph, c: &Constraint, tau: f64, x: Option<&[Id]>, dims: Dims) -> Constraint {
    let t = g.constant(tau);
    let xs: Vec<Id> = match x {
        Some(x) => x.to_vec(),
        None => (0..dims.0).map(|i| g.var(Var::X(i))).collect(),
    };
    let us: Vec<Id> = (0..dims.1).map(|i| g.var(Var::U(i))).collect();
    let ps: Vec<Id> = (0..dims.2).map(|i| g.var(Var::P(i))).collect();
    let zero = g.constant(0.0);
    let map = |v: Var| match v {
        Var::Tau => t,
        Var::X(i) => xs[i],
        Var::U(i) => us[i],
        Var::P(i) => ps[i],
        // Multipliers appear only in Hessians, built later; a nonuniform grid is refused with
        // `between` in lowering.
        Var::Lam(_) | Var::Mu(_) | Var::MuT(_) | Var::Dt => zero,
    };
    let mut memo = HashMap::new();
    let mut sub = |id: Id| g.substitute(id, &map, &mut memo);
    let text = match x {
        None => c.text.clone(),
        Some(_) => format!("{}, at tau = {tau}", c.text),
    };
    Constraint {
        g: sub(c.g),
        lo: sub(c.lo),
        hi: sub(c.hi),
        text,
        ..c.clone()
    }
}

/// `(NX, NU, NP)`.
type Dims = (usize, usize, usize);

#[cfg(test)]
mod tests {
    use crate::expand::expand;

    fn expand_str(body: &str) -> String {
        let src = format!(
            "problem P {{ states [s, q]; controls [c]; params [a, b]; horizon 3; dt 1.0; \
             integrator rk4(steps = 2); dynamics {{ dot(s) = c; dot(q) = s; }} \
             minimize {{ stage += sq(c); }} subject_to {{ {body} }} }}"
        );
        expand(src.parse().expect("tokens")).to_string()
    }

    #[test]
    fn between_rows_follow_their_node_row() {
        let out = expand_str("s >= a + tau * (b - a), between(4); c in -1.0..=1.0;");
        assert!(!out.contains("compile_error"), "{out}");
        assert!(
            out.contains("5 path and 0 terminal constraint rows"),
            "{out}"
        );
    }

    #[test]
    fn between_and_soft_combine_in_either_order() {
        for body in [
            "q <= 1.0, between(3), soft(l1 = 2.0);",
            "q <= 1.0, soft(l1 = 2.0), between(3);",
        ] {
            let out = expand_str(body);
            assert!(!out.contains("compile_error"), "{body}: {out}");
            assert!(out.contains("true , true , true"), "{body}: {out}");
        }
    }

    #[test]
    fn mistakes_are_spanned_errors() {
        for (body, msg) in [
            ("s >= 0.0, between(1);", "from 2 to 64"),
            ("s >= 0.0, between(2), between(3);", "given twice"),
            ("c <= 1.0, between(2);", "controls only"),
            ("s >= tau;", "exists only in a constraint"),
        ] {
            let out = expand_str(body);
            assert_eq!(out.matches("compile_error").count(), 1, "{body}: {out}");
            assert!(out.contains(msg), "{body}: {out}");
        }
    }
}
