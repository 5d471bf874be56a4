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

mod convexify;

pub(crate) use convexify::Clipper;

/// Raw Hessian blocks: generated code writes only structural nonzeros, so these stay zero
/// elsewhere; the regularised copies live in the linearisation.
pub(super) struct CostHessian<const NX: usize, const NU: usize> {
    Q: SMatrix<f64, NX, NX>,
    S: SMatrix<f64, NU, NX>,
    R: SMatrix<f64, NU, NU>,
    QN: SMatrix<f64, NX, NX>,
    /// Eigenvalue clipping of the stage blocks and of the terminal block.
    stage: Clipper<NX, NU>,
    terminal: Clipper<NX, NU>,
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
            stage: Clipper::new(),
            terminal: Clipper::new(),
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
            // The clipping may fill each group of coupled variables and its diagonal.
            let (Q, S, R) = convexify::closure(&P::Q_PATTERN, &P::S_PATTERN, &P::R_PATTERN);
            let (QN, _, _) =
                convexify::closure(&P::QN_PATTERN, &[[false; NX]; NU], &[[true; NU]; NU]);
            (Q, S, R, QN)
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
            let stage = Clipper::<NX, NU>::new().convexify(
                (&P::Q_PATTERN, &P::S_PATTERN, &P::R_PATTERN),
                &mut Q,
                &mut S,
                &mut R,
                reg,
            );
            let terminal = Clipper::<NX, NU>::new().convexify(
                (&P::QN_PATTERN, &[[false; NX]; NU], &[[true; NU]; NU]),
                &mut QN,
                &mut SMatrix::<f64, NU, NX>::zeros(),
                &mut SMatrix::<f64, NU, NU>::identity(),
                reg,
            );
            match (stage, terminal) {
                (true, true) => (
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
            let h = &mut self.cost_hess;
            P::stage_cost_hess_at(
                k, &pt.x[k], &pt.u[k], &pt.p[k], &mut h.Q, &mut h.S, &mut h.R,
            );
            let patterns = (&P::Q_PATTERN, &P::S_PATTERN, &P::R_PATTERN);
            if !h
                .stage
                .convexify(patterns, &mut h.Q, &mut h.S, &mut h.R, reg)
            {
                return Err(Error::ModelNonFinite {
                    what: "stage cost Hessian",
                    stage: k,
                });
            }
            self.lin.Q[k] = h.Q;
            self.lin.S[k] = h.S;
            self.lin.R[k] = h.R;
        }
        let pt = &self.pt;
        let h = &mut self.cost_hess;
        P::terminal_cost_hess(&pt.x[n], &pt.p[n], &mut h.QN);
        let mut zs = SMatrix::<f64, NU, NX>::zeros();
        let mut big = SMatrix::<f64, NU, NU>::identity();
        let patterns = (&P::QN_PATTERN, &[[false; NX]; NU], &[[true; NU]; NU]);
        if !h
            .terminal
            .convexify(patterns, &mut h.QN, &mut zs, &mut big, reg)
        {
            return Err(Error::ModelNonFinite {
                what: "terminal cost Hessian",
                stage: n,
            });
        }
        self.lin.Q[n] = h.QN;
        self.cost_hess.ready = true;
        Ok(())
    }
}
