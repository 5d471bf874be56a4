//! The condensed QP with the slacks of its soft rows: one variable `s >= 0` per soft row of the
//! problem after the control steps, each its own 1x1 block of the Hessian, and per soft row of
//! the QP one row per finite side, `a'z + s >= lbA`, `a'z - s <= ubA` (an equality gets both).
//! The cost of a slack is `l1 s + l2/2 s^2`.
//!
//! With `l2 = 0` the slack's curvature is zero, and the dual active-set solver needs a positive
//! definite Hessian: the slack gets the proximal term `eps/2 (s - s_k)^2` around its value `s_k`
//! at the linearisation point (the row's violation there), i.e. the Hessian entry `eps` and the
//! gradient `l1 - eps s_k`. This changes the QP but not the solution of the NLP: at a point
//! where the SQP has converged the step vanishes, `s = s_k`, and the term and its gradient are
//! zero, so the QP's optimality conditions there are those of the NLP. Where the slack is zero
//! (`l1` above the multiplier) the term is zero at the solution of the QP too and the slack
//! stays at its bound. A slack of a soft row that the QP leaves out (screening) is a free
//! variable of zero cost gradient, hence zero.
#![allow(non_snake_case)]

use super::sides::{copy_rows, copy_variables, push_sides, sum_sides};
use crate::qp::{
    ActiveConstraint, ActiveSide, DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution,
};
use crate::stage::{Layout, Linearization, Row};

/// Relative proximal weight of a slack without quadratic weight (`eps = EPS * max(1, l1)`).
const EPS: f64 = 1e-6;

/// Work memory of the QP with slacks, allocated once.
pub(super) struct Slacks {
    qp: DenseQp,
    sol: QpSolution,
    solver: DenseQpSolver,
    /// Variables of the condensed QP.
    nv: usize,
    /// Slack variable (after the `nv` controls) of each global row, `usize::MAX` if hard.
    col: Vec<usize>,
    /// Per row of this QP: the condensed QP's row and the slack's sign (0: a hard row).
    rows: Vec<(usize, f64)>,
    /// Scratch: the warm start in this QP's indices, and in the condensed QP's.
    warm: Vec<ActiveConstraint>,
    pub cond_warm: Vec<ActiveConstraint>,
}

impl Slacks {
    /// For condensed QPs of `nv` variables with the Hessian blocks `blocks` and the rows of
    /// `layout`.
    pub fn new(nv: usize, layout: &Layout, settings: DenseQpSettings, blocks: &[usize]) -> Self {
        let mut col = vec![usize::MAX; layout.m];
        let mut ns = 0;
        for (g, &soft) in layout.soft.iter().enumerate() {
            if soft {
                col[g] = ns;
                ns += 1;
            }
        }
        let (n, m) = (nv + ns, 2 * layout.m);
        let mut solver = DenseQpSolver::new(n, m, settings);
        let mut all = blocks.to_vec();
        all.extend(std::iter::repeat_n(1, ns));
        // The block sizes sum to `nv + ns` by construction, so declaring them cannot fail.
        let declared = solver.set_diagonal_blocks(&all).is_ok();
        debug_assert!(declared);
        let mut qp = DenseQp::new(n, m);
        for j in nv..n {
            qp.H[(j, j)] = 1.0;
        }
        Self {
            qp,
            sol: QpSolution::new(n, m),
            solver,
            nv,
            col,
            rows: Vec::with_capacity(m),
            warm: Vec::with_capacity(n),
            cond_warm: Vec::with_capacity(n),
        }
    }

    /// Writes the QP of the condensed QP `qp` (rows `sel`, global) with the slacks, weights and
    /// slack values from `lin`.
    pub fn build<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        qp: &DenseQp,
        sel: &[usize],
        layout: &Layout,
        lin: &Linearization<NX, NU, NC, NT>,
    ) {
        let (nv, n) = (self.nv, self.qp.n());
        let e = &mut self.qp;
        copy_variables(qp, e);
        // Slacks of rows left out: free, zero cost.
        for j in nv..n {
            e.H[(j, j)] = 1.0;
            e.g[j] = 0.0;
            e.lb[j] = f64::NEG_INFINITY;
            e.ub[j] = f64::INFINITY;
        }
        self.rows.clear();
        for (i, &g) in sel.iter().enumerate() {
            if self.col[g] == usize::MAX {
                self.rows.push((i, 0.0));
                continue;
            }
            let (l1, l2, s) = match layout.all[g] {
                Row::Path { k, r } => (lin.l1[k][r], lin.l2[k][r], lin.s[k][r]),
                Row::Terminal(r) => (lin.l1t[r], lin.l2t[r], lin.st[r]),
            };
            let j = nv + self.col[g];
            let h = if l2 > 0.0 { l2 } else { EPS * l1.max(1.0) };
            e.H[(j, j)] = h;
            e.g[j] = l1 - (h - l2) * s;
            e.lb[j] = 0.0;
            push_sides(qp, i, &mut self.rows);
        }
        let me = self.rows.len();
        e.A.resize_with(0, n, |_, _| 0.0);
        e.A.resize_with(me, n, |_, _| 0.0);
        e.lbA.resize(me, f64::NEG_INFINITY);
        e.ubA.resize(me, f64::INFINITY);
        self.sol.y_constraints.resize(me, 0.0);
        copy_rows(qp, &self.rows, e);
        for (l, &(i, sign)) in self.rows.iter().enumerate() {
            if sign != 0.0 {
                e.A[(l, nv + self.col[sel[i]])] = sign;
            }
        }
    }

    /// The QP of the last `build`: the condensed QP's variables, then one slack per soft row of
    /// the problem (in the rows' global order); per row of the condensed QP, the row itself if
    /// it is hard, else one row per finite side.
    pub fn qp(&self) -> &DenseQp {
        &self.qp
    }

    /// Solves the condensed QP `qp` (rows `sel`) with the slacks, from the active set `warm`
    /// (in the condensed QP's indices), into `sol` (in the variables and rows of `qp`, each
    /// row's multiplier summed over its sides). Leaves the active set in the condensed QP's
    /// indices in `cond_warm`. Returns the QP iterations.
    pub fn solve<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        qp: &DenseQp,
        sel: &[usize],
        layout: &Layout,
        lin: &Linearization<NX, NU, NC, NT>,
        warm: &[ActiveConstraint],
        sol: &mut QpSolution,
    ) -> Result<usize, QpError> {
        self.build(qp, sel, layout, lin);
        let (nv, n) = (self.nv, self.qp.n());
        // The condensed QP's active set in this QP's rows: a soft row's side is the row of that
        // side (equalities are never in a warm start).
        self.warm.clear();
        for c in warm {
            if c.index < nv {
                self.warm.push(*c);
                continue;
            }
            let i = c.index - nv;
            let want = match c.side {
                ActiveSide::Lower => 1.0,
                ActiveSide::Upper => -1.0,
                ActiveSide::Equality => continue,
            };
            let found = self
                .rows
                .iter()
                .position(|&(r, sign)| r == i && (sign == 0.0 || sign == want));
            if let Some(l) = found {
                self.warm.push(ActiveConstraint {
                    index: n + l,
                    side: c.side,
                });
            }
        }
        self.solver.set_warm_start(&self.warm);
        let stats = self.solver.solve_warm(&self.qp, &mut self.sol)?;
        sum_sides(&self.sol, &self.rows, nv, sol);
        // The active set in the condensed QP's indices (slack bounds dropped).
        self.cond_warm.clear();
        for c in self.solver.warm_start() {
            if c.index < nv {
                self.cond_warm.push(*c);
            } else if c.index >= n {
                let (i, _) = self.rows[c.index - n];
                self.cond_warm.push(ActiveConstraint {
                    index: nv + i,
                    side: c.side,
                });
            }
        }
        Ok(stats.iterations)
    }
}
