//! Native dense QP solver: a dual active-set method of Goldfarb–Idnani type.
//!
//! # Method
//!
//! Every side of a bound or row is a one-sided constraint `n'z >= b` (`n = a, b = lb` for a lower
//! side, `n = -a, b = -ub` for an upper side); equalities are added first and never dropped. The
//! iteration starts from the unconstrained minimiser `-H^{-1} g` and repeatedly adds the most
//! violated constraint (violation scaled by the row norm), taking primal-dual steps and dropping
//! a blocking active constraint when its multiplier reaches zero, exactly as Goldfarb & Idnani
//! (1983). Every iterate minimises the objective subject to its active set with non-negative
//! multipliers, so the first primal-feasible iterate is optimal; a violated constraint that is
//! linearly dependent on the active set with no active multiplier able to decrease proves
//! infeasibility.
//!
//! # Factorisation
//!
//! With the Cholesky factor `H = L L'` and `N` the matrix of active normals, the solver keeps the
//! thin QR factorisation `L^{-1} N = Q1 R` (`Q1` orthonormal `n x q`, `R` upper triangular). This
//! is Goldfarb–Idnani's `J = L^{-T} [Q1 Q2]` with the null-space part `Q2` left implicit: a new
//! normal costs one triangular solve `w = L^{-1} n` (for a simple bound only the trailing part of
//! a column of `L^{-1}`), the split `d = Q1'w`, `u = w - Q1 d` (classical Gram–Schmidt with
//! re-orthogonalisation when cancellation is detected), and the primal direction is
//! `z = L^{-T} u`. Dropping a constraint restores `R` with Givens rotations applied to the rows
//! of `R` and the columns of `Q1`. This avoids forming `L^{-T}` (another `n^3/3` flops) and only
//! touches `n x q` data per step instead of `n x n`.
//!
//! All memory is allocated by [`DenseQpSolver::new`]; [`DenseQpSolver::solve`] allocates nothing.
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
use faer::{Accum, ColMut, ColRef, Mat, Par, Spec};

use super::{DenseQp, QpError, QpSolution, QpStats};

/// Marker for "not in the active set".
const NONE: usize = usize::MAX;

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
    /// Relative tolerance below which a negative inequality multiplier of the final (or
    /// warm-started) active set is treated as rounding noise (clamped to zero) rather than
    /// dropped.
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

/// Dual active-set (Goldfarb–Idnani) solver for [`DenseQp`] of fixed dimensions.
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
    m: usize,
    settings: DenseQpSettings,
    /// Cholesky factor of `H` (lower triangle).
    L: Mat<f64>,
    /// First `q` columns: orthonormal `Q1` with `L^{-1} N = Q1 R`.
    Q: Mat<f64>,
    /// Leading `q x q` block: upper triangular `R`.
    R: Mat<f64>,
    chol_mem: MemBuffer,
    /// Current primal iterate.
    x: Vec<f64>,
    /// `L^{-1} g`.
    gt: Vec<f64>,
    /// `L^{-1} n_p` of the constraint being added.
    w: Vec<f64>,
    /// Part of `w` orthogonal to `Q1`.
    uv: Vec<f64>,
    /// Primal step direction `L^{-T} uv`.
    zdir: Vec<f64>,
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
    /// `A z`.
    ax: Vec<f64>,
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
            .field("m", &self.m)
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
fn col(v: &[f64]) -> ColRef<'_, f64> {
    ColRef::from_slice(v)
}

#[inline]
fn col_mut(v: &mut [f64]) -> ColMut<'_, f64> {
    ColMut::from_slice_mut(v)
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s += x * y;
    }
    s
}

impl DenseQpSolver {
    /// A solver for QPs with `n` variables and `m` general rows. Allocates all work memory.
    ///
    /// Also runs one dummy factorisation so that faer's per-thread matrix-multiply buffers exist
    /// on the constructing thread: the first solve on *another* thread lets faer allocate those
    /// buffers once for that thread; every other solve allocates nothing.
    pub fn new(n: usize, m: usize, settings: DenseQpSettings) -> Self {
        let req = cholesky_in_place_scratch::<f64>(n, Par::Seq, chol_params());
        let mut this = Self {
            n,
            m,
            settings,
            L: Mat::zeros(n, n),
            Q: Mat::zeros(n, n),
            R: Mat::zeros(n, n),
            chol_mem: MemBuffer::new(req),
            x: vec![0.0; n],
            gt: vec![0.0; n],
            w: vec![0.0; n],
            uv: vec![0.0; n],
            zdir: vec![0.0; n],
            d: vec![0.0; n],
            r: vec![0.0; n],
            tmp: vec![0.0; n],
            mult: vec![0.0; n],
            act: vec![
                ActiveConstraint {
                    index: 0,
                    side: ActiveSide::Lower,
                };
                n
            ],
            q: 0,
            n_eq: 0,
            pos: vec![NONE; n + m],
            ax: vec![0.0; m],
            rnorm: vec![0.0; m],
            dep_eq: vec![0; n + m],
            n_dep_eq: 0,
            warm: vec![
                ActiveConstraint {
                    index: 0,
                    side: ActiveSide::Lower,
                };
                n
            ],
            n_warm: 0,
        };
        // Warm up faer's thread-local gemm buffers (see the doc comment).
        for i in 0..n {
            this.L[(i, i)] = 1.0;
        }
        let _ = cholesky_in_place(
            this.L.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut this.chol_mem),
            chol_params(),
        );
        this
    }

    /// Number of variables this solver was built for.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of general rows this solver was built for.
    pub fn m(&self) -> usize {
        self.m
    }

    /// The settings.
    pub fn settings(&self) -> &DenseQpSettings {
        &self.settings
    }

    /// Mutable access to the settings (used from the next solve on).
    pub fn settings_mut(&mut self) -> &mut DenseQpSettings {
        &mut self.settings
    }

    /// The active set of the last successful solve (equalities first).
    pub fn active_set(&self) -> &[ActiveConstraint] {
        &self.act[..self.q]
    }

    /// The active set that [`solve_warm`](Self::solve_warm) will start from: the inequalities of
    /// the last successful solve, or what [`set_warm_start`](Self::set_warm_start) set.
    pub fn warm_start(&self) -> &[ActiveConstraint] {
        &self.warm[..self.n_warm]
    }

    /// Replaces the warm-start active set (entries beyond `n`, out of range or equalities are
    /// ignored at the next [`solve_warm`](Self::solve_warm)).
    pub fn set_warm_start(&mut self, set: &[ActiveConstraint]) {
        let k = set.len().min(self.n);
        self.warm[..k].copy_from_slice(&set[..k]);
        self.n_warm = k;
    }

    /// Forgets the warm-start active set.
    pub fn clear_warm_start(&mut self) {
        self.n_warm = 0;
    }

    /// Solves `qp` from the unconstrained minimiser (cold start). Allocates nothing.
    pub fn solve(&mut self, qp: &DenseQp, sol: &mut QpSolution) -> Result<QpStats, QpError> {
        self.solve_impl(qp, sol, false)
    }

    /// Solves `qp` starting from the warm-start active set (by default the active set of the
    /// previous successful solve): those constraints are factorised first as if they were
    /// equalities, constraints with a wrong-signed multiplier are dropped, then the normal dual
    /// active-set iteration continues. Gives the same solution as [`solve`](Self::solve).
    /// Allocates nothing.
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
        let result = self.run(qp, warm);
        match result {
            Ok(iterations) => {
                self.write_solution(sol);
                // Remember the inequalities for the next warm start.
                let mut k = 0;
                for j in self.n_eq..self.q {
                    self.warm[k] = self.act[j];
                    k += 1;
                }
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

    fn check_dims(&self, qp: &DenseQp, sol: &QpSolution) -> Result<(), QpError> {
        let (n, m) = (self.n, self.m);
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
        Ok(())
    }

    /// Checks data, factorises `H`, and runs the active-set iteration. Returns the iteration
    /// count; the solution is in `x`, `act[..q]`, `mult[..q]`.
    fn run(&mut self, qp: &DenseQp, warm: bool) -> Result<usize, QpError> {
        let (n, m) = (self.n, self.m);
        let tol = self.settings.feas_tol;

        // ---- data checks -------------------------------------------------------------------
        for j in 0..n {
            let c = &qp.H.col_as_slice(j)[j..];
            if !c.iter().all(|v| v.is_finite()) {
                return Err(QpError::NonFinite { what: "H" });
            }
        }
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
        self.rnorm.fill(0.0);
        for j in 0..n {
            let c = qp.A.col_as_slice(j);
            for (s, &a) in self.rnorm.iter_mut().zip(c) {
                *s += a * a;
            }
        }
        for i in 0..m {
            let s = self.rnorm[i];
            if !s.is_finite() && (0..n).any(|j| !qp.A[(i, j)].is_finite()) {
                return Err(QpError::NonFinite { what: "A" });
            }
            self.rnorm[i] = s.sqrt();
            let (l, u) = (qp.lbA[i], qp.ubA[i]);
            if l.is_nan() || u.is_nan() {
                return Err(QpError::NonFinite { what: "lbA/ubA" });
            }
            if l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(QpError::Infeasible);
            }
            if self.rnorm[i] == 0.0 && (l > tol * (1.0 + l.abs()) || u < -tol * (1.0 + u.abs())) {
                // 0 = a'z must lie in [l, u]
                return Err(QpError::Infeasible);
            }
        }

        // ---- Cholesky and unconstrained minimiser ------------------------------------------
        for j in 0..n {
            let src = &qp.H.col_as_slice(j)[j..];
            self.L.col_as_slice_mut(j)[j..].copy_from_slice(src);
        }
        cholesky_in_place(
            self.L.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.chol_mem),
            chol_params(),
        )
        .map_err(|_| QpError::NotConvex)?;
        // Zero the strict upper triangle so that L can be used as a full lower-triangular matrix
        // (faer's triangular kernels only read the lower part, this is for our own loops).
        for j in 1..n {
            self.L.col_as_slice_mut(j)[..j].fill(0.0);
        }
        self.gt.copy_from_slice(&qp.g);
        solve_lower_triangular_in_place(
            self.L.as_ref(),
            col_mut(&mut self.gt).as_mat_mut(),
            Par::Seq,
        );

        self.q = 0;
        self.n_eq = 0;
        self.n_dep_eq = 0;
        self.pos.fill(NONE);
        let mut iter = 0usize;
        let max_iter = self.settings.max_iter.unwrap_or(10 * (n + m) + 10);

        // ---- equalities --------------------------------------------------------------------
        for i in 0..n + m {
            let is_eq = if i < n {
                qp.lb[i] == qp.ub[i]
            } else {
                qp.lbA[i - n] == qp.ubA[i - n] && self.rnorm[i - n] > 0.0
            };
            if !is_eq {
                continue;
            }
            let c = ActiveConstraint {
                index: i,
                side: ActiveSide::Equality,
            };
            self.normal_into_w(qp, c);
            let (nu2, wn2) = self.orthogonalize();
            if self.q >= n || nu2 <= self.settings.dep_tol.powi(2) * wn2 {
                self.dep_eq[self.n_dep_eq] = i;
                self.n_dep_eq += 1;
            } else {
                self.append(c, nu2, 0.0);
            }
        }
        self.n_eq = self.q;

        // ---- warm start: previous inequalities, temporarily as equalities -------------------
        if warm {
            for k in 0..self.n_warm {
                let c = self.warm[k];
                if c.index >= n + m || self.pos[c.index] != NONE || c.side == ActiveSide::Equality {
                    continue;
                }
                let (lo, hi) = bounds_of(qp, n, c.index);
                let ok = match c.side {
                    ActiveSide::Lower => lo.is_finite(),
                    ActiveSide::Upper => hi.is_finite(),
                    ActiveSide::Equality => false,
                };
                if !ok || (c.index >= n && self.rnorm[c.index - n] == 0.0) {
                    continue;
                }
                self.normal_into_w(qp, c);
                let (nu2, wn2) = self.orthogonalize();
                if self.q < n && nu2 > self.settings.dep_tol.powi(2) * wn2 {
                    self.append(c, nu2, 0.0);
                }
            }
        }
        if self.q > 0 {
            self.recompute_primal_dual(qp);
        } else {
            for (x, &g) in self.x.iter_mut().zip(&self.gt) {
                *x = -g;
            }
            solve_upper_triangular_in_place(
                self.L.as_ref().transpose(),
                col_mut(&mut self.x).as_mat_mut(),
                Par::Seq,
            );
        }
        // Dependent equalities must be consistent with the independent ones.
        for k in 0..self.n_dep_eq {
            let i = self.dep_eq[k];
            let (v, b, scale) = if i < n {
                (self.x[i], qp.lb[i], 1.0)
            } else {
                let r = i - n;
                (dot_row(qp, r, &self.x), qp.lbA[r], self.rnorm[r])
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
                if self.q > 0 {
                    self.recompute_primal_dual(qp);
                    let dropped = self.drop_negative_multipliers(qp, max_iter, iter)?;
                    if dropped > 0 {
                        iter += dropped;
                        continue;
                    }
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
                let dependent = q >= n || nu2 <= self.settings.dep_tol.powi(2) * wn2;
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
                    // primal step along z = L^{-T} u
                    self.zdir.copy_from_slice(&self.uv);
                    solve_upper_triangular_in_place(
                        self.L.as_ref().transpose(),
                        col_mut(&mut self.zdir).as_mat_mut(),
                        Par::Seq,
                    );
                    for (x, &z) in self.x.iter_mut().zip(&self.zdir) {
                        *x += t * z;
                    }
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
            let thr = -self.settings.dual_tol * scale;
            let mut k = NONE;
            let mut worst = thr;
            for j in self.n_eq..q {
                if self.mult[j] < worst {
                    worst = self.mult[j];
                    k = j;
                }
            }
            if k == NONE {
                for j in self.n_eq..q {
                    if self.mult[j] < 0.0 {
                        self.mult[j] = 0.0;
                    }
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
            let i = c.index;
            self.w[..i].fill(0.0);
            let wi = sigma / self.L[(i, i)];
            self.w[i] = wi;
            let lc = &self.L.col_as_slice(i)[i + 1..];
            for (w, &l) in self.w[i + 1..].iter_mut().zip(lc) {
                *w = -l * wi;
            }
            if i + 1 < n {
                solve_lower_triangular_in_place(
                    self.L
                        .as_ref()
                        .submatrix(i + 1, i + 1, n - i - 1, n - i - 1),
                    col_mut(&mut self.w[i + 1..]).as_mat_mut(),
                    Par::Seq,
                );
            }
        } else {
            let r = c.index - n;
            for j in 0..n {
                self.w[j] = sigma * qp.A[(r, j)];
            }
            solve_lower_triangular_in_place(
                self.L.as_ref(),
                col_mut(&mut self.w).as_mat_mut(),
                Par::Seq,
            );
        }
    }

    /// Splits `w` into `d = Q1'w` and `uv = w - Q1 d` (re-orthogonalised once if cancellation
    /// is detected). Returns `(|uv|^2, |w|^2)`.
    fn orthogonalize(&mut self) -> (f64, f64) {
        let q = self.q;
        let wn2 = dot(&self.w, &self.w);
        self.uv.copy_from_slice(&self.w);
        if q == 0 {
            return (wn2, wn2);
        }
        let Q1 = self.Q.as_ref().subcols(0, q);
        matmul(
            col_mut(&mut self.d[..q]),
            Accum::Replace,
            Q1.transpose(),
            col(&self.w),
            1.0,
            Par::Seq,
        );
        matmul(
            col_mut(&mut self.uv),
            Accum::Add,
            Q1,
            col(&self.d[..q]),
            -1.0,
            Par::Seq,
        );
        let mut nu2 = dot(&self.uv, &self.uv);
        if nu2 < 0.5 * wn2 {
            // Daniel–Gragg–Kaufman–Stewart re-orthogonalisation.
            matmul(
                col_mut(&mut self.tmp[..q]),
                Accum::Replace,
                Q1.transpose(),
                col(&self.uv),
                1.0,
                Par::Seq,
            );
            matmul(
                col_mut(&mut self.uv),
                Accum::Add,
                Q1,
                col(&self.tmp[..q]),
                -1.0,
                Par::Seq,
            );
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
            let (left, right) = self.R.as_mut().split_at_col_mut(j);
            let src = right.col(0);
            let mut dst = left.col_mut(j - 1);
            for i in 0..=j {
                dst[i] = src[i];
            }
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

    /// `x` and `mult` of the equality-constrained minimiser over the current active set:
    /// with `c = R^{-T} b` and `h = Q1' L^{-1} g`, `x = L^{-T} (Q1 (c + h) - L^{-1} g)` and
    /// `mult = R^{-1} (c + h)`.
    fn recompute_primal_dual(&mut self, qp: &DenseQp) {
        let (n, q) = (self.n, self.q);
        for j in 0..q {
            let c = self.act[j];
            let (lo, hi) = bounds_of(qp, n, c.index);
            self.tmp[j] = match c.side {
                ActiveSide::Lower | ActiveSide::Equality => lo,
                ActiveSide::Upper => -hi,
            };
        }
        let Rq = self.R.as_ref().submatrix(0, 0, q, q);
        solve_lower_triangular_in_place(
            Rq.transpose(),
            col_mut(&mut self.tmp[..q]).as_mat_mut(),
            Par::Seq,
        );
        let Q1 = self.Q.as_ref().subcols(0, q);
        matmul(
            col_mut(&mut self.tmp[..q]),
            Accum::Add,
            Q1.transpose(),
            col(&self.gt),
            1.0,
            Par::Seq,
        );
        for (x, &g) in self.x.iter_mut().zip(&self.gt) {
            *x = -g;
        }
        matmul(
            col_mut(&mut self.x),
            Accum::Add,
            Q1,
            col(&self.tmp[..q]),
            1.0,
            Par::Seq,
        );
        solve_upper_triangular_in_place(
            self.L.as_ref().transpose(),
            col_mut(&mut self.x).as_mat_mut(),
            Par::Seq,
        );
        self.mult[..q].copy_from_slice(&self.tmp[..q]);
        solve_upper_triangular_in_place(Rq, col_mut(&mut self.mult[..q]).as_mat_mut(), Par::Seq);
    }

    /// The most violated inactive constraint side (violation scaled by the row norm) and its
    /// value `s = n'x - b < 0`, or `None` if all hold within the tolerance.
    fn find_violated(&mut self, qp: &DenseQp) -> Option<(ActiveConstraint, f64)> {
        let (n, m) = (self.n, self.m);
        let tol = self.settings.feas_tol;
        let mut best = 0.0;
        let mut best_c = None;
        for i in 0..n {
            if self.pos[i] != NONE {
                continue;
            }
            let (l, u, x) = (qp.lb[i], qp.ub[i], self.x[i]);
            if l == u {
                continue;
            }
            let vl = l - x;
            if vl > tol * (1.0 + l.abs()) && vl > best {
                best = vl;
                best_c = Some((
                    ActiveConstraint {
                        index: i,
                        side: ActiveSide::Lower,
                    },
                    -vl,
                ));
            }
            let vu = x - u;
            if vu > tol * (1.0 + u.abs()) && vu > best {
                best = vu;
                best_c = Some((
                    ActiveConstraint {
                        index: i,
                        side: ActiveSide::Upper,
                    },
                    -vu,
                ));
            }
        }
        if m > 0 {
            matmul(
                col_mut(&mut self.ax),
                Accum::Replace,
                qp.A.as_ref(),
                col(&self.x),
                1.0,
                Par::Seq,
            );
            for i in 0..m {
                let rn = self.rnorm[i];
                if self.pos[n + i] != NONE || rn == 0.0 {
                    continue;
                }
                let (l, u, v) = (qp.lbA[i], qp.ubA[i], self.ax[i]);
                if l == u {
                    continue;
                }
                let vl = l - v;
                if vl > tol * (rn + l.abs()) && vl > best * rn {
                    best = vl / rn;
                    best_c = Some((
                        ActiveConstraint {
                            index: n + i,
                            side: ActiveSide::Lower,
                        },
                        -vl,
                    ));
                }
                let vu = v - u;
                if vu > tol * (rn + u.abs()) && vu > best * rn {
                    best = vu / rn;
                    best_c = Some((
                        ActiveConstraint {
                            index: n + i,
                            side: ActiveSide::Upper,
                        },
                        -vu,
                    ));
                }
            }
        }
        best_c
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

/// Lower and upper bound of bound / row `index`.
#[inline]
fn bounds_of(qp: &DenseQp, n: usize, index: usize) -> (f64, f64) {
    if index < n {
        (qp.lb[index], qp.ub[index])
    } else {
        (qp.lbA[index - n], qp.ubA[index - n])
    }
}

/// `A[r, :] x`.
fn dot_row(qp: &DenseQp, r: usize, x: &[f64]) -> f64 {
    let mut s = 0.0;
    for (j, &xj) in x.iter().enumerate() {
        s += qp.A[(r, j)] * xj;
    }
    s
}
