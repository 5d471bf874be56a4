//! Full SQP: linearise, solve the QP, search along the step, until the KKT conditions hold.

use super::backend::StageQp;
use super::exact_hessian::RHO_MAX;
use super::linearize::project_controls;
use super::{SolveReport, SolveStatus, Solver};
use crate::error::Error;
use crate::options::{Algorithm, HessianApprox};
use crate::problem::Problem;
use crate::qp::QpError;
use nalgebra::SVector;
use std::time::Instant;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// Solves from the current guess until the KKT conditions hold to `tol`: full SQP, or the
    /// interior point (see [`Algorithm`](crate::Algorithm)). With `Algorithm::Auto` on a
    /// problem with a measured initial state, an SQP that fails (a QP it cannot solve, or
    /// linearised constraints it finds inconsistent, which is no proof of infeasibility) is
    /// followed by the interior point from the same guess, whose verdict the report gives.
    /// `max_iter` bounds the iterations of both together, which the report counts.
    pub fn solve(&mut self) -> Result<SolveReport, Error> {
        let r = self.solve_from_guess();
        self.session.last_report = r.as_ref().ok().copied();
        r
    }

    fn solve_from_guess(&mut self) -> Result<SolveReport, Error> {
        self.usable()?;
        let method = self
            .options
            .algorithm
            .resolve(P::FREE_INITIAL.contains(&true));
        if method == Algorithm::InteriorPoint {
            return self.solve_interior_point(self.options.max_iter);
        }
        let Some(fallback) = self.fallback.as_mut() else {
            return self.solve_sqp();
        };
        fallback.guess.assign(&self.pt);
        let had_trajectory = self.session.has_trajectory;
        let start = Instant::now();
        let (used, sqp) = match self.solve_sqp() {
            // An infeasible QP left to the caller has crossed simple bounds (bad input); a
            // stall is at a feasible point where a derivative is infinite: the interior point
            // would not do better.
            Err(
                e @ Error::Qp {
                    source: QpError::Infeasible,
                    ..
                },
            ) => return Err(e),
            Err(Error::Qp { iteration, .. }) => (iteration, None),
            Ok(r) if r.status == SolveStatus::Infeasible => (r.iterations, Some(r)),
            other => return other,
        };
        let budget = self.options.max_iter.saturating_sub(used);
        if budget == 0
            && let Some(r) = sqp
        {
            return Ok(r);
        }
        let fallback = self.fallback.as_mut().expect("kept above");
        if sqp.is_some() {
            fallback.elastic.assign(&self.pt);
        }
        self.pt.assign(&fallback.guess);
        self.session.has_trajectory = had_trajectory;
        let mut report = self.solve_interior_point(budget.max(1))?;
        report.time = start.elapsed();
        report.iterations += used;
        match sqp {
            // Both find the constraints inconsistent: the SQP's point is the one of least
            // largest violation (its elastic steps), the interior point's the certificate.
            Some(mut r) if report.status == SolveStatus::Infeasible => {
                let fallback = self.fallback.as_ref().expect("kept above");
                self.pt.assign(&fallback.elastic);
                (r.time, r.iterations) = (report.time, report.iterations);
                Ok(r)
            }
            _ => Ok(report),
        }
    }

    /// Full SQP from the current guess until the KKT conditions hold to `tol`.
    fn solve_sqp(&mut self) -> Result<SolveReport, Error> {
        let start = Instant::now();
        let Some(x0) = self.session.x0 else {
            return Err(Error::MissingInitialState);
        };
        self.pt.x[0] = x0;
        self.session.prepared = false;
        self.session.has_trajectory = true;
        self.merit.elastic_theta = None;
        self.merit.by_violation = false;
        self.exact.on = false;
        let mut qp_iterations = 0;
        let mut iterations = 0;
        self.linearize()?;
        // A control guess outside its bounds is moved onto them, so every iterate keeps them.
        if project_controls(&mut self.pt.u, &self.lin.lo, &self.lin.hi, &self.layout) {
            self.linearize()?;
        }
        loop {
            let kkt = self.kkt_residual();
            let report = |status, iterations, qp_iterations, objective| SolveReport {
                status,
                iterations,
                kkt,
                objective,
                qp_iterations,
                time: start.elapsed(),
                max_slack: 0.0,
                violation: kkt.feasibility,
                worst_constraint: None,
                worst_defect: None,
            };
            if kkt.max() <= self.options.tol || iterations == self.options.max_iter {
                let status = if kkt.max() <= self.options.tol {
                    SolveStatus::Converged
                } else {
                    SolveStatus::IterationLimit
                };
                let mut r = report(status, iterations, qp_iterations, self.lin.cost);
                r.max_slack = self.update_slacks();
                self.locate(&mut r);
                return Ok(r);
            }
            let qp_it = self.sqp_qp(iterations)?;
            qp_iterations += qp_it;
            self.maybe_switch_to_exact(qp_it, iterations);
            iterations += 1;
            // Locally infeasible: the linearisation stays inconsistent and the elastic steps no
            // longer reduce the largest violation.
            let (theta, _) = self.violations(&self.pt);
            if self.elastic_stalled(theta, kkt.feasibility) {
                if kkt.feasibility <= self.options.tol {
                    // The point meets the constraints: the QP, not the problem, failed.
                    self.update_slacks();
                    return Err(Error::Stalled {
                        iteration: iterations,
                        stationarity: kkt.stationarity,
                    });
                }
                let objective = self.lin.cost;
                let mut r = report(
                    SolveStatus::Infeasible,
                    iterations,
                    qp_iterations,
                    objective,
                );
                r.max_slack = self.update_slacks();
                self.locate(&mut r);
                return Ok(r);
            }
            self.update_penalty();
            let alpha = self.line_search(theta, kkt.max());
            if alpha > 0.0 {
                core::mem::swap(&mut self.pt, &mut self.trial);
                self.session.prepared = false;
                self.linearize()?;
            }
        }
    }

    /// The interior point from the current guess; the components of `x_0` that are not free
    /// are the measured state.
    fn solve_interior_point(&mut self, max_iter: usize) -> Result<SolveReport, Error> {
        let free = P::FREE_INITIAL;
        let x0 = match self.session.x0 {
            Some(x0) => x0,
            None if free.iter().all(|&f| f) => SVector::zeros(),
            None => return Err(Error::MissingInitialState),
        };
        self.session.prepared = false;
        self.session.has_trajectory = true;
        let settings = crate::ip::IpSettings {
            tol: self.options.tol,
            max_iter,
            // The interior point the user did not choose (Auto's, after a failed SQP) takes the
            // exact Hessian whenever the problem declares it.
            exact: P::EXACT_HESSIAN
                && (self.options.hessian == HessianApprox::Exact || self.fallback.is_some()),
        };
        let ip = self.ip.as_mut().expect("the interior point is allocated");
        ip.arrival = self.arrival;
        let pt = &mut self.pt;
        let mut report = ip.solve::<P, NP>(
            &x0,
            &mut pt.x,
            &mut pt.u,
            &pt.p,
            &mut pt.lam,
            &mut pt.mu,
            &mut pt.mu_t,
            settings,
        )?;
        self.lam.copy_from_slice(&self.pt.lam);
        report.max_slack = self.update_slacks();
        // The violation of the rows themselves (the interior point measures `g - s`).
        let (row, defect) = super::violation::locate::<P, NX, NU, NP, NC, NT>(&self.pt);
        let amount = |v: Option<super::Violation>| v.map_or(0.0, |v| v.amount);
        report.violation = amount(row).max(amount(defect));
        report.kkt.feasibility = report.violation;
        if report.status != SolveStatus::Converged {
            (report.worst_constraint, report.worst_defect) = (row, defect);
        }
        Ok(report)
    }

    /// For a report of a solve that did not converge, where the point is least feasible.
    fn locate(&self, report: &mut SolveReport) {
        if report.status != SolveStatus::Converged {
            (report.worst_constraint, report.worst_defect) =
                super::violation::locate::<P, NX, NU, NP, NC, NT>(&self.pt);
        }
    }

    /// The QP of one SQP iteration; with the exact Hessian, one that is not positive definite
    /// on the active rows' normals gets more weight on them, or falls back to Gauss-Newton.
    fn sqp_qp(&mut self, iteration: usize) -> Result<usize, Error> {
        if self.exact.on {
            self.exact_hessian()?;
        }
        let zero = SVector::<f64, NX>::zeros();
        loop {
            match self.solve_qp(&zero, iteration) {
                Err(Error::Qp {
                    source: QpError::NotConvex,
                    ..
                }) if self.exact.on => {
                    self.exact.rho *= 10.0;
                    if self.exact.rho > RHO_MAX {
                        self.exact.on = false;
                        self.cost_hess.ready = false;
                        self.hessian()?;
                        self.session.prepared = false;
                    } else {
                        self.exact_hessian()?;
                    }
                }
                other => return other,
            }
        }
    }

    /// The active set has settled when the QP keeps the last one: switch to the exact Hessian
    /// from the next iteration on.
    fn maybe_switch_to_exact(&mut self, qp_iterations: usize, iterations: usize) {
        if self.options.hessian == HessianApprox::Exact
            && !self.exact.on
            && qp_iterations == 0
            && !self.merit.elastic_step
            && iterations > 0
        {
            self.exact.on = true;
            let mu = self.pt.mu.iter().map(|m| m.amax()).fold(0.0, f64::max);
            self.exact.rho = 1.0 + mu;
        }
    }

    /// Whether the elastic steps show the problem locally infeasible, given the infeasibility
    /// `theta` (l1) and the largest violation `vmax` of the iterate: the step vanished, or
    /// neither went down.
    fn elastic_stalled(&mut self, theta: f64, vmax: f64) -> bool {
        let elastic = self.merit.elastic_step;
        let flat = |before: f64, now: f64| before - now <= 1e-9 * before.max(1.0);
        let stalled = elastic
            && self
                .merit
                .elastic_theta
                .is_some_and(|(t, v)| flat(t, theta) && flat(v, vmax));
        self.merit.elastic_theta = elastic.then_some((theta, vmax));
        elastic && (self.step.norm() <= self.options.tol || stalled)
    }

    /// Solves the QP of the current linearisation for the initial state step `dx0` into
    /// `step`; an infeasible QP is replaced by the elastic one. Returns the QP iterations.
    pub(super) fn solve_qp(
        &mut self,
        dx0: &SVector<f64, NX>,
        iteration: usize,
    ) -> Result<usize, Error> {
        let qp_err = |source: QpError| Error::Qp { iteration, source };
        let qp = StageQp {
            lin: &self.lin,
            layout: &self.layout,
            u: &self.pt.u,
            dx0,
        };
        let result = self
            .backend
            .solve(&qp, self.session.prepared, &mut self.step);
        self.merit.elastic_step = matches!(result, Err(QpError::Infeasible));
        let it = match result {
            Err(QpError::Infeasible) => self
                .backend
                .solve_elastic(&qp, &mut self.step)
                .map_err(qp_err)?,
            other => other.map_err(qp_err)?,
        };
        // A backend that returns a step it could not compute is a failed QP, never a NaN control.
        if !self.step.is_finite() {
            return Err(qp_err(QpError::NonFinite { what: "solution" }));
        }
        self.step_slacks();
        Ok(it)
    }
}
