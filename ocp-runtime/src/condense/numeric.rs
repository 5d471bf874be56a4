//! The numeric part of the condensing: the sensitivities, the condensed Hessian, the
//! constraint rows and the `dx_0`-dependent gradient and bounds, at every linearisation.
#![allow(non_snake_case)]

use super::symbolic::{Patterns, Symbolic};
use crate::qp::DenseQp;
use crate::stage::{Layout, Linearization, Row};
use nalgebra::{SMatrix, SVector};

/// Work memory of the condensing, allocated once.
pub(crate) struct Condenser<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    n: usize,
    sym: Symbolic,
    /// `G_{k,j}` for `1 <= k <= N`, `j < k`, at `k (k - 1) / 2 + j`.
    G: Vec<SMatrix<f64, NX, NU>>,
    /// Free response `xi_k` of the states to `dx_0` and the defects.
    pub xi: Vec<SVector<f64, NX>>,
    pi: Vec<SVector<f64, NX>>,
    /// Scratch: one row's coefficients.
    coef: Vec<(u32, u32, f64)>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Condenser<NX, NU, NC, NT> {
    /// The condensing of a horizon of `n` stages with the sparsity `p`.
    pub fn new(n: usize, p: &Patterns) -> Self {
        Self {
            n,
            sym: Symbolic::new::<NX, NU, NC>(n, p),
            G: vec![SMatrix::zeros(); n * (n + 1) / 2],
            xi: vec![SVector::zeros(); n + 1],
            pi: vec![SVector::zeros(); n + 1],
            coef: Vec::with_capacity(NX * NU),
        }
    }

    /// The QP variable of control `c` at stage `k`.
    #[inline]
    pub fn col(&self, k: usize, c: usize) -> usize {
        self.sym.col[k * NU + c]
    }

    /// Sizes of the diagonal blocks of the condensed Hessian, in QP order.
    pub fn blocks(&self) -> &[usize] {
        &self.sym.blocks
    }

    #[inline]
    fn gi(k: usize, j: usize) -> usize {
        k * (k - 1) / 2 + j
    }

    /// Sensitivities `G`, the Hessian and the constraint matrix of the rows `rows` (global
    /// indices, in the QP's order): everything that does not depend on `dx_0`.
    pub fn prepare(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        rows: &[usize],
        qp: &mut DenseQp,
    ) {
        let n = self.n;
        // Sensitivities of the states to the control steps.
        for k in 1..=n {
            for j in 0..k - 1 {
                let (done, rest) = self.G.split_at_mut(Self::gi(k, 0));
                self.sym.AG.assign(
                    rest[j].as_mut_slice(),
                    lin.A[k - 1].as_slice(),
                    done[Self::gi(k - 1, j)].as_slice(),
                );
            }
            self.G[Self::gi(k, k - 1)] = lin.B[k - 1];
        }
        // Hessian, one block column at a time.
        let mut P = SMatrix::<f64, NX, NU>::zeros();
        let mut P2 = SMatrix::<f64, NX, NU>::zeros();
        let mut Hij = SMatrix::<f64, NU, NU>::zeros();
        for j in 0..n {
            let p = P.as_mut_slice();
            for &f in &self.sym.P_nz {
                p[f] = 0.0;
            }
            self.sym.QNG.add(
                P.as_mut_slice(),
                lin.Q[n].as_slice(),
                self.G[Self::gi(n, j)].as_slice(),
            );
            for i in (j..n).rev() {
                if i > j {
                    let G_ij = self.G[Self::gi(i, j)].as_slice();
                    for &(a, b) in &self.sym.H_nz {
                        Hij[(a, b)] = 0.0;
                    }
                    self.sym
                        .BtP
                        .add(Hij.as_mut_slice(), lin.B[i].as_slice(), P.as_slice());
                    self.sym
                        .SG
                        .add(Hij.as_mut_slice(), lin.S[i].as_slice(), G_ij);
                    self.put_block(qp, i, j, &Hij);
                    let p2 = P2.as_mut_slice();
                    for &f in &self.sym.P_nz {
                        p2[f] = 0.0;
                    }
                    self.sym
                        .QG
                        .add(P2.as_mut_slice(), lin.Q[i].as_slice(), G_ij);
                    self.sym
                        .AtP
                        .add(P2.as_mut_slice(), lin.A[i].as_slice(), P.as_slice());
                    core::mem::swap(&mut P, &mut P2);
                } else {
                    Hij.copy_from(&lin.R[j]);
                    self.sym
                        .BtP
                        .add(Hij.as_mut_slice(), lin.B[j].as_slice(), P.as_slice());
                    let Hjj = (Hij + Hij.transpose()) * 0.5;
                    self.put_block(qp, j, j, &Hjj);
                }
            }
        }
        // Constraint rows: the selected ones, in the QP's order, on a zeroed matrix.
        let nv = qp.n();
        qp.A.resize_with(0, nv, |_, _| 0.0);
        qp.A.resize_with(rows.len(), nv, |_, _| 0.0);
        qp.lbA.resize(rows.len(), f64::NEG_INFINITY);
        qp.ubA.resize(rows.len(), f64::INFINITY);
        for (i, &row) in rows.iter().enumerate() {
            self.condense_row(lin, layout, layout.all[row], i, qp);
        }
    }

    /// Appends the rows `rows` (global indices) to the QP after its current ones, once the
    /// feedback has run: their matrix rows and their bounds.
    pub fn append_rows(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        rows: &[usize],
        qp: &mut DenseQp,
    ) {
        let (first, nv) = (qp.m(), qp.n());
        let m = first + rows.len();
        qp.A.resize_with(m, nv, |_, _| 0.0);
        qp.lbA.resize(m, f64::NEG_INFINITY);
        qp.ubA.resize(m, f64::INFINITY);
        for (i, &row) in rows.iter().enumerate() {
            self.condense_row(lin, layout, layout.all[row], first + i, qp);
            self.row_bounds(lin, layout, layout.all[row], first + i, qp);
        }
    }

    /// Writes row `row` of the constraints, condensed, as QP row `i` (whose entries are zero).
    fn condense_row(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        row: Row,
        i: usize,
        qp: &mut DenseQp,
    ) {
        let n = self.n;
        match row {
            Row::Path { k, r } => {
                // The row's coefficients, once for all blocks: (flat index into G, column, w).
                self.coef.clear();
                for &(c, x) in &self.sym.row_terms[r] {
                    self.coef
                        .push(((x + c * NX) as u32, c as u32, lin.Cx[k][(r, x)]));
                }
                for j in 0..k {
                    let G = self.G[Self::gi(k, j)].as_slice();
                    let mut acc = [0.0; NU];
                    for &(gf, c, w) in &self.coef {
                        acc[c as usize] += w * G[gf as usize];
                    }
                    for &c in &self.sym.row_cols[r] {
                        qp.A[(i, self.sym.col[j * NU + c])] = acc[c];
                    }
                }
                if k < n {
                    for &c in &layout.cu_cols[r] {
                        qp.A[(i, self.sym.col[k * NU + c])] = lin.Cu[k][(r, c)];
                    }
                }
            }
            Row::Terminal(r) => {
                for j in 0..n {
                    let G = &self.G[Self::gi(n, j)];
                    for c in 0..NU {
                        let mut s = 0.0;
                        for x in 0..NX {
                            s += lin.Ct[(r, x)] * G[(x, c)];
                        }
                        qp.A[(i, self.sym.col[j * NU + c])] = s;
                    }
                }
            }
        }
    }

    /// Bounds of QP row `i`, which is row `row`, from the free response `xi`.
    fn row_bounds(
        &self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        row: Row,
        i: usize,
        qp: &mut DenseQp,
    ) {
        let (s, lo, hi) = match row {
            Row::Path { k, r } => {
                let mut s = lin.g[k][r];
                for &x in &layout.cx_cols[r] {
                    s += lin.Cx[k][(r, x)] * self.xi[k][x];
                }
                (s, lin.lo[k][r], lin.hi[k][r])
            }
            Row::Terminal(r) => (
                lin.gt[r] + (lin.Ct.row(r) * self.xi[self.n])[0],
                lin.lot[r],
                lin.hit[r],
            ),
        };
        qp.lbA[i] = lo - s;
        qp.ubA[i] = hi - s;
    }

    fn put_block(&self, qp: &mut DenseQp, i: usize, j: usize, block: &SMatrix<f64, NU, NU>) {
        for &(a, b) in &self.sym.H_nz {
            let v = block[(a, b)];
            let (ia, jb) = (self.sym.col[i * NU + a], self.sym.col[j * NU + b]);
            qp.H.col_as_slice_mut(jb)[ia] = v;
            qp.H.col_as_slice_mut(ia)[jb] = v;
        }
    }

    /// Gradient and bounds of the QP for the initial state step `dx0`, the QP's rows being the
    /// rows `rows` (global indices).
    pub fn feedback(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        rows: &[usize],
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
                qp.g[self.sym.col[k * NU + c]] = gk[c];
            }
            self.pi[k] = lin.Q[k] * self.xi[k] + lin.q[k] + lin.A[k].tr_mul(&self.pi[k + 1]);
        }
        for k in 0..n {
            for c in 0..NU {
                let (lb, ub) = match layout.control_bound[c] {
                    Some(r) => (lin.lo[k][r] - u[k][c], lin.hi[k][r] - u[k][c]),
                    None => (f64::NEG_INFINITY, f64::INFINITY),
                };
                qp.lb[self.sym.col[k * NU + c]] = lb;
                qp.ub[self.sym.col[k * NU + c]] = ub;
            }
        }
        for (i, &row) in rows.iter().enumerate() {
            self.row_bounds(lin, layout, layout.all[row], i, qp);
        }
    }
}
