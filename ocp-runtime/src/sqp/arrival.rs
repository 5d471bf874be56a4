//! Moving horizon estimation: the arrival cost of a window whose initial state is free, set by
//! the caller and moved on with the window (the update is `crate::arrival`'s).

use super::Solver;
use crate::arrival::{Arrival, FirstStage, marginalize};
use crate::error::Error;
use crate::problem::Problem;
use nalgebra::{SMatrix, SVector};

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// Sets the arrival cost `1/2 (x_0 - mean)' W (x_0 - mean)`, added to the objective: the
    /// prior of an estimation window on its free initial state (a problem with
    /// `initial_constraints`, possibly empty). `weight` is `W` row by row (`NX * NX` values),
    /// symmetric positive semidefinite: the inverse of the prior covariance.
    pub fn set_arrival_cost(&mut self, mean: &[f64], weight: &[f64]) -> Result<(), Error> {
        super::length("arrival mean", mean, NX)?;
        super::length("arrival weight", weight, NX * NX)?;
        super::finite("arrival mean", mean)?;
        super::finite("arrival weight", weight)?;
        if !P::FREE_INITIAL.contains(&true) {
            return Err(Error::InvalidArrivalCost {
                reason: "the problem's initial state is measured: declare `initial_constraints { .. }` to make it free",
            });
        }
        let w = SMatrix::<f64, NX, NX>::from_row_slice(weight);
        let scale = w.amax().max(1.0);
        if (w - w.transpose()).amax() > 1e-12 * scale {
            return Err(Error::InvalidArrivalCost {
                reason: "the weight is not symmetric",
            });
        }
        // Semidefinite to rounding: W plus a relative 1e-12 of the identity has a Cholesky factor.
        if (w + SMatrix::<f64, NX, NX>::identity() * (1e-12 * scale))
            .cholesky()
            .is_none()
        {
            return Err(Error::InvalidArrivalCost {
                reason: "the weight is not positive semidefinite",
            });
        }
        self.arrival = Some(Arrival {
            mean: SVector::from_column_slice(mean),
            weight: w,
        });
        self.session.prepared = false;
        Ok(())
    }

    /// Removes the arrival cost.
    pub fn clear_arrival_cost(&mut self) {
        self.arrival = None;
        self.session.prepared = false;
    }

    /// The arrival cost's mean and weight (row by row), if one is set.
    pub fn arrival_cost(&self) -> Option<([f64; NX], [[f64; NX]; NX])> {
        self.arrival.as_ref().map(|a| {
            let w = a.weight;
            (
                a.mean.into(),
                std::array::from_fn(|i| std::array::from_fn(|j| w[(i, j)])),
            )
        })
    }

    /// Moves the arrival cost one sample on, for the window that starts at the current
    /// solution's stage 1: the prior of `x_1` given the prior of `x_0` and stage 0's
    /// measurement and process-noise terms (call it after `solve`, before `shift` and before
    /// the params of the next window are set). This is the smoothed, EKF-style update: the
    /// quadratic model of stage 0 at the solution (the prior, the stage's cost Hessian `H` in
    /// `(x_0, u_0)`, Gauss-Newton for `lsq` terms, and its gradient `g`) minimised over
    /// `(x_0, u_0)` for each `x_1 = F(x_0, u_0)` linearised, `M = [A B]`: the new weight is
    /// `(M H^-1 M')^-1` and the new mean `F - M H^-1 g`. On a linear model with Gaussian noise
    /// these are the Kalman filter's. Without an arrival cost the prior of `x_0` is flat, and
    /// the update needs stage 0's own terms to be definite.
    pub fn update_arrival_cost(&mut self) -> Result<(), Error> {
        let prior = self.arrival.unwrap_or(Arrival {
            mean: SVector::zeros(),
            weight: SMatrix::zeros(),
        });
        let pt = &self.pt;
        let (x, u, p) = (&pt.x[0], &pt.u[0], &pt.p[0]);
        let (mut next, mut a, mut b) = (SVector::zeros(), SMatrix::zeros(), SMatrix::zeros());
        P::dynamics_sens_at(0, x, u, p, &mut next, &mut a, &mut b);
        let (mut gx, mut gu) = (SVector::zeros(), SVector::zeros());
        P::stage_cost_grad_at(0, x, u, p, &mut gx, &mut gu);
        let (mut q, mut s, mut r) = (SMatrix::zeros(), SMatrix::zeros(), SMatrix::zeros());
        P::stage_cost_hess_at(0, x, u, p, &mut q, &mut s, &mut r);
        let stage = FirstStage {
            x,
            hessian: (&q, &s, &r),
            gradient: (&gx, &gu),
            next: &next,
            a: &a,
            b: &b,
        };
        let new = marginalize(&prior, &stage).ok_or(Error::InvalidArrivalCost {
            reason: "the first stage's model is not positive definite in the process noise (the controls) and in x_0: weight every control in the stage cost",
        })?;
        self.arrival = Some(new);
        self.session.prepared = false;
        Ok(())
    }
}
