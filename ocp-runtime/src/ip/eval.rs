//! The model at an iterate: values (for trial points), derivatives (for the Newton system), and
//! the measures the algorithm decides by: constraint violation, barrier objective, dual
//! infeasibility, complementarity. In the restoration phase the objective is the
//! restoration's (`rho sum (p + n)` plus a proximal term) and every row is elastic.
#![allow(non_snake_case)]

use super::InteriorPoint;
use super::iterate::{Iterate, Row};
use crate::error::Error;
use crate::problem::Problem;
use nalgebra::{SMatrix, SVector};

/// IPOPT's damping of single-bounded slacks in the barrier objective.
pub(super) const KAPPA_D: f64 = 1e-5;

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

/// Whether every entry is finite: a sum, which NaN and infinities reach (checked entry by
/// entry only when the sum overflows).
fn finite(v: &[f64]) -> bool {
    v.iter().sum::<f64>().is_finite() || v.iter().all(|x| x.is_finite())
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// The residual of row `j` at `it`: `g - lo` (equality) or `g - s` (inequality), plus
    /// `p - n` for a soft row and, in the restoration phase, for every row; `orig` leaves out
    /// the restoration's pairs (a soft row's are the problem's own).
    #[inline]
    pub(super) fn row_resid(&self, it: &Iterate<NX, NU>, j: usize, orig: bool) -> f64 {
        let v = match self.class[j] {
            Row::Off => return 0.0,
            Row::Eq => it.g[j] - self.lo[j],
            Row::Ineq { .. } => it.g[j] - it.rows.s[j],
        };
        if self.soft[j] || (self.in_resto && !orig) {
            v + it.rows.p[j] - it.rows.n[j]
        } else {
            v
        }
    }

    /// Whether row `j` has its elastic pair `p, n`: a soft row, or any row in restoration.
    #[inline]
    pub(super) fn elastic(&self, j: usize) -> bool {
        self.class[j] != Row::Off && (self.soft[j] || self.in_resto)
    }

    /// The price of row `j`'s elastic pair: `(c1, c2)` in `c1 (p + n) + c2/2 (p^2 + n^2)`, the
    /// soft row's weights, or the restoration's penalty.
    #[inline]
    pub(super) fn elastic_price(&self, j: usize) -> (f64, f64) {
        if self.soft[j] {
            (self.l1[j], self.l2[j])
        } else {
            (self.rs.rho, 0.0)
        }
    }

    /// The price of the soft rows' violation at `it`: `sum l1 (p + n) + l2/2 (p^2 + n^2)`.
    pub(super) fn soft_penalty(&self, it: &Iterate<NX, NU>) -> f64 {
        soft_price(
            self.any_soft.then_some(&self.soft[..]),
            &self.l1,
            &self.l2,
            it,
        )
    }

    /// Objective, defects and row values of `it`. Returns `false` if any is not finite.
    pub(super) fn values<P, const NP: usize>(
        &self,
        it: &mut Iterate<NX, NU>,
        p: &[SVector<f64, NP>],
    ) -> bool
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let mut f = 0.0;
        let mut ok = true;
        let mut g = SVector::<f64, NC>::zeros();
        for k in 0..n {
            let next = P::dynamics_at(k, &it.x[k], &it.u[k], &p[k]);
            it.c[k] = next - it.x[k + 1];
            f += P::stage_cost_at(k, &it.x[k], &it.u[k], &p[k]);
            P::constraints(&it.x[k], &it.u[k], &p[k], &mut g);
            it.g[k * NC..(k + 1) * NC].copy_from_slice(g.as_slice());
            ok &= finite(it.c[k].as_slice());
        }
        if let Some(a) = &self.arrival {
            f += a.cost(&it.x[0]);
        }
        let zero = SVector::<f64, NU>::zeros();
        f += P::terminal_cost(&it.x[n], &p[n]);
        P::constraints(&it.x[n], &zero, &p[n], &mut g);
        it.g[n * NC..(n + 1) * NC].copy_from_slice(g.as_slice());
        let mut gt = SVector::<f64, NT>::zeros();
        P::terminal_constraints(&it.x[n], &p[n], &mut gt);
        it.g[(n + 1) * NC..].copy_from_slice(gt.as_slice());
        for j in 0..self.m {
            if self.class[j] == Row::Off {
                it.g[j] = 0.0;
            }
        }
        it.cost = f + self.soft_penalty(it);
        it.f = match self.resto() {
            None => it.cost,
            Some(r) => r.objective(it, &self.class, &self.soft) + self.soft_penalty(it),
        };
        ok & f.is_finite() & finite(&it.g)
    }

    /// Values and derivatives at the current iterate, with the Lagrangian Hessian if `exact`
    /// (else the cost Hessian); in the restoration phase the restoration's gradient and
    /// Hessian (the constraints' curvature, plus the proximal term).
    pub(super) fn derivatives<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
    ) -> Result<(), Error>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let mut f = 0.0;
        let mut s = Scratch {
            next: SVector::zeros(),
            g: SVector::zeros(),
            hq: SMatrix::zeros(),
            hs: SMatrix::zeros(),
            hr: SMatrix::zeros(),
        };
        // The generated functions write only the structurally nonzero entries, and the
        // restoration phase writes the others: start from zero.
        let d = &mut self.d;
        for k in 0..=n {
            d.q[k].fill(0.0);
            d.Q[k].fill(0.0);
            if k < n {
                d.r[k].fill(0.0);
                d.S[k].fill(0.0);
                d.R[k].fill(0.0);
            }
        }
        for k in 0..n {
            f += self.stage_derivatives::<P, NP>(k, p, &mut s)?;
        }
        if let Some(a) = &self.arrival {
            // The prior on x_0 of an estimation window, a cost term (out of the restoration's
            // Hessian as the costs are).
            let x0 = &self.cur.x[0];
            f += a.cost(x0);
            self.d.q[0] += a.gradient(x0);
            if !self.in_resto {
                self.d.Q[0] += a.weight;
            }
        }
        f += self.terminal_derivatives::<P, NP>(&p[n], &mut s);
        let (it, d) = (&mut self.cur, &mut self.d);
        // The rows that do not hold at a stage take no part.
        for k in [0, n] {
            for r in 0..NC {
                if self.class[k * NC + r] == Row::Off {
                    it.g[k * NC + r] = 0.0;
                    d.Cx[k].row_mut(r).fill(0.0);
                    d.Cu[k].row_mut(r).fill(0.0);
                }
            }
        }
        for j in 0..self.m {
            if self.class[j] == Row::Off {
                it.g[j] = 0.0;
            }
        }
        let ok = finite(d.q[n].as_slice())
            & finite(&it.g)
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
        let soft = soft_price(
            self.any_soft.then_some(&self.soft[..]),
            &self.l1,
            &self.l2,
            it,
        );
        it.cost = f + soft;
        it.f = it.cost;
        self.stat.set(None);
        if self.in_resto {
            it.f = self.rs.objective(it, &self.class, &self.soft) + soft;
            self.rs.gradient_and_hessian(it, d);
        }
        Ok(())
    }

    /// Stage `k`'s values and derivatives at the current iterate (see
    /// [`derivatives`](Self::derivatives)). Returns the stage cost, or the error of the first
    /// value or derivative that is not finite.
    fn stage_derivatives<P, const NP: usize>(
        &mut self,
        k: usize,
        p: &[SVector<f64, NP>],
        s: &mut Scratch<NX, NU, NC>,
    ) -> Result<f64, Error>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let (it, d) = (&mut self.cur, &mut self.d);
        P::dynamics_sens_at(
            k,
            &it.x[k],
            &it.u[k],
            &p[k],
            &mut s.next,
            &mut d.A[k],
            &mut d.B[k],
        );
        it.c[k] = s.next - it.x[k + 1];
        let f = P::stage_cost_grad_at(k, &it.x[k], &it.u[k], &p[k], &mut d.q[k], &mut d.r[k]);
        P::constraints_jac(
            &it.x[k],
            &it.u[k],
            &p[k],
            &mut s.g,
            &mut d.Cx[k],
            &mut d.Cu[k],
        );
        it.g[k * NC..(k + 1) * NC].copy_from_slice(s.g.as_slice());
        self.stage_hessian::<P, NP>(k, &p[k], s);
        let (it, d) = (&self.cur, &self.d);
        let checks = [
            (finite(it.c[k].as_slice()), "dynamics"),
            (
                finite(d.q[k].as_slice()) & finite(d.r[k].as_slice()),
                "stage cost gradient",
            ),
            (finite(s.g.as_slice()), "constraints"),
            (
                finite(d.A[k].as_slice()) & finite(d.B[k].as_slice()),
                "dynamics Jacobian",
            ),
            (
                finite(d.Cx[k].as_slice()) & finite(d.Cu[k].as_slice()),
                "constraint Jacobian",
            ),
            (
                finite(d.Q[k].as_slice()) & finite(d.S[k].as_slice()) & finite(d.R[k].as_slice()),
                "Hessian",
            ),
        ];
        // Rows that do not hold at stage 0 (state rows at a fixed x_0) may be anything.
        for &(ok, what) in &checks {
            let off_rows_only = k == 0
                && excusable(what)
                && only_off_rows_bad(&self.class[..NC], &s.g, &d.Cx[0], &d.Cu[0]);
            if !ok && !off_rows_only {
                return Err(crate::problem::dynamics_error::<P, NX, NU, NP, NC, NT>(
                    &it.x[k], &it.u[k], &p[k], what, k,
                ));
            }
        }
        Ok(f)
    }

    /// Stage `k`'s Hessian blocks `Q`, `S`, `R`: the Lagrangian's if `exact`, else the cost's
    /// and the rows'; in the restoration phase the constraints' curvature only (the rows'
    /// without `exact`).
    fn stage_hessian<P, const NP: usize>(
        &mut self,
        k: usize,
        p: &SVector<f64, NP>,
        s: &mut Scratch<NX, NU, NC>,
    ) where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let (it, d) = (&self.cur, &mut self.d);
        if self.exact {
            let y = SVector::<f64, NC>::from_column_slice(&it.rows.y[k * NC..(k + 1) * NC]);
            P::stage_lagrangian_hess_at(
                k,
                &it.x[k],
                &it.u[k],
                p,
                &it.lam[k + 1],
                &y,
                &mut d.Q[k],
                &mut d.S[k],
                &mut d.R[k],
            );
            if self.in_resto {
                // The constraints' curvature only: the Lagrangian's less the cost's.
                P::stage_cost_hess_at(k, &it.x[k], &it.u[k], p, &mut s.hq, &mut s.hs, &mut s.hr);
                d.Q[k] -= s.hq;
                d.S[k] -= s.hs;
                d.R[k] -= s.hr;
            }
        } else if self.in_resto {
            d.Q[k].fill(0.0);
            d.S[k].fill(0.0);
            d.R[k].fill(0.0);
        } else {
            P::stage_cost_hess_at(
                k,
                &it.x[k],
                &it.u[k],
                p,
                &mut d.Q[k],
                &mut d.S[k],
                &mut d.R[k],
            );
        }
        if P::ROW_CURVATURE && !self.exact {
            // The rows' curvature, which the inertia correction handles like the rest.
            let y = SVector::<f64, NC>::from_column_slice(&it.rows.y[k * NC..(k + 1) * NC]);
            if y.iter().any(|&v| v != 0.0) {
                s.hq.fill(0.0);
                s.hs.fill(0.0);
                s.hr.fill(0.0);
                P::stage_rows_hess(&it.x[k], &it.u[k], p, &y, &mut s.hq, &mut s.hs, &mut s.hr);
                d.Q[k] += s.hq;
                d.S[k] += s.hs;
                d.R[k] += s.hr;
            }
        }
    }

    /// The terminal stage's values and derivatives at the current iterate (see
    /// [`derivatives`](Self::derivatives)), checked by the caller. Returns the terminal cost.
    fn terminal_derivatives<P, const NP: usize>(
        &mut self,
        p: &SVector<f64, NP>,
        s: &mut Scratch<NX, NU, NC>,
    ) -> f64
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let (it, d) = (&mut self.cur, &mut self.d);
        let zero = SVector::<f64, NU>::zeros();
        let f = P::terminal_cost_grad(&it.x[n], p, &mut d.q[n]);
        P::constraints_jac(&it.x[n], &zero, p, &mut s.g, &mut d.Cx[n], &mut d.Cu[n]);
        it.g[n * NC..(n + 1) * NC].copy_from_slice(s.g.as_slice());
        let mut gt = SVector::<f64, NT>::zeros();
        P::terminal_constraints_jac(&it.x[n], p, &mut gt, &mut d.Ct);
        it.g[(n + 1) * NC..].copy_from_slice(gt.as_slice());
        if self.exact {
            let y = SVector::<f64, NC>::from_column_slice(&it.rows.y[n * NC..(n + 1) * NC]);
            let yt = SVector::<f64, NT>::from_column_slice(&it.rows.y[(n + 1) * NC..]);
            P::terminal_lagrangian_hess(&it.x[n], p, &y, &yt, &mut d.Q[n]);
            if self.in_resto {
                P::terminal_cost_hess(&it.x[n], p, &mut s.hq);
                d.Q[n] -= s.hq;
            }
        } else if self.in_resto {
            d.Q[n].fill(0.0);
        } else {
            P::terminal_cost_hess(&it.x[n], p, &mut d.Q[n]);
        }
        if P::ROW_CURVATURE && !self.exact {
            let y = SVector::<f64, NC>::from_column_slice(&it.rows.y[n * NC..(n + 1) * NC]);
            let yt = SVector::<f64, NT>::from_column_slice(&it.rows.y[(n + 1) * NC..]);
            s.hq.fill(0.0);
            P::terminal_rows_hess(&it.x[n], p, &y, &yt, &mut s.hq);
            d.Q[n] += s.hq;
        }
        f
    }

    /// The l1 norm of the constraint violation of `it` (of the phase; the problem's own with
    /// `orig`).
    pub(super) fn theta(&self, it: &Iterate<NX, NU>, orig: bool) -> f64 {
        let mut t = 0.0;
        for c in &it.c {
            t += c.iter().map(|v| v.abs()).sum::<f64>();
        }
        t += self.x0_gap(it).iter().map(|v| v.abs()).sum::<f64>();
        for j in 0..self.m {
            t += self.row_resid(it, j, orig).abs();
        }
        t
    }

    /// The largest constraint violation of `it` (of the phase, or the problem's own).
    pub(super) fn theta_max(&self, it: &Iterate<NX, NU>, orig: bool) -> f64 {
        let mut t = self.x0_gap(it).amax();
        for c in &it.c {
            t = t.max(c.amax());
        }
        for j in 0..self.m {
            t = t.max(self.row_resid(it, j, orig).abs());
        }
        t
    }

    /// `x_0 - x̄_0` in the measured components of `x_0` (zero in the free ones): the gap the
    /// Newton steps close when the guess of `x_0` is not the measured state.
    #[inline]
    pub(super) fn x0_gap(&self, it: &Iterate<NX, NU>) -> SVector<f64, NX> {
        SVector::from_fn(|i, _| {
            if self.free0[i] {
                0.0
            } else {
                it.x[0][i] - self.x0[i]
            }
        })
    }

    /// The barrier terms of `it` for `mu` (to add to the objective): `-mu sum ln(s - lo)
    /// - mu sum ln(hi - s)`, the damping of single-bounded slacks, and in the restoration
    /// phase `-mu sum (ln p + ln n)`. NaN when a slack is not strictly inside its bounds.
    pub(super) fn barrier(&self, it: &Iterate<NX, NU>, mu: f64) -> f64 {
        let mut b = 0.0;
        let rv = &it.rows;
        for j in 0..self.m {
            let row = self.class[j];
            if let Row::Ineq { lo: l, hi: h } = row {
                let (s, lo, hi) = (rv.s[j], self.lo[j], self.hi[j]);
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
            if self.elastic(j) {
                b -= rv.p[j].ln() + rv.n[j].ln();
            }
        }
        mu * b
    }

    /// The optimality measures of the barrier problem for `mu` at the current iterate: its
    /// stationarity and violation are computed once per iterate, the complementarity per `mu`.
    pub(super) fn error(&self, mu: f64) -> Measures {
        let st = match self.stat.get() {
            Some(st) => st,
            None => {
                let st = self.stationarity();
                self.stat.set(Some(st));
                st
            }
        };
        let rv = &self.cur.rows;
        let (mut compl, mut compl1) = (0.0_f64, 0.0);
        let mut co = |v: f64| {
            compl = compl.max(v.abs());
            compl1 += v.abs();
        };
        for j in 0..self.m {
            let row = self.class[j];
            if let Row::Ineq { lo, hi } = row {
                let s = rv.s[j];
                if lo {
                    co((s - self.lo[j]) * rv.zl[j] - mu);
                }
                if hi {
                    co((self.hi[j] - s) * rv.zu[j] - mu);
                }
            }
            if self.elastic(j) {
                co(rv.p[j] * rv.zp[j] - mu);
                co(rv.n[j] * rv.zn[j] - mu);
            }
        }
        const SMAX: f64 = 100.0;
        let lam_mean = (st.z1 + st.y1) / ((st.nz + st.ny).max(1) as f64);
        let z_mean = st.z1 / (st.nz.max(1) as f64);
        let sd = if lam_mean > SMAX {
            lam_mean / SMAX
        } else {
            1.0
        };
        let sc = if z_mean > SMAX { z_mean / SMAX } else { 1.0 };
        let per = |sum: f64, count: usize| sum / (count.max(1) as f64);
        Measures {
            e: (st.dual / sd).max(st.primal).max(compl / sc),
            dual: st.dual,
            primal: st.primal,
            compl,
            pd: per(st.dual1, st.ndual) + per(st.theta, st.ny) + per(compl1, st.nz),
        }
    }

    /// The parts of the measures that do not depend on the barrier parameter.
    fn stationarity(&self) -> Stationarity {
        let it = &self.cur;
        let d = &self.d;
        let n = self.n;
        let rv = &it.rows;
        let mut st = Stationarity::default();
        let du = |st: &mut Stationarity, v: f64| {
            st.dual = st.dual.max(v.abs());
            st.dual1 += v.abs();
            st.ndual += 1;
        };
        for k in 0..=n {
            let y = SVector::<f64, NC>::from_column_slice(&rv.y[k * NC..(k + 1) * NC]);
            let mut gx = d.q[k] + d.Cx[k].tr_mul(&y) - it.lam[k];
            if k < n {
                gx += d.A[k].tr_mul(&it.lam[k + 1]);
                let gu = d.r[k] + d.B[k].tr_mul(&it.lam[k + 1]) + d.Cu[k].tr_mul(&y);
                gu.iter().for_each(|&v| du(&mut st, v));
                st.y1 += it.lam[k + 1].iter().map(|v| v.abs()).sum::<f64>();
                st.ny += NX;
            } else {
                let yt = SVector::<f64, NT>::from_column_slice(&rv.y[(n + 1) * NC..]);
                gx += d.Ct.tr_mul(&yt);
            }
            for i in 0..NX {
                if k > 0 || self.free0[i] {
                    du(&mut st, gx[i]);
                }
            }
        }
        for j in 0..self.m {
            let row = self.class[j];
            if row == Row::Off {
                continue;
            }
            st.y1 += rv.y[j].abs();
            st.ny += 1;
            if let Row::Ineq { lo, hi } = row {
                let s = rv.s[j];
                let gs = self.resto().map_or(0.0, |r| r.slack_gradient(j, s));
                du(&mut st, gs - rv.y[j] - rv.zl[j] + rv.zu[j]);
                for (on, z) in [(lo, rv.zl[j]), (hi, rv.zu[j])] {
                    if on {
                        st.z1 += z;
                        st.nz += 1;
                    }
                }
            }
            if self.elastic(j) {
                let (c1, c2) = self.elastic_price(j);
                du(&mut st, c1 + c2 * rv.p[j] + rv.y[j] - rv.zp[j]);
                du(&mut st, c1 + c2 * rv.n[j] - rv.y[j] - rv.zn[j]);
                st.z1 += rv.zp[j] + rv.zn[j];
                st.nz += 2;
            }
        }
        st.primal = self.theta_max(it, false);
        st.theta = self.theta(it, false);
        st
    }
}

/// The stationarity and violation of an iterate, and the multipliers' sizes for the scaling.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Stationarity {
    dual: f64,
    dual1: f64,
    ndual: usize,
    primal: f64,
    theta: f64,
    z1: f64,
    nz: usize,
    y1: f64,
    ny: usize,
}

/// Outputs of the generated functions that the iterate does not keep, reused stage by stage.
struct Scratch<const NX: usize, const NU: usize, const NC: usize> {
    next: SVector<f64, NX>,
    g: SVector<f64, NC>,
    /// The cost's Hessian blocks, for the restoration phase with `hessian exact;`.
    hq: SMatrix<f64, NX, NX>,
    hs: SMatrix<f64, NU, NX>,
    hr: SMatrix<f64, NU, NU>,
}

/// Whether a stage function's failure may be excused at stage 0 when it is in rows that do not
/// hold there.
fn excusable(what: &str) -> bool {
    what == "constraints" || what == "constraint Jacobian"
}

/// Whether every non-finite value and derivative of stage 0's rows is in a row that does not
/// hold there.
fn only_off_rows_bad<const NX: usize, const NU: usize, const NC: usize>(
    class: &[Row],
    g: &SVector<f64, NC>,
    cx: &SMatrix<f64, NC, NX>,
    cu: &SMatrix<f64, NC, NU>,
) -> bool {
    (0..NC).all(|r| {
        class[r] == Row::Off
            || (g[r].is_finite()
                && cx.row(r).iter().all(|v| v.is_finite())
                && cu.row(r).iter().all(|v| v.is_finite()))
    })
}

/// The price `sum l1 (p + n) + l2/2 (p^2 + n^2)` of the soft rows (`None`: there are none).
fn soft_price<const NX: usize, const NU: usize>(
    soft: Option<&[bool]>,
    l1: &[f64],
    l2: &[f64],
    it: &Iterate<NX, NU>,
) -> f64 {
    let Some(soft) = soft else {
        return 0.0;
    };
    let rv = &it.rows;
    (0..soft.len())
        .filter(|&j| soft[j])
        .map(|j| {
            let (p, n) = (rv.p[j], rv.n[j]);
            l1[j] * (p + n) + 0.5 * l2[j] * (p * p + n * n)
        })
        .sum()
}
