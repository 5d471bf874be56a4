//! The default backend: the QP condensed onto the control steps ([`crate::condense`]), with
//! constraint screening, solved by the native dense active-set solver, warm-started across
//! iterations and updates. A problem with soft rows solves the QP with their slacks
//! ([`Slacks`]).
#![allow(non_snake_case)]

use super::elastic::Elastic;
use super::screening::Screening;
use super::slacks::Slacks;
use super::{Backend, StageQp, Step};
use crate::condense::{Condenser, Patterns};
use crate::options::SqpOptions;
use crate::qp::{DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution};
use crate::stage::{Layout, Row};

/// Work memory of the condensed backend, allocated once.
pub(crate) struct Condensed<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    cond: Condenser<NX, NU, NC, NT>,
    qp: DenseQp,
    sol: QpSolution,
    dense: DenseQpSolver,
    elastic: Elastic,
    screen: Screening,
    /// The QP with the slacks of the soft rows, for a problem that has them.
    slacks: Option<Slacks>,
    /// Screening margin ([`SqpOptions::screening`]).
    margin: f64,
    /// Whether every row is condensed, in its global order (no screening).
    all_rows: bool,
    /// Whether `qp.H` holds the Hessian of the current linearisation: the condensing gives
    /// the dense solver the Hessian's factor instead when it can, and the Hessian is formed
    /// only for the QPs that extend it (elastic, slacks) or for inspection.
    hessian_formed: bool,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Condensed<NX, NU, NC, NT> {
    /// For a horizon of `n` stages; with every row in the QP if `all_rows`.
    pub fn new(
        n: usize,
        layout: &Layout,
        patterns: &Patterns,
        options: &SqpOptions,
        all_rows: bool,
    ) -> Self {
        let (nv, m) = (n * NU, layout.m);
        let settings = DenseQpSettings {
            max_iter: Some(if options.qp_max_iter > 0 {
                options.qp_max_iter
            } else {
                10 * (nv + m) + 100
            }),
            ..DenseQpSettings::default()
        };
        // The condensed Hessian is block diagonal over control groups the model does not
        // couple; the QP factorises the blocks alone. The block sizes sum to N * NU by
        // construction, so declaring them cannot fail.
        let cond = Condenser::new(n, patterns);
        let mut dense = DenseQpSolver::new(nv, m, settings);
        let declared = dense.set_diagonal_blocks(cond.blocks()).is_ok();
        debug_assert!(declared);
        let screen = Screening::new::<NU>(n, m, |k, c| cond.col(k, c));
        let slacks = layout
            .any_soft
            .then(|| Slacks::new(nv, layout, settings, cond.blocks()));
        Self {
            slacks,
            elastic: Elastic::new(nv, m, settings, cond.blocks()),
            cond,
            qp: DenseQp::new(nv, m),
            sol: QpSolution::new(nv, m),
            dense,
            screen,
            margin: options.screening,
            all_rows,
            hessian_formed: false,
        }
    }

    /// Forms `qp.H` if only its factor was computed.
    fn form_hessian(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        if !self.hessian_formed {
            self.cond.hessian_into(qp.lin, &mut self.qp);
            self.hessian_formed = true;
        }
    }

    /// Gradient and bounds of the condensed QP for `qp.dx0`.
    fn feedback(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        self.cond.feedback(
            qp.lin,
            qp.layout,
            &self.screen.sel,
            qp.u,
            qp.dx0,
            &mut self.qp,
        );
        self.sol.y_constraints.resize(self.qp.m(), 0.0);
    }

    /// Adds to the QP the rows left out that the step violates. Returns how many were added.
    fn add_rows(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>, step: &Step<NX, NU, NC, NT>) -> usize {
        let tol = self.dense.settings().feas_tol;
        let added = self.screen.violated(qp, step, tol, false);
        if added > 0 {
            self.cond
                .append_rows(qp.lin, qp.layout, &self.screen.added, &mut self.qp);
        }
        self.sol.y_constraints.resize(self.qp.m(), 0.0);
        added
    }

    /// The dense QP's solution as stage steps and stage multipliers.
    fn expand(&self, qp: &StageQp<'_, NX, NU, NC, NT>, step: &mut Step<NX, NU, NC, NT>) {
        let n = qp.n();
        for k in 0..n {
            for c in 0..NU {
                step.du[k][c] = self.sol.z[self.cond.col(k, c)];
            }
        }
        step.expand_states(qp);
        for mu in &mut step.mu {
            mu.fill(0.0);
        }
        step.mu_t.fill(0.0);
        for (i, &g) in self.screen.sel.iter().enumerate() {
            match qp.layout.all[g] {
                Row::Path { k, r } => step.mu[k][r] = self.sol.y_constraints[i],
                Row::Terminal(r) => step.mu_t[r] = self.sol.y_constraints[i],
            }
        }
        for k in 0..n {
            for c in 0..NU {
                if let Some(r) = qp.layout.control_bound[c] {
                    step.mu[k][r] = self.sol.y_bounds[self.cond.col(k, c)];
                }
            }
        }
    }

    /// `solve` for a problem with soft rows: the QP with their slacks, the rows left out added
    /// as in `solve`.
    fn solve_soft(
        &mut self,
        slacks: &mut Slacks,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        let nv = self.qp.n();
        let mut total = 0;
        loop {
            total += slacks.solve(
                &self.qp,
                &self.screen.sel,
                qp.layout,
                qp.lin,
                &self.screen.warm,
                &mut self.sol,
            )?;
            // The next round (with the rows added) starts from this active set.
            self.screen.warm.clear();
            self.screen.warm.extend_from_slice(&slacks.cond_warm);
            self.expand(qp, step);
            if self.add_rows(qp, step) == 0 {
                self.screen.store_warm_start(&slacks.cond_warm, nv);
                return Ok(total);
            }
        }
    }

    /// The dense QP that `solve` solves for `qp` (for inspection), both triangles of its
    /// Hessian: the condensed QP, and for a problem with soft rows that QP with their slacks
    /// ([`Slacks`]).
    pub fn condensed_qp(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) -> &DenseQp {
        self.cond.full_hessian = true;
        self.prepare(qp);
        self.feedback(qp);
        match &mut self.slacks {
            Some(slacks) => {
                slacks.build(&self.qp, &self.screen.sel, qp.layout, qp.lin);
                slacks.qp()
            }
            None => &self.qp,
        }
    }
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Backend<NX, NU, NC, NT>
    for Condensed<NX, NU, NC, NT>
{
    fn prepare(&mut self, qp: &StageQp<'_, NX, NU, NC, NT>) {
        self.screen.select(qp, self.all_rows, self.margin);
        self.dense.set_warm_start(&self.screen.warm);
        // The factor serves the dense solver alone; the slacks' QP extends the Hessian.
        let factor = self.slacks.is_none().then(|| self.dense.factor_mut());
        let factored = self
            .cond
            .prepare(qp.lin, qp.layout, &self.screen.sel, &mut self.qp, factor);
        if !factored {
            self.dense.forget_factor();
        }
        self.hessian_formed = !factored;
    }

    fn solve(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        prepared: bool,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        if !prepared {
            self.prepare(qp);
        }
        self.feedback(qp);
        // Solve, then add the rows left out that the step violates, until there are none.
        let mut total = 0;
        if let Some(mut slacks) = self.slacks.take() {
            let result = self.solve_soft(&mut slacks, qp, step);
            self.slacks = Some(slacks);
            return result;
        }
        loop {
            let stats = self.dense.solve_warm(&self.qp, &mut self.sol)?;
            total += stats.iterations;
            self.expand(qp, step);
            if self.add_rows(qp, step) == 0 {
                let nv = self.qp.n();
                self.screen.store_warm_start(self.dense.warm_start(), nv);
                return Ok(total);
            }
        }
    }

    fn solve_elastic(
        &mut self,
        qp: &StageQp<'_, NX, NU, NC, NT>,
        step: &mut Step<NX, NU, NC, NT>,
    ) -> Result<usize, QpError> {
        if self.all_rows {
            self.prepare(qp);
            self.feedback(qp);
        }
        self.form_hessian(qp);
        // The rows left out are checked against the elastic step without slack, and added if
        // it violates them: then the step is the one of the elastic QP with every row.
        let mut total = 0;
        for round in 0.. {
            // Later rounds start from the active set of the last: its rows keep their places.
            total += self.elastic.solve(&self.qp, &mut self.sol, round > 0)?;
            self.expand(qp, step);
            if self.all_rows || self.add_rows(qp, step) == 0 {
                break;
            }
        }
        Ok(total)
    }

    fn shift(&mut self, layout: &Layout) {
        self.screen.shift(layout, &self.cond);
    }

    fn blocks(&self) -> &[usize] {
        self.cond.blocks()
    }
}
