//! Native dense QP solver: a dual active-set method of Goldfarb–Idnani type.
//!
//! # Method
//!
//! Every side of a bound or row is a one-sided constraint `n'z >= b` (`n = a, b = lb` for a lower
//! side, `n = -a, b = -ub` for an upper side); equalities are added first and never dropped. The
//! iteration starts from the unconstrained minimiser `-H^{-1} g` and repeatedly adds a violated
//! constraint, taking primal-dual steps and dropping a blocking active constraint when its
//! multiplier reaches zero, as in Goldfarb & Idnani (1983). Every iterate minimises the
//! objective subject to its active set with non-negative multipliers, so the first
//! primal-feasible iterate is optimal; a violated constraint that is linearly dependent on the
//! active set with no active multiplier able to decrease proves infeasibility.
//!
//! # Factorisation
//!
//! With the Cholesky factor `H = L L'` (computed here, or given by the condensing, which gets it
//! from its backward recursion) and `N` the matrix of active normals, the solver keeps the
//! thin QR factorisation `L^{-1} N = Q1 R` (`Q1` orthonormal `n x q`, `R` upper triangular). This
//! is Goldfarb–Idnani's `J = L^{-T} [Q1 Q2]` with the null-space part `Q2` left implicit: a new
//! normal costs one triangular solve `w = L^{-1} n` (for a simple bound only the trailing part of
//! a column of `L^{-1}`, no mat-vec) and the split `d = Q1'w`, `u = w - Q1 d` (classical
//! Gram–Schmidt, repeated when cancellation is severe); the primal step is `u` in the scaled
//! variables `y = L' x`, so steps need no triangular solve, and `R^{-1} d` is the dual step.
//! Dropping a constraint restores `R` with Givens rotations on the rows of `R` and the columns of
//! `Q1`. Compared with an explicit `J` this avoids forming `L^{-T}` (another `n^3/3` flops) and
//! touches `n x q` instead of `n x n` data per step.
//!
//! # Pricing
//!
//! Bounds are checked every iteration (`O(n)`). For the rows, a full evaluation of `A x` (one
//! mat-vec) picks the most violated constraint, violation scaled by the row norm, and keeps the
//! rows with the smallest scaled slack as a watch list; the next iterations only price the
//! watch list (one dot product per row, against a row-major copy of `A` made on first use) as
//! long as it yields a violation of at least a fraction of the last full evaluation's. A full
//! evaluation finds nothing violated before the solver stops, so the termination test is exact.
//!
//! # Initial active set and warm start
//!
//! Equalities, and for [`DenseQpSolver::solve_warm`] the inequalities of the warm-start set, are
//! factorised before the iteration starts, as a block when there are at least 8 of them: one
//! multi-right-hand-side triangular solve `Y = L^{-1} N` and Cholesky QR (`Y'Y = R'R`,
//! `Q1 = Y R^{-1}`, repeated if a probe shows `Q1` is not orthonormal to rounding error). If the
//! Gram matrix reveals near dependence, the constraints are added one at a time instead, skipping
//! dependent ones (dependent equalities must be consistent, else the QP is infeasible). The
//! equality-constrained minimiser over that set is computed, warm-start constraints with a
//! negative multiplier are dropped one at a time, and the dual iteration continues from there.
//!
//! All memory is allocated by [`DenseQpSolver::new`]; the solves allocate nothing.
//!
//! After the last step `z` and the multipliers are recomputed from the factorisation of the
//! final active set, so stationarity and the active constraints hold to rounding error.
#![allow(non_snake_case)]

mod active_set;
mod factor;
mod pricing;
mod update;

/// Test statistics of this thread's solves: block factorisations of the initial active set
/// that succeeded, fell back to one constraint at a time, or needed a second pass.
#[cfg(test)]
pub(crate) mod stats {
    use std::cell::Cell;

    thread_local! {
        static BLOCK_PATHS: Cell<[usize; 3]> = const { Cell::new([0; 3]) };
    }

    /// Counts one event of kind `path`.
    pub fn note(path: usize) {
        BLOCK_PATHS.with(|c| {
            let mut v = c.get();
            v[path] += 1;
            c.set(v);
        });
    }

    /// The counts since the last call, which resets them.
    pub fn take() -> [usize; 3] {
        BLOCK_PATHS.with(|c| c.replace([0; 3]))
    }
}

use faer::dyn_stack::MemBuffer;
use faer::linalg::cholesky::llt::factor::{LltParams, cholesky_in_place_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, ColMut, ColRef, Conj, Mat, Par, Spec};

use super::{DenseQp, QpError, QpSolution, QpStats};

/// Marker for "not in the active set".
const NONE: usize = usize::MAX;
/// Length of the watch list of `find_violated`.
const WATCH: usize = 48;
/// `find_violated` falls back to a full evaluation when the best watch-listed violation is below
/// this fraction of the largest violation at the last full evaluation.
const WATCH_RATIO: f64 = 0.3;
/// Initial sets (equalities and warm start) of at least this size are factorised as a block.
const BLOCK_MIN: usize = 8;
/// Re-orthogonalise when `|u|^2 < REORTH |w|^2`: one Gram–Schmidt pass leaves `u` off
/// orthogonal by about `eps |w| / |u|`, harmless unless `|u| << |w|`.
const REORTH: f64 = 1e-4;

/// Which side of a bound or row is active.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ActiveSide {
    /// The lower bound holds with equality.
    Lower,
    /// The upper bound holds with equality.
    Upper,
    /// An equality constraint (`lb == ub`).
    Equality,
}

/// One active constraint of a [`DenseQp`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ActiveConstraint {
    /// `0..n` for the simple bound on variable `index`, `n..n + m` for general row `index - n`.
    pub index: usize,
    /// Which side is active.
    pub side: ActiveSide,
}

/// Settings of [`DenseQpSolver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseQpSettings {
    /// Maximum number of active-set changes; `None` means `10 * (n + m) + 10`.
    pub max_iter: Option<usize>,
    /// Feasibility tolerance: a side `a'z <= b` counts as violated when
    /// `a'z - b > feas_tol * (|a| + |b|)` (`|a|` the Euclidean row norm, 1 for a bound).
    pub feas_tol: f64,
    /// Relative tolerance for linear dependence: a new normal is dependent on the active ones
    /// when the part of `L^{-1} n` orthogonal to them is below `dep_tol * |L^{-1} n|`.
    pub dep_tol: f64,
    /// A negative inequality multiplier of the final (or warm-started) active set above
    /// `-dual_tol * (1 + max |multiplier|)` is rounding noise and clamped to zero; a more
    /// negative one is dropped from the active set.
    pub dual_tol: f64,
}

impl Default for DenseQpSettings {
    fn default() -> Self {
        Self {
            max_iter: None,
            feas_tol: 1e-9,
            dep_tol: 1e-10,
            dual_tol: 1e-9,
        }
    }
}

/// Dual active-set (Goldfarb–Idnani) solver for [`DenseQp`]s of `n` variables and up to `m`
/// general rows (the row count may change from one solve to the next).
///
/// ```
/// use ocp_runtime::qp::{DenseQp, DenseQpSettings, DenseQpSolver, QpSolution};
/// // minimise 1/2 |z|^2 - z0  subject to  z0 <= 0.5
/// let mut qp = DenseQp::new(2, 0);
/// qp.H[(0, 0)] = 1.0;
/// qp.H[(1, 1)] = 1.0;
/// qp.g[0] = -1.0;
/// qp.ub[0] = 0.5;
/// let mut solver = DenseQpSolver::new(2, 0, DenseQpSettings::default());
/// let mut sol = QpSolution::new(2, 0);
/// solver.solve(&qp, &mut sol).unwrap();
/// assert!((sol.z[0] - 0.5).abs() < 1e-12);
/// assert!((sol.y_bounds[0] - 0.5).abs() < 1e-12); // upper bound active: y >= 0
/// ```
pub struct DenseQpSolver {
    n: usize,
    /// Largest number of general rows.
    m_max: usize,
    /// General rows of the QP being solved (at most `m_max`).
    rows: usize,
    settings: DenseQpSettings,
    /// Cholesky factor of `H` (lower triangle, strict upper part zero).
    L: Mat<f64>,
    /// Whether `L` was given by the caller ([`factor_mut`](Self::factor_mut)) for the QPs to
    /// come, so that `H` is neither read nor factorised.
    factor_given: bool,
    /// First `q` columns: orthonormal `Q1` with `L^{-1} N = Q1 R`.
    Q: Mat<f64>,
    /// Leading `q x q` block: upper triangular `R`.
    R: Mat<f64>,
    /// Scratch `n x n` (Gram matrices of the block factorisation).
    G: Mat<f64>,
    /// Initial active set (equalities, then warm-start inequalities) before factorisation.
    init: Vec<ActiveConstraint>,
    chol_mem: MemBuffer,
    /// Ends of the diagonal blocks of `H` (one block `0..n` by default).
    block_ends: Vec<usize>,
    /// `A'` (`n x m`): the rows of `A` as contiguous columns (valid when `at_valid`).
    At: Mat<f64>,
    at_valid: bool,
    /// Current iterate in the scaled space, `y = L' x`.
    y: Vec<f64>,
    /// Current iterate `x = L^{-T} y` (valid when `x_fresh`).
    x: Vec<f64>,
    x_fresh: bool,
    /// `A x` at the last full evaluation.
    ax: Vec<f64>,
    /// Scaled slack `min(slack) / |a_i|` of row `i` at `x_ref` (negative if violated).
    kappa: Vec<f64>,
    /// Rows to price between full evaluations: the `n_watch` rows with the smallest `kappa` at
    /// the last full evaluation (first `n_watch` entries; the rest is scratch).
    watch: Vec<usize>,
    n_watch: usize,
    last_score: f64,
    ref_valid: bool,
    /// `L^{-1} g`.
    gt: Vec<f64>,
    /// `L^{-1} n_p` of the constraint being added.
    w: Vec<f64>,
    /// Part of `w` orthogonal to `Q1`: the primal step direction in the scaled space.
    uv: Vec<f64>,
    /// `Q1' w`.
    d: Vec<f64>,
    /// Dual step direction `R^{-1} d`.
    r: Vec<f64>,
    tmp: Vec<f64>,
    /// Multipliers of the active set (Goldfarb–Idnani sign: `u >= 0` for inequalities).
    mult: Vec<f64>,
    /// Active set, first `q` entries: equalities first (`n_eq` of them), then inequalities.
    act: Vec<ActiveConstraint>,
    q: usize,
    n_eq: usize,
    /// Position in `act` of each bound / row, or `NONE`.
    pos: Vec<usize>,
    /// Euclidean norms of the rows of `A`.
    rnorm: Vec<f64>,
    /// Equalities found linearly dependent on earlier ones (checked for consistency).
    dep_eq: Vec<usize>,
    n_dep_eq: usize,
    /// Warm-start active set (inequalities of the last successful solve).
    warm: Vec<ActiveConstraint>,
    n_warm: usize,
}

impl core::fmt::Debug for DenseQpSolver {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DenseQpSolver")
            .field("n", &self.n)
            .field("m", &self.m_max)
            .field("settings", &self.settings)
            .field("active_set", &self.active_set())
            .finish_non_exhaustive()
    }
}

fn chol_params() -> Spec<LltParams, f64> {
    Spec::new(LltParams {
        recursion_threshold: 32,
        block_size: 64,
        ..faer::Auto::<f64>::auto()
    })
}

#[inline]
/// `X <- L^{-1} X`, or `X <- L^{-T} X` when `transposed`, for a block-diagonal
/// lower-triangular `L` (diagonal blocks ending at `ends`): each block alone, since the blocks
/// between them are zero.
fn solve_blocks(
    L: faer::MatRef<'_, f64>,
    ends: &[usize],
    mut X: faer::MatMut<'_, f64>,
    transposed: bool,
) {
    let mut start = 0;
    for &end in ends {
        let (b, k) = (end - start, X.ncols());
        let Lb = L.submatrix(start, start, b, b);
        let Xb = X.as_mut().submatrix_mut(start, 0, b, k);
        if transposed {
            solve_upper_triangular_in_place(Lb.transpose(), Xb, Par::Seq);
        } else {
            solve_lower_triangular_in_place(Lb, Xb, Par::Seq);
        }
        start = end;
    }
}

/// One Gram-Schmidt pass: `coef = Q1' v`, `v <- v - Q1 coef`.
fn project_out(Q1: faer::MatRef<'_, f64>, v: &mut [f64], coef: &mut [f64]) {
    matmul(
        col_mut(coef),
        Accum::Replace,
        Q1.transpose(),
        col(v),
        1.0,
        Par::Seq,
    );
    matmul(col_mut(v), Accum::Add, Q1, col(coef), -1.0, Par::Seq);
}

fn col(v: &[f64]) -> ColRef<'_, f64> {
    ColRef::from_slice(v)
}

#[inline]
fn col_mut(v: &mut [f64]) -> ColMut<'_, f64> {
    ColMut::from_slice_mut(v)
}

/// `a'b` with faer's SIMD kernel.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    faer::linalg::matmul::dot::inner_prod(col(a).transpose(), Conj::No, col(b), Conj::No)
}

const DUMMY: ActiveConstraint = ActiveConstraint {
    index: 0,
    side: ActiveSide::Lower,
};

impl DenseQpSolver {
    /// A solver for QPs with `n` variables and up to `m` general rows. Allocates all work memory.
    ///
    /// Also runs one dummy matrix product so that faer's per-thread matrix-multiply buffers exist
    /// on the constructing thread: the first solve on *another* thread lets faer allocate those
    /// buffers once for that thread (call [`warm_up_thread`](Self::warm_up_thread) there first
    /// to avoid it); every other solve allocates nothing.
    pub fn new(n: usize, m: usize, settings: DenseQpSettings) -> Self {
        let req = cholesky_in_place_scratch::<f64>(n, Par::Seq, chol_params());
        let this = Self {
            n,
            m_max: m,
            rows: m,
            settings,
            L: Mat::zeros(n, n),
            factor_given: false,
            Q: Mat::zeros(n, n),
            R: Mat::zeros(n, n),
            G: Mat::zeros(n, n),
            init: vec![DUMMY; n + m],
            chol_mem: MemBuffer::new(req),
            block_ends: vec![n],
            At: Mat::zeros(n, m),
            at_valid: false,
            y: vec![0.0; n],
            x: vec![0.0; n],
            x_fresh: false,
            ax: vec![0.0; m],
            kappa: vec![0.0; m],
            watch: (0..m).collect(),
            n_watch: 0,
            last_score: 0.0,
            ref_valid: false,
            gt: vec![0.0; n],
            w: vec![0.0; n],
            uv: vec![0.0; n],
            d: vec![0.0; n],
            r: vec![0.0; n],
            tmp: vec![0.0; n],
            mult: vec![0.0; n],
            act: vec![DUMMY; n],
            q: 0,
            n_eq: 0,
            pos: vec![NONE; n + m],
            rnorm: vec![0.0; m],
            dep_eq: vec![0; n + m],
            n_dep_eq: 0,
            warm: vec![DUMMY; n],
            n_warm: 0,
        };
        warm_up_gemm();
        this
    }

    /// Creates faer's per-thread matrix-multiply buffers on the calling thread, so that solves on
    /// this thread allocate nothing even if the solver was constructed on another thread.
    pub fn warm_up_thread(&self) {
        warm_up_gemm();
    }

    /// Number of variables this solver was built for.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Largest number of general rows this solver was built for.
    pub fn m(&self) -> usize {
        self.m_max
    }

    /// The settings.
    pub fn settings(&self) -> &DenseQpSettings {
        &self.settings
    }

    /// Mutable access to the settings (used from the next solve on).
    pub fn settings_mut(&mut self) -> &mut DenseQpSettings {
        &mut self.settings
    }

    /// Declares `H` block diagonal with consecutive diagonal blocks of the given sizes (summing
    /// to `n`), as the condensed Hessian of decoupled subsystems is; the factorisation then
    /// factors each block alone. Every entry of `H` outside the blocks must be zero. Allocates.
    pub fn set_diagonal_blocks(&mut self, sizes: &[usize]) -> Result<(), QpError> {
        let total: usize = sizes.iter().sum();
        if total != self.n || sizes.contains(&0) {
            return Err(QpError::DimensionMismatch {
                what: "diagonal blocks",
                expected: self.n,
                found: total,
            });
        }
        self.block_ends.clear();
        let mut end = 0;
        for &b in sizes {
            end += b;
            self.block_ends.push(end);
        }
        Ok(())
    }

    /// The Cholesky factor `L` of the Hessian (`H = L L'`) for the caller to write, which the
    /// solves then use instead of factorising `qp.H` (which they do not read), until
    /// [`forget_factor`](Self::forget_factor). Only the lower triangles of the diagonal blocks
    /// may be written: the rest is zero and must stay so.
    pub(crate) fn factor_mut(&mut self) -> &mut Mat<f64> {
        self.factor_given = true;
        &mut self.L
    }

    /// Back to factorising `qp.H` in every solve.
    pub(crate) fn forget_factor(&mut self) {
        self.factor_given = false;
    }

    /// The active set of the last successful solve (equalities first); empty after a failure.
    pub fn active_set(&self) -> &[ActiveConstraint] {
        &self.act[..self.q]
    }

    /// The active set that [`solve_warm`](Self::solve_warm) will start from: the inequalities of
    /// the last successful solve, or what [`set_warm_start`](Self::set_warm_start) set.
    pub fn warm_start(&self) -> &[ActiveConstraint] {
        &self.warm[..self.n_warm]
    }

    /// Replaces the warm-start active set (only the first `n` entries are kept; entries that are
    /// out of range, equalities or duplicates are ignored by [`solve_warm`](Self::solve_warm)).
    pub fn set_warm_start(&mut self, set: &[ActiveConstraint]) {
        let k = set.len().min(self.n);
        self.warm[..k].copy_from_slice(&set[..k]);
        self.n_warm = k;
    }

    /// Forgets the warm-start active set.
    pub fn clear_warm_start(&mut self) {
        self.n_warm = 0;
    }

    /// Solves `qp` from the unconstrained minimiser (cold start). Allocates nothing. On error
    /// `sol` is left unchanged. `QpStats::iterations` counts the active-set changes of the dual
    /// iteration (adds and drops; the initial factorisation of equalities is not counted).
    pub fn solve(&mut self, qp: &DenseQp, sol: &mut QpSolution) -> Result<QpStats, QpError> {
        self.solve_impl(qp, sol, false)
    }

    /// Solves `qp` starting from the warm-start active set (by default the inequalities active at
    /// the end of the previous successful solve): those constraints are factorised first, as if
    /// they were equalities, those with a wrong-signed multiplier are dropped one by one, then
    /// the normal dual active-set iteration continues. Gives the same solution as
    /// [`solve`](Self::solve). Allocates nothing.
    pub fn solve_warm(&mut self, qp: &DenseQp, sol: &mut QpSolution) -> Result<QpStats, QpError> {
        self.solve_impl(qp, sol, true)
    }

    fn solve_impl(
        &mut self,
        qp: &DenseQp,
        sol: &mut QpSolution,
        warm: bool,
    ) -> Result<QpStats, QpError> {
        self.check_dims(qp, sol)?;
        match self.run(qp, warm) {
            Ok(iterations) => {
                self.write_solution(sol);
                // Remember the inequalities for the next warm start.
                let k = self.q - self.n_eq;
                self.warm[..k].copy_from_slice(&self.act[self.n_eq..self.q]);
                self.n_warm = k;
                Ok(QpStats { iterations })
            }
            Err(e) => {
                self.q = 0;
                self.n_eq = 0;
                Err(e)
            }
        }
    }

    /// Checks the sizes of `qp` and `sol` and takes the QP's row count (at most the capacity).
    fn check_dims(&mut self, qp: &DenseQp, sol: &QpSolution) -> Result<(), QpError> {
        let (n, m) = (self.n, qp.m());
        if m > self.m_max {
            return Err(QpError::DimensionMismatch {
                what: "lbA (rows above capacity)",
                expected: self.m_max,
                found: m,
            });
        }
        let checks: [(&'static str, usize, usize); 12] = [
            ("H rows", n, qp.H.nrows()),
            ("H cols", n, qp.H.ncols()),
            ("g", n, qp.g.len()),
            ("lb", n, qp.lb.len()),
            ("ub", n, qp.ub.len()),
            ("A rows", m, qp.A.nrows()),
            ("A cols", n, qp.A.ncols()),
            ("lbA", m, qp.lbA.len()),
            ("ubA", m, qp.ubA.len()),
            ("solution z", n, sol.z.len()),
            ("solution y_bounds", n, sol.y_bounds.len()),
            ("solution y_constraints", m, sol.y_constraints.len()),
        ];
        for (what, expected, found) in checks {
            if expected != found {
                return Err(QpError::DimensionMismatch {
                    what,
                    expected,
                    found,
                });
            }
        }
        if m != self.rows {
            // The watch list must be a permutation of the current rows.
            self.rows = m;
            for (i, w) in self.watch[..m].iter_mut().enumerate() {
                *w = i;
            }
        }
        Ok(())
    }

    /// Writes `x` and the multipliers of the active set in the user's sign convention.
    fn write_solution(&self, sol: &mut QpSolution) {
        let n = self.n;
        sol.z.copy_from_slice(&self.x);
        sol.y_bounds.fill(0.0);
        sol.y_constraints.fill(0.0);
        for j in 0..self.q {
            let c = self.act[j];
            // Goldfarb–Idnani: H x + g = sum u_j n_j with n_j = +a (lower/eq), -a (upper).
            let y = match c.side {
                ActiveSide::Upper => self.mult[j],
                ActiveSide::Lower | ActiveSide::Equality => -self.mult[j],
            };
            if c.index < n {
                sol.y_bounds[c.index] = y;
            } else {
                sol.y_constraints[c.index - n] = y;
            }
        }
    }
}

/// Makes faer's matrix-multiply backend create its per-thread packing buffers now (they are
/// allocated on the first multiply above its small-size threshold on each thread).
fn warm_up_gemm() {
    let a = Mat::<f64>::zeros(32, 32);
    let mut c = Mat::<f64>::zeros(32, 32);
    matmul(
        c.as_mut(),
        Accum::Replace,
        a.as_ref(),
        a.as_ref(),
        1.0,
        Par::Seq,
    );
}

/// Lower and upper bound of bound / row `index`.
#[inline]
fn bounds_of(qp: &DenseQp, n: usize, index: usize) -> (f64, f64) {
    if index < n {
        (qp.lb[index], qp.ub[index])
    } else {
        (qp.lbA[index - n], qp.ubA[index - n])
    }
}
