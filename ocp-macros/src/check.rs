//! Semantic checks of a lowered model, each a property no correct problem violates: constant
//! bounds that exclude every value, constraints on one expression that contradict each other,
//! and a problem too large for the solver's memory. Every error is reported at the tokens
//! responsible; lowering already checked names, uses and constant expressions.

use crate::ctxt::Ctxt;
use crate::graph::Graph;
use crate::lower::{Constraint, Kind, Model};
use std::collections::HashMap;

/// Largest memory the solver of one problem may need, in bytes (4 GiB).
pub const MEMORY_LIMIT: f64 = 4.0 * GIB;

const GIB: f64 = (1u64 << 30) as f64;

/// Runs every check on `m`.
pub fn check(m: &Model, cx: &Ctxt) {
    let g = &m.graph;
    let path = rows(g, &m.constraints, cx);
    let terminal = rows(g, &m.terminal_constraints, cx);
    rows(g, &m.initial_constraints, cx);
    // State rows of `subject_to` also hold at the last stage, beside the terminal rows.
    for (id, (lo, hi)) in &terminal {
        if let Some(&(plo, phi)) = path.get(id) {
            let c = m
                .terminal_constraints
                .iter()
                .rev()
                .find(|c| c.g == *id)
                .expect("the row exists");
            if c.kind == Kind::State && lo.max(plo) > hi.min(phi) {
                cx.push(c.spans.error(format!(
                    "this terminal constraint contradicts a state constraint of `subject_to` on the same expression, which also holds at the last stage: together they require {}",
                    interval(lo.max(plo), hi.min(phi))
                )));
            }
        }
    }
    memory(m, cx);
}

/// Checks the constant bounds of `rows`, alone and together with the earlier rows on the same
/// expression; returns the bounds each expression must satisfy.
fn rows(g: &Graph, rows: &[Constraint], cx: &Ctxt) -> HashMap<crate::graph::Id, (f64, f64)> {
    let mut seen: HashMap<crate::graph::Id, (f64, f64)> = HashMap::new();
    for c in rows {
        let (Some(lo), Some(hi)) = (g.as_const(c.lo), g.as_const(c.hi)) else {
            continue;
        };
        if lo > hi {
            cx.push(c.bound_spans.error(format!(
                "this constraint can never hold: its lower bound {lo} is above its upper bound {hi}"
            )));
            continue;
        }
        if c.soft.is_some() {
            // A soft row may contradict others: its violation is priced, not forbidden.
            continue;
        }
        match seen.get_mut(&c.g) {
            Some((a, b)) => {
                let (nlo, nhi) = (a.max(lo), b.min(hi));
                if nlo > nhi {
                    cx.push(c.spans.error(format!(
                        "this constraint contradicts an earlier one on the same expression: together they require {}",
                        interval(nlo, nhi)
                    )));
                } else {
                    (*a, *b) = (nlo, nhi);
                }
            }
            None => {
                seen.insert(c.g, (lo, hi));
            }
        }
    }
    seen
}

fn interval(lo: f64, hi: f64) -> String {
    format!("a value of at least {lo} and at most {hi}")
}

/// The memory the solver's workspaces take, in bytes, for a problem of these dimensions:
/// the condensed QP in `nv = N * NU` variables with `m` general rows (Hessian, constraint
/// matrix, and the dense solver's factor and three `nv x nv` work matrices), its elastic copy
/// (one more variable, twice the rows), and the condensing's sensitivities `G_{k,j}`, `N (N + 1)
/// / 2` blocks of `NX x NU`. Vectors are left out: this is a lower estimate.
pub fn solver_memory(nx: usize, nu: usize, n: usize, m: usize) -> f64 {
    let (nx, nu, n, m) = (nx as f64, nu as f64, n as f64, m as f64);
    let nv = n * nu;
    let e = nv + 1.0;
    let dense = 5.0 * nv * nv + 2.0 * m * nv;
    let elastic = 5.0 * e * e + 4.0 * m * e;
    let condensing = n * (n + 1.0) / 2.0 * nx * nu;
    8.0 * (dense + elastic + condensing)
}

fn memory(m: &Model, cx: &Ctxt) {
    let Some(spans) = m.horizon_spans else {
        return;
    };
    let (nx, nu, n) = (m.states.len(), m.controls.len(), m.horizon);
    // General QP rows: every path row at each stage it holds at, except the simple bounds on
    // controls (bounds of the QP's variables), and the terminal rows.
    let mut bounded = vec![false; nu];
    let mut general = 0;
    for c in &m.constraints {
        match m.graph.node(c.g) {
            crate::graph::Node::Var(crate::graph::Var::U(i))
                if c.kind == Kind::Control && !bounded[i] =>
            {
                bounded[i] = true;
            }
            _ => general += 1,
        }
    }
    let rows = n * general + m.terminal_constraints.len();
    let bytes = solver_memory(nx, nu, n, rows);
    if bytes > MEMORY_LIMIT {
        cx.push(spans.error(format!(
            "the solver of this problem would need about {:.1} GiB of memory, more than the limit of {:.0} GiB: its condensed QP has N * NU = {} variables and {rows} rows, and its dense matrices grow as their square; shorten the horizon",
            bytes / GIB,
            MEMORY_LIMIT / GIB,
            n * nu,
        )));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memory_estimate_counts_the_dense_matrices() {
        // 100 variables, no rows, one state: 10 n^2 + 10 n + 5 floats and 5050 blocks.
        let b = solver_memory(1, 1, 100, 0);
        assert_eq!(b, 8.0 * (5.0 * 1e4 + 5.0 * 101.0 * 101.0 + 5050.0));
        // The paper's problem is far below the limit, a horizon of 100000 far above.
        assert!(solver_memory(9, 6, 30, 400) < 1e8);
        assert!(solver_memory(2, 1, 100_000, 100_000) > 100.0 * MEMORY_LIMIT);
    }
}
