//! The search direction: the primal-dual Newton system of the barrier problem, reduced stage by
//! stage (slacks and bound multipliers eliminated, each inequality row adding
//! `sigma c c'` to its stage Hessian) and solved by the generalised Riccati recursion, with
//! IPOPT's inertia correction: a primal shift `delta_w I` until every reduced Hessian is
//! positive definite, and a dual regularisation `delta_c` of the equality rows when they are
//! dependent.
#![allow(non_snake_case)]

use super::InteriorPoint;
use super::eval::KAPPA_D;
use super::iterate::Row;
use super::riccati::Singular;
use nalgebra::{SMatrix, SVector};

/// Which Hessian the system carries.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum System {
    /// The Newton system of the barrier problem at the current iterate.
    Newton,
    /// `W = I` and no barrier: the least-squares estimate of the equality multipliers.
    LeastSquares,
}

/// The residuals of the equalities the system's right-hand side is built from: the defects,
/// and per row `g - lo` (equality) or `g - s` (inequality).
pub(super) struct Resid<const NX: usize, const NC: usize, const NT: usize> {
    pub c: Vec<SVector<f64, NX>>,
    pub g: Vec<SVector<f64, NC>>,
    pub gt: SVector<f64, NT>,
}

impl<const NX: usize, const NC: usize, const NT: usize> Resid<NX, NC, NT> {
    pub fn new(n: usize) -> Self {
        Self {
            c: vec![SVector::zeros(); n],
            g: vec![SVector::zeros(); n + 1],
            gt: SVector::zeros(),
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

/// The barrier weight and damping of an inequality row: `(sigma, w0)` with `sigma = zl/(s-lo)
/// + zu/(hi-s)` and `w0 = -mu/(s-lo) + mu/(hi-s) + damping`, the terms of `y+ = sigma ds + w0`.
#[inline]
fn barrier_terms(row: Row, s: f64, lo: f64, hi: f64, zl: f64, zu: f64, mu: f64) -> (f64, f64) {
    let Row::Ineq { lo: l, hi: h } = row else {
        return (0.0, 0.0);
    };
    let (mut sigma, mut w0) = (0.0, 0.0);
    if l {
        sigma += zl / (s - lo);
        w0 -= mu / (s - lo);
        if !h {
            w0 += KAPPA_D * mu;
        }
    }
    if h {
        sigma += zu / (hi - s);
        w0 += mu / (hi - s);
        if !l {
            w0 -= KAPPA_D * mu;
        }
    }
    (sigma, w0)
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// The residuals of the current iterate into `self.res`.
    pub(super) fn current_residuals(&mut self) {
        let it = &self.cur;
        let res = &mut self.res;
        res.c.copy_from_slice(&it.c);
        for k in 0..=self.n {
            for r in 0..NC {
                res.g[k][r] = match self.rows[k][r] {
                    Row::Off => 0.0,
                    Row::Eq => it.g[k][r] - self.lo[k][r],
                    Row::Ineq { .. } => it.g[k][r] - it.s[k][r],
                };
            }
        }
        for r in 0..NT {
            res.gt[r] = match self.trow[r] {
                Row::Off => 0.0,
                Row::Eq => it.gt[r] - self.lot[r],
                Row::Ineq { .. } => it.gt[r] - it.st[r],
            };
        }
    }

    /// The per-row weights `sigma` (with the shift `delta_w`) and `w0` of the system.
    fn row_weights(&mut self, system: System, delta_w: f64, mu: f64) {
        let it = &self.cur;
        for k in 0..=self.n {
            for r in 0..NC {
                let row = self.rows[k][r];
                let (sigma, w0) = match (system, row) {
                    (_, Row::Off | Row::Eq) => (0.0, 0.0),
                    (System::LeastSquares, _) => (1.0, it.zu[k][r] - it.zl[k][r]),
                    (System::Newton, _) => {
                        let (s, w) = barrier_terms(
                            row,
                            it.s[k][r],
                            self.lo[k][r],
                            self.hi[k][r],
                            it.zl[k][r],
                            it.zu[k][r],
                            mu,
                        );
                        (s + delta_w, w)
                    }
                };
                self.sigma[k][r] = sigma;
                self.w0[k][r] = w0;
            }
        }
        for r in 0..NT {
            let row = self.trow[r];
            let (sigma, w0) = match (system, row) {
                (_, Row::Off | Row::Eq) => (0.0, 0.0),
                (System::LeastSquares, _) => (1.0, it.zut[r] - it.zlt[r]),
                (System::Newton, _) => {
                    let (s, w) = barrier_terms(
                        row,
                        it.st[r],
                        self.lot[r],
                        self.hit[r],
                        it.zlt[r],
                        it.zut[r],
                        mu,
                    );
                    (s + delta_w, w)
                }
            };
            self.sigmat[r] = sigma;
            self.w0t[r] = w0;
        }
    }

    /// Fills the Riccati recursion's matrices and factorises them.
    fn factor_system(
        &mut self,
        system: System,
        delta_w: f64,
        delta_c: f64,
        mu: f64,
    ) -> Result<(), Singular> {
        self.row_weights(system, delta_w, mu);
        let n = self.n;
        let d = &self.d;
        let kkt = &mut self.kkt;
        let shift_x = SMatrix::<f64, NX, NX>::identity() * delta_w;
        let shift_u = SMatrix::<f64, NU, NU>::identity() * delta_w;
        for k in 0..=n {
            let (mut Q, mut S, mut R) = match system {
                System::Newton if k < n => (d.Q[k] + shift_x, d.S[k], d.R[k] + shift_u),
                System::Newton => (d.Q[k] + shift_x, SMatrix::zeros(), SMatrix::zeros()),
                System::LeastSquares => {
                    (SMatrix::identity(), SMatrix::zeros(), SMatrix::identity())
                }
            };
            // sigma c c' of the inequality rows; the equality rows as rows, or with delta_c
            // as the penalty c c' / delta_c.
            let eq = &mut kkt.eq[k];
            eq.clear();
            for r in 0..NC {
                let row = self.rows[k][r];
                let weight = match row {
                    Row::Off => continue,
                    Row::Ineq { .. } => self.sigma[k][r],
                    Row::Eq if delta_c > 0.0 => 1.0 / delta_c,
                    Row::Eq => {
                        eq.push(d.Cu[k].row(r).transpose(), d.Cx[k].row(r).transpose(), 0.0);
                        continue;
                    }
                };
                let cx = d.Cx[k].row(r);
                Q += weight * cx.transpose() * cx;
                if k < n {
                    let cu = d.Cu[k].row(r);
                    S += weight * cu.transpose() * cx;
                    R += weight * cu.transpose() * cu;
                }
            }
            if k == n {
                for r in 0..NT {
                    let weight = match self.trow[r] {
                        Row::Off => continue,
                        Row::Ineq { .. } => self.sigmat[r],
                        Row::Eq if delta_c > 0.0 => 1.0 / delta_c,
                        Row::Eq => {
                            eq.push(SVector::zeros(), d.Ct.row(r).transpose(), 0.0);
                            continue;
                        }
                    };
                    let ct = d.Ct.row(r);
                    Q += weight * ct.transpose() * ct;
                }
            }
            kkt.Q[k] = Q;
            if k < n {
                kkt.S[k] = S;
                kkt.R[k] = R;
            }
        }
        kkt.factor(&d.A, &d.B)
    }

    /// Fills the right-hand side from the residuals `self.res` and solves; the primal step goes
    /// to `dir.dx`, `dir.du`, the new equality multipliers to `kkt.out`.
    fn solve_system(&mut self, system: System, delta_c: f64) -> bool {
        let n = self.n;
        let d = &self.d;
        let res = &self.res;
        let kkt = &mut self.kkt;
        let least_squares = system == System::LeastSquares;
        for k in 0..=n {
            // The gradient: the cost's, plus c (sigma (g - s) + w0) of the inequality rows and
            // c (g - lo) / delta_c of penalised equality rows.
            let mut w = SVector::<f64, NC>::zeros();
            let mut ei = 0;
            for r in 0..NC {
                let rr = if least_squares { 0.0 } else { res.g[k][r] };
                match self.rows[k][r] {
                    Row::Off => {}
                    Row::Ineq { .. } => w[r] = self.sigma[k][r] * rr + self.w0[k][r],
                    Row::Eq if delta_c > 0.0 => w[r] = rr / delta_c,
                    Row::Eq => {
                        kkt.eq[k].e[ei] = rr;
                        ei += 1;
                    }
                }
            }
            let mut q = d.q[k] + d.Cx[k].tr_mul(&w);
            if k < n {
                kkt.r[k] = d.r[k] + d.Cu[k].tr_mul(&w);
                kkt.b[k] = if least_squares {
                    SVector::zeros()
                } else {
                    res.c[k]
                };
            } else {
                let mut wt = SVector::<f64, NT>::zeros();
                for r in 0..NT {
                    let rr = if least_squares { 0.0 } else { res.gt[r] };
                    match self.trow[r] {
                        Row::Off => {}
                        Row::Ineq { .. } => wt[r] = self.sigmat[r] * rr + self.w0t[r],
                        Row::Eq if delta_c > 0.0 => wt[r] = rr / delta_c,
                        Row::Eq => {
                            kkt.eq[k].e[ei] = rr;
                            ei += 1;
                        }
                    }
                }
                q += d.Ct.tr_mul(&wt);
            }
            kkt.q[k] = q;
        }
        kkt.d0 = SVector::zeros();
        kkt.solve(&d.A, &d.B)
    }

    /// The Newton direction of the barrier problem for `mu` into `dir`, with the inertia
    /// corrected. Returns `false` if no shift gives a solvable system.
    pub(super) fn direction(&mut self, mu: f64) -> bool {
        self.current_residuals();
        let (mut delta_w, mut delta_c) = (0.0, 0.0);
        let mut first = true;
        loop {
            match self.factor_system(System::Newton, delta_w, delta_c, mu) {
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
        if !self.solve_system(System::Newton, delta_c) {
            return false;
        }
        self.recover(System::Newton, mu);
        true
    }

    /// The second-order correction's direction: the same matrix, the residuals in `self.res`.
    pub(super) fn correction(&mut self, mu: f64) -> bool {
        if !self.solve_system(System::Newton, self.delta_c) {
            return false;
        }
        self.recover(System::Newton, mu);
        true
    }

    /// Least-squares multipliers of the equalities at the current iterate (IPOPT's
    /// initialisation); `false` if the system could not be solved.
    pub(super) fn least_squares_multipliers(&mut self) -> bool {
        self.delta_c = 0.0;
        if self
            .factor_system(System::LeastSquares, 0.0, 0.0, 0.0)
            .is_err()
        {
            return false;
        }
        if !self.solve_system(System::LeastSquares, 0.0) {
            return false;
        }
        self.recover(System::LeastSquares, 0.0);
        true
    }

    /// The full direction from the Riccati solution: slacks, multipliers, bound multipliers.
    fn recover(&mut self, system: System, mu: f64) {
        let n = self.n;
        let it = &self.cur;
        let d = &self.d;
        let dir = &mut self.dir;
        let out = &self.kkt.out;
        let least_squares = system == System::LeastSquares;
        let delta_c = self.delta_c;
        dir.dx.copy_from_slice(&out.dx);
        dir.du.copy_from_slice(&out.du);
        for k in 1..=n {
            dir.dlam[k] = out.lam[k] - it.lam[k];
        }
        let row_step = |row: Row,
                        grad_dz: f64,
                        res: f64,
                        (s, lo, hi): (f64, f64, f64),
                        (zl, zu, y): (f64, f64, f64),
                        (sigma, w0): (f64, f64),
                        y_eq: f64|
         -> (f64, f64, f64, f64) {
            match row {
                Row::Off => (0.0, 0.0, 0.0, 0.0),
                Row::Eq if delta_c > 0.0 && !least_squares => {
                    (0.0, 0.0, 0.0, (grad_dz + res) / delta_c - y)
                }
                Row::Eq => (0.0, 0.0, 0.0, y_eq - y),
                Row::Ineq { lo: l, hi: h } => {
                    let ds = if least_squares {
                        grad_dz
                    } else {
                        grad_dz + res
                    };
                    let y_new = sigma * ds + w0;
                    if least_squares {
                        return (0.0, 0.0, 0.0, y_new - y);
                    }
                    let dzl = if l {
                        mu / (s - lo) - zl - zl / (s - lo) * ds
                    } else {
                        0.0
                    };
                    let dzu = if h {
                        mu / (hi - s) - zu + zu / (hi - s) * ds
                    } else {
                        0.0
                    };
                    (ds, dzl, dzu, y_new - y)
                }
            }
        };
        for k in 0..=n {
            let cdz = if k < n {
                d.Cx[k] * out.dx[k] + d.Cu[k] * out.du[k]
            } else {
                d.Cx[k] * out.dx[k]
            };
            let mut ei = 0;
            for r in 0..NC {
                let row = self.rows[k][r];
                let y_eq = if row == Row::Eq && (delta_c == 0.0 || least_squares) {
                    ei += 1;
                    out.y[k][ei - 1]
                } else {
                    0.0
                };
                let (ds, dzl, dzu, dy) = row_step(
                    row,
                    cdz[r],
                    self.res.g[k][r],
                    (it.s[k][r], self.lo[k][r], self.hi[k][r]),
                    (it.zl[k][r], it.zu[k][r], it.y[k][r]),
                    (self.sigma[k][r], self.w0[k][r]),
                    y_eq,
                );
                dir.ds[k][r] = ds;
                dir.dzl[k][r] = dzl;
                dir.dzu[k][r] = dzu;
                dir.dy[k][r] = dy;
            }
            if k == n {
                let cdz = d.Ct * out.dx[n];
                for r in 0..NT {
                    let row = self.trow[r];
                    let y_eq = if row == Row::Eq && (delta_c == 0.0 || least_squares) {
                        ei += 1;
                        out.y[n][ei - 1]
                    } else {
                        0.0
                    };
                    let (ds, dzl, dzu, dy) = row_step(
                        row,
                        cdz[r],
                        self.res.gt[r],
                        (it.st[r], self.lot[r], self.hit[r]),
                        (it.zlt[r], it.zut[r], it.yt[r]),
                        (self.sigmat[r], self.w0t[r]),
                        y_eq,
                    );
                    dir.dst[r] = ds;
                    dir.dzlt[r] = dzl;
                    dir.dzut[r] = dzu;
                    dir.dyt[r] = dy;
                }
            }
        }
    }
}
