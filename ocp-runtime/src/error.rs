//! Errors: bad input and failures the caller must handle. Non-convergence is a status, not an
//! error (see `SolveStatus`).

use crate::qp::QpError;

/// What went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An option is out of its range.
    #[error("invalid option `{field}`: {reason}")]
    InvalidOption {
        /// The field of `SqpOptions`.
        field: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A slice has the wrong length.
    #[error("`{what}` has length {found}, expected {expected}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// The length the problem needs.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A stage index is past the horizon.
    #[error("stage {stage} is out of range for `{what}` (0..={last})")]
    StageOutOfRange {
        /// Which input.
        what: &'static str,
        /// The stage given.
        stage: usize,
        /// The last valid stage.
        last: usize,
    },
    /// An input holds NaN or an infinity.
    #[error("`{what}` holds a non-finite value at index {index}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Where.
        index: usize,
    },
    /// The model or one of its derivatives (Jacobians, gradients, Hessians) is not finite at
    /// the current iterate. The usual cause is a function whose derivative is infinite where its
    /// value is not: `sqrt`, `hypot` and `powf` at 0 (a speed limit `hypot(vx, vy) <= 1.0` from
    /// rest, say).
    #[error(
        "the model evaluated to a non-finite value in `{what}` at stage {stage}; the derivative \
         of sqrt/hypot/powf is infinite at 0: start away from 0, or write \
         `sq(vx) + sq(vy) <= 1.0` for `hypot(vx, vy) <= 1.0`"
    )]
    ModelNonFinite {
        /// Which function.
        what: &'static str,
        /// Where.
        stage: usize,
    },
    /// The Newton iteration of an implicit integrator (`gauss`, `radau`) did not converge at
    /// the current iterate, or its Jacobian was singular: the collocation equations of step
    /// `step` of the interval from stage `stage` have no solution near the start, usually
    /// because the step is too long for the model there.
    #[error(
        "the implicit integrator failed at stage {stage}: Newton's method on the collocation \
         equations of step {step} of the interval {}; shorten the step with `steps = M` or \
         start from a better guess",
        if *singular { "met a singular Jacobian".to_string() } else { format!("stopped at a step of {residual:e}") }
    )]
    IntegratorFailed {
        /// The stage of the interval.
        stage: usize,
        /// The step of the interval (`0..M` with `steps = M`).
        step: usize,
        /// The size of the last Newton step (NaN if a value was not finite).
        residual: f64,
        /// Whether the Newton Jacobian was singular.
        singular: bool,
    },
    /// The QP declared the linearised constraints inconsistent at a point that meets them (to
    /// `tol`), so the elastic steps stalled there without making it stationary. The usual
    /// cause is a minimiser where a derivative is infinite, which makes the QP ill-conditioned:
    /// a cost `sqrt(x)` with `x >= 0`, or `hypot`/`powf` at 0. The solver holds the point.
    #[error(
        "SQP stalled at iteration {iteration} at a feasible point whose stationarity residual \
         is {stationarity:e}; a derivative is likely infinite at the solution (sqrt/hypot/powf \
         at 0, e.g. a cost `sqrt(x)` with `x >= 0`): bound the argument away from 0 \
         (`x >= 1e-6`) or use a smooth function"
    )]
    Stalled {
        /// SQP iteration.
        iteration: usize,
        /// The stationarity part of the KKT residual at the point.
        stationarity: f64,
    },
    /// The QP subproblem failed. The QP solver's error is the [`source`](std::error::Error::source)
    /// (so a chained report prints it once).
    #[error("QP subproblem failed at SQP iteration {iteration}")]
    Qp {
        /// SQP iteration.
        iteration: usize,
        /// The QP solver's error.
        #[source]
        source: QpError,
    },
    /// The weights of a soft row (from [`Problem::soft_weights`](crate::Problem::soft_weights),
    /// which may depend on the params) are negative, not finite, or both zero.
    #[error(
        "the weights of soft {} row {row} at stage {stage} must be finite, non-negative and not both zero",
        if *terminal { "terminal" } else { "path" }
    )]
    InvalidSoftWeights {
        /// The stage.
        stage: usize,
        /// The row (of the path rows, or of the terminal rows if `terminal`).
        row: usize,
        /// Whether the row is a terminal row.
        terminal: bool,
    },
    /// An arrival cost that is not one: a weight that is not symmetric positive semidefinite,
    /// a problem without a free initial state, or an update where the first stage's model is
    /// not positive definite in the process noise.
    #[error("arrival cost: {reason}")]
    InvalidArrivalCost {
        /// What is wrong.
        reason: &'static str,
    },
    /// `solve` was called before `set_initial_state`.
    #[error("the initial state is not set: call `set_initial_state` first")]
    MissingInitialState,
    /// `rti_feedback` was called without a prepared QP.
    #[error("`rti_feedback` needs a QP prepared by `rti_prepare`")]
    NotPrepared,
}
