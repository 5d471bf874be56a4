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

/// Hessian blocks of the Lagrangians. With an implicit integrator the stage blocks leave the
/// dynamics out (`l + mu' g` only): their part is the runtime's, from the Hessian blocks of
/// `lam' f(x, u)` of the ODE in `ode`.
pub struct Lagrangian {
    pub qxx: Vec<Vec<Id>>,
    pub qux: Vec<Vec<Id>>,
    pub quu: Vec<Vec<Id>>,
    pub nxx: Vec<Vec<Id>>,
    pub ode: Option<[Vec<Vec<Id>>; 3]>,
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
    // Hessians: exact for the terms as written, Gauss-Newton (`J'J`) for the `lsq` residuals,
    // so the gradients they are taken of leave the residuals out. Without residuals no node is
    // added (the expansion stays as it was).
    let (lx_h, lu_h, gn_xx, gn_ux, gn_uu) = if m.stage.lsq.is_empty() {
        (lx.clone(), lu.clone(), vec![], vec![], vec![])
    } else {
        let plain = [m.stage.plain];
        let (rx, ru) = (
            jacobian(g, &m.stage.lsq, &xs),
            jacobian(g, &m.stage.lsq, &us),
        );
        (
            jacobian(g, &plain, &xs).concat(),
            jacobian(g, &plain, &us).concat(),
            gauss_newton(g, &rx, &rx),
            gauss_newton(g, &ru, &rx),
            gauss_newton(g, &ru, &ru),
        )
    };
    let lxx = plus(symmetric(g, &lx_h, &xs), &gn_xx, g);
    let lux = plus(jacobian(g, &lu_h, &xs), &gn_ux, g);
    let luu = plus(symmetric(g, &lu_h, &us), &gn_uu, g);
    let mx: Vec<Id> = jacobian(g, &[m.terminal_cost], &xs).concat();
    let (mx_h, gn_nxx) = if m.terminal.lsq.is_empty() {
        (mx.clone(), vec![])
    } else {
        let rt = jacobian(g, &m.terminal.lsq, &xs);
        (
            jacobian(g, &[m.terminal.plain], &xs).concat(),
            gauss_newton(g, &rt, &rt),
        )
    };
    let mxx = plus(symmetric(g, &mx_h, &xs), &gn_nxx, g);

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
        // With an implicit integrator `a` and `b` are the ODE's Jacobians: the dynamics rows
        // are then the runtime's.
        let implicit = m.method.implicit_stages().is_some();
        let (fa, fb): (&[Vec<Id>], &[Vec<Id>]) = if implicit { (&[], &[]) } else { (&a, &b) };
        let sx = by_multiplier(fa, &cx);
        let su = by_multiplier(fb, &cu);
        let ode = implicit.then(|| {
            let rows = by_multiplier(&a, &[]);
            let zx = vec![g.constant(0.0); nx];
            let zu = vec![g.constant(0.0); nu];
            let ox = weighted(g, &zx, &rows);
            let ou = weighted(g, &zu, &by_multiplier(&b, &[]));
            [
                symmetric(g, &ox, &xs),
                jacobian(g, &ou, &xs),
                symmetric(g, &ou, &us),
            ]
        });
        let gx = weighted(g, &lx_h, &sx);
        let gu = weighted(g, &lu_h, &su);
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
        let gt = weighted(g, &mx_h, &tn);
        Lagrangian {
            qxx: plus(symmetric(g, &gx, &xs), &gn_xx, g),
            qux: plus(jacobian(g, &gu, &xs), &gn_ux, g),
            quu: plus(symmetric(g, &gu, &us), &gn_uu, g),
            nxx: plus(symmetric(g, &gt, &xs), &gn_nxx, g),
            ode,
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

/// `Ja' Jb` for residual Jacobians `Ja` (`r x n`) and `Jb` (`r x m`), as `n x m` rows; empty
/// when there are no residuals.
fn gauss_newton(g: &mut Graph, ja: &[Vec<Id>], jb: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let (Some(a0), Some(b0)) = (ja.first(), jb.first()) else {
        return Vec::new();
    };
    let (n, m) = (a0.len(), b0.len());
    let zero = g.constant(0.0);
    (0..n)
        .map(|i| {
            (0..m)
                .map(|j| {
                    ja.iter().zip(jb).fold(zero, |acc, (ra, rb)| {
                        let t = g.mul(ra[i], rb[j]);
                        g.add(acc, t)
                    })
                })
                .collect()
        })
        .collect()
}

/// `h + gn` entry-wise; `h` unchanged when `gn` is empty.
fn plus(mut h: Vec<Vec<Id>>, gn: &[Vec<Id>], g: &mut Graph) -> Vec<Vec<Id>> {
    for (row, add) in h.iter_mut().zip(gn) {
        for (e, &a) in row.iter_mut().zip(add) {
            *e = g.add(*e, a);
        }
    }
    h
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
