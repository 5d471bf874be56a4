//! The exact Lagrangian Hessian (`HessianApprox::Exact`), taken once the QP's active set has
//! settled, with `rho c c'` on every active row `c` so that the condensed Hessian is positive
//! definite while the step of that active set stays the same.
#![allow(non_snake_case)]

use super::Solver;
use super::linearize::finite;
use crate::error::Error;
use crate::problem::Problem;
use nalgebra::SMatrix;

/// Largest weight of the active rows' `c c'` in the exact Hessian.
pub(super) const RHO_MAX: f64 = 1e12;

/// State and scratch of the exact Hessian.
pub(super) struct ExactHessian<const NX: usize, const NU: usize> {
    /// Whether this solve has switched to the exact Hessian.
    pub on: bool,
    /// Weight of the active rows' `c c'` added to the exact Hessian.
    pub rho: f64,
    Lq: SMatrix<f64, NX, NX>,
    Ls: SMatrix<f64, NU, NX>,
    Lr: SMatrix<f64, NU, NU>,
}

impl<const NX: usize, const NU: usize> ExactHessian<NX, NU> {
    pub fn new() -> Self {
        Self {
            on: false,
            rho: 1.0,
            Lq: SMatrix::zeros(),
            Ls: SMatrix::zeros(),
            Lr: SMatrix::zeros(),
        }
    }
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// The exact Lagrangian Hessian at the current point, with the multipliers of the last KKT
    /// evaluation (`lam`) and of the point (`mu`), plus `rho c c'` for every active row.
    pub(super) fn exact_hessian(&mut self) -> Result<(), Error> {
        let n = P::N;
        let rho = self.exact.rho;
        let pt = &self.pt;
        let lin = &mut self.lin;
        for k in 0..n {
            self.exact.Lq.fill(0.0);
            self.exact.Ls.fill(0.0);
            self.exact.Lr.fill(0.0);
            P::stage_lagrangian_hess_at(
                k,
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &self.lam[k + 1],
                &pt.mu[k],
                &mut self.exact.Lq,
                &mut self.exact.Ls,
                &mut self.exact.Lr,
            );
            for r in 0..NC {
                if pt.mu[k][r] != 0.0 && !self.layout.control_bound.contains(&Some(r)) {
                    let (cx, cu) = (lin.Cx[k].row(r), lin.Cu[k].row(r));
                    self.exact.Lq += rho * cx.transpose() * cx;
                    self.exact.Ls += rho * cu.transpose() * cx;
                    self.exact.Lr += rho * cu.transpose() * cu;
                }
            }
            lin.Q[k] = (self.exact.Lq + self.exact.Lq.transpose()) * 0.5;
            lin.S[k] = self.exact.Ls;
            lin.R[k] = (self.exact.Lr + self.exact.Lr.transpose()) * 0.5;
            if !(finite(lin.Q[k].as_slice())
                & finite(lin.S[k].as_slice())
                & finite(lin.R[k].as_slice()))
            {
                return Err(Error::ModelNonFinite {
                    what: "Lagrangian Hessian",
                    stage: k,
                });
            }
        }
        self.exact.Lq.fill(0.0);
        P::terminal_lagrangian_hess(&pt.x[n], &pt.p[n], &pt.mu[n], &pt.mu_t, &mut self.exact.Lq);
        for r in 0..NC {
            if pt.mu[n][r] != 0.0 {
                let cx = lin.Cx[n].row(r);
                self.exact.Lq += rho * cx.transpose() * cx;
            }
        }
        for r in 0..NT {
            if pt.mu_t[r] != 0.0 {
                let ct = lin.Ct.row(r);
                self.exact.Lq += rho * ct.transpose() * ct;
            }
        }
        lin.Q[n] = (self.exact.Lq + self.exact.Lq.transpose()) * 0.5;
        // The next linearisation recomputes the Gauss-Newton blocks.
        self.cost_hess.ready = false;
        self.session.prepared = false;
        if !finite(lin.Q[n].as_slice()) {
            return Err(Error::ModelNonFinite {
                what: "terminal Lagrangian Hessian",
                stage: n,
            });
        }
        Ok(())
    }
}
