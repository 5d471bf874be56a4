//! Updates of the factorisation `L^{-1} N = Q1 R` as constraints enter and leave the active
//! set: the new normal in the scaled space, its Gram-Schmidt split, the appended column and
//! the Givens rotations of a drop.
#![allow(non_snake_case)]

use super::{ActiveConstraint, ActiveSide, DenseQpSolver, NONE, REORTH, col_mut, dot, project_out};
use crate::qp::DenseQp;
use faer::Par;
use faer::linalg::jacobi::JacobiRotation;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;

impl DenseQpSolver {
    /// `w = L^{-1} n_c` for the normal `n_c` of constraint side `c` (`+a` for lower sides and
    /// equalities, `-a` for upper sides).
    pub(super) fn normal_into_w(&mut self, qp: &DenseQp, c: ActiveConstraint) {
        let n = self.n;
        let sigma = if c.side == ActiveSide::Upper {
            -1.0
        } else {
            1.0
        };
        if c.index < n {
            // L^{-1} e_i is zero above i: solve only the trailing block
            let i = c.index;
            self.w[..i].fill(0.0);
            let wi = sigma / self.L[(i, i)];
            self.w[i] = wi;
            let lc = &self.L.col_as_slice(i)[i + 1..];
            for (w, &l) in self.w[i + 1..].iter_mut().zip(lc) {
                *w = -l * wi;
            }
            // ... and below the end of i's diagonal block.
            let end = self
                .block_ends
                .iter()
                .copied()
                .find(|&e| e > i)
                .unwrap_or(n);
            self.w[end..].fill(0.0);
            if i + 1 < end {
                solve_lower_triangular_in_place(
                    self.L
                        .as_ref()
                        .submatrix(i + 1, i + 1, end - i - 1, end - i - 1),
                    col_mut(&mut self.w[i + 1..end]).as_mat_mut(),
                    Par::Seq,
                );
            }
        } else {
            let r = c.index - n;
            self.ensure_at(qp);
            for (w, &a) in self.w.iter_mut().zip(self.At.col_as_slice(r)) {
                *w = sigma * a;
            }
            // Block by block, skipping the blocks where the row is zero (rows of decoupled
            // subsystems touch few of them): there `L^{-1}` keeps the zero.
            let mut start = 0;
            for &end in &self.block_ends {
                let wb = &mut self.w[start..end];
                if wb.iter().any(|&v| v != 0.0) {
                    let Lb = self
                        .L
                        .as_ref()
                        .submatrix(start, start, end - start, end - start);
                    solve_lower_triangular_in_place(Lb, col_mut(wb).as_mat_mut(), Par::Seq);
                }
                start = end;
            }
        }
    }

    /// Splits `w` into `d = Q1'w` and `uv = w - Q1 d`. Returns `(|uv|^2, |w|^2)`.
    pub(super) fn orthogonalize(&mut self) -> (f64, f64) {
        let q = self.q;
        let wn2 = dot(&self.w, &self.w);
        self.uv.copy_from_slice(&self.w);
        if q == 0 {
            return (wn2, wn2);
        }
        let Q1 = self.Q.as_ref().subcols(0, q);
        // uv == w here, so this is d = Q1'w, uv = w - Q1 d.
        project_out(Q1, &mut self.uv, &mut self.d[..q]);
        let mut nu2 = dot(&self.uv, &self.uv);
        if nu2 < REORTH * wn2 {
            // Second Gram-Schmidt pass against cancellation.
            project_out(Q1, &mut self.uv, &mut self.tmp[..q]);
            for j in 0..q {
                self.d[j] += self.tmp[j];
            }
            nu2 = dot(&self.uv, &self.uv);
        }
        (nu2, wn2)
    }

    /// Appends constraint `c` using the current `d`, `uv` (`nu2 = |uv|^2 > 0`).
    pub(super) fn append(&mut self, c: ActiveConstraint, nu2: f64, multiplier: f64) {
        let q = self.q;
        let nu = nu2.sqrt();
        let inv = 1.0 / nu;
        for (qq, &u) in self.Q.col_as_slice_mut(q).iter_mut().zip(&self.uv) {
            *qq = u * inv;
        }
        let rc = self.R.col_as_slice_mut(q);
        rc[..q].copy_from_slice(&self.d[..q]);
        rc[q] = nu;
        self.act[q] = c;
        self.mult[q] = multiplier;
        self.pos[c.index] = q;
        self.q = q + 1;
    }

    /// Removes the active constraint at position `k` and restores the triangular `R`.
    pub(super) fn drop_at(&mut self, k: usize) {
        let q = self.q;
        self.pos[self.act[k].index] = NONE;
        // shift columns k+1.. of R one to the left (column j has rows 0..=j)
        for j in k + 1..q {
            self.tmp[..=j].copy_from_slice(&self.R.col_as_slice(j)[..=j]);
            self.R.col_as_slice_mut(j - 1)[..=j].copy_from_slice(&self.tmp[..=j]);
        }
        // Givens rotations on rows (j, j+1) zero the sub-diagonal R[j+1, j]
        for j in k..q - 1 {
            let a = self.R[(j, j)];
            let b = self.R[(j + 1, j)];
            let rho = a.hypot(b);
            if rho == 0.0 {
                continue;
            }
            let c = a / rho;
            let s = b / rho;
            self.R[(j, j)] = rho;
            self.R[(j + 1, j)] = 0.0;
            for l in j + 1..q - 1 {
                let x = self.R[(j, l)];
                let y = self.R[(j + 1, l)];
                self.R[(j, l)] = c * x + s * y;
                self.R[(j + 1, l)] = -s * x + c * y;
            }
            // Q1 <- Q1 G': new column j = c q_j + s q_{j+1}, column j+1 = -s q_j + c q_{j+1}
            let (cj, cj1) = self.Q.as_mut().two_cols_mut(j, j + 1);
            JacobiRotation { c, s: -s }
                .apply_on_the_left_in_place((cj.transpose_mut(), cj1.transpose_mut()));
        }
        for j in k..q - 1 {
            self.act[j] = self.act[j + 1];
            self.mult[j] = self.mult[j + 1];
            self.pos[self.act[j].index] = j;
        }
        self.q = q - 1;
    }
}
