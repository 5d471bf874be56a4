//! Condensing: the state steps are eliminated with the linearised dynamics, defects included,
//!
//! ```text
//! dx_0 given,   dx_{k+1} = A_k dx_k + B_k du_k + c_k
//! dx_k = sum_{j<k} G_{k,j} du_j + xi_k,   G_{k+1,j} = A_k G_{k,j},  G_{k+1,k} = B_k,
//!                                          xi_{k+1} = A_k xi_k + c_k,  xi_0 = dx_0
//! ```
//!
//! leaving a dense QP in the control steps only. The Hessian blocks come from a backward
//! recursion, `O(N^2)` block products: with `P_{N,j} = Q_N G_{N,j}` and
//! `P_{k,j} = Q_k G_{k,j} + A_k' P_{k+1,j}`,
//! `H_{k,j} = B_k' P_{k+1,j} + S_k G_{k,j}` for `k > j` and `H_{j,j} = R_j + B_j' P_{j+1,j}`.
//! Everything that depends on `dx_0` (gradient and constraint bounds) is split off, so the
//! real-time iteration prepares the matrices before the state is known.
#![allow(non_snake_case)]

use crate::qp::DenseQp;
use crate::stage::{Layout, Linearization};
use nalgebra::{SMatrix, SVector};

/// Work memory of the condensing, allocated once.
pub(crate) struct Condenser<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    n: usize,
    /// `G_{k,j}` for `1 <= k <= N`, `j < k`, at `k (k - 1) / 2 + j`.
    G: Vec<SMatrix<f64, NX, NU>>,
    /// Free response `xi_k` of the states to `dx_0` and the defects.
    pub xi: Vec<SVector<f64, NX>>,
    pi: Vec<SVector<f64, NX>>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Condenser<NX, NU, NC, NT> {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            G: vec![SMatrix::zeros(); n * (n + 1) / 2],
            xi: vec![SVector::zeros(); n + 1],
            pi: vec![SVector::zeros(); n + 1],
        }
    }

    #[inline]
    fn gi(k: usize, j: usize) -> usize {
        k * (k - 1) / 2 + j
    }

    /// Sensitivities `G`, the Hessian and the constraint matrix: everything that does not
    /// depend on `dx_0`.
    pub fn prepare(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        qp: &mut DenseQp,
    ) {
        let n = self.n;
        // Sensitivities of the states to the control steps.
        for k in 1..=n {
            for j in 0..k - 1 {
                self.G[Self::gi(k, j)] = lin.A[k - 1] * self.G[Self::gi(k - 1, j)];
            }
            self.G[Self::gi(k, k - 1)] = lin.B[k - 1];
        }
        // Hessian, one block column at a time.
        for j in 0..n {
            let mut P: SMatrix<f64, NX, NU> = lin.Q[n] * self.G[Self::gi(n, j)];
            for i in (j..n).rev() {
                if i > j {
                    let G_ij = &self.G[Self::gi(i, j)];
                    let Hij: SMatrix<f64, NU, NU> = lin.B[i].tr_mul(&P) + lin.S[i] * G_ij;
                    put_block(qp, i, j, &Hij);
                    P = lin.Q[i] * G_ij + lin.A[i].tr_mul(&P);
                } else {
                    let Hjj: SMatrix<f64, NU, NU> = lin.R[j] + lin.B[j].tr_mul(&P);
                    let Hjj = (Hjj + Hjj.transpose()) * 0.5;
                    put_block(qp, j, j, &Hjj);
                }
            }
        }
        // Constraint rows.
        let mut row = 0;
        for k in 0..=n {
            for &r in &layout.rows[k] {
                let cols = &layout.cx_cols[r];
                for j in 0..k {
                    let G = &self.G[Self::gi(k, j)];
                    for c in 0..NU {
                        let mut s = 0.0;
                        for &i in cols {
                            s += lin.Cx[k][(r, i)] * G[(i, c)];
                        }
                        qp.A[(row, j * NU + c)] = s;
                    }
                }
                if k < n {
                    for &c in &layout.cu_cols[r] {
                        qp.A[(row, k * NU + c)] = lin.Cu[k][(r, c)];
                    }
                }
                row += 1;
            }
        }
        for &r in &layout.terminal_rows {
            for j in 0..n {
                let G = &self.G[Self::gi(n, j)];
                for c in 0..NU {
                    let mut s = 0.0;
                    for i in 0..NX {
                        s += lin.Ct[(r, i)] * G[(i, c)];
                    }
                    qp.A[(row, j * NU + c)] = s;
                }
            }
            row += 1;
        }
    }

    /// Gradient and bounds of the QP for the initial state step `dx0`.
    pub fn feedback(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        u: &[SVector<f64, NU>],
        dx0: &SVector<f64, NX>,
        qp: &mut DenseQp,
    ) {
        let n = self.n;
        self.xi[0] = *dx0;
        for k in 0..n {
            self.xi[k + 1] = lin.A[k] * self.xi[k] + lin.c[k];
        }
        self.pi[n] = lin.Q[n] * self.xi[n] + lin.q[n];
        for k in (0..n).rev() {
            let gk: SVector<f64, NU> =
                lin.r[k] + lin.S[k] * self.xi[k] + lin.B[k].tr_mul(&self.pi[k + 1]);
            for c in 0..NU {
                qp.g[k * NU + c] = gk[c];
            }
            self.pi[k] = lin.Q[k] * self.xi[k] + lin.q[k] + lin.A[k].tr_mul(&self.pi[k + 1]);
        }
        for k in 0..n {
            for c in 0..NU {
                let (lb, ub) = match layout.control_bound[c] {
                    Some(r) => (lin.lo[k][r] - u[k][c], lin.hi[k][r] - u[k][c]),
                    None => (f64::NEG_INFINITY, f64::INFINITY),
                };
                qp.lb[k * NU + c] = lb;
                qp.ub[k * NU + c] = ub;
            }
        }
        let mut row = 0;
        for k in 0..=n {
            for &r in &layout.rows[k] {
                let mut s = lin.g[k][r];
                for &i in &layout.cx_cols[r] {
                    s += lin.Cx[k][(r, i)] * self.xi[k][i];
                }
                qp.lbA[row] = lin.lo[k][r] - s;
                qp.ubA[row] = lin.hi[k][r] - s;
                row += 1;
            }
        }
        for &r in &layout.terminal_rows {
            let s = lin.gt[r] + (lin.Ct.row(r) * self.xi[n])[0];
            qp.lbA[row] = lin.lot[r] - s;
            qp.ubA[row] = lin.hit[r] - s;
            row += 1;
        }
    }
}

fn put_block<const NU: usize>(qp: &mut DenseQp, i: usize, j: usize, block: &SMatrix<f64, NU, NU>) {
    for a in 0..NU {
        for b in 0..NU {
            qp.H[(i * NU + a, j * NU + b)] = block[(a, b)];
            qp.H[(j * NU + b, i * NU + a)] = block[(a, b)];
        }
    }
}
