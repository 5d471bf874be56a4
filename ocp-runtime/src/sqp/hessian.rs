//! The Hessian of the Gauss-Newton QP: the exact cost Hessian, convexified where it is not,
//! plus the convex part of the rows' curvature weighted by their multipliers (the dynamics'
//! curvature left out), and the structural sparsity the condensing exploits.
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
    /// The rows' curvature: its blocks, its clipping at zero (per group of variables that
    /// share a row), and at which nodes the linearisation's blocks hold some of it.
    rows: RowCurvature<NX, NU>,
}

/// The rows' curvature `mu' g''` of one node and its convex part.
struct RowCurvature<const NX: usize, const NU: usize> {
    Q: SMatrix<f64, NX, NX>,
    S: SMatrix<f64, NU, NX>,
    R: SMatrix<f64, NU, NU>,
    /// Variables coupled by a row: the stage blocks' groups, and the last node's.
    pq: [[bool; NX]; NX],
    ps: [[bool; NX]; NU],
    pr: [[bool; NU]; NU],
    pn: [[bool; NX]; NX],
    /// The entries kept: those of `pq`, ..., `pn` within one group of variables that the
    /// dynamics and the cost couple. The convex part of the curvature is restricted to these
    /// blocks of its diagonal, which leaves it positive semidefinite and keeps the groups (one
    /// robot each, say) apart for the condensing.
    mq: [[bool; NX]; NX],
    ms: [[bool; NX]; NU],
    mr: [[bool; NU]; NU],
    mn: [[bool; NX]; NX],
    stage: Clipper<NX, NU>,
    terminal: Clipper<NX, NU>,
    /// Per node: whether the linearisation's Hessian blocks include a curvature term.
    added: Vec<bool>,
    /// Per path row: whether it is a control's simple bound (linear: its multiplier, often
    /// nonzero at every stage, brings no curvature).
    bound: Vec<bool>,
}

impl<const NX: usize, const NU: usize> RowCurvature<NX, NU> {
    /// Whether the blocks are positive and whether they are negative semidefinite by
    /// Gershgorin's discs: every diagonal entry beyond the sum of its row's off-diagonal
    /// magnitudes. This is enough for the rows of the field, a sum of squares or a distance
    /// (`2 mu [I -I; -I I]` and sums of them), which then need no eigenvalues.
    fn definite(&self) -> (bool, bool) {
        let (mut psd, mut nsd) = (true, true);
        for i in 0..NX + NU {
            let mut off = 0.0;
            let mut diag = 0.0;
            for j in 0..NX + NU {
                let v = match (i < NX, j < NX) {
                    (true, true) => self.Q[(i, j)],
                    (true, false) => self.S[(j - NX, i)],
                    (false, true) => self.S[(i - NX, j)],
                    (false, false) => self.R[(i - NX, j - NX)],
                };
                if i == j {
                    diag = v;
                } else {
                    off += f64::abs(v);
                }
            }
            psd &= diag >= off;
            nsd &= -diag >= off;
        }
        (psd, nsd)
    }

    /// The blocks restricted to the kept entries (of the last node's if `last`).
    fn restrict(&mut self, last: bool) {
        let mq = if last { &self.mn } else { &self.mq };
        for i in 0..NX {
            for j in 0..NX {
                if !mq[i][j] {
                    self.Q[(i, j)] = 0.0;
                }
            }
            for c in 0..NU {
                if !self.ms[c][i] {
                    self.S[(c, i)] = 0.0;
                }
            }
        }
        for a in 0..NU {
            for b in 0..NU {
                if !self.mr[a][b] {
                    self.R[(a, b)] = 0.0;
                }
            }
        }
    }

    /// For the rows' Jacobian patterns `cx` (`NC x NX`) and `cu`, with `terminal` rows on the
    /// state, and the QP's patterns `base` without the rows' curvature.
    fn new<const NC: usize>(
        n: usize,
        cx: &[[bool; NX]; NC],
        cu: &[[bool; NU]; NC],
        terminal: bool,
        base: &Patterns,
    ) -> Self {
        let (mut pq, mut ps, mut pr) = ([[false; NX]; NX], [[false; NX]; NU], [[false; NU]; NU]);
        for (rx, ru) in cx.iter().zip(cu) {
            for i in 0..NX {
                for j in 0..NX {
                    pq[i][j] |= rx[i] && rx[j];
                }
                for j in 0..NU {
                    ps[j][i] |= rx[i] && ru[j];
                }
            }
            for i in 0..NU {
                for j in 0..NU {
                    pr[i][j] |= ru[i] && ru[j];
                }
            }
        }
        // A terminal row may couple any two states.
        let pn = if terminal { [[true; NX]; NX] } else { pq };
        let root = crate::condense::components::<NX, NU>(base);
        let (mut mq, mut ms, mut mr, mut mn) = (pq, ps, pr, pn);
        for i in 0..NX {
            for j in 0..NX {
                mq[i][j] &= root[i] == root[j];
                mn[i][j] &= root[i] == root[j];
            }
            for c in 0..NU {
                ms[c][i] &= root[NX + c] == root[i];
            }
        }
        for a in 0..NU {
            for b in 0..NU {
                mr[a][b] &= root[NX + a] == root[NX + b];
            }
        }
        Self {
            Q: SMatrix::zeros(),
            S: SMatrix::zeros(),
            R: SMatrix::zeros(),
            pq,
            ps,
            pr,
            pn,
            mq,
            ms,
            mr,
            mn,
            stage: Clipper::new(),
            terminal: Clipper::new(),
            added: vec![false; n + 1],
            bound: vec![false; NC],
        }
    }
}

impl<const NX: usize, const NU: usize> CostHessian<NX, NU> {
    /// For a horizon of `n` stages, rows of Jacobian patterns `cx`, `cu`, `terminal` rows, the
    /// QP's `patterns`, and the rows that are the controls' simple bounds (`control_bound`).
    pub fn new<const NC: usize>(
        n: usize,
        (cx, cu): (&[[bool; NX]; NC], &[[bool; NU]; NC]),
        terminal: bool,
        patterns: &Patterns,
        control_bound: &[Option<usize>],
    ) -> Self {
        let mut rows = RowCurvature::new(n, cx, cu, terminal, patterns);
        for r in control_bound.iter().flatten() {
            rows.bound[*r] = true;
        }
        Self {
            Q: SMatrix::zeros(),
            S: SMatrix::zeros(),
            R: SMatrix::zeros(),
            QN: SMatrix::zeros(),
            stage: Clipper::new(),
            terminal: Clipper::new(),
            ready: false,
            rows,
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
        } else if P::ROW_CURVATURE {
            // The rows' curvature couples the variables of each row, within the groups that
            // the dynamics and the cost couple (see `RowCurvature`): robots stay apart.
            let base = Patterns {
                A: Pattern::from_rows(&P::A_PATTERN),
                B: Pattern::from_rows(&P::B_PATTERN),
                Q: Q.clone(),
                S: S.clone(),
                R: R.clone(),
                QN: QN.clone(),
                Cx: Cx.clone(),
            };
            let rows =
                RowCurvature::<NX, NU>::new(0, &P::CX_PATTERN, &P::CU_PATTERN, NT > 0, &base);
            (
                Q.union(&Pattern::from_rows(&rows.mq)),
                S.union(&Pattern::from_rows(&rows.ms)),
                R.union(&Pattern::from_rows(&rows.mr)),
                QN.union(&Pattern::from_rows(&rows.mn)),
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

    /// The Gauss-Newton Hessian: the exact cost Hessian, regularised where it is not convex,
    /// plus the convex part of the rows' curvature at the point's multipliers.
    pub(super) fn hessian(&mut self) -> Result<(), Error> {
        if !(P::CONSTANT_COST_HESSIAN && self.cost_hess.ready) {
            self.cost_hessian()?;
        }
        if P::ROW_CURVATURE {
            self.row_curvature()?;
        }
        Ok(())
    }

    /// The convex part of the rows' curvature `mu' g''` at every node where a multiplier is
    /// not zero, added to the cost Hessian blocks: positive semidefinite, so every QP stays
    /// convex, and the curvature of a convex row at an active upper bound (a speed or a thrust
    /// limit on a sum of squares) is kept whole, which the Gauss-Newton steps otherwise miss.
    fn row_curvature(&mut self) -> Result<(), Error> {
        let n = P::N;
        let constant = P::CONSTANT_COST_HESSIAN;
        let (pt, lin, h) = (&self.pt, &mut self.lin, &mut self.cost_hess);
        for k in 0..=n {
            let rows = &mut h.rows;
            let curved_mu = pt.mu[k]
                .iter()
                .zip(&rows.bound)
                .any(|(&m, &b)| m != 0.0 && !b);
            let active = curved_mu || (k == n && pt.mu_t.iter().any(|&m| m != 0.0));
            // A constant cost Hessian is kept once: take its blocks back where they were added
            // to.
            if constant && rows.added[k] {
                if k < n {
                    (lin.Q[k], lin.S[k], lin.R[k]) = (h.Q, h.S, h.R);
                } else {
                    lin.Q[n] = h.QN;
                }
            }
            rows.added[k] = false;
            if !active {
                continue;
            }
            rows.Q.fill(0.0);
            rows.S.fill(0.0);
            rows.R.fill(0.0);
            if k < n {
                P::stage_rows_hess(
                    &pt.x[k],
                    &pt.u[k],
                    &pt.p[k],
                    &pt.mu[k],
                    &mut rows.Q,
                    &mut rows.S,
                    &mut rows.R,
                );
            } else {
                P::terminal_rows_hess(&pt.x[n], &pt.p[n], &pt.mu[n], &pt.mu_t, &mut rows.Q);
            }
            let (psd, nsd) = rows.definite();
            if nsd && !psd {
                // Concave at these multipliers (an obstacle kept away): nothing to add.
                continue;
            }
            let ok = psd
                || if k < n {
                    let patterns = (&rows.pq, &rows.ps, &rows.pr);
                    rows.stage
                        .convexify(patterns, &mut rows.Q, &mut rows.S, &mut rows.R, 0.0)
                } else {
                    let patterns = (&rows.pn, &[[false; NX]; NU], &[[false; NU]; NU]);
                    rows.terminal
                        .convexify(patterns, &mut rows.Q, &mut rows.S, &mut rows.R, 0.0)
                };
            if !ok {
                return Err(Error::ModelNonFinite {
                    what: "constraint Hessian",
                    stage: k,
                });
            }
            rows.restrict(k == n);
            lin.Q[k] += rows.Q;
            if k < n {
                lin.S[k] += rows.S;
                lin.R[k] += rows.R;
            }
            rows.added[k] = true;
        }
        Ok(())
    }

    /// Exact cost Hessian, regularised where it is not convex.
    fn cost_hessian(&mut self) -> Result<(), Error> {
        let n = P::N;
        self.cost_hess.rows.added.fill(false);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn curvature() -> RowCurvature<2, 1> {
        let base = Patterns {
            A: Pattern::empty(2, 2),
            B: Pattern::empty(2, 1),
            Q: Pattern::empty(2, 2),
            S: Pattern::empty(1, 2),
            R: Pattern::empty(1, 1),
            QN: Pattern::empty(2, 2),
            Cx: Pattern::empty(1, 2),
        };
        RowCurvature::new(1, &[[true, true]], &[[false]], false, &base)
    }

    /// A distance row's curvature `2 mu [1 -1; -1 1]` is positive semidefinite at an upper
    /// bound and negative at a lower one by the discs alone; a bilinear row's is neither.
    #[test]
    fn gershgorin_discs_classify_the_rows_of_the_field() {
        let mut c = curvature();
        for (mu, expected) in [(1.5, (true, false)), (-1.5, (false, true))] {
            c.Q = SMatrix::<f64, 2, 2>::new(1.0, -1.0, -1.0, 1.0) * (2.0 * mu);
            assert_eq!(c.definite(), expected, "mu = {mu}");
        }
        c.Q = SMatrix::<f64, 2, 2>::new(0.0, 1.0, 1.0, 0.0);
        assert_eq!(c.definite(), (false, false));
        c.Q = SMatrix::zeros();
        c.S = SMatrix::<f64, 1, 2>::new(0.5, 0.0);
        assert_eq!(
            c.definite(),
            (false, false),
            "a state-control coupling alone"
        );
    }
}
