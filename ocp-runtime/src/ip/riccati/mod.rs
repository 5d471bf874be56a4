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

mod solve;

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
mod tests;
