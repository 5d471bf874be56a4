//! The reference path: the uncondensed multiple-shooting QP in the variables
//! `(dx_1..dx_N, du_0..du_{N-1})`, with the linearised dynamics as equality rows, solved by
//! clarabel. It sees exactly the data that the condensed QP is built from.
#![allow(non_snake_case)]

use crate::qp::{ClarabelQpSettings, ClarabelQpSolver, QpError, SparseQp, SparseQpSolution};
use crate::stage::{Layout, Linearization};
use nalgebra::SVector;

/// What one inequality row of the sparse QP stands for.
#[derive(Clone, Copy)]
enum RowOf {
    Path(usize, usize),
    Terminal(usize),
}

/// Work memory of the reference backend.
pub(crate) struct SparseBackend<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
{
    n: usize,
    qp: SparseQp,
    sol: SparseQpSolution,
    solver: ClarabelQpSolver,
    rows: Vec<RowOf>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    SparseBackend<NX, NU, NC, NT>
{
    pub fn new(n: usize, layout: &Layout) -> Self {
        let bounds = layout.control_bound.iter().filter(|b| b.is_some()).count();
        let n_ineq = layout.m + n * bounds;
        let nv = n * (NX + NU);
        Self {
            n,
            qp: SparseQp {
                n: nv,
                n_eq: n * NX,
                n_ineq,
                ..SparseQp::default()
            },
            sol: SparseQpSolution::new(nv, n * NX, n_ineq),
            solver: ClarabelQpSolver::new(ClarabelQpSettings::default()),
            rows: Vec::with_capacity(n_ineq),
        }
    }

    /// Builds and solves the QP; writes the control steps and the multipliers.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        u: &[SVector<f64, NU>],
        dx0: &SVector<f64, NX>,
        du: &mut [SVector<f64, NU>],
        mu: &mut [SVector<f64, NC>],
        mu_t: &mut SVector<f64, NT>,
    ) -> Result<usize, QpError> {
        let n = self.n;
        let iu = |k: usize| n * NX + k * NU;
        self.build(lin, layout, u, dx0);
        let stats = self.solver.solve(&self.qp, &mut self.sol)?;
        for k in 0..n {
            for c in 0..NU {
                du[k][c] = self.sol.z[iu(k) + c];
            }
        }
        mu.iter_mut().for_each(|m| m.fill(0.0));
        mu_t.fill(0.0);
        for (i, row) in self.rows.iter().enumerate() {
            match *row {
                RowOf::Path(k, r) => mu[k][r] = self.sol.y_ineq[i],
                RowOf::Terminal(r) => mu_t[r] = self.sol.y_ineq[i],
            }
        }
        Ok(stats.iterations)
    }

    /// The QP of the last `build`.
    pub fn qp(&self) -> &SparseQp {
        &self.qp
    }

    /// Builds the sparse QP of a linearisation for the initial state step `dx0`.
    pub fn build(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        u: &[SVector<f64, NU>],
        dx0: &SVector<f64, NX>,
    ) {
        let n = self.n;
        let ix = |k: usize| (k - 1) * NX;
        let iu = |k: usize| n * NX + k * NU;
        let mut P = std::mem::take(&mut self.qp.P);
        let mut E = std::mem::take(&mut self.qp.E);
        let mut G = std::mem::take(&mut self.qp.G);
        let (mut q, mut e, mut lo, mut hi) = (
            std::mem::take(&mut self.qp.q),
            std::mem::take(&mut self.qp.e),
            std::mem::take(&mut self.qp.lo),
            std::mem::take(&mut self.qp.hi),
        );
        for v in [&mut P, &mut E, &mut G] {
            v.clear();
        }
        for v in [&mut q, &mut e, &mut lo, &mut hi] {
            v.clear();
        }
        self.rows.clear();
        q.resize(n * (NX + NU), 0.0);
        // Objective.
        for k in 1..=n {
            for i in 0..NX {
                for j in i..NX {
                    P.push((ix(k) + i, ix(k) + j, lin.Q[k][(i, j)]));
                }
                q[ix(k) + i] = lin.q[k][i];
            }
        }
        for k in 0..n {
            for i in 0..NU {
                for j in i..NU {
                    P.push((iu(k) + i, iu(k) + j, lin.R[k][(i, j)]));
                }
                if k >= 1 {
                    for j in 0..NX {
                        P.push((ix(k) + j, iu(k) + i, lin.S[k][(i, j)]));
                    }
                }
            }
            let r = if k == 0 {
                lin.r[0] + lin.S[0] * dx0
            } else {
                lin.r[k]
            };
            for i in 0..NU {
                q[iu(k) + i] = r[i];
            }
        }
        // Dynamics: dx_{k+1} - A_k dx_k - B_k du_k = c_k.
        for k in 0..n {
            let rhs = if k == 0 {
                lin.c[0] + lin.A[0] * dx0
            } else {
                lin.c[k]
            };
            for i in 0..NX {
                let row = k * NX + i;
                E.push((row, ix(k + 1) + i, 1.0));
                if k >= 1 {
                    for j in 0..NX {
                        E.push((row, ix(k) + j, -lin.A[k][(i, j)]));
                    }
                }
                for j in 0..NU {
                    E.push((row, iu(k) + j, -lin.B[k][(i, j)]));
                }
                e.push(rhs[i]);
            }
        }
        // Inequalities.
        for k in 0..=n {
            for &r in &layout.rows[k] {
                let row = self.rows.len();
                let mut shift = lin.g[k][r];
                if k >= 1 {
                    for j in 0..NX {
                        G.push((row, ix(k) + j, lin.Cx[k][(r, j)]));
                    }
                } else {
                    shift += (lin.Cx[0].row(r) * dx0)[0];
                }
                if k < n {
                    for j in 0..NU {
                        G.push((row, iu(k) + j, lin.Cu[k][(r, j)]));
                    }
                }
                lo.push(lin.lo[k][r] - shift);
                hi.push(lin.hi[k][r] - shift);
                self.rows.push(RowOf::Path(k, r));
            }
            if k < n {
                for c in 0..NU {
                    if let Some(r) = layout.control_bound[c] {
                        let row = self.rows.len();
                        G.push((row, iu(k) + c, 1.0));
                        lo.push(lin.lo[k][r] - u[k][c]);
                        hi.push(lin.hi[k][r] - u[k][c]);
                        self.rows.push(RowOf::Path(k, r));
                    }
                }
            }
        }
        for &r in &layout.terminal_rows {
            let row = self.rows.len();
            for j in 0..NX {
                G.push((row, ix(n) + j, lin.Ct[(r, j)]));
            }
            lo.push(lin.lot[r] - lin.gt[r]);
            hi.push(lin.hit[r] - lin.gt[r]);
            self.rows.push(RowOf::Terminal(r));
        }
        self.qp.P = P;
        self.qp.E = E;
        self.qp.G = G;
        self.qp.q = q;
        self.qp.e = e;
        self.qp.lo = lo;
        self.qp.hi = hi;
        self.qp.n_ineq = self.rows.len();
    }
}
