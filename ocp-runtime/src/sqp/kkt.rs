//! The KKT residual of the current point with its multipliers: stationarity, primal
//! feasibility and complementarity, each an infinity norm. A soft row is feasible by
//! definition (its slack is its violation); its multiplier must lie within `l1 + l2 s`, and be
//! that bound where the slack is positive.

use super::soft::soft_complementarity;
use super::{Kkt, Solver};
use crate::problem::Problem;

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Solver<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// The KKT residual at the current linearisation; leaves the dynamics multipliers of the
    /// backward recursion in `lam`.
    pub(super) fn kkt_residual(&mut self) -> Kkt {
        let n = P::N;
        let lin = &self.lin;
        let pt = &self.pt;
        let mut kkt = Kkt::default();
        // Dynamics multipliers by the backward recursion that makes the state rows stationary.
        let mut lam = lin.q[n] + lin.Cx[n].tr_mul(&pt.mu[n]) + lin.Ct.tr_mul(&pt.mu_t);
        for k in (0..n).rev() {
            let gu = lin.r[k] + lin.B[k].tr_mul(&lam) + lin.Cu[k].tr_mul(&pt.mu[k]);
            kkt.stationarity = worse(kkt.stationarity, amax(gu.as_slice()));
            self.lam[k + 1] = lam;
            lam = lin.q[k] + lin.A[k].tr_mul(&lam) + lin.Cx[k].tr_mul(&pt.mu[k]);
        }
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
    v.iter().fold(0.0, |m, x| worse(m, x.abs()))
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
