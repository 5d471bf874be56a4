//! QP backends.
//!
//! Three problem forms are used:
//!
//! * [`DenseQp`], the condensed QP that the SQP solves at every iteration, solved by the native
//!   dual active-set solver [`DenseQpSolver`] (the default, allocation free after construction);
//! * [`SparseQp`], an uncondensed sparse QP in triplet form, solved by the reference backend
//!   [`ClarabelQpSolver`] (an interior-point method; allocates). [`dense_to_sparse`] rewrites a
//!   [`DenseQp`] as a [`SparseQp`] so that both backends can be compared on identical data;
//! * [`OcpQp`], the uncondensed QP stage by stage, solved by the Riccati interior point
//!   [`RiccatiSolver`] (allocation free after construction); [`OcpQp::to_sparse`] and
//!   [`Condenser`] give the same QP in the other two forms.
//!
//! An [`OcpQp`] and a [`SparseQp`] may have soft rows ([`OcpQp::soft`], [`SparseQp::soft`]):
//! each with a slack of its own, priced by `l1 s + l2/2 s^2`; both solvers return the slacks.
//!
//! # Sign convention of the multipliers
//!
//! Both backends return multipliers `y` with the stationarity condition
//!
//! ```text
//! dense:   H z + g + y_bounds + A' y_constraints = 0
//! sparse:  P z + q + E' y_eq + G' y_ineq = 0
//! ```
//!
//! so that an inequality multiplier is `>= 0` when its upper side is active, `<= 0` when its
//! lower side is active and `0` when it is inactive (equality multipliers have any sign).
#![allow(non_snake_case)]
#![warn(missing_docs)]

use faer::Mat;

mod clarabel;
mod dense;
mod riccati;
#[cfg(test)]
mod tests;

pub use self::clarabel::{ClarabelQpSettings, ClarabelQpSolver, dense_to_sparse};
pub use self::dense::{ActiveConstraint, ActiveSide, DenseQpSettings, DenseQpSolver};
/// The small dense kernels of the Riccati recursion, shared by the condensing's factor.
pub(crate) use self::riccati::kernels;
pub use self::riccati::{
    Condenser, OcpQp, OcpQpDims, OcpQpSolution, PartialCondensingSolver, RiccatiSettings,
    RiccatiSolver, prefers_riccati, prefers_riccati_soft, riccati_block,
};

/// The condensed dense QP
///
/// ```text
/// minimise    1/2 z'Hz + g'z
/// subject to  lb  <= z   <= ub      (n simple bounds, entries may be +-inf)
///             lbA <= A z <= ubA     (m general rows, entries may be +-inf)
/// ```
///
/// A side equal to `-inf` / `+inf` is absent. `lb[i] == ub[i]` (or `lbA[i] == ubA[i]`) makes the
/// bound (row) an equality constraint. `H` must be symmetric positive definite; only its lower
/// triangle is read.
#[derive(Clone, Debug)]
pub struct DenseQp {
    /// Hessian, `n x n`, symmetric positive definite (only the lower triangle is read).
    pub H: Mat<f64>,
    /// Gradient, length `n`.
    pub g: Vec<f64>,
    /// Lower simple bounds, length `n` (`-inf` for none).
    pub lb: Vec<f64>,
    /// Upper simple bounds, length `n` (`+inf` for none).
    pub ub: Vec<f64>,
    /// General constraint matrix, `m x n`.
    pub A: Mat<f64>,
    /// Lower bounds of the general rows, length `m` (`-inf` for none).
    pub lbA: Vec<f64>,
    /// Upper bounds of the general rows, length `m` (`+inf` for none).
    pub ubA: Vec<f64>,
}

impl DenseQp {
    /// A QP with `n` variables and `m` general rows: all data zero, all bounds infinite.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            H: Mat::zeros(n, n),
            g: vec![0.0; n],
            lb: vec![f64::NEG_INFINITY; n],
            ub: vec![f64::INFINITY; n],
            A: Mat::zeros(m, n),
            lbA: vec![f64::NEG_INFINITY; m],
            ubA: vec![f64::INFINITY; m],
        }
    }

    /// Number of variables `n`.
    pub fn n(&self) -> usize {
        self.g.len()
    }

    /// Number of general rows `m`.
    pub fn m(&self) -> usize {
        self.lbA.len()
    }
}

/// Primal-dual solution of a [`DenseQp`], preallocated by [`QpSolution::new`].
///
/// Stationarity: `H z + g + y_bounds + A' y_constraints = 0`; see the [module docs](self) for
/// the signs.
#[derive(Clone, Debug, PartialEq)]
pub struct QpSolution {
    /// Primal solution, length `n`.
    pub z: Vec<f64>,
    /// Multipliers of the simple bounds, length `n`.
    pub y_bounds: Vec<f64>,
    /// Multipliers of the general rows, length `m`.
    pub y_constraints: Vec<f64>,
}

impl QpSolution {
    /// A zero solution for `n` variables and `m` general rows.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            z: vec![0.0; n],
            y_bounds: vec![0.0; n],
            y_constraints: vec![0.0; m],
        }
    }
}

/// Statistics of one QP solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QpStats {
    /// Active-set changes (dense solver) or interior-point iterations (Clarabel).
    pub iterations: usize,
}

/// Failure of a QP solve.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    /// The constraints admit no feasible point.
    #[error("the QP is infeasible")]
    Infeasible,
    /// The iteration limit was reached before a solution was found.
    #[error("QP iteration limit reached after {iterations} iterations")]
    IterationLimit {
        /// Iterations performed.
        iterations: usize,
    },
    /// The Hessian is not (numerically) positive definite: its Cholesky factorisation failed.
    #[error("the QP Hessian is not positive definite")]
    NotConvex,
    /// The solution violates its active constraints by more than the feasibility tolerance
    /// (relative to the row's scale), even after refinement: the active rows are nearly
    /// linearly dependent.
    #[error(
        "the QP solution violates its active rows by {residual:e} (relative): they are nearly dependent"
    )]
    Inaccurate {
        /// The largest relative violation.
        residual: f64,
    },
    /// Some problem data is NaN (or infinite where only finite values are allowed).
    #[error("non-finite QP data in {what}")]
    NonFinite {
        /// Which data field.
        what: &'static str,
    },
    /// A vector or matrix has a size that does not match the solver or the problem.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which data field.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        found: usize,
    },
    /// The backend failed for another reason.
    #[error("QP backend error: {message}")]
    Backend {
        /// Description from the backend.
        message: String,
    },
}

/// `Ok` if `what` has the `expected` size, [`QpError::DimensionMismatch`] otherwise.
fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), QpError> {
    if expected == found {
        Ok(())
    } else {
        Err(QpError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// An uncondensed sparse QP in triplet form, for the reference backend:
///
/// ```text
/// minimise    1/2 z'Pz + q'z
/// subject to  E z = e
///             lo <= G z <= hi      (entries may be +-inf: that side is dropped)
/// ```
///
/// Triplets are `(row, col, value)`; duplicates are summed. `P` is given by its **upper
/// triangle only** (`row <= col`); a strictly lower entry is rejected as invalid data. A row of
/// `G` with `lo == hi` is treated as an equality.
///
/// A row of `G` listed in `soft` is soft: `lo_i - s_i <= G_i z <= hi_i + s_i` with a slack
/// `s_i >= 0` of its own, which adds `l1 s_i + l2/2 s_i^2` to the cost (with `lo == hi`:
/// `|G_i z - lo_i| <= s_i`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SparseQp {
    /// Number of variables.
    pub n: usize,
    /// Number of equality rows (rows of `E`).
    pub n_eq: usize,
    /// Number of inequality rows (rows of `G`).
    pub n_ineq: usize,
    /// Upper triangle of the Hessian as `(row, col, value)` with `row <= col`.
    pub P: Vec<(usize, usize, f64)>,
    /// Linear cost, length `n`.
    pub q: Vec<f64>,
    /// Equality matrix `n_eq x n` as triplets.
    pub E: Vec<(usize, usize, f64)>,
    /// Equality right-hand side, length `n_eq`.
    pub e: Vec<f64>,
    /// Inequality matrix `n_ineq x n` as triplets.
    pub G: Vec<(usize, usize, f64)>,
    /// Lower bounds of `G z`, length `n_ineq` (`-inf` for none).
    pub lo: Vec<f64>,
    /// Upper bounds of `G z`, length `n_ineq` (`+inf` for none).
    pub hi: Vec<f64>,
    /// Soft rows of `G` as `(row, l1, l2)`, each row at most once, `l1, l2 >= 0` not both
    /// zero, at least one side finite (empty: every row hard).
    pub soft: Vec<(usize, f64, f64)>,
}

/// Primal-dual solution of a [`SparseQp`].
///
/// Stationarity: `P z + q + E' y_eq + G' y_ineq = 0`; `y_ineq` has the signs of the
/// [module docs](self).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SparseQpSolution {
    /// Primal solution, length `n`.
    pub z: Vec<f64>,
    /// Multipliers of the equality rows, length `n_eq`.
    pub y_eq: Vec<f64>,
    /// Multipliers of the inequality rows, length `n_ineq`; a soft row's satisfies
    /// `|y| <= l1 + l2 s`.
    pub y_ineq: Vec<f64>,
    /// Slacks of the inequality rows, length `n_ineq` (zero for the hard ones).
    pub slack: Vec<f64>,
}

impl SparseQpSolution {
    /// A zero solution for the given sizes.
    pub fn new(n: usize, n_eq: usize, n_ineq: usize) -> Self {
        Self {
            z: vec![0.0; n],
            y_eq: vec![0.0; n_eq],
            y_ineq: vec![0.0; n_ineq],
            slack: vec![0.0; n_ineq],
        }
    }
}
