//! Globalisation of full SQP: a backtracking line search on the l1 merit function
//! `f + penalty * infeasibility`, with Powell's penalty update and a watchdog against the
//! Maratos effect. After an elastic QP (inconsistent linearisation) a decrease of the largest
//! violation, which that QP minimises, is accepted too: a feasibility phase that ends at the
//! point of least violation when no feasible point is near.

use super::Solver;
use super::linearize::project_controls;
use super::soft::violation;
use crate::condense::{gemv, gemv_t};
use crate::problem::Problem;

/// State of the globalisation across iterations.
pub(super) struct Merit {
    /// Penalty of the l1 merit function.
    pub penalty: f64,
    /// Whether the last QP was the elastic one.
    pub elastic_step: bool,
    /// Infeasibility (l1) and largest violation before the last elastic step, to detect
    /// that they stall.
    pub elastic_theta: Option<(f64, f64)>,
    /// Whether the last step was accepted for the decrease of the largest violation alone.
    pub by_violation: bool,
}

impl Merit {
    pub fn new() -> Self {
        Self {
            penalty: 1.0,
            elastic_step: false,
            elastic_theta: None,
            by_violation: false,
        }
    }
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// Penalty above the largest multiplier of the QP, allowed to come down again (Powell's
    /// rule), so that it does not stay inflated by early iterates.
    pub(super) fn update_penalty(&mut self) {
        let n = P::N;
        // The soft rows' multipliers are bounded by their weights and priced in the
        // objective, not in the infeasibility: they do not raise the penalty.
        let mut dual: f64 = 0.0;
        for r in (0..NT).filter(|&r| !P::TERMINAL_SOFT[r]) {
            dual = dual.max(self.step.mu_t[r].abs());
        }
        for k in 0..=n {
            for r in (0..NC).filter(|&r| !P::SOFT[r]) {
                dual = dual.max(self.step.mu[k][r].abs());
            }
        }
        self.qp_dynamics_multipliers();
        for k in 1..=n {
            dual = dual.max(self.qp_lam[k].amax());
        }
        let floor = 1.1 * dual + 1e-3;
        self.merit.penalty = floor.max(0.5 * (self.merit.penalty + floor));
    }

    /// Backtracks from the full step until the merit function decreases enough, given the
    /// infeasibility `theta0` of the iterate and its KKT residual `kkt`. After an elastic step
    /// the largest violation decreasing by a fraction of the decrease the elastic QP predicts
    /// is enough too; an elastic step is trusted only half-way (which keeps the information of
    /// a dynamically inconsistent guess for the next linearisation) unless the last step was
    /// accepted for its violation alone.
    /// Returns the step length; 0 when the watchdog took the full step and left the trial
    /// point linearised as the iterate.
    pub(super) fn line_search(&mut self, theta0: f64, kkt: f64) -> f64 {
        let n = P::N;
        // Directional derivative of the l1 merit along the step.
        let mut slope = 0.0;
        for k in 0..n {
            slope += self.lin.q[k].dot(&self.step.dx[k]) + self.lin.r[k].dot(&self.step.du[k]);
        }
        slope += self.lin.q[n].dot(&self.step.dx[n]) + self.soft_slope();
        let penalty = self.merit.penalty;
        let phi0 = self.lin.cost + penalty * theta0;
        let dphi = slope - penalty * theta0;
        let elastic = self.merit.elastic_step;
        let (v0, predicted) = if elastic {
            let v0 = self.lin_violation(0.0);
            (v0, (v0 - self.lin_violation(1.0)).max(0.0))
        } else {
            (0.0, 0.0)
        };
        // After an elastic step that only the violation accepted (the constraints, not the
        // guess, are inconsistent), the next elastic step is taken in full.
        let mut alpha = if elastic && !self.merit.by_violation {
            0.5
        } else {
            1.0
        };
        loop {
            self.trial_point(alpha);
            let f = self.objective_of(&self.trial);
            let (theta, vmax) = self.violations(&self.trial);
            let phi = f + penalty * theta;
            // Near a solution the predicted decrease falls below the rounding of the merit
            // value itself: a change within that rounding is no increase.
            let rounding = 16.0 * f64::EPSILON * phi0.abs();
            let by_merit = phi.is_finite()
                && (phi <= phi0 + self.options.armijo * alpha * dphi.min(0.0) + rounding
                    || alpha <= self.options.min_step);
            let by_violation = !by_merit
                && elastic
                && predicted > 0.0
                && vmax <= v0 - self.options.armijo * alpha * predicted;
            if by_merit || by_violation {
                self.merit.by_violation = by_violation;
                return alpha;
            }
            if alpha == 1.0 && !elastic && self.kkt_watchdog(kkt) {
                // The full step was taken on the strength of the KKT residual and the trial
                // point is linearised already.
                return 0.0;
            }
            alpha *= self.options.backtrack;
        }
    }

    /// The largest violation of the linearised dynamics and hard rows at `alpha` times the
    /// step (the QP eliminates the dynamics, so their defects shrink by `1 - alpha`).
    fn lin_violation(&self, alpha: f64) -> f64 {
        let n = P::N;
        let (lin, step) = (&self.lin, &self.step);
        let mut v: f64 = 0.0;
        for k in 0..n {
            v = v.max((1.0 - alpha) * lin.c[k].amax());
        }
        for k in 0..=n {
            for r in 0..NC {
                if P::SOFT[r] || !P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                    continue;
                }
                let mut g = lin.g[k][r] + alpha * (lin.Cx[k].row(r) * step.dx[k])[0];
                if k < n {
                    g += alpha * (lin.Cu[k].row(r) * step.du[k])[0];
                }
                v = v.max(violation(g, lin.lo[k][r], lin.hi[k][r]));
            }
        }
        for r in (0..NT).filter(|&r| !P::TERMINAL_SOFT[r]) {
            let g = lin.gt[r] + alpha * (lin.Ct.row(r) * step.dx[n])[0];
            v = v.max(violation(g, lin.lot[r], lin.hit[r]));
        }
        v
    }

    /// The merit function can reject full steps that are good near a solution (the Maratos
    /// effect). Accept the full step anyway when it halves the KKT residual; then the trial
    /// point becomes the iterate, linearised. Otherwise restore the iterate's linearisation.
    fn kkt_watchdog(&mut self, kkt: f64) -> bool {
        core::mem::swap(&mut self.pt, &mut self.trial);
        self.session.prepared = false;
        if self.linearize().is_ok() && self.kkt_residual().max() <= 0.5 * kkt {
            return true;
        }
        core::mem::swap(&mut self.pt, &mut self.trial);
        // The iterate was linearised successfully before, so this cannot fail.
        let restored = self.linearize();
        debug_assert!(restored.is_ok());
        false
    }

    /// `trial = pt + alpha * step`, multipliers included.
    fn trial_point(&mut self, alpha: f64) {
        let n = P::N;
        let step = &self.step;
        self.trial.assign(&self.pt);
        for k in 0..=n {
            self.trial.x[k] += alpha * step.dx[k];
            self.trial.mu[k] += alpha * (step.mu[k] - self.pt.mu[k]);
        }
        for k in 0..n {
            self.trial.u[k] += alpha * step.du[k];
        }
        // The QP's bounds hold to its tolerance: exactly, after the projection.
        project_controls(&mut self.trial.u, &self.lin.lo, &self.lin.hi, &self.layout);
        self.trial.mu_t += alpha * (step.mu_t - self.pt.mu_t);
        for k in 1..=n {
            self.trial.lam[k] += alpha * (self.qp_lam[k] - self.pt.lam[k]);
        }
    }

    /// Multipliers of the linearised dynamics at the QP solution, into `qp_lam`.
    pub(super) fn qp_dynamics_multipliers(&mut self) {
        let n = P::N;
        let (lin, step) = (&self.lin, &self.step);
        let mut lam = lin.q[n] + lin.Cx[n].tr_mul(&step.mu[n]) + lin.Ct.tr_mul(&step.mu_t);
        gemv::<NX>(
            lam.as_mut_slice(),
            lin.Q[n].as_slice(),
            step.dx[n].as_slice(),
        );
        for k in (1..n).rev() {
            self.qp_lam[k + 1] = lam;
            let mut next = lin.S[k].tr_mul(&step.du[k]) + lin.q[k] + lin.Cx[k].tr_mul(&step.mu[k]);
            gemv::<NX>(
                next.as_mut_slice(),
                lin.Q[k].as_slice(),
                step.dx[k].as_slice(),
            );
            gemv_t::<NX>(next.as_mut_slice(), lin.A[k].as_slice(), lam.as_slice());
            lam = next;
        }
        self.qp_lam[1] = lam;
    }

    /// Takes the full QP step's dynamics multipliers as the point's (after a real-time
    /// iteration).
    pub(super) fn keep_qp_dynamics_multipliers(&mut self) {
        self.qp_dynamics_multipliers();
        self.pt.lam.copy_from_slice(&self.qp_lam);
    }
}
