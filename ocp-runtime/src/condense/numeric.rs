//! The numeric part of the condensing: the sensitivities, the condensed Hessian, the
//! constraint rows and the `dx_0`-dependent gradient and bounds, at every linearisation.
#![allow(non_snake_case)]

use super::hessian::HessianWork;
use super::symbolic::{Patterns, Symbolic};
use crate::qp::{DenseQp, kernels};
use crate::stage::{Layout, Linearization, Row};
use faer::Mat;
use nalgebra::{SMatrix, SVector};

/// Work memory of the condensing, allocated once.
pub(crate) struct Condenser<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    n: usize,
    sym: Symbolic,
    /// `G_{k,j}` for `1 <= k <= N`, `j < k`, at `k (k - 1) / 2 + j`; empty when no row
    /// depends on the states.
    G: Vec<SMatrix<f64, NX, NU>>,
    /// Free response `xi_k` of the states to `dx_0` and the defects.
    pub xi: Vec<SVector<f64, NX>>,
    pi: Vec<SVector<f64, NX>>,
    hess: HessianWork,
    /// Whether `prepare` writes both triangles of `H` (the dense solver reads the lower one).
    pub full_hessian: bool,
    /// Scratch: one row's coefficients.
    coef: Vec<(u32, u32, f64)>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Condenser<NX, NU, NC, NT> {
    /// The condensing of a horizon of `n` stages with the sparsity `p`.
    pub fn new(n: usize, p: &Patterns) -> Self {
        Self::with_block_length(n, p, None)
    }

    /// As [`new`](Self::new), the Hessian's backward pass in blocks of `block` stages if
    /// given (else of the length that needs the fewest flops).
    pub fn with_block_length(n: usize, p: &Patterns, block: Option<usize>) -> Self {
        let sym = Symbolic::new::<NX, NU, NC, NT>(n, p);
        let hp = |a, b| sym.Hp.get(a, b);
        let hess = HessianWork::new::<NX, NU>(n, &sym.groups, &sym.col, hp, block);
        let ng = if sym.needs_g { n * (n + 1) / 2 } else { 0 };
        Self {
            n,
            sym,
            G: vec![SMatrix::zeros(); ng],
            hess,
            full_hessian: false,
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

    /// Sensitivities `G` (if needed), the Hessian and the constraint matrix of the rows `rows`
    /// (global indices, in the QP's order): everything that does not depend on `dx_0`.
    ///
    /// Given `factor`, the Hessian's Cholesky factor `L` (`H = L L'`, lower triangular, in the
    /// QP's order) goes there instead of the Hessian into `qp.H`, when the ordering allows it
    /// and `H` is positive definite; the return value says whether it did (else `qp.H` holds
    /// the Hessian, as without `factor`).
    pub fn prepare(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        layout: &Layout,
        rows: &[usize],
        qp: &mut DenseQp,
        factor: Option<&mut Mat<f64>>,
    ) -> bool {
        let n = self.n;
        // Sensitivities of the states to the control steps, only for the rows that need them.
        if self.sym.needs_g {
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
        }
        let factored = match factor {
            Some(l) if self.hess.factor_ready() && !self.full_hessian => {
                self.hess.factor(lin, &self.sym.col, l)
            }
            _ => false,
        };
        if !factored {
            self.hessian_into(lin, qp);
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
        factored
    }

    /// The condensed Hessian of `lin` into `qp.H`: its lower triangle, and both if
    /// [`full_hessian`](Self::full_hessian).
    pub fn hessian_into(&mut self, lin: &Linearization<NX, NU, NC, NT>, qp: &mut DenseQp) {
        let full = self.full_hessian;
        self.hess
            .run(lin, &self.sym.col, &self.sym.blocks, full, qp);
    }

    /// The condensed Hessian of `lin` into `qp.H`, both triangles.
    #[cfg(test)]
    pub fn hessian(&mut self, lin: &Linearization<NX, NU, NC, NT>, qp: &mut DenseQp) {
        self.hess
            .run(lin, &self.sym.col, &self.sym.blocks, true, qp);
    }

    /// The Hessian's factor of `lin` into `l` (see [`prepare`](Self::prepare)); `false` if
    /// there is none.
    #[cfg(test)]
    pub fn factor(&mut self, lin: &Linearization<NX, NU, NC, NT>, l: &mut Mat<f64>) -> bool {
        self.hess.factor_ready() && self.hess.factor(lin, &self.sym.col, l)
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
                // A row of the controls alone needs no `G` (which is then empty).
                let before = if self.coef.is_empty() { 0 } else { k };
                for j in 0..before {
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
            let (done, rest) = self.xi.split_at_mut(k + 1);
            let next = rest[0].as_mut_slice();
            next.copy_from_slice(lin.c[k].as_slice());
            gemv::<NX>(next, lin.A[k].as_slice(), done[k].as_slice());
        }
        let pn = self.pi[n].as_mut_slice();
        pn.copy_from_slice(lin.q[n].as_slice());
        gemv::<NX>(pn, lin.Q[n].as_slice(), self.xi[n].as_slice());
        for k in (0..n).rev() {
            let (head, tail) = self.pi.split_at_mut(k + 1);
            let (pk, next) = (head[k].as_mut_slice(), tail[0].as_slice());
            let xi = self.xi[k].as_slice();
            let mut gk = lin.r[k];
            gemv::<NU>(gk.as_mut_slice(), lin.S[k].as_slice(), xi);
            gemv_t::<NX>(gk.as_mut_slice(), lin.B[k].as_slice(), next);
            for c in 0..NU {
                qp.g[self.sym.col[k * NU + c]] = gk[c];
            }
            pk.copy_from_slice(lin.q[k].as_slice());
            gemv::<NX>(pk, lin.Q[k].as_slice(), xi);
            gemv_t::<NX>(pk, lin.A[k].as_slice(), next);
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

/// `y += A x` for the column-major `A` of `R` rows and `x.len()` columns (the stage kernels'
/// product, compiled for AVX2 with FMA where the CPU has it).
#[inline]
pub(crate) fn gemv<const R: usize>(y: &mut [f64], a: &[f64], x: &[f64]) {
    kernels::gemv_n(R, x.len(), 1.0, a, x, &mut y[..R]);
}

/// `y += A' x` for the column-major `A` of `R` rows (`x.len() == R`) and `y.len()` columns:
/// one dot product per column (the stage kernels').
#[inline]
pub(crate) fn gemv_t<const R: usize>(y: &mut [f64], a: &[f64], x: &[f64]) {
    kernels::gemv_t(R, y.len(), 1.0, a, &x[..R], y);
}
