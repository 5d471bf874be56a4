//! The condensed Hessian by one backward pass over the stages, in dense blocks.
//!
//! With `W_N = Q_N`, `W_k = Q_k + A_k' W_{k+1} A_k` (the cost-to-go of a state step with no
//! control) and `F_k = B_k' W_{k+1} A_k + S_k`, the blocks are `H_{k,k} = R_k + B_k' W_{k+1} B_k`
//! and, for `i > j`, `H_{i,j} = F_i A_{i-1} .. A_{j+1} B_j = L_{i,j} B_j` with `L_{i,j-1} =
//! L_{i,j} A_j`, `L_{j,j-1} = F_j`. The rows `L_{i,j}` of all `i > j` are stacked, so stage `j`
//! costs one product of the `(N - 1 - j) NU x NX` stack with `[A_j B_j]` (the next stack and the
//! block column `j` of `H` at once) and two of `NX x (NX + NU)` blocks for `W`, `F` and `H_{j,j}`.
#![allow(non_snake_case)]

use crate::qp::DenseQp;
use crate::stage::Linearization;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// Work memory of the backward pass, allocated once.
pub(super) struct HessianWork {
    /// `W_{k+1}`, `NX x NX`.
    W: Mat<f64>,
    /// `[A_k B_k]`, `NX x (NX + NU)`.
    AB: Mat<f64>,
    /// `W_{k+1} [A_k B_k]`.
    M: Mat<f64>,
    /// `[A_k B_k]' W_{k+1} [A_k B_k]`, `(NX + NU) x (NX + NU)`.
    T: Mat<f64>,
    /// The two stacks of rows `L_{i,j}` (first `NX` columns, at rows `i NU`) and the block
    /// column of `H` (last `NU` columns), `N NU x (NX + NU)`: one read, one written per stage.
    L: [Mat<f64>; 2],
}

fn view<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), R, C)
}

impl HessianWork {
    pub fn new(n: usize, nx: usize, nu: usize) -> Self {
        Self {
            W: Mat::zeros(nx, nx),
            AB: Mat::zeros(nx, nx + nu),
            M: Mat::zeros(nx, nx + nu),
            T: Mat::zeros(nx + nu, nx + nu),
            L: [Mat::zeros(n * nu, nx + nu), Mat::zeros(n * nu, nx + nu)],
        }
    }

    /// Writes the condensed Hessian of `lin` into `qp.H` (both triangles), the controls of stage
    /// `k` at the QP variables `col[k NU..(k + 1) NU]`, only the block entries `nz`.
    pub fn run<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        col: &[usize],
        nz: &[(usize, usize)],
        qp: &mut DenseQp,
    ) {
        let n = lin.A.len();
        self.W.copy_from(view(&lin.Q[n]));
        let mut cur = 0;
        for j in (0..n).rev() {
            self.AB
                .as_mut()
                .subcols_mut(0, NX)
                .copy_from(view(&lin.A[j]));
            self.AB
                .as_mut()
                .subcols_mut(NX, NU)
                .copy_from(view(&lin.B[j]));
            let AB = self.AB.as_ref();
            matmul(
                self.M.as_mut(),
                Accum::Replace,
                self.W.as_ref(),
                AB,
                1.0,
                Par::Seq,
            );
            if j > 0 {
                matmul(
                    self.T.as_mut(),
                    Accum::Replace,
                    AB.transpose(),
                    self.M.as_ref(),
                    1.0,
                    Par::Seq,
                );
            } else {
                matmul(
                    self.T.as_mut().submatrix_mut(NX, NX, NU, NU),
                    Accum::Replace,
                    AB.subcols(NX, NU).transpose(),
                    self.M.as_ref().subcols(NX, NU),
                    1.0,
                    Par::Seq,
                );
            }
            // H_{j,j} = R_j + B_j' W_{j+1} B_j, symmetrised.
            let mut d = [[0.0; NU]; NU];
            let T = self.T.as_ref();
            for b in 0..NU {
                for a in 0..NU {
                    d[b][a] = lin.R[j][(a, b)] + 0.5 * (T[(NX + a, NX + b)] + T[(NX + b, NX + a)]);
                }
            }
            put(&mut qp.H, col, nz, NU, j, j, |a, b| d[b][a]);
            let [L0, L1] = &mut self.L;
            let (src, dst) = if cur == 0 { (&*L0, L1) } else { (&*L1, L0) };
            if j + 1 < n {
                let (r0, m) = ((j + 1) * NU, (n - 1 - j) * NU);
                let stack = src.as_ref().submatrix(r0, 0, m, NX);
                if j > 0 {
                    matmul(
                        dst.as_mut().submatrix_mut(r0, 0, m, NX + NU),
                        Accum::Replace,
                        stack,
                        AB,
                        1.0,
                        Par::Seq,
                    );
                } else {
                    matmul(
                        dst.as_mut().submatrix_mut(r0, NX, m, NU),
                        Accum::Replace,
                        stack,
                        AB.subcols(NX, NU),
                        1.0,
                        Par::Seq,
                    );
                }
                let Hc = dst.as_ref();
                for i in j + 1..n {
                    put(&mut qp.H, col, nz, NU, i, j, |a, b| {
                        Hc[(i * NU + a, NX + b)]
                    });
                }
            }
            if j > 0 {
                // F_j = B_j' W_{j+1} A_j + S_j heads the next stack; W_j = Q_j + A_j' W_{j+1} A_j.
                let mut F = dst.as_mut().submatrix_mut(j * NU, 0, NU, NX);
                for x in 0..NX {
                    for a in 0..NU {
                        F[(a, x)] = T[(NX + a, x)] + lin.S[j][(a, x)];
                    }
                }
                let (W, Q) = (&mut self.W, &lin.Q[j]);
                for y in 0..NX {
                    for x in 0..NX {
                        W[(x, y)] = T[(x, y)] + Q[(x, y)];
                    }
                }
                cur = 1 - cur;
            }
        }
    }
}

/// Writes block `(i, j)` of the condensed Hessian (entries `nz`, from `v(a, b)`) and its mirror.
#[inline]
fn put(
    H: &mut Mat<f64>,
    col: &[usize],
    nz: &[(usize, usize)],
    nu: usize,
    i: usize,
    j: usize,
    v: impl Fn(usize, usize) -> f64,
) {
    for &(a, b) in nz {
        let (ia, jb) = (col[i * nu + a], col[j * nu + b]);
        let x = v(a, b);
        H[(ia, jb)] = x;
        H[(jb, ia)] = x;
    }
}
