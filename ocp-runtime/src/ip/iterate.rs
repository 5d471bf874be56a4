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
//! (`y` of an equality row multiplies `g - lo`), which is the Lagrangian of the SQP solver's
//! multipliers too: `y` is what [`Solver::constraint_multipliers`](crate::Solver::constraint_multipliers)
//! reports.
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

/// The primal-dual point and the values of the model at it.
#[derive(Clone)]
pub(super) struct Iterate<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    pub x: Vec<SVector<f64, NX>>,
    pub u: Vec<SVector<f64, NU>>,
    /// Slacks of the inequality rows (stage rows, terminal rows).
    pub s: Vec<SVector<f64, NC>>,
    pub st: SVector<f64, NT>,
    /// Multipliers of the slacks' lower and upper bounds (0 for a side without a bound).
    pub zl: Vec<SVector<f64, NC>>,
    pub zu: Vec<SVector<f64, NC>>,
    pub zlt: SVector<f64, NT>,
    pub zut: SVector<f64, NT>,
    /// Multipliers of the dynamics (`lam[k + 1]` of `F(x_k, u_k) - x_{k+1}`) and of the rows.
    pub lam: Vec<SVector<f64, NX>>,
    pub y: Vec<SVector<f64, NC>>,
    pub yt: SVector<f64, NT>,
    /// The objective, the defects `F(x_k, u_k) - x_{k+1}` and the rows' values.
    pub f: f64,
    pub c: Vec<SVector<f64, NX>>,
    pub g: Vec<SVector<f64, NC>>,
    pub gt: SVector<f64, NT>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Iterate<NX, NU, NC, NT> {
    pub fn new(n: usize) -> Self {
        Self {
            x: vec![SVector::zeros(); n + 1],
            u: vec![SVector::zeros(); n],
            s: vec![SVector::zeros(); n + 1],
            st: SVector::zeros(),
            zl: vec![SVector::zeros(); n + 1],
            zu: vec![SVector::zeros(); n + 1],
            zlt: SVector::zeros(),
            zut: SVector::zeros(),
            lam: vec![SVector::zeros(); n + 1],
            y: vec![SVector::zeros(); n + 1],
            yt: SVector::zeros(),
            f: 0.0,
            c: vec![SVector::zeros(); n],
            g: vec![SVector::zeros(); n + 1],
            gt: SVector::zeros(),
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn assign(&mut self, other: &Self) {
        self.x.copy_from_slice(&other.x);
        self.u.copy_from_slice(&other.u);
        self.s.copy_from_slice(&other.s);
        self.st = other.st;
        self.zl.copy_from_slice(&other.zl);
        self.zu.copy_from_slice(&other.zu);
        self.zlt = other.zlt;
        self.zut = other.zut;
        self.lam.copy_from_slice(&other.lam);
        self.y.copy_from_slice(&other.y);
        self.yt = other.yt;
        self.f = other.f;
        self.c.copy_from_slice(&other.c);
        self.g.copy_from_slice(&other.g);
        self.gt = other.gt;
    }
}

/// The step of every variable of the iterate.
pub(super) struct Direction<const NX: usize, const NU: usize, const NC: usize, const NT: usize> {
    pub dx: Vec<SVector<f64, NX>>,
    pub du: Vec<SVector<f64, NU>>,
    pub ds: Vec<SVector<f64, NC>>,
    pub dst: SVector<f64, NT>,
    pub dzl: Vec<SVector<f64, NC>>,
    pub dzu: Vec<SVector<f64, NC>>,
    pub dzlt: SVector<f64, NT>,
    pub dzut: SVector<f64, NT>,
    pub dlam: Vec<SVector<f64, NX>>,
    pub dy: Vec<SVector<f64, NC>>,
    pub dyt: SVector<f64, NT>,
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize> Direction<NX, NU, NC, NT> {
    pub fn new(n: usize) -> Self {
        Self {
            dx: vec![SVector::zeros(); n + 1],
            du: vec![SVector::zeros(); n],
            ds: vec![SVector::zeros(); n + 1],
            dst: SVector::zeros(),
            dzl: vec![SVector::zeros(); n + 1],
            dzu: vec![SVector::zeros(); n + 1],
            dzlt: SVector::zeros(),
            dzut: SVector::zeros(),
            dlam: vec![SVector::zeros(); n + 1],
            dy: vec![SVector::zeros(); n + 1],
            dyt: SVector::zeros(),
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn assign(&mut self, other: &Self) {
        self.dx.copy_from_slice(&other.dx);
        self.du.copy_from_slice(&other.du);
        self.ds.copy_from_slice(&other.ds);
        self.dst = other.dst;
        self.dzl.copy_from_slice(&other.dzl);
        self.dzu.copy_from_slice(&other.dzu);
        self.dzlt = other.dzlt;
        self.dzut = other.dzut;
        self.dlam.copy_from_slice(&other.dlam);
        self.dy.copy_from_slice(&other.dy);
        self.dyt = other.dyt;
    }
}
