//! Reference backend: the Clarabel interior-point solver on a [`SparseQp`].
//!
//! The sparse QP is mapped to Clarabel's form `min 1/2 x'Px + q'x, Ax + s = b, s in K` as
//!
//! * rows of `E`, and hard rows of `G` with `lo == hi`: zero-cone rows `(E_i, e_i)`;
//! * every finite upper side of `G`: a non-negative-cone row `(G_i, hi_i)`;
//! * every finite lower side of `G`: a non-negative-cone row `(-G_i, -lo_i)`;
//! * a soft row's slack `s_j` is a variable after `z`, with cost `l1 s_j + l2/2 s_j^2`, the
//!   entry `-1` in its row's sides (`G_i z - s_j <= hi_i`, `-G_i z - s_j <= -lo_i`, also when
//!   `lo == hi`) and a non-negative-cone row `(-e_j, 0)` (not where `l1 = 0`: stationarity
//!   gives `s_j = (z_upper + z_lower) / l2 >= 0`);
//!
//! and sides at `+-inf` are dropped. Clarabel's stationarity `P x + q + A'z = 0` then gives the
//! multipliers of this module's convention directly: `y_eq = z_eq`, and for an inequality row
//! `y = z_upper - z_lower` (so `y >= 0` when the upper side is active, `y <= 0` for the lower).
//!
//! This backend allocates (it is the reference, not the product).
#![allow(non_snake_case)]

use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::{DenseQp, QpError, QpStats, SparseQp, SparseQpSolution, check_len};

/// Settings of [`ClarabelQpSolver`].
///
/// The default tolerance `1e-12` (Clarabel's `tol_gap_abs`, `tol_gap_rel` and `tol_feas`) is
/// about the tightest at which Clarabel converges reliably: on 500 random test QPs it always
/// reports `Solved`, while at `1e-13` / `1e-14` / `1e-15` it ends with `AlmostSolved` on
/// 1 / 3 / 26 of them, some with errors of `1e-3`. Even at `1e-12` the interior-point
/// multipliers of constraints that are nearly weakly active are only accurate to about `1e-7`,
/// hence the polishing step (on by default): the active set read off the interior-point
/// solution (rows whose dual exceeds their slack) is re-solved as an equality-constrained QP,
/// which has no complementarity to converge and is solved to rounding error. The polished point
/// is used only if it is primal feasible and its inequality multipliers have the right sign;
/// otherwise the interior-point solution is returned. With polishing the reference agrees with
/// the dense active-set solver to about `1e-10`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClarabelQpSettings {
    /// Absolute and relative duality-gap and feasibility tolerance of Clarabel.
    pub tol: f64,
    /// Maximum number of interior-point iterations.
    pub max_iter: u32,
    /// Whether Clarabel prints its progress.
    pub verbose: bool,
    /// Whether `AlmostSolved` (reduced accuracy) counts as success.
    pub accept_almost_solved: bool,
    /// Whether to polish the solution on the identified active set (see above).
    pub polish: bool,
    /// Tolerance of the polishing acceptance tests (primal feasibility relative to
    /// `1 + |bound|`, multiplier sign relative to `1 + max |multiplier|`).
    pub polish_tol: f64,
}

impl Default for ClarabelQpSettings {
    fn default() -> Self {
        Self {
            tol: 1e-12,
            max_iter: 200,
            verbose: false,
            accept_almost_solved: true,
            polish: true,
            polish_tol: 1e-9,
        }
    }
}

/// Clarabel-based reference solver for [`SparseQp`].
#[derive(Clone, Debug, Default)]
pub struct ClarabelQpSolver {
    settings: ClarabelQpSettings,
}

/// Where the sides of one row of `G` went in Clarabel's constraint matrix.
#[derive(Clone, Copy, Default)]
struct RowMap {
    eq: Option<usize>,
    upper: Option<usize>,
    lower: Option<usize>,
}

impl ClarabelQpSolver {
    /// A solver with the given settings.
    pub fn new(settings: ClarabelQpSettings) -> Self {
        Self { settings }
    }

    /// The settings.
    pub fn settings(&self) -> &ClarabelQpSettings {
        &self.settings
    }

    /// Solves `qp`; `sol` is resized to the problem dimensions (and left unchanged on error).
    /// `QpStats::iterations` counts the interior-point iterations, including those of the
    /// polishing solve.
    pub fn solve(&mut self, qp: &SparseQp, sol: &mut SparseQpSolution) -> Result<QpStats, QpError> {
        check(qp)?;
        let slack_of = soft_columns(qp)?;
        let form = Form::new(qp, &slack_of);
        let n_rows = form.b.len();
        let mut cones = Vec::with_capacity(2);
        if form.n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(form.n_zero));
        }
        if n_rows > form.n_zero {
            cones.push(SupportedConeT::NonnegativeConeT(n_rows - form.n_zero));
        }

        let s = &self.settings;
        let mut solver = DefaultSolver::new(
            &form.P,
            &form.q,
            &form.A,
            &form.b,
            &cones,
            self.clarabel_settings(),
        )
        .map_err(|e| QpError::Backend {
            message: e.to_string(),
        })?;
        solver.solve();
        let res = &solver.solution;
        let mut iterations = res.iterations as usize;
        match res.status {
            SolverStatus::Solved => {}
            SolverStatus::AlmostSolved if s.accept_almost_solved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(QpError::Infeasible);
            }
            SolverStatus::MaxIterations => return Err(QpError::IterationLimit { iterations }),
            status => {
                return Err(QpError::Backend {
                    message: format!("Clarabel terminated with status {status:?}"),
                });
            }
        }
        if !res.x.iter().chain(&res.z).all(|v| v.is_finite()) {
            return Err(QpError::Backend {
                message: "Clarabel returned a non-finite solution".into(),
            });
        }
        let mut x = res.x.clone();
        let mut zd = res.z.clone();
        if s.polish {
            let polished = self.polish(&form, &res.z, &res.s);
            if let Some((xp, zp, it)) = polished {
                x = xp;
                zd = zp;
                iterations += it;
            }
        }
        let n = qp.n;
        sol.z.clear();
        sol.z.extend_from_slice(&x[..n]);
        sol.slack.clear();
        sol.slack.extend(
            slack_of
                .iter()
                .map(|&j| if j == usize::MAX { 0.0 } else { x[n + j] }),
        );
        sol.y_eq.clear();
        sol.y_eq.extend_from_slice(&zd[..qp.n_eq]);
        sol.y_ineq.clear();
        sol.y_ineq.extend(form.map.iter().map(|rm| {
            let z = |r: Option<usize>| r.map_or(0.0, |r| zd[r]);
            z(rm.eq) + z(rm.upper) - z(rm.lower)
        }));
        Ok(QpStats { iterations })
    }

    fn clarabel_settings(&self) -> DefaultSettings<f64> {
        let s = &self.settings;
        DefaultSettings::<f64> {
            max_iter: s.max_iter,
            verbose: s.verbose,
            tol_gap_abs: s.tol,
            tol_gap_rel: s.tol,
            tol_feas: s.tol,
            ..DefaultSettings::default()
        }
    }

    /// Re-solves on the active set identified from the interior-point duals `z` and slacks
    /// `slack` (Clarabel rows `A x + s = b` of `form`, the first `n_zero` rows equalities) as
    /// an equality-constrained QP. Returns `(x, z, iterations)` if the result is primal
    /// feasible with correctly signed multipliers.
    fn polish(&self, form: &Form, z: &[f64], slack: &[f64]) -> Option<(Vec<f64>, Vec<f64>, usize)> {
        let Form {
            P,
            q,
            trip,
            b,
            n_zero,
            ..
        } = form;
        let (n, n_zero) = (q.len(), *n_zero);
        let n_rows = b.len();
        let tol = self.settings.polish_tol;
        let mut new_row = vec![usize::MAX; n_rows];
        let mut b_act = Vec::new();
        for r in 0..n_rows {
            if r < n_zero || z[r] > slack[r] {
                new_row[r] = b_act.len();
                b_act.push(b[r]);
            }
        }
        let mut sub: Vec<(usize, usize, f64)> = trip
            .iter()
            .filter(|t| new_row[t.0] != usize::MAX)
            .map(|&(r, j, v)| (new_row[r], j, v))
            .collect();
        let A_act = csc_from_triplets(b_act.len(), n, &mut sub);
        let cones = if b_act.is_empty() {
            Vec::new()
        } else {
            vec![SupportedConeT::ZeroConeT(b_act.len())]
        };
        let mut solver =
            DefaultSolver::new(P, q, &A_act, &b_act, &cones, self.clarabel_settings()).ok()?;
        solver.solve();
        let res = &solver.solution;
        if res.status != SolverStatus::Solved || !res.x.iter().chain(&res.z).all(|v| v.is_finite())
        {
            return None;
        }
        let x = res.x.clone();
        // multipliers of the inequality rows in the active set must be >= 0
        let zmax = res.z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut zfull = vec![0.0; n_rows];
        for r in 0..n_rows {
            let k = new_row[r];
            if k == usize::MAX {
                continue;
            }
            let v = res.z[k];
            if r >= n_zero && v < 0.0 {
                if v < -tol * (1.0 + zmax) {
                    return None;
                }
                continue;
            }
            zfull[r] = v;
        }
        // every inequality row must hold: A x <= b
        let mut ax = vec![0.0; n_rows];
        for &(r, j, v) in trip {
            ax[r] += v * x[j];
        }
        for r in n_zero..n_rows {
            if ax[r] - b[r] > tol * (1.0 + b[r].abs()) {
                return None;
            }
        }
        Some((x, zfull, res.iterations as usize))
    }
}

/// Checks the dimensions and values of `qp` (not its soft rows: [`soft_columns`]).
fn check(qp: &SparseQp) -> Result<(), QpError> {
    let n = qp.n;
    check_len("q", n, qp.q.len())?;
    check_len("e", qp.n_eq, qp.e.len())?;
    check_len("lo", qp.n_ineq, qp.lo.len())?;
    check_len("hi", qp.n_ineq, qp.hi.len())?;
    check_triplets("P", &qp.P, n, n)?;
    check_triplets("E", &qp.E, qp.n_eq, n)?;
    check_triplets("G", &qp.G, qp.n_ineq, n)?;
    if let Some(&(i, j, _)) = qp.P.iter().find(|(i, j, _)| i > j) {
        return Err(QpError::Backend {
            message: format!("P must be given by its upper triangle, found entry ({i}, {j})"),
        });
    }
    if !qp.q.iter().all(|v| v.is_finite()) {
        return Err(QpError::NonFinite { what: "q" });
    }
    if !qp.e.iter().all(|v| v.is_finite()) {
        return Err(QpError::NonFinite { what: "e" });
    }
    for i in 0..qp.n_ineq {
        let (l, h) = (qp.lo[i], qp.hi[i]);
        if l.is_nan() || h.is_nan() {
            return Err(QpError::NonFinite { what: "lo/hi" });
        }
        if l > h || l == f64::INFINITY || h == f64::NEG_INFINITY {
            return Err(QpError::Infeasible);
        }
    }
    Ok(())
}

/// A [`SparseQp`] in Clarabel's form `min 1/2 x'Px + q'x, Ax + s = b` (see the module docs).
struct Form {
    /// Where the sides of each row of `G` went.
    map: Vec<RowMap>,
    b: Vec<f64>,
    /// The number of zero-cone rows, the first of `b`; the others are non-negative-cone rows.
    n_zero: usize,
    /// The triplets of `A`, sorted by column.
    trip: Vec<(usize, usize, f64)>,
    q: Vec<f64>,
    A: CscMatrix<f64>,
    P: CscMatrix<f64>,
}

impl Form {
    /// The rows and columns of `qp`, whose row `i` of `G` has the slack column `slack_of[i]`
    /// ([`soft_columns`]).
    fn new(qp: &SparseQp, slack_of: &[usize]) -> Self {
        let n = qp.n;
        let ns = qp.soft.len();
        let nv = n + ns;
        let (map, mut b, n_zero) = sides(qp, slack_of);
        let mut trip = Vec::with_capacity(qp.E.len() + 2 * qp.G.len() + 3 * ns);
        trip.extend_from_slice(&qp.E);
        for &(i, j, v) in &qp.G {
            let rm = map[i];
            if let Some(r) = rm.eq {
                trip.push((r, j, v));
            }
            if let Some(r) = rm.upper {
                trip.push((r, j, v));
            }
            if let Some(r) = rm.lower {
                trip.push((r, j, -v));
            }
        }
        let mut q = qp.q.clone();
        let mut ptrip = qp.P.clone();
        for (j, &(i, l1, l2)) in qp.soft.iter().enumerate() {
            let c = n + j;
            for r in [map[i].upper, map[i].lower].into_iter().flatten() {
                trip.push((r, c, -1.0));
            }
            if l1 > 0.0 {
                // with l1 = 0 the bound is implied (s = multipliers / l2) and degenerate
                trip.push((b.len(), c, -1.0));
                b.push(0.0);
            }
            q.push(l1);
            if l2 != 0.0 {
                ptrip.push((c, c, l2));
            }
        }
        let A = csc_from_triplets(b.len(), nv, &mut trip);
        let P = csc_from_triplets(nv, nv, &mut ptrip);
        Form {
            map,
            b,
            n_zero,
            trip,
            q,
            A,
            P,
        }
    }
}

/// The rows the sides of `G` become, and their right-hand sides: the equalities of hard rows
/// with `lo == hi` after the rows of `E` (the zero cone, of the returned size), then every
/// finite upper side, then every finite lower side.
fn sides(qp: &SparseQp, slack_of: &[usize]) -> (Vec<RowMap>, Vec<f64>, usize) {
    let mut map = vec![RowMap::default(); qp.n_ineq];
    let mut b = Vec::with_capacity(qp.n_eq + 2 * qp.n_ineq);
    b.extend_from_slice(&qp.e);
    for (i, rm) in map.iter_mut().enumerate() {
        if qp.lo[i] == qp.hi[i] && slack_of[i] == usize::MAX {
            rm.eq = Some(b.len());
            b.push(qp.hi[i]);
        }
    }
    let n_zero = b.len();
    for (i, rm) in map.iter_mut().enumerate() {
        if rm.eq.is_none() && qp.hi[i].is_finite() {
            rm.upper = Some(b.len());
            b.push(qp.hi[i]);
        }
    }
    for (i, rm) in map.iter_mut().enumerate() {
        if rm.eq.is_none() && qp.lo[i].is_finite() {
            rm.lower = Some(b.len());
            b.push(-qp.lo[i]);
        }
    }
    (map, b, n_zero)
}

/// The slack column (after `z`) of each row of `G`, `usize::MAX` for a hard row; checks the
/// soft rows' data.
fn soft_columns(qp: &SparseQp) -> Result<Vec<usize>, QpError> {
    let mut slack_of = vec![usize::MAX; qp.n_ineq];
    for (j, &(i, l1, l2)) in qp.soft.iter().enumerate() {
        if i >= qp.n_ineq || slack_of[i] != usize::MAX {
            return Err(QpError::Backend {
                message: format!("soft row {i}: outside the {} rows or repeated", qp.n_ineq),
            });
        }
        if !(l1.is_finite() && l2.is_finite()) {
            return Err(QpError::NonFinite { what: "soft" });
        }
        if l1 < 0.0 || l2 < 0.0 || l1 + l2 <= 0.0 {
            return Err(QpError::Backend {
                message: format!(
                    "soft row {i}: weights l1 = {l1}, l2 = {l2} must be non-negative, not both zero"
                ),
            });
        }
        if !(qp.lo[i].is_finite() || qp.hi[i].is_finite()) {
            return Err(QpError::Backend {
                message: format!("soft row {i} has no finite side"),
            });
        }
        slack_of[i] = j;
    }
    Ok(slack_of)
}

fn check_triplets(
    what: &'static str,
    t: &[(usize, usize, f64)],
    nrows: usize,
    ncols: usize,
) -> Result<(), QpError> {
    for &(i, j, v) in t {
        if i >= nrows || j >= ncols {
            return Err(QpError::Backend {
                message: format!("{what}: entry ({i}, {j}) outside {nrows} x {ncols}"),
            });
        }
        if !v.is_finite() {
            return Err(QpError::NonFinite { what });
        }
    }
    Ok(())
}

/// CSC matrix from `(row, col, value)` triplets, duplicates summed (sorts `trip`).
fn csc_from_triplets(
    nrows: usize,
    ncols: usize,
    trip: &mut [(usize, usize, f64)],
) -> CscMatrix<f64> {
    trip.sort_unstable_by_key(|&(i, j, _)| (j, i));
    let mut colptr = vec![0usize; ncols + 1];
    let mut rowval = Vec::with_capacity(trip.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(trip.len());
    let mut last: Option<(usize, usize)> = None;
    for &(i, j, v) in trip.iter() {
        if last == Some((i, j)) {
            if let Some(x) = nzval.last_mut() {
                *x += v;
            }
        } else {
            rowval.push(i);
            nzval.push(v);
            colptr[j + 1] += 1;
            last = Some((i, j));
        }
    }
    for j in 0..ncols {
        colptr[j + 1] += colptr[j];
    }
    CscMatrix::new(nrows, ncols, colptr, rowval, nzval)
}

/// Rewrites a [`DenseQp`] as a [`SparseQp`] on identical data: `P` is the upper triangle of `H`
/// (read from its lower triangle), there are no `E` rows, and `G = [I; A]` with
/// `lo = [lb; lbA]`, `hi = [ub; ubA]` (equalities stay rows of `G` with `lo == hi`). So
/// `y_ineq[..n]` are the bound multipliers and `y_ineq[n..]` the row multipliers of the dense
/// solution. Exact zeros of `H` and `A` are omitted.
pub fn dense_to_sparse(qp: &DenseQp) -> SparseQp {
    let n = qp.H.nrows();
    let m = qp.A.nrows();
    let mut P = Vec::new();
    for j in 0..n {
        for i in j..n {
            let v = qp.H[(i, j)];
            if v != 0.0 {
                P.push((j, i, v));
            }
        }
    }
    let mut G: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 1.0)).collect();
    for j in 0..qp.A.ncols() {
        for i in 0..m {
            let v = qp.A[(i, j)];
            if v != 0.0 {
                G.push((n + i, j, v));
            }
        }
    }
    let mut lo = qp.lb.clone();
    lo.extend_from_slice(&qp.lbA);
    let mut hi = qp.ub.clone();
    hi.extend_from_slice(&qp.ubA);
    SparseQp {
        n,
        n_eq: 0,
        n_ineq: n + m,
        P,
        q: qp.g.clone(),
        E: Vec::new(),
        e: Vec::new(),
        G,
        lo,
        hi,
        soft: Vec::new(),
    }
}
