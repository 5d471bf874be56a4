//! What a solve hands back: its status, its KKT residual and its statistics.

use std::fmt;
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
    /// For a solve that did not converge, the hard row violated most at the returned point,
    /// named as it is written in the model (`None` if every row holds, or after convergence).
    pub worst_constraint: Option<Violation>,
    /// For a solve that did not converge, the largest dynamics defect at the returned point,
    /// named by its state (`None` if the dynamics hold, or after convergence).
    pub worst_defect: Option<Violation>,
}

/// Where a point breaks the model most: what, where and by how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violation {
    /// The row's source text (`sq(px - 3.0) / sq(1.5) + … >= 1.0`, with the values of the loop
    /// variables it was unrolled at), or the state whose dynamics equation is violated.
    pub what: &'static str,
    /// A path row, a terminal row or the dynamics.
    pub at: Where,
    /// The stage: of the row, or of the interval `k -> k + 1` of a defect.
    pub stage: usize,
    /// How far the row lies outside its bounds, or `|F(x_k, u_k) - x_{k+1}|` of the state.
    pub amount: f64,
}

/// What a [`Violation`] is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Where {
    /// A row of `subject_to` (or `initial_constraints`).
    Path,
    /// A row of `terminal_constraints`.
    Terminal,
    /// The dynamics of a state over one interval.
    Dynamics,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Where::Path => write!(f, "`{}` at stage {}", self.what, self.stage),
            Where::Terminal => write!(f, "terminal `{}`", self.what),
            Where::Dynamics => write!(
                f,
                "the dynamics of `{}` from stage {} to {}",
                self.what,
                self.stage,
                self.stage + 1
            ),
        }?;
        write!(f, ", violated by {:.3e}", self.amount)
    }
}

impl fmt::Display for SolveReport {
    /// One line: the status, iterations, objective and KKT residual, and for a solve that did
    /// not converge where the point is least feasible.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:?} after {} iterations: objective {:.9e}, stationarity {:.1e}, violation {:.1e}",
            self.status, self.iterations, self.objective, self.kkt.stationarity, self.violation
        )?;
        if let Some(v) = &self.worst_constraint {
            write!(f, "; worst row {v}")?;
        }
        if let Some(v) = &self.worst_defect {
            write!(f, "; worst defect {v}")?;
        }
        Ok(())
    }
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
