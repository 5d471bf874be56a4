//! The interior-point solver for trajectory optimisation: a primal-dual barrier method with
//! IPOPT's filter line search (Wächter and Biegler 2006) on the stage structure of the OCP, as
//! FATROP does (Vanroye et al. 2023), its Newton systems solved by a Riccati recursion that
//! also eliminates the stage equalities ([`riccati`]).
//!
//! Every inequality row gets a slack inside its bounds; equality rows, the dynamics and the
//! measured components of `x_0` are kept exactly by the Newton steps. Each iteration updates
//! the barrier parameter (monotone, IPOPT's rule), computes the Newton direction with the
//! inertia corrected (a primal shift until the reduced Hessian is positive definite), and
//! searches along it ([`search`]); when no step is acceptable, the restoration phase
//! ([`resto`]) minimises the violation of the rows until the problem can go on, or shows it
//! locally infeasible. The iterate starts from the solver's guess with its slacks pushed
//! inside their bounds, bound multipliers at 1 and least-squares equality multipliers.
//!
//! A soft row (`, soft(l1 = a, l2 = b)`) is `g - s + p - n = 0` with an elastic pair
//! `p, n >= 0` priced by `a (p + n) + b/2 (p^2 + n^2)` in the objective, the form of the
//! restoration phase's rows with the row's own weights: its violation `p + n` is the SQP's
//! slack, and the solution is the SQP's.
//!
//! It solves problems whose initial state is partly or wholly free (`initial_constraints`,
//! globals, free final time) as well as those with a measured `x_0`, from guesses far from the
//! solution; the SQP solver is the one for warm-started MPC updates and the real-time
//! iteration.
#![allow(non_snake_case)]

mod eliminate;
mod eval;
mod gemm;
mod iterate;
mod newton;
mod resto;
mod riccati;
mod search;

use crate::error::Error;
use crate::problem::{Problem, row_holds};
use crate::sqp::{Kkt, SolveReport, SolveStatus};
use iterate::{Direction, Iterate, Row};
use nalgebra::{SMatrix, SVector};
use newton::{Resid, RowPattern, Weights};
use resto::Resto;
use riccati::Riccati;
use search::{LineSearch, Outcome};
use std::time::Instant;

// IPOPT's barrier and initialisation constants.
const MU_INIT: f64 = 0.1;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
const BARRIER_TOL_FACTOR: f64 = 10.0;
const BOUND_PUSH: f64 = 1e-2;
const BOUND_FRAC: f64 = 1e-2;
const LAM_MAX: f64 = 1e3;
/// The stationarity of the violation below which a restoration phase that can make no more
/// progress shows the problem locally infeasible.
const CERTIFICATE_TOL: f64 = 1e-4;
/// Iterations near a stationary point of the violation (to `CERTIFICATE_TOL`) that reduce it by
/// less than 1e-4 of itself, after which the restoration phase declares the problem locally
/// infeasible: there the restoration problem is linear in the violation and degenerate, and
/// the iterations no longer improve the certificate.
const CERTIFICATE_ITERATIONS: usize = 1;
/// Bound multipliers above this are reset to 1 after the restoration phase.
const BOUND_MULT_RESET: f64 = 1e3;

/// The model's derivatives at an iterate (of the phase's objective).
pub(super) struct Derivs<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    pub A: Vec<SMatrix<f64, NX, NX>>,
    pub B: Vec<SMatrix<f64, NX, NU>>,
    pub q: Vec<SVector<f64, NX>>,
    pub r: Vec<SVector<f64, NU>>,
    pub Cx: Vec<SMatrix<f64, NC, NX>>,
    pub Cu: Vec<SMatrix<f64, NC, NU>>,
    pub Ct: SMatrix<f64, NT, NX>,
    /// Hessian blocks: of the Lagrangian (exact), or of the cost.
    pub Q: Vec<SMatrix<f64, NX, NX>>,
    pub S: Vec<SMatrix<f64, NU, NX>>,
    pub R: Vec<SMatrix<f64, NU, NU>>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Derivs<NX, NU, NC, NT> {
    fn new(n: usize) -> Self {
        Self {
            A: vec![SMatrix::zeros(); n],
            B: vec![SMatrix::zeros(); n],
            q: vec![SVector::zeros(); n + 1],
            r: vec![SVector::zeros(); n],
            Cx: vec![SMatrix::zeros(); n + 1],
            Cu: vec![SMatrix::zeros(); n + 1],
            Ct: SMatrix::zeros(),
            Q: vec![SMatrix::zeros(); n + 1],
            S: vec![SMatrix::zeros(); n],
            R: vec![SMatrix::zeros(); n],
        }
    }
}

/// The options the interior point reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct IpSettings {
    pub tol: f64,
    pub max_iter: usize,
    pub exact: bool,
}

/// Where a solve ended.
enum End {
    Status(SolveStatus),
    Error(Error),
}

/// The interior point's memory, allocated once with the solver.
pub(crate) struct InteriorPoint<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
{
    n: usize,
    /// Rows in all: `(N + 1) NC + NT`.
    m: usize,
    /// Whether the Hessian is the Lagrangian's (else the cost's).
    exact: bool,
    /// How each row takes part, and its bounds.
    class: Vec<Row>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Which rows are soft (`g - s + p - n = 0`, the pair priced by `l1 (p + n) + l2/2 (p^2 +
    /// n^2)` in the objective), with their weights.
    soft: Vec<bool>,
    l1: Vec<f64>,
    l2: Vec<f64>,
    any_soft: bool,
    free0: [bool; NX],
    /// The arrival cost on `x_0` of an estimation window, set by the solver before each solve.
    pub(crate) arrival: Option<crate::arrival::Arrival<NX>>,
    /// The measured initial state (in the components that are not free).
    x0: SVector<f64, NX>,
    cur: Iterate<NX, NU>,
    trial: Iterate<NX, NU>,
    d: Derivs<NX, NU, NC, NT>,
    d_trial: Derivs<NX, NU, NC, NT>,
    dir: Direction<NX, NU>,
    dir_saved: Direction<NX, NU>,
    res: Resid<NX>,
    wt: Weights,
    /// The structure of each path row's Jacobian, then of each terminal row's.
    patterns: Vec<RowPattern>,
    kkt: Riccati<NX, NU>,
    /// The line search of the phase, and of the other phase while in restoration.
    search: LineSearch,
    search_other: LineSearch,
    in_resto: bool,
    rs: Resto<NX, NU>,
    mu: f64,
    delta_w: f64,
    delta_w_last: f64,
    delta_c: f64,
    /// The current iterate's stationarity and violation, once computed.
    stat: std::cell::Cell<Option<eval::Stationarity>>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// Memory for problem `P`.
    pub fn new<P, const NP: usize>(max_iter: usize) -> Self
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = P::N;
        let m = (n + 1) * NC + NT;
        // Every row may be an equality: room for all of them at every stage.
        let ne: Vec<usize> = (0..=n).map(|k| if k < n { NC } else { NC + NT }).collect();
        Self {
            n,
            m,
            exact: false,
            class: vec![Row::Off; m],
            lo: vec![0.0; m],
            hi: vec![0.0; m],
            soft: vec![false; m],
            l1: vec![0.0; m],
            l2: vec![0.0; m],
            any_soft: P::SOFT.contains(&true) || P::TERMINAL_SOFT.contains(&true),
            free0: P::FREE_INITIAL,
            x0: SVector::zeros(),
            arrival: None,
            cur: Iterate::new(n, m),
            trial: Iterate::new(n, m),
            d: Derivs::new(n),
            d_trial: Derivs::new(n),
            dir: Direction::new(n, m),
            dir_saved: Direction::new(n, m),
            res: Resid::new(n, m),
            wt: Weights::new(m),
            patterns: RowPattern::of::<P, NX, NU, NP, NC, NT>(),
            kkt: Riccati::new(n, &ne),
            search: LineSearch::new(2 * max_iter + 16),
            search_other: LineSearch::new(2 * max_iter + 16),
            in_resto: false,
            rs: Resto::new(n, m),
            mu: MU_INIT,
            delta_w: 0.0,
            delta_w_last: 0.0,
            delta_c: 0.0,
            stat: std::cell::Cell::new(None),
        }
    }

    /// The restoration phase's data, while in it.
    fn resto(&self) -> Option<&Resto<NX, NU>> {
        self.in_resto.then_some(&self.rs)
    }

    /// Exchanges the current and the trial iterate with their derivatives.
    fn swap_trial(&mut self) {
        std::mem::swap(&mut self.cur, &mut self.trial);
        std::mem::swap(&mut self.d, &mut self.d_trial);
        self.stat.set(None);
    }

    /// Which rows take part where, and the soft rows' weights, for the params `p`.
    fn classify<P, const NP: usize>(&mut self, p: &[SVector<f64, NP>]) -> Result<(), Error>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
        let (mut l1, mut l2) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
        for k in 0..=n {
            P::constraint_bounds(&p[k], &mut lo, &mut hi);
            if self.any_soft {
                P::soft_weights(&p[k], &mut l1, &mut l2);
            }
            for r in 0..NC {
                let on = row_holds::<P, NX, NU, NP, NC, NT>(r, k);
                let j = k * NC + r;
                (self.lo[j], self.hi[j]) = (lo[r], hi[r]);
                self.class[j] = Row::of(on, lo[r], hi[r]);
                self.soft[j] = P::SOFT[r] && on;
                if self.soft[j] {
                    soft_weights((l1[r], l2[r]), k, r, false)?;
                    (self.l1[j], self.l2[j]) = (l1[r], l2[r]);
                }
            }
        }
        let (mut lot, mut hit) = (SVector::<f64, NT>::zeros(), SVector::<f64, NT>::zeros());
        let (mut l1t, mut l2t) = (SVector::<f64, NT>::zeros(), SVector::<f64, NT>::zeros());
        P::terminal_constraint_bounds(&p[n], &mut lot, &mut hit);
        if self.any_soft {
            P::terminal_soft_weights(&p[n], &mut l1t, &mut l2t);
        }
        for r in 0..NT {
            let j = (n + 1) * NC + r;
            (self.lo[j], self.hi[j]) = (lot[r], hit[r]);
            self.class[j] = Row::of(true, lot[r], hit[r]);
            self.soft[j] = P::TERMINAL_SOFT[r];
            if self.soft[j] {
                soft_weights((l1t[r], l2t[r]), n, r, true)?;
                (self.l1[j], self.l2[j]) = (l1t[r], l2t[r]);
            }
        }
        for j in 0..self.m {
            // A soft row without bounds is no row.
            self.soft[j] &= self.class[j] != Row::Off;
        }
        self.kkt.free0 = P::FREE_INITIAL;
        Ok(())
    }

    /// Slacks inside their bounds (IPOPT's bound push), bound multipliers 1, no multipliers.
    fn init_slacks(&mut self) {
        // The objective was evaluated with the pairs of the last solve.
        let stale = self.soft_penalty(&self.cur);
        let rv = &mut self.cur.rows;
        for j in 0..self.m {
            let (lo, hi) = (self.lo[j], self.hi[j]);
            let (l, h) = match self.class[j] {
                Row::Ineq { lo, hi } => (lo, hi),
                _ => (false, false),
            };
            let v = self.cur.g[j];
            let pl = BOUND_PUSH * lo.abs().max(1.0);
            let pu = BOUND_PUSH * hi.abs().max(1.0);
            rv.s[j] = match (l, h) {
                (true, true) => {
                    let pl = pl.min(BOUND_FRAC * (hi - lo));
                    let pu = pu.min(BOUND_FRAC * (hi - lo));
                    v.max(lo + pl).min(hi - pu)
                }
                (true, false) => v.max(lo + pl),
                (false, true) => v.min(hi - pu),
                (false, false) => 0.0,
            };
            rv.zl[j] = if l { 1.0 } else { 0.0 };
            rv.zu[j] = if h { 1.0 } else { 0.0 };
            rv.y[j] = 0.0;
            (rv.p[j], rv.n[j], rv.zp[j], rv.zn[j]) = (0.0, 0.0, 0.0, 0.0);
        }
        // A soft row's elastic pair: the minimiser of its price and barrier on the row.
        for j in (0..self.m).filter(|&j| self.soft[j]) {
            let c = self.row_resid(&self.cur, j, true);
            let (p, n) = resto::elastic_start(c, self.l1[j].max(self.l2[j]), MU_INIT);
            let rv = &mut self.cur.rows;
            (rv.p[j], rv.n[j]) = (p, n);
            (rv.zp[j], rv.zn[j]) = (MU_INIT / p, MU_INIT / n);
        }
        self.cur.cost += self.soft_penalty(&self.cur) - stale;
        self.cur.f = self.cur.cost;
        self.cur.lam.iter_mut().for_each(|l| l.fill(0.0));
    }

    /// Least-squares equality multipliers at the current iterate; zero if they come out
    /// large.
    fn init_multipliers(&mut self) {
        self.cur.lam.iter_mut().for_each(|l| l.fill(0.0));
        self.cur.rows.y.iter_mut().for_each(|y| *y = 0.0);
        if !self.least_squares_multipliers() {
            return;
        }
        let (it, dir) = (&mut self.cur, &self.dir);
        let big = dir
            .dlam
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.amax()))
            .max(dir.rows.y.iter().fold(0.0_f64, |a, v| a.max(v.abs())));
        if big > LAM_MAX {
            return;
        }
        for k in 1..=self.n {
            it.lam[k] += dir.dlam[k];
        }
        for j in 0..self.m {
            it.rows.y[j] += dir.rows.y[j];
        }
        self.stat.set(None);
    }

    /// IPOPT's monotone update: while the barrier problem is solved to `kappa_eps mu`,
    /// decrease `mu`.
    fn update_mu(&mut self, tol: f64, tiny: bool) {
        let mut tiny = tiny;
        loop {
            let e = self.error(self.mu).e;
            if e >= BARRIER_TOL_FACTOR * self.mu && !tiny {
                return;
            }
            let new = (KAPPA_MU * self.mu)
                .min(self.mu.powf(THETA_MU))
                .max(tol / (BARRIER_TOL_FACTOR + 1.0));
            if new == self.mu {
                return;
            }
            self.mu = new;
            self.search.reset_filter();
            if self.in_resto {
                let soft = self.soft_penalty(&self.cur);
                let rows = (&self.class[..], &self.soft[..], soft);
                self.rs.set_mu(new, &mut self.cur, rows, &mut self.d);
                self.stat.set(None);
            }
            tiny = false;
        }
    }

    /// One iteration: barrier parameter, direction, line search, new point. `Err` with the
    /// status the solve ends with when no step is possible (the caller may restore).
    fn iterate<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        tol: f64,
        tiny: &mut bool,
    ) -> Result<(), End>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        self.update_mu(tol, *tiny);
        if !self.direction(self.mu) {
            return Err(End::Status(SolveStatus::Stalled));
        }
        let (outcome, alpha) = self.line_search::<P, NP>(p, self.mu);
        if debug() {
            let m = self.error(self.mu);
            eprintln!(
                "{} mu {:.1e} e {:.2e} dual {:.2e} primal {:.2e} compl {:.2e} dw {:.1e} \
                 dc {:.1e} alpha {alpha:.2e} {outcome:?} f {:.8e}",
                if self.in_resto { "r" } else { " " },
                self.mu,
                m.e,
                m.dual,
                m.primal,
                m.compl,
                self.delta_w,
                self.delta_c,
                self.cur.f
            );
        }
        if outcome == Outcome::Failed {
            return Err(End::Status(SolveStatus::Stalled));
        }
        *tiny = outcome == Outcome::Tiny;
        self.swap_trial();
        self.derivatives::<P, NP>(p).map_err(End::Error)
    }

    /// The restoration phase from the current point; `Ok` when the problem can go on from the
    /// point it reached (which is then current, with fresh multipliers).
    fn restore<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        settings: IpSettings,
        iterations: &mut usize,
    ) -> Result<(), End>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let theta0 = self.theta(&self.cur, true);
        let mu_orig = self.mu;
        let mu = mu_orig.max(self.theta_max(&self.cur, true));
        self.rs.start(&self.cur, &self.class, mu, &self.free0);
        self.rs.theta0 = theta0;
        self.rs.mu_orig = mu_orig;
        self.in_resto = true;
        self.mu = mu;
        std::mem::swap(&mut self.search, &mut self.search_other);
        self.search.reset();
        for j in 0..self.m {
            // A soft row keeps its pair.
            if self.class[j] == Row::Off || self.soft[j] {
                continue;
            }
            let c = self.row_resid(&self.cur, j, true);
            let (pj, nj) = resto::elastic_start(c, self.rs.rho, mu);
            let rv = &mut self.cur.rows;
            (rv.p[j], rv.n[j]) = (pj, nj);
            (rv.zp[j], rv.zn[j]) = (mu / pj, mu / nj);
            rv.zl[j] = rv.zl[j].min(self.rs.rho);
            rv.zu[j] = rv.zu[j].min(self.rs.rho);
            rv.y[j] = 0.0;
        }
        self.cur.lam.iter_mut().for_each(|l| l.fill(0.0));
        self.stat.set(None);
        let end = self.restoration_iterations::<P, NP>(p, settings, iterations);
        std::mem::swap(&mut self.search, &mut self.search_other);
        self.in_resto = false;
        self.mu = mu_orig;
        let rv = &mut self.cur.rows;
        for j in (0..self.m).filter(|&j| !self.soft[j]) {
            (rv.p[j], rv.n[j], rv.zp[j], rv.zn[j]) = (0.0, 0.0, 0.0, 0.0);
        }
        // The problem's own values and multipliers at the point reached.
        self.derivatives::<P, NP>(p).map_err(End::Error)?;
        let big = rv_max(&self.cur.rows.zl).max(rv_max(&self.cur.rows.zu));
        if big > BOUND_MULT_RESET {
            for j in 0..self.m {
                if let Row::Ineq { lo, hi } = self.class[j] {
                    self.cur.rows.zl[j] = if lo { 1.0 } else { 0.0 };
                    self.cur.rows.zu[j] = if hi { 1.0 } else { 0.0 };
                }
            }
        }
        self.init_multipliers();
        if self.exact {
            self.derivatives::<P, NP>(p).map_err(End::Error)?;
        }
        end
    }

    fn restoration_iterations<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        settings: IpSettings,
        iterations: &mut usize,
    ) -> Result<(), End>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        self.derivatives::<P, NP>(p).map_err(End::Error)?;
        let mut tiny = false;
        // Iterations in a row near a stationary point of the violation without reducing it.
        let (mut stuck, mut last) = (0, f64::INFINITY);
        loop {
            let m = self.error(0.0);
            let theta = self.theta_max(&self.cur, true);
            let l1 = self.theta(&self.cur, true);
            stuck = if m.e <= CERTIFICATE_TOL && l1 >= (1.0 - 1e-4) * last {
                stuck + 1
            } else {
                0
            };
            last = l1;
            // A stationary point of the violation: infeasible if the violation stays.
            let stationary = End::Status(if theta > settings.tol {
                SolveStatus::Infeasible
            } else {
                SolveStatus::Stalled
            });
            if m.e <= settings.tol || stuck >= CERTIFICATE_ITERATIONS {
                return Err(stationary);
            }
            if *iterations >= settings.max_iter {
                return Err(End::Status(SolveStatus::IterationLimit));
            }
            match self.iterate::<P, NP>(p, settings.tol, &mut tiny) {
                // No progress near a stationary point of the violation (the restoration
                // problem is degenerate there, linear in the violation): the certificate
                // holds to the stationarity reached.
                Err(End::Status(SolveStatus::Stalled)) if m.e <= CERTIFICATE_TOL => {
                    return Err(stationary);
                }
                other => other?,
            }
            *iterations += 1;
            // Back to the problem once its violation is down and the filter takes the point.
            let theta = self.theta(&self.cur, true);
            if theta <= resto::KAPPA_RESTO * self.rs.theta0 {
                self.in_resto = false;
                let phi = self.cur.cost + self.barrier(&self.cur, self.rs.mu_orig);
                self.in_resto = true;
                if self.search_other.filter.acceptable(phi, theta) {
                    return Ok(());
                }
            }
        }
    }

    /// Solves problem `P` from the guess `x`, `u` with params `p`, the components of `x_0`
    /// that are not free at the measured `x0` (the guess `x[0]` may differ: the Newton steps
    /// close the gap, as they close the defects); writes the solution and its multipliers
    /// back.
    #[allow(clippy::too_many_arguments)]
    pub fn solve<P, const NP: usize>(
        &mut self,
        x0: &SVector<f64, NX>,
        x: &mut [SVector<f64, NX>],
        u: &mut [SVector<f64, NU>],
        p: &[SVector<f64, NP>],
        lam: &mut [SVector<f64, NX>],
        mu_rows: &mut [SVector<f64, NC>],
        mu_t: &mut SVector<f64, NT>,
        settings: IpSettings,
    ) -> Result<SolveReport, Error>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let start = Instant::now();
        self.exact = settings.exact;
        self.in_resto = false;
        self.classify::<P, NP>(p)?;
        self.x0 = *x0;
        self.cur.x.copy_from_slice(x);
        self.cur.u.copy_from_slice(u);
        self.mu = MU_INIT;
        self.delta_w_last = 0.0;
        self.search.reset();
        self.cur.rows.y.iter_mut().for_each(|y| *y = 0.0);
        self.cur.lam.iter_mut().for_each(|l| l.fill(0.0));
        self.derivatives::<P, NP>(p)?;
        self.init_slacks();
        self.init_multipliers();
        if self.exact {
            // The Hessian with the multipliers just estimated.
            self.derivatives::<P, NP>(p)?;
        }
        let mut iterations = 0;
        let mut tiny = false;
        let status = loop {
            let m = self.error(0.0);
            if m.e <= settings.tol && m.primal <= settings.tol {
                break SolveStatus::Converged;
            }
            if iterations >= settings.max_iter {
                break SolveStatus::IterationLimit;
            }
            let step = match self.iterate::<P, NP>(p, settings.tol, &mut tiny) {
                Err(End::Status(SolveStatus::Stalled)) => {
                    self.restore::<P, NP>(p, settings, &mut iterations)
                }
                other => {
                    iterations += 1;
                    other
                }
            };
            match step {
                Ok(()) => {}
                Err(End::Status(s)) => break s,
                Err(End::Error(e)) => return Err(e),
            }
        };
        let m = self.error(0.0);
        x.copy_from_slice(&self.cur.x);
        u.copy_from_slice(&self.cur.u);
        lam[1..].copy_from_slice(&self.cur.lam[1..]);
        let n = self.n;
        for k in 0..=n {
            mu_rows[k] = SVector::from_column_slice(&self.cur.rows.y[k * NC..(k + 1) * NC]);
        }
        *mu_t = SVector::from_column_slice(&self.cur.rows.y[(n + 1) * NC..]);
        Ok(SolveReport {
            status,
            iterations,
            kkt: Kkt {
                stationarity: m.dual,
                feasibility: m.primal,
                complementarity: m.compl,
            },
            objective: self.cur.cost,
            violation: m.primal,
            qp_iterations: 0,
            time: start.elapsed(),
            max_slack: 0.0,
            worst_constraint: None,
            worst_defect: None,
        })
    }
}

/// A soft row's weights, checked: finite, non-negative, not both zero.
fn soft_weights(
    (l1, l2): (f64, f64),
    stage: usize,
    row: usize,
    terminal: bool,
) -> Result<(), Error> {
    if l1.is_finite() && l2.is_finite() && l1 >= 0.0 && l2 >= 0.0 && l1 + l2 > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidSoftWeights {
            stage,
            row,
            terminal,
        })
    }
}

fn rv_max(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |a, x| a.max(*x))
}

/// Whether the iterations are printed (`OCP_IP_DEBUG` set when the first solve ran).
fn debug() -> bool {
    static DEBUG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *DEBUG.get_or_init(|| std::env::var_os("OCP_IP_DEBUG").is_some())
}
