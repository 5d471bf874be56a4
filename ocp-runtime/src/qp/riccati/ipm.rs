//! The interior-point iteration (Mehrotra predictor-corrector) around the Riccati recursion.

use super::kernels::*;
use super::lqr;
use super::stage::Stage;
use super::{OcpQp, OcpQpDims, OcpQpSolution};
use crate::qp::{QpError, QpStats};

/// Settings of [`RiccatiSolver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiccatiSettings {
    /// Maximum number of interior-point iterations (default 50).
    pub max_iter: usize,
    /// Tolerance on stationarity and primal feasibility, relative to `1 +` the largest
    /// gradient / offset / finite bound (default `1e-10`; a soft row's slack stationarity
    /// relative to the largest `l1`). The mean complementarity must be below `1e-2 tol`; it is
    /// not driven below `1e-3 tol`, where the barrier terms would reach `1e15` and the Newton
    /// systems would lose all accuracy (with soft rows both times the largest multiplier, if
    /// above 1: a multiplier `lam` puts its constraint's slack at `mu / lam` and its barrier
    /// weight at `lam^2 / mu`, and violated soft rows have multipliers of the size of their
    /// `l1`).
    pub tol: f64,
    /// Smallest fraction of the step to the boundary that is taken (default 0.995); the
    /// fraction is `max(tau, 1 - mu)` at the mean complementarity `mu`.
    pub tau: f64,
    /// A multiplier above this (relative to the data scale) while the iterate is still
    /// infeasible ends the solve with [`QpError::Infeasible`] (default `1e10`).
    pub infeasible_lam: f64,
    /// Polish the interior-point solution: the active set read off it (multiplier above slack)
    /// is solved as an equality-constrained QP by a few augmented-Lagrangian steps on one
    /// Riccati factorisation, which removes the `O(mu / multiplier)` error of weakly active
    /// constraints. The polished point is kept only if it is feasible with correctly signed
    /// multipliers (default on).
    pub polish: bool,
    /// Start from the previous solution's primal point (slacks pushed to at least `1e-2` and
    /// the multipliers re-centred) instead of from zero (default off: on the QPs of an SQP it saves
    /// about a third of the iterations, but a primal warm start of an interior point is fragile).
    /// A warm solve that ends at the iteration limit is solved once more from the cold start.
    pub warm_start: bool,
    /// With [`warm_start`](Self::warm_start), whether the previous solution's primal point is
    /// kept (default on); off, the primal point starts at zero and only the slacks and
    /// multipliers start from the previous solve, as suits QPs in step variables, whose
    /// previous solution says little about the next one (an SQP's and the real-time
    /// iteration's, which the structured backend starts this way, with
    /// [`warm_dual`](Self::warm_dual)).
    pub warm_primal: bool,
    /// With [`warm_start`](Self::warm_start), whether the previous solution's multipliers and
    /// slacks are kept (each at least `1e-4`) instead of re-centred at `1e-2` (default off).
    /// Where the active set and the multipliers change little from one QP to the next (the
    /// QPs of an SQP near convergence, the real-time iteration's), an active constraint then
    /// starts near its boundary with its multiplier: 2-3 iterations instead of 9-10 in the
    /// Gauss-Newton tail of the quadrotor of the benches.
    pub warm_dual: bool,
    /// With [`warm_start`](Self::warm_start) and [`polish`](Self::polish), first try the
    /// previous solution's active set: the QP with those sides as equalities, solved by the
    /// polishing steps on one Riccati factorisation, is the solution if it passes the
    /// polishing's acceptance tests (feasible, stationary, multipliers of the right sign), and
    /// the interior point runs from the warm start otherwise (default off). Where the active
    /// set holds from one QP to the next (an MPC loop once its constraints settle) this replaces
    /// the interior point's iterations by one factorisation; QPs with soft rows always take
    /// the interior point.
    pub guess_active: bool,
}

impl Default for RiccatiSettings {
    fn default() -> Self {
        Self {
            max_iter: 50,
            tol: 1e-10,
            tau: 0.995,
            infeasible_lam: 1e10,
            polish: true,
            warm_start: false,
            warm_primal: true,
            warm_dual: false,
            guess_active: false,
        }
    }
}

/// The structured backend: the uncondensed stage-wise QP solved by an interior-point method
/// whose Newton systems are solved by a Riccati recursion.
///
/// # The problem
///
/// ```text
/// minimise    sum_{k=0}^{N} 1/2 [u_k; x_k]' [R_k S_k; S_k' Q_k] [u_k; x_k] + r_k'u_k + q_k'x_k
/// subject to  x_{k+1} = A_k x_k + B_k u_k + b_k                 k = 0..N-1
///             lg_k <= C_k x_k + D_k u_k <= ug_k                 (ng_k general rows)
///             lbu_k <= u_k <= ubu_k,  lbx_k <= x_k <= ubx_k     (entries may be +-inf)
/// ```
///
/// where a soft row ([`OcpQp::soft`]) is `lg - s <= C x + D u <= ug + s` with a slack
/// `s >= 0` of its own and `l1 s + l2/2 s^2` added to the cost.
///
/// with stage sizes `nx_k`, `nu_k`, `ng_k` ([`OcpQpDims`]; `nu_N` is usually 0). The initial
/// state is fixed as acados fixes it, by bounds `lbx_0 == ubx_0` (then `x_0` is eliminated from
/// the Newton systems and its bound multipliers are the equality multipliers), or left out
/// altogether with `nx_0 = 0` and `A_0 x_0` folded into `b_0`. Other bounds or rows with
/// `lo == hi` are kept as two-sided inequalities.
///
/// # The method
///
/// A primal-dual interior point (Mehrotra's predictor-corrector) on the slack form of the
/// inequalities. Eliminating slacks and multipliers from each Newton system leaves an
/// equality-constrained LQ problem with the stage Hessians `H_k + G_k' Sigma_k G_k`, which the
/// classical Riccati recursion solves in `O(N (nx + nu)^3)` (a soft row's slack is eliminated
/// from its row's entry, a diagonal change of the row's weight and right-hand side, so the
/// factorisation keeps its size and soft rows cost `O(1)` each per iteration): backwards
///
/// ```text
/// Re = R + B'P B,  Se' = S' + A'P B,  Re = L L',  W' = Se' L^-T,
/// P_k = Q + A'P A - W'W,  p_k = q + A'(p + P b) - W' L^-1 (r + B'(p + P b)),
/// ```
///
/// and forwards `u_k = -L^-T (W x_k + L^-1 (...))`, `x_{k+1} = A x_k + B u_k + b`,
/// `pi_k = P_{k+1} x_{k+1} + p_{k+1}`. The predictor and the corrector share one
/// factorisation.
///
/// # Flops per iteration
///
/// Per stage of `nx` states, `nu` controls and `nx1` next states (`n = nx = nx1`, `m = nu`),
/// the factorisation ([`RiccatiSolver::factor_flops`]) costs
///
/// ```text
/// P B: 2 n^2 m   A'(P B): 2 n^2 m   B'(P B): n m^2 (lower)   P A: 2 n^3   A'(P A): n^3 (lower)
/// Re = L L': m^3/3   W' = Se' L^-T: n m^2   P -= W'W: n^2 m (lower)
/// total about 3 n^3 + 5 n^2 m + 2 n m^2 + m^3/3
/// ```
///
/// the two substitutions (predictor and corrector) `2 (8 n^2 + 8 n m + 2 m^2)`, the residuals
/// `6 n^2 + 8 n m + 2 m^2` and the rows `O(ng (n + m))` (a row on one state, a bound written
/// as a row, costs `O(n)`). On the chain of masses (`n = 21`, `m = 3`, 3 rows) that is about
/// 35 kflop of factorisation and 11 kflop of the rest per stage and iteration; on the
/// quadrotor of the benches (`n = 12`, `m = 4`, 1 row) 8.5 and 4.4 kflop.
///
/// HPIPM's square-root form (`P = Lp Lp'`, `M = Lp'[B A]` by triangular products, `B'PB`,
/// `A'PB`, `A'PA` as `M'M`) costs about `7/3 n^3 + 4 n^2 m + 2 n m^2 + m^3/3`, 22% less at
/// these sizes, but only with kernels that gain from the triangles: with faer's (a triangle is
/// copied into a full matrix below about 24 rows, and products with a transposed factor are
/// slower) it measured 1.2-1.4x slower per QP on both problems of the `ipm` bench, and it needs
/// `P_k` positive definite (Gauss-Newton Hessians with unweighted states make it semidefinite).
/// The classical form is kept.
///
/// # Multipliers
///
/// Stationarity of the solution ([`OcpQpSolution`]) reads
///
/// ```text
/// R u + S x + r + B'pi_k + lam_u + D'lam_g = 0
/// Q x + S'u + q + A'pi_k - pi_{k-1} + lam_x + C'lam_g = 0
/// ```
///
/// with the signs of the [QP module](crate::qp): a bound or row multiplier is `>= 0` when its upper
/// side is active and `<= 0` when its lower side is. A soft row's multiplier satisfies
/// `|lam_g| <= l1 + l2 s`, with equality where `s > 0` ([`OcpQpSolution::s`]).
///
/// Primal-dual interior-point solver for [`OcpQp`]s of fixed sizes whose Newton systems are
/// solved by a Riccati recursion . All memory is allocated by
/// [`RiccatiSolver::new`]; [`RiccatiSolver::solve`] allocates nothing (on another thread than
/// the constructing one, after [`RiccatiSolver::warm_up_thread`] there).
#[derive(Clone, Debug)]
pub struct RiccatiSolver {
    dims: OcpQpDims,
    settings: RiccatiSettings,
    pub(super) st: Vec<Stage>,
    /// Whether the stored iterate is a solution (for the warm start).
    solved: bool,
    /// Whether the stages' `act` hold the active set of that solution (its polishing kept a
    /// point), for [`RiccatiSettings::guess_active`].
    pub(super) active_known: bool,
    /// Weight of the slacks' stationarity residuals in the stationarity measure (the data
    /// scale over the largest `l1`).
    rs_weight: f64,
    flops: f64,
    /// Iterations of the last solve, failed ones included.
    iterations: usize,
}

/// Lowers `alpha` to keep `z + alpha dz >= 0`.
fn max_step(alpha: &mut f64, z: f64, dz: f64) {
    if dz < 0.0 {
        let a = -z / dz;
        if a < *alpha {
            *alpha = a;
        }
    }
}

impl RiccatiSolver {
    /// A solver for QPs of sizes `dims`.
    pub fn new(dims: &OcpQpDims, settings: RiccatiSettings) -> Self {
        let n = dims.horizon();
        let st = (0..=n)
            .map(|k| {
                let nx1 = if k < n { dims.nx[k + 1] } else { 0 };
                Stage::new(dims.nx[k], dims.nu[k], nx1, dims.ng[k], k == 0)
            })
            .collect();
        let flops = (0..=n)
            .map(|k| {
                let nx1 = if k < n { dims.nx[k + 1] } else { 0 };
                lqr::factor_flops(dims.nx[k], dims.nu[k], nx1)
            })
            .sum();
        super::kernels::warm_up_thread();
        Self {
            dims: dims.clone(),
            settings,
            st,
            solved: false,
            active_known: false,
            rs_weight: 1.0,
            flops,
            iterations: 0,
        }
    }

    /// Creates faer's per-thread matrix-multiply buffers on the calling thread (done by
    /// [`RiccatiSolver::new`] on its thread), so that solves on this thread allocate nothing.
    pub fn warm_up_thread(&self) {
        super::kernels::warm_up_thread();
    }

    /// The sizes.
    pub fn dims(&self) -> &OcpQpDims {
        &self.dims
    }

    /// The settings.
    pub fn settings(&self) -> &RiccatiSettings {
        &self.settings
    }

    /// The settings, to change.
    pub fn settings_mut(&mut self) -> &mut RiccatiSettings {
        &mut self.settings
    }

    /// Interior-point iterations of the last [`solve`](Self::solve), failed or not.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Flops of one Riccati factorisation (the dominant cost of an iteration; the two
    /// substitutions and the residuals add `O(N (nx + nu)^2)`).
    pub fn factor_flops(&self) -> f64 {
        self.flops
    }

    /// Solves `qp` into `sol` (both of this solver's sizes). `QpStats::iterations` counts the
    /// interior-point iterations.
    pub fn solve(&mut self, qp: &OcpQp, sol: &mut OcpQpSolution) -> Result<QpStats, QpError> {
        if qp.dims != self.dims {
            return Err(QpError::Backend {
                message: "OcpQp sizes differ from the solver's".into(),
            });
        }
        qp.validate()?;
        self.solve_valid(qp, sol)
    }

    /// [`solve`](Self::solve) of a QP known to be valid and of this solver's sizes (built by
    /// the crate from checked data).
    pub(crate) fn solve_valid(
        &mut self,
        qp: &OcpQp,
        sol: &mut OcpQpSolution,
    ) -> Result<QpStats, QpError> {
        let warm = self.settings.warm_start && self.solved;
        self.solved = false;
        let known = std::mem::take(&mut self.active_known);
        match self.solve_from(qp, sol, warm, known) {
            Err(QpError::IterationLimit { iterations }) if warm => {
                // a warm start the active set moved away from: once more from the centred start
                let r = self.solve_from(qp, sol, false, false);
                self.iterations += iterations;
                r
            }
            r => r,
        }
    }

    /// The interior-point iteration from the cold or (with `warm`) the warm start.
    fn solve_from(
        &mut self,
        qp: &OcpQp,
        sol: &mut OcpQpSolution,
        warm: bool,
        known: bool,
    ) -> Result<QpStats, QpError> {
        self.iterations = 0;
        let x0_fixed = qp.initial_state_fixed();
        let (scale, dual) = self.load(qp, x0_fixed, warm)?;
        self.rs_weight = scale / dual;
        let soft = self.st.iter().any(|s| s.ms.contains(&1.0));
        let s = self.settings;
        let ncomp: f64 = self
            .st
            .iter()
            .map(|s| s.mlo.iter().chain(&s.mhi).chain(&s.mb).sum::<f64>())
            .sum();
        if warm
            && known
            && s.guess_active
            && s.polish
            && !soft
            && self.guess(qp, x0_fixed, ncomp, scale)
        {
            self.write_solution(x0_fixed, sol);
            self.solved = true;
            self.active_known = true;
            return Ok(QpStats { iterations: 0 });
        }
        let mut it = 0;
        loop {
            let (stat, feas, mu, lam_max) = self.residuals(qp, x0_fixed, ncomp);
            // with soft rows, complementarity relative to the multipliers' size: a multiplier
            // `lam` has its constraint's slack at `mu / lam`, and its barrier weight at
            // `lam^2 / mu` (violated soft rows have multipliers of the size of their `l1`)
            let lam_scale = if soft { lam_max.max(1.0) } else { 1.0 };
            if stat <= s.tol * scale && feas <= s.tol * scale && mu <= 1e-2 * s.tol * lam_scale {
                break;
            }
            if !(stat.is_finite() && feas.is_finite() && mu.is_finite()) {
                return Err(QpError::Backend {
                    message: "non-finite interior-point iterate".into(),
                });
            }
            if feas > s.tol * scale && lam_max > s.infeasible_lam * scale {
                return Err(QpError::Infeasible);
            }
            if it == s.max_iter {
                return Err(QpError::IterationLimit { iterations: it });
            }
            it += 1;
            self.iterations = it;
            self.build_hessians(qp, x0_fixed, true);
            if lqr::factor(&mut self.st, x0_fixed).is_err() {
                return Err(QpError::NotConvex);
            }
            // predictor
            self.newton_rhs(0.0, false);
            lqr::solve(&mut self.st, x0_fixed);
            self.recover();
            let mut alpha = self.step_length(1.0);
            let mu_aff = if ncomp > 0.0 {
                self.complementarity_after(alpha) / ncomp
            } else {
                0.0
            };
            let sigma = if mu > 0.0 {
                (mu_aff / mu).clamp(0.0, 1.0).powi(3)
            } else {
                0.0
            };
            // corrector
            if ncomp > 0.0 {
                self.newton_rhs((sigma * mu).max(1e-3 * s.tol * lam_scale), true);
                lqr::solve(&mut self.st, x0_fixed);
                self.recover();
                // closer to the boundary as the barrier falls (`1 - mu`, as IPOPT's
                // `tau = max(tau_min, 1 - mu)`): the last iterations keep their full steps
                alpha = self.step_length(s.tau.max(1.0 - mu));
            }
            self.take_step(alpha);
        }
        if s.polish {
            self.active_known = self.polish(qp, x0_fixed, ncomp, scale);
        }
        self.write_solution(x0_fixed, sol);
        self.solved = true;
        Ok(QpStats { iterations: it })
    }

    /// Residuals at the current iterate, stored in the stages; returns (stationarity,
    /// feasibility, mean complementarity, largest multiplier).
    pub(super) fn residuals(
        &mut self,
        qp: &OcpQp,
        x0_fixed: bool,
        ncomp: f64,
    ) -> (f64, f64, f64, f64) {
        let (mut stat, mut feas, mut comp, mut lmax) = (0.0f64, 0.0f64, 0.0, 0.0f64);
        let nst = self.st.len();
        let rs_weight = self.rs_weight;
        for k in 0..nst {
            let (head, tail) = self.st.split_at_mut(k);
            let s = &mut tail[0];
            let (n, m, n1) = (s.nx, s.nu, s.nx1);
            // stationarity: H z + g + dynamics + G'(lh - ll)
            s.gu.copy_from_slice(qp.r[k].as_slice());
            s.gx.copy_from_slice(qp.q[k].as_slice());
            gemv_n(m, m, 1.0, qp.R[k].as_slice(), &s.u, &mut s.gu);
            gemv_n(m, n, 1.0, qp.S[k].as_slice(), &s.x, &mut s.gu);
            gemv_n(n, n, 1.0, qp.Q[k].as_slice(), &s.x, &mut s.gx);
            gemv_n(n, m, 1.0, &s.st, &s.u, &mut s.gx);
            if n1 > 0 {
                gemv_n(m, n1, 1.0, &s.bt, &s.pi, &mut s.gu);
                gemv_n(n, n1, 1.0, &s.at, &s.pi, &mut s.gx);
            }
            if k > 0 {
                for (g, p) in s.gx.iter_mut().zip(&head[k - 1].pi) {
                    *g -= p;
                }
            }
            // entries without a finite side (`idx` lists the others) have no multipliers
            s.v.fill(0.0);
            for &i in &s.idx[..s.nidx] {
                s.v[i] = s.lh[i] - s.ll[i];
                lmax = lmax.max(s.ll[i]).max(s.lh[i]);
            }
            stat = stat.max(s.soft_stationarity() * rs_weight);
            s.add_gt();
            s.rsu.copy_from_slice(&s.gu);
            s.rsx.copy_from_slice(&s.gx);
            for v in &s.rsu {
                stat = stat.max(v.abs());
            }
            if !(k == 0 && x0_fixed) {
                for v in &s.rsx {
                    stat = stat.max(v.abs());
                }
            }
            // inequalities
            let mut cv = std::mem::take(&mut s.cv);
            s.constraint_values(&s.u, &s.x, &mut cv);
            s.cv = cv;
            for &i in &s.idx[..s.nidx] {
                // a soft entry's slack widens both sides
                let ss = s.ss[i];
                s.rl[i] = if s.mlo[i] != 0.0 {
                    s.cv[i] - s.lo[i] + ss - s.tl[i]
                } else {
                    0.0
                };
                s.rh[i] = if s.mhi[i] != 0.0 {
                    s.hi[i] - s.cv[i] + ss - s.th[i]
                } else {
                    0.0
                };
                feas = feas.max(s.rl[i].abs()).max(s.rh[i].abs());
                comp += s.mlo[i] * s.tl[i] * s.ll[i] + s.mhi[i] * s.th[i] * s.lh[i];
                comp += s.mb[i] * ss * s.ls[i];
            }
        }
        // dynamics: rd_k = A x_k + B u_k + b_k - x_{k+1}
        for k in 0..nst.saturating_sub(1) {
            let (head, tail) = self.st.split_at_mut(k + 1);
            let s = &mut head[k];
            let (n, m, n1) = (s.nx, s.nu, s.nx1);
            s.rd.copy_from_slice(qp.b[k].as_slice());
            gemv_n(n1, n, 1.0, &s.a, &s.x, &mut s.rd);
            gemv_n(n1, m, 1.0, &s.bm, &s.u, &mut s.rd);
            for (r, x) in s.rd.iter_mut().zip(&tail[0].x) {
                *r -= x;
                feas = feas.max(r.abs());
            }
        }
        let mu = if ncomp > 0.0 { comp / ncomp } else { 0.0 };
        (stat, feas, mu, lmax)
    }

    /// The Newton-system Hessians `H + G' Sigma G`, with `Sigma` from the barrier (or, without
    /// `barrier`, as given in each stage's `v`).
    pub(super) fn build_hessians(&mut self, qp: &OcpQp, x0_fixed: bool, barrier: bool) {
        for (k, s) in self.st.iter_mut().enumerate() {
            let (n, m, ng) = (s.nx, s.nu, s.ng);
            s.hq.copy_from_slice(qp.Q[k].as_slice());
            s.hr.copy_from_slice(qp.R[k].as_slice());
            s.hst.copy_from_slice(&s.st);
            if barrier {
                s.v.fill(0.0);
                for &i in &s.idx[..s.nidx] {
                    s.v[i] = s.mlo[i] * s.ll[i] / s.tl[i] + s.mhi[i] * s.lh[i] / s.th[i];
                }
                s.soft_weights();
            }
            for i in 0..m {
                s.hr[i * m + i] += s.v[i];
            }
            if !(k == 0 && x0_fixed) {
                for i in 0..n {
                    s.hq[i * n + i] += s.v[m + i];
                }
            }
            // rows: R += D' Sig D, S' += C' Sig D, Q += C' Sig C
            let sig = &s.v[m + n..m + n + ng];
            if s.dense_rows {
                let w = &mut s.rw;
                add_row_weights_dense(n, m, sig, &s.ct, &s.dt, w, &mut s.hq, &mut s.hst, &mut s.hr);
            } else {
                add_row_weights(n, m, sig, &s.ct, &s.dt, &mut s.hq, &mut s.hst, &mut s.hr);
            }
        }
    }

    /// The LQ right-hand side `gu, gx` (from the stationarity residuals) and `rd` for the
    /// complementarity target `target`; with `corrector`, the second-order term of the
    /// predictor step (still in `dtl, dll, ...`) is included.
    fn newton_rhs(&mut self, target: f64, corrector: bool) {
        for s in &mut self.st {
            s.v.fill(0.0);
            for j in 0..s.nidx {
                let i = s.idx[j];
                let mut cl = s.tl[i] * s.ll[i] - target;
                let mut ch = s.th[i] * s.lh[i] - target;
                if corrector {
                    cl += s.dtl[i] * s.dll[i];
                    ch += s.dth[i] * s.dlh[i];
                }
                // keep the complementarity residuals for recover()
                s.dll[i] = cl;
                s.dlh[i] = ch;
                let vl = s.mlo[i] * (cl + s.ll[i] * s.rl[i]) / s.tl[i];
                let vh = s.mhi[i] * (ch + s.lh[i] * s.rh[i]) / s.th[i];
                s.v[i] = vl - vh;
                if s.ms[i] != 0.0 {
                    s.soft_rhs(i, vl, vh, target, corrector);
                }
            }
            s.gu.copy_from_slice(&s.rsu);
            s.gx.copy_from_slice(&s.rsx);
            s.add_gt();
        }
    }

    /// Slack and multiplier steps from the primal step (`dll`, `dlh` hold the complementarity
    /// residuals on entry).
    fn recover(&mut self) {
        for s in &mut self.st {
            let mut cv = std::mem::take(&mut s.v);
            s.constraint_values(&s.du, &s.dx, &mut cv);
            s.v = cv;
            for j in 0..s.nidx {
                let i = s.idx[j];
                let dc = s.v[i];
                let ds = if s.ms[i] != 0.0 {
                    s.soft_step(i, dc)
                } else {
                    0.0
                };
                s.dtl[i] = s.mlo[i] * (dc + ds + s.rl[i]);
                s.dth[i] = s.mhi[i] * (s.rh[i] - dc + ds);
                s.dll[i] = s.mlo[i] * (-s.dll[i] - s.ll[i] * s.dtl[i]) / s.tl[i];
                s.dlh[i] = s.mhi[i] * (-s.dlh[i] - s.lh[i] * s.dth[i]) / s.th[i];
            }
        }
    }

    /// `tau` times the largest step keeping slacks and multipliers positive, at most 1.
    fn step_length(&self, tau: f64) -> f64 {
        let mut a = 1.0f64;
        for s in &self.st {
            for &i in &s.idx[..s.nidx] {
                if s.mlo[i] != 0.0 {
                    max_step(&mut a, s.tl[i], s.dtl[i]);
                    max_step(&mut a, s.ll[i], s.dll[i]);
                }
                if s.mhi[i] != 0.0 {
                    max_step(&mut a, s.th[i], s.dth[i]);
                    max_step(&mut a, s.lh[i], s.dlh[i]);
                }
                if s.mb[i] != 0.0 {
                    max_step(&mut a, s.ss[i], s.dss[i]);
                    max_step(&mut a, s.ls[i], s.dls[i]);
                }
            }
        }
        (tau * a).min(1.0)
    }

    fn complementarity_after(&self, a: f64) -> f64 {
        let mut c = 0.0;
        for s in &self.st {
            for &i in &s.idx[..s.nidx] {
                c += s.mlo[i] * (s.tl[i] + a * s.dtl[i]) * (s.ll[i] + a * s.dll[i]);
                c += s.mhi[i] * (s.th[i] + a * s.dth[i]) * (s.lh[i] + a * s.dlh[i]);
                c += s.mb[i] * (s.ss[i] + a * s.dss[i]) * (s.ls[i] + a * s.dls[i]);
            }
        }
        c
    }

    fn take_step(&mut self, a: f64) {
        for s in &mut self.st {
            for (z, d) in s.u.iter_mut().zip(&s.du) {
                *z += a * d;
            }
            for (z, d) in s.x.iter_mut().zip(&s.dx) {
                *z += a * d;
            }
            // the Riccati multipliers are the new multipliers' step (pi + dpi)
            for (z, d) in s.pi.iter_mut().zip(&s.dpi) {
                *z += a * d;
            }
            for &i in &s.idx[..s.nidx] {
                if s.mlo[i] != 0.0 {
                    s.tl[i] += a * s.dtl[i];
                    s.ll[i] += a * s.dll[i];
                }
                if s.mhi[i] != 0.0 {
                    s.th[i] += a * s.dth[i];
                    s.lh[i] += a * s.dlh[i];
                }
                if s.ms[i] != 0.0 {
                    s.ss[i] += a * s.dss[i];
                }
                if s.mb[i] != 0.0 {
                    s.ls[i] += a * s.dls[i];
                }
            }
        }
    }
}
