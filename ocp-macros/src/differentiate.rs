//! Differentiation of the whole model: sensitivities of the integrator map, cost gradients and
//! Hessians, constraint Jacobians. Every entry is a node; a constant zero is a structural zero.

use crate::graph::{Graph, Id, Var};
use crate::lower::{Constraint, Cost, Model};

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
    /// The Hessian blocks of the rows alone, `mu' g` at a stage and `mu' g + mu_t' g_N` at the
    /// last node, for the convex part of their curvature in the Gauss-Newton Hessian; `None`
    /// when every row is linear.
    pub rows: Option<RowsHessian>,
}

/// Hessian blocks of the rows weighted by their multipliers: `Q`, `S`, `R` at a stage, `QN` at
/// the last node.
pub struct RowsHessian {
    pub qxx: Vec<Vec<Id>>,
    pub qux: Vec<Vec<Id>>,
    pub quu: Vec<Vec<Id>>,
    pub nxx: Vec<Vec<Id>>,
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

/// The variables the stage functions are differentiated by.
struct Vars {
    x: Vec<Var>,
    u: Vec<Var>,
}

/// What a cost's Hessian blocks are built from: the gradients they are taken of (the `lsq`
/// residuals left out) and the Gauss-Newton blocks `J'J` of those residuals, empty without
/// residuals. The terminal cost has no control parts.
struct HessianParts {
    gx: Vec<Id>,
    gu: Vec<Id>,
    xx: Vec<Vec<Id>>,
    ux: Vec<Vec<Id>>,
    uu: Vec<Vec<Id>>,
}

/// Differentiates the lowered model; `f` is the integrator map from `discretize`.
pub fn differentiate(m: &mut Model, f: Vec<Id>) -> Derived {
    let v = Vars {
        x: (0..m.states.len()).map(Var::X).collect(),
        u: (0..m.controls.len()).map(Var::U).collect(),
    };
    let g = &mut m.graph;
    let a = jacobian(g, &f, &v.x);
    let b = jacobian(g, &f, &v.u);

    let lx = jacobian(g, &[m.stage_cost], &v.x).concat();
    let lu = jacobian(g, &[m.stage_cost], &v.u).concat();
    // Hessians: exact for the terms as written, Gauss-Newton (`J'J`) for the `lsq` residuals,
    // so the gradients they are taken of leave the residuals out. Without residuals no node is
    // added (the expansion stays as it was).
    let stage = stage_parts(g, &m.stage, &lx, &lu, &v);
    let lxx = plus(symmetric(g, &stage.gx, &v.x), &stage.xx, g);
    let lux = plus(jacobian(g, &stage.gu, &v.x), &stage.ux, g);
    let luu = plus(symmetric(g, &stage.gu, &v.u), &stage.uu, g);
    let mx: Vec<Id> = jacobian(g, &[m.terminal_cost], &v.x).concat();
    let terminal = terminal_parts(g, &m.terminal, &mx, &v.x);
    let mxx = plus(symmetric(g, &terminal.gx, &v.x), &terminal.xx, g);

    let gs: Vec<Id> = m.constraints.iter().map(|c: &Constraint| c.g).collect();
    let cx = jacobian(g, &gs, &v.x);
    let cu = jacobian(g, &gs, &v.u);
    let ts: Vec<Id> = m.terminal_constraints.iter().map(|c| c.g).collect();
    let tx = jacobian(g, &ts, &v.x);

    let mut d = Derived {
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
        lagrangian: None,
        rows: None,
    };
    d.rows = rows_hessian(g, &d, &m.constraints, &v);
    if m.exact_hessian {
        let implicit = m.method.implicit_stages().is_some();
        let parts = [&stage, &terminal];
        d.lagrangian = Some(lagrangian(g, &d, parts, &m.constraints, implicit, &v));
    }
    d
}

/// The stage cost's [`HessianParts`]; `lx` and `lu` are its gradients.
fn stage_parts(g: &mut Graph, cost: &Cost, lx: &[Id], lu: &[Id], v: &Vars) -> HessianParts {
    if cost.lsq.is_empty() {
        return HessianParts {
            gx: lx.to_vec(),
            gu: lu.to_vec(),
            xx: vec![],
            ux: vec![],
            uu: vec![],
        };
    }
    let plain = [cost.plain];
    let (rx, ru) = (jacobian(g, &cost.lsq, &v.x), jacobian(g, &cost.lsq, &v.u));
    HessianParts {
        gx: jacobian(g, &plain, &v.x).concat(),
        gu: jacobian(g, &plain, &v.u).concat(),
        xx: gauss_newton(g, &rx, &rx),
        ux: gauss_newton(g, &ru, &rx),
        uu: gauss_newton(g, &ru, &ru),
    }
}

/// The terminal cost's [`HessianParts`] (state parts only); `mx` is its gradient.
fn terminal_parts(g: &mut Graph, cost: &Cost, mx: &[Id], xs: &[Var]) -> HessianParts {
    let (gx, xx) = if cost.lsq.is_empty() {
        (mx.to_vec(), vec![])
    } else {
        let rt = jacobian(g, &cost.lsq, xs);
        (
            jacobian(g, &[cost.plain], xs).concat(),
            gauss_newton(g, &rt, &rt),
        )
    };
    HessianParts {
        gx,
        gu: vec![],
        xx,
        ux: vec![],
        uu: vec![],
    }
}

/// The Hessian blocks of the Lagrangians: the gradients of the stage and terminal costs'
/// `parts`, plus the rows of `d` weighted by their multipliers, differentiated once more. With
/// an implicit integrator `a` and `b` are the ODE's Jacobians: the dynamics rows are then the
/// runtime's, and the Hessian blocks of `lam' f(x, u)` are in `ode`.
fn lagrangian(
    g: &mut Graph,
    d: &Derived,
    [stage, terminal]: [&HessianParts; 2],
    rows: &[Constraint],
    implicit: bool,
    v: &Vars,
) -> Lagrangian {
    let (fa, fb): (&[Vec<Id>], &[Vec<Id>]) = if implicit { (&[], &[]) } else { (&d.a, &d.b) };
    let sx = by_multiplier(fa, &d.cx);
    let su = by_multiplier(fb, &d.cu);
    let ode = implicit.then(|| ode_hessian(g, d, v));
    let gx = weighted(g, &stage.gx, &sx);
    let gu = weighted(g, &stage.gu, &su);
    let gt = weighted(g, &terminal.gx, &terminal_rows(d, rows));
    Lagrangian {
        qxx: plus(symmetric(g, &gx, &v.x), &stage.xx, g),
        qux: plus(jacobian(g, &gu, &v.x), &stage.ux, g),
        quu: plus(symmetric(g, &gu, &v.u), &stage.uu, g),
        nxx: plus(symmetric(g, &gt, &v.x), &terminal.xx, g),
        ode,
    }
}

/// The rows of the last node by their multipliers: the path rows on the state alone (`mu`),
/// then the terminal rows (`mu_t`).
fn terminal_rows(d: &Derived, rows: &[Constraint]) -> Vec<(Var, Vec<Id>)> {
    let path =
        d.cx.iter()
            .enumerate()
            .filter(|(r, _)| rows[*r].kind == crate::lower::Kind::State)
            .map(|(r, row)| (Var::Mu(r), row.clone()));
    let terminal =
        d.tx.iter()
            .enumerate()
            .map(|(r, row)| (Var::MuT(r), row.clone()));
    path.chain(terminal).collect()
}

/// The Hessian blocks of the rows weighted by their multipliers, `None` if they are all
/// structurally zero (every row linear).
fn rows_hessian(g: &mut Graph, d: &Derived, rows: &[Constraint], v: &Vars) -> Option<RowsHessian> {
    let zx = vec![g.constant(0.0); v.x.len()];
    let zu = vec![g.constant(0.0); v.u.len()];
    let gx = weighted(g, &zx, &by_multiplier(&[], &d.cx));
    let gu = weighted(g, &zu, &by_multiplier(&[], &d.cu));
    let gt = weighted(g, &zx, &terminal_rows(d, rows));
    let h = RowsHessian {
        qxx: symmetric(g, &gx, &v.x),
        qux: jacobian(g, &gu, &v.x),
        quu: symmetric(g, &gu, &v.u),
        nxx: symmetric(g, &gt, &v.x),
    };
    let zero = |id: &Id| g.is_const(*id, 0.0);
    let linear = [&h.qxx, &h.qux, &h.quu, &h.nxx]
        .into_iter()
        .flatten()
        .flatten()
        .all(zero);
    (!linear).then_some(h)
}

/// The Hessian blocks `xx`, `ux`, `uu` of `lam' f(x, u)`, the ODE's Jacobians being `d.a` and
/// `d.b`.
fn ode_hessian(g: &mut Graph, d: &Derived, v: &Vars) -> [Vec<Vec<Id>>; 3] {
    let rows = by_multiplier(&d.a, &[]);
    let zx = vec![g.constant(0.0); v.x.len()];
    let zu = vec![g.constant(0.0); v.u.len()];
    let ox = weighted(g, &zx, &rows);
    let ou = weighted(g, &zu, &by_multiplier(&d.b, &[]));
    [
        symmetric(g, &ox, &v.x),
        jacobian(g, &ou, &v.x),
        symmetric(g, &ou, &v.u),
    ]
}

/// `base + sum_k w_k row_k` entry-wise, for the weights and rows of `terms`: a gradient of a
/// Lagrangian from the derivatives already built.
fn weighted(g: &mut Graph, base: &[Id], terms: &[(Var, Vec<Id>)]) -> Vec<Id> {
    let mut out = base.to_vec();
    for (w, row) in terms {
        let w = g.var(*w);
        for (o, &d) in out.iter_mut().zip(row.iter()) {
            let t = g.mul(w, d);
            *o = g.add(*o, t);
        }
    }
    out
}

/// The rows weighted by the multipliers: dynamics rows `f` (`lam`), then path rows `c` (`mu`).
fn by_multiplier(f: &[Vec<Id>], c: &[Vec<Id>]) -> Vec<(Var, Vec<Id>)> {
    let f = f.iter().enumerate().map(|(i, r)| (Var::Lam(i), r.clone()));
    let c = c
        .iter()
        .enumerate()
        .map(|(r, row)| (Var::Mu(r), row.clone()));
    f.chain(c).collect()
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
