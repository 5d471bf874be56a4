//! The multiple-shooting SQP solver: full SQP with a line search, and the real-time iteration.
//!
//! The solver's memory is grouped by the file that owns it: the primal-dual point and its
//! linearisation (here and `linearize`), the cost Hessian (`hessian`), the exact Lagrangian
//! Hessian (`exact_hessian`), the globalisation (`line_search`), and the QP backend
//! (`backend`), which receives the QP stage by stage.
#![allow(non_snake_case)]

mod arrival;
mod backend;
mod exact_hessian;
mod hessian;
mod kkt;
mod line_search;
mod linearize;
mod report;
mod rti;
mod soft;
mod solve;
mod typed;
mod violation;

pub use report::{Kkt, SolveReport, SolveStatus, Violation, Where};

use backend::{Backend, Condensed, Sparse, StageQp, Step};
use exact_hessian::ExactHessian;
use hessian::CostHessian;
use line_search::Merit;

use crate::error::Error;
use crate::ip::InteriorPoint;
use crate::options::{Algorithm, HessianApprox, SqpOptions};
use crate::problem::Problem;
use crate::qp::{DenseQp, SparseQp};
use crate::stage::{Layout, Linearization, Point};
use core::marker::PhantomData;
use nalgebra::SVector;

/// What the caller has given and what the solver holds between calls.
struct Session<const NX: usize> {
    /// The measured initial state.
    x0: Option<SVector<f64, NX>>,
    /// Whether the solver has a state trajectory: after a state guess, a solve, a real-time
    /// feedback or a shift (else `x_0` is held over the horizon).
    has_trajectory: bool,
    /// `x_0` of the point that `rti_prepare` linearised at.
    x_lin0: SVector<f64, NX>,
    /// Whether the backend's QP is prepared for the current linearisation.
    prepared: bool,
    /// The error of the last `rti_prepare`, reported by `rti_feedback`.
    prepare_error: Option<Error>,
    /// The report of the last `solve` or `rti_feedback` (`None` if it failed).
    last_report: Option<SolveReport>,
}

/// The points `Algorithm::Auto` keeps when the SQP fails: the guess the interior point starts
/// from, and the point of the SQP's elastic steps when it found the constraints inconsistent.
struct Fallback<const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
{
    guess: Point<NX, NU, NP, NC, NT>,
    elastic: Point<NX, NU, NP, NC, NT>,
}

/// Multiple-shooting SQP solver for problem `P`, made by `P::solver()`.
///
/// All work memory is allocated here; `solve`, `rti_prepare`, `rti_feedback` and `shift`
/// allocate nothing (with the default dense QP backend).
pub struct Solver<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
> {
    options: SqpOptions,
    invalid: Option<Error>,
    layout: Layout,
    pt: Point<NX, NU, NP, NC, NT>,
    trial: Point<NX, NU, NP, NC, NT>,
    lin: Linearization<NX, NU, NC, NT>,
    backend: Box<dyn Backend<NX, NU, NC, NT>>,
    /// The QP's step and multipliers.
    step: Step<NX, NU, NC, NT>,
    /// Multipliers of the dynamics that the last KKT evaluation used (the point's).
    lam: Vec<SVector<f64, NX>>,
    /// Multipliers of the linearised dynamics at the last QP solution.
    qp_lam: Vec<SVector<f64, NX>>,
    cost_hess: CostHessian<NX, NU>,
    exact: ExactHessian<NX, NU>,
    merit: Merit,
    session: Session<NX>,
    /// Slacks of the soft rows at the point (path rows per stage, terminal rows).
    slack: Vec<SVector<f64, NC>>,
    slack_t: SVector<f64, NT>,
    /// The interior point, for `Algorithm::InteriorPoint` (and `Auto` on a problem with free
    /// initial components).
    ip: Option<Box<InteriorPoint<NX, NU, NC, NT>>>,
    /// With `Algorithm::Auto` on a problem with a measured initial state: the interior point's
    /// memory for when the SQP fails.
    fallback: Option<Box<Fallback<NX, NU, NP, NC, NT>>>,
    /// The arrival cost on a free `x_0` (moving horizon estimation).
    arrival: Option<crate::arrival::Arrival<NX>>,
    _problem: PhantomData<P>,
}

fn finite(what: &'static str, v: &[f64]) -> Result<(), Error> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}

fn length(what: &'static str, v: &[f64], expected: usize) -> Result<(), Error> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(Error::WrongLength {
            what,
            expected,
            found: v.len(),
        })
    }
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// A solver with the given options, checked as [`SqpOptions`] says.
    pub fn new(options: SqpOptions) -> Self {
        let n = P::N;
        let layout = Layout::new::<P, NX, NU, NP, NC, NT>();
        let patterns = Self::patterns(&options);
        let free = P::FREE_INITIAL.contains(&true);
        let algorithm = options.algorithm.resolve(free);
        // Auto keeps the interior point for when the SQP fails.
        let fallback = options.algorithm == Algorithm::Auto && algorithm == Algorithm::Sqp;
        let ip = (algorithm == Algorithm::InteriorPoint || fallback)
            .then(|| Box::new(InteriorPoint::new::<P, NP>(options.max_iter)));
        let fallback = fallback.then(|| {
            Box::new(Fallback {
                guess: Point::new(n),
                elastic: Point::new(n),
            })
        });
        Self {
            invalid: options.validate().err().or_else(|| {
                if options.hessian == HessianApprox::Exact && !P::EXACT_HESSIAN {
                    Some(Error::InvalidOption {
                        field: "hessian",
                        reason: "the exact Hessian needs a problem that declares `hessian exact;`",
                    })
                } else if free && algorithm == Algorithm::Sqp {
                    Some(Error::InvalidOption {
                        field: "algorithm",
                        reason: "a problem with free initial states (initial constraints, globals, free final time) is solved by the interior point",
                    })
                } else {
                    None
                }
            }),
            ip,
            fallback,
            backend: backend::new_backend(n, &layout, &patterns, &options),
            options,
            pt: Point::new(n),
            trial: Point::new(n),
            lin: Linearization::new(n),
            step: Step::new(n),
            lam: vec![SVector::zeros(); n + 1],
            qp_lam: vec![SVector::zeros(); n + 1],
            cost_hess: CostHessian::new(
                n,
                (&P::CX_PATTERN, &P::CU_PATTERN),
                NT > 0,
                &patterns,
                &layout.control_bound,
            ),
            exact: ExactHessian::new(),
            merit: Merit::new(),
            slack: vec![SVector::zeros(); n + 1],
            slack_t: SVector::zeros(),
            session: Session {
                x0: None,
                has_trajectory: false,
                x_lin0: SVector::zeros(),
                prepared: false,
                prepare_error: None,
                last_report: None,
            },
            layout,
            arrival: None,
            _problem: PhantomData,
        }
    }

    /// The options the solver was made with.
    pub fn options(&self) -> &SqpOptions {
        &self.options
    }

    fn usable(&self) -> Result<(), Error> {
        match &self.invalid {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// The caller's vector `v` of `what` (for stage `k` of `0..count` if `at` is
    /// `Some((k, count))`) once it passes the checks, in this order: the options are valid, the
    /// stage is in range, the length is `L`, every entry is finite.
    pub(super) fn input<const L: usize>(
        &self,
        what: &'static str,
        at: Option<(usize, usize)>,
        v: &[f64],
    ) -> Result<SVector<f64, L>, Error> {
        self.usable()?;
        if let Some((k, count)) = at {
            let last = count - 1;
            if k > last {
                return Err(Error::StageOutOfRange {
                    what,
                    stage: k,
                    last,
                });
            }
        }
        length(what, v, L)?;
        finite(what, v)?;
        Ok(SVector::from_column_slice(v))
    }

    /// Sets the initial state `x_0` (the measured state). Once the solver has a trajectory
    /// (after a state guess, a solve, a real-time feedback or a shift) this replaces `x_0` only
    /// and keeps the warm start; a fresh solver holds `x_0` over the horizon (a cold start).
    pub fn set_initial_state(&mut self, x0: &[f64]) -> Result<(), Error> {
        let x0 = self.input("initial state", None, x0)?;
        self.session.x0 = Some(x0);
        if self.session.has_trajectory {
            self.pt.x[0] = x0;
        } else {
            self.pt.x.iter_mut().for_each(|x| *x = x0);
            // The states a prepared QP was linearised at are gone.
            self.session.prepared = false;
        }
        Ok(())
    }

    /// Sets the params of every stage `0..=N`.
    pub fn set_params(&mut self, p: &[f64]) -> Result<(), Error> {
        let p = self.input("params", None, p)?;
        self.pt.p.iter_mut().for_each(|pk| *pk = p);
        self.session.prepared = false;
        Ok(())
    }

    /// Sets the params of stage `k` (`0..=N`).
    pub fn set_stage_params(&mut self, k: usize, p: &[f64]) -> Result<(), Error> {
        self.pt.p[k] = self.input("params", Some((k, P::N + 1)), p)?;
        self.session.prepared = false;
        Ok(())
    }

    /// Sets the state guess at stage `k` (`0..=N`). At `k = 0`, after `set_initial_state`, the
    /// interior point starts from this guess of `x_0` and its steps bring the measured
    /// components to the measured state, as they close the defects (FATROP's and acados'
    /// initial-state equality); the SQP always starts from the measured state.
    pub fn set_state_guess(&mut self, k: usize, x: &[f64]) -> Result<(), Error> {
        self.pt.x[k] = self.input("state guess", Some((k, P::N + 1)), x)?;
        self.session.has_trajectory = true;
        self.session.prepared = false;
        Ok(())
    }

    /// Sets the control guess at stage `k` (`0..N`).
    pub fn set_control_guess(&mut self, k: usize, u: &[f64]) -> Result<(), Error> {
        self.pt.u[k] = self.input("control guess", Some((k, P::N)), u)?;
        self.session.prepared = false;
        Ok(())
    }

    /// The control at stage `k` of the current solution.
    ///
    /// # Panics
    /// If `k >= N` (see [`try_control`](Self::try_control)).
    pub fn control(&self, k: usize) -> &[f64] {
        self.pt.u[k].as_slice()
    }

    /// The state at stage `k` of the current solution.
    ///
    /// # Panics
    /// If `k > N` (see [`try_state`](Self::try_state)).
    pub fn state(&self, k: usize) -> &[f64] {
        self.pt.x[k].as_slice()
    }

    /// The control at stage `k`, or `None` if `k >= N`.
    pub fn try_control(&self, k: usize) -> Option<&[f64]> {
        self.pt.u.get(k).map(|u| u.as_slice())
    }

    /// The state at stage `k`, or `None` if `k > N`.
    pub fn try_state(&self, k: usize) -> Option<&[f64]> {
        self.pt.x.get(k).map(|x| x.as_slice())
    }

    /// The final time of the current solution: `T` for a problem with `time free`, else
    /// the sum of the intervals (`N * DT` on a uniform grid).
    pub fn final_time(&self) -> f64 {
        match P::TIME {
            Some(i) => self.pt.x[0][i],
            None => (0..P::N).map(|k| self.interval(k)).sum(),
        }
    }

    /// The length in seconds of interval `k` (from stage `k` to `k + 1`, `k < N`): `DT` on a
    /// uniform grid, the grid's entry on a nonuniform one, the param's value with `dt h;`,
    /// and `T / N` with free final time.
    pub fn interval(&self, k: usize) -> f64 {
        let k = k.min(P::N.saturating_sub(1));
        match (P::TIME, P::DT_PARAM) {
            (Some(i), _) => self.pt.x[0][i] / P::N as f64,
            (None, Some(j)) => self.pt.p[k][j],
            (None, None) => P::GRID.get(k).copied().unwrap_or(P::DT),
        }
    }

    /// Global `i` (in the order of `globals [..]`) of the current solution: one value for
    /// the whole horizon, carried as a state constant along it.
    ///
    /// # Panics
    /// If the problem has no global `i` (see [`try_global`](Self::try_global)).
    pub fn global(&self, i: usize) -> f64 {
        self.pt.x[0][P::GLOBALS[i]]
    }

    /// Global `i`, or `None` if the problem has fewer globals.
    pub fn try_global(&self, i: usize) -> Option<f64> {
        P::GLOBALS.get(i).map(|&j| self.pt.x[0][j])
    }

    /// The params of stage `k`.
    ///
    /// # Panics
    /// If `k > N`.
    pub fn params(&self, k: usize) -> &[f64] {
        self.pt.p[k].as_slice()
    }

    /// Multipliers of the path constraint rows at stage `k` (`>= 0` at an active upper bound,
    /// `<= 0` at an active lower bound).
    ///
    /// # Panics
    /// If `k > N`.
    pub fn constraint_multipliers(&self, k: usize) -> &[f64] {
        self.pt.mu[k].as_slice()
    }

    /// Multipliers of the terminal constraint rows.
    pub fn terminal_multipliers(&self) -> &[f64] {
        self.pt.mu_t.as_slice()
    }

    /// Multipliers of the dynamics `x_k = F(x_{k-1}, u_{k-1})` (`k` in `1..=N`), in the
    /// Lagrangian `cost + sum_k lam_k' (F(x_{k-1}, u_{k-1}) - x_k) + sum mu' g`: with
    /// [`constraint_multipliers`](Self::constraint_multipliers) and
    /// [`terminal_multipliers`](Self::terminal_multipliers), the multipliers that the
    /// report's KKT residual was measured with. `shift` moves them on with the trajectory.
    /// `None` if `k` is 0 or above `N`.
    pub fn dynamics_multipliers(&self, k: usize) -> Option<&[f64]> {
        (1..=P::N).contains(&k).then(|| self.pt.lam[k].as_slice())
    }

    /// Objective of the current point: the cost, plus `l1 s + l2/2 s^2` for the slack `s` of
    /// each soft row (its violation, see [`slack`](Self::slack)).
    pub fn objective(&self) -> f64 {
        self.objective_of(&self.pt)
    }

    /// The report of the last [`solve`](Self::solve) or [`rti_feedback`](Self::rti_feedback),
    /// `None` if that call failed or there was none.
    pub fn last_report(&self) -> Option<SolveReport> {
        self.session.last_report
    }

    /// KKT residual of the current point with its multipliers.
    pub fn kkt(&mut self) -> Result<Kkt, Error> {
        self.usable()?;
        self.linearize()?;
        Ok(self.kkt_residual())
    }

    /// The QP of the next SQP iteration at the current point, both as the condensed dense QP
    /// (what the native backend solves, with every row: no screening) and as the uncondensed
    /// sparse QP (what clarabel solves). For inspection and benchmarks: this allocates.
    ///
    /// The dense QP's variables are `(w, s)`:
    ///
    /// * `w`, the `N * NU` control steps, grouped by the diagonal blocks of
    ///   [`qp_blocks`](Self::qp_blocks) (controls that the condensed Hessian does not couple,
    ///   the groups in the order of their first control); within a group stage by stage from
    ///   stage `N - 1` down to 0, within a stage in declaration order. So control `c` of stage
    ///   `k`, the `i`-th of a group of `g` controls starting at column `o`, is column
    ///   `o + (N - 1 - k) g + i`; a simple bound of a control is a bound of its column;
    /// * `s`, only for a problem with soft rows: one slack per soft general row of the problem,
    ///   in the rows' global order (stage 0 to `N`, each stage's path rows in declaration order
    ///   without the hard simple control bounds, then the terminal rows), each a 1x1 block of
    ///   the Hessian after those of `qp_blocks`, with `s >= 0` and the cost
    ///   `l1 s + l2/2 s^2` (with `l2 = 0` the cost `l1 s` plus the proximal term
    ///   `eps/2 (s - s_k)^2` around the row's violation `s_k` at the point, `eps = 1e-6 max(1,
    ///   l1)`, which keeps the Hessian positive definite and does not change the solution of
    ///   the NLP).
    ///
    /// Its rows are the general rows in the same global order; a hard row is one row, a soft
    /// row one row per finite side of its QP bounds, `a'w + s >= lo` before `a'w - s <= hi`.
    ///
    /// The sparse QP's variables are `(dx_1, ..., dx_N, du_0, ..., du_{N-1})` (`dx_0` is given:
    /// zero), its equality rows the linearised dynamics stage by stage, its inequality rows per
    /// stage `k = 0..=N` the general path rows in declaration order and then (`k < N`) the
    /// simple control bounds, then the terminal rows. The soft rows are listed in
    /// [`SparseQp::soft`] with their weights: each has its slack, a variable of the QP that
    /// [`ClarabelQpSolver`](crate::qp::ClarabelQpSolver) places after these (one per entry of
    /// `soft`, in its order) and returns per row in `SparseQpSolution::slack`; their cost is
    /// exactly `l1 s + l2/2 s^2`.
    #[doc(hidden)]
    pub fn export_qp(&mut self) -> Result<(DenseQp, SparseQp), Error> {
        self.usable()?;
        let Some(x0) = self.session.x0 else {
            return Err(Error::MissingInitialState);
        };
        self.pt.x[0] = x0;
        self.linearize()?;
        self.session.prepared = false;
        let n = P::N;
        let zero = SVector::<f64, NX>::zeros();
        let qp = StageQp {
            lin: &self.lin,
            layout: &self.layout,
            u: &self.pt.u,
            dx0: &zero,
        };
        let patterns = Self::patterns(&self.options);
        let mut dense = Condensed::new(n, &self.layout, &patterns, &self.options, true);
        let mut sparse = Sparse::<NX, NU, NC, NT>::new(n, &self.layout, None, &self.options);
        sparse.build(&qp);
        Ok((dense.condensed_qp(&qp).clone(), sparse.qp().clone()))
    }

    /// Sizes of the diagonal blocks of the condensed Hessian in the variable order of
    /// [`export_qp`](Self::export_qp): one block per group of controls that the model does not
    /// couple (one per robot for independent robots); the slacks of a problem with soft rows
    /// follow as blocks of size 1, not listed here. For benchmarks.
    #[doc(hidden)]
    pub fn qp_blocks(&self) -> &[usize] {
        self.backend.blocks()
    }
}
