//! The elastic QP: the condensed QP with every general row relaxed by one penalised slack
//! `tau >= 0`, `lbA - tau <= A z <= ubA + tau`, with the cost `rho tau + tau^2 / 2`. Solved when
//! the linearised constraints are inconsistent, it minimises their largest violation. Simple
//! bounds stay hard.
#![allow(non_snake_case)]

use super::sides::{copy_rows, copy_variables, push_sides, sum_sides};
use crate::qp::{DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution};

/// Penalty on the slack of the elastic QP: the elastic multipliers are bounded by it, so the
/// merit penalty that follows them cannot grow without bound.
const ELASTIC_PENALTY: f64 = 1e4;

/// Work memory of the elastic QP, allocated once.
pub(super) struct Elastic {
    qp: DenseQp,
    sol: QpSolution,
    solver: DenseQpSolver,
    /// Row of the condensed QP and slack sign of each row of the elastic QP.
    rows: Vec<(usize, f64)>,
}

impl Elastic {
    /// For condensed QPs of `nv` variables, at most `m` rows, and a Hessian of the diagonal
    /// blocks `blocks`.
    pub fn new(nv: usize, m: usize, settings: DenseQpSettings, blocks: &[usize]) -> Self {
        let mut solver = DenseQpSolver::new(nv + 1, 2 * m, settings);
        let mut elastic_blocks = blocks.to_vec();
        elastic_blocks.push(1);
        // The block sizes sum to `nv + 1` by construction, so declaring them cannot fail.
        let declared = solver.set_diagonal_blocks(&elastic_blocks).is_ok();
        debug_assert!(declared);
        Self {
            qp: DenseQp::new(nv + 1, 2 * m),
            sol: QpSolution::new(nv + 1, 2 * m),
            solver,
            rows: Vec::with_capacity(2 * m),
        }
    }

    /// The elastic QP of the condensed QP `qp`, solved into `sol` (in the variables and rows of
    /// `qp`, the row multipliers summed over the two sides), from the last elastic active set
    /// if `warm`. Returns the QP iterations.
    pub fn solve(
        &mut self,
        qp: &DenseQp,
        sol: &mut QpSolution,
        warm: bool,
    ) -> Result<usize, QpError> {
        let (nv, m) = (qp.H.nrows(), qp.A.nrows());
        // One elastic row per finite side: `a'z + tau >= lo`, `a'z - tau <= hi`.
        self.rows.clear();
        for i in 0..m {
            push_sides(qp, i, &mut self.rows);
        }
        let me = self.rows.len();
        let e = &mut self.qp;
        e.A.resize_with(me, nv + 1, |_, _| 0.0);
        e.lbA.resize(me, f64::NEG_INFINITY);
        e.ubA.resize(me, f64::INFINITY);
        self.sol.y_constraints.resize(me, 0.0);
        let rho = ELASTIC_PENALTY;
        copy_variables(qp, e);
        e.H[(nv, nv)] = 1.0;
        e.g[nv] = rho;
        e.lb[nv] = 0.0;
        e.ub[nv] = f64::INFINITY;
        copy_rows(qp, &self.rows, e);
        let slack = e.A.col_as_slice_mut(nv);
        for (l, &(_, sign)) in self.rows.iter().enumerate() {
            slack[l] = sign;
        }
        let stats = if warm {
            self.solver.solve_warm(&self.qp, &mut self.sol)?
        } else {
            self.solver.solve(&self.qp, &mut self.sol)?
        };
        sum_sides(&self.sol, &self.rows, nv, sol);
        Ok(stats.iterations)
    }
}
