//! Reference backend: the Clarabel interior-point solver on a [`SparseQp`].
//!
//! The sparse QP is mapped to Clarabel's form `min 1/2 x'Px + q'x, Ax + s = b, s in K` as
//!
//! * rows of `E`, and rows of `G` with `lo == hi`: zero-cone rows `(E_i, e_i)`;
//! * every finite upper side of `G`: a non-negative-cone row `(G_i, hi_i)`;
//! * every finite lower side of `G`: a non-negative-cone row `(-G_i, -lo_i)`;
//!
//! and sides at `+-inf` are dropped. Clarabel's stationarity `P x + q + A'z = 0` then gives the
//! multipliers of this module's convention directly: `y_eq = z_eq`, and for an inequality row
//! `y = z_upper - z_lower` (so `y >= 0` when the upper side is active, `y <= 0` for the lower).
//!
//! This backend allocates (it is the reference, not the product).
#![allow(non_snake_case)]

use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::{DenseQp, QpError, QpStats, SparseQp, SparseQpSolution};

/// Settings of [`ClarabelQpSolver`].
///
/// The default tolerance `1e-11` (used for Clarabel's `tol_gap_abs`, `tol_gap_rel` and
/// `tol_feas`) is about the tightest at which Clarabel converges reliably on the test problems
/// (`Solved` rather than `AlmostSolved`); it is enough for the solutions to agree with the dense
/// active-set solver to `1e-8`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClarabelQpSettings {
    /// Absolute and relative duality-gap and feasibility tolerance.
    pub tol: f64,
    /// Maximum number of interior-point iterations.
    pub max_iter: u32,
    /// Whether Clarabel prints its progress.
    pub verbose: bool,
    /// Whether `AlmostSolved` (reduced accuracy) counts as success.
    pub accept_almost_solved: bool,
}

impl Default for ClarabelQpSettings {
    fn default() -> Self {
        Self {
            tol: 1e-11,
            max_iter: 200,
            verbose: false,
            accept_almost_solved: true,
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

    /// Solves `qp`; `sol` is resized to the problem dimensions.
    pub fn solve(&mut self, qp: &SparseQp, sol: &mut SparseQpSolution) -> Result<QpStats, QpError> {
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

        // ---- rows of Clarabel's A ------------------------------------------------------------
        let mut map = vec![RowMap::default(); qp.n_ineq];
        let mut b = Vec::with_capacity(qp.n_eq + 2 * qp.n_ineq);
        b.extend_from_slice(&qp.e);
        for (i, rm) in map.iter_mut().enumerate() {
            if qp.lo[i] == qp.hi[i] {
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
        let n_rows = b.len();
        let mut trip = Vec::with_capacity(qp.E.len() + 2 * qp.G.len());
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
        let A = csc_from_triplets(n_rows, n, &mut trip);
        let mut ptrip = qp.P.clone();
        let P = csc_from_triplets(n, n, &mut ptrip);
        let mut cones = Vec::with_capacity(2);
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_rows > n_zero {
            cones.push(SupportedConeT::NonnegativeConeT(n_rows - n_zero));
        }

        let s = &self.settings;
        let settings = DefaultSettings::<f64> {
            max_iter: s.max_iter,
            verbose: s.verbose,
            tol_gap_abs: s.tol,
            tol_gap_rel: s.tol,
            tol_feas: s.tol,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&P, &qp.q, &A, &b, &cones, settings).map_err(|e| {
            QpError::Backend {
                message: e.to_string(),
            }
        })?;
        solver.solve();
        let res = &solver.solution;
        let iterations = res.iterations as usize;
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
        sol.z.clear();
        sol.z.extend_from_slice(&res.x);
        sol.y_eq.clear();
        sol.y_eq.extend_from_slice(&res.z[..qp.n_eq]);
        sol.y_ineq.clear();
        sol.y_ineq.extend(map.iter().map(|rm| {
            let z = |r: Option<usize>| r.map_or(0.0, |r| res.z[r]);
            z(rm.eq) + z(rm.upper) - z(rm.lower)
        }));
        Ok(QpStats { iterations })
    }
}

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
    }
}
