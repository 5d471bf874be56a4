//! The KKT residual of the current point with its multipliers: stationarity, primal
//! feasibility and complementarity, each an infinity norm. A soft row is feasible by
//! definition (its slack is its violation); its multiplier must lie within `l1 + l2 s`, and be
//! that bound where the slack is positive.

use super::soft::soft_complementarity;
use super::{Kkt, Solver};
use crate::condense::gemv_t;
use crate::problem::Problem;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// The KKT residual at the current linearisation with the better of two estimates of the
    /// dynamics multipliers: those the point carries (the last QP's, moved on by `shift`: a
    /// primal-dual warm start), and those of the backward recursion that makes the state rows
    /// stationary (which carries the control gradient's error back through the products of
    /// the dynamics, so that on unstable dynamics it does not certify a shifted solution). The
    /// chosen ones become the point's and are left in `lam`.
    pub(super) fn kkt_residual(&mut self) -> Kkt {
        let n = P::N;
        let recursion = self.recursion_stationarity();
        let kept = self.kept_stationarity();
        let mut kkt = Kkt::default();
        if recursion.is_nan() || kept.is_nan() {
            kkt.stationarity = f64::NAN;
        } else if kept <= recursion {
            kkt.stationarity = kept;
            self.lam[1..].copy_from_slice(&self.pt.lam[1..]);
        } else {
            kkt.stationarity = recursion;
            self.pt.lam[1..].copy_from_slice(&self.lam[1..]);
        }
        let lin = &self.lin;
        let pt = &self.pt;
        for k in 0..n {
            kkt.feasibility = worse(kkt.feasibility, amax(lin.c[k].as_slice()));
        }
        for k in 0..=n {
            for r in 0..NC {
                if !P::CONSTRAINT_KINDS[r].holds_at(k, n) {
                    continue;
                }
                if P::SOFT[r] {
                    let (g, lo, hi) = (lin.g[k][r], lin.lo[k][r], lin.hi[k][r]);
                    let (l1, l2) = (lin.l1[k][r], lin.l2[k][r]);
                    let comp = soft_complementarity(g, lo, hi, pt.mu[k][r], l1, l2, row_residual);
                    kkt.complementarity = worse(kkt.complementarity, comp);
                    continue;
                }
                let (viol, comp) =
                    row_residual(lin.g[k][r], lin.lo[k][r], lin.hi[k][r], pt.mu[k][r]);
                kkt.feasibility = worse(kkt.feasibility, viol);
                kkt.complementarity = worse(kkt.complementarity, comp);
            }
        }
        for r in 0..NT {
            if P::TERMINAL_SOFT[r] {
                let (g, lo, hi) = (lin.gt[r], lin.lot[r], lin.hit[r]);
                let (l1, l2) = (lin.l1t[r], lin.l2t[r]);
                let comp = soft_complementarity(g, lo, hi, pt.mu_t[r], l1, l2, row_residual);
                kkt.complementarity = worse(kkt.complementarity, comp);
                continue;
            }
            let (viol, comp) = row_residual(lin.gt[r], lin.lot[r], lin.hit[r], pt.mu_t[r]);
            kkt.feasibility = worse(kkt.feasibility, viol);
            kkt.complementarity = worse(kkt.complementarity, comp);
        }
        kkt
    }

    /// Stationarity in the controls with the dynamics multipliers of the backward recursion
    /// that makes the state rows stationary, left in `lam[1..=N]`.
    fn recursion_stationarity(&mut self) -> f64 {
        let n = P::N;
        let (lin, pt) = (&self.lin, &self.pt);
        let mut stationarity = 0.0;
        let mut lam = lin.q[n] + lin.Cx[n].tr_mul(&pt.mu[n]) + lin.Ct.tr_mul(&pt.mu_t);
        for k in (0..n).rev() {
            let mut gu = lin.r[k] + lin.Cu[k].tr_mul(&pt.mu[k]);
            gemv_t::<NX>(gu.as_mut_slice(), lin.B[k].as_slice(), lam.as_slice());
            stationarity = worse(stationarity, amax(gu.as_slice()));
            self.lam[k + 1] = lam;
            let mut next = lin.q[k] + lin.Cx[k].tr_mul(&pt.mu[k]);
            gemv_t::<NX>(next.as_mut_slice(), lin.A[k].as_slice(), lam.as_slice());
            lam = next;
        }
        stationarity
    }

    /// Stationarity in the controls and the states `x_1..x_N` with the point's own dynamics
    /// multipliers.
    fn kept_stationarity(&self) -> f64 {
        let n = P::N;
        let (lin, pt) = (&self.lin, &self.pt);
        let mut stationarity = 0.0;
        for k in 0..n {
            let mut gu = lin.r[k] + lin.Cu[k].tr_mul(&pt.mu[k]);
            gemv_t::<NX>(
                gu.as_mut_slice(),
                lin.B[k].as_slice(),
                pt.lam[k + 1].as_slice(),
            );
            stationarity = worse(stationarity, amax(gu.as_slice()));
            if k > 0 {
                let mut gx = lin.q[k] + lin.Cx[k].tr_mul(&pt.mu[k]) - pt.lam[k];
                gemv_t::<NX>(
                    gx.as_mut_slice(),
                    lin.A[k].as_slice(),
                    pt.lam[k + 1].as_slice(),
                );
                stationarity = worse(stationarity, amax(gx.as_slice()));
            }
        }
        let gx = lin.q[n] + lin.Cx[n].tr_mul(&pt.mu[n]) + lin.Ct.tr_mul(&pt.mu_t) - pt.lam[n];
        worse(stationarity, amax(gx.as_slice()))
    }
}

/// The larger of two residuals, NaN if either is (`f64::max` would drop a NaN).
pub(crate) fn worse(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Infinity norm, NaN if any entry is.
fn amax(v: &[f64]) -> f64 {
    // the maximum in one pass that vectorises, the NaN test in another
    let m = v.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    if v.iter().any(|x| x.is_nan()) {
        f64::NAN
    } else {
        m
    }
}

/// Violation of `lo <= g <= hi` and the complementarity residual of its multiplier (NaN if
/// `g` or `mu` is).
fn row_residual(g: f64, lo: f64, hi: f64, mu: f64) -> (f64, f64) {
    if g.is_nan() || mu.is_nan() {
        return (f64::NAN, f64::NAN);
    }
    let viol = (lo - g).max(g - hi).max(0.0);
    let comp = if mu > 0.0 {
        if hi.is_finite() {
            (mu * (hi - g)).abs()
        } else {
            mu
        }
    } else if mu < 0.0 {
        if lo.is_finite() {
            (mu * (g - lo)).abs()
        } else {
            -mu
        }
    } else {
        0.0
    };
    (viol, comp)
}
