//! The Newton system of the interior point, solved stage by stage: a Riccati recursion that
//! also eliminates the stage equality constraints (the generalised Riccati recursion of
//! FATROP, Vanroye et al. 2023).
//!
//! The system is the equality-constrained QP in the steps `(dx_k, du_k)`
//!
//! ```text
//! minimise   sum_k 1/2 [du; dx]' [R S; S' Q] [du; dx] + r'du + q'dx     (+ 1/2 dx_N' Q_N dx_N + q_N' dx_N)
//! subject to dx_{k+1} = A_k dx_k + B_k du_k + b_k
//!            G^u_k du_k + G^x_k dx_k + e_k = 0                           (the stage equalities)
//!            dx_0,i = d_i for the components of x_0 that are not free
//! ```
//!
//! Backward, each stage substitutes the cost-to-go `1/2 x'P x + p'x` of the next and the
//! constraints on the next state that the later stages could not meet (`H x + h = 0`, at most
//! `NX` rows), eliminates as many of those and its own equalities as its controls can satisfy
//! (Gauss-Jordan with complete pivoting: [`Elimination`]), and hands the rest, now constraints on
//! its own state, to the stage before. The controls that remain free are minimised over as in
//! the plain recursion. At stage 0 the free components of `x_0` meet the constraints left.
//!
//! Every reduced Hessian is factorised by Cholesky: the KKT matrix has the inertia the interior
//! point needs (positive definite on the null space of the equalities) exactly when all of them
//! are positive definite and the equalities are independent, so a failed factorisation is
//! reported as [`Singular::Indefinite`], dependent equalities as [`Singular::RankDeficient`].
//! Stages without equalities or constraints from later stages take the plain recursion:
//! `O(NX^3 + NX^2 NU + NU^3)` flops each.
#![allow(non_snake_case)]

use super::eliminate::{Elimination, PIVOT_TOL};
use super::gemm::{mul, mul_tn_add};
use nalgebra::{Cholesky, SMatrix, SVector};

/// Why the Newton system could not be solved as it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Singular {
    /// A reduced Hessian is not positive definite: the inertia needs a larger primal shift.
    Indefinite,
    /// The equality constraints are (numerically) dependent.
    RankDeficient,
}

/// The equality rows of one stage: `G^u du + G^x dx + e = 0`.
pub(super) struct EqRows<const NX: usize, const NU: usize> {
    pub gu: Vec<SVector<f64, NU>>,
    pub gx: Vec<SVector<f64, NX>>,
    pub e: Vec<f64>,
}

impl<const NX: usize, const NU: usize> EqRows<NX, NU> {
    fn new(cap: usize) -> Self {
        Self {
            gu: Vec::with_capacity(cap),
            gx: Vec::with_capacity(cap),
            e: Vec::with_capacity(cap),
        }
    }

    /// Removes every row (keeps the memory).
    pub fn clear(&mut self) {
        self.gu.clear();
        self.gx.clear();
        self.e.clear();
    }

    /// Adds a row.
    pub fn push(&mut self, gu: SVector<f64, NU>, gx: SVector<f64, NX>, e: f64) {
        self.gu.push(gu);
        self.gx.push(gx);
        self.e.push(e);
    }

    pub fn len(&self) -> usize {
        self.e.len()
    }
}

/// What the backward factorisation keeps of one stage.
struct Factor<const NX: usize, const NU: usize> {
    /// Whether the stage has equalities or constraints from the next stage.
    general: bool,
    Ru: SMatrix<f64, NU, NU>,
    Sx: SMatrix<f64, NU, NX>,
    /// Cholesky factor of `Ru` (plain) or of the reduced Hessian `Z' Ru Z` (general).
    L: SMatrix<f64, NU, NU>,
    /// The feedback: `du = -(K dx + k)` (plain), `f = -(K dx + k)` (general).
    K: SMatrix<f64, NU, NX>,
    /// General stages: `du = Z f + Tx dx + t`, `Sf = Z' (Ru Tx + Sx)`.
    Z: SMatrix<f64, NU, NU>,
    Tx: SMatrix<f64, NU, NX>,
    Sf: SMatrix<f64, NU, NX>,
    /// Rows of this stage's elimination: its equalities, then the next stage's constraints.
    el: Elimination,
    /// Number of this stage's own equalities among the rows.
    ne: usize,
}

/// The solution of one Newton system.
pub(super) struct Step<const NX: usize, const NU: usize> {
    pub dx: Vec<SVector<f64, NX>>,
    pub du: Vec<SVector<f64, NU>>,
    /// Multipliers of the dynamics: `lam[k + 1]` of `x_{k+1} = F(x_k, u_k)`.
    pub lam: Vec<SVector<f64, NX>>,
    /// Multipliers of each stage's equality rows, in the order they were pushed.
    pub y: Vec<Vec<f64>>,
}

/// The recursion's memory, allocated once for a horizon.
pub(super) struct Riccati<const NX: usize, const NU: usize> {
    n: usize,
    /// Which components of `x_0` are variables.
    pub free0: [bool; NX],
    /// Steps of the components of `x_0` that are not free.
    pub d0: SVector<f64, NX>,
    /// Hessian blocks (`Q`, `S`, `R`; `Q` only at `N`), gradients and dynamics residuals.
    pub Q: Vec<SMatrix<f64, NX, NX>>,
    pub S: Vec<SMatrix<f64, NU, NX>>,
    pub R: Vec<SMatrix<f64, NU, NU>>,
    pub q: Vec<SVector<f64, NX>>,
    pub r: Vec<SVector<f64, NU>>,
    pub b: Vec<SVector<f64, NX>>,
    /// The equality rows of each stage.
    pub eq: Vec<EqRows<NX, NU>>,
    P: Vec<SMatrix<f64, NX, NX>>,
    p: Vec<SVector<f64, NX>>,
    f: Vec<Factor<NX, NU>>,
    /// Stage 0's free components of `x_0` against the constraints left at stage 0.
    x0: Elimination,
    Z0: SMatrix<f64, NX, NX>,
    T0: SMatrix<f64, NX, NX>,
    L0: SMatrix<f64, NX, NX>,
    /// Work vectors (as long as the largest elimination).
    rhs: Vec<f64>,
    tr: Vec<f64>,
    /// `t`, `k` and `ru` of each stage, from the backward pass.
    t: Vec<SVector<f64, NU>>,
    k: Vec<SVector<f64, NU>>,
    ru: Vec<SVector<f64, NU>>,
    /// The rhs `h` of the constraints stage `k` hands on (`H dx_k + h = 0`, transformed).
    h: Vec<Vec<f64>>,
    /// Multipliers of the constraints handed to stage `k` (on `dx_k`), in transformed order.
    eta: Vec<Vec<f64>>,
    pub out: Step<NX, NU>,
    /// Whether the factorisation neglected small coupling terms (rows past an elimination's
    /// rank with entries below the pivot tolerance): the solve then refines.
    approximate: bool,
    /// The right-hand side as given, and the solution being refined.
    rhs0: Rhs<NX, NU>,
    acc: Step<NX, NU>,
}

/// The vectors of a system's right-hand side.
struct Rhs<const NX: usize, const NU: usize> {
    q: Vec<SVector<f64, NX>>,
    r: Vec<SVector<f64, NU>>,
    b: Vec<SVector<f64, NX>>,
    e: Vec<Vec<f64>>,
    d0: SVector<f64, NX>,
}

/// Most refinement steps of one solve.
const MAX_REFINE: usize = 5;

/// `true` when every entry is finite.
fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl<const NX: usize, const NU: usize> Riccati<NX, NU> {
    /// Memory for a horizon of `n` stages with at most `ne[k]` equality rows at stage `k`.
    pub fn new(n: usize, ne: &[usize]) -> Self {
        let cols = NU + NX;
        let f = (0..=n)
            .map(|k| Factor {
                general: false,
                Ru: SMatrix::zeros(),
                Sx: SMatrix::zeros(),
                L: SMatrix::zeros(),
                K: SMatrix::zeros(),
                Z: SMatrix::zeros(),
                Tx: SMatrix::zeros(),
                Sf: SMatrix::zeros(),
                el: Elimination::new(ne[k] + NX, cols),
                ne: 0,
            })
            .collect();
        let cap = ne.iter().copied().max().unwrap_or(0) + NX;
        Self {
            n,
            free0: [false; NX],
            d0: SVector::zeros(),
            Q: vec![SMatrix::zeros(); n + 1],
            S: vec![SMatrix::zeros(); n],
            R: vec![SMatrix::zeros(); n],
            q: vec![SVector::zeros(); n + 1],
            r: vec![SVector::zeros(); n],
            b: vec![SVector::zeros(); n],
            eq: ne.iter().map(|&c| EqRows::new(c)).collect(),
            P: vec![SMatrix::zeros(); n + 1],
            p: vec![SVector::zeros(); n + 1],
            f,
            x0: Elimination::new(NX, 2 * NX),
            Z0: SMatrix::zeros(),
            T0: SMatrix::zeros(),
            L0: SMatrix::zeros(),
            rhs: vec![0.0; cap],
            tr: vec![0.0; cap],
            t: vec![SVector::zeros(); n + 1],
            k: vec![SVector::zeros(); n + 1],
            ru: vec![SVector::zeros(); n + 1],
            h: (0..=n).map(|_| vec![0.0; cap]).collect(),
            eta: (0..=n).map(|_| vec![0.0; NX]).collect(),
            out: Step {
                dx: vec![SVector::zeros(); n + 1],
                du: vec![SVector::zeros(); n],
                lam: vec![SVector::zeros(); n + 1],
                y: ne.iter().map(|&c| vec![0.0; c]).collect(),
            },
            approximate: false,
            rhs0: Rhs {
                q: vec![SVector::zeros(); n + 1],
                r: vec![SVector::zeros(); n],
                b: vec![SVector::zeros(); n],
                e: ne.iter().map(|&c| vec![0.0; c]).collect(),
                d0: SVector::zeros(),
            },
            acc: Step {
                dx: vec![SVector::zeros(); n + 1],
                du: vec![SVector::zeros(); n],
                lam: vec![SVector::zeros(); n + 1],
                y: ne.iter().map(|&c| vec![0.0; c]).collect(),
            },
        }
    }

    /// Number of constraints stage `k` hands to stage `k - 1` (rows on `dx_k`).
    fn pending(&self, k: usize) -> usize {
        let el = &self.f[k].el;
        el.rows - el.rank
    }

    /// Factorises the system for the matrices in `Q`, `S`, `R`, `eq` and the dynamics `A`, `B`.
    pub fn factor(
        &mut self,
        A: &[SMatrix<f64, NX, NX>],
        B: &[SMatrix<f64, NX, NU>],
    ) -> Result<(), Singular> {
        let n = self.n;
        self.P[n] = self.Q[n];
        // Stage N: its equalities are constraints on x_N for the stage before.
        {
            let eq = &self.eq[n];
            let fa = &mut self.f[n];
            fa.general = false;
            fa.ne = eq.len();
            if eq.len() > NX {
                return Err(Singular::RankDeficient);
            }
            for i in 0..eq.len() {
                let row = fa.el.row_mut(i);
                row[..NU].fill(0.0);
                row[NU..].copy_from_slice(eq.gx[i].as_slice());
            }
            fa.el.run(eq.len(), 0);
            check_rows(&fa.el, NX)?;
        }
        self.approximate = self.f[n].el.dropped > 0.0;
        for k in (0..n).rev() {
            self.factor_stage(k, &A[k], &B[k])?;
        }
        self.factor_x0()
    }

    fn factor_stage(
        &mut self,
        k: usize,
        A: &SMatrix<f64, NX, NX>,
        B: &SMatrix<f64, NX, NU>,
    ) -> Result<(), Singular> {
        let P1 = &self.P[k + 1];
        let PA = mul(P1, A);
        let PB = mul(P1, B);
        let mut Ru = self.R[k];
        mul_tn_add(&mut Ru, 1.0, B, &PB);
        let mut Sx = self.S[k];
        mul_tn_add(&mut Sx, 1.0, B, &PA);
        let mut Qx = self.Q[k];
        mul_tn_add(&mut Qx, 1.0, A, &PA);
        let mp = self.pending(k + 1);
        let ne = self.eq[k].len();
        let (left, right) = self.f.split_at_mut(k + 1);
        let fa = &mut left[k];
        let next = &right[0].el;
        fa.Ru = Ru;
        fa.Sx = Sx;
        fa.ne = ne;
        if ne + mp == 0 {
            fa.general = false;
            fa.el.rows = 0;
            fa.el.rank = 0;
            let Some(ch) = Cholesky::new(Ru) else {
                return Err(Singular::Indefinite);
            };
            fa.L = ch.l();
            fa.K = ch.solve(&Sx);
            let mut P = Qx;
            mul_tn_add(&mut P, -1.0, &Sx, &fa.K);
            self.P[k] = 0.5 * (P + P.transpose());
            return Ok(());
        }
        fa.general = true;
        if ne + mp > fa.el.cap {
            return Err(Singular::RankDeficient);
        }
        // The rows: this stage's equalities, then the next stage's constraints through the
        // dynamics, H (A dx + B du + b) + h.
        let eq = &self.eq[k];
        for i in 0..ne {
            let row = fa.el.row_mut(i);
            row[..NU].copy_from_slice(eq.gu[i].as_slice());
            row[NU..].copy_from_slice(eq.gx[i].as_slice());
        }
        for i in 0..mp {
            let h = &next.row(next.rank + i)[NU..];
            let hv = SVector::<f64, NX>::from_column_slice(h);
            let hb = B.tr_mul(&hv);
            let ha = A.tr_mul(&hv);
            let row = fa.el.row_mut(ne + i);
            row[..NU].copy_from_slice(hb.as_slice());
            row[NU..].copy_from_slice(ha.as_slice());
        }
        let rank = fa.el.run(ne + mp, NU);
        self.approximate |= fa.el.dropped > 0.0;
        check_rows(&fa.el, NX)?;
        // du = Z f + Tx dx + t: the pivot controls follow from the others and dx.
        let mut free = [true; NU];
        for i in 0..rank {
            free[fa.el.pivots[i]] = false;
        }
        fa.Z = SMatrix::zeros();
        fa.Tx = SMatrix::zeros();
        for j in (0..NU).filter(|&j| free[j]) {
            fa.Z[(j, j)] = 1.0;
            for i in 0..rank {
                fa.Z[(fa.el.pivots[i], j)] = -fa.el.row(i)[j];
            }
        }
        for i in 0..rank {
            let row = fa.el.row(i);
            for c in 0..NX {
                fa.Tx[(fa.el.pivots[i], c)] = -row[NU + c];
            }
        }
        let RZ = Ru * fa.Z;
        let mut Rf = fa.Z.tr_mul(&RZ);
        for j in (0..NU).filter(|&j| !free[j]) {
            Rf[(j, j)] = 1.0;
        }
        let W = Ru * fa.Tx + Sx;
        fa.Sf = fa.Z.tr_mul(&W);
        let Some(ch) = Cholesky::new(Rf) else {
            return Err(Singular::Indefinite);
        };
        fa.L = ch.l();
        fa.K = ch.solve(&fa.Sf);
        let TS = fa.Tx.tr_mul(&Sx);
        let P = Qx + fa.Tx.tr_mul(&(Ru * fa.Tx)) + TS + TS.transpose() - fa.Sf.tr_mul(&fa.K);
        self.P[k] = 0.5 * (P + P.transpose());
        Ok(())
    }

    /// The free components of `x_0` against the constraints left at stage 0.
    fn factor_x0(&mut self) -> Result<(), Singular> {
        let mp = self.pending(0);
        let el0 = &self.f[0].el;
        let free = self.free0;
        let nfree = free.iter().filter(|&&f| f).count();
        if mp > 0 && nfree == 0 {
            return Err(Singular::RankDeficient);
        }
        // Rows: the constraints on x_0, the free columns first (as u), the fixed as x.
        for i in 0..mp {
            let h = &el0.row(el0.rank + i)[NU..];
            let row = self.x0.row_mut(i);
            for c in 0..NX {
                row[c] = if free[c] { h[c] } else { 0.0 };
                row[NX + c] = if free[c] { 0.0 } else { h[c] };
            }
        }
        let rank = self.x0.run(mp, NX);
        self.approximate |= self.x0.dropped > 0.0;
        if rank < mp {
            return Err(Singular::RankDeficient);
        }
        let mut var = free;
        for i in 0..rank {
            var[self.x0.pivots[i]] = false;
        }
        self.Z0 = SMatrix::zeros();
        self.T0 = SMatrix::zeros();
        for j in (0..NX).filter(|&j| var[j]) {
            self.Z0[(j, j)] = 1.0;
            for i in 0..rank {
                self.Z0[(self.x0.pivots[i], j)] = -self.x0.row(i)[j];
            }
        }
        for c in (0..NX).filter(|&c| !free[c]) {
            self.T0[(c, c)] = 1.0;
        }
        for i in 0..rank {
            let row = self.x0.row(i);
            for c in 0..NX {
                self.T0[(self.x0.pivots[i], c)] = -row[NX + c];
            }
        }
        if nfree == 0 {
            return Ok(());
        }
        let mut Rf = self.Z0.tr_mul(&(self.P[0] * self.Z0));
        for j in (0..NX).filter(|&j| !var[j]) {
            Rf[(j, j)] = 1.0;
        }
        let Some(ch) = Cholesky::new(Rf) else {
            return Err(Singular::Indefinite);
        };
        self.L0 = ch.l();
        Ok(())
    }

    /// Solves the factorised system for the vectors `q`, `r`, `b`, `d0` and the equality
    /// residuals `eq[k].e` into [`out`](Self::out), refined against the exact system when the
    /// factorisation neglected small terms. Returns `false` if the solution is not finite.
    pub fn solve(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> bool {
        if !self.solve_once(A, B) {
            return false;
        }
        if !self.approximate {
            return true;
        }
        self.save_rhs();
        let mut last = f64::INFINITY;
        for _ in 0..MAX_REFINE {
            let res = self.residual(A, B);
            if res >= last || res.is_nan() || res <= 1e-14 {
                break;
            }
            last = res;
            copy_step(&self.out, &mut self.acc);
            if !self.solve_once(A, B) {
                return false;
            }
            add_step(&self.acc, &mut self.out);
        }
        self.restore_rhs();
        true
    }

    fn save_rhs(&mut self) {
        let s = &mut self.rhs0;
        s.q.copy_from_slice(&self.q);
        s.r.copy_from_slice(&self.r);
        s.b.copy_from_slice(&self.b);
        for (k, e) in s.e.iter_mut().enumerate() {
            e[..self.eq[k].len()].copy_from_slice(&self.eq[k].e);
        }
        s.d0 = self.d0;
    }

    fn restore_rhs(&mut self) {
        let s = &self.rhs0;
        self.q.copy_from_slice(&s.q);
        self.r.copy_from_slice(&s.r);
        self.b.copy_from_slice(&s.b);
        for (k, e) in s.e.iter().enumerate() {
            let m = self.eq[k].len();
            self.eq[k].e.copy_from_slice(&e[..m]);
        }
        self.d0 = s.d0;
    }

    /// The residual of `out` in the exact system with the saved right-hand side, written as
    /// the right-hand side of the correction; returns its largest entry relative to the
    /// solution's size.
    fn residual(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> f64 {
        let n = self.n;
        let (out, s) = (&self.out, &self.rhs0);
        let mut big = 0.0_f64;
        let mut scale = 1.0_f64;
        for k in 0..=n {
            let (gx, gu) = (&self.eq[k].gx, &self.eq[k].gu);
            let y = &out.y[k];
            let mut rx = self.Q[k] * out.dx[k] + s.q[k] - out.lam[k];
            if k < n {
                rx += self.S[k].tr_mul(&out.du[k]) + A[k].tr_mul(&out.lam[k + 1]);
                let mut ru = self.R[k] * out.du[k]
                    + self.S[k] * out.dx[k]
                    + s.r[k]
                    + B[k].tr_mul(&out.lam[k + 1]);
                for (i, g) in gu.iter().enumerate() {
                    ru += g * y[i];
                }
                let rb = A[k] * out.dx[k] + B[k] * out.du[k] + s.b[k] - out.dx[k + 1];
                big = big.max(ru.amax()).max(rb.amax());
                self.r[k] = ru;
                self.b[k] = rb;
                scale = scale.max(out.du[k].amax());
            }
            for (i, g) in gx.iter().enumerate() {
                rx += g * y[i];
            }
            if k == 0 {
                // The fixed components of x_0 have no stationarity condition.
                for i in (0..NX).filter(|&i| !self.free0[i]) {
                    rx[i] = 0.0;
                }
            }
            big = big.max(rx.amax());
            for i in 0..self.eq[k].len() {
                let eq = &self.eq[k];
                let mut v = eq.gx[i].dot(&out.dx[k]) + s.e[k][i];
                if k < n {
                    v += eq.gu[i].dot(&out.du[k]);
                }
                big = big.max(v.abs());
                self.eq[k].e[i] = v;
            }
            self.q[k] = rx;
            scale = scale.max(out.dx[k].amax()).max(out.lam[k].amax());
        }
        for i in (0..NX).filter(|&i| !self.free0[i]) {
            let v = out.dx[0][i] - s.d0[i];
            big = big.max(v.abs());
            self.d0[i] = -v;
        }
        big / scale
    }

    /// One solve with the factorisation as it is.
    fn solve_once(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> bool {
        let n = self.n;
        self.p[n] = self.q[n];
        let mp = self.pending(n);
        let (h, e) = (&mut self.h[n], &self.eq[n].e);
        h[..mp].copy_from_slice(&e[..mp]);
        for k in (0..n).rev() {
            self.solve_back(k, &A[k], &B[k]);
        }
        self.solve_x0();
        for k in 0..n {
            self.solve_forward(k, &A[k], &B[k]);
        }
        // The rows of stage N are the constraints it handed on, untransformed.
        let y = &mut self.out.y[n];
        y[..mp].copy_from_slice(&self.eta[n][..mp]);
        let out = &self.out;
        out.dx.iter().all(|v| finite(v.as_slice()))
            && out.du.iter().all(|v| finite(v.as_slice()))
            && out.lam.iter().all(|v| finite(v.as_slice()))
            && out.y.iter().all(|v| finite(v))
    }

    fn solve_back(&mut self, k: usize, A: &SMatrix<f64, NX, NX>, B: &SMatrix<f64, NX, NU>) {
        let Pb = self.P[k + 1] * self.b[k] + self.p[k + 1];
        let ru = self.r[k] + B.tr_mul(&Pb);
        let qx = self.q[k] + A.tr_mul(&Pb);
        self.ru[k] = ru;
        let fa = &self.f[k];
        if !fa.general {
            let kk = solve_chol(&fa.L, &ru);
            self.p[k] = qx - fa.Sx.tr_mul(&kk);
            self.k[k] = kk;
            return;
        }
        let (ne, rows, rank) = (fa.ne, fa.el.rows, fa.el.rank);
        let next = &self.f[k + 1].el;
        let e = &self.eq[k].e;
        self.rhs[..ne].copy_from_slice(&e[..ne]);
        for i in 0..rows - ne {
            let hrow = &next.row(next.rank + i)[NU..];
            let hb: f64 = hrow.iter().zip(self.b[k].iter()).map(|(a, b)| a * b).sum();
            self.rhs[ne + i] = hb + self.h[k + 1][i];
        }
        fa.el.apply(&self.rhs[..rows], &mut self.tr[..rows]);
        let mut t = SVector::<f64, NU>::zeros();
        for i in 0..rank {
            t[fa.el.pivots[i]] = -self.tr[i];
        }
        let w = fa.Ru * t + ru;
        let rf = fa.Z.tr_mul(&w);
        let kf = solve_chol(&fa.L, &rf);
        self.p[k] = qx + fa.Tx.tr_mul(&w) + fa.Sx.tr_mul(&t) - fa.Sf.tr_mul(&kf);
        self.t[k] = t;
        self.k[k] = kf;
        let h = &mut self.h[k];
        h[..rows - rank].copy_from_slice(&self.tr[rank..rows]);
    }

    fn solve_x0(&mut self) {
        let mp = self.pending(0);
        let free = self.free0;
        let rank = self.x0.rank;
        // x_0 = Z0 f + t0: the fixed components' steps, the pivots from the constraints.
        self.x0.apply(&self.h[0][..mp], &mut self.tr[..mp]);
        let mut t0 = self.T0 * self.d0;
        for i in 0..rank {
            t0[self.x0.pivots[i]] -= self.tr[i];
        }
        let dx0 = if free.iter().any(|&f| f) {
            let g = self.Z0.tr_mul(&(self.P[0] * t0 + self.p[0]));
            let f = solve_chol(&self.L0, &g);
            self.Z0 * (-f) + t0
        } else {
            t0
        };
        self.out.dx[0] = dx0;
        let rho = self.P[0] * dx0 + self.p[0];
        for i in 0..rank {
            self.rhs[i] = -rho[self.x0.pivots[i]];
        }
        let (rhs, eta) = (&self.rhs, &mut self.eta[0]);
        self.x0.apply_transpose(&rhs[..rank], &mut eta[..rank]);
    }

    fn solve_forward(&mut self, k: usize, A: &SMatrix<f64, NX, NX>, B: &SMatrix<f64, NX, NU>) {
        let dx = self.out.dx[k];
        let fa = &self.f[k];
        let du = if fa.general {
            let f = -(fa.K * dx + self.k[k]);
            fa.Z * f + fa.Tx * dx + self.t[k]
        } else {
            -(fa.K * dx + self.k[k])
        };
        let dx1 = A * dx + B * du + self.b[k];
        self.out.du[k] = du;
        self.out.dx[k + 1] = dx1;
        let mut lam = self.P[k + 1] * dx1 + self.p[k + 1];
        if fa.general {
            let (ne, rows, rank) = (fa.ne, fa.el.rows, fa.el.rank);
            let rho = fa.Ru * du + fa.Sx * dx + self.ru[k];
            for i in 0..rank {
                self.rhs[i] = -rho[fa.el.pivots[i]];
            }
            self.rhs[rank..rows].copy_from_slice(&self.eta[k][..rows - rank]);
            fa.el
                .apply_transpose(&self.rhs[..rows], &mut self.tr[..rows]);
            self.out.y[k][..ne].copy_from_slice(&self.tr[..ne]);
            let next = &self.f[k + 1].el;
            let eta = &mut self.eta[k + 1];
            for i in 0..rows - ne {
                let v = self.tr[ne + i];
                eta[i] = v;
                let hrow = &next.row(next.rank + i)[NU..];
                for c in 0..NX {
                    lam[c] += v * hrow[c];
                }
            }
        }
        self.out.lam[k + 1] = lam;
    }
}

fn copy_step<const NX: usize, const NU: usize>(from: &Step<NX, NU>, to: &mut Step<NX, NU>) {
    to.dx.copy_from_slice(&from.dx);
    to.du.copy_from_slice(&from.du);
    to.lam.copy_from_slice(&from.lam);
    for (t, f) in to.y.iter_mut().zip(&from.y) {
        t.copy_from_slice(f);
    }
}

/// `to += from`.
fn add_step<const NX: usize, const NU: usize>(from: &Step<NX, NU>, to: &mut Step<NX, NU>) {
    for (t, f) in to.dx.iter_mut().zip(&from.dx) {
        *t += f;
    }
    for (t, f) in to.du.iter_mut().zip(&from.du) {
        *t += f;
    }
    for (t, f) in to.lam.iter_mut().zip(&from.lam) {
        *t += f;
    }
    for (t, f) in to.y.iter_mut().zip(&from.y) {
        for (a, b) in t.iter_mut().zip(f) {
            *a += b;
        }
    }
}

/// `L L' x = b` for the lower Cholesky factor `L`.
fn solve_chol<const M: usize>(L: &SMatrix<f64, M, M>, b: &SVector<f64, M>) -> SVector<f64, M> {
    let mut x = *b;
    for i in 0..M {
        let mut v = x[i];
        for j in 0..i {
            v -= L[(i, j)] * x[j];
        }
        x[i] = v / L[(i, i)];
    }
    for i in (0..M).rev() {
        let mut v = x[i];
        for j in i + 1..M {
            v -= L[(j, i)] * x[j];
        }
        x[i] = v / L[(i, i)];
    }
    x
}

/// Checks the rows an elimination left on `x` alone: each must still constrain `x` (a zero
/// row is a dependent equality), and there can be at most `NX` of them.
fn check_rows(el: &Elimination, nx: usize) -> Result<(), Singular> {
    let rest = el.rows - el.rank;
    if rest > nx {
        return Err(Singular::RankDeficient);
    }
    let scale = (0..el.rows)
        .flat_map(|i| el.row(i).iter())
        .fold(1.0_f64, |a, v| a.max(v.abs()));
    for i in el.rank..el.rows {
        let big = el.row(i).iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if big <= PIVOT_TOL * scale {
            return Err(Singular::RankDeficient);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const NX: usize = 3;
    const NU: usize = 2;

    fn spd<const M: usize>(rng: &mut StdRng) -> SMatrix<f64, M, M> {
        let a = SMatrix::<f64, M, M>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        a * a.transpose() + SMatrix::identity() * 0.5
    }

    /// The recursion against a dense solve of the same KKT system: random stage blocks,
    /// equality rows at some stages (some that the stage's controls cannot meet, so that they
    /// are handed back), terminal rows on all of x_N, and x_0 partly free.
    #[test]
    fn the_recursion_solves_the_kkt_system_with_stage_equalities() {
        for seed in 0..40 {
            let mut rng = StdRng::seed_from_u64(seed);
            let n = 6;
            let mut ne = vec![0; n + 1];
            ne[2] = 1;
            ne[4] = 2;
            ne[n] = NX;
            let mut ric = Riccati::<NX, NU>::new(n, &ne);
            ric.free0 = [seed % 2 == 0, seed % 3 == 0, false];
            ric.d0 = SVector::from_fn(|i, _| {
                if ric.free0[i] {
                    0.0
                } else {
                    rng.gen_range(-1.0..1.0)
                }
            });
            let mut A = vec![SMatrix::<f64, NX, NX>::zeros(); n];
            let mut B = vec![SMatrix::<f64, NX, NU>::zeros(); n];
            for k in 0..n {
                A[k] = SMatrix::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                B[k] = SMatrix::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                if seed % 4 == 1 && k == n - 1 {
                    B[k].column_mut(1).fill(0.0); // the last control reaches less
                }
                if seed % 4 == 2 && k == n - 1 {
                    // Nearly so: below the pivot tolerance, which the refinement makes up for.
                    B[k].column_mut(1).scale_mut(1e-7);
                }
                let H = spd::<{ NX + NU }>(&mut rng);
                ric.R[k] = H.fixed_view::<NU, NU>(0, 0).into();
                ric.S[k] = H.fixed_view::<NU, NX>(0, NU).into();
                ric.Q[k] = H.fixed_view::<NX, NX>(NU, NU).into();
                ric.q[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                ric.r[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                ric.b[k] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            }
            ric.Q[n] = spd::<NX>(&mut rng);
            ric.q[n] = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            for k in 0..=n {
                ric.eq[k].clear();
                for _ in 0..ne[k] {
                    // At stage 2 a row on the state only: the stage before must meet it.
                    let gu = if k == 2 || k == n {
                        SVector::zeros()
                    } else {
                        SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0))
                    };
                    let gx = SVector::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                    ric.eq[k].push(gu, gx, rng.gen_range(-1.0..1.0));
                }
            }
            ric.factor(&A, &B).expect("a well-posed system");
            assert!(ric.solve(&A, &B));

            // The dense KKT system in (x_0..x_N, u_0..u_{N-1}) and the multipliers of the
            // dynamics, the equality rows and the fixed components of x_0.
            let nv = (n + 1) * NX + n * NU;
            let xi = |k: usize| k * NX;
            let ui = |k: usize| (n + 1) * NX + k * NU;
            let neq: usize = ne.iter().sum();
            let nfix = ric.free0.iter().filter(|&&f| !f).count();
            let nc = n * NX + neq + nfix;
            let mut K = DMatrix::<f64>::zeros(nv + nc, nv + nc);
            let mut rhs = DVector::<f64>::zeros(nv + nc);
            for k in 0..=n {
                for i in 0..NX {
                    for j in 0..NX {
                        K[(xi(k) + i, xi(k) + j)] = ric.Q[k][(i, j)];
                    }
                    rhs[xi(k) + i] = -ric.q[k][i];
                }
                if k < n {
                    for i in 0..NU {
                        for j in 0..NU {
                            K[(ui(k) + i, ui(k) + j)] = ric.R[k][(i, j)];
                        }
                        for j in 0..NX {
                            K[(ui(k) + i, xi(k) + j)] = ric.S[k][(i, j)];
                            K[(xi(k) + j, ui(k) + i)] = ric.S[k][(i, j)];
                        }
                        rhs[ui(k) + i] = -ric.r[k][i];
                    }
                }
            }
            let mut c = nv;
            let put = |K: &mut DMatrix<f64>, row: &[(usize, f64)], c: usize| {
                for &(v, a) in row {
                    K[(c, v)] = a;
                    K[(v, c)] = a;
                }
            };
            let lam0 = c;
            for k in 0..n {
                for i in 0..NX {
                    // A dx + B du - dx' = -b, multiplier lam_{k+1} of (... - dx').
                    let mut row: Vec<(usize, f64)> =
                        (0..NX).map(|j| (xi(k) + j, A[k][(i, j)])).collect();
                    row.extend((0..NU).map(|j| (ui(k) + j, B[k][(i, j)])));
                    row.push((xi(k + 1) + i, -1.0));
                    put(&mut K, &row, c);
                    rhs[c] = -ric.b[k][i];
                    c += 1;
                }
            }
            let y0 = c;
            for k in 0..=n {
                for e in 0..ne[k] {
                    let mut row: Vec<(usize, f64)> =
                        (0..NX).map(|j| (xi(k) + j, ric.eq[k].gx[e][j])).collect();
                    if k < n {
                        row.extend((0..NU).map(|j| (ui(k) + j, ric.eq[k].gu[e][j])));
                    }
                    put(&mut K, &row, c);
                    rhs[c] = -ric.eq[k].e[e];
                    c += 1;
                }
            }
            for i in (0..NX).filter(|&i| !ric.free0[i]) {
                put(&mut K, &[(xi(0) + i, 1.0)], c);
                rhs[c] = ric.d0[i];
                c += 1;
            }
            let z = K.lu().solve(&rhs).expect("a regular KKT matrix");
            let out = &ric.out;
            let tol = 1e-8 * z.amax().max(1.0);
            for k in 0..=n {
                for i in 0..NX {
                    assert!(
                        (out.dx[k][i] - z[xi(k) + i]).abs() < tol,
                        "seed {seed}: dx[{k}][{i}]"
                    );
                }
                if k < n {
                    for i in 0..NU {
                        assert!(
                            (out.du[k][i] - z[ui(k) + i]).abs() < tol,
                            "seed {seed}: du[{k}][{i}]"
                        );
                    }
                    for i in 0..NX {
                        let want = z[lam0 + k * NX + i];
                        assert!(
                            (out.lam[k + 1][i] - want).abs() < tol,
                            "seed {seed}: lam[{}][{i}]",
                            k + 1
                        );
                    }
                }
            }
            let mut e = y0;
            for k in 0..=n {
                for i in 0..ne[k] {
                    assert!(
                        (out.y[k][i] - z[e]).abs() < tol,
                        "seed {seed}: y[{k}][{i}]: {} vs {}",
                        out.y[k][i],
                        z[e]
                    );
                    e += 1;
                }
            }
        }
    }
}
