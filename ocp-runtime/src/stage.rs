//! Stage-wise data of one SQP iterate: the primal-dual point and the linearisation of the
//! problem at it, all in fixed-size blocks allocated once.
#![allow(non_snake_case)]

use crate::problem::{ConstraintKind, Problem, SimpleBound};
use nalgebra::{SMatrix, SVector};

/// The primal-dual point `(x_0..x_N, u_0..u_{N-1})`, the params and the multipliers.
#[derive(Clone)]
pub(crate) struct Point<
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
> {
    pub x: Vec<SVector<f64, NX>>,
    pub u: Vec<SVector<f64, NU>>,
    pub p: Vec<SVector<f64, NP>>,
    /// Multipliers of the path constraint rows at each stage (zero where a row does not hold).
    pub mu: Vec<SVector<f64, NC>>,
    /// Multipliers of the terminal constraint rows.
    pub mu_t: SVector<f64, NT>,
    /// Multipliers of the dynamics: `lam[k]` of the defect `F(x_{k-1}, u_{k-1}) - x_k`
    /// (`lam[0]` unused), kept with the point so that a warm start is primal-dual.
    pub lam: Vec<SVector<f64, NX>>,
}

impl<const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Point<NX, NU, NP, NC, NT>
{
    pub fn new(n: usize) -> Self {
        Self {
            x: vec![SVector::zeros(); n + 1],
            u: vec![SVector::zeros(); n],
            p: vec![SVector::zeros(); n + 1],
            mu: vec![SVector::zeros(); n + 1],
            mu_t: SVector::zeros(),
            lam: vec![SVector::zeros(); n + 1],
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn assign(&mut self, other: &Self) {
        self.x.copy_from_slice(&other.x);
        self.u.copy_from_slice(&other.u);
        self.p.copy_from_slice(&other.p);
        self.mu.copy_from_slice(&other.mu);
        self.mu_t = other.mu_t;
        self.lam.copy_from_slice(&other.lam);
    }
}

/// The problem's functions and derivatives at a point.
pub(crate) struct Linearization<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
{
    /// Defects `F(x_k, u_k) - x_{k+1}`.
    pub c: Vec<SVector<f64, NX>>,
    pub A: Vec<SMatrix<f64, NX, NX>>,
    pub B: Vec<SMatrix<f64, NX, NU>>,
    /// Cost gradients (q_N is the terminal gradient).
    pub q: Vec<SVector<f64, NX>>,
    pub r: Vec<SVector<f64, NU>>,
    /// Cost Hessian blocks, regularised to be positive definite.
    pub Q: Vec<SMatrix<f64, NX, NX>>,
    pub S: Vec<SMatrix<f64, NU, NX>>,
    pub R: Vec<SMatrix<f64, NU, NU>>,
    /// Constraint values, Jacobians and bounds per stage (stage N: the state rows).
    pub g: Vec<SVector<f64, NC>>,
    pub Cx: Vec<SMatrix<f64, NC, NX>>,
    pub Cu: Vec<SMatrix<f64, NC, NU>>,
    pub lo: Vec<SVector<f64, NC>>,
    pub hi: Vec<SVector<f64, NC>>,
    pub gt: SVector<f64, NT>,
    pub Ct: SMatrix<f64, NT, NX>,
    pub lot: SVector<f64, NT>,
    pub hit: SVector<f64, NT>,
    /// Weights of the soft rows per stage (`l1 s + l2/2 s^2`; zero for hard rows) and their
    /// slacks at the point, the rows' violations (zero for hard rows and rows not held).
    pub l1: Vec<SVector<f64, NC>>,
    pub l2: Vec<SVector<f64, NC>>,
    pub s: Vec<SVector<f64, NC>>,
    pub l1t: SVector<f64, NT>,
    pub l2t: SVector<f64, NT>,
    pub st: SVector<f64, NT>,
    /// Objective value (the soft rows' penalties included).
    pub cost: f64,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    Linearization<NX, NU, NC, NT>
{
    pub fn new(n: usize) -> Self {
        Self {
            c: vec![SVector::zeros(); n],
            A: vec![SMatrix::zeros(); n],
            B: vec![SMatrix::zeros(); n],
            q: vec![SVector::zeros(); n + 1],
            r: vec![SVector::zeros(); n],
            Q: vec![SMatrix::zeros(); n + 1],
            S: vec![SMatrix::zeros(); n],
            R: vec![SMatrix::zeros(); n],
            g: vec![SVector::zeros(); n + 1],
            Cx: vec![SMatrix::zeros(); n + 1],
            Cu: vec![SMatrix::zeros(); n + 1],
            lo: vec![SVector::zeros(); n + 1],
            hi: vec![SVector::zeros(); n + 1],
            gt: SVector::zeros(),
            Ct: SMatrix::zeros(),
            lot: SVector::zeros(),
            hit: SVector::zeros(),
            l1: vec![SVector::zeros(); n + 1],
            l2: vec![SVector::zeros(); n + 1],
            s: vec![SVector::zeros(); n + 1],
            l1t: SVector::zeros(),
            l2t: SVector::zeros(),
            st: SVector::zeros(),
            cost: 0.0,
        }
    }
}

/// One general row of the QP: path row `r` at stage `k`, or terminal row `r`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Row {
    Path { k: usize, r: usize },
    Terminal(usize),
}

/// Which rows hold where, and how the QP sees them; fixed by the problem, computed once.
pub(crate) struct Layout {
    /// Every general row, stage by stage, then the terminal rows: the rows' global order.
    pub all: Vec<Row>,
    /// Global index of path row `r` at stage `k`, at `k * NC + r` (`usize::MAX`: none).
    pub row_at: Vec<usize>,
    /// Per stage `0..=N`, the path rows that hold there and are general QP rows.
    pub rows: Vec<Vec<usize>>,
    /// Terminal rows that are general QP rows (all of them).
    pub terminal_rows: Vec<usize>,
    /// For each control component, the path row that is its simple bound, if any (a soft
    /// bound is a general row).
    pub control_bound: Vec<Option<usize>>,
    /// Whether each general row (in the order of `all`) is soft.
    pub soft: Vec<bool>,
    /// Whether any path or terminal row is soft.
    pub any_soft: bool,
    /// Total number of general QP rows.
    pub m: usize,
    /// Nonzero columns of each path row's state Jacobian.
    pub cx_cols: Vec<Vec<usize>>,
    /// Nonzero columns of each path row's control Jacobian.
    pub cu_cols: Vec<Vec<usize>>,
}

impl Layout {
    pub fn new<
        P,
        const NX: usize,
        const NU: usize,
        const NP: usize,
        const NC: usize,
        const NT: usize,
    >() -> Self
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = P::N;
        let mut control_bound = vec![None; NU];
        for (r, sb) in P::SIMPLE_BOUNDS.iter().enumerate() {
            if let SimpleBound::Control(i) = *sb
                && control_bound[i].is_none()
                && !P::SOFT[r]
                && P::CONSTRAINT_KINDS[r] == ConstraintKind::Control
            {
                control_bound[i] = Some(r);
            }
        }
        let is_qp_bound = |r: usize| control_bound.contains(&Some(r));
        let rows: Vec<Vec<usize>> = (0..=n)
            .map(|k| {
                (0..NC)
                    .filter(|&r| P::CONSTRAINT_KINDS[r].holds_at(k, n) && !is_qp_bound(r))
                    .collect()
            })
            .collect();
        let terminal_rows: Vec<usize> = (0..NT).collect();
        let m = rows.iter().map(Vec::len).sum::<usize>() + NT;
        let cx_cols = (0..NC)
            .map(|r| (0..NX).filter(|&j| P::CX_PATTERN[r][j]).collect())
            .collect();
        let cu_cols = (0..NC)
            .map(|r| (0..NU).filter(|&j| P::CU_PATTERN[r][j]).collect())
            .collect();
        let mut all = Vec::with_capacity(m);
        let mut row_at = vec![usize::MAX; (n + 1) * NC];
        for (k, rs) in rows.iter().enumerate() {
            for &r in rs {
                row_at[k * NC + r] = all.len();
                all.push(Row::Path { k, r });
            }
        }
        all.extend(terminal_rows.iter().map(|&r| Row::Terminal(r)));
        let soft: Vec<bool> = all
            .iter()
            .map(|row| match *row {
                Row::Path { r, .. } => P::SOFT[r],
                Row::Terminal(r) => P::TERMINAL_SOFT[r],
            })
            .collect();
        Self {
            any_soft: soft.contains(&true),
            soft,
            all,
            row_at,
            rows,
            terminal_rows,
            control_bound,
            m,
            cx_cols,
            cu_cols,
        }
    }
}
