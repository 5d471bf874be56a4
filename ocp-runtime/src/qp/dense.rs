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
//! With the Cholesky factor `H = L L'` and `N` the matrix of active normals, the solver keeps the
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

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltParams, LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::jacobi::JacobiRotation;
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
    /// Test statistics: block factorisations that succeeded / fell back / needed a second pass.
    #[cfg(test)]
    pub(crate) block_paths: [usize; 3],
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
            #[cfg(test)]
            block_paths: [0; 3],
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

    /// Checks the data, factorises `H` and prepares `rnorm`, `gt` (`At` is built on first use).
    fn setup(&mut self, qp: &DenseQp) -> Result<(), QpError> {
        let (n, m) = (self.n, self.rows);
        let tol = self.settings.feas_tol;
        if !qp.g.iter().all(|v| v.is_finite()) {
            return Err(QpError::NonFinite { what: "g" });
        }
        for i in 0..n {
            let (l, u) = (qp.lb[i], qp.ub[i]);
            if l.is_nan() || u.is_nan() {
                return Err(QpError::NonFinite { what: "lb/ub" });
            }
            if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(QpError::Infeasible);
            }
        }
        self.at_valid = false;
        row_norms(&qp.A, &mut self.rnorm[..m]);
        for i in 0..m {
            if !self.rnorm[i].is_finite() && !(0..n).all(|j| qp.A[(i, j)].is_finite()) {
                return Err(QpError::NonFinite { what: "A" });
            }
            let (l, u) = (qp.lbA[i], qp.ubA[i]);
            if l.is_nan() || u.is_nan() {
                return Err(QpError::NonFinite { what: "lbA/ubA" });
            }
            if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(QpError::Infeasible);
            }
            // a zero row needs 0 in [l, u]
            if self.rnorm[i] == 0.0 && (l > tol * (1.0 + l.abs()) || u < -tol * (1.0 + u.abs())) {
                return Err(QpError::Infeasible);
            }
        }
        for j in 0..n {
            let src = &qp.H.col_as_slice(j)[j..];
            let dst = self.L.col_as_slice_mut(j);
            dst[..j].fill(0.0);
            dst[j..].copy_from_slice(src);
        }
        // Each diagonal block alone: the blocks between them are zero, and so are those of L.
        let mut ok = true;
        let mut start = 0;
        for &end in &self.block_ends {
            ok &= cholesky_in_place(
                self.L
                    .as_mut()
                    .submatrix_mut(start, start, end - start, end - start),
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.chol_mem),
                chol_params(),
            )
            .is_ok();
            start = end;
        }
        // A NaN or inf in the lower triangle of H reaches the diagonal of L, so H is only scanned
        // when the factorisation looks bad.
        if !ok || !(0..n).all(|i| self.L[(i, i)].is_finite() && self.L[(i, i)] > 0.0) {
            for j in 0..n {
                if !qp.H.col_as_slice(j)[j..].iter().all(|v| v.is_finite()) {
                    return Err(QpError::NonFinite { what: "H" });
                }
            }
            return Err(QpError::NotConvex);
        }
        self.gt.copy_from_slice(&qp.g);
        solve_blocks(
            self.L.as_ref(),
            &self.block_ends,
            col_mut(&mut self.gt).as_mat_mut(),
            false,
        );
        Ok(())
    }

    /// Builds `At = A'` if it is not current.
    fn ensure_at(&mut self, qp: &DenseQp) {
        if !self.at_valid {
            transpose_into(&qp.A, &mut self.At);
            self.at_valid = true;
        }
    }

    /// Runs the active-set iteration. Returns the iteration count; the solution is in `x`,
    /// `act[..q]`, `mult[..q]`.
    fn run(&mut self, qp: &DenseQp, warm: bool) -> Result<usize, QpError> {
        let (n, m) = (self.n, self.rows);
        self.q = 0;
        self.n_eq = 0;
        self.n_dep_eq = 0;
        self.setup(qp)?;
        self.pos.fill(NONE);
        self.ref_valid = false;
        self.n_watch = 0;
        let tol = self.settings.feas_tol;
        let dep2 = self.settings.dep_tol * self.settings.dep_tol;
        let max_iter = self.settings.max_iter.unwrap_or(10 * (n + m) + 10);
        let mut iter = 0usize;

        // ---- initial active set: equalities, then warm-start inequalities -----------------
        let mut k0 = 0;
        for i in 0..n + m {
            let is_eq = if i < n {
                qp.lb[i] == qp.ub[i]
            } else {
                qp.lbA[i - n] == qp.ubA[i - n] && self.rnorm[i - n] > 0.0
            };
            if is_eq {
                self.init[k0] = ActiveConstraint {
                    index: i,
                    side: ActiveSide::Equality,
                };
                k0 += 1;
            }
        }
        let n_eq_init = k0;
        if warm {
            for k in 0..self.n_warm {
                let c = self.warm[k];
                // skip out of range and duplicates (pos marks the ones taken)
                if c.index >= n + m || self.pos[c.index] != NONE {
                    continue;
                }
                let (lo, hi) = bounds_of(qp, n, c.index);
                let usable = match c.side {
                    ActiveSide::Lower => lo.is_finite() && lo != hi,
                    ActiveSide::Upper => hi.is_finite() && lo != hi,
                    ActiveSide::Equality => false,
                };
                if usable && (c.index < n || self.rnorm[c.index - n] > 0.0) {
                    self.pos[c.index] = 0;
                    self.init[k0] = c;
                    k0 += 1;
                }
            }
            for k in n_eq_init..k0 {
                self.pos[self.init[k].index] = NONE;
            }
        }
        let block = BLOCK_MIN <= k0 && k0 <= n && self.factor_block(qp, k0, n_eq_init);
        #[cfg(test)]
        if (BLOCK_MIN..=n).contains(&k0) {
            self.block_paths[usize::from(!block)] += 1;
        }
        if !block {
            // one at a time, skipping dependent constraints
            self.q = 0;
            for k in 0..k0 {
                let c = self.init[k];
                if k == n_eq_init {
                    self.n_eq = self.q;
                }
                self.normal_into_w(qp, c);
                let (nu2, wn2) = self.orthogonalize();
                if self.q < n && nu2 > dep2 * wn2 {
                    self.append(c, nu2, 0.0);
                } else if c.side == ActiveSide::Equality {
                    self.dep_eq[self.n_dep_eq] = c.index;
                    self.n_dep_eq += 1;
                }
            }
            if k0 == n_eq_init {
                self.n_eq = self.q;
            }
        }
        self.recompute_primal_dual(qp);

        // Dependent equalities must be consistent with the independent ones: they are linear
        // combinations of the active equalities, so their residual is fixed from now on.
        for k in 0..self.n_dep_eq {
            let i = self.dep_eq[k];
            let (v, b, scale) = if i < n {
                (self.x[i], qp.lb[i], 1.0)
            } else {
                let r = i - n;
                let v = (0..n).map(|j| qp.A[(r, j)] * self.x[j]).sum::<f64>();
                (v, qp.lbA[r], self.rnorm[r])
            };
            if (v - b).abs() > 10.0 * tol * (scale + b.abs()) {
                return Err(QpError::Infeasible);
            }
        }
        if warm {
            iter += self.drop_negative_multipliers(qp, max_iter, iter)?;
        }

        // ---- main loop ---------------------------------------------------------------------
        loop {
            let Some((p, s0)) = self.find_violated(qp) else {
                // Optimal up to rounding: recompute from the final factorisation.
                self.recompute_primal_dual(qp);
                let dropped = self.drop_negative_multipliers(qp, max_iter, iter)?;
                if dropped > 0 {
                    iter += dropped;
                    continue;
                }
                // finite data can still overflow (e.g. entries near f64::MAX)
                let q = self.q;
                if !self.x.iter().chain(&self.mult[..q]).all(|v| v.is_finite()) {
                    return Err(QpError::NonFinite {
                        what: "solution (overflow)",
                    });
                }
                return Ok(iter);
            };
            let mut s = s0;
            self.normal_into_w(qp, p);
            let mut up = 0.0;
            loop {
                if iter >= max_iter {
                    return Err(QpError::IterationLimit { iterations: iter });
                }
                iter += 1;
                let (nu2, wn2) = self.orthogonalize();
                let q = self.q;
                // dual direction r = R^{-1} d
                self.r[..q].copy_from_slice(&self.d[..q]);
                if q > 0 {
                    solve_upper_triangular_in_place(
                        self.R.as_ref().submatrix(0, 0, q, q),
                        col_mut(&mut self.r[..q]).as_mat_mut(),
                        Par::Seq,
                    );
                }
                let dependent = q >= n || nu2 <= dep2 * wn2;
                let rmax = self.r[..q].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let rtol = f64::EPSILON * rmax;
                let mut t1 = f64::INFINITY;
                let mut k = NONE;
                for j in self.n_eq..q {
                    let rj = self.r[j];
                    if rj > rtol {
                        let t = self.mult[j] / rj;
                        if t < t1 {
                            t1 = t;
                            k = j;
                        }
                    }
                }
                let t2 = if dependent { f64::INFINITY } else { -s / nu2 };
                if !t2.is_finite() && k == NONE {
                    return Err(QpError::Infeasible);
                }
                let full = t2 <= t1;
                let t = if full { t2 } else { t1 };
                if t2.is_finite() {
                    // primal step along z = L^{-T} u, i.e. along u in the scaled space
                    for (y, &u) in self.y.iter_mut().zip(&self.uv) {
                        *y += t * u;
                    }
                    self.x_fresh = false;
                    s += t * nu2;
                }
                for j in 0..q {
                    self.mult[j] -= t * self.r[j];
                }
                for j in self.n_eq..q {
                    if self.mult[j] < 0.0 {
                        self.mult[j] = 0.0;
                    }
                }
                up += t;
                if full {
                    self.append(p, nu2, up);
                    break;
                }
                self.mult[k] = 0.0;
                self.drop_at(k);
            }
        }
    }

    /// Factorises the first `k` entries of `init` (the first `n_eq` equalities) as a block:
    /// `Y = L^{-1} N` with one multi-right-hand-side triangular solve, then `Y = Q1 R` by
    /// Cholesky QR (`Y'Y = R'R`, `Q1 = Y R^{-1}`), repeated on `Q1` if a probe shows it is not
    /// orthonormal to rounding error. Returns `false`, leaving the factorisation empty, if the
    /// Gram matrix shows (near) linear dependence; the caller then falls back to adding the
    /// constraints one at a time.
    fn factor_block(&mut self, qp: &DenseQp, k: usize, n_eq: usize) -> bool {
        let n = self.n;
        self.q = 0;
        self.n_eq = 0;
        // N into Q[:, ..k]
        for j in 0..k {
            let c = self.init[j];
            let sigma = if c.side == ActiveSide::Upper {
                -1.0
            } else {
                1.0
            };
            let dst = self.Q.col_as_slice_mut(j);
            if c.index < n {
                dst.fill(0.0);
                dst[c.index] = sigma;
            } else if self.at_valid {
                for (d, &a) in dst.iter_mut().zip(self.At.col_as_slice(c.index - n)) {
                    *d = sigma * a;
                }
            } else {
                let r = c.index - n;
                for (l, d) in dst.iter_mut().enumerate() {
                    *d = sigma * qp.A[(r, l)];
                }
            }
        }
        solve_blocks(
            self.L.as_ref(),
            &self.block_ends,
            self.Q.as_mut().subcols_mut(0, k),
            false,
        );
        // first pass: Y'Y = C C', Q1 = Y C^{-T}, R = C'
        self.gram(k);
        if !self.cholesky_qr_finish(k) {
            return false;
        }
        self.R
            .as_mut()
            .submatrix_mut(0, 0, k, k)
            .copy_from(self.G.as_ref().submatrix(0, 0, k, k).transpose());
        // second pass, unless Q1 is already orthonormal to rounding error: probe
        // |(Q1'Q1 - I) v| for a fixed vector v (two mat-vecs instead of a Gram matrix)
        let Q1 = self.Q.as_ref().subcols(0, k);
        for (j, v) in self.tmp[..k].iter_mut().enumerate() {
            *v = 1.0 + 0.37 * ((j * 7 + 3) % 11) as f64;
        }
        matmul(
            col_mut(&mut self.uv),
            Accum::Replace,
            Q1,
            col(&self.tmp[..k]),
            1.0,
            Par::Seq,
        );
        matmul(
            col_mut(&mut self.d[..k]),
            Accum::Replace,
            Q1.transpose(),
            col(&self.uv),
            1.0,
            Par::Seq,
        );
        let mut err2 = 0.0;
        let mut v2 = 0.0;
        for j in 0..k {
            err2 += (self.d[j] - self.tmp[j]) * (self.d[j] - self.tmp[j]);
            v2 += self.tmp[j] * self.tmp[j];
        }
        if err2 > (64.0 * f64::EPSILON).powi(2) * v2 * k as f64 {
            #[cfg(test)]
            {
                self.block_paths[2] += 1;
            }
            self.gram(k);
            if !self.cholesky_qr_finish(k) {
                return false;
            }
            // R <- C2' R, one column at a time (R[..=j, j] only meets C2'[..=j, ..=j])
            use faer::linalg::matmul::triangular::{BlockStructure, matmul as tri_matmul};
            for j in 0..k {
                tri_matmul(
                    col_mut(&mut self.tmp[..=j]).as_mat_mut(),
                    BlockStructure::Rectangular,
                    Accum::Replace,
                    self.G.as_ref().submatrix(0, 0, j + 1, j + 1).transpose(),
                    BlockStructure::TriangularUpper,
                    self.R.as_ref().submatrix(0, j, j + 1, 1),
                    BlockStructure::Rectangular,
                    1.0,
                    Par::Seq,
                );
                self.R.col_as_slice_mut(j)[..=j].copy_from_slice(&self.tmp[..=j]);
            }
        }
        for j in 0..k {
            let c = self.init[j];
            self.act[j] = c;
            self.mult[j] = 0.0;
            self.pos[c.index] = j;
        }
        self.q = k;
        self.n_eq = n_eq;
        true
    }

    /// Lower triangle of `Q[:, ..k]' Q[:, ..k]` into `G`.
    fn gram(&mut self, k: usize) {
        use faer::linalg::matmul::triangular::{BlockStructure, matmul as tri_matmul};
        let Y = self.Q.as_ref().subcols(0, k);
        tri_matmul(
            self.G.as_mut().submatrix_mut(0, 0, k, k),
            BlockStructure::TriangularLower,
            Accum::Replace,
            Y.transpose(),
            BlockStructure::Rectangular,
            Y,
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
    }

    /// Finishes a Cholesky-QR pass from the Gram matrix in `G`: its Cholesky factor `C` replaces
    /// the lower triangle of `G`, and `Q <- Q C^{-T}`. Returns `false` on a pivot that reveals
    /// near dependence (a column's residual below `1e-5` of its norm).
    fn cholesky_qr_finish(&mut self, k: usize) -> bool {
        for j in 0..k {
            self.tmp[j] = self.G[(j, j)];
        }
        let ok = cholesky_in_place(
            self.G.as_mut().submatrix_mut(0, 0, k, k),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.chol_mem),
            chol_params(),
        )
        .is_ok();
        if !ok
            || !(0..k).all(|j| {
                let c = self.G[(j, j)];
                c.is_finite() && c * c > 1e-10 * self.tmp[j]
            })
        {
            return false;
        }
        // Q C' = Y  <=>  C Q' = Y'
        solve_lower_triangular_in_place(
            self.G.as_ref().submatrix(0, 0, k, k),
            self.Q.as_mut().subcols_mut(0, k).transpose_mut(),
            Par::Seq,
        );
        true
    }

    /// Drops inequalities with clearly negative multipliers one at a time (recomputing the
    /// equality-constrained minimiser after each drop) and clamps rounding-level negative ones.
    /// Returns the number of drops.
    fn drop_negative_multipliers(
        &mut self,
        qp: &DenseQp,
        max_iter: usize,
        iter0: usize,
    ) -> Result<usize, QpError> {
        let mut dropped = 0;
        loop {
            let q = self.q;
            let scale = 1.0 + self.mult[..q].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut k = NONE;
            let mut worst = -self.settings.dual_tol * scale;
            for j in self.n_eq..q {
                if self.mult[j] < worst {
                    worst = self.mult[j];
                    k = j;
                }
            }
            if k == NONE {
                for v in &mut self.mult[self.n_eq..q] {
                    *v = v.max(0.0);
                }
                return Ok(dropped);
            }
            if iter0 + dropped >= max_iter {
                return Err(QpError::IterationLimit {
                    iterations: iter0 + dropped,
                });
            }
            self.drop_at(k);
            dropped += 1;
            self.recompute_primal_dual(qp);
        }
    }

    /// `w = L^{-1} n_c` for the normal `n_c` of constraint side `c` (`+a` for lower sides and
    /// equalities, `-a` for upper sides).
    fn normal_into_w(&mut self, qp: &DenseQp, c: ActiveConstraint) {
        let n = self.n;
        let sigma = if c.side == ActiveSide::Upper {
            -1.0
        } else {
            1.0
        };
        if c.index < n {
            // L^{-1} e_i is zero above i: solve only the trailing block
            let i = c.index;
            self.w[..i].fill(0.0);
            let wi = sigma / self.L[(i, i)];
            self.w[i] = wi;
            let lc = &self.L.col_as_slice(i)[i + 1..];
            for (w, &l) in self.w[i + 1..].iter_mut().zip(lc) {
                *w = -l * wi;
            }
            // ... and below the end of i's diagonal block.
            let end = self
                .block_ends
                .iter()
                .copied()
                .find(|&e| e > i)
                .unwrap_or(n);
            self.w[end..].fill(0.0);
            if i + 1 < end {
                solve_lower_triangular_in_place(
                    self.L
                        .as_ref()
                        .submatrix(i + 1, i + 1, end - i - 1, end - i - 1),
                    col_mut(&mut self.w[i + 1..end]).as_mat_mut(),
                    Par::Seq,
                );
            }
        } else {
            let r = c.index - n;
            self.ensure_at(qp);
            for (w, &a) in self.w.iter_mut().zip(self.At.col_as_slice(r)) {
                *w = sigma * a;
            }
            // Block by block, skipping the blocks where the row is zero (rows of decoupled
            // subsystems touch few of them): there `L^{-1}` keeps the zero.
            let mut start = 0;
            for &end in &self.block_ends {
                let wb = &mut self.w[start..end];
                if wb.iter().any(|&v| v != 0.0) {
                    let Lb = self
                        .L
                        .as_ref()
                        .submatrix(start, start, end - start, end - start);
                    solve_lower_triangular_in_place(Lb, col_mut(wb).as_mat_mut(), Par::Seq);
                }
                start = end;
            }
        }
    }

    /// Splits `w` into `d = Q1'w` and `uv = w - Q1 d`. Returns `(|uv|^2, |w|^2)`.
    fn orthogonalize(&mut self) -> (f64, f64) {
        let q = self.q;
        let wn2 = dot(&self.w, &self.w);
        self.uv.copy_from_slice(&self.w);
        if q == 0 {
            return (wn2, wn2);
        }
        let Q1 = self.Q.as_ref().subcols(0, q);
        // uv == w here, so this is d = Q1'w, uv = w - Q1 d.
        project_out(Q1, &mut self.uv, &mut self.d[..q]);
        let mut nu2 = dot(&self.uv, &self.uv);
        if nu2 < REORTH * wn2 {
            // Second Gram-Schmidt pass against cancellation.
            project_out(Q1, &mut self.uv, &mut self.tmp[..q]);
            for j in 0..q {
                self.d[j] += self.tmp[j];
            }
            nu2 = dot(&self.uv, &self.uv);
        }
        (nu2, wn2)
    }

    /// Appends constraint `c` using the current `d`, `uv` (`nu2 = |uv|^2 > 0`).
    fn append(&mut self, c: ActiveConstraint, nu2: f64, multiplier: f64) {
        let q = self.q;
        let nu = nu2.sqrt();
        let inv = 1.0 / nu;
        for (qq, &u) in self.Q.col_as_slice_mut(q).iter_mut().zip(&self.uv) {
            *qq = u * inv;
        }
        let rc = self.R.col_as_slice_mut(q);
        rc[..q].copy_from_slice(&self.d[..q]);
        rc[q] = nu;
        self.act[q] = c;
        self.mult[q] = multiplier;
        self.pos[c.index] = q;
        self.q = q + 1;
    }

    /// Removes the active constraint at position `k` and restores the triangular `R`.
    fn drop_at(&mut self, k: usize) {
        let q = self.q;
        self.pos[self.act[k].index] = NONE;
        // shift columns k+1.. of R one to the left (column j has rows 0..=j)
        for j in k + 1..q {
            self.tmp[..=j].copy_from_slice(&self.R.col_as_slice(j)[..=j]);
            self.R.col_as_slice_mut(j - 1)[..=j].copy_from_slice(&self.tmp[..=j]);
        }
        // Givens rotations on rows (j, j+1) zero the sub-diagonal R[j+1, j]
        for j in k..q - 1 {
            let a = self.R[(j, j)];
            let b = self.R[(j + 1, j)];
            let rho = a.hypot(b);
            if rho == 0.0 {
                continue;
            }
            let c = a / rho;
            let s = b / rho;
            self.R[(j, j)] = rho;
            self.R[(j + 1, j)] = 0.0;
            for l in j + 1..q - 1 {
                let x = self.R[(j, l)];
                let y = self.R[(j + 1, l)];
                self.R[(j, l)] = c * x + s * y;
                self.R[(j + 1, l)] = -s * x + c * y;
            }
            // Q1 <- Q1 G': new column j = c q_j + s q_{j+1}, column j+1 = -s q_j + c q_{j+1}
            let (cj, cj1) = self.Q.as_mut().two_cols_mut(j, j + 1);
            JacobiRotation { c, s: -s }
                .apply_on_the_left_in_place((cj.transpose_mut(), cj1.transpose_mut()));
        }
        for j in k..q - 1 {
            self.act[j] = self.act[j + 1];
            self.mult[j] = self.mult[j + 1];
            self.pos[self.act[j].index] = j;
        }
        self.q = q - 1;
    }

    /// `x = L^{-T} y` from the scaled iterate.
    fn update_x(&mut self) {
        if !self.x_fresh {
            self.x.copy_from_slice(&self.y);
            solve_blocks(
                self.L.as_ref(),
                &self.block_ends,
                col_mut(&mut self.x).as_mat_mut(),
                true,
            );
            self.x_fresh = true;
        }
    }

    /// `y`, `x` and `mult` of the equality-constrained minimiser over the current active set:
    /// with `c = R^{-T} b` and `h = Q1' L^{-1} g`, `y = Q1 (c + h) - L^{-1} g`, `x = L^{-T} y`
    /// and `mult = R^{-1} (c + h)`.
    fn recompute_primal_dual(&mut self, qp: &DenseQp) {
        let (n, q) = (self.n, self.q);
        for (y, &g) in self.y.iter_mut().zip(&self.gt) {
            *y = -g;
        }
        if q > 0 {
            for j in 0..q {
                let c = self.act[j];
                let (lo, hi) = bounds_of(qp, n, c.index);
                self.tmp[j] = match c.side {
                    ActiveSide::Lower | ActiveSide::Equality => lo,
                    ActiveSide::Upper => -hi,
                };
            }
            let Rq = self.R.as_ref().submatrix(0, 0, q, q);
            let Q1 = self.Q.as_ref().subcols(0, q);
            solve_lower_triangular_in_place(
                Rq.transpose(),
                col_mut(&mut self.tmp[..q]).as_mat_mut(),
                Par::Seq,
            );
            matmul(
                col_mut(&mut self.tmp[..q]),
                Accum::Add,
                Q1.transpose(),
                col(&self.gt),
                1.0,
                Par::Seq,
            );
            matmul(
                col_mut(&mut self.y),
                Accum::Add,
                Q1,
                col(&self.tmp[..q]),
                1.0,
                Par::Seq,
            );
            self.mult[..q].copy_from_slice(&self.tmp[..q]);
            solve_upper_triangular_in_place(
                Rq,
                col_mut(&mut self.mult[..q]).as_mat_mut(),
                Par::Seq,
            );
        }
        self.x_fresh = false;
        self.update_x();
    }

    /// A violated inactive constraint side and its value `s = n'x - b < 0`, or `None` if all
    /// hold within the tolerance.
    ///
    /// Partial pricing: a full evaluation of `A x` (one mat-vec) selects the most violated
    /// constraint (violation scaled by the row norm) and remembers the rows with the smallest
    /// scaled slack as a watch list. Until a watch-listed row and no bound is violated, later
    /// calls only price the bounds and the watch list (one dot product per row) and return the
    /// most violated of those; `None` is only returned after a full evaluation.
    fn find_violated(&mut self, qp: &DenseQp) -> Option<(ActiveConstraint, f64)> {
        let (n, m) = (self.n, self.rows);
        let tol = self.settings.feas_tol;
        self.update_x();
        let mut best = Best::default();
        for i in 0..n {
            let (l, u) = (qp.lb[i], qp.ub[i]);
            if self.pos[i] == NONE && l != u {
                best.consider(i, self.x[i], l, u, 1.0, tol);
            }
        }
        if m == 0 {
            return best.c;
        }
        if self.ref_valid {
            self.ensure_at(qp);
            for k in 0..self.n_watch {
                let i = self.watch[k];
                if self.pos[n + i] == NONE {
                    let v = dot(self.At.col_as_slice(i), &self.x);
                    best.consider(n + i, v, qp.lbA[i], qp.ubA[i], self.rnorm[i], tol);
                }
            }
            if best.c.is_some() && best.score >= WATCH_RATIO * self.last_score {
                return best.c;
            }
            best = Best::default();
            for i in 0..n {
                let (l, u) = (qp.lb[i], qp.ub[i]);
                if self.pos[i] == NONE && l != u {
                    best.consider(i, self.x[i], l, u, 1.0, tol);
                }
            }
        }
        // full evaluation
        matmul(
            col_mut(&mut self.ax[..m]),
            Accum::Replace,
            qp.A.as_ref(),
            col(&self.x),
            1.0,
            Par::Seq,
        );
        self.ref_valid = true;
        for i in 0..m {
            let (rn, l, u, v) = (self.rnorm[i], qp.lbA[i], qp.ubA[i], self.ax[i]);
            if rn == 0.0 || l == u || self.pos[n + i] != NONE {
                self.kappa[i] = f64::INFINITY;
                continue;
            }
            let su = u + tol * (rn + u.abs()) - v;
            let sl = v - (l - tol * (rn + l.abs()));
            self.kappa[i] = su.min(sl) / rn;
            if self.kappa[i] < 0.0 {
                best.consider(n + i, v, l, u, rn, tol);
            }
        }
        // watch list: the rows with the smallest scaled slack
        self.last_score = best.score;
        let k = WATCH.min(m);
        let kappa = &self.kappa;
        if k < m {
            self.watch[..m].select_nth_unstable_by(k, |&a, &b| kappa[a].total_cmp(&kappa[b]));
        }
        self.n_watch = k;
        best.c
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

/// Running maximum of the scaled violation.
#[derive(Default)]
struct Best {
    score: f64,
    c: Option<(ActiveConstraint, f64)>,
}

impl Best {
    /// Considers both sides of `l <= v <= u` for bound / row `index` with row norm `rn`.
    #[inline]
    fn consider(&mut self, index: usize, v: f64, l: f64, u: f64, rn: f64, tol: f64) {
        let vl = l - v;
        if vl > tol * (rn + l.abs()) && vl > self.score * rn {
            self.score = vl / rn;
            let side = ActiveSide::Lower;
            self.c = Some((ActiveConstraint { index, side }, -vl));
        }
        let vu = v - u;
        if vu > tol * (rn + u.abs()) && vu > self.score * rn {
            self.score = vu / rn;
            let side = ActiveSide::Upper;
            self.c = Some((ActiveConstraint { index, side }, -vu));
        }
    }
}

/// Euclidean norms of the rows of `A` (column-major, four columns per sweep).
fn row_norms(A: &Mat<f64>, out: &mut [f64]) {
    let n = A.ncols();
    out.fill(0.0);
    let mut j = 0;
    while j + 4 <= n {
        let (a0, a1, a2, a3) = (
            A.col_as_slice(j),
            A.col_as_slice(j + 1),
            A.col_as_slice(j + 2),
            A.col_as_slice(j + 3),
        );
        for ((((o, &x0), &x1), &x2), &x3) in out.iter_mut().zip(a0).zip(a1).zip(a2).zip(a3) {
            *o += (x0 * x0 + x1 * x1) + (x2 * x2 + x3 * x3);
        }
        j += 4;
    }
    while j < n {
        for (o, &x) in out.iter_mut().zip(A.col_as_slice(j)) {
            *o += x * x;
        }
        j += 1;
    }
    for o in out.iter_mut() {
        *o = o.sqrt();
    }
}

/// `At = A'` with a cache-blocked copy through a small tile buffer.
fn transpose_into(A: &Mat<f64>, At: &mut Mat<f64>) {
    const B: usize = 16;
    let (m, n) = (A.nrows(), A.ncols());
    let mut tile = [[0.0f64; B]; B];
    for i0 in (0..m).step_by(B) {
        let bi = B.min(m - i0);
        for j0 in (0..n).step_by(B) {
            let bj = B.min(n - j0);
            for (jj, t) in tile.iter_mut().enumerate().take(bj) {
                t[..bi].copy_from_slice(&A.col_as_slice(j0 + jj)[i0..i0 + bi]);
            }
            for ii in 0..bi {
                let dst = &mut At.col_as_slice_mut(i0 + ii)[j0..j0 + bj];
                for (d, t) in dst.iter_mut().zip(tile.iter()) {
                    *d = t[ii];
                }
            }
        }
    }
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
