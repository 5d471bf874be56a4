//! The same stage-wise QP in the other backends' forms: the sparse QP of the reference solver
//! ([`OcpQp::to_sparse`]) and the condensed dense QP ([`Condenser`]).

use super::{OcpQp, OcpQpSolution};
use crate::qp::{DenseQp, QpError, QpSolution, SparseQp, SparseQpSolution};
use nalgebra::DMatrix;

impl OcpQp {
    /// Offsets of `x_k` and `u_k` in the sparse variable vector `[x_0, u_0, x_1, u_1, ...]`.
    fn offsets(&self) -> Vec<(usize, usize)> {
        let mut o = Vec::with_capacity(self.dims.nx.len());
        let mut at = 0;
        for (nx, nu) in self.dims.nx.iter().zip(&self.dims.nu) {
            o.push((at, at + nx));
            at += nx + nu;
        }
        o
    }

    /// The same QP as a [`SparseQp`] on `z = [x_0, u_0, x_1, u_1, ..., x_N, u_N]`: one equality
    /// row per dynamics equation (`A x_k + B u_k - x_{k+1} = -b_k`, so `y_eq` are the `pi`),
    /// then inequality rows for every bound with a finite side and every general row (soft
    /// rows soft in the sparse QP too).
    pub fn to_sparse(&self) -> SparseQp {
        let d = &self.dims;
        let n = d.horizon();
        let off = self.offsets();
        let mut sp = SparseQp {
            n: d.n_vars(),
            q: vec![0.0; d.n_vars()],
            ..Default::default()
        };
        for k in 0..=n {
            let (ox, ou) = off[k];
            let (nx, nu) = (d.nx[k], d.nu[k]);
            for j in 0..nx {
                for i in 0..=j {
                    push(&mut sp.P, ox + i, ox + j, self.Q[k][(i, j)]);
                }
                sp.q[ox + j] = self.q[k][j];
            }
            for j in 0..nu {
                for i in 0..=j {
                    push(&mut sp.P, ou + i, ou + j, self.R[k][(i, j)]);
                }
                for i in 0..nx {
                    push(&mut sp.P, ox + i, ou + j, self.S[k][(j, i)]);
                }
                sp.q[ou + j] = self.r[k][j];
            }
            if k < n {
                let nx1 = d.nx[k + 1];
                let ox1 = off[k + 1].0;
                for i in 0..nx1 {
                    let row = sp.n_eq + i;
                    for j in 0..nx {
                        push(&mut sp.E, row, ox + j, self.A[k][(i, j)]);
                    }
                    for j in 0..nu {
                        push(&mut sp.E, row, ou + j, self.B[k][(i, j)]);
                    }
                    sp.E.push((row, ox1 + i, -1.0));
                    sp.e.push(-self.b[k][i]);
                }
                sp.n_eq += nx1;
            }
        }
        for k in 0..=n {
            let (ox, ou) = off[k];
            let bounds = [
                (ou, &self.lbu[k], &self.ubu[k]),
                (ox, &self.lbx[k], &self.ubx[k]),
            ];
            for (o, lo, hi) in bounds {
                for i in 0..lo.len() {
                    if lo[i].is_finite() || hi[i].is_finite() {
                        sp.G.push((sp.n_ineq, o + i, 1.0));
                        sp.lo.push(lo[i]);
                        sp.hi.push(hi[i]);
                        sp.n_ineq += 1;
                    }
                }
            }
            for i in 0..d.ng[k] {
                for j in 0..d.nx[k] {
                    push(&mut sp.G, sp.n_ineq, ox + j, self.C[k][(i, j)]);
                }
                for j in 0..d.nu[k] {
                    push(&mut sp.G, sp.n_ineq, ou + j, self.D[k][(i, j)]);
                }
                sp.lo.push(self.lg[k][i]);
                sp.hi.push(self.ug[k][i]);
                if self.soft[k][i] {
                    sp.soft.push((sp.n_ineq, self.l1[k][i], self.l2[k][i]));
                }
                sp.n_ineq += 1;
            }
        }
        sp
    }

    /// Reads a solution of [`OcpQp::to_sparse`] back into stage form.
    pub fn from_sparse(&self, z: &SparseQpSolution, sol: &mut OcpQpSolution) {
        let d = &self.dims;
        let off = self.offsets();
        let mut eq = 0;
        let mut ineq = 0;
        for k in 0..=d.horizon() {
            let (ox, ou) = off[k];
            sol.x[k].copy_from_slice(&z.z[ox..ox + d.nx[k]]);
            sol.u[k].copy_from_slice(&z.z[ou..ou + d.nu[k]]);
            if k < d.horizon() {
                let nx1 = d.nx[k + 1];
                sol.pi[k].copy_from_slice(&z.y_eq[eq..eq + nx1]);
                eq += nx1;
            }
        }
        for k in 0..=d.horizon() {
            for (lam, lo, hi) in [
                (&mut sol.lam_u[k], &self.lbu[k], &self.ubu[k]),
                (&mut sol.lam_x[k], &self.lbx[k], &self.ubx[k]),
            ] {
                for i in 0..lo.len() {
                    lam[i] = 0.0;
                    if lo[i].is_finite() || hi[i].is_finite() {
                        lam[i] = z.y_ineq[ineq];
                        ineq += 1;
                    }
                }
            }
            for i in 0..d.ng[k] {
                sol.lam_g[k][i] = z.y_ineq[ineq];
                sol.s[k][i] = z.slack.get(ineq).copied().unwrap_or(0.0);
                ineq += 1;
            }
        }
    }
}

fn push(t: &mut Vec<(usize, usize, f64)>, i: usize, j: usize, v: f64) {
    if v != 0.0 {
        t.push((i, j, v));
    }
}

/// Condensing of an [`OcpQp`] with a fixed initial state and no terminal controls into a
/// [`DenseQp`] in the controls `w = [u_0, ..., u_{N-1}]`: the state bounds of stages `1..=N`
/// with a finite side and the general rows become rows of the dense QP (soft rows are not
/// condensed: [`Condenser::new`] refuses them). Work memory is
/// allocated once for the bound pattern of the QP given to [`Condenser::new`]; `O(N^2)` block
/// products per condensing.
#[derive(Clone, Debug)]
pub struct Condenser {
    /// The condensed QP of the last [`Condenser::condense`].
    pub qp: DenseQp,
    /// `G_{k,j}` (`nx_k x nu_j`, `j < k`) at `k (k - 1) / 2 + j`.
    g: Vec<DMatrix<f64>>,
    /// Backward products `P_{k}` of one column `j`.
    pj: Vec<DMatrix<f64>>,
    blk: DMatrix<f64>,
    xi: Vec<nalgebra::DVector<f64>>,
    lam: Vec<nalgebra::DVector<f64>>,
    col: Vec<usize>,
}

impl Condenser {
    /// Work memory for QPs of `qp`'s sizes and bound pattern; `Err` unless `x_0` is fixed (or
    /// absent), the terminal stage has no controls and no row is soft.
    pub fn new(qp: &OcpQp) -> Result<Self, QpError> {
        let d = &qp.dims;
        let n = d.horizon();
        if !(qp.initial_state_fixed() || d.nx[0] == 0) || d.nu[n] != 0 {
            return Err(QpError::Backend {
                message: "condensing needs a fixed x_0 and no terminal controls".into(),
            });
        }
        if qp.has_soft_rows() {
            return Err(QpError::Backend {
                message: "soft rows are not condensed".into(),
            });
        }
        let mut col = vec![0; n + 1];
        for k in 0..n {
            col[k + 1] = col[k] + d.nu[k];
        }
        let mut m = 0;
        for k in 1..=n {
            m += (0..d.nx[k])
                .filter(|&i| qp.lbx[k][i].is_finite() || qp.ubx[k][i].is_finite())
                .count();
        }
        m += d.ng.iter().sum::<usize>();
        let nu_max = d.nu.iter().max().copied().unwrap_or(0);
        let mut g = Vec::new();
        for k in 1..=n {
            for j in 0..k {
                g.push(DMatrix::zeros(d.nx[k], d.nu[j]));
            }
        }
        Ok(Self {
            qp: DenseQp::new(col[n], m),
            g,
            pj: (0..=n).map(|k| DMatrix::zeros(d.nx[k], nu_max)).collect(),
            blk: DMatrix::zeros(nu_max, nu_max),
            xi: d.nx.iter().map(|&a| nalgebra::DVector::zeros(a)).collect(),
            lam: d.nx.iter().map(|&a| nalgebra::DVector::zeros(a)).collect(),
            col,
        })
    }

    fn gi(k: usize, j: usize) -> usize {
        k * (k - 1) / 2 + j
    }

    /// Condenses `qp` into [`Condenser::qp`].
    pub fn condense(&mut self, qp: &OcpQp) {
        let d = &qp.dims;
        let n = d.horizon();
        // sensitivities and free response
        self.xi[0].copy_from(&qp.lbx[0]);
        for k in 0..n {
            let (head, tail) = self.xi.split_at_mut(k + 1);
            tail[0].copy_from(&qp.b[k]);
            tail[0].gemv(1.0, &qp.A[k], &head[k], 1.0);
            let kk = k + 1;
            self.g[Self::gi(kk, k)].copy_from(&qp.B[k]);
            for j in 0..k {
                let (src, dst) = (Self::gi(k, j), Self::gi(kk, j));
                let (a, b) = self.g.split_at_mut(dst);
                b[0].gemm(1.0, &qp.A[k], &a[src], 0.0);
            }
        }
        // Hessian, column block by column block
        let h = &mut self.qp.H;
        for j in 0..n {
            let nuj = d.nu[j];
            // P_N = Q_N G_{N,j}; P_k = Q_k G_{k,j} + A_k' P_{k+1}
            for k in (j + 1..=n).rev() {
                let (pk, rest) = self.pj.split_at_mut(k + 1);
                let p = &mut pk[k].columns_mut(0, nuj);
                p.gemm(1.0, &qp.Q[k], &self.g[Self::gi(k, j)], 0.0);
                if k < n {
                    p.gemm_tr(1.0, &qp.A[k], &rest[0].columns(0, nuj), 1.0);
                }
            }
            for k in j..n {
                let nuk = d.nu[k];
                let mut blk = self.blk.view_mut((0, 0), (nuk, nuj));
                blk.gemm_tr(1.0, &qp.B[k], &self.pj[k + 1].columns(0, nuj), 0.0);
                if k == j {
                    blk += &qp.R[k];
                } else {
                    blk.gemm(1.0, &qp.S[k], &self.g[Self::gi(k, j)], 1.0);
                }
                for a in 0..nuk {
                    for b in 0..nuj {
                        h[(self.col[k] + a, self.col[j] + b)] = blk[(a, b)];
                        h[(self.col[j] + b, self.col[k] + a)] = blk[(a, b)];
                    }
                }
            }
        }
        // gradient: lam_k = Q_k xi_k + q_k + A_k' lam_{k+1}, g_j = r_j + S_j xi_j + B_j' lam_{j+1}
        for k in (0..=n).rev() {
            let (lk, rest) = self.lam.split_at_mut(k + 1);
            lk[k].copy_from(&qp.q[k]);
            lk[k].gemv(1.0, &qp.Q[k], &self.xi[k], 1.0);
            if k < n {
                lk[k].gemv_tr(1.0, &qp.A[k], &rest[0], 1.0);
            }
        }
        for j in 0..n {
            for a in 0..d.nu[j] {
                let mut v = qp.r[j][a];
                v += qp.S[j].row(a).dot(&self.xi[j].transpose());
                v += qp.B[j].column(a).dot(&self.lam[j + 1]);
                self.qp.g[self.col[j] + a] = v;
                self.qp.lb[self.col[j] + a] = qp.lbu[j][a];
                self.qp.ub[self.col[j] + a] = qp.ubu[j][a];
            }
        }
        // rows: state bounds, then general rows
        let mut r = 0;
        self.qp.A.fill(0.0);
        for k in 1..=n {
            for i in 0..d.nx[k] {
                if !(qp.lbx[k][i].is_finite() || qp.ubx[k][i].is_finite()) {
                    continue;
                }
                for j in 0..k {
                    for a in 0..d.nu[j] {
                        self.qp.A[(r, self.col[j] + a)] = self.g[Self::gi(k, j)][(i, a)];
                    }
                }
                self.qp.lbA[r] = qp.lbx[k][i] - self.xi[k][i];
                self.qp.ubA[r] = qp.ubx[k][i] - self.xi[k][i];
                r += 1;
            }
        }
        for k in 0..=n {
            for i in 0..d.ng[k] {
                for j in 0..k {
                    for a in 0..d.nu[j] {
                        let gk = &self.g[Self::gi(k, j)];
                        self.qp.A[(r, self.col[j] + a)] =
                            qp.C[k].row(i).dot(&gk.column(a).transpose());
                    }
                }
                for a in 0..d.nu[k] {
                    self.qp.A[(r, self.col[k] + a)] += qp.D[k][(i, a)];
                }
                let c = qp.C[k].row(i).dot(&self.xi[k].transpose());
                self.qp.lbA[r] = qp.lg[k][i] - c;
                self.qp.ubA[r] = qp.ug[k][i] - c;
                r += 1;
            }
        }
    }

    /// The stage-wise primal point of a solution `w` of the condensed QP.
    pub fn expand(&self, qp: &OcpQp, w: &QpSolution, sol: &mut OcpQpSolution) {
        let d = &qp.dims;
        let n = d.horizon();
        sol.x[0].copy_from(&qp.lbx[0]);
        for k in 0..=n {
            for a in 0..d.nu[k] {
                sol.u[k][a] = w.z[self.col[k] + a];
            }
            if k < n {
                let (head, tail) = sol.x.split_at_mut(k + 1);
                tail[0].copy_from(&qp.b[k]);
                tail[0].gemv(1.0, &qp.A[k], &head[k], 1.0);
                tail[0].gemv(1.0, &qp.B[k], &sol.u[k], 1.0);
            }
        }
    }
}
