//! The dual active-set iteration of Goldfarb and Idnani: the initial active set (equalities,
//! then the warm start), then add the most violated constraint, dropping blocking ones.
#![allow(non_snake_case)]

use super::{ActiveConstraint, ActiveSide, BLOCK_MIN, DenseQpSolver, NONE, bounds_of, col_mut};
use crate::qp::{DenseQp, QpError};
use faer::Par;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;

impl DenseQpSolver {
    /// Runs the active-set iteration. Returns the iteration count; the solution is in `x`,
    /// `act[..q]`, `mult[..q]`.
    pub(super) fn run(&mut self, qp: &DenseQp, warm: bool) -> Result<usize, QpError> {
        let (n, m) = (self.n, self.rows);
        self.q = 0;
        self.n_eq = 0;
        self.n_dep_eq = 0;
        self.setup(qp)?;
        self.pos.fill(NONE);
        self.ref_valid = false;
        self.n_watch = 0;
        let max_iter = self.settings.max_iter.unwrap_or(10 * (n + m) + 10);
        let mut iter = 0usize;
        self.initial_active_set(qp, warm)?;
        if warm {
            iter += self.drop_negative_multipliers(qp, max_iter, iter)?;
        }
        loop {
            let Some((p, s)) = self.find_violated(qp) else {
                // Optimal up to rounding: recompute from the final factorisation.
                self.recompute_primal_dual(qp);
                let dropped = self.drop_negative_multipliers(qp, max_iter, iter)?;
                if dropped > 0 {
                    iter += dropped;
                    continue;
                }
                // finite data can still overflow (e.g. entries near f64::MAX)
                let q = self.q;
                if !self.x.iter().chain(&self.mult[..q]).all(|v| v.is_finite()) {
                    return Err(QpError::NonFinite {
                        what: "solution (overflow)",
                    });
                }
                // Nearly dependent active rows leave the active set's factorisation
                // ill-conditioned: one step of refinement, then the rows hold or it is an error.
                if self.active_residual(qp) > 0.0 {
                    self.refine_active(qp);
                    let residual = self.active_residual(qp);
                    if residual > 0.0 {
                        return Err(QpError::Inaccurate { residual });
                    }
                }
                // The recomputed and refined minimiser moved: it must meet every row (a row
                // nearly parallel to the active ones may have become violated), else the
                // iteration goes on from it.
                if self.find_violated(qp).is_some() {
                    continue;
                }
                return Ok(iter);
            };
            self.add_constraint(qp, p, s, max_iter, &mut iter)?;
        }
    }

    /// Factorises the initial active set: the equalities, then (if `warm`) the usable
    /// inequalities of the warm start, as a block or one at a time skipping dependent ones,
    /// and computes the minimiser over it. Dependent equalities must be consistent.
    fn initial_active_set(&mut self, qp: &DenseQp, warm: bool) -> Result<(), QpError> {
        let (n, m) = (self.n, self.rows);
        let tol = self.settings.feas_tol;
        let dep2 = self.settings.dep_tol * self.settings.dep_tol;
        let mut k0 = 0;
        for i in 0..n + m {
            let is_eq = if i < n {
                qp.lb[i] == qp.ub[i]
            } else {
                qp.lbA[i - n] == qp.ubA[i - n] && self.rnorm[i - n] > 0.0
            };
            if is_eq {
                self.init[k0] = ActiveConstraint {
                    index: i,
                    side: ActiveSide::Equality,
                };
                k0 += 1;
            }
        }
        let n_eq_init = k0;
        if warm {
            for k in 0..self.n_warm {
                let c = self.warm[k];
                // skip out of range and duplicates (pos marks the ones taken)
                if c.index >= n + m || self.pos[c.index] != NONE {
                    continue;
                }
                let (lo, hi) = bounds_of(qp, n, c.index);
                let usable = match c.side {
                    ActiveSide::Lower => lo.is_finite() && lo != hi,
                    ActiveSide::Upper => hi.is_finite() && lo != hi,
                    ActiveSide::Equality => false,
                };
                if usable && (c.index < n || self.rnorm[c.index - n] > 0.0) {
                    self.pos[c.index] = 0;
                    self.init[k0] = c;
                    k0 += 1;
                }
            }
            for k in n_eq_init..k0 {
                self.pos[self.init[k].index] = NONE;
            }
        }
        let block = BLOCK_MIN <= k0 && k0 <= n && self.factor_block(qp, k0, n_eq_init);
        #[cfg(test)]
        if (BLOCK_MIN..=n).contains(&k0) {
            super::stats::note(usize::from(!block));
        }
        if !block {
            // one at a time, skipping dependent constraints
            self.q = 0;
            for k in 0..k0 {
                let c = self.init[k];
                if k == n_eq_init {
                    self.n_eq = self.q;
                }
                self.normal_into_w(qp, c);
                let (nu2, wn2) = self.orthogonalize();
                if self.q < n && nu2 > dep2 * wn2 {
                    self.append(c, nu2, 0.0);
                } else if c.side == ActiveSide::Equality {
                    self.dep_eq[self.n_dep_eq] = c.index;
                    self.n_dep_eq += 1;
                }
            }
            if k0 == n_eq_init {
                self.n_eq = self.q;
            }
        }
        self.recompute_primal_dual(qp);

        // Dependent equalities must be consistent with the independent ones: they are linear
        // combinations of the active equalities, so their residual is fixed from now on.
        for k in 0..self.n_dep_eq {
            let i = self.dep_eq[k];
            let (v, b, scale) = if i < n {
                (self.x[i], qp.lb[i], 1.0)
            } else {
                let r = i - n;
                let v = (0..n).map(|j| qp.A[(r, j)] * self.x[j]).sum::<f64>();
                (v, qp.lbA[r], self.rnorm[r])
            };
            if (v - b).abs() > 10.0 * tol * (scale + b.abs()) {
                return Err(QpError::Infeasible);
            }
        }
        Ok(())
    }

    /// Adds the violated constraint `p` (value `s0 = n'x - b < 0`): primal-dual steps along it,
    /// dropping each blocking active constraint, until it is active.
    fn add_constraint(
        &mut self,
        qp: &DenseQp,
        p: ActiveConstraint,
        s0: f64,
        max_iter: usize,
        iter: &mut usize,
    ) -> Result<(), QpError> {
        let n = self.n;
        let dep2 = self.settings.dep_tol * self.settings.dep_tol;
        let mut s = s0;
        self.normal_into_w(qp, p);
        let mut up = 0.0;
        loop {
            if *iter >= max_iter {
                return Err(QpError::IterationLimit { iterations: *iter });
            }
            *iter += 1;
            let (nu2, wn2) = self.orthogonalize();
            let q = self.q;
            // dual direction r = R^{-1} d
            self.r[..q].copy_from_slice(&self.d[..q]);
            if q > 0 {
                solve_upper_triangular_in_place(
                    self.R.as_ref().submatrix(0, 0, q, q),
                    col_mut(&mut self.r[..q]).as_mat_mut(),
                    Par::Seq,
                );
            }
            let dependent = q >= n || nu2 <= dep2 * wn2;
            let rmax = self.r[..q].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let rtol = f64::EPSILON * rmax;
            let mut t1 = f64::INFINITY;
            let mut k = NONE;
            for j in self.n_eq..q {
                let rj = self.r[j];
                if rj > rtol {
                    let t = self.mult[j] / rj;
                    if t < t1 {
                        t1 = t;
                        k = j;
                    }
                }
            }
            let t2 = if dependent { f64::INFINITY } else { -s / nu2 };
            if !t2.is_finite() && k == NONE {
                return Err(QpError::Infeasible);
            }
            let full = t2 <= t1;
            let t = if full { t2 } else { t1 };
            if t2.is_finite() {
                // primal step along z = L^{-T} u, i.e. along u in the scaled space
                for (y, &u) in self.y.iter_mut().zip(&self.uv) {
                    *y += t * u;
                }
                self.x_fresh = false;
                s += t * nu2;
            }
            for j in 0..q {
                self.mult[j] -= t * self.r[j];
            }
            for j in self.n_eq..q {
                if self.mult[j] < 0.0 {
                    self.mult[j] = 0.0;
                }
            }
            up += t;
            if full {
                self.append(p, nu2, up);
                return Ok(());
            }
            self.mult[k] = 0.0;
            self.drop_at(k);
        }
    }

    /// Drops inequalities with clearly negative multipliers one at a time (recomputing the
    /// equality-constrained minimiser after each drop) and clamps rounding-level negative ones.
    /// Returns the number of drops.
    pub(super) fn drop_negative_multipliers(
        &mut self,
        qp: &DenseQp,
        max_iter: usize,
        iter0: usize,
    ) -> Result<usize, QpError> {
        let mut dropped = 0;
        loop {
            let q = self.q;
            let scale = 1.0 + self.mult[..q].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut k = NONE;
            let mut worst = -self.settings.dual_tol * scale;
            for j in self.n_eq..q {
                if self.mult[j] < worst {
                    worst = self.mult[j];
                    k = j;
                }
            }
            if k == NONE {
                for v in &mut self.mult[self.n_eq..q] {
                    *v = v.max(0.0);
                }
                return Ok(dropped);
            }
            if iter0 + dropped >= max_iter {
                return Err(QpError::IterationLimit {
                    iterations: iter0 + dropped,
                });
            }
            self.drop_at(k);
            dropped += 1;
            self.recompute_primal_dual(qp);
        }
    }
}
