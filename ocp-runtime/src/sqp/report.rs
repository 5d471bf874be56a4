//! What a solve hands back: its status, its KKT residual and its statistics.

use std::time::Duration;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// The KKT conditions hold to the tolerance.
    Converged,
    /// `max_iter` iterations were taken without meeting the tolerance.
    IterationLimit,
    /// One real-time iteration was taken (no convergence test).
    RealTimeIteration,
    /// The constraints cannot be met from here (locally infeasible): the linearised
    /// constraints stay inconsistent, and the elastic steps, which minimise the largest
    /// violation of the dynamics and the hard rows, stopped reducing it. The solver holds the
    /// point they reached and [`SolveReport::violation`] the violation left.
    Infeasible,
    /// The method could not make progress from the returned point (the interior point's line
    /// search found no acceptable step, or no shift of the Newton system made it solvable):
    /// neither optimal nor shown infeasible. [`SolveReport::kkt`] and
    /// [`SolveReport::violation`] say how far from optimal and feasible it is.
    Stalled,
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveReport {
    /// How it ended.
    pub status: SolveStatus,
    /// SQP iterations taken (QPs solved).
    pub iterations: usize,
    /// KKT residual at the returned point (for RTI: before the step).
    pub kkt: Kkt,
    /// Objective at the returned point.
    pub objective: f64,
    /// The largest violation of the dynamics and the hard rows at the returned point (for RTI:
    /// at the point before the step), the feasibility part of `kkt`. With status
    /// [`Infeasible`](SolveStatus::Infeasible), the point is one where it is locally least:
    /// the least violation the constraints allow there.
    pub violation: f64,
    /// Active-set changes (dense) or interior-point iterations (clarabel), summed over the QPs.
    pub qp_iterations: usize,
    /// Wall-clock time of the call.
    pub time: Duration,
    /// The largest slack of a soft row at the returned point (its largest violation; 0 without
    /// soft rows). See [`Solver::slack`](crate::Solver::slack).
    pub max_slack: f64,
}

/// The parts of the KKT residual, each an infinity norm.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Kkt {
    /// Gradient of the Lagrangian.
    pub stationarity: f64,
    /// Defects and constraint violations.
    pub feasibility: f64,
    /// Multiplier times slack, and wrong-signed multipliers.
    pub complementarity: f64,
}

impl Kkt {
    /// The largest of the three parts; NaN if any part is NaN.
    pub fn max(&self) -> f64 {
        use super::kkt::worse;
        worse(
            worse(self.stationarity, self.feasibility),
            self.complementarity,
        )
    }
}
