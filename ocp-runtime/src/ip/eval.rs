//! The model at an iterate: values (for trial points), derivatives (for the Newton system), and
//! the measures the algorithm decides by: constraint violation, barrier objective, dual
//! infeasibility, complementarity.
#![allow(non_snake_case)]

use super::InteriorPoint;
use super::iterate::{Iterate, Row};
use crate::error::Error;
use crate::problem::Problem;
use nalgebra::SVector;

/// How far an iterate is from optimal for one barrier parameter.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Measures {
    /// IPOPT's scaled optimality error `E_mu`: the dual infeasibility and the complementarity
    /// scaled down when the multipliers are large, the constraint violation as it is.
    pub e: f64,
    /// The unscaled parts, infinity norms.
    pub dual: f64,
    pub primal: f64,
    pub compl: f64,
    /// The primal-dual error of the soft restoration: the mean absolute dual infeasibility,
    /// constraint violation and complementarity, summed.
    pub pd: f64,
}

/// IPOPT's damping of single-bounded slacks in the barrier objective.
pub(super) const KAPPA_D: f64 = 1e-5;

fn finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// Objective, defects and row values of `it` (the trial point's, or the current one's).
    /// Returns `false` if any is not finite.
    pub(super) fn values<P, const NP: usize>(
        n: usize,
        it: &mut Iterate<NX, NU, NC, NT>,
        p: &[SVector<f64, NP>],
    ) -> bool
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let mut f = 0.0;
        let mut ok = true;
        for k in 0..n {
            let next = P::dynamics(&it.x[k], &it.u[k], &p[k]);
            it.c[k] = next - it.x[k + 1];
            f += P::stage_cost(&it.x[k], &it.u[k], &p[k]);
            P::constraints(&it.x[k], &it.u[k], &p[k], &mut it.g[k]);
            ok &= finite(it.c[k].as_slice()) & finite(it.g[k].as_slice());
        }
        let zero = SVector::<f64, NU>::zeros();
        f += P::terminal_cost(&it.x[n], &p[n]);
        P::constraints(&it.x[n], &zero, &p[n], &mut it.g[n]);
        P::terminal_constraints(&it.x[n], &p[n], &mut it.gt);
        it.f = f;
        ok & f.is_finite() & finite(it.g[n].as_slice()) & finite(it.gt.as_slice())
    }

    /// Values and derivatives at the current iterate, with the Lagrangian Hessian if `exact`
    /// (else the cost Hessian).
    pub(super) fn derivatives<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
    ) -> Result<(), Error>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let exact = self.exact;
        let mut f = 0.0;
        let mut next = SVector::<f64, NX>::zeros();
        let it = &mut self.cur;
        let d = &mut self.d;
        for k in 0..n {
            P::dynamics_sens(
                &it.x[k],
                &it.u[k],
                &p[k],
                &mut next,
                &mut d.A[k],
                &mut d.B[k],
            );
            it.c[k] = next - it.x[k + 1];
            f += P::stage_cost_grad(&it.x[k], &it.u[k], &p[k], &mut d.q[k], &mut d.r[k]);
            P::constraints_jac(
                &it.x[k],
                &it.u[k],
                &p[k],
                &mut it.g[k],
                &mut d.Cx[k],
                &mut d.Cu[k],
            );
            if exact {
                P::stage_lagrangian_hess(
                    &it.x[k],
                    &it.u[k],
                    &p[k],
                    &it.lam[k + 1],
                    &it.y[k],
                    &mut d.Q[k],
                    &mut d.S[k],
                    &mut d.R[k],
                );
            } else {
                P::stage_cost_hess(
                    &it.x[k],
                    &it.u[k],
                    &p[k],
                    &mut d.Q[k],
                    &mut d.S[k],
                    &mut d.R[k],
                );
            }
            let checks = [
                (finite(it.c[k].as_slice()), "dynamics"),
                (
                    finite(d.q[k].as_slice()) & finite(d.r[k].as_slice()),
                    "stage cost gradient",
                ),
                (finite(it.g[k].as_slice()), "constraints"),
                (
                    finite(d.A[k].as_slice()) & finite(d.B[k].as_slice()),
                    "dynamics Jacobian",
                ),
                (
                    finite(d.Cx[k].as_slice()) & finite(d.Cu[k].as_slice()),
                    "constraint Jacobian",
                ),
                (
                    finite(d.Q[k].as_slice())
                        & finite(d.S[k].as_slice())
                        & finite(d.R[k].as_slice()),
                    "Hessian",
                ),
            ];
            if let Some(&(_, what)) = checks.iter().find(|(ok, _)| !ok) {
                return Err(Error::ModelNonFinite { what, stage: k });
            }
        }
        let zero = SVector::<f64, NU>::zeros();
        f += P::terminal_cost_grad(&it.x[n], &p[n], &mut d.q[n]);
        P::constraints_jac(
            &it.x[n],
            &zero,
            &p[n],
            &mut it.g[n],
            &mut d.Cx[n],
            &mut d.Cu[n],
        );
        P::terminal_constraints_jac(&it.x[n], &p[n], &mut it.gt, &mut d.Ct);
        if exact {
            P::terminal_lagrangian_hess(&it.x[n], &p[n], &it.y[n], &it.yt, &mut d.Q[n]);
        } else {
            P::terminal_cost_hess(&it.x[n], &p[n], &mut d.Q[n]);
        }
        // The rows that do not hold at a stage take no part: their derivatives, which may not
        // be finite there, are not read.
        for k in [0, n] {
            for r in 0..NC {
                if self.rows[k][r] == Row::Off {
                    it.g[k][r] = 0.0;
                    d.Cx[k].row_mut(r).fill(0.0);
                    d.Cu[k].row_mut(r).fill(0.0);
                }
            }
        }
        it.f = f;
        let ok = finite(d.q[n].as_slice())
            & finite(it.g[n].as_slice())
            & finite(it.gt.as_slice())
            & finite(d.Cx[n].as_slice())
            & finite(d.Ct.as_slice())
            & finite(d.Q[n].as_slice());
        if !ok {
            return Err(Error::ModelNonFinite {
                what: "terminal functions",
                stage: n,
            });
        }
        if !f.is_finite() {
            return Err(Error::ModelNonFinite {
                what: "objective",
                stage: n,
            });
        }
        Ok(())
    }

    /// The l1 norm of the constraint violation of `it`: defects, equality rows `g - lo`,
    /// inequality rows `g - s` (its values must be current).
    pub(super) fn theta(&self, it: &Iterate<NX, NU, NC, NT>) -> f64 {
        let mut t = 0.0;
        for c in &it.c {
            t += c.iter().map(|v| v.abs()).sum::<f64>();
        }
        for k in 0..=self.n {
            for r in 0..NC {
                t += match self.rows[k][r] {
                    Row::Off => 0.0,
                    Row::Eq => (it.g[k][r] - self.lo[k][r]).abs(),
                    Row::Ineq { .. } => (it.g[k][r] - it.s[k][r]).abs(),
                };
            }
        }
        for r in 0..NT {
            t += match self.trow[r] {
                Row::Off => 0.0,
                Row::Eq => (it.gt[r] - self.lot[r]).abs(),
                Row::Ineq { .. } => (it.gt[r] - it.st[r]).abs(),
            };
        }
        t
    }

    /// The largest constraint violation of `it`.
    pub(super) fn theta_max(&self, it: &Iterate<NX, NU, NC, NT>) -> f64 {
        let mut t = 0.0_f64;
        for c in &it.c {
            t = t.max(c.amax());
        }
        for k in 0..=self.n {
            for r in 0..NC {
                t = t.max(match self.rows[k][r] {
                    Row::Off => 0.0,
                    Row::Eq => (it.g[k][r] - self.lo[k][r]).abs(),
                    Row::Ineq { .. } => (it.g[k][r] - it.s[k][r]).abs(),
                });
            }
        }
        for r in 0..NT {
            t = t.max(match self.trow[r] {
                Row::Off => 0.0,
                Row::Eq => (it.gt[r] - self.lot[r]).abs(),
                Row::Ineq { .. } => (it.gt[r] - it.st[r]).abs(),
            });
        }
        t
    }

    /// The barrier terms of `it` for `mu` (to add to the objective): `-mu sum ln(s - lo)
    /// - mu sum ln(hi - s)`, plus the damping of single-bounded slacks. Infinite (NaN) when a
    /// slack is not strictly inside its bounds.
    pub(super) fn barrier(&self, it: &Iterate<NX, NU, NC, NT>, mu: f64) -> f64 {
        let mut b = 0.0;
        let mut row = |row: Row, s: f64, lo: f64, hi: f64| {
            if let Row::Ineq { lo: l, hi: h } = row {
                if l {
                    b -= (s - lo).ln();
                    if !h {
                        b += KAPPA_D * (s - lo);
                    }
                }
                if h {
                    b -= (hi - s).ln();
                    if !l {
                        b += KAPPA_D * (hi - s);
                    }
                }
            }
        };
        for k in 0..=self.n {
            for r in 0..NC {
                row(self.rows[k][r], it.s[k][r], self.lo[k][r], self.hi[k][r]);
            }
        }
        for r in 0..NT {
            row(self.trow[r], it.st[r], self.lot[r], self.hit[r]);
        }
        mu * b
    }

    /// The optimality measures of the barrier problem for `mu` at the current iterate.
    pub(super) fn error(&self, mu: f64) -> Measures {
        let it = &self.cur;
        let d = &self.d;
        let n = self.n;
        let mut dual = 0.0_f64;
        let mut compl = 0.0_f64;
        let (mut z1, mut nz, mut y1, mut ny) = (0.0, 0usize, 0.0, 0usize);
        // l1 sums and counts of the dual infeasibility, the complementarity, for `pd`.
        let (mut dual1, mut ndual, mut compl1) = (0.0, 0usize, 0.0);
        let mut du = |v: f64| {
            dual = dual.max(v.abs());
            dual1 += v.abs();
            ndual += 1;
        };
        let mut co = |v: f64| {
            compl = compl.max(v.abs());
            compl1 += v.abs();
        };
        for k in 0..=n {
            // Stationarity in u_k and x_k.
            let y = &it.y[k];
            let mut gx = d.q[k] + d.Cx[k].tr_mul(y) - it.lam[k];
            if k < n {
                gx += d.A[k].tr_mul(&it.lam[k + 1]);
                let gu = d.r[k] + d.B[k].tr_mul(&it.lam[k + 1]) + d.Cu[k].tr_mul(y);
                gu.iter().for_each(|&v| du(v));
                y1 += it.lam[k + 1].iter().map(|v| v.abs()).sum::<f64>();
                ny += NX;
            } else {
                gx += d.Ct.tr_mul(&it.yt);
            }
            for i in 0..NX {
                if k > 0 || self.free0[i] {
                    du(gx[i]);
                }
            }
            for r in 0..NC {
                let (zl, zu) = (it.zl[k][r], it.zu[k][r]);
                match self.rows[k][r] {
                    Row::Off => {}
                    Row::Eq => {
                        y1 += y[r].abs();
                        ny += 1;
                    }
                    Row::Ineq { lo, hi } => {
                        y1 += y[r].abs();
                        ny += 1;
                        du(-y[r] - zl + zu);
                        let s = it.s[k][r];
                        if lo {
                            co((s - self.lo[k][r]) * zl - mu);
                            z1 += zl;
                            nz += 1;
                        }
                        if hi {
                            co((self.hi[k][r] - s) * zu - mu);
                            z1 += zu;
                            nz += 1;
                        }
                    }
                }
            }
        }
        for r in 0..NT {
            let (zl, zu) = (it.zlt[r], it.zut[r]);
            match self.trow[r] {
                Row::Off => {}
                Row::Eq => {
                    y1 += it.yt[r].abs();
                    ny += 1;
                }
                Row::Ineq { lo, hi } => {
                    y1 += it.yt[r].abs();
                    ny += 1;
                    du(-it.yt[r] - zl + zu);
                    let s = it.st[r];
                    if lo {
                        co((s - self.lot[r]) * zl - mu);
                        z1 += zl;
                        nz += 1;
                    }
                    if hi {
                        co((self.hit[r] - s) * zu - mu);
                        z1 += zu;
                        nz += 1;
                    }
                }
            }
        }
        let primal = self.theta_max(it);
        const SMAX: f64 = 100.0;
        let lam_mean = (z1 + y1) / ((nz + ny).max(1) as f64);
        let z_mean = z1 / (nz.max(1) as f64);
        let sd = if lam_mean > SMAX {
            lam_mean / SMAX
        } else {
            1.0
        };
        let sc = if z_mean > SMAX { z_mean / SMAX } else { 1.0 };
        let per = |sum: f64, count: usize| sum / (count.max(1) as f64);
        Measures {
            e: (dual / sd).max(primal).max(compl / sc),
            dual,
            primal,
            compl,
            pd: per(dual1, ndual) + per(self.theta(it), ny) + per(compl1, nz),
        }
    }
}
