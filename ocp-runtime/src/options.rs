//! Solver options.

use crate::error::Error;

/// Which QP backend solves the SQP subproblems. All give the same QP solution (to about
/// `1e-8`) on the same data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum QpBackend {
    /// `Dense` or `Riccati`, whichever is faster for the problem's dimensions by the rule of
    /// [`qp::prefers_riccati`](crate::qp::prefers_riccati) (the default); with
    /// [`HessianApprox::Exact`] it is `Dense`. The rule was fitted to cold QPs; in closed loop
    /// the dense backend gains more, since its active set is warm-started across updates, so
    /// the rule keeps `Dense` wherever the two are close. A problem with soft rows has a rule of
    /// its own, [`qp::prefers_riccati_soft`](crate::qp::prefers_riccati_soft): the slack columns
    /// make the dense QP dearer, and `Riccati` wins from about a third of the hard rule's
    /// horizon (see [`resolve_for`](Self::resolve_for)). The measurements behind both rules are
    /// in the repository's
    /// [`docs/performance.md`](../docs/performance.md#the-rules-of-qpbackendauto).
    #[default]
    Auto,
    /// The native dense solver on the condensed QP (dual active set, warm-started).
    Dense,
    /// The Riccati interior point on the stage-wise QP ([`crate::qp::RiccatiSolver`]):
    /// `O(N (NX + NU)^3)` per iteration, blocks of [`SqpOptions::qp_block`] stages condensed
    /// into one ([`crate::qp::PartialCondensingSolver`]).
    Riccati,
    /// Clarabel on the sparse uncondensed QP: the reference.
    Clarabel,
}

impl QpBackend {
    /// As [`resolve`](Self::resolve), for a problem with soft rows if `soft`: then `Auto`
    /// follows the rule measured on soft problems,
    /// [`qp::prefers_riccati_soft`](crate::qp::prefers_riccati_soft) (`rows` counting each
    /// soft row once); with [`HessianApprox::Exact`] it is `Dense`.
    pub fn resolve_for(
        self,
        n: usize,
        nx: usize,
        nu: usize,
        rows: usize,
        hessian: HessianApprox,
        soft: bool,
    ) -> QpBackend {
        match self {
            QpBackend::Auto if soft && hessian == HessianApprox::GaussNewton => {
                if crate::qp::prefers_riccati_soft(n, nx, nu, rows) {
                    QpBackend::Riccati
                } else {
                    QpBackend::Dense
                }
            }
            other => other.resolve(n, nx, nu, rows, hessian),
        }
    }

    /// The backend used for a horizon of `n` stages, `nx` states, `nu` controls and `rows`
    /// general QP rows (path rows over all stages plus terminal rows), with the Hessian
    /// `hessian`: `Auto` resolved, any other choice as it is.
    pub fn resolve(
        self,
        n: usize,
        nx: usize,
        nu: usize,
        rows: usize,
        hessian: HessianApprox,
    ) -> QpBackend {
        match self {
            QpBackend::Auto if hessian == HessianApprox::Exact => QpBackend::Dense,
            QpBackend::Auto if crate::qp::prefers_riccati(n, nx, nu, rows) => QpBackend::Riccati,
            QpBackend::Auto => QpBackend::Dense,
            other => other,
        }
    }
}

/// The method of [`Solver::solve`](crate::Solver::solve).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// SQP for problems whose initial state is measured (MPC), the interior point for those
    /// with free initial components (`initial_constraints`, globals, free final time): the
    /// default.
    #[default]
    Auto,
    /// Multiple-shooting SQP with condensed QPs: fast from a warm start; needs a measured
    /// initial state.
    Sqp,
    /// The primal-dual interior point on the OCP structure (IPOPT's filter line search, a
    /// Riccati recursion that eliminates the stage equalities): robust from cold starts, the
    /// method for trajectory optimisation.
    InteriorPoint,
}

impl Algorithm {
    /// The method used for a problem with free initial components if `free_initial`.
    pub fn resolve(self, free_initial: bool) -> Algorithm {
        match self {
            Algorithm::Auto if free_initial => Algorithm::InteriorPoint,
            Algorithm::Auto => Algorithm::Sqp,
            other => other,
        }
    }
}

/// How the QP Hessian of full SQP treats the curvature of the dynamics and constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum HessianApprox {
    /// The exact cost Hessian (the default), convexified where it is not, plus the convex part
    /// of the rows' curvature at their multipliers (all of it for a convex row at an active
    /// upper bound, such as a speed limit on a sum of squares; none for a concave one, such as
    /// a distance kept from an obstacle); the dynamics' curvature is left out. Every QP is
    /// convex; the convergence is linear where the left-out curvature matters.
    #[default]
    GaussNewton,
    /// The exact Hessian of the Lagrangian (the problem must declare `hessian exact;`; dense
    /// backend only) once the QP's active set has settled, plus `rho c c'` for every active row
    /// `c`, which leaves the step of that active set unchanged and makes the condensed Hessian
    /// positive definite (`rho` grows tenfold until it is). Gauss-Newton before, and if `rho`
    /// runs out of range. Superlinear local convergence; the real-time iteration keeps
    /// Gauss-Newton.
    Exact,
}

/// Options of the SQP solver: a plain struct with public fields.
///
/// The solver checks them with [`validate`](Self::validate) when it is made:
/// `P::try_solver_with` ([`Solver::try_new`](crate::Solver::try_new)) returns the error;
/// `P::solver_with`, which cannot fail, keeps it as the `Err` of every call that can fail
/// (`set_*`, `solve`, `rti_feedback`, `kkt`), and `rti_prepare` leaves it to `rti_feedback`.
///
/// ```
/// use ocp_runtime::SqpOptions;
/// let o = SqpOptions { tol: 1e-8, ..Default::default() };
/// assert!(o.validate().is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SqpOptions {
    /// KKT tolerance: stationarity, primal feasibility and complementarity (default 1e-6).
    pub tol: f64,
    /// Maximum number of SQP iterations of `solve` (default 100).
    pub max_iter: usize,
    /// QP backend (default: [`QpBackend::Auto`]).
    pub qp: QpBackend,
    /// Smallest eigenvalue kept when a stage Hessian block is regularised (default 1e-8; at
    /// most 1).
    pub regularization: f64,
    /// Armijo constant of the line search (default 1e-4).
    pub armijo: f64,
    /// Step shrink factor of the line search (default 0.5).
    pub backtrack: f64,
    /// Smallest step length before the line search gives up and takes it (default 1e-8).
    pub min_step: f64,
    /// Maximum number of active-set changes of one dense QP (default 0: `10 (n + m) + 100`,
    /// with `n = N * NU` QP variables and `m` general rows).
    pub qp_max_iter: usize,
    /// Constraint screening of the dense QP: a row whose value at the linearisation point lies
    /// farther than this from both of its bounds is left out of the condensed QP and only
    /// checked against the QP's solution; a violated row is added and the QP solved again from
    /// its active set, so the step is the same. `f64::INFINITY` keeps every row (default 0.3).
    pub screening: f64,
    /// QP Hessian of full SQP (default: Gauss-Newton); with the interior point, `Exact` takes
    /// the exact Lagrangian Hessian (the problem must declare `hessian exact;`), inertia
    /// corrected, and `GaussNewton` the cost's and the rows' curvature, inertia corrected.
    pub hessian: HessianApprox,
    /// The method of `solve` (default: [`Algorithm::Auto`]).
    pub algorithm: Algorithm,
    /// Stages per block of the Riccati backend's partial condensing
    /// ([`qp::PartialCondensingSolver`](crate::qp::PartialCondensingSolver)): 1 solves the
    /// stage-wise QP as it is; the default 0 chooses by the measured rule
    /// [`qp::riccati_block`](crate::qp::riccati_block).
    pub qp_block: usize,
}

impl Default for SqpOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_iter: 100,
            qp: QpBackend::Auto,
            regularization: 1e-8,
            armijo: 1e-4,
            backtrack: 0.5,
            min_step: 1e-8,
            qp_max_iter: 0,
            screening: 0.3,
            hessian: HessianApprox::GaussNewton,
            algorithm: Algorithm::Auto,
            qp_block: 0,
        }
    }
}

impl SqpOptions {
    /// The options for trajectory optimisation from a cold start: the interior point with the
    /// exact Hessian (declare `hessian exact;` in the problem), tolerance `1e-8`, up to 1000
    /// iterations.
    ///
    /// ```
    /// use ocp_runtime::{Algorithm, SqpOptions};
    /// let o = SqpOptions::trajectory();
    /// assert_eq!(o.algorithm, Algorithm::InteriorPoint);
    /// assert!(o.validate().is_ok());
    /// ```
    pub fn trajectory() -> Self {
        Self {
            tol: 1e-8,
            max_iter: 1000,
            hessian: HessianApprox::Exact,
            algorithm: Algorithm::InteriorPoint,
            ..Self::default()
        }
    }

    /// Checks every field (see the [type's docs](Self) for when the solver calls it).
    pub fn validate(&self) -> Result<(), Error> {
        let bad =
            |field: &'static str, reason: &'static str| Err(Error::InvalidOption { field, reason });
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return bad("tol", "must be positive and finite");
        }
        if self.max_iter == 0 {
            return bad("max_iter", "must be at least 1");
        }
        if !(self.regularization > 0.0 && self.regularization <= 1.0) {
            return bad("regularization", "must lie in (0, 1]");
        }
        if !(self.armijo > 0.0 && self.armijo < 0.5) {
            return bad("armijo", "must lie in (0, 0.5)");
        }
        if !(self.backtrack > 0.0 && self.backtrack < 1.0) {
            return bad("backtrack", "must lie in (0, 1)");
        }
        if !(self.min_step > 0.0 && self.min_step < 1.0) {
            return bad("min_step", "must lie in (0, 1)");
        }
        if self.screening.is_nan() || self.screening < 0.0 {
            return bad("screening", "must be non-negative");
        }
        if self.hessian == HessianApprox::Exact
            && self.algorithm != Algorithm::InteriorPoint
            && matches!(self.qp, QpBackend::Clarabel | QpBackend::Riccati)
        {
            return bad("hessian", "the exact Hessian needs the dense QP backend");
        }
        Ok(())
    }
}
