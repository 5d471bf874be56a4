//! The trait that `ocp!` implements for every declared problem.
//!
//! All stage functions work on fixed-size nalgebra types, so the solver is monomorphised for the
//! problem's dimensions and every small block product is unrolled by the compiler.
#![allow(non_snake_case)]

use nalgebra::{SMatrix, SVector};

/// Where a path constraint of `subject_to` holds along the horizon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConstraintKind {
    /// Depends on controls only: holds for k = 0..N-1.
    Control,
    /// Depends on states (and params) only: holds for k = 1..N (x_0 is fixed).
    State,
    /// Depends on states and controls: holds for k = 0..N-1.
    Mixed,
    /// A row of `initial_constraints`: holds at k = 0 only, on the initial state.
    Initial,
}

impl ConstraintKind {
    /// Whether a constraint of this kind holds at stage `k` of a horizon of `n` steps. (With
    /// free initial states, the interior point also imposes a state row at `k = 0` when it
    /// depends on a free component of `x_0`.)
    pub const fn holds_at(self, k: usize, n: usize) -> bool {
        match self {
            Self::Control | Self::Mixed => k < n,
            Self::State => k >= 1 && k <= n,
            Self::Initial => k == 0,
        }
    }
}

/// Whether path row `r` of problem `P` holds at stage `k`: as its kind says, and at `k = 0`
/// also a state row that depends on a free component of `x_0` (which is then a variable).
pub(crate) fn row_holds<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    r: usize,
    k: usize,
) -> bool
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    match P::CONSTRAINT_KINDS[r] {
        ConstraintKind::State if k == 0 => {
            (0..NX).any(|j| P::CX_PATTERN[r][j] && P::FREE_INITIAL[j])
        }
        kind => kind.holds_at(k, P::N),
    }
}

/// A constraint that is a plain bound on one decision variable (`v in lo..=hi` with `v` a control
/// or a state), which the QP treats as a simple bound rather than a general row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimpleBound {
    /// Not a simple bound: a general constraint row.
    No,
    /// Bound on state component `i`.
    State(usize),
    /// Bound on control component `i`.
    Control(usize),
}

/// A nonlinear optimal control problem in the form the solver consumes:
///
/// ```text
/// minimise    sum_{k<N} l(x_k, u_k, p_k) + m(x_N, p_N)
/// subject to  x_{k+1} = F(x_k, u_k, p_k)                  k = 0..N-1
///             lo(p_k) <= g(x_k, u_k, p_k) <= hi(p_k)      per row, at the stages of its kind
///             lo_N(p_N) <= g_N(x_N, p_N) <= hi_N(p_N)
/// ```
///
/// `NX`, `NU`, `NP` are the numbers of states, controls and params, `NC` the number of path
/// constraint rows and `NT` the number of terminal constraint rows. One-sided bounds are
/// `f64::INFINITY` / `f64::NEG_INFINITY`. Implemented by `ocp!`; implement it by hand only for
/// tests.
///
/// The functions that fill Jacobians, gradients and Hessians write only the structurally
/// nonzero entries (those of the `*_PATTERN` constants, and the nonzero entries of the cost
/// derivatives): pass buffers that are zero elsewhere, and use each buffer with one function
/// only. The path constraints at stage `N` are evaluated with a zero control; only their
/// [`ConstraintKind::State`] rows hold there.
pub trait Problem<
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>
{
    /// Number of shooting intervals.
    const N: usize;
    /// Length of one interval in seconds.
    const DT: f64;
    /// Names of the states, in layout order (`x[1]` for family members).
    const STATE_NAMES: [&'static str; NX];
    /// Names of the controls, in layout order.
    const CONTROL_NAMES: [&'static str; NU];
    /// Names of the params, in layout order.
    const PARAM_NAMES: [&'static str; NP];
    /// Where each path constraint row holds.
    const CONSTRAINT_KINDS: [ConstraintKind; NC];
    /// Which path constraint rows are simple bounds on one variable.
    const SIMPLE_BOUNDS: [SimpleBound; NC];
    /// Which terminal constraint rows are simple bounds on one state.
    const TERMINAL_SIMPLE_BOUNDS: [SimpleBound; NT];
    /// Structural sparsity of `dF/dx`: `A_PATTERN[i][j]` is false when the entry is zero for
    /// every input.
    const A_PATTERN: [[bool; NX]; NX];
    /// Structural sparsity of `dF/du`.
    const B_PATTERN: [[bool; NU]; NX];
    /// Structural sparsity of `dg/dx`.
    const CX_PATTERN: [[bool; NX]; NC];
    /// Structural sparsity of `dg/du`.
    const CU_PATTERN: [[bool; NU]; NC];
    /// Whether the stage and terminal cost Hessians are constant (quadratic costs).
    const CONSTANT_COST_HESSIAN: bool;
    /// Whether [`stage_lagrangian_hess`](Self::stage_lagrangian_hess) and
    /// [`terminal_lagrangian_hess`](Self::terminal_lagrangian_hess) are the exact Hessians of
    /// the Lagrangian (declared with `hessian exact;`) rather than the cost Hessians. Full SQP
    /// uses them with [`HessianApprox::Exact`](crate::HessianApprox::Exact); with the default
    /// Gauss-Newton Hessian (and in the real-time iteration) it uses the cost Hessian only.
    const EXACT_HESSIAN: bool = false;
    /// Structural sparsity of the stage cost Hessian block `Q` (with `EXACT_HESSIAN`, of the
    /// Lagrangian Hessian, a superset).
    const Q_PATTERN: [[bool; NX]; NX] = [[true; NX]; NX];
    /// Structural sparsity of the stage Hessian block `S` (`NU x NX`).
    const S_PATTERN: [[bool; NX]; NU] = [[true; NX]; NU];
    /// Structural sparsity of the stage Hessian block `R`.
    const R_PATTERN: [[bool; NU]; NU] = [[true; NU]; NU];
    /// Structural sparsity of the terminal Hessian.
    const QN_PATTERN: [[bool; NX]; NX] = [[true; NX]; NX];
    /// Which path constraint rows are soft (`, soft(…)` in the DSL): row `i` becomes
    /// `lo - s <= g <= hi + s` with a slack `s >= 0` of its stage, priced by
    /// `l1 s + l2/2 s^2` in that stage's cost (weights from [`soft_weights`](Self::soft_weights)).
    const SOFT: [bool; NC] = [false; NC];
    /// Which terminal constraint rows are soft.
    const TERMINAL_SOFT: [bool; NT] = [false; NT];
    /// Each path row as written in the model (loop variables' values in parentheses), for
    /// failure reports.
    const CONSTRAINT_TEXT: [&'static str; NC] = [""; NC];
    /// Each terminal row as written in the model.
    const TERMINAL_CONSTRAINT_TEXT: [&'static str; NT] = [""; NT];
    /// Which components of `x_0` are variables of the optimisation rather than measured: all
    /// of them for a problem with `initial_constraints`, else its globals and free final time.
    /// A problem with any is a trajectory optimisation, solved by the interior point.
    const FREE_INITIAL: [bool; NX] = [false; NX];
    /// The states that carry the problem's globals (`globals [..]`): constant along the
    /// horizon, their initial values free.
    const GLOBALS: &'static [usize] = &[];
    /// The state that carries the free final time `T` (`time free in lo..=hi;`), if any.
    const TIME: Option<usize> = None;
    /// Whether the dynamics are a discrete map (`dynamics discrete { … }`) rather than an
    /// integrated ODE.
    const DISCRETE: bool = false;
    /// The length of each interval on a nonuniform grid (`dt [..];` or
    /// `dt geometric(first, ratio);`), one per interval; empty on a uniform grid of `DT`
    /// (and with `dt h;`, an interval read from a param). On a nonuniform grid the stage
    /// functions have a form for stage `k` (`*_at`), and the plain forms are those of interval 0.
    const GRID: &'static [f64] = &[];
    /// The param that holds each stage's interval (`dt h;` with `h` a param), if any.
    const DT_PARAM: Option<usize> = None;

    /// Discrete dynamics `F(x, u, p)` over one interval with the declared integrator.
    fn dynamics(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> SVector<f64, NX>;

    /// Discrete dynamics and their exact sensitivities `A = dF/dx`, `B = dF/du`.
    fn dynamics_sens(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        next: &mut SVector<f64, NX>,
        A: &mut SMatrix<f64, NX, NX>,
        B: &mut SMatrix<f64, NX, NU>,
    );

    /// For an implicit integrator (`gauss`, `radau`), why the step from `(x, u)` fails, if it
    /// does: [`dynamics`](Self::dynamics) and [`dynamics_sens`](Self::dynamics_sens) then
    /// return NaN, and the solver calls this to report
    /// [`Error::IntegratorFailed`](crate::Error::IntegratorFailed). `None` for explicit
    /// integrators and maps.
    fn dynamics_failure(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> Option<crate::integrator::StepFailure> {
        let _ = (x, u, p);
        None
    }

    /// Stage cost `l(x, u, p)`.
    fn stage_cost(x: &SVector<f64, NX>, u: &SVector<f64, NU>, p: &SVector<f64, NP>) -> f64;

    /// Stage cost with its gradient; returns the cost.
    fn stage_cost_grad(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        gx: &mut SVector<f64, NX>,
        gu: &mut SVector<f64, NU>,
    ) -> f64;

    /// Exact stage cost Hessian blocks `Q = l_xx`, `S = l_ux`, `R = l_uu`.
    fn stage_cost_hess(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
    );

    /// Hessian blocks of the stage Lagrangian `l + lam' F + mu' g` with the multipliers `lam`
    /// of the dynamics (of `x_{k+1}`) and `mu` of the path rows. Without `EXACT_HESSIAN` this is
    /// the cost Hessian, the Gauss-Newton choice.
    #[allow(clippy::too_many_arguments)]
    fn stage_lagrangian_hess(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        lam: &SVector<f64, NX>,
        mu: &SVector<f64, NC>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
    ) {
        let _ = (lam, mu);
        Self::stage_cost_hess(x, u, p, Q, S, R);
    }

    /// [`dynamics`](Self::dynamics) over the interval of stage `k`.
    fn dynamics_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> SVector<f64, NX> {
        let _ = k;
        Self::dynamics(x, u, p)
    }

    /// [`dynamics_sens`](Self::dynamics_sens) over the interval of stage `k`.
    fn dynamics_sens_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        next: &mut SVector<f64, NX>,
        A: &mut SMatrix<f64, NX, NX>,
        B: &mut SMatrix<f64, NX, NU>,
    ) {
        let _ = k;
        Self::dynamics_sens(x, u, p, next, A, B)
    }

    /// [`dynamics_failure`](Self::dynamics_failure) over the interval of stage `k`.
    fn dynamics_failure_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> Option<crate::integrator::StepFailure> {
        let _ = k;
        Self::dynamics_failure(x, u, p)
    }

    /// [`stage_cost`](Self::stage_cost) of stage `k`: on a nonuniform grid weighted by the
    /// stage's interval over the first (`dt_k / dt_0`), so that the sum approximates the same
    /// integral as on a uniform grid of step `dt_0`.
    fn stage_cost_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
    ) -> f64 {
        let _ = k;
        Self::stage_cost(x, u, p)
    }

    /// [`stage_cost_grad`](Self::stage_cost_grad) of stage `k`.
    fn stage_cost_grad_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        gx: &mut SVector<f64, NX>,
        gu: &mut SVector<f64, NU>,
    ) -> f64 {
        let _ = k;
        Self::stage_cost_grad(x, u, p, gx, gu)
    }

    /// [`stage_cost_hess`](Self::stage_cost_hess) of stage `k`.
    fn stage_cost_hess_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
    ) {
        let _ = k;
        Self::stage_cost_hess(x, u, p, Q, S, R)
    }

    /// [`stage_lagrangian_hess`](Self::stage_lagrangian_hess) of stage `k`.
    #[allow(clippy::too_many_arguments)]
    fn stage_lagrangian_hess_at(
        k: usize,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        lam: &SVector<f64, NX>,
        mu: &SVector<f64, NC>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
    ) {
        let _ = k;
        Self::stage_lagrangian_hess(x, u, p, lam, mu, Q, S, R)
    }

    /// Hessian of the terminal Lagrangian `m + mu' g(x, 0) + mu_t' g_N` (the path rows that
    /// hold at `N` and the terminal rows). Without `EXACT_HESSIAN`, the terminal cost Hessian.
    fn terminal_lagrangian_hess(
        x: &SVector<f64, NX>,
        p: &SVector<f64, NP>,
        mu: &SVector<f64, NC>,
        mu_t: &SVector<f64, NT>,
        Q: &mut SMatrix<f64, NX, NX>,
    ) {
        let _ = (mu, mu_t);
        Self::terminal_cost_hess(x, p, Q);
    }

    /// Whether some row is not linear: then [`stage_rows_hess`](Self::stage_rows_hess) and
    /// [`terminal_rows_hess`](Self::terminal_rows_hess) give the rows' curvature, whose convex
    /// part the Gauss-Newton Hessian takes.
    const ROW_CURVATURE: bool = false;

    /// Hessian blocks of `mu' g(x, u)`, the path rows weighted by their multipliers, written
    /// into `Q`, `S`, `R` at their structural nonzeros (the rest is left: the caller zeroes the
    /// blocks). Without
    /// [`ROW_CURVATURE`](Self::ROW_CURVATURE), nothing.
    #[allow(clippy::too_many_arguments)]
    fn stage_rows_hess(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        mu: &SVector<f64, NC>,
        Q: &mut SMatrix<f64, NX, NX>,
        S: &mut SMatrix<f64, NU, NX>,
        R: &mut SMatrix<f64, NU, NU>,
    ) {
        let _ = (x, u, p, mu, Q, S, R);
    }

    /// Hessian of `mu' g(x, 0) + mu_t' g_N(x)` at the last node (the path rows that hold there
    /// and the terminal rows), written as [`stage_rows_hess`](Self::stage_rows_hess) writes.
    fn terminal_rows_hess(
        x: &SVector<f64, NX>,
        p: &SVector<f64, NP>,
        mu: &SVector<f64, NC>,
        mu_t: &SVector<f64, NT>,
        Q: &mut SMatrix<f64, NX, NX>,
    ) {
        let _ = (x, p, mu, mu_t, Q);
    }

    /// Terminal cost `m(x, p)`.
    fn terminal_cost(x: &SVector<f64, NX>, p: &SVector<f64, NP>) -> f64;

    /// Terminal cost with its gradient; returns the cost.
    fn terminal_cost_grad(
        x: &SVector<f64, NX>,
        p: &SVector<f64, NP>,
        gx: &mut SVector<f64, NX>,
    ) -> f64;

    /// Exact terminal cost Hessian.
    fn terminal_cost_hess(x: &SVector<f64, NX>, p: &SVector<f64, NP>, Q: &mut SMatrix<f64, NX, NX>);

    /// Path constraint values `g(x, u, p)`.
    fn constraints(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        g: &mut SVector<f64, NC>,
    );

    /// Path constraint values and Jacobians `Cx = dg/dx`, `Cu = dg/du`.
    fn constraints_jac(
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        p: &SVector<f64, NP>,
        g: &mut SVector<f64, NC>,
        Cx: &mut SMatrix<f64, NC, NX>,
        Cu: &mut SMatrix<f64, NC, NU>,
    );

    /// Path constraint bounds, which may depend on the params.
    fn constraint_bounds(
        p: &SVector<f64, NP>,
        lo: &mut SVector<f64, NC>,
        hi: &mut SVector<f64, NC>,
    );

    /// Terminal constraint values `g_N(x, p)`.
    fn terminal_constraints(x: &SVector<f64, NX>, p: &SVector<f64, NP>, g: &mut SVector<f64, NT>);

    /// Terminal constraint values and Jacobian.
    fn terminal_constraints_jac(
        x: &SVector<f64, NX>,
        p: &SVector<f64, NP>,
        g: &mut SVector<f64, NT>,
        Cx: &mut SMatrix<f64, NT, NX>,
    );

    /// Terminal constraint bounds.
    fn terminal_constraint_bounds(
        p: &SVector<f64, NP>,
        lo: &mut SVector<f64, NT>,
        hi: &mut SVector<f64, NT>,
    );

    /// The weights `l1` (of the slack) and `l2` (of half its square) of the soft path rows,
    /// which may depend on the params; 0 for hard rows. Each soft row needs `l1 > 0` or
    /// `l2 > 0`, both finite and non-negative (checked by the solver).
    fn soft_weights(p: &SVector<f64, NP>, l1: &mut SVector<f64, NC>, l2: &mut SVector<f64, NC>) {
        let _ = p;
        l1.fill(0.0);
        l2.fill(0.0);
    }

    /// The weights of the soft terminal rows, as [`soft_weights`](Self::soft_weights).
    fn terminal_soft_weights(
        p: &SVector<f64, NP>,
        l1: &mut SVector<f64, NT>,
        l2: &mut SVector<f64, NT>,
    ) {
        let _ = p;
        l1.fill(0.0);
        l2.fill(0.0);
    }
}

/// The error for non-finite dynamics (`what`) at stage `k`: the implicit integrator's failure
/// if it failed there, else [`Error::ModelNonFinite`](crate::Error::ModelNonFinite).
pub(crate) fn dynamics_error<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
>(
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    p: &SVector<f64, NP>,
    what: &'static str,
    stage: usize,
) -> crate::Error
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    match P::dynamics_failure_at(stage, x, u, p) {
        Some(f) if what.starts_with("dynamics") => crate::Error::IntegratorFailed {
            stage,
            step: f.step,
            residual: f.residual,
            singular: f.singular,
        },
        _ => crate::Error::ModelNonFinite { what, stage },
    }
}
