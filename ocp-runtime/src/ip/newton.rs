//! The search direction: the primal-dual Newton system of the barrier problem, reduced stage by
//! stage and solved by the generalised Riccati recursion, with IPOPT's inertia correction: a
//! primal shift `delta_w I` until every reduced Hessian is positive definite, and a dual
//! regularisation `delta_c` of the equality rows when they are dependent.
//!
//! Each row's own variables are eliminated first: the slack `s` of an inequality row (Hessian
//! `H_s = zl/(s - lo) + zu/(hi - s)`, gradient `a_s` of the barrier) and, in the restoration
//! phase, the elastic pair `p, n` (`H_p = zp/p`, `a_p = rho - mu/p`, likewise `n`). What is
//! left of the row is the penalty `W/2 (c'dz + r)^2 + w0 c'dz` on the stage step, with
//! `1/W = 1/H_s + 1/H_p + 1/H_n` and `w0 = W (a_s/H_s - a_p/H_p + a_n/H_n)`; the row's new
//! multiplier is `y+ = W (c'dz + r) + w0`. An equality row of the problem itself has no such
//! variables and stays a constraint of the recursion.
#![allow(non_snake_case)]

use super::InteriorPoint;
use super::eval::KAPPA_D;
use super::iterate::Row;
use super::riccati::Singular;
use crate::problem::{Problem, SimpleBound};
use nalgebra::{SMatrix, SVector};

/// The structure of a row's Jacobian: its nonzero columns, or the variable it bounds.
pub(super) struct RowPattern {
    pub xs: Vec<usize>,
    pub us: Vec<usize>,
    pub simple: SimpleBound,
}

impl RowPattern {
    /// The patterns of `P`'s path rows, then of its terminal rows.
    pub fn of<
        P,
        const NX: usize,
        const NU: usize,
        const NP: usize,
        const NC: usize,
        const NT: usize,
    >() -> Vec<RowPattern>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let mut v: Vec<RowPattern> = (0..NC)
            .map(|r| RowPattern {
                xs: (0..NX).filter(|&c| P::CX_PATTERN[r][c]).collect(),
                us: (0..NU).filter(|&c| P::CU_PATTERN[r][c]).collect(),
                simple: P::SIMPLE_BOUNDS[r],
            })
            .collect();
        v.extend((0..NT).map(|r| RowPattern {
            xs: (0..NX).collect(),
            us: Vec::new(),
            simple: P::TERMINAL_SIMPLE_BOUNDS[r],
        }));
        v
    }
}

/// Row `row` of a column-major matrix with `stride` rows.
#[derive(Clone, Copy)]
pub(super) struct RowView<'a> {
    data: &'a [f64],
    row: usize,
    stride: usize,
}

impl std::ops::Index<usize> for RowView<'_> {
    type Output = f64;
    #[inline]
    fn index(&self, c: usize) -> &f64 {
        &self.data[c * self.stride + self.row]
    }
}

/// Which Hessian the system carries.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum System {
    /// The Newton system of the barrier problem at the current iterate.
    Newton,
    /// `W = I` and no barrier: the least-squares estimate of the equality multipliers.
    LeastSquares,
}

/// Per row: how the row enters the Newton system (see the module docs).
pub(super) struct Weights {
    /// `W` (0 for a constraint of the recursion) and `w0`.
    pub w: Vec<f64>,
    pub w0: Vec<f64>,
    /// The eliminated variables' Hessians and gradients (`hs = 0`: no slack).
    pub hs: Vec<f64>,
    pub a_s: Vec<f64>,
    pub hp: Vec<f64>,
    pub ap: Vec<f64>,
    pub hn: Vec<f64>,
    pub an: Vec<f64>,
}

impl Weights {
    pub fn new(m: usize) -> Self {
        Self {
            w: vec![0.0; m],
            w0: vec![0.0; m],
            hs: vec![0.0; m],
            a_s: vec![0.0; m],
            hp: vec![0.0; m],
            ap: vec![0.0; m],
            hn: vec![0.0; m],
            an: vec![0.0; m],
        }
    }
}

/// The residuals of the equalities the right-hand side is built from.
pub(super) struct Resid<const NX: usize> {
    pub c: Vec<SVector<f64, NX>>,
    pub r: Vec<f64>,
    /// The gap of the measured components of `x_0`.
    pub x0: SVector<f64, NX>,
}

impl<const NX: usize> Resid<NX> {
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            c: vec![SVector::zeros(); n],
            r: vec![0.0; m],
            x0: SVector::zeros(),
        }
    }
}

// IPOPT's inertia correction constants.
const DELTA_W0: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS: f64 = 8.0;
const KAPPA_W_PLUS_FIRST: f64 = 100.0;
const DELTA_C_BAR: f64 = 1e-6;
const KAPPA_C: f64 = 0.25;
/// `1/W` below which a row is a constraint of the recursion rather than a penalty.
const HARD: f64 = 1e-10;

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// The stage of row `j`, and its Jacobian rows in `x` and `u` (zero `u` part at `N`).
    #[inline]
    pub(super) fn jacobian(&self, j: usize) -> (usize, SVector<f64, NX>, SVector<f64, NU>) {
        let n = self.n;
        if j < (n + 1) * NC {
            let (k, r) = (j / NC, j % NC);
            let cu = if k < n {
                self.d.Cu[k].row(r).transpose()
            } else {
                SVector::zeros()
            };
            (k, self.d.Cx[k].row(r).transpose(), cu)
        } else {
            (
                n,
                self.d.Ct.row(j - (n + 1) * NC).transpose(),
                SVector::zeros(),
            )
        }
    }

    /// The residuals of the current iterate into `self.res`.
    pub(super) fn current_residuals(&mut self) {
        self.res.c.copy_from_slice(&self.cur.c);
        self.res.x0 = self.x0_gap(&self.cur);
        for j in 0..self.m {
            self.res.r[j] = self.row_resid(&self.cur, j, false);
        }
    }

    /// Each row's weights for the system, with the primal shift `delta_w`.
    fn row_weights(&mut self, system: System, delta_w: f64, delta_c: f64, mu: f64) {
        let rv = &self.cur.rows;
        let wt = &mut self.wt;
        let resto = self.in_resto;
        for j in 0..self.m {
            let row = self.class[j];
            let (mut inv, mut acc) = (0.0, 0.0);
            wt.hs[j] = 0.0;
            if let Row::Ineq { lo: l, hi: h } = row {
                let (hs, a) = if system == System::LeastSquares {
                    (1.0, rv.zu[j] - rv.zl[j])
                } else {
                    let (s, lo, hi) = (rv.s[j], self.lo[j], self.hi[j]);
                    let (mut hs, mut a) = (delta_w, 0.0);
                    if l {
                        hs += rv.zl[j] / (s - lo);
                        a -= mu / (s - lo);
                        if !h {
                            a += KAPPA_D * mu;
                        }
                    }
                    if h {
                        hs += rv.zu[j] / (hi - s);
                        a += mu / (hi - s);
                        if !l {
                            a -= KAPPA_D * mu;
                        }
                    }
                    if resto {
                        hs += self.rs.zeta * self.rs.ds2[j];
                        a += self.rs.slack_gradient(j, s);
                    }
                    (hs, a)
                };
                wt.hs[j] = hs;
                wt.a_s[j] = a;
                inv += 1.0 / hs;
                acc += a / hs;
            }
            if system == System::Newton && (resto || self.soft[j]) && row != Row::Off {
                let (p, n) = (rv.p[j], rv.n[j]);
                let (c1, c2) = if self.soft[j] {
                    (self.l1[j], self.l2[j])
                } else {
                    (self.rs.rho, 0.0)
                };
                wt.hp[j] = rv.zp[j] / p + c2 + delta_w;
                wt.ap[j] = c1 + c2 * p - mu / p;
                wt.hn[j] = rv.zn[j] / n + c2 + delta_w;
                wt.an[j] = c1 + c2 * n - mu / n;
                inv += 1.0 / wt.hp[j] + 1.0 / wt.hn[j];
                acc += -wt.ap[j] / wt.hp[j] + wt.an[j] / wt.hn[j];
            }
            // A row whose penalty would be huge (an active bound near the solution, a met row
            // of the restoration) is kept as a constraint of the recursion instead, which
            // leaves out only the tiny dual regularisation 1/W: c'dz + r + acc = 0.
            (wt.w[j], wt.w0[j]) = match row {
                Row::Off => (0.0, 0.0),
                Row::Eq if inv == 0.0 && delta_c > 0.0 => (1.0 / delta_c, 0.0),
                _ if inv == 0.0 => (0.0, 0.0),
                _ if inv < HARD && delta_c == 0.0 => (0.0, acc),
                _ => (1.0 / inv, acc / inv),
            };
        }
    }

    /// Whether row `j` is a constraint of the recursion (an equality of the problem, or a row
    /// whose penalty would be huge).
    #[inline]
    fn hard(&self, j: usize) -> bool {
        self.class[j] != Row::Off && self.wt.w[j] == 0.0
    }

    /// Fills the Riccati recursion's matrices and factorises them.
    fn factor_system(
        &mut self,
        system: System,
        delta_w: f64,
        delta_c: f64,
        mu: f64,
    ) -> Result<(), Singular> {
        self.row_weights(system, delta_w, delta_c, mu);
        let n = self.n;
        let shift_x = SMatrix::<f64, NX, NX>::identity() * delta_w;
        let shift_u = SMatrix::<f64, NU, NU>::identity() * delta_w;
        for k in 0..=n {
            let d = &self.d;
            let (Q, S, R) = match system {
                System::Newton if k < n => (d.Q[k] + shift_x, d.S[k], d.R[k] + shift_u),
                System::Newton => (d.Q[k] + shift_x, SMatrix::zeros(), SMatrix::zeros()),
                System::LeastSquares => {
                    (SMatrix::identity(), SMatrix::zeros(), SMatrix::identity())
                }
            };
            self.kkt.Q[k] = Q;
            if k < n {
                self.kkt.S[k] = S;
                self.kkt.R[k] = R;
            }
            self.kkt.eq[k].clear();
        }
        for j in 0..self.m {
            if self.class[j] == Row::Off {
                continue;
            }
            if self.hard(j) {
                let (k, cx, cu) = self.jacobian(j);
                self.kkt.eq[k].push(cu, cx, 0.0);
                continue;
            }
            self.add_penalty(j, self.wt.w[j]);
        }
        self.kkt.factor(&self.d.A, &self.d.B)
    }

    /// `w c c'` of row `j` into its stage's Hessian blocks, over the row's nonzero columns.
    fn add_penalty(&mut self, j: usize, w: f64) {
        let n = self.n;
        let (k, r, pat) = row_of::<NC>(n, &self.patterns, j);
        let kkt = &mut self.kkt;
        match pat.simple {
            SimpleBound::State(i) => kkt.Q[k][(i, i)] += w,
            SimpleBound::Control(i) => kkt.R[k][(i, i)] += w,
            SimpleBound::No => {
                let (cx, cu) = jacobian_rows(n, &self.d, k, r, j);
                for &a in &pat.xs {
                    let wa = w * cx[a];
                    for &b in &pat.xs {
                        kkt.Q[k][(a, b)] += wa * cx[b];
                    }
                }
                if k < n {
                    for &a in &pat.us {
                        let wa = w * cu[a];
                        for &b in &pat.xs {
                            kkt.S[k][(a, b)] += wa * cx[b];
                        }
                        for &b in &pat.us {
                            kkt.R[k][(a, b)] += wa * cu[b];
                        }
                    }
                }
            }
        }
    }

    /// `c' (dx, du)` of row `j`, over its nonzero columns.
    #[inline]
    fn row_dot(&self, j: usize, dx: &SVector<f64, NX>, du: Option<&SVector<f64, NU>>) -> f64 {
        let (k, r, pat) = row_of::<NC>(self.n, &self.patterns, j);
        match pat.simple {
            SimpleBound::State(i) => dx[i],
            SimpleBound::Control(i) => du.map_or(0.0, |u| u[i]),
            SimpleBound::No => {
                let (cx, cu) = jacobian_rows(self.n, &self.d, k, r, j);
                let mut v: f64 = pat.xs.iter().map(|&a| cx[a] * dx[a]).sum();
                if let Some(u) = du {
                    v += pat.us.iter().map(|&a| cu[a] * u[a]).sum::<f64>();
                }
                v
            }
        }
    }

    /// Fills the right-hand side from the residuals `self.res` and solves; the primal step and
    /// the new equality multipliers are left in `kkt.out`.
    fn solve_system(&mut self, system: System) -> bool {
        let n = self.n;
        let least_squares = system == System::LeastSquares;
        for k in 0..=n {
            self.kkt.q[k] = self.d.q[k];
            if k < n {
                self.kkt.r[k] = self.d.r[k];
                self.kkt.b[k] = if least_squares {
                    SVector::zeros()
                } else {
                    self.res.c[k]
                };
            }
        }
        let mut ei = 0;
        let mut stage = usize::MAX;
        for j in 0..self.m {
            if self.class[j] == Row::Off {
                continue;
            }
            let rr = if least_squares { 0.0 } else { self.res.r[j] };
            let (k, r, pat) = row_of::<NC>(n, &self.patterns, j);
            if k != stage {
                stage = k;
                ei = 0;
            }
            if self.hard(j) {
                self.kkt.eq[k].e[ei] = rr + self.wt.w0[j];
                ei += 1;
                continue;
            }
            let w = self.wt.w[j] * rr + self.wt.w0[j];
            match pat.simple {
                SimpleBound::State(i) => self.kkt.q[k][i] += w,
                SimpleBound::Control(i) => self.kkt.r[k][i] += w,
                SimpleBound::No => {
                    let (cx, cu) = jacobian_rows(n, &self.d, k, r, j);
                    for &a in &pat.xs {
                        self.kkt.q[k][a] += w * cx[a];
                    }
                    if k < n {
                        for &a in &pat.us {
                            self.kkt.r[k][a] += w * cu[a];
                        }
                    }
                }
            }
        }
        self.kkt.d0 = if least_squares {
            SVector::zeros()
        } else {
            -self.res.x0
        };
        self.kkt.solve(&self.d.A, &self.d.B)
    }

    /// The Newton direction of the barrier problem for `mu` into `dir`, with the inertia
    /// corrected. Returns `false` if no shift gives a solvable system.
    pub(super) fn direction(&mut self, mu: f64) -> bool {
        self.current_residuals();
        let (mut delta_w, mut delta_c) = (0.0, 0.0);
        let mut first = true;
        loop {
            let res = self.factor_system(System::Newton, delta_w, delta_c, mu);
            match res {
                Ok(()) => break,
                Err(Singular::RankDeficient) if delta_c == 0.0 => {
                    delta_c = DELTA_C_BAR * mu.powf(KAPPA_C);
                }
                Err(_) => {
                    delta_w = if first {
                        if self.delta_w_last == 0.0 {
                            DELTA_W0
                        } else {
                            (KAPPA_W_MINUS * self.delta_w_last).max(DELTA_W_MIN)
                        }
                    } else if self.delta_w_last == 0.0 {
                        KAPPA_W_PLUS_FIRST * delta_w
                    } else {
                        KAPPA_W_PLUS * delta_w
                    };
                    first = false;
                    if delta_w > DELTA_W_MAX {
                        return false;
                    }
                }
            }
        }
        if delta_w > 0.0 {
            self.delta_w_last = delta_w;
        }
        self.delta_w = delta_w;
        self.delta_c = delta_c;
        if !self.solve_system(System::Newton) {
            return false;
        }
        self.recover(System::Newton, mu);
        true
    }

    /// The second-order correction's direction: the same matrix, the residuals in `self.res`.
    pub(super) fn correction(&mut self, mu: f64) -> bool {
        if !self.solve_system(System::Newton) {
            return false;
        }
        self.recover(System::Newton, mu);
        true
    }

    /// Least-squares multipliers of the equalities at the current iterate (IPOPT's
    /// initialisation) as the step `dir.dlam`, `dir.rows.y` from zero multipliers; `false` if
    /// the system could not be solved.
    pub(super) fn least_squares_multipliers(&mut self) -> bool {
        self.delta_c = 0.0;
        if self
            .factor_system(System::LeastSquares, 0.0, 0.0, 0.0)
            .is_err()
        {
            return false;
        }
        if !self.solve_system(System::LeastSquares) {
            return false;
        }
        self.recover(System::LeastSquares, 0.0);
        true
    }

    /// The full direction from the Riccati solution: slacks, multipliers, bound multipliers.
    fn recover(&mut self, system: System, mu: f64) {
        let n = self.n;
        let least_squares = system == System::LeastSquares;
        let out = &self.kkt.out;
        let dir = &mut self.dir;
        dir.dx.copy_from_slice(&out.dx);
        dir.du.copy_from_slice(&out.du);
        for k in 1..=n {
            dir.dlam[k] = out.lam[k] - self.cur.lam[k];
        }
        let mut ei = 0;
        let mut stage = usize::MAX;
        for j in 0..self.m {
            let row = self.class[j];
            let k = row_of::<NC>(n, &self.patterns, j).0;
            if k != stage {
                stage = k;
                ei = 0;
            }
            // c' dz of a penalised row, before the direction is borrowed for writing.
            let out = &self.kkt.out;
            let cdz = if self.wt.w[j] == 0.0 || row == Row::Off {
                0.0
            } else {
                self.row_dot(j, &out.dx[k], out.du.get(k))
            };
            let elastic = self.elastic(j);
            let dr = &mut self.dir.rows;
            let rv = &self.cur.rows;
            let wt = &self.wt;
            if row == Row::Off {
                dr.s[j] = 0.0;
                dr.zl[j] = 0.0;
                dr.zu[j] = 0.0;
                dr.y[j] = 0.0;
                dr.p[j] = 0.0;
                dr.n[j] = 0.0;
                dr.zp[j] = 0.0;
                dr.zn[j] = 0.0;
                continue;
            }
            let out = &self.kkt.out;
            let y_new = if wt.w[j] == 0.0 {
                ei += 1;
                out.y[k][ei - 1]
            } else {
                let rr = if least_squares { 0.0 } else { self.res.r[j] };
                wt.w[j] * (cdz + rr) + wt.w0[j]
            };
            dr.y[j] = y_new - rv.y[j];
            if least_squares {
                continue;
            }
            if let Row::Ineq { lo: l, hi: h } = row {
                let ds = (y_new - wt.a_s[j]) / wt.hs[j];
                let s = rv.s[j];
                dr.s[j] = ds;
                dr.zl[j] = if l {
                    let gap = s - self.lo[j];
                    mu / gap - rv.zl[j] - rv.zl[j] / gap * ds
                } else {
                    0.0
                };
                dr.zu[j] = if h {
                    let gap = self.hi[j] - s;
                    mu / gap - rv.zu[j] + rv.zu[j] / gap * ds
                } else {
                    0.0
                };
            }
            if elastic {
                let mut dp = -(y_new + wt.ap[j]) / wt.hp[j];
                let mut dn = (y_new - wt.an[j]) / wt.hn[j];
                if wt.w[j] != 0.0 {
                    // The most compliant of s, p and n (the largest 1/h: an l1 pair far from
                    // zero is nearly flat) comes from the linearised row instead, r + c'dz - ds
                    // + dp - dn = 0, where its stationarity would divide a cancellation by a
                    // tiny curvature.
                    let r = self.res.r[j] + cdz;
                    let ds = dr.s[j];
                    let ip = 1.0 / wt.hp[j];
                    let inn = 1.0 / wt.hn[j];
                    let is = if wt.hs[j] > 0.0 { 1.0 / wt.hs[j] } else { 0.0 };
                    if ip >= inn && ip >= is {
                        dp = ds + dn - r;
                    } else if inn >= is {
                        dn = r - ds + dp;
                    } else {
                        dr.s[j] = r + dp - dn;
                        let ds = dr.s[j];
                        if let Row::Ineq { lo: l, hi: h } = row {
                            let s = rv.s[j];
                            if l {
                                let gap = s - self.lo[j];
                                dr.zl[j] = mu / gap - rv.zl[j] - rv.zl[j] / gap * ds;
                            }
                            if h {
                                let gap = self.hi[j] - s;
                                dr.zu[j] = mu / gap - rv.zu[j] + rv.zu[j] / gap * ds;
                            }
                        }
                    }
                }
                dr.p[j] = dp;
                dr.n[j] = dn;
                dr.zp[j] = mu / rv.p[j] - rv.zp[j] - rv.zp[j] / rv.p[j] * dp;
                dr.zn[j] = mu / rv.n[j] - rv.zn[j] - rv.zn[j] / rv.n[j] * dn;
            }
        }
    }
}

/// The stage of row `j`, its index among its stage's rows (path or terminal), and its sparsity.
#[inline]
fn row_of<const NC: usize>(
    n: usize,
    patterns: &[RowPattern],
    j: usize,
) -> (usize, usize, &RowPattern) {
    if j < (n + 1) * NC {
        (j / NC, j % NC, &patterns[j % NC])
    } else {
        let r = j - (n + 1) * NC;
        (n, r, &patterns[NC + r])
    }
}

/// The Jacobian rows of row `j` (stage `k`, index `r`) in `x` and `u`, read in place.
#[inline]
fn jacobian_rows<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
    n: usize,
    d: &super::Derivs<NX, NU, NC, NT>,
    k: usize,
    r: usize,
    j: usize,
) -> (RowView<'_>, RowView<'_>) {
    if j < (n + 1) * NC {
        (
            RowView {
                data: d.Cx[k].as_slice(),
                row: r,
                stride: NC,
            },
            RowView {
                data: d.Cu[k].as_slice(),
                row: r,
                stride: NC,
            },
        )
    } else {
        (
            RowView {
                data: d.Ct.as_slice(),
                row: r,
                stride: NT,
            },
            RowView {
                data: &[],
                row: 0,
                stride: 1,
            },
        )
    }
}
