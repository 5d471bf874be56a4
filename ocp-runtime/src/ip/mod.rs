//! The interior-point solver for trajectory optimisation: a primal-dual barrier method with
//! IPOPT's filter line search (Wächter and Biegler 2006) on the stage structure of the OCP, as
//! FATROP does (Vanroye et al. 2023), its Newton systems solved by a Riccati recursion that
//! also eliminates the stage equalities ([`riccati`]).
//!
//! Every inequality row gets a slack inside its bounds; equality rows, the dynamics and the
//! measured components of `x_0` are kept exactly by the Newton steps. Each iteration updates
//! the barrier parameter (monotone, IPOPT's rule), computes the Newton direction with the
//! inertia corrected (a primal shift until the reduced Hessian is positive definite), and
//! searches along it. The iterate starts from the solver's guess with its slacks pushed inside
//! their bounds, bound multipliers at 1 and least-squares equality multipliers.
//!
//! It solves problems whose initial state is partly or wholly free (`initial_constraints`,
//! globals, free final time) as well as those with a measured `x_0`, from guesses far from the
//! solution; the SQP solver is the one for warm-started MPC updates and the real-time
//! iteration.
#![allow(non_snake_case)]

mod eliminate;
mod eval;
mod iterate;
mod newton;
mod riccati;
mod search;

use crate::error::Error;
use crate::problem::{ConstraintKind, Problem};
use crate::sqp::{Kkt, SolveReport, SolveStatus};
use eval::Measures;
use iterate::{Direction, Iterate, Row};
use nalgebra::{SMatrix, SVector};
use newton::Resid;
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

/// The model's derivatives at an iterate.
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

/// The interior point's memory, allocated once with the solver.
pub(crate) struct InteriorPoint<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
{
    n: usize,
    /// Whether the Hessian is the Lagrangian's (else the cost's).
    exact: bool,
    /// How each row takes part at each stage, and the bounds.
    rows: Vec<[Row; NC]>,
    trow: [Row; NT],
    lo: Vec<SVector<f64, NC>>,
    hi: Vec<SVector<f64, NC>>,
    lot: SVector<f64, NT>,
    hit: SVector<f64, NT>,
    free0: [bool; NX],
    cur: Iterate<NX, NU, NC, NT>,
    trial: Iterate<NX, NU, NC, NT>,
    d: Derivs<NX, NU, NC, NT>,
    d_trial: Derivs<NX, NU, NC, NT>,
    dir: Direction<NX, NU, NC, NT>,
    dir_saved: Direction<NX, NU, NC, NT>,
    res: Resid<NX, NC, NT>,
    /// Per-row weights of the Newton system (see `newton`).
    sigma: Vec<SVector<f64, NC>>,
    w0: Vec<SVector<f64, NC>>,
    sigmat: SVector<f64, NT>,
    w0t: SVector<f64, NT>,
    kkt: Riccati<NX, NU>,
    search: LineSearch,
    mu: f64,
    delta_w: f64,
    delta_w_last: f64,
    delta_c: f64,
}

/// The options the interior point reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct IpSettings {
    pub tol: f64,
    pub max_iter: usize,
    pub exact: bool,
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
        // Every row may be an equality: room for all of them at every stage.
        let ne: Vec<usize> = (0..=n).map(|k| if k < n { NC } else { NC + NT }).collect();
        Self {
            n,
            exact: false,
            rows: vec![[Row::Off; NC]; n + 1],
            trow: [Row::Off; NT],
            lo: vec![SVector::zeros(); n + 1],
            hi: vec![SVector::zeros(); n + 1],
            lot: SVector::zeros(),
            hit: SVector::zeros(),
            free0: P::FREE_INITIAL,
            cur: Iterate::new(n),
            trial: Iterate::new(n),
            d: Derivs::new(n),
            d_trial: Derivs::new(n),
            dir: Direction::new(n),
            dir_saved: Direction::new(n),
            res: Resid::new(n),
            sigma: vec![SVector::zeros(); n + 1],
            w0: vec![SVector::zeros(); n + 1],
            sigmat: SVector::zeros(),
            w0t: SVector::zeros(),
            kkt: Riccati::new(n, &ne),
            search: LineSearch::new(2 * max_iter + 16),
            mu: MU_INIT,
            delta_w: 0.0,
            delta_w_last: 0.0,
            delta_c: 0.0,
        }
    }

    /// Exchanges the current and the trial iterate with their derivatives.
    fn swap_trial(&mut self) {
        std::mem::swap(&mut self.cur, &mut self.trial);
        std::mem::swap(&mut self.d, &mut self.d_trial);
    }

    /// Which rows take part where, for the params `p`.
    fn classify<P, const NP: usize>(&mut self, p: &[SVector<f64, NP>])
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        // A state row holds at k = 0 where it depends on a free component of x_0.
        let at0 = |r: usize| match P::CONSTRAINT_KINDS[r] {
            ConstraintKind::State => (0..NX).any(|j| P::CX_PATTERN[r][j] && P::FREE_INITIAL[j]),
            kind => kind.holds_at(0, n),
        };
        for k in 0..=n {
            P::constraint_bounds(&p[k], &mut self.lo[k], &mut self.hi[k]);
            for r in 0..NC {
                let on = if k == 0 {
                    at0(r)
                } else {
                    P::CONSTRAINT_KINDS[r].holds_at(k, n)
                };
                self.rows[k][r] = Row::of(on, self.lo[k][r], self.hi[k][r]);
            }
        }
        P::terminal_constraint_bounds(&p[n], &mut self.lot, &mut self.hit);
        for r in 0..NT {
            self.trow[r] = Row::of(true, self.lot[r], self.hit[r]);
        }
        self.kkt.free0 = P::FREE_INITIAL;
    }

    /// Slacks inside their bounds (IPOPT's bound push), bound multipliers 1.
    fn init_slacks(&mut self) {
        let push = |v: f64, lo: f64, hi: f64, row: Row| -> f64 {
            let Row::Ineq { lo: l, hi: h } = row else {
                return 0.0;
            };
            let pl = BOUND_PUSH * lo.abs().max(1.0);
            let pu = BOUND_PUSH * hi.abs().max(1.0);
            match (l, h) {
                (true, true) => {
                    let pl = pl.min(BOUND_FRAC * (hi - lo));
                    let pu = pu.min(BOUND_FRAC * (hi - lo));
                    v.max(lo + pl).min(hi - pu)
                }
                (true, false) => v.max(lo + pl),
                (false, true) => v.min(hi - pu),
                (false, false) => v,
            }
        };
        let it = &mut self.cur;
        for k in 0..=self.n {
            for r in 0..NC {
                let row = self.rows[k][r];
                it.s[k][r] = push(it.g[k][r], self.lo[k][r], self.hi[k][r], row);
                let (l, h) = match row {
                    Row::Ineq { lo, hi } => (lo, hi),
                    _ => (false, false),
                };
                it.zl[k][r] = if l { 1.0 } else { 0.0 };
                it.zu[k][r] = if h { 1.0 } else { 0.0 };
                it.y[k][r] = 0.0;
            }
        }
        for r in 0..NT {
            let row = self.trow[r];
            it.st[r] = push(it.gt[r], self.lot[r], self.hit[r], row);
            let (l, h) = match row {
                Row::Ineq { lo, hi } => (lo, hi),
                _ => (false, false),
            };
            it.zlt[r] = if l { 1.0 } else { 0.0 };
            it.zut[r] = if h { 1.0 } else { 0.0 };
            it.yt[r] = 0.0;
        }
        it.lam.iter_mut().for_each(|l| l.fill(0.0));
    }

    /// Least-squares equality multipliers at the start; zero if they come out large.
    fn init_multipliers(&mut self) {
        self.delta_c = 0.0;
        if !self.least_squares_multipliers() {
            return;
        }
        let (it, dir) = (&mut self.cur, &self.dir);
        let big = dir
            .dlam
            .iter()
            .chain(std::iter::once(&SVector::zeros()))
            .fold(0.0_f64, |a, v| a.max(v.amax()))
            .max(dir.dy.iter().fold(0.0_f64, |a, v| a.max(v.amax())))
            .max(dir.dyt.amax());
        if big > LAM_MAX {
            return;
        }
        for k in 0..=self.n {
            it.lam[k] += dir.dlam[k];
            it.y[k] += dir.dy[k];
        }
        it.yt += dir.dyt;
    }

    /// IPOPT's monotone update: while the barrier problem is solved to `kappa_eps mu`,
    /// decrease `mu`.
    fn update_mu(&mut self, tol: f64, tiny: bool) {
        let mut tiny = tiny;
        loop {
            let e = self.error(self.mu).e;
            if e > BARRIER_TOL_FACTOR * self.mu && !tiny {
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
            tiny = false;
        }
    }

    /// Solves problem `P` from the guess `x`, `u` (`x[0]`'s fixed components are the measured
    /// state) with params `p`; writes the solution and its multipliers back.
    #[allow(clippy::too_many_arguments)]
    pub fn solve<P, const NP: usize>(
        &mut self,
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
        let n = self.n;
        self.exact = settings.exact;
        self.classify::<P, NP>(p);
        self.cur.x.copy_from_slice(x);
        self.cur.u.copy_from_slice(u);
        self.mu = MU_INIT;
        self.delta_w_last = 0.0;
        self.search.reset();
        self.cur.y.iter_mut().for_each(|y| y.fill(0.0));
        self.cur.yt.fill(0.0);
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
            self.update_mu(settings.tol, tiny);
            if !self.direction(self.mu) {
                break SolveStatus::Stalled;
            }
            let (outcome, _) = self.line_search::<P, NP>(p, self.mu);
            if outcome == Outcome::Failed {
                break SolveStatus::Stalled;
            }
            tiny = outcome == Outcome::Tiny;
            self.swap_trial();
            iterations += 1;
            self.derivatives::<P, NP>(p)?;
        };
        let m: Measures = self.error(0.0);
        x.copy_from_slice(&self.cur.x);
        u.copy_from_slice(&self.cur.u);
        lam[1..].copy_from_slice(&self.cur.lam[1..]);
        mu_rows.copy_from_slice(&self.cur.y);
        *mu_t = self.cur.yt;
        debug_assert_eq!(x.len(), n + 1);
        Ok(SolveReport {
            status,
            iterations,
            kkt: Kkt {
                stationarity: m.dual,
                feasibility: m.primal,
                complementarity: m.compl,
            },
            objective: self.cur.f,
            violation: m.primal,
            qp_iterations: 0,
            time: start.elapsed(),
            max_slack: 0.0,
        })
    }
}
