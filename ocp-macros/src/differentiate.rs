//! Differentiation of the whole model: sensitivities of the integrator map, cost gradients and
//! Hessians, constraint Jacobians. Every entry is a node; a constant zero is a structural zero.

use crate::graph::{Graph, Id, Var};
use crate::lower::{Constraint, Model};

/// Every function the generated code evaluates, as nodes of the model's graph.
pub struct Derived {
    /// `F(x, u, p)`.
    pub f: Vec<Id>,
    /// `dF/dx`, row-major.
    pub a: Vec<Vec<Id>>,
    /// `dF/du`, row-major.
    pub b: Vec<Vec<Id>>,
    pub lx: Vec<Id>,
    pub lu: Vec<Id>,
    pub lxx: Vec<Vec<Id>>,
    pub lux: Vec<Vec<Id>>,
    pub luu: Vec<Vec<Id>>,
    pub mx: Vec<Id>,
    pub mxx: Vec<Vec<Id>>,
    pub cx: Vec<Vec<Id>>,
    pub cu: Vec<Vec<Id>>,
    pub tx: Vec<Vec<Id>>,
    /// With `hessian exact;`: the Hessian blocks of the stage Lagrangian `l + lam' F + mu' g`
    /// (`Q`, `S`, `R`) and of the terminal one `m + mu' g + mu_t' g_N` (state rows of `g`).
    pub lagrangian: Option<Lagrangian>,
}

/// Hessian blocks of the Lagrangians.
pub struct Lagrangian {
    pub qxx: Vec<Vec<Id>>,
    pub qux: Vec<Vec<Id>>,
    pub quu: Vec<Vec<Id>>,
    pub nxx: Vec<Vec<Id>>,
}

/// `d outs_i / d vars_j` as rows.
fn jacobian(g: &mut Graph, outs: &[Id], vars: &[Var]) -> Vec<Vec<Id>> {
    let cols: Vec<Vec<Id>> = vars.iter().map(|&v| g.derivatives(outs, v)).collect();
    (0..outs.len())
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect()
}

/// Differentiates the lowered model; `f` is the integrator map from `discretize`.
pub fn differentiate(m: &mut Model, f: Vec<Id>) -> Derived {
    let nx = m.states.len();
    let nu = m.controls.len();
    let xs: Vec<Var> = (0..nx).map(Var::X).collect();
    let us: Vec<Var> = (0..nu).map(Var::U).collect();
    let g = &mut m.graph;
    let a = jacobian(g, &f, &xs);
    let b = jacobian(g, &f, &us);

    let lx = jacobian(g, &[m.stage_cost], &xs).concat();
    let lu = jacobian(g, &[m.stage_cost], &us).concat();
    let lxx = symmetric(g, &lx, &xs);
    let lux = jacobian(g, &lu, &xs);
    let luu = symmetric(g, &lu, &us);
    let mx: Vec<Id> = jacobian(g, &[m.terminal_cost], &xs).concat();
    let mxx = symmetric(g, &mx, &xs);

    let gs: Vec<Id> = m.constraints.iter().map(|c: &Constraint| c.g).collect();
    let cx = jacobian(g, &gs, &xs);
    let cu = jacobian(g, &gs, &us);
    let ts: Vec<Id> = m.terminal_constraints.iter().map(|c| c.g).collect();
    let tx = jacobian(g, &ts, &xs);

    let lagrangian = m.exact_hessian.then(|| {
        // Gradients of the Lagrangians from the derivatives already built, then differentiated
        // once more.
        let weighted = |g: &mut Graph, base: &[Id], terms: &[(Var, Vec<Id>)]| -> Vec<Id> {
            let mut out = base.to_vec();
            for (w, row) in terms {
                let w = g.var(*w);
                for (o, &d) in out.iter_mut().zip(row.iter()) {
                    let t = g.mul(w, d);
                    *o = g.add(*o, t);
                }
            }
            out
        };
        // The rows weighted by the multipliers: dynamics (`lam`), then path rows (`mu`).
        let by_multiplier = |f: &'_ [Vec<Id>], c: &'_ [Vec<Id>]| -> Vec<(Var, Vec<Id>)> {
            let f = f.iter().enumerate().map(|(i, r)| (Var::Lam(i), r.clone()));
            let c = c
                .iter()
                .enumerate()
                .map(|(r, row)| (Var::Mu(r), row.clone()));
            f.chain(c).collect()
        };
        let sx = by_multiplier(&a, &cx);
        let su = by_multiplier(&b, &cu);
        let gx = weighted(g, &lx, &sx);
        let gu = weighted(g, &lu, &su);
        let mut tn: Vec<(Var, Vec<Id>)> = cx
            .iter()
            .enumerate()
            .filter(|(r, _)| m.constraints[*r].kind == crate::lower::Kind::State)
            .map(|(r, row)| (Var::Mu(r), row.clone()))
            .collect();
        tn.extend(
            tx.iter()
                .enumerate()
                .map(|(r, row)| (Var::MuT(r), row.clone())),
        );
        let gn = weighted(g, &mx, &tn);
        Lagrangian {
            qxx: symmetric(g, &gx, &xs),
            qux: jacobian(g, &gu, &xs),
            quu: symmetric(g, &gu, &us),
            nxx: symmetric(g, &gn, &xs),
        }
    });
    Derived {
        f,
        a,
        b,
        lx,
        lu,
        lxx,
        lux,
        luu,
        mx,
        mxx,
        cx,
        cu,
        tx,
        lagrangian,
    }
}

/// The Jacobian of a gradient, computed on the lower triangle and mirrored, so it is exactly
/// symmetric.
fn symmetric(g: &mut Graph, grad: &[Id], vars: &[Var]) -> Vec<Vec<Id>> {
    let mut h = jacobian(g, grad, vars);
    for i in 0..h.len() {
        let (upper, lower) = h.split_at_mut(i + 1);
        for (j, row) in lower.iter().enumerate() {
            upper[i][i + 1 + j] = row[i];
        }
    }
    h
}
