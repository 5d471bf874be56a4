//! The real-time iteration, split as in ACADO: `rti_prepare` linearises and condenses before
//! the next state is known, `rti_feedback` solves one QP for it; and `shift`, the MPC warm
//! start.

use super::backend::StageQp;
use super::linearize::project_controls;
use super::{SolveReport, SolveStatus, Solver};
use crate::error::Error;
use crate::problem::Problem;
use nalgebra::SVector;
use std::time::Instant;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// First half of a real-time iteration: linearises and condenses at the current guess,
    /// before the next state is known. Errors are reported by `rti_feedback`.
    pub fn rti_prepare(&mut self) {
        self.session.prepare_error = None;
        self.session.prepared = false;
        if let Err(e) = self.usable().and_then(|()| self.linearize()) {
            self.session.prepare_error = Some(e);
            return;
        }
        let zero = SVector::<f64, NX>::zeros();
        self.session.x_lin0 = self.pt.x[0];
        self.backend.prepare(&StageQp {
            lin: &self.lin,
            layout: &self.layout,
            u: &self.pt.u,
            dx0: &zero,
        });
        self.session.prepared = true;
    }

    /// Second half of a real-time iteration: one QP for the measured state `x0` (as a step from
    /// the `x_0` that `rti_prepare` linearised at, whatever `set_initial_state` did in between)
    /// and the full step. `Err(NotPrepared)` if the guess or the params changed since
    /// `rti_prepare`. The report's KKT residual is the one of the point before the step.
    pub fn rti_feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error> {
        let r = self.feedback(x0);
        self.session.last_report = r.as_ref().ok().copied();
        r
    }

    fn feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error> {
        let start = Instant::now();
        let x0: SVector<f64, NX> = self.input("initial state", None, x0)?;
        if let Some(e) = self.session.prepare_error.take() {
            return Err(e);
        }
        if !self.session.prepared {
            return Err(Error::NotPrepared);
        }
        let n = P::N;
        // The step of x_0 from the point the QP was prepared at: `set_initial_state` in between
        // moves `x_0` of the guess, not the linearisation.
        let dx0 = x0 - self.session.x_lin0;
        self.pt.x[0] = self.session.x_lin0;
        let kkt = self.kkt_residual();
        let qp_iterations = self.solve_qp(&dx0, 0)?;
        for k in 0..=n {
            self.pt.x[k] += self.step.dx[k];
        }
        self.pt.x[0] = x0;
        for k in 0..n {
            self.pt.u[k] += self.step.du[k];
        }
        project_controls(&mut self.pt.u, &self.lin.lo, &self.lin.hi, &self.layout);
        self.pt.mu.copy_from_slice(&self.step.mu);
        self.pt.mu_t = self.step.mu_t;
        self.keep_qp_dynamics_multipliers();
        self.session.x0 = Some(x0);
        self.session.prepared = false;
        self.session.has_trajectory = true;
        Ok(SolveReport {
            status: SolveStatus::RealTimeIteration,
            iterations: 1,
            kkt,
            objective: self.objective_of(&self.pt),
            qp_iterations,
            time: start.elapsed(),
            max_slack: self.update_slacks(),
            worst_constraint: None,
            worst_defect: None,
            violation: kkt.feasibility,
        })
    }

    /// Moves the guess one sampling step (the first interval) on for the next MPC update.
    /// On a uniform grid stage `k` takes stage `k + 1`'s states, controls and multipliers and
    /// the last stage is repeated. On a nonuniform grid the trajectory is read at the shifted
    /// times: the states interpolated linearly between the two nodes around `t_k + dt_0`, the
    /// controls (piecewise constant) those of the old interval that holds the new interval's
    /// midpoint, the multipliers those of the nearest node; past the end the last stage is
    /// repeated. Params stay. The slacks are those of the shifted point.
    pub fn shift(&mut self) {
        let n = P::N;
        if P::GRID.is_empty() && P::DT_PARAM.is_none() {
            self.pt.x.copy_within(1..=n, 0);
            self.pt.u.copy_within(1..n, 0);
            self.pt.mu.copy_within(1..=n, 0);
            self.pt.lam.copy_within(1..=n, 0);
        } else {
            self.shift_on_grid();
        }
        // The state rows do not hold at stage 0.
        for r in 0..NC {
            if !P::CONSTRAINT_KINDS[r].holds_at(0, n) {
                self.pt.mu[0][r] = 0.0;
            }
        }
        self.backend.shift(&self.layout);
        self.update_slacks();
        self.session.prepared = false;
        self.session.has_trajectory = true;
    }

    /// The shift of a nonuniform grid, in place: new stage `k` reads old stages `j >= k`
    /// only, so the stages are rewritten in increasing order. Allocates nothing.
    fn shift_on_grid(&mut self) {
        let n = P::N;
        let step = self.interval(0);
        // `old_t` is the old node time `t_j`, `new_t` the shifted time `t_k + dt_0`.
        let (mut j, mut old_t, mut t_k) = (0, 0.0, 0.0);
        for k in 0..=n {
            let new_t = t_k + step;
            while j < n && old_t + self.interval(j) <= new_t {
                old_t += self.interval(j);
                j += 1;
            }
            if j < n {
                let h = self.interval(j);
                let a = ((new_t - old_t) / h).clamp(0.0, 1.0);
                self.pt.x[k] = self.pt.x[j] * (1.0 - a) + self.pt.x[j + 1] * a;
                let near = if a < 0.5 { j } else { j + 1 };
                self.pt.mu[k] = self.pt.mu[near];
                self.pt.lam[k] = self.pt.lam[near];
            } else {
                self.pt.x[k] = self.pt.x[n];
                self.pt.mu[k] = self.pt.mu[n];
                self.pt.lam[k] = self.pt.lam[n];
            }
            if k < n {
                let h = self.interval(k);
                let mid = new_t + 0.5 * h;
                let (mut i, mut t_i) = (j, old_t);
                while i + 1 < n && t_i + self.interval(i) <= mid {
                    t_i += self.interval(i);
                    i += 1;
                }
                self.pt.u[k] = self.pt.u[i.min(n - 1)];
                t_k += h;
            }
        }
    }
}
