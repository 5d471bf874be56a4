//! The primal-dual iterate of the interior point and the model's values at it.
//!
//! Every inequality row `lo <= g <= hi` (a general row, a simple bound, a terminal row) gets a
//! slack `s` with the bounds and the equality `g - s = 0`, as in IPOPT and FATROP; an equality
//! row (`lo == hi`) stays `g - lo = 0`. The multipliers follow the Lagrangian
//!
//! ```text
//! f + sum_k lam_{k+1}' (F(x_k, u_k) - x_{k+1}) + sum y' (g - s) - zl' (s - lo) - zu' (hi - s)
//! ```
//!
//! (`y` of an equality row multiplies `g - lo`), the Lagrangian of the SQP solver's
//! multipliers too: `y` is what [`Solver::constraint_multipliers`](crate::Solver::constraint_multipliers)
//! reports. In the restoration phase each row also has the elastic pair `p, n >= 0`: the row
//! reads `g - s + p - n = 0` (`g - lo + p - n = 0`).
//!
//! The rows are held flat: row `k * NC + r` is path row `r` at stage `k`, row
//! `(N + 1) * NC + r` terminal row `r`.
#![allow(non_snake_case)]

use nalgebra::SVector;

/// How a row takes part at one stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(super) enum Row {
    /// Not imposed here (a state row at a fixed `x_0`, a control row at `N`, no finite bound).
    #[default]
    Off,
    /// `g == lo == hi`.
    Eq,
    /// `lo <= s <= hi`, `g - s = 0`, with the finite sides marked.
    Ineq { lo: bool, hi: bool },
}

impl Row {
    /// The row's class for bounds `lo`, `hi`, if it is imposed.
    pub fn of(on: bool, lo: f64, hi: f64) -> Row {
        let (l, h) = (lo.is_finite(), hi.is_finite());
        match () {
            _ if !on || !(l || h) => Row::Off,
            _ if l && h && lo == hi => Row::Eq,
            _ => Row::Ineq { lo: l, hi: h },
        }
    }
}

/// The per-row variables of an iterate (or their steps).
#[derive(Clone)]
pub(super) struct RowVars {
    /// Slacks of the inequality rows.
    pub s: Vec<f64>,
    /// Multipliers of the slacks' lower and upper bounds (0 on a side without a bound).
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
    /// Multipliers of the rows.
    pub y: Vec<f64>,
    /// The restoration phase's elastic variables and their bounds' multipliers.
    pub p: Vec<f64>,
    pub n: Vec<f64>,
    pub zp: Vec<f64>,
    pub zn: Vec<f64>,
}

impl RowVars {
    pub fn new(m: usize) -> Self {
        Self {
            s: vec![0.0; m],
            zl: vec![0.0; m],
            zu: vec![0.0; m],
            y: vec![0.0; m],
            p: vec![0.0; m],
            n: vec![0.0; m],
            zp: vec![0.0; m],
            zn: vec![0.0; m],
        }
    }

    pub fn assign(&mut self, o: &Self) {
        self.s.copy_from_slice(&o.s);
        self.zl.copy_from_slice(&o.zl);
        self.zu.copy_from_slice(&o.zu);
        self.y.copy_from_slice(&o.y);
        self.p.copy_from_slice(&o.p);
        self.n.copy_from_slice(&o.n);
        self.zp.copy_from_slice(&o.zp);
        self.zn.copy_from_slice(&o.zn);
    }
}

/// The primal-dual point and the values of the model at it.
#[derive(Clone)]
pub(super) struct Iterate<const NX: usize, const NU: usize> {
    pub x: Vec<SVector<f64, NX>>,
    pub u: Vec<SVector<f64, NU>>,
    /// Multipliers of the dynamics: `lam[k + 1]` of `F(x_k, u_k) - x_{k+1}`.
    pub lam: Vec<SVector<f64, NX>>,
    pub rows: RowVars,
    /// The problem's objective, and the objective of the phase (the restoration's there).
    pub cost: f64,
    pub f: f64,
    /// The defects `F(x_k, u_k) - x_{k+1}` and the rows' values.
    pub c: Vec<SVector<f64, NX>>,
    pub g: Vec<f64>,
}

impl<const NX: usize, const NU: usize> Iterate<NX, NU> {
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            x: vec![SVector::zeros(); n + 1],
            u: vec![SVector::zeros(); n],
            lam: vec![SVector::zeros(); n + 1],
            rows: RowVars::new(m),
            cost: 0.0,
            f: 0.0,
            c: vec![SVector::zeros(); n],
            g: vec![0.0; m],
        }
    }

    /// An iterate without memory, to stand in while the real one is borrowed.
    pub fn empty() -> Self {
        Self {
            x: Vec::new(),
            u: Vec::new(),
            lam: Vec::new(),
            rows: RowVars::new(0),
            cost: 0.0,
            f: 0.0,
            c: Vec::new(),
            g: Vec::new(),
        }
    }
}

/// The step of every variable of the iterate.
pub(super) struct Direction<const NX: usize, const NU: usize> {
    pub dx: Vec<SVector<f64, NX>>,
    pub du: Vec<SVector<f64, NU>>,
    pub dlam: Vec<SVector<f64, NX>>,
    pub rows: RowVars,
}

impl<const NX: usize, const NU: usize> Direction<NX, NU> {
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            dx: vec![SVector::zeros(); n + 1],
            du: vec![SVector::zeros(); n],
            dlam: vec![SVector::zeros(); n + 1],
            rows: RowVars::new(m),
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn assign(&mut self, other: &Self) {
        self.dx.copy_from_slice(&other.dx);
        self.du.copy_from_slice(&other.du);
        self.dlam.copy_from_slice(&other.dlam);
        self.rows.assign(&other.rows);
    }
}
