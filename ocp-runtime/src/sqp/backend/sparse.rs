//! The reference backend: the uncondensed multiple-shooting QP in the variables
//! `(dx_1..dx_N, du_0..du_{N-1})`, with the linearised dynamics as equality rows, solved by
//! clarabel. It sees exactly the data that the condensed QP is built from (soft rows as soft rows
//! of the sparse QP: their slacks are variables of Clarabel's problem); its elastic QP is the
//! condensed one with every row.
#![allow(non_snake_case)]

use super::{Backend, Condensed, StageQp, Step};
use crate::condense::Patterns;
use crate::options::SqpOptions;
use crate::qp::{ClarabelQpSettings, ClarabelQpSolver, QpError, SparseQp, SparseQpSolution};
use crate::stage::Layout;

/// What one inequality row of the sparse QP stands for.
#[derive(Clone, Copy)]
enum RowOf {
    Path(usize, usize),
    Terminal(usize),
}

/// Work memory of the reference backend.
pub(crate) struct Sparse<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    n: usize,
    qp: SparseQp,
    sol: SparseQpSolution,
    solver: ClarabelQpSolver,
    rows: Vec<RowOf>,
    /// The elastic QP's condensing, with every row.
    fallback: Option<Condensed<NX, NU, NC, NT>>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Sparse<NX, NU, NC, NT> {
    /// The backend, with the condensed elastic fallback if `patterns` are given.
    pub fn new(
        n: usize,
        layout: &Layout,
        patterns: Option<&Patterns>,
        options: &SqpOptions,
    ) -> Self {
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
            fallback: patterns.map(|p| Condensed::new(n, layout, p, options, true)),
        }
    }

    /// The QP of the last `build`.
    pub fn qp(&self) -> &SparseQp {
        &self.qp
    }

    /// Builds the sparse QP of a linearisation for the initial state step `dx0`.
    pub fn build(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let s = &mut self.qp;
        for v in [&mut s.P, &mut s.E, &mut s.G] {
            v.clear();
        }
        s.soft.clear();
        for v in [&mut s.q, &mut s.e, &mut s.lo, &mut s.hi] {
            v.clear();
        }
        self.rows.clear();
        self.objective(qp);
        self.dynamics(qp);
        self.path_rows(qp);
        self.terminal_rows(qp);
        self.qp.n_ineq = self.rows.len();
    }

    /// The first column of `dx_k`, `k >= 1`.
    #[inline]
    fn ix(k: usize) -> usize {
        (k - 1) * NX
    }

    /// The first column of `du_k`, after the `n` state steps.
    #[inline]
    fn iu(n: usize, k: usize) -> usize {
        n * NX + k * NU
    }

    /// The objective: `P` (upper triangle) and `q`.
    fn objective(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let (lin, dx0, n) = (qp.lin, qp.dx0, self.n);
        let (ix, iu) = (Self::ix, |k| Self::iu(n, k));
        let (P, q) = (&mut self.qp.P, &mut self.qp.q);
        q.resize(n * (NX + NU), 0.0);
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
    }

    /// The dynamics, rows of `E`: `dx_{k+1} - A_k dx_k - B_k du_k = c_k`.
    fn dynamics(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let (lin, dx0, n) = (qp.lin, qp.dx0, self.n);
        let (ix, iu) = (Self::ix, |k| Self::iu(n, k));
        let (E, e) = (&mut self.qp.E, &mut self.qp.e);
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
    }

    /// The path rows of every stage, each stage's followed by its control bounds: rows of `G`.
    fn path_rows(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let (lin, layout, n) = (qp.lin, qp.layout, self.n);
        let (ix, iu) = (Self::ix, |k| Self::iu(n, k));
        let s = &mut self.qp;
        for k in 0..=n {
            for &r in &layout.rows[k] {
                let row = self.rows.len();
                if k >= 1 {
                    for j in 0..NX {
                        s.G.push((row, ix(k) + j, lin.Cx[k][(r, j)]));
                    }
                }
                if k < n {
                    for j in 0..NU {
                        s.G.push((row, iu(k) + j, lin.Cu[k][(r, j)]));
                    }
                }
                let bounds = qp.row_bounds(k, r);
                s.lo.push(bounds.0);
                s.hi.push(bounds.1);
                if qp.is_soft(layout.row_at[k * NC + r], bounds) {
                    s.soft.push((row, lin.l1[k][r], lin.l2[k][r]));
                }
                self.rows.push(RowOf::Path(k, r));
            }
            if k < n {
                for c in 0..NU {
                    if let Some(r) = layout.control_bound[c] {
                        let row = self.rows.len();
                        s.G.push((row, iu(k) + c, 1.0));
                        let (l, h) = qp.control_bounds(k, c);
                        s.lo.push(l);
                        s.hi.push(h);
                        self.rows.push(RowOf::Path(k, r));
                    }
                }
            }
        }
    }

    /// The terminal rows: rows of `G` after the path rows.
    fn terminal_rows(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let (lin, layout, n) = (qp.lin, qp.layout, self.n);
        let s = &mut self.qp;
        let t0 = layout.m - layout.terminal_rows.len();
        for (i, &r) in layout.terminal_rows.iter().enumerate() {
            let row = self.rows.len();
            for j in 0..NX {
                s.G.push((row, Self::ix(n) + j, lin.Ct[(r, j)]));
            }
            let bounds = qp.terminal_bounds(r);
            s.lo.push(bounds.0);
            s.hi.push(bounds.1);
            if qp.is_soft(t0 + i, bounds) {
                s.soft.push((row, lin.l1t[r], lin.l2t[r]));
            }
            self.rows.push(RowOf::Terminal(r));
        }
    }
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Backend<NX, NU, NC, NT>
    for Sparse<NX, NU, NC, NT>
{
    /// Builds and solves the QP; writes the step and the multipliers.
    fn solve(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        _prepared: bool,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        let n = self.n;
        let iu = |k: usize| n * NX + k * NU;
        self.build(qp);
        let stats = match self.solver.solve(&self.qp, &mut self.sol) {
            Ok(stats) => stats,
            // The interior point stalled (or hit its limit) on a QP that may well be solvable:
            // the condensed QP of the same data, solved by the active-set method, gives the
            // same solution when it exists.
            Err(QpError::Backend { .. } | QpError::IterationLimit { .. })
                if self.fallback.is_some() =>
            {
                let f = self.fallback.as_mut().expect("checked");
                f.prepare(qp);
                return f.solve(qp, true, step);
            }
            Err(e) => return Err(e),
        };
        for k in 0..n {
            for c in 0..NU {
                step.du[k][c] = self.sol.z[iu(k) + c];
            }
        }
        step.mu.iter_mut().for_each(|m| m.fill(0.0));
        step.mu_t.fill(0.0);
        for (i, row) in self.rows.iter().enumerate() {
            match *row {
                RowOf::Path(k, r) => step.mu[k][r] = self.sol.y_ineq[i],
                RowOf::Terminal(r) => step.mu_t[r] = self.sol.y_ineq[i],
            }
        }
        step.expand_states(qp);
        Ok(stats.iterations)
    }

    fn solve_elastic(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        match &mut self.fallback {
            Some(f) => f.solve_elastic(qp, step),
            None => Err(QpError::Infeasible),
        }
    }

    fn shift(&mut self, layout: &Layout) {
        if let Some(f) = &mut self.fallback {
            f.shift(layout);
        }
    }

    fn blocks(&self) -> &[usize] {
        self.fallback.as_ref().map_or(&[], |f| f.blocks())
    }
}
