//! The multiple-shooting SQP solver: full SQP with a line search, and the real-time iteration.
#![allow(non_snake_case)]

use crate::condense::{Condenser, Patterns};
use crate::error::Error;
use crate::options::{HessianApprox, QpBackend, SqpOptions};
use crate::pattern::Pattern;
use crate::problem::Problem;
use crate::qp::{
    ActiveConstraint, DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution, SparseQp,
};
use crate::sparse::SparseBackend;
use crate::stage::{Layout, Linearization, Point, Row};
use core::marker::PhantomData;
use nalgebra::{SMatrix, SVector};
use std::time::{Duration, Instant};

/// Largest weight of the active rows' `c c'` in the exact Hessian.
const RHO_MAX: f64 = 1e12;

/// Penalty on the slack of the elastic QP.
const ELASTIC_PENALTY: f64 = 1e4;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// The KKT conditions hold to the tolerance.
    Converged,
    /// `max_iter` iterations were taken without meeting the tolerance.
    IterationLimit,
    /// One real-time iteration was taken (no convergence test).
    RealTimeIteration,
    /// The linearised constraints are inconsistent and the elastic step that minimises their
    /// violation vanished: the constraints cannot be met from here (locally infeasible).
    Infeasible,
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveReport {
    /// How it ended.
    pub status: SolveStatus,
    /// SQP iterations taken (QPs solved).
    pub iterations: usize,
    /// KKT residual at the returned point (for RTI: before the step).
    pub kkt: Kkt,
    /// Objective at the returned point.
    pub objective: f64,
    /// Active-set changes (dense) or interior-point iterations (clarabel), summed over the QPs.
    pub qp_iterations: usize,
    /// Wall-clock time of the call.
    pub time: Duration,
}

/// The parts of the KKT residual, each an infinity norm.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Kkt {
    /// Gradient of the Lagrangian.
    pub stationarity: f64,
    /// Defects and constraint violations.
    pub feasibility: f64,
    /// Multiplier times slack, and wrong-signed multipliers.
    pub complementarity: f64,
}

impl Kkt {
    /// The largest of the three parts.
    pub fn max(&self) -> f64 {
        self.stationarity
            .max(self.feasibility)
            .max(self.complementarity)
    }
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
    cond: Condenser<NX, NU, NC, NT>,
    qp: DenseQp,
    sol: QpSolution,
    dense: DenseQpSolver,
    /// Elastic QP: the same QP with every general row relaxed by one penalised slack, solved
    /// when the linearised constraints are inconsistent.
    elastic: DenseQp,
    elastic_sol: QpSolution,
    elastic_solver: DenseQpSolver,
    /// Row of the condensed QP and slack sign of each row of the elastic QP.
    elastic_rows: Vec<(usize, f64)>,
    sparse: Option<SparseBackend<NX, NU, NC, NT>>,
    // The step and the QP's multipliers.
    dx: Vec<SVector<f64, NX>>,
    du: Vec<SVector<f64, NU>>,
    mu_qp: Vec<SVector<f64, NC>>,
    mu_t_qp: SVector<f64, NT>,
    lam: Vec<SVector<f64, NX>>,
    // Raw Hessian blocks: generated code writes only structural nonzeros, so these stay
    // zero elsewhere; the regularised copies live in `lin`.
    Qraw: SMatrix<f64, NX, NX>,
    Sraw: SMatrix<f64, NU, NX>,
    Rraw: SMatrix<f64, NU, NU>,
    Qraw_t: SMatrix<f64, NX, NX>,
    hessian_ready: bool,
    /// Whether this solve has switched to the exact Hessian (`HessianApprox::Exact`).
    exact: bool,
    /// Weight of the active rows' `c c'` added to the exact Hessian.
    rho: f64,
    // Scratch for the exact Lagrangian Hessian blocks.
    Lq: SMatrix<f64, NX, NX>,
    Ls: SMatrix<f64, NU, NX>,
    Lr: SMatrix<f64, NU, NU>,
    x0: Option<SVector<f64, NX>>,
    /// Whether the user has given any state guess (else `x_0` is held over the horizon).
    guessed: bool,
    prepared: bool,
    prepare_error: Option<Error>,
    penalty: f64,
    /// Whether the last QP was the elastic one.
    elastic_step: bool,
    /// Stage and control of each QP variable.
    var_of: Vec<(usize, usize)>,
    /// Rows of the condensed QP as global rows (`Layout::all`), in the QP's order: those that
    /// can become active; the others are only checked against the QP's solution.
    sel: Vec<usize>,
    /// QP row of each global row (`usize::MAX`: left out).
    sel_pos: Vec<usize>,
    /// Scratch: rows to add to the QP.
    added: Vec<usize>,
    /// The dense QP's warm-start active set, rows as global rows.
    warm_rows: Vec<ActiveConstraint>,
    /// Scratch: the warm-start active set in QP rows.
    warm: Vec<ActiveConstraint>,
    /// Infeasibility before the last elastic step, to detect that they stall.
    elastic_theta: Option<f64>,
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
    /// A solver with the given options. Invalid options are reported by the first call that can
    /// fail.
    pub fn new(options: SqpOptions) -> Self {
        let n = P::N;
        let layout = Layout::new::<P, NX, NU, NP, NC, NT>();
        let (nv, m) = (n * NU, layout.m);
        let settings = DenseQpSettings {
            max_iter: Some(if options.qp_max_iter > 0 {
                options.qp_max_iter
            } else {
                10 * (nv + m) + 100
            }),
            ..DenseQpSettings::default()
        };
        let patterns = Self::patterns(&options);
        let sparse = match options.qp {
            QpBackend::Clarabel => Some(SparseBackend::new(n, &layout)),
            QpBackend::Dense => None,
        };
        // The condensed Hessian is block diagonal over control groups the model does not
        // couple; the QP factorises the blocks alone. The block sizes sum to N * NU by
        // construction, so declaring them cannot fail.
        let cond = Condenser::new(n, &patterns);
        let mut dense = DenseQpSolver::new(nv, m, settings);
        let mut elastic_solver = DenseQpSolver::new(nv + 1, 2 * m, settings);
        let mut elastic_blocks = cond.blocks().to_vec();
        elastic_blocks.push(1);
        let mut var_of = vec![(0, 0); nv];
        for k in 0..n {
            for c in 0..NU {
                var_of[cond.col(k, c)] = (k, c);
            }
        }
        let declared = dense.set_diagonal_blocks(cond.blocks()).is_ok()
            && elastic_solver.set_diagonal_blocks(&elastic_blocks).is_ok();
        debug_assert!(declared);
        Self {
            invalid: options.validate().err().or_else(|| {
                (options.hessian == HessianApprox::Exact && !P::EXACT_HESSIAN).then_some(
                    Error::InvalidOption {
                        field: "hessian",
                        reason: "the exact Hessian needs a problem that declares `hessian exact;`",
                    },
                )
            }),
            options,
            pt: Point::new(n),
            trial: Point::new(n),
            lin: Linearization::new(n),
            cond,
            qp: DenseQp::new(nv, m),
            sol: QpSolution::new(nv, m),
            dense,
            elastic: DenseQp::new(nv + 1, 2 * m),
            elastic_sol: QpSolution::new(nv + 1, 2 * m),
            elastic_solver,
            elastic_rows: Vec::with_capacity(2 * m),
            sparse,
            dx: vec![SVector::zeros(); n + 1],
            du: vec![SVector::zeros(); n],
            mu_qp: vec![SVector::zeros(); n + 1],
            mu_t_qp: SVector::zeros(),
            lam: vec![SVector::zeros(); n + 1],
            Qraw: SMatrix::zeros(),
            Sraw: SMatrix::zeros(),
            Rraw: SMatrix::zeros(),
            Qraw_t: SMatrix::zeros(),
            hessian_ready: false,
            exact: false,
            rho: 1.0,
            Lq: SMatrix::zeros(),
            Ls: SMatrix::zeros(),
            Lr: SMatrix::zeros(),
            x0: None,
            guessed: false,
            prepared: false,
            prepare_error: None,
            penalty: 1.0,
            elastic_step: false,
            var_of,
            sel: Vec::with_capacity(m),
            sel_pos: vec![usize::MAX; m],
            added: Vec::with_capacity(m),
            warm_rows: Vec::with_capacity(nv),
            warm: Vec::with_capacity(nv),
            elastic_theta: None,
            layout,
            _problem: PhantomData,
        }
    }

    /// Structural sparsity of the stage data: generated for the model, and read off the
    /// (regularised) constant cost Hessian when it is constant.
    fn patterns(options: &SqpOptions) -> Patterns {
        let (Q, S, R, QN) = if !P::CONSTANT_COST_HESSIAN {
            // The convexification may add to the diagonals.
            (
                Pattern::from_rows(&P::Q_PATTERN).union(&Pattern::identity(NX)),
                Pattern::from_rows(&P::S_PATTERN),
                Pattern::from_rows(&P::R_PATTERN).union(&Pattern::identity(NU)),
                Pattern::from_rows(&P::QN_PATTERN).union(&Pattern::identity(NX)),
            )
        } else {
            let (x, u, p) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
            let (mut Q, mut S, mut R, mut QN) = (
                SMatrix::zeros(),
                SMatrix::zeros(),
                SMatrix::zeros(),
                SMatrix::zeros(),
            );
            P::stage_cost_hess(&x, &u, &p, &mut Q, &mut S, &mut R);
            P::terminal_cost_hess(&x, &p, &mut QN);
            let reg = options.regularization.max(1e-300);
            let stage = convexify(&Q, &S, &R, reg);
            let terminal = convexify(
                &QN,
                &SMatrix::<f64, NU, NX>::zeros(),
                &SMatrix::<f64, NU, NU>::identity(),
                reg,
            );
            match (stage, terminal) {
                (Some((Q, S, R)), Some((QN, _, _))) => (
                    Pattern::from_values(NX, NX, Q.as_slice()),
                    Pattern::from_values(NU, NX, S.as_slice()),
                    Pattern::from_values(NU, NU, R.as_slice()),
                    Pattern::from_values(NX, NX, QN.as_slice()),
                ),
                _ => (
                    Pattern::full(NX, NX),
                    Pattern::full(NU, NX),
                    Pattern::full(NU, NU),
                    Pattern::full(NX, NX),
                ),
            }
        };
        let Cx = Pattern::from_rows(&P::CX_PATTERN);
        let (Q, S, R, QN) = if options.hessian == HessianApprox::Exact {
            // The exact Lagrangian Hessian, and the active rows' c c' on top.
            let Cu = Pattern::from_rows(&P::CU_PATTERN);
            let (Ct, Ut) = (Cx.transpose(), Cu.transpose());
            let terminal = if NT > 0 {
                Pattern::full(NX, NX)
            } else {
                Pattern::from_rows(&P::QN_PATTERN)
            };
            (
                Q.union(&Pattern::from_rows(&P::Q_PATTERN))
                    .union(&Ct.times(&Cx)),
                S.union(&Pattern::from_rows(&P::S_PATTERN))
                    .union(&Ut.times(&Cx)),
                R.union(&Pattern::from_rows(&P::R_PATTERN))
                    .union(&Ut.times(&Cu)),
                QN.union(&terminal).union(&Ct.times(&Cx)),
            )
        } else {
            (Q, S, R, QN)
        };
        Patterns {
            A: Pattern::from_rows(&P::A_PATTERN),
            B: Pattern::from_rows(&P::B_PATTERN),
            Q,
            S,
            R,
            QN,
            Cx,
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

    /// Sets the initial state `x_0` (the measured state). Until a state guess is given, the
    /// guess of every stage is `x_0` (a cold start).
    pub fn set_initial_state(&mut self, x0: &[f64]) -> Result<(), Error> {
        self.usable()?;
        length("initial state", x0, NX)?;
        finite("initial state", x0)?;
        let x0 = SVector::from_column_slice(x0);
        self.x0 = Some(x0);
        if self.guessed {
            self.pt.x[0] = x0;
        } else {
            self.pt.x.iter_mut().for_each(|x| *x = x0);
        }
        Ok(())
    }

    /// Sets the params of every stage `0..=N`.
    pub fn set_params(&mut self, p: &[f64]) -> Result<(), Error> {
        self.usable()?;
        length("params", p, NP)?;
        finite("params", p)?;
        let p = SVector::from_column_slice(p);
        self.pt.p.iter_mut().for_each(|pk| *pk = p);
        self.prepared = false;
        Ok(())
    }

    /// Sets the params of stage `k` (`0..=N`).
    pub fn set_stage_params(&mut self, k: usize, p: &[f64]) -> Result<(), Error> {
        self.usable()?;
        self.stage("params", k, P::N)?;
        length("params", p, NP)?;
        finite("params", p)?;
        self.pt.p[k] = SVector::from_column_slice(p);
        self.prepared = false;
        Ok(())
    }

    fn stage(&self, what: &'static str, k: usize, last: usize) -> Result<(), Error> {
        if k > last {
            Err(Error::StageOutOfRange {
                what,
                stage: k,
                last,
            })
        } else {
            Ok(())
        }
    }

    /// Sets the state guess at stage `k` (`0..=N`).
    pub fn set_state_guess(&mut self, k: usize, x: &[f64]) -> Result<(), Error> {
        self.usable()?;
        self.stage("state guess", k, P::N)?;
        length("state guess", x, NX)?;
        finite("state guess", x)?;
        self.pt.x[k] = SVector::from_column_slice(x);
        self.guessed = true;
        self.prepared = false;
        Ok(())
    }

    /// Sets the control guess at stage `k` (`0..N`).
    pub fn set_control_guess(&mut self, k: usize, u: &[f64]) -> Result<(), Error> {
        self.usable()?;
        self.stage("control guess", k, P::N - 1)?;
        length("control guess", u, NU)?;
        finite("control guess", u)?;
        self.pt.u[k] = SVector::from_column_slice(u);
        self.prepared = false;
        Ok(())
    }

    /// The control at stage `k` of the current solution.
    ///
    /// # Panics
    /// If `k >= N`.
    pub fn control(&self, k: usize) -> &[f64] {
        self.pt.u[k].as_slice()
    }

    /// The state at stage `k` of the current solution.
    ///
    /// # Panics
    /// If `k > N`.
    pub fn state(&self, k: usize) -> &[f64] {
        self.pt.x[k].as_slice()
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

    /// Objective of the current point.
    pub fn objective(&self) -> f64 {
        self.objective_of(&self.pt)
    }

    fn objective_of(&self, pt: &Point<NX, NU, NP, NC, NT>) -> f64 {
        let n = P::N;
        let mut f = P::terminal_cost(&pt.x[n], &pt.p[n]);
        for k in 0..n {
            f += P::stage_cost(&pt.x[k], &pt.u[k], &pt.p[k]);
        }
        f
    }

    /// KKT residual of the current point with its multipliers.
    pub fn kkt(&mut self) -> Result<Kkt, Error> {
        self.usable()?;
        self.linearize()?;
        Ok(self.kkt_residual())
    }

    /// Moves the guess one stage on for the next MPC update: stage `k` takes stage `k + 1`'s
    /// states, controls and multipliers, the last stage is repeated. Params stay.
    pub fn shift(&mut self) {
        let n = P::N;
        self.pt.x.copy_within(1..=n, 0);
        self.pt.u.copy_within(1..n, 0);
        self.pt.mu.copy_within(1..=n, 0);
        // The state rows do not hold at stage 0.
        for r in 0..NC {
            if !P::CONSTRAINT_KINDS[r].holds_at(0, n) {
                self.pt.mu[0][r] = 0.0;
            }
        }
        self.shift_active_set();
        self.prepared = false;
    }

    /// Moves the QP's warm-start active set one stage on, like the guess: a bound or row of
    /// stage `k` becomes the same bound or row of stage `k - 1`; those of stage 0, and rows that
    /// do not exist one stage earlier, are dropped; terminal rows stay.
    fn shift_active_set(&mut self) {
        let nv = P::N * NU;
        let layout = &self.layout;
        let (var_of, cond) = (&self.var_of, &self.cond);
        self.warm_rows.retain_mut(|c| {
            let moved = if c.index < nv {
                let (k, u) = var_of[c.index];
                (k > 0).then(|| cond.col(k - 1, u))
            } else {
                match layout.all[c.index - nv] {
                    Row::Path { k, r } if k > 0 => {
                        let to = layout.row_at[(k - 1) * NC + r];
                        (to != usize::MAX).then(|| nv + to)
                    }
                    Row::Terminal(_) => Some(c.index),
                    Row::Path { .. } => None,
                }
            };
            if let Some(index) = moved {
                c.index = index;
            }
            moved.is_some()
        });
    }

    /// Chooses the rows of the next condensed QP: all of them (in their global order) when
    /// `all`, else the rows of the warm-start active set and those within `screening` of a
    /// bound at the linearisation point. Hands the warm start to the dense QP in its rows.
    fn select_rows(&mut self, all: bool) {
        let nv = P::N * NU;
        let m = self.layout.all.len();
        self.sel.clear();
        self.sel_pos.fill(usize::MAX);
        if !all {
            for c in &self.warm_rows {
                if c.index >= nv && self.sel_pos[c.index - nv] == usize::MAX {
                    self.sel_pos[c.index - nv] = self.sel.len();
                    self.sel.push(c.index - nv);
                }
            }
        }
        let margin = self.options.screening;
        for g in 0..m {
            if self.sel_pos[g] != usize::MAX {
                continue;
            }
            let keep = all
                || match self.layout.all[g] {
                    Row::Path { k, r } => {
                        let (v, lo, hi) = (self.lin.g[k][r], self.lin.lo[k][r], self.lin.hi[k][r]);
                        !(v - lo > margin && hi - v > margin)
                    }
                    Row::Terminal(_) => true,
                };
            if keep {
                self.sel_pos[g] = self.sel.len();
                self.sel.push(g);
            }
        }
        renumber_rows(&self.warm_rows, &mut self.warm, nv, &self.sel_pos);
        self.dense.set_warm_start(&self.warm);
    }

    /// Selects the rows (all of them if `all`) and condenses: the part before `dx0` is known.
    fn prepare_rows(&mut self, all: bool) {
        self.select_rows(all);
        self.cond
            .prepare(&self.lin, &self.layout, &self.sel, &mut self.qp);
    }

    /// Gradient and bounds of the condensed QP for the initial state step `dx0`.
    fn feedback_rows(&mut self, dx0: &SVector<f64, NX>) {
        self.cond.feedback(
            &self.lin,
            &self.layout,
            &self.sel,
            &self.pt.u,
            dx0,
            &mut self.qp,
        );
        self.sol.y_constraints.resize(self.qp.m(), 0.0);
    }

    /// Keeps the dense QP's last active set, rows as global rows.
    fn store_warm_start(&mut self) {
        let nv = P::N * NU;
        renumber_rows(self.dense.warm_start(), &mut self.warm_rows, nv, &self.sel);
    }

    /// Adds to the QP the rows left out that the linearised step `dx`, `du` violates, or every
    /// row left out when `all`. Returns how many were added.
    fn add_rows(&mut self, all: bool) -> usize {
        let n = P::N;
        let tol = self.dense.settings().feas_tol;
        self.added.clear();
        for (g, row) in self.layout.all.iter().enumerate() {
            if self.sel_pos[g] != usize::MAX {
                continue;
            }
            let Row::Path { k, r } = *row else {
                continue;
            };
            let lin = &self.lin;
            let mut v = lin.g[k][r];
            for &x in &self.layout.cx_cols[r] {
                v += lin.Cx[k][(r, x)] * self.dx[k][x];
            }
            if k < n {
                for &c in &self.layout.cu_cols[r] {
                    v += lin.Cu[k][(r, c)] * self.du[k][c];
                }
            }
            let (lo, hi) = (lin.lo[k][r], lin.hi[k][r]);
            if all || v < lo - tol * (1.0 + lo.abs()) || v > hi + tol * (1.0 + hi.abs()) {
                self.added.push(g);
            }
        }
        for &g in &self.added {
            self.sel_pos[g] = self.sel.len();
            self.sel.push(g);
        }
        if !self.added.is_empty() {
            self.cond
                .append_rows(&self.lin, &self.layout, &self.added, &mut self.qp);
        }
        self.sol.y_constraints.resize(self.qp.m(), 0.0);
        self.added.len()
    }

    /// Evaluates the model and its derivatives at the current point.
    fn linearize(&mut self) -> Result<(), Error> {
        let n = P::N;
        let pt = &self.pt;
        let lin = &mut self.lin;
        let mut cost = 0.0;
        let mut next = SVector::<f64, NX>::zeros();
        for k in 0..n {
            P::dynamics_sens(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut next,
                &mut lin.A[k],
                &mut lin.B[k],
            );
            lin.c[k] = next - pt.x[k + 1];
            cost += P::stage_cost_grad(&pt.x[k], &pt.u[k], &pt.p[k], &mut lin.q[k], &mut lin.r[k]);
            P::constraints_jac(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut lin.g[k],
                &mut lin.Cx[k],
                &mut lin.Cu[k],
            );
            P::constraint_bounds(&pt.p[k], &mut lin.lo[k], &mut lin.hi[k]);
            if !(lin.c[k].iter().all(|v| v.is_finite())) {
                return Err(Error::ModelNonFinite {
                    what: "dynamics",
                    stage: k,
                });
            }
            if !(lin.q[k]
                .iter()
                .chain(lin.r[k].iter())
                .all(|v| v.is_finite()))
            {
                return Err(Error::ModelNonFinite {
                    what: "stage cost gradient",
                    stage: k,
                });
            }
            if !(lin.g[k].iter().all(|v| v.is_finite())) {
                return Err(Error::ModelNonFinite {
                    what: "constraints",
                    stage: k,
                });
            }
        }
        let zero_u = SVector::<f64, NU>::zeros();
        cost += P::terminal_cost_grad(&pt.x[n], &pt.p[n], &mut lin.q[n]);
        P::constraints_jac(
            &pt.x[n],
            &zero_u,
            &pt.p[n],
            &mut lin.g[n],
            &mut lin.Cx[n],
            &mut lin.Cu[n],
        );
        P::constraint_bounds(&pt.p[n], &mut lin.lo[n], &mut lin.hi[n]);
        P::terminal_constraints_jac(&pt.x[n], &pt.p[n], &mut lin.gt, &mut lin.Ct);
        P::terminal_constraint_bounds(&pt.p[n], &mut lin.lot, &mut lin.hit);
        if !(lin.q[n]
            .iter()
            .chain(lin.gt.iter())
            .chain(lin.g[n].iter())
            .all(|v| v.is_finite()))
        {
            return Err(Error::ModelNonFinite {
                what: "terminal functions",
                stage: n,
            });
        }
        if !cost.is_finite() {
            return Err(Error::ModelNonFinite {
                what: "objective",
                stage: n,
            });
        }
        lin.cost = cost;
        self.hessian()
    }

    /// Exact cost Hessian, regularised where it is not convex.
    fn hessian(&mut self) -> Result<(), Error> {
        let n = P::N;
        if P::CONSTANT_COST_HESSIAN && self.hessian_ready {
            return Ok(());
        }
        let reg = self.options.regularization;
        for k in 0..n {
            if P::CONSTANT_COST_HESSIAN && k > 0 {
                self.lin.Q[k] = self.lin.Q[0];
                self.lin.S[k] = self.lin.S[0];
                self.lin.R[k] = self.lin.R[0];
                continue;
            }
            let pt = &self.pt;
            P::stage_cost_hess(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &mut self.Qraw,
                &mut self.Sraw,
                &mut self.Rraw,
            );
            let (Q, S, R) = convexify(&self.Qraw, &self.Sraw, &self.Rraw, reg).ok_or(
                Error::ModelNonFinite {
                    what: "stage cost Hessian",
                    stage: k,
                },
            )?;
            self.lin.Q[k] = Q;
            self.lin.S[k] = S;
            self.lin.R[k] = R;
        }
        let pt = &self.pt;
        P::terminal_cost_hess(&pt.x[n], &pt.p[n], &mut self.Qraw_t);
        let zs = SMatrix::<f64, NU, NX>::zeros();
        let big = SMatrix::<f64, NU, NU>::identity();
        let (Q, _, _) = convexify(&self.Qraw_t, &zs, &big, reg).ok_or(Error::ModelNonFinite {
            what: "terminal cost Hessian",
            stage: n,
        })?;
        self.lin.Q[n] = Q;
        self.hessian_ready = true;
        Ok(())
    }

    /// The exact Lagrangian Hessian at the current point, with the multipliers of the last KKT
    /// evaluation (`lam`) and of the point (`mu`), plus `rho c c'` for every active row.
    fn exact_hessian(&mut self) {
        let n = P::N;
        let rho = self.rho;
        let pt = &self.pt;
        let lin = &mut self.lin;
        for k in 0..n {
            self.Lq.fill(0.0);
            self.Ls.fill(0.0);
            self.Lr.fill(0.0);
            P::stage_lagrangian_hess(
                &pt.x[k],
                &pt.u[k],
                &pt.p[k],
                &self.lam[k + 1],
                &pt.mu[k],
                &mut self.Lq,
                &mut self.Ls,
                &mut self.Lr,
            );
            for r in 0..NC {
                if pt.mu[k][r] != 0.0 && !self.layout.control_bound.contains(&Some(r)) {
                    let (cx, cu) = (lin.Cx[k].row(r), lin.Cu[k].row(r));
                    self.Lq += rho * cx.transpose() * cx;
                    self.Ls += rho * cu.transpose() * cx;
                    self.Lr += rho * cu.transpose() * cu;
                }
            }
            lin.Q[k] = (self.Lq + self.Lq.transpose()) * 0.5;
            lin.S[k] = self.Ls;
            lin.R[k] = (self.Lr + self.Lr.transpose()) * 0.5;
        }
        self.Lq.fill(0.0);
        P::terminal_lagrangian_hess(&pt.x[n], &pt.p[n], &pt.mu[n], &pt.mu_t, &mut self.Lq);
        for r in 0..NC {
            if pt.mu[n][r] != 0.0 {
                let cx = lin.Cx[n].row(r);
                self.Lq += rho * cx.transpose() * cx;
            }
        }
        for r in 0..NT {
            if pt.mu_t[r] != 0.0 {
                let ct = lin.Ct.row(r);
                self.Lq += rho * ct.transpose() * ct;
            }
        }
        lin.Q[n] = (self.Lq + self.Lq.transpose()) * 0.5;
        // The next linearisation recomputes the Gauss-Newton blocks.
        self.hessian_ready = false;
        self.prepared = false;
    }

    fn kkt_residual(&mut self) -> Kkt {
        let n = P::N;
        let lin = &self.lin;
        let pt = &self.pt;
        let mut kkt = Kkt::default();
        // Dynamics multipliers by the backward recursion that makes the state rows stationary.
        let mut lam = lin.q[n] + lin.Cx[n].tr_mul(&pt.mu[n]) + lin.Ct.tr_mul(&pt.mu_t);
        for k in (0..n).rev() {
            let gu = lin.r[k] + lin.B[k].tr_mul(&lam) + lin.Cu[k].tr_mul(&pt.mu[k]);
            kkt.stationarity = kkt.stationarity.max(gu.amax());
            self.lam[k + 1] = lam;
            lam = lin.q[k] + lin.A[k].tr_mul(&lam) + lin.Cx[k].tr_mul(&pt.mu[k]);
        }
        for k in 0..n {
            kkt.feasibility = kkt.feasibility.max(lin.c[k].amax());
        }
        for k in 0..=n {
            for r in 0..NC {
                if !P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                    continue;
                }
                let (viol, comp) =
                    row_residual(lin.g[k][r], lin.lo[k][r], lin.hi[k][r], pt.mu[k][r]);
                kkt.feasibility = kkt.feasibility.max(viol);
                kkt.complementarity = kkt.complementarity.max(comp);
            }
        }
        for r in 0..NT {
            let (viol, comp) = row_residual(lin.gt[r], lin.lot[r], lin.hit[r], pt.mu_t[r]);
            kkt.feasibility = kkt.feasibility.max(viol);
            kkt.complementarity = kkt.complementarity.max(comp);
        }
        kkt
    }

    /// Solves the QP of the current linearisation for the initial state step `dx0` and expands
    /// its solution into `dx`, `du`, `mu_qp`. Returns the QP iterations.
    fn solve_qp(&mut self, dx0: &SVector<f64, NX>, iteration: usize) -> Result<usize, Error> {
        let qp_err = |source: QpError| Error::Qp { iteration, source };
        let result = if let Some(sp) = &mut self.sparse {
            let it = sp.solve(
                &self.lin,
                &self.layout,
                &self.pt.u,
                dx0,
                &mut self.du,
                &mut self.mu_qp,
                &mut self.mu_t_qp,
            );
            if it.is_ok() {
                self.expand_states(dx0);
            }
            it
        } else {
            if !self.prepared {
                self.prepare_rows(false);
            }
            self.feedback_rows(dx0);
            // Solve, then add the rows left out that the step violates, until there are none.
            let mut total = 0;
            loop {
                match self.dense.solve_warm(&self.qp, &mut self.sol) {
                    Ok(stats) => {
                        total += stats.iterations;
                        self.expand(dx0);
                        if self.add_rows(false) == 0 {
                            self.store_warm_start();
                            break Ok(total);
                        }
                    }
                    Err(e) => break Err(e),
                }
            }
        };
        self.elastic_step = matches!(result, Err(QpError::Infeasible));
        match result {
            Err(QpError::Infeasible) => self.solve_elastic(dx0).map_err(qp_err),
            other => other.map_err(qp_err),
        }
    }

    /// The elastic QP: every general row gets the slack `tau >= 0` with the penalty
    /// `rho tau + tau^2 / 2`, which minimises the largest violation of the linearised constraints
    /// when they are inconsistent. Simple bounds stay hard.
    fn solve_elastic(&mut self, dx0: &SVector<f64, NX>) -> Result<usize, QpError> {
        if self.sparse.is_some() {
            self.prepare_rows(true);
            self.feedback_rows(dx0);
        }
        // The rows left out are checked against the elastic step without slack, and added if
        // it violates them: then the step is the one of the elastic QP with every row.
        let mut total = 0;
        for round in 0.. {
            // Later rounds start from the active set of the last: its rows keep their places.
            total += self.solve_elastic_rows(round > 0)?;
            self.expand(dx0);
            if self.sparse.is_some() || self.add_rows(false) == 0 {
                break;
            }
        }
        Ok(total)
    }

    /// The elastic QP of the current rows of the condensed QP, solved into `sol`, from the
    /// last elastic active set if `warm`.
    fn solve_elastic_rows(&mut self, warm: bool) -> Result<usize, QpError> {
        let (nv, m) = (self.qp.H.nrows(), self.qp.A.nrows());
        // One elastic row per finite side: `a'z + tau >= lo`, `a'z - tau <= hi`.
        self.elastic_rows.clear();
        for i in 0..m {
            if self.qp.lbA[i].is_finite() {
                self.elastic_rows.push((i, 1.0));
            }
            if self.qp.ubA[i].is_finite() {
                self.elastic_rows.push((i, -1.0));
            }
        }
        let me = self.elastic_rows.len();
        let e = &mut self.elastic;
        e.A.resize_with(me, nv + 1, |_, _| 0.0);
        e.lbA.resize(me, f64::NEG_INFINITY);
        e.ubA.resize(me, f64::INFINITY);
        self.elastic_sol.y_constraints.resize(me, 0.0);
        // A fixed slack penalty: the elastic multipliers are bounded by it, so the merit
        // penalty that follows them cannot grow without bound.
        let rho = ELASTIC_PENALTY;
        for j in 0..nv {
            e.H.col_as_slice_mut(j)[..nv].copy_from_slice(self.qp.H.col_as_slice(j));
        }
        e.g[..nv].copy_from_slice(&self.qp.g);
        e.lb[..nv].copy_from_slice(&self.qp.lb);
        e.ub[..nv].copy_from_slice(&self.qp.ub);
        e.H[(nv, nv)] = 1.0;
        e.g[nv] = rho;
        e.lb[nv] = 0.0;
        e.ub[nv] = f64::INFINITY;
        for j in 0..nv {
            let (src, dst) = (self.qp.A.col_as_slice(j), e.A.col_as_slice_mut(j));
            for (d, &(i, _)) in dst.iter_mut().zip(&self.elastic_rows) {
                *d = src[i];
            }
        }
        let slack = e.A.col_as_slice_mut(nv);
        for (l, &(i, sign)) in self.elastic_rows.iter().enumerate() {
            slack[l] = sign;
            if sign > 0.0 {
                e.lbA[l] = self.qp.lbA[i];
                e.ubA[l] = f64::INFINITY;
            } else {
                e.lbA[l] = f64::NEG_INFINITY;
                e.ubA[l] = self.qp.ubA[i];
            }
        }
        let stats = if warm {
            self.elastic_solver
                .solve_warm(&self.elastic, &mut self.elastic_sol)?
        } else {
            self.elastic_solver
                .solve(&self.elastic, &mut self.elastic_sol)?
        };
        for j in 0..nv {
            self.sol.z[j] = self.elastic_sol.z[j];
            self.sol.y_bounds[j] = self.elastic_sol.y_bounds[j];
        }
        self.sol.y_constraints.fill(0.0);
        for (l, &(i, _)) in self.elastic_rows.iter().enumerate() {
            self.sol.y_constraints[i] += self.elastic_sol.y_constraints[l];
        }
        Ok(stats.iterations)
    }

    /// The state steps from the control steps through the linearised dynamics.
    fn expand_states(&mut self, dx0: &SVector<f64, NX>) {
        self.dx[0] = *dx0;
        for k in 0..P::N {
            self.dx[k + 1] =
                self.lin.A[k] * self.dx[k] + self.lin.B[k] * self.du[k] + self.lin.c[k];
        }
    }

    /// The dense QP's solution as stage steps and stage multipliers.
    fn expand(&mut self, dx0: &SVector<f64, NX>) {
        let n = P::N;
        for k in 0..n {
            for c in 0..NU {
                self.du[k][c] = self.sol.z[self.cond.col(k, c)];
            }
        }
        self.expand_states(dx0);
        for mu in &mut self.mu_qp {
            mu.fill(0.0);
        }
        self.mu_t_qp.fill(0.0);
        for (i, &g) in self.sel.iter().enumerate() {
            match self.layout.all[g] {
                Row::Path { k, r } => self.mu_qp[k][r] = self.sol.y_constraints[i],
                Row::Terminal(r) => self.mu_t_qp[r] = self.sol.y_constraints[i],
            }
        }
        for k in 0..n {
            for c in 0..NU {
                if let Some(r) = self.layout.control_bound[c] {
                    self.mu_qp[k][r] = self.sol.y_bounds[self.cond.col(k, c)];
                }
            }
        }
    }

    /// l1 infeasibility of a point: defects and constraint violations.
    fn infeasibility(&self, pt: &Point<NX, NU, NP, NC, NT>) -> f64 {
        let n = P::N;
        let mut theta = 0.0;
        let mut g = SVector::<f64, NC>::zeros();
        let mut lo = SVector::<f64, NC>::zeros();
        let mut hi = SVector::<f64, NC>::zeros();
        let zero_u = SVector::<f64, NU>::zeros();
        for k in 0..=n {
            if k < n {
                let next = P::dynamics(&pt.x[k], &pt.u[k], &pt.p[k]);
                theta += (next - pt.x[k + 1]).lp_norm(1);
            }
            let u = if k < n { &pt.u[k] } else { &zero_u };
            P::constraints(&pt.x[k], u, &pt.p[k], &mut g);
            P::constraint_bounds(&pt.p[k], &mut lo, &mut hi);
            for r in 0..NC {
                if P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                    theta += (lo[r] - g[r]).max(0.0) + (g[r] - hi[r]).max(0.0);
                }
            }
        }
        if NT > 0 {
            let mut gt = SVector::<f64, NT>::zeros();
            let mut lot = SVector::<f64, NT>::zeros();
            let mut hit = SVector::<f64, NT>::zeros();
            P::terminal_constraints(&pt.x[n], &pt.p[n], &mut gt);
            P::terminal_constraint_bounds(&pt.p[n], &mut lot, &mut hit);
            for r in 0..NT {
                theta += (lot[r] - gt[r]).max(0.0) + (gt[r] - hit[r]).max(0.0);
            }
        }
        theta
    }

    /// Full SQP from the current guess until the KKT conditions hold to `tol`.
    pub fn solve(&mut self) -> Result<SolveReport, Error> {
        let start = Instant::now();
        self.usable()?;
        let Some(x0) = self.x0 else {
            return Err(Error::MissingInitialState);
        };
        let n = P::N;
        self.pt.x[0] = x0;
        self.prepared = false;
        self.elastic_theta = None;
        self.exact = false;
        let zero = SVector::<f64, NX>::zeros();
        let mut qp_iterations = 0;
        let mut iterations = 0;
        self.linearize()?;
        loop {
            let kkt = self.kkt_residual();
            if kkt.max() <= self.options.tol || iterations == self.options.max_iter {
                let status = if kkt.max() <= self.options.tol {
                    SolveStatus::Converged
                } else {
                    SolveStatus::IterationLimit
                };
                return Ok(SolveReport {
                    status,
                    iterations,
                    kkt,
                    objective: self.lin.cost,
                    qp_iterations,
                    time: start.elapsed(),
                });
            }
            if self.exact {
                self.exact_hessian();
            }
            let qp_it = loop {
                match self.solve_qp(&zero, iterations) {
                    // An exact Hessian that is not positive definite on the active rows' normals:
                    // more weight on them, or back to Gauss-Newton.
                    Err(Error::Qp {
                        source: QpError::NotConvex,
                        ..
                    }) if self.exact => {
                        self.rho *= 10.0;
                        if self.rho > RHO_MAX {
                            self.exact = false;
                            self.hessian_ready = false;
                            self.hessian()?;
                            self.prepared = false;
                        } else {
                            self.exact_hessian();
                        }
                    }
                    other => break other?,
                }
            };
            qp_iterations += qp_it;
            // The active set has settled when the QP keeps the last one: switch to the exact
            // Hessian from the next iteration on.
            if self.options.hessian == HessianApprox::Exact
                && !self.exact
                && qp_it == 0
                && !self.elastic_step
                && iterations > 0
            {
                self.exact = true;
                let mu = self.pt.mu.iter().map(|m| m.amax()).fold(0.0, f64::max);
                self.rho = 1.0 + mu;
            }
            iterations += 1;
            // Locally infeasible: the linearisation stays inconsistent and the elastic steps no
            // longer reduce the violation.
            let theta_now = self.infeasibility(&self.pt);
            let stalled = self.elastic_step
                && self
                    .elastic_theta
                    .is_some_and(|before| before - theta_now <= 1e-9 * before.max(1.0));
            self.elastic_theta = self.elastic_step.then_some(theta_now);
            if self.elastic_step && (self.step_norm() <= self.options.tol || stalled) {
                return Ok(SolveReport {
                    status: SolveStatus::Infeasible,
                    iterations,
                    kkt,
                    objective: self.lin.cost,
                    qp_iterations,
                    time: start.elapsed(),
                });
            }

            {
                // Penalty above the largest multiplier of the QP, allowed to come down again
                // (Powell's rule), so that it does not stay inflated by early iterates.
                let mut dual = self.mu_t_qp.amax();
                for k in 0..=n {
                    dual = dual.max(self.mu_qp[k].amax());
                }
                self.qp_dynamics_multipliers();
                for k in 1..=n {
                    dual = dual.max(self.lam[k].amax());
                }
                let floor = 1.1 * dual + 1e-3;
                self.penalty = floor.max(0.5 * (self.penalty + floor));
            }

            // Directional derivative of the l1 merit along the step.
            let mut slope = 0.0;
            for k in 0..n {
                slope += self.lin.q[k].dot(&self.dx[k]) + self.lin.r[k].dot(&self.du[k]);
            }
            slope += self.lin.q[n].dot(&self.dx[n]);
            let theta0 = theta_now;
            let phi0 = self.lin.cost + self.penalty * theta0;
            let dphi = slope - self.penalty * theta0;

            // An inconsistent linearisation (elastic step) is trusted only half-way, which keeps
            // the information of a dynamically inconsistent guess for the next linearisation.
            let mut alpha = if self.elastic_step { 0.5 } else { 1.0 };
            loop {
                self.trial_point(alpha);
                let f = self.objective_of(&self.trial);
                let phi = f + self.penalty * self.infeasibility(&self.trial);
                let accept = phi.is_finite()
                    && (phi <= phi0 + self.options.armijo * alpha * dphi.min(0.0)
                        || alpha <= self.options.min_step);
                if accept {
                    break;
                }
                if alpha == 1.0 && !self.elastic_step && self.kkt_watchdog(kkt.max()) {
                    // The full step was taken on the strength of the KKT residual and the trial
                    // point is linearised already.
                    alpha = 0.0;
                    break;
                }
                alpha *= self.options.backtrack;
            }
            if alpha > 0.0 {
                core::mem::swap(&mut self.pt, &mut self.trial);
                self.prepared = false;
                self.linearize()?;
            }
        }
    }

    /// The merit function can reject full steps that are good near a solution (the Maratos
    /// effect). Accept the full step anyway when it halves the KKT residual; then the trial
    /// point becomes the iterate, linearised. Otherwise restore the iterate's linearisation.
    fn kkt_watchdog(&mut self, kkt: f64) -> bool {
        core::mem::swap(&mut self.pt, &mut self.trial);
        self.prepared = false;
        if self.linearize().is_ok() && self.kkt_residual().max() <= 0.5 * kkt {
            return true;
        }
        core::mem::swap(&mut self.pt, &mut self.trial);
        // The iterate was linearised successfully before, so this cannot fail.
        let restored = self.linearize();
        debug_assert!(restored.is_ok());
        false
    }

    /// Infinity norm of the primal step.
    fn step_norm(&self) -> f64 {
        let x = self.dx.iter().map(|d| d.amax()).fold(0.0, f64::max);
        self.du.iter().map(|d| d.amax()).fold(x, f64::max)
    }

    /// `trial = pt + alpha * step`, multipliers included.
    fn trial_point(&mut self, alpha: f64) {
        let n = P::N;
        self.trial.assign(&self.pt);
        for k in 0..=n {
            self.trial.x[k] += alpha * self.dx[k];
            self.trial.mu[k] += alpha * (self.mu_qp[k] - self.pt.mu[k]);
        }
        for k in 0..n {
            self.trial.u[k] += alpha * self.du[k];
        }
        self.trial.mu_t += alpha * (self.mu_t_qp - self.pt.mu_t);
    }

    /// Multipliers of the linearised dynamics at the QP solution, into `lam`.
    fn qp_dynamics_multipliers(&mut self) {
        let n = P::N;
        let lin = &self.lin;
        let mut lam = lin.Q[n] * self.dx[n]
            + lin.q[n]
            + lin.Cx[n].tr_mul(&self.mu_qp[n])
            + lin.Ct.tr_mul(&self.mu_t_qp);
        for k in (1..n).rev() {
            self.lam[k + 1] = lam;
            lam = lin.Q[k] * self.dx[k]
                + lin.S[k].tr_mul(&self.du[k])
                + lin.q[k]
                + lin.A[k].tr_mul(&lam)
                + lin.Cx[k].tr_mul(&self.mu_qp[k]);
        }
        self.lam[1] = lam;
    }

    /// The QP of the next SQP iteration at the current point, both as the condensed dense QP
    /// (what the native backend solves, in the control steps) and as the uncondensed sparse QP
    /// (what clarabel solves, in the state and control steps). For inspection and benchmarks:
    /// this allocates.
    pub fn export_qp(&mut self) -> Result<(DenseQp, SparseQp), Error> {
        self.usable()?;
        let Some(x0) = self.x0 else {
            return Err(Error::MissingInitialState);
        };
        self.pt.x[0] = x0;
        self.linearize()?;
        let zero = SVector::<f64, NX>::zeros();
        self.prepare_rows(true);
        self.feedback_rows(&zero);
        self.prepared = false;
        let mut sparse = SparseBackend::<NX, NU, NC, NT>::new(P::N, &self.layout);
        sparse.build(&self.lin, &self.layout, &self.pt.u, &zero);
        Ok((self.qp.clone(), sparse.qp().clone()))
    }

    /// Sizes of the diagonal blocks of the condensed Hessian in the variable order of
    /// [`export_qp`](Self::export_qp): one block per group of controls that the model does not
    /// couple (one per robot for independent robots).
    pub fn qp_blocks(&self) -> &[usize] {
        self.cond.blocks()
    }

    /// First half of a real-time iteration: linearises and condenses at the current guess,
    /// before the next state is known. Errors are reported by `rti_feedback`.
    pub fn rti_prepare(&mut self) {
        self.prepare_error = None;
        self.prepared = false;
        if let Err(e) = self.usable().and_then(|()| self.linearize()) {
            self.prepare_error = Some(e);
            return;
        }
        if self.sparse.is_none() {
            self.prepare_rows(false);
        }
        self.prepared = true;
    }

    /// Second half of a real-time iteration: one QP for the measured state `x0` and the full
    /// step. The report's KKT residual is the one of the point before the step.
    pub fn rti_feedback(&mut self, x0: &[f64]) -> Result<SolveReport, Error> {
        let start = Instant::now();
        self.usable()?;
        length("initial state", x0, NX)?;
        finite("initial state", x0)?;
        if let Some(e) = self.prepare_error.take() {
            return Err(e);
        }
        if !self.prepared {
            return Err(Error::NotPrepared);
        }
        let n = P::N;
        let x0 = SVector::<f64, NX>::from_column_slice(x0);
        let dx0 = x0 - self.pt.x[0];
        let kkt = self.kkt_residual();
        let qp_iterations = self.solve_qp(&dx0, 0)?;
        for k in 0..=n {
            self.pt.x[k] += self.dx[k];
        }
        self.pt.x[0] = x0;
        for k in 0..n {
            self.pt.u[k] += self.du[k];
        }
        self.pt.mu.copy_from_slice(&self.mu_qp);
        self.pt.mu_t = self.mu_t_qp;
        self.x0 = Some(x0);
        self.prepared = false;
        Ok(SolveReport {
            status: SolveStatus::RealTimeIteration,
            iterations: 1,
            kkt,
            objective: self.objective_of(&self.pt),
            qp_iterations,
            time: start.elapsed(),
        })
    }
}

/// `to = from` with the general rows renumbered, row `i` (index `nv + i`) becoming row
/// `row[i]`; bounds (indices below `nv`) keep theirs.
fn renumber_rows(
    from: &[ActiveConstraint],
    to: &mut Vec<ActiveConstraint>,
    nv: usize,
    row: &[usize],
) {
    to.clear();
    to.extend(from.iter().map(|c| ActiveConstraint {
        index: if c.index < nv {
            c.index
        } else {
            nv + row[c.index - nv]
        },
        side: c.side,
    }));
}

/// Violation of `lo <= g <= hi` and the complementarity residual of its multiplier.
fn row_residual(g: f64, lo: f64, hi: f64, mu: f64) -> (f64, f64) {
    let viol = (lo - g).max(g - hi).max(0.0);
    let comp = if mu > 0.0 {
        if hi.is_finite() {
            (mu * (hi - g)).abs()
        } else {
            mu
        }
    } else if mu < 0.0 {
        if lo.is_finite() {
            (mu * (g - lo)).abs()
        } else {
            -mu
        }
    } else {
        0.0
    };
    (viol, comp)
}

/// The stage Hessian `[Q S'; S R]` made convex by the smallest multiple of the identity (found
/// by trial Cholesky factorisations, growing tenfold) that makes `R >= reg I` and the Schur
/// complement `Q - S' R^-1 S` positive semidefinite; a convex Hessian is left untouched. `None`
/// if the Hessian is not finite.
fn convexify<const NX: usize, const NU: usize>(
    Q: &SMatrix<f64, NX, NX>,
    S: &SMatrix<f64, NU, NX>,
    R: &SMatrix<f64, NU, NU>,
    reg: f64,
) -> Option<(
    SMatrix<f64, NX, NX>,
    SMatrix<f64, NU, NX>,
    SMatrix<f64, NU, NU>,
)> {
    if !(Q
        .iter()
        .chain(S.iter())
        .chain(R.iter())
        .all(|v| v.is_finite()))
    {
        return None;
    }
    let mut Q = (Q + Q.transpose()) * 0.5;
    let mut R = (R + R.transpose()) * 0.5;
    let scale = 1.0 + R.amax() + Q.amax() + S.amax();
    let mut tau = 0.0;
    let chol = loop {
        let shifted = R - SMatrix::<f64, NU, NU>::identity() * (reg - tau);
        if shifted.cholesky().is_some() {
            R += SMatrix::<f64, NU, NU>::identity() * tau;
            break R.cholesky()?;
        }
        tau = if tau == 0.0 {
            reg.max(1e-10 * scale)
        } else {
            tau * 10.0
        };
        if tau > 1e12 * scale {
            return None;
        }
    };
    let schur = Q - S.transpose() * chol.solve(S);
    let mut tau = 0.0;
    loop {
        let shifted = schur + SMatrix::<f64, NX, NX>::identity() * (reg + tau);
        if shifted.cholesky().is_some() {
            Q += SMatrix::<f64, NX, NX>::identity() * tau;
            return Some((Q, *S, R));
        }
        tau = if tau == 0.0 {
            reg.max(1e-10 * scale)
        } else {
            tau * 10.0
        };
        if tau > 1e12 * scale {
            return None;
        }
    }
}
