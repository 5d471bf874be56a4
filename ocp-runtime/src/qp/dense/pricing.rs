//! Pricing: which inactive constraint is violated most, with a watch list between full
//! evaluations of `A x`.
#![allow(non_snake_case)]

use super::{
    ActiveConstraint, ActiveSide, DenseQpSolver, NONE, WATCH, WATCH_RATIO, col, col_mut, dot,
};
use crate::qp::DenseQp;
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};

impl DenseQpSolver {
    /// A violated inactive constraint side and its value `s = n'x - b < 0`, or `None` if all
    /// hold within the tolerance.
    ///
    /// Partial pricing: a full evaluation of `A x` (one mat-vec) selects the most violated
    /// constraint (violation scaled by the row norm) and remembers the rows with the smallest
    /// scaled slack as a watch list. Until a watch-listed row and no bound is violated, later
    /// calls only price the bounds and the watch list (one dot product per row) and return the
    /// most violated of those; `None` is only returned after a full evaluation.
    pub(super) fn find_violated(&mut self, qp: &DenseQp) -> Option<(ActiveConstraint, f64)> {
        let (n, m) = (self.n, self.rows);
        let tol = self.settings.feas_tol;
        self.update_x();
        let mut best = Best::default();
        for i in 0..n {
            let (l, u) = (qp.lb[i], qp.ub[i]);
            if self.pos[i] == NONE && l != u {
                best.consider(i, self.x[i], l, u, 1.0, tol);
            }
        }
        if m == 0 {
            return best.c;
        }
        if self.ref_valid {
            self.ensure_at(qp);
            for k in 0..self.n_watch {
                let i = self.watch[k];
                if self.pos[n + i] == NONE {
                    let v = dot(self.At.col_as_slice(i), &self.x);
                    best.consider(n + i, v, qp.lbA[i], qp.ubA[i], self.rnorm[i], tol);
                }
            }
            if best.c.is_some() && best.score >= WATCH_RATIO * self.last_score {
                return best.c;
            }
            best = Best::default();
            for i in 0..n {
                let (l, u) = (qp.lb[i], qp.ub[i]);
                if self.pos[i] == NONE && l != u {
                    best.consider(i, self.x[i], l, u, 1.0, tol);
                }
            }
        }
        // full evaluation
        matmul(
            col_mut(&mut self.ax[..m]),
            Accum::Replace,
            qp.A.as_ref(),
            col(&self.x),
            1.0,
            Par::Seq,
        );
        self.ref_valid = true;
        for i in 0..m {
            let (rn, l, u, v) = (self.rnorm[i], qp.lbA[i], qp.ubA[i], self.ax[i]);
            if rn == 0.0 || l == u || self.pos[n + i] != NONE {
                self.kappa[i] = f64::INFINITY;
                continue;
            }
            let su = u + tol * (rn + u.abs()) - v;
            let sl = v - (l - tol * (rn + l.abs()));
            self.kappa[i] = su.min(sl) / rn;
            if self.kappa[i] < 0.0 {
                best.consider(n + i, v, l, u, rn, tol);
            }
        }
        // watch list: the rows with the smallest scaled slack
        self.last_score = best.score;
        let k = WATCH.min(m);
        let kappa = &self.kappa;
        if k < m {
            self.watch[..m].select_nth_unstable_by(k, |&a, &b| kappa[a].total_cmp(&kappa[b]));
        }
        self.n_watch = k;
        best.c
    }
}

/// Running maximum of the scaled violation.
#[derive(Default)]
struct Best {
    score: f64,
    c: Option<(ActiveConstraint, f64)>,
}

impl Best {
    /// Considers both sides of `l <= v <= u` for bound / row `index` with row norm `rn`.
    #[inline]
    fn consider(&mut self, index: usize, v: f64, l: f64, u: f64, rn: f64, tol: f64) {
        let vl = l - v;
        if vl > tol * (rn + l.abs()) && vl > self.score * rn {
            self.score = vl / rn;
            let side = ActiveSide::Lower;
            self.c = Some((ActiveConstraint { index, side }, -vl));
        }
        let vu = v - u;
        if vu > tol * (rn + u.abs()) && vu > self.score * rn {
            self.score = vu / rn;
            let side = ActiveSide::Upper;
            self.c = Some((ActiveConstraint { index, side }, -vu));
        }
    }
}
