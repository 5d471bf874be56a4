//! Constraint screening of the condensed QP: which rows it holds, in which order, and the
//! dense QP's warm-start active set in terms of the problem's rows.
//!
//! Rows far from their bounds at the linearisation point are left out of the condensed QP;
//! the step is checked against them and those it violates are added. A row whose value is not
//! finite is never left out.

use super::StageQp;
use crate::condense::Condenser;
use crate::qp::ActiveConstraint;
use crate::stage::{Layout, Row};

/// Rows of the condensed QP and the warm start, allocated once.
pub(super) struct Screening {
    /// Rows of the condensed QP as global rows (`Layout::all`), in the QP's order.
    pub sel: Vec<usize>,
    /// QP row of each global row (`usize::MAX`: left out).
    pub sel_pos: Vec<usize>,
    /// Scratch: rows to add to the QP.
    pub added: Vec<usize>,
    /// The dense QP's warm-start active set, rows as global rows.
    pub warm_rows: Vec<ActiveConstraint>,
    /// Scratch: the warm-start active set in QP rows.
    pub warm: Vec<ActiveConstraint>,
    /// Stage and control of each QP variable.
    var_of: Vec<(usize, usize)>,
}

impl Screening {
    pub fn new<const NU: usize>(n: usize, m: usize, col: impl Fn(usize, usize) -> usize) -> Self {
        let nv = n * NU;
        let mut var_of = vec![(0, 0); nv];
        for k in 0..n {
            for c in 0..NU {
                var_of[col(k, c)] = (k, c);
            }
        }
        Self {
            sel: Vec::with_capacity(m),
            sel_pos: vec![usize::MAX; m],
            added: Vec::with_capacity(m),
            warm_rows: Vec::with_capacity(nv),
            warm: Vec::with_capacity(nv),
            var_of,
        }
    }

    /// Chooses the rows of the next condensed QP: all of them (in their global order) when
    /// `all`, else the rows of the warm-start active set and those within `margin` of a bound
    /// at the linearisation point (a row whose value is NaN is kept). Leaves the warm start in
    /// QP rows in `warm`.
    pub fn select<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        all: bool,
        margin: f64,
    ) {
        let nv = qp.n() * NU;
        let m = qp.layout.all.len();
        self.sel.clear();
        self.sel_pos.fill(usize::MAX);
        if !all {
            for c in &self.warm_rows {
                if c.index >= nv && self.sel_pos[c.index - nv] == usize::MAX {
                    self.sel_pos[c.index - nv] = self.sel.len();
                    self.sel.push(c.index - nv);
                }
            }
        }
        let lin = qp.lin;
        for g in 0..m {
            if self.sel_pos[g] != usize::MAX {
                continue;
            }
            let keep = all
                || match qp.layout.all[g] {
                    Row::Path { k, r } => {
                        let (v, lo, hi) = (lin.g[k][r], lin.lo[k][r], lin.hi[k][r]);
                        !(v - lo > margin && hi - v > margin)
                    }
                    Row::Terminal(_) => true,
                };
            if keep {
                self.sel_pos[g] = self.sel.len();
                self.sel.push(g);
            }
        }
        renumber_rows(&self.warm_rows, &mut self.warm, nv, &self.sel_pos);
    }

    /// Keeps the dense QP's last active set `active`, rows as global rows.
    pub fn store_warm_start(&mut self, active: &[ActiveConstraint], nv: usize) {
        renumber_rows(active, &mut self.warm_rows, nv, &self.sel);
    }

    /// Collects in `added` the rows left out that the linearised step `dx`, `du` violates by
    /// more than `tol` (relative), or every row left out when `all`, and appends them to `sel`.
    pub fn violated<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &super::Step<NX, NU, NC, NT>,
        tol: f64,
        all: bool,
    ) -> usize {
        let n = qp.n();
        let (lin, layout) = (qp.lin, qp.layout);
        self.added.clear();
        for (g, row) in layout.all.iter().enumerate() {
            if self.sel_pos[g] != usize::MAX {
                continue;
            }
            let Row::Path { k, r } = *row else {
                continue;
            };
            let mut v = lin.g[k][r];
            for &x in &layout.cx_cols[r] {
                v += lin.Cx[k][(r, x)] * step.dx[k][x];
            }
            if k < n {
                for &c in &layout.cu_cols[r] {
                    v += lin.Cu[k][(r, c)] * step.du[k][c];
                }
            }
            let (lo, hi) = (lin.lo[k][r], lin.hi[k][r]);
            // A row whose value is not a number is never left out: the QP reports it.
            if all
                || v.is_nan()
                || v < lo - tol * (1.0 + lo.abs())
                || v > hi + tol * (1.0 + hi.abs())
            {
                self.added.push(g);
            }
        }
        for &g in &self.added {
            self.sel_pos[g] = self.sel.len();
            self.sel.push(g);
        }
        self.added.len()
    }

    /// Moves the warm-start active set one stage on, like the guess: a bound or row of stage
    /// `k` becomes the same bound or row of stage `k - 1`; those of stage 0, and rows that do
    /// not exist one stage earlier, are dropped; terminal rows stay.
    pub fn shift<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        layout: &Layout,
        cond: &Condenser<NX, NU, NC, NT>,
    ) {
        let nv = self.var_of.len();
        let var_of = &self.var_of;
        self.warm_rows.retain_mut(|c| {
            let moved = if c.index < nv {
                let (k, u) = var_of[c.index];
                (k > 0).then(|| cond.col(k - 1, u))
            } else {
                match layout.all[c.index - nv] {
                    Row::Path { k, r } if k > 0 => {
                        let to = layout.row_at[(k - 1) * NC + r];
                        (to != usize::MAX).then(|| nv + to)
                    }
                    Row::Terminal(_) => Some(c.index),
                    Row::Path { .. } => None,
                }
            };
            if let Some(index) = moved {
                c.index = index;
            }
            moved.is_some()
        });
    }
}

/// `to = from` with the general rows renumbered, row `i` (index `nv + i`) becoming row
/// `row[i]`; bounds (indices below `nv`) keep theirs.
fn renumber_rows(
    from: &[ActiveConstraint],
    to: &mut Vec<ActiveConstraint>,
    nv: usize,
    row: &[usize],
) {
    to.clear();
    to.extend(from.iter().map(|c| ActiveConstraint {
        index: if c.index < nv {
            c.index
        } else {
            nv + row[c.index - nv]
        },
        side: c.side,
    }));
}
