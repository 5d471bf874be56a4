//! The seam between the SQP and its QP solvers.
//!
//! The SQP hands every backend one description of its QP, stage by stage ([`StageQp`]): at
//! stage `k` the cost blocks `Q_k, S_k, R_k, q_k, r_k`, the dynamics `A_k, B_k` with the defect
//! `c_k`, the constraint rows `C_k dx_k + D_k du_k` (`Cx`, `Cu`) with their bounds, and the
//! simple bounds of the controls, all read in place from the linearisation, never copied into a
//! matrix of the whole horizon:
//!
//! ```text
//! minimise    sum_k 1/2 [dx_k; du_k]' [Q_k S_k'; S_k R_k] [dx_k; du_k] + q_k'dx_k + r_k'du_k
//! subject to  dx_0 given,  dx_{k+1} = A_k dx_k + B_k du_k + c_k
//!             lo_k - g_k <= C_k dx_k + D_k du_k <= hi_k - g_k
//!             lo_k - u_k <= du_k <= hi_k - u_k       (the rows that are simple control bounds)
//!             lo_N - g_N <= Ct dx_N <= hi_N - g_N
//! ```
//!
//! A backend writes the step and the QP's multipliers into a [`Step`]. Adding one is a file
//! with an implementation of [`Backend`] and an arm in [`new_backend`].
#![allow(non_snake_case)]

mod condensed;
mod elastic;
mod riccati;
mod screening;
mod sides;
mod slacks;
mod sparse;

pub(crate) use condensed::Condensed;
pub(crate) use riccati::Structured;
pub(crate) use sparse::Sparse;

use crate::condense::{Patterns, gemv};
use crate::options::{QpBackend, SqpOptions};
use crate::qp::QpError;
use crate::stage::{Layout, Linearization};
use nalgebra::SVector;

/// The QP of one SQP iteration, stage by stage: views into the linearisation.
pub(crate) struct StageQp<'a, const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    /// Per stage: `Q, S, R, q, r, A, B`, the defect `c`, the rows `g, Cx, Cu, lo, hi`; the
    /// terminal rows `gt, Ct, lot, hit`.
    pub lin: &'a Linearization<NX, NU, NC, NT>,
    /// Which path rows are general QP rows at which stage, and which are control bounds.
    pub layout: &'a Layout,
    /// The controls at the linearisation point (the control bounds are relative to them).
    pub u: &'a [SVector<f64, NU>],
    /// The initial state step: zero in full SQP, `x_0 - x_lin` in the real-time feedback.
    pub dx0: &'a SVector<f64, NX>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    StageQp<'_, NX, NU, NC, NT>
{
    /// Horizon length `N`.
    pub fn n(&self) -> usize {
        self.lin.A.len()
    }

    /// Bounds of the step of control `c` at stage `k` (infinite if it has none).
    pub fn control_bounds(&self, k: usize, c: usize) -> (f64, f64) {
        match self.layout.control_bound[c] {
            Some(r) => (
                self.lin.lo[k][r] - self.u[k][c],
                self.lin.hi[k][r] - self.u[k][c],
            ),
            None => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// Bounds of `C_k dx_k + D_k du_k` for path row `r` at stage `k`; at stage 0, where `dx_0`
    /// is `dx0` and no variable, of `D_0 du_0`.
    pub fn row_bounds(&self, k: usize, r: usize) -> (f64, f64) {
        let lin = self.lin;
        let mut shift = lin.g[k][r];
        if k == 0 {
            shift += (lin.Cx[0].row(r) * self.dx0)[0];
        }
        (lin.lo[k][r] - shift, lin.hi[k][r] - shift)
    }

    /// Whether general row `g` (global index) with the QP bounds `(l, h)` is a soft row of the
    /// QP: soft, with a finite side.
    pub fn is_soft(&self, g: usize, (l, h): (f64, f64)) -> bool {
        self.layout.soft[g] && (l.is_finite() || h.is_finite())
    }

    /// Bounds of `Ct dx_N` for terminal row `r`.
    pub fn terminal_bounds(&self, r: usize) -> (f64, f64) {
        let lin = self.lin;
        (lin.lot[r] - lin.gt[r], lin.hit[r] - lin.gt[r])
    }
}

/// A QP step in stage form and the QP's multipliers.
pub(crate) struct Step<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    pub dx: Vec<SVector<f64, NX>>,
    pub du: Vec<SVector<f64, NU>>,
    /// Multipliers of the path rows, control bounds included (signs of [`crate::qp`]).
    pub mu: Vec<SVector<f64, NC>>,
    /// Multipliers of the terminal rows.
    pub mu_t: SVector<f64, NT>,
    /// Slacks of the soft rows at the step (their linearised violations; zero for hard rows).
    pub s: Vec<SVector<f64, NC>>,
    pub st: SVector<f64, NT>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Step<NX, NU, NC, NT> {
    pub fn new(n: usize) -> Self {
        Self {
            dx: vec![SVector::zeros(); n + 1],
            du: vec![SVector::zeros(); n],
            mu: vec![SVector::zeros(); n + 1],
            mu_t: SVector::zeros(),
            s: vec![SVector::zeros(); n + 1],
            st: SVector::zeros(),
        }
    }

    /// The state steps from the control steps through the linearised dynamics.
    pub fn expand_states(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        let lin = qp.lin;
        self.dx[0] = *qp.dx0;
        for k in 0..qp.n() {
            let (done, rest) = self.dx.split_at_mut(k + 1);
            let next = rest[0].as_mut_slice();
            next.copy_from_slice(lin.c[k].as_slice());
            gemv::<NX>(next, lin.A[k].as_slice(), done[k].as_slice());
            gemv::<NX>(next, lin.B[k].as_slice(), self.du[k].as_slice());
        }
    }

    /// Whether every entry of the step and the multipliers is finite.
    pub fn is_finite(&self) -> bool {
        let ok = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
        self.dx.iter().all(|d| ok(d.as_slice()))
            && self.du.iter().all(|d| ok(d.as_slice()))
            && self.mu.iter().all(|m| ok(m.as_slice()))
            && ok(self.mu_t.as_slice())
    }

    /// Infinity norm of the primal step.
    pub fn norm(&self) -> f64 {
        let x = self.dx.iter().map(|d| d.amax()).fold(0.0, f64::max);
        self.du.iter().map(|d| d.amax()).fold(x, f64::max)
    }
}

/// A QP solver for the stage-wise QP.
pub(crate) trait Backend<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    /// Everything that does not depend on `dx0` (the real-time preparation); `qp.dx0` is not
    /// read. `solve` calls it itself when the data changed since. By default nothing: for a
    /// backend whose work all depends on `dx0` or on its own iterates.
    fn prepare(&mut self, _qp: &StageQp<'_, NX, NU, NC, NT>) {}

    /// Solves the QP (prepared for this data if `prepared`) into `step`. Returns the QP
    /// iterations.
    fn solve(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        prepared: bool,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError>;

    /// After `solve` found the QP infeasible: the elastic QP, which minimises the largest
    /// violation of the general rows (see [`elastic`]).
    fn solve_elastic(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError>;

    /// Moves the warm start one stage on, like the primal-dual point.
    fn shift(&mut self, layout: &Layout);

    /// Sizes of the diagonal blocks of the condensed Hessian.
    fn blocks(&self) -> &[usize];
}

/// The backend the options ask for.
pub(crate) fn new_backend<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
    n: usize,
    layout: &Layout,
    patterns: &Patterns,
    options: &SqpOptions,
) -> Box<dyn Backend<NX, NU, NC, NT>> {
    match options
        .qp
        .resolve_for(n, NX, NU, layout.m, options.hessian, layout.any_soft)
    {
        QpBackend::Riccati => Box::new(Structured::new(n, layout, patterns, options)),
        QpBackend::Clarabel => Box::new(Sparse::new(n, layout, Some(patterns), options)),
        QpBackend::Dense | QpBackend::Auto => {
            Box::new(Condensed::new(n, layout, patterns, options, false))
        }
    }
}
