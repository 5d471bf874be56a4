//! Factorisations: the Cholesky factor of `H`, the block factorisation of an initial active
//! set by Cholesky QR, and the equality-constrained minimiser over the active set.
#![allow(non_snake_case)]

use super::{ActiveSide, DenseQpSolver, bounds_of, chol_params, col, col_mut, dot, solve_blocks};
use crate::qp::{DenseQp, QpError};
use faer::dyn_stack::MemStack;
use faer::linalg::cholesky::llt::factor::{LltRegularization, cholesky_in_place};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, Par};

impl DenseQpSolver {
    /// Checks the data, factorises `H` and prepares `rnorm`, `gt` (`At` is built on first use).
    pub(super) fn setup(&mut self, qp: &DenseQp) -> Result<(), QpError> {
        let (n, m) = (self.n, self.rows);
        let tol = self.settings.feas_tol;
        if !qp.g.iter().all(|v| v.is_finite()) {
            return Err(QpError::NonFinite { what: "g" });
        }
        for i in 0..n {
            let (l, u) = (qp.lb[i], qp.ub[i]);
            if l.is_nan() || u.is_nan() {
                return Err(QpError::NonFinite { what: "lb/ub" });
            }
            if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(QpError::Infeasible);
            }
        }
        self.at_valid = false;
        row_norms(&qp.A, &mut self.rnorm[..m]);
        for i in 0..m {
            if !self.rnorm[i].is_finite() && !(0..n).all(|j| qp.A[(i, j)].is_finite()) {
                return Err(QpError::NonFinite { what: "A" });
            }
            let (l, u) = (qp.lbA[i], qp.ubA[i]);
            if l.is_nan() || u.is_nan() {
                return Err(QpError::NonFinite { what: "lbA/ubA" });
            }
            if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(QpError::Infeasible);
            }
            // a zero row needs 0 in [l, u]
            if self.rnorm[i] == 0.0 && (l > tol * (1.0 + l.abs()) || u < -tol * (1.0 + u.abs())) {
                return Err(QpError::Infeasible);
            }
        }
        if self.factor_given {
            if !(0..n).all(|i| self.L[(i, i)].is_finite() && self.L[(i, i)] > 0.0) {
                return Err(QpError::NotConvex);
            }
            return self.scaled_gradient(qp);
        }
        for j in 0..n {
            let src = &qp.H.col_as_slice(j)[j..];
            let dst = self.L.col_as_slice_mut(j);
            dst[..j].fill(0.0);
            dst[j..].copy_from_slice(src);
        }
        // Each diagonal block alone: the blocks between them are zero, and so are those of L.
        let mut ok = true;
        let mut start = 0;
        for &end in &self.block_ends {
            ok &= cholesky_in_place(
                self.L
                    .as_mut()
                    .submatrix_mut(start, start, end - start, end - start),
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.chol_mem),
                chol_params(),
            )
            .is_ok();
            start = end;
        }
        // A NaN or inf in the lower triangle of H reaches the diagonal of L, so H is only scanned
        // when the factorisation looks bad.
        if !ok || !(0..n).all(|i| self.L[(i, i)].is_finite() && self.L[(i, i)] > 0.0) {
            for j in 0..n {
                if !qp.H.col_as_slice(j)[j..].iter().all(|v| v.is_finite()) {
                    return Err(QpError::NonFinite { what: "H" });
                }
            }
            return Err(QpError::NotConvex);
        }
        self.scaled_gradient(qp)
    }

    /// `gt = L^{-1} g`.
    fn scaled_gradient(&mut self, qp: &DenseQp) -> Result<(), QpError> {
        self.gt.copy_from_slice(&qp.g);
        solve_blocks(
            self.L.as_ref(),
            &self.block_ends,
            col_mut(&mut self.gt).as_mat_mut(),
            false,
        );
        Ok(())
    }

    /// Builds `At = A'` if it is not current.
    pub(super) fn ensure_at(&mut self, qp: &DenseQp) {
        if !self.at_valid {
            transpose_into(&qp.A, &mut self.At);
            self.at_valid = true;
        }
    }

    /// Factorises the first `k` entries of `init` (the first `n_eq` equalities) as a block:
    /// `Y = L^{-1} N` with one multi-right-hand-side triangular solve, then `Y = Q1 R` by
    /// Cholesky QR (`Y'Y = R'R`, `Q1 = Y R^{-1}`), repeated on `Q1` if a probe shows it is not
    /// orthonormal to rounding error. Returns `false`, leaving the factorisation empty, if the
    /// Gram matrix shows (near) linear dependence; the caller then falls back to adding the
    /// constraints one at a time.
    pub(super) fn factor_block(&mut self, qp: &DenseQp, k: usize, n_eq: usize) -> bool {
        let n = self.n;
        self.q = 0;
        self.n_eq = 0;
        // N into Q[:, ..k]
        for j in 0..k {
            let c = self.init[j];
            let sigma = if c.side == ActiveSide::Upper {
                -1.0
            } else {
                1.0
            };
            let dst = self.Q.col_as_slice_mut(j);
            if c.index < n {
                dst.fill(0.0);
                dst[c.index] = sigma;
            } else if self.at_valid {
                for (d, &a) in dst.iter_mut().zip(self.At.col_as_slice(c.index - n)) {
                    *d = sigma * a;
                }
            } else {
                let r = c.index - n;
                for (l, d) in dst.iter_mut().enumerate() {
                    *d = sigma * qp.A[(r, l)];
                }
            }
        }
        solve_blocks(
            self.L.as_ref(),
            &self.block_ends,
            self.Q.as_mut().subcols_mut(0, k),
            false,
        );
        // first pass: Y'Y = C C', Q1 = Y C^{-T}, R = C'
        self.gram(k);
        if !self.cholesky_qr_finish(k) {
            return false;
        }
        self.R
            .as_mut()
            .submatrix_mut(0, 0, k, k)
            .copy_from(self.G.as_ref().submatrix(0, 0, k, k).transpose());
        // second pass, unless Q1 is already orthonormal to rounding error: probe
        // |(Q1'Q1 - I) v| for a fixed vector v (two mat-vecs instead of a Gram matrix)
        let Q1 = self.Q.as_ref().subcols(0, k);
        for (j, v) in self.tmp[..k].iter_mut().enumerate() {
            *v = 1.0 + 0.37 * ((j * 7 + 3) % 11) as f64;
        }
        matmul(
            col_mut(&mut self.uv),
            Accum::Replace,
            Q1,
            col(&self.tmp[..k]),
            1.0,
            Par::Seq,
        );
        matmul(
            col_mut(&mut self.d[..k]),
            Accum::Replace,
            Q1.transpose(),
            col(&self.uv),
            1.0,
            Par::Seq,
        );
        let mut err2 = 0.0;
        let mut v2 = 0.0;
        for j in 0..k {
            err2 += (self.d[j] - self.tmp[j]) * (self.d[j] - self.tmp[j]);
            v2 += self.tmp[j] * self.tmp[j];
        }
        if err2 > (64.0 * f64::EPSILON).powi(2) * v2 * k as f64 {
            #[cfg(test)]
            super::stats::note(2);
            self.gram(k);
            if !self.cholesky_qr_finish(k) {
                return false;
            }
            // R <- C2' R, one column at a time (R[..=j, j] only meets C2'[..=j, ..=j])
            use faer::linalg::matmul::triangular::{BlockStructure, matmul as tri_matmul};
            for j in 0..k {
                tri_matmul(
                    col_mut(&mut self.tmp[..=j]).as_mat_mut(),
                    BlockStructure::Rectangular,
                    Accum::Replace,
                    self.G.as_ref().submatrix(0, 0, j + 1, j + 1).transpose(),
                    BlockStructure::TriangularUpper,
                    self.R.as_ref().submatrix(0, j, j + 1, 1),
                    BlockStructure::Rectangular,
                    1.0,
                    Par::Seq,
                );
                self.R.col_as_slice_mut(j)[..=j].copy_from_slice(&self.tmp[..=j]);
            }
        }
        for j in 0..k {
            let c = self.init[j];
            self.act[j] = c;
            self.mult[j] = 0.0;
            self.pos[c.index] = j;
        }
        self.q = k;
        self.n_eq = n_eq;
        true
    }

    /// Lower triangle of `Q[:, ..k]' Q[:, ..k]` into `G`.
    pub(super) fn gram(&mut self, k: usize) {
        use faer::linalg::matmul::triangular::{BlockStructure, matmul as tri_matmul};
        let Y = self.Q.as_ref().subcols(0, k);
        tri_matmul(
            self.G.as_mut().submatrix_mut(0, 0, k, k),
            BlockStructure::TriangularLower,
            Accum::Replace,
            Y.transpose(),
            BlockStructure::Rectangular,
            Y,
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
    }

    /// Finishes a Cholesky-QR pass from the Gram matrix in `G`: its Cholesky factor `C` replaces
    /// the lower triangle of `G`, and `Q <- Q C^{-T}`. Returns `false` on a pivot that reveals
    /// near dependence (a column's residual below `1e-5` of its norm).
    pub(super) fn cholesky_qr_finish(&mut self, k: usize) -> bool {
        for j in 0..k {
            self.tmp[j] = self.G[(j, j)];
        }
        let ok = cholesky_in_place(
            self.G.as_mut().submatrix_mut(0, 0, k, k),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.chol_mem),
            chol_params(),
        )
        .is_ok();
        if !ok
            || !(0..k).all(|j| {
                let c = self.G[(j, j)];
                c.is_finite() && c * c > 1e-10 * self.tmp[j]
            })
        {
            return false;
        }
        // Q C' = Y  <=>  C Q' = Y'
        solve_lower_triangular_in_place(
            self.G.as_ref().submatrix(0, 0, k, k),
            self.Q.as_mut().subcols_mut(0, k).transpose_mut(),
            Par::Seq,
        );
        true
    }

    /// `x = L^{-T} y` from the scaled iterate.
    pub(super) fn update_x(&mut self) {
        if !self.x_fresh {
            self.x.copy_from_slice(&self.y);
            solve_blocks(
                self.L.as_ref(),
                &self.block_ends,
                col_mut(&mut self.x).as_mat_mut(),
                true,
            );
            self.x_fresh = true;
        }
    }

    /// Residual `e_j = b_j - n_j'x` of active constraint `j` (`n`, `b` as in the module docs).
    fn active_gap(&mut self, qp: &DenseQp, j: usize) -> (f64, f64) {
        let n = self.n;
        let c = self.act[j];
        let (lo, hi) = bounds_of(qp, n, c.index);
        let (v, rn) = if c.index < n {
            (self.x[c.index], 1.0)
        } else {
            self.ensure_at(qp);
            let r = c.index - n;
            (dot(self.At.col_as_slice(r), &self.x), self.rnorm[r])
        };
        match c.side {
            ActiveSide::Lower | ActiveSide::Equality => (lo - v, rn + lo.abs()),
            ActiveSide::Upper => (v - hi, rn + hi.abs()),
        }
    }

    /// Largest violation of an active constraint beyond the feasibility tolerance, relative
    /// to the row's scale `|a| + |b|` (0 if they all hold).
    pub(super) fn active_residual(&mut self, qp: &DenseQp) -> f64 {
        self.update_x();
        let tol = self.settings.feas_tol;
        let mut worst = 0.0f64;
        for j in 0..self.q {
            let (e, scale) = self.active_gap(qp, j);
            let rel = e.abs() / scale;
            if rel > tol {
                worst = worst.max(rel);
            }
        }
        worst
    }

    /// One step of iterative refinement of the minimiser over the active set: with the
    /// residuals `e` of the active constraints, `y += Q1 R^{-T} e` and `mult += R^{-1} R^{-T} e`,
    /// which keeps stationarity and removes `e` to first order.
    pub(super) fn refine_active(&mut self, qp: &DenseQp) {
        let q = self.q;
        self.update_x();
        for j in 0..q {
            self.tmp[j] = self.active_gap(qp, j).0;
        }
        let Rq = self.R.as_ref().submatrix(0, 0, q, q);
        solve_lower_triangular_in_place(
            Rq.transpose(),
            col_mut(&mut self.tmp[..q]).as_mat_mut(),
            Par::Seq,
        );
        matmul(
            col_mut(&mut self.y),
            Accum::Add,
            self.Q.as_ref().subcols(0, q),
            col(&self.tmp[..q]),
            1.0,
            Par::Seq,
        );
        solve_upper_triangular_in_place(Rq, col_mut(&mut self.tmp[..q]).as_mat_mut(), Par::Seq);
        for j in 0..q {
            self.mult[j] += self.tmp[j];
        }
        self.x_fresh = false;
        self.update_x();
    }

    /// `y`, `x` and `mult` of the equality-constrained minimiser over the current active set:
    /// with `c = R^{-T} b` and `h = Q1' L^{-1} g`, `y = Q1 (c + h) - L^{-1} g`, `x = L^{-T} y`
    /// and `mult = R^{-1} (c + h)`.
    pub(super) fn recompute_primal_dual(&mut self, qp: &DenseQp) {
        let (n, q) = (self.n, self.q);
        for (y, &g) in self.y.iter_mut().zip(&self.gt) {
            *y = -g;
        }
        if q > 0 {
            for j in 0..q {
                let c = self.act[j];
                let (lo, hi) = bounds_of(qp, n, c.index);
                self.tmp[j] = match c.side {
                    ActiveSide::Lower | ActiveSide::Equality => lo,
                    ActiveSide::Upper => -hi,
                };
            }
            let Rq = self.R.as_ref().submatrix(0, 0, q, q);
            let Q1 = self.Q.as_ref().subcols(0, q);
            solve_lower_triangular_in_place(
                Rq.transpose(),
                col_mut(&mut self.tmp[..q]).as_mat_mut(),
                Par::Seq,
            );
            matmul(
                col_mut(&mut self.tmp[..q]),
                Accum::Add,
                Q1.transpose(),
                col(&self.gt),
                1.0,
                Par::Seq,
            );
            matmul(
                col_mut(&mut self.y),
                Accum::Add,
                Q1,
                col(&self.tmp[..q]),
                1.0,
                Par::Seq,
            );
            self.mult[..q].copy_from_slice(&self.tmp[..q]);
            solve_upper_triangular_in_place(
                Rq,
                col_mut(&mut self.mult[..q]).as_mat_mut(),
                Par::Seq,
            );
        }
        self.x_fresh = false;
        self.update_x();
    }
}

/// Euclidean norms of the rows of `A` (column-major, four columns per sweep).
fn row_norms(A: &Mat<f64>, out: &mut [f64]) {
    let n = A.ncols();
    out.fill(0.0);
    let mut j = 0;
    while j + 4 <= n {
        let (a0, a1, a2, a3) = (
            A.col_as_slice(j),
            A.col_as_slice(j + 1),
            A.col_as_slice(j + 2),
            A.col_as_slice(j + 3),
        );
        for ((((o, &x0), &x1), &x2), &x3) in out.iter_mut().zip(a0).zip(a1).zip(a2).zip(a3) {
            *o += (x0 * x0 + x1 * x1) + (x2 * x2 + x3 * x3);
        }
        j += 4;
    }
    while j < n {
        for (o, &x) in out.iter_mut().zip(A.col_as_slice(j)) {
            *o += x * x;
        }
        j += 1;
    }
    for o in out.iter_mut() {
        *o = o.sqrt();
    }
}

/// `At = A'` with a cache-blocked copy through a small tile buffer.
fn transpose_into(A: &Mat<f64>, At: &mut Mat<f64>) {
    const B: usize = 16;
    let (m, n) = (A.nrows(), A.ncols());
    let mut tile = [[0.0f64; B]; B];
    for i0 in (0..m).step_by(B) {
        let bi = B.min(m - i0);
        for j0 in (0..n).step_by(B) {
            let bj = B.min(n - j0);
            for (jj, t) in tile.iter_mut().enumerate().take(bj) {
                t[..bi].copy_from_slice(&A.col_as_slice(j0 + jj)[i0..i0 + bi]);
            }
            for ii in 0..bi {
                let dst = &mut At.col_as_slice_mut(i0 + ii)[j0..j0 + bj];
                for (d, t) in dst.iter_mut().zip(tile.iter()) {
                    *d = t[ii];
                }
            }
        }
    }
}
