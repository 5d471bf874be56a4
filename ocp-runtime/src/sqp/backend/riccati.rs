//! The structured backend: the uncondensed stage-wise QP solved by the Riccati interior point
//! ([`crate::qp::RiccatiSolver`]). The stage blocks are copied from the linearisation into the
//! solver's stage-wise storage (`O(N (NX + NU)^2)` per QP; no matrix of the whole horizon is
//! formed). The initial state step is no variable: stage 0 has no states, and `A_0 dx_0`,
//! `S_0 dx_0`, `Cx_0 dx_0` are folded into the dynamics offset, the control gradient and the
//! row bounds. Soft rows stay soft rows of the stage-wise QP (their slacks are eliminated row by
//! row in the interior point's Newton systems). Blocks of stages are condensed into one first
//! where [`SqpOptions::qp_block`] (or the rule [`crate::qp::riccati_block`]) asks for it
//! ([`PartialCondensingSolver`]). The interior point solves each QP to two orders below the
//! SQP's tolerance (between `1e-10` and `1e-8`) and starts every QP after the first from the
//! last one's multipliers and slacks, the step from zero
//! ([`RiccatiSettings::warm_dual`](crate::qp::RiccatiSettings::warm_dual); a warm start that
//! ends at the iteration limit is retried cold), after trying the last QP's active set
//! ([`RiccatiSettings::guess_active`](crate::qp::RiccatiSettings::guess_active): the QPs of an
//! MPC loop whose active set holds, and of an SQP's last iterations, then cost one Riccati
//! factorisation and no interior-point iteration). The elastic QP (after an infeasible one) is
//! the condensed one with every row.
#![allow(non_snake_case)]

use super::{Backend, Condensed, StageQp, Step};
use crate::condense::Patterns;
use crate::options::SqpOptions;
use crate::qp::{
    OcpQp, OcpQpDims, OcpQpSolution, PartialCondensingSolver, QpError, RiccatiSettings,
};
use crate::stage::Layout;

/// Work memory of the structured backend.
pub(crate) struct Structured<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    qp: OcpQp,
    sol: OcpQpSolution,
    solver: PartialCondensingSolver,
    /// The elastic QP's condensing, with every row.
    fallback: Condensed<NX, NU, NC, NT>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    Structured<NX, NU, NC, NT>
{
    pub fn new(n: usize, layout: &Layout, patterns: &Patterns, options: &SqpOptions) -> Self {
        let mut nx = vec![NX; n + 1];
        nx[0] = 0;
        let mut nu = vec![NU; n + 1];
        nu[n] = 0;
        let mut ng: Vec<usize> = layout.rows.iter().map(Vec::len).collect();
        ng[n] += layout.terminal_rows.len();
        let dims = OcpQpDims { nx, nu, ng };
        let settings = RiccatiSettings {
            max_iter: if options.qp_max_iter > 0 {
                options.qp_max_iter
            } else {
                RiccatiSettings::default().max_iter
            },
            // two orders below the SQP's tolerance, between 1e-10 and 1e-8 (HPIPM's default
            // 1e-8 at the usual 1e-6): the last digits cost the interior point its slowest
            // iterations, and the step needs them no more than the SQP's test does
            tol: (1e-2 * options.tol).clamp(1e-10, 1e-8),
            // every QP but the first (and one after a failure) starts from the last one's
            // multipliers and slacks, the step from zero: the QPs of an SQP and of the
            // real-time iteration keep most of their active set
            warm_start: true,
            warm_primal: false,
            warm_dual: true,
            guess_active: true,
            ..RiccatiSettings::default()
        };
        let block = match options.qp_block {
            0 => crate::qp::riccati_block(NX, NU),
            b => b,
        };
        let qp = OcpQp::new(&dims);
        // the stage-wise QP bounds no states (state bounds are general rows), so the pattern,
        // a QP of zeros, is valid and its state-bound pattern is every later QP's
        let solver = PartialCondensingSolver::new(&qp, block, settings)
            .unwrap_or_else(|e| unreachable!("the zero QP is valid: {e}"));
        Self {
            sol: OcpQpSolution::new(&dims),
            qp,
            solver,
            fallback: Condensed::new(n, layout, patterns, options, true),
        }
    }

    /// Copies the stage blocks of `qp` into the stage-wise storage.
    fn load(&mut self, sq: &StageQp<'_, NX, NU, NC, NT>) {
        let (lin, layout, dx0) = (sq.lin, sq.layout, sq.dx0);
        let n = sq.n();
        let o = &mut self.qp;
        for k in 0..=n {
            if k < n {
                o.B[k].copy_from_slice(lin.B[k].as_slice());
                o.R[k].copy_from_slice(lin.R[k].as_slice());
                if k == 0 {
                    o.b[0].copy_from_slice((lin.c[0] + lin.A[0] * dx0).as_slice());
                    o.r[0].copy_from_slice((lin.r[0] + lin.S[0] * dx0).as_slice());
                } else {
                    o.A[k].copy_from_slice(lin.A[k].as_slice());
                    o.b[k].copy_from_slice(lin.c[k].as_slice());
                    o.S[k].copy_from_slice(lin.S[k].as_slice());
                    o.r[k].copy_from_slice(lin.r[k].as_slice());
                }
                for c in 0..NU {
                    let (l, h) = sq.control_bounds(k, c);
                    o.lbu[k][c] = l;
                    o.ubu[k][c] = h;
                }
            }
            if k > 0 {
                o.Q[k].copy_from_slice(lin.Q[k].as_slice());
                o.q[k].copy_from_slice(lin.q[k].as_slice());
            }
            for (i, &r) in layout.rows[k].iter().enumerate() {
                if k > 0 {
                    for j in 0..NX {
                        o.C[k][(i, j)] = lin.Cx[k][(r, j)];
                    }
                }
                if k < n {
                    for j in 0..NU {
                        o.D[k][(i, j)] = lin.Cu[k][(r, j)];
                    }
                }
                let bounds = sq.row_bounds(k, r);
                (o.lg[k][i], o.ug[k][i]) = bounds;
                o.soft[k][i] = sq.is_soft(layout.row_at[k * NC + r], bounds);
                o.l1[k][i] = lin.l1[k][r];
                o.l2[k][i] = lin.l2[k][r];
            }
        }
        let base = layout.rows[n].len();
        // the terminal rows are the last of the layout's rows
        let t0 = layout.m - layout.terminal_rows.len();
        for (i, &r) in layout.terminal_rows.iter().enumerate() {
            for j in 0..NX {
                o.C[n][(base + i, j)] = lin.Ct[(r, j)];
            }
            let bounds = sq.terminal_bounds(r);
            (o.lg[n][base + i], o.ug[n][base + i]) = bounds;
            o.soft[n][base + i] = sq.is_soft(t0 + i, bounds);
            o.l1[n][base + i] = lin.l1t[r];
            o.l2[n][base + i] = lin.l2t[r];
        }
    }
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Backend<NX, NU, NC, NT>
    for Structured<NX, NU, NC, NT>
{
    fn solve(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        _prepared: bool,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        self.load(qp);
        // the stage-wise QP is built from the checked linearisation; of the solution the step
        // needs the controls and the rows' and control bounds' multipliers
        let stats = self.solver.solve_valid(&self.qp, &mut self.sol, false)?;
        let n = qp.n();
        let layout = qp.layout;
        for k in 0..n {
            step.du[k].copy_from_slice(self.sol.u[k].as_slice());
        }
        step.mu.iter_mut().for_each(|m| m.fill(0.0));
        step.mu_t.fill(0.0);
        for k in 0..=n {
            for (i, &r) in layout.rows[k].iter().enumerate() {
                step.mu[k][r] = self.sol.lam_g[k][i];
            }
            if k < n {
                for c in 0..NU {
                    if let Some(r) = layout.control_bound[c] {
                        step.mu[k][r] = self.sol.lam_u[k][c];
                    }
                }
            }
        }
        let base = layout.rows[n].len();
        for (i, &r) in layout.terminal_rows.iter().enumerate() {
            step.mu_t[r] = self.sol.lam_g[n][base + i];
        }
        step.expand_states(qp);
        Ok(stats.iterations)
    }

    fn solve_elastic(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        self.fallback.solve_elastic(qp, step)
    }

    fn shift(&mut self, layout: &Layout) {
        self.fallback.shift(layout);
    }

    fn blocks(&self) -> &[usize] {
        self.fallback.blocks()
    }
}
