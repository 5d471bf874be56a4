//! The cost Hessian of the QP: exact, convexified where it is not (the Gauss-Newton treatment
//! of dynamics and constraints), and the structural sparsity the condensing exploits.
#![allow(non_snake_case)]

use super::Solver;
use crate::condense::Patterns;
use crate::error::Error;
use crate::options::{HessianApprox, SqpOptions};
use crate::pattern::Pattern;
use crate::problem::Problem;
use nalgebra::{SMatrix, SVector};

/// Raw Hessian blocks: generated code writes only structural nonzeros, so these stay zero
/// elsewhere; the regularised copies live in the linearisation.
pub(super) struct CostHessian<const NX: usize, const NU: usize> {
    Q: SMatrix<f64, NX, NX>,
    S: SMatrix<f64, NU, NX>,
    R: SMatrix<f64, NU, NU>,
    QN: SMatrix<f64, NX, NX>,
    /// Whether the linearisation holds the (constant) cost Hessian already.
    pub ready: bool,
}

impl<const NX: usize, const NU: usize> CostHessian<NX, NU> {
    pub fn new() -> Self {
        Self {
            Q: SMatrix::zeros(),
            S: SMatrix::zeros(),
            R: SMatrix::zeros(),
            QN: SMatrix::zeros(),
            ready: false,
        }
    }
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// Structural sparsity of the stage data: generated for the model, and read off the
    /// (regularised) constant cost Hessian when it is constant.
    pub(super) fn patterns(options: &SqpOptions) -> Patterns {
        let (Q, S, R, QN) = if !P::CONSTANT_COST_HESSIAN {
            // The convexification may add to the diagonals.
            (
                Pattern::from_rows(&P::Q_PATTERN).union(&Pattern::identity(NX)),
                Pattern::from_rows(&P::S_PATTERN),
                Pattern::from_rows(&P::R_PATTERN).union(&Pattern::identity(NU)),
                Pattern::from_rows(&P::QN_PATTERN).union(&Pattern::identity(NX)),
            )
        } else {
            let (x, u, p) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
            let (mut Q, mut S, mut R, mut QN) = (
                SMatrix::zeros(),
                SMatrix::zeros(),
                SMatrix::zeros(),
                SMatrix::zeros(),
            );
            P::stage_cost_hess(&x, &u, &p, &mut Q, &mut S, &mut R);
            P::terminal_cost_hess(&x, &p, &mut QN);
            let reg = options.regularization.max(1e-300);
            let stage = convexify(&Q, &S, &R, reg);
            let terminal = convexify(
                &QN,
                &SMatrix::<f64, NU, NX>::zeros(),
                &SMatrix::<f64, NU, NU>::identity(),
                reg,
            );
            match (stage, terminal) {
                (Some((Q, S, R)), Some((QN, _, _))) => (
                    Pattern::from_values(NX, NX, Q.as_slice()),
                    Pattern::from_values(NU, NX, S.as_slice()),
                    Pattern::from_values(NU, NU, R.as_slice()),
                    Pattern::from_values(NX, NX, QN.as_slice()),
                ),
                _ => (
                    Pattern::full(NX, NX),
                    Pattern::full(NU, NX),
                    Pattern::full(NU, NU),
                    Pattern::full(NX, NX),
                ),
            }
        };
        let Cx = Pattern::from_rows(&P::CX_PATTERN);
        let (Q, S, R, QN) = if options.hessian == HessianApprox::Exact {
            // The exact Lagrangian Hessian, and the active rows' c c' on top.
            let Cu = Pattern::from_rows(&P::CU_PATTERN);
            let (Ct, Ut) = (Cx.transpose(), Cu.transpose());
            let terminal = if NT > 0 {
                Pattern::full(NX, NX)
            } else {
                Pattern::from_rows(&P::QN_PATTERN)
            };
            (
                Q.union(&Pattern::from_rows(&P::Q_PATTERN))
                    .union(&Ct.times(&Cx)),
                S.union(&Pattern::from_rows(&P::S_PATTERN))
                    .union(&Ut.times(&Cx)),
                R.union(&Pattern::from_rows(&P::R_PATTERN))
                    .union(&Ut.times(&Cu)),
                QN.union(&terminal).union(&Ct.times(&Cx)),
            )
        } else {
            (Q, S, R, QN)
        };
        Patterns {
            A: Pattern::from_rows(&P::A_PATTERN),
            B: Pattern::from_rows(&P::B_PATTERN),
            Q,
            S,
            R,
            QN,
            Cx,
        }
    }

    /// Exact cost Hessian, regularised where it is not convex.
    pub(super) fn hessian(&mut self) -> Result<(), Error> {
        let n = P::N;
        if P::CONSTANT_COST_HESSIAN && self.cost_hess.ready {
            return Ok(());
        }
        let reg = self.options.regularization;
        for k in 0..n {
            if P::CONSTANT_COST_HESSIAN && k > 0 {
                self.lin.Q[k] = self.lin.Q[0];
                self.lin.S[k] = self.lin.S[0];
                self.lin.R[k] = self.lin.R[0];
                continue;
            }
            let pt = &self.pt;
            P::stage_cost_hess(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut self.cost_hess.Q,
                &mut self.cost_hess.S,
                &mut self.cost_hess.R,
            );
            let (Q, S, R) = convexify(&self.cost_hess.Q, &self.cost_hess.S, &self.cost_hess.R, reg)
                .ok_or(Error::ModelNonFinite {
                    what: "stage cost Hessian",
                    stage: k,
                })?;
            self.lin.Q[k] = Q;
            self.lin.S[k] = S;
            self.lin.R[k] = R;
        }
        let pt = &self.pt;
        P::terminal_cost_hess(&pt.x[n], &pt.p[n], &mut self.cost_hess.QN);
        let zs = SMatrix::<f64, NU, NX>::zeros();
        let big = SMatrix::<f64, NU, NU>::identity();
        let (Q, _, _) =
            convexify(&self.cost_hess.QN, &zs, &big, reg).ok_or(Error::ModelNonFinite {
                what: "terminal cost Hessian",
                stage: n,
            })?;
        self.lin.Q[n] = Q;
        self.cost_hess.ready = true;
        Ok(())
    }
}

/// The stage Hessian `[Q S'; S R]` made convex by the smallest multiple of the identity (found
/// by trial Cholesky factorisations, growing tenfold) that makes `R >= reg I` and the Schur
/// complement `Q - S' R^-1 S` positive semidefinite; a convex Hessian is left untouched. `None`
/// if the Hessian is not finite.
fn convexify<const NX: usize, const NU: usize>(
    Q: &SMatrix<f64, NX, NX>,
    S: &SMatrix<f64, NU, NX>,
    R: &SMatrix<f64, NU, NU>,
    reg: f64,
) -> Option<(
    SMatrix<f64, NX, NX>,
    SMatrix<f64, NU, NX>,
    SMatrix<f64, NU, NU>,
)> {
    if !(Q
        .iter()
        .chain(S.iter())
        .chain(R.iter())
        .all(|v| v.is_finite()))
    {
        return None;
    }
    let mut Q = (Q + Q.transpose()) * 0.5;
    let mut R = (R + R.transpose()) * 0.5;
    let scale = 1.0 + R.amax() + Q.amax() + S.amax();
    let mut tau = 0.0;
    let chol = loop {
        let shifted = R - SMatrix::<f64, NU, NU>::identity() * (reg - tau);
        if shifted.cholesky().is_some() {
            R += SMatrix::<f64, NU, NU>::identity() * tau;
            break R.cholesky()?;
        }
        tau = if tau == 0.0 {
            reg.max(1e-10 * scale)
        } else {
            tau * 10.0
        };
        if tau > 1e12 * scale {
            return None;
        }
    };
    let schur = Q - S.transpose() * chol.solve(S);
    let mut tau = 0.0;
    loop {
        let shifted = schur + SMatrix::<f64, NX, NX>::identity() * (reg + tau);
        if shifted.cholesky().is_some() {
            Q += SMatrix::<f64, NX, NX>::identity() * tau;
            return Some((Q, *S, R));
        }
        tau = if tau == 0.0 {
            reg.max(1e-10 * scale)
        } else {
            tau * 10.0
        };
        if tau > 1e12 * scale {
            return None;
        }
    }
}
