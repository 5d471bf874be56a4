//! Polishing of the interior-point solution on its active set.
//!
//! With the active sides `G_A z = b_A` read off the interior-point solution (multiplier above
//! slack), the method of multipliers
//!
//! ```text
//! z+ = argmin f(z) + y'(G_A z - b_A) + rho/2 |G_A z - b_A|^2  s.t. the dynamics,
//! y+ = y + rho (G_A z+ - b_A)
//! ```
//!
//! converges in a few steps (the error shrinks by about `|H| / rho` per step, `|H|` the
//! reduced Hessian in the controls) and needs one Riccati factorisation of
//! `H + rho G_A'G_A` for all of them; where the violation shrinks by less than 10x in a step
//! (long horizons of unstable dynamics make `|H|` large), `rho` grows 100x and the
//! factorisation is redone. Neither linear independence of
//! the active constraints nor strict complementarity is needed. With no active side and every
//! multiplier below a hundredth of the tolerance, the interior-point point is kept with its
//! multipliers set to zero, without a factorisation.

use super::OcpQp;
use super::ipm::RiccatiSolver;
use super::lqr;
use super::stage::Stage;

/// Penalty relative to the largest Hessian diagonal entry.
const RHO: f64 = 1e5;
/// Method-of-multipliers steps at most.
const STEPS: usize = 10;
/// Largest penalty (relative to the largest Hessian diagonal entry) when the convergence is
/// slow.
const RHO_MAX: f64 = 1e9;

impl RiccatiSolver {
    /// Polishes the current iterate in place; restores it if the polished point fails the
    /// acceptance tests. Returns whether the polished point was kept.
    pub(super) fn polish(&mut self, qp: &OcpQp, x0_fixed: bool, ncomp: f64, scale: f64) -> bool {
        if ncomp == 0.0 {
            return false;
        }
        let hmax = self.hessian_scale(qp);
        let rho = RHO * hmax;
        let (mut lmax, mut dropped, mut active): (f64, f64, bool) = (0.0, 0.0, false);
        for s in &mut self.st {
            s.keep_iterate();
            let (kept, zeroed) = s.mark_active(rho);
            lmax = lmax.max(kept);
            dropped = dropped.max(zeroed);
            active |= s.act.iter().any(|&a| a != 0.0);
        }
        if !active && dropped <= 1e-2 * self.settings().tol * scale {
            // No active side, and the multipliers just set to zero are a hundredth of the
            // tolerance: the polished point, the minimiser on the dynamics alone, is the
            // interior point's to within its tolerance, and needs no factorisation (most QPs
            // of an MPC loop once its constraints are left behind).
            self.residuals(qp, x0_fixed, ncomp);
            return true;
        }
        self.build_hessians(qp, x0_fixed, false);
        let ok = lqr::factor(&mut self.st, x0_fixed).is_ok()
            && self.multipliers(
                qp,
                x0_fixed,
                ncomp,
                scale,
                rho,
                RHO_MAX * hmax,
                1e-14 * scale,
            )
            && self.accept(qp, x0_fixed, ncomp, scale, lmax);
        if !ok {
            for s in &mut self.st {
                s.restore_iterate();
            }
            self.residuals(qp, x0_fixed, ncomp);
        }
        ok
    }

    /// Solves the QP on the last solution's active set (the stages' `act`), from the loaded
    /// start, by the polishing steps; keeps the point and returns `true` if it passes the
    /// acceptance tests, else restores the start. Every side must still be finite where it was
    /// active.
    pub(super) fn guess(&mut self, qp: &OcpQp, x0_fixed: bool, ncomp: f64, scale: f64) -> bool {
        let finite = self.st.iter().all(|s| {
            s.act.iter().enumerate().all(|(i, &a)| {
                a == 0.0 || (a == -1.0 && s.mlo[i] != 0.0) || (a == 1.0 && s.mhi[i] != 0.0)
            })
        });
        if !finite || ncomp == 0.0 {
            return false;
        }
        let hmax = self.hessian_scale(qp);
        let rho = RHO * hmax;
        for s in &mut self.st {
            s.keep_iterate();
            for i in 0..s.act.len() {
                if s.act[i] >= 0.0 {
                    s.ll[i] = 0.0;
                }
                if s.act[i] <= 0.0 {
                    s.lh[i] = 0.0;
                }
                s.v[i] = weight(s.act[i], rho, s.w2[i]);
            }
        }
        self.build_hessians(qp, x0_fixed, false);
        let ok = lqr::factor(&mut self.st, x0_fixed).is_ok()
            // from the start's point the active sides are far from met: they are met to
            // rounding, as the interior point's iterates meet their bounds, not to the
            // polishing's `1e-14 scale`
            && self.multipliers(qp, x0_fixed, ncomp, scale, rho, RHO_MAX * hmax, 0.0)
            && {
                let lmax = self
                    .st
                    .iter()
                    .flat_map(|s| s.ll.iter().chain(&s.lh))
                    .fold(0.0, |m: f64, &l| m.max(l));
                self.accept(qp, x0_fixed, ncomp, scale, lmax) && self.strictly_inside()
            };
        if !ok {
            for s in &mut self.st {
                s.restore_iterate();
            }
        }
        ok
    }

    /// Whether every inactive side holds without tolerance (as the interior point's iterates
    /// do): a guessed active set whose point leaves a side by less than the acceptance tests'
    /// tolerance is the wrong one.
    fn strictly_inside(&self) -> bool {
        self.st.iter().all(|s| {
            (0..s.cv.len()).all(|i| {
                s.act[i] != 0.0
                    || ((s.mlo[i] == 0.0 || s.cv[i] >= s.lo[i])
                        && (s.mhi[i] == 0.0 || s.cv[i] <= s.hi[i]))
            })
        })
    }

    /// The largest Hessian diagonal entry, at least 1.
    fn hessian_scale(&self, qp: &OcpQp) -> f64 {
        let mut hmax: f64 = 1.0;
        for k in 0..self.st.len() {
            let (n, m) = (self.st[k].nx, self.st[k].nu);
            for i in 0..n {
                hmax = hmax.max(qp.Q[k][(i, i)].abs());
            }
            for i in 0..m {
                hmax = hmax.max(qp.R[k][(i, i)].abs());
            }
        }
        hmax
    }

    /// The method-of-multipliers steps, from the factorisation for the penalty `rho`; where the
    /// violation shrinks slowly `rho` grows (up to `rho_max`) and the Hessians are factored
    /// again. The steps end once the violation is at most `vtol` (or has stopped shrinking
    /// below the rounding level `1e-14 scale`) with the point stationary. Returns `false` if a
    /// factorisation fails.
    #[allow(clippy::too_many_arguments)]
    fn multipliers(
        &mut self,
        qp: &OcpQp,
        x0_fixed: bool,
        ncomp: f64,
        scale: f64,
        mut rho: f64,
        rho_max: f64,
        vtol: f64,
    ) -> bool {
        let mut last = f64::INFINITY;
        for _ in 0..STEPS {
            let (stat, _, _, _) = self.residuals(qp, x0_fixed, ncomp);
            let viol = self.max_violation();
            // slow progress: the reduced Hessian is large against rho; raise it (unless the
            // violation is at the rounding level)
            if viol > 0.1 * last && viol > 1e-14 * scale && rho < rho_max {
                rho *= 100.0;
                for s in &mut self.st {
                    for i in 0..s.v.len() {
                        s.v[i] = weight(s.act[i], rho, s.w2[i]);
                    }
                }
                self.build_hessians(qp, x0_fixed, false);
                if lqr::factor(&mut self.st, x0_fixed).is_err() {
                    return false;
                }
                self.residuals(qp, x0_fixed, ncomp);
            }
            let stalled = viol <= 1e-14 * scale && viol > 0.1 * last;
            last = viol;
            let mut viol: f64 = 0.0;
            for s in &mut self.st {
                viol = viol.max(s.multiplier_rhs(rho));
            }
            if (viol <= vtol || stalled) && stat <= 10.0 * self.settings().tol * scale {
                break;
            }
            lqr::solve(&mut self.st, x0_fixed);
            for s in &mut self.st {
                s.multiplier_step(rho);
            }
        }
        true
    }

    /// The largest violation of an active side.
    fn max_violation(&self) -> f64 {
        let mut viol: f64 = 0.0;
        for s in &self.st {
            for i in 0..s.v.len() {
                let c = active_violation(s.act[i], s.cv[i], s.lo[i], s.hi[i]);
                viol = viol.max(c.abs());
            }
        }
        viol
    }

    /// Whether the polished point is a solution: stationary, feasible, multipliers of the
    /// right sign. Leaves the residuals of the point in the stages.
    fn accept(&mut self, qp: &OcpQp, x0_fixed: bool, ncomp: f64, scale: f64, lmax: f64) -> bool {
        let (stat, _, _, _) = self.residuals(qp, x0_fixed, ncomp);
        let tol = self.settings().tol;
        // the penalty leaves rounding of about `rho * eps * |z|` in the stationarity
        if stat.is_nan() || stat > 10.0 * tol * scale {
            return false;
        }
        let sign_tol = 1e-9 * (1.0 + lmax);
        for s in &self.st {
            if s.rd.iter().any(|r| r.is_nan() || r.abs() > tol * scale) {
                return false;
            }
            for i in 0..s.cv.len() {
                let (c, lo, hi, ss) = (s.cv[i], s.lo[i], s.hi[i], s.ss[i]);
                let fl = 1e-9 * (1.0 + lo.abs());
                let fh = 1e-9 * (1.0 + hi.abs());
                if (s.mlo[i] != 0.0 && c + ss < lo - fl) || (s.mhi[i] != 0.0 && c - ss > hi + fh) {
                    return false;
                }
                if s.ll[i] < -sign_tol || s.lh[i] < -sign_tol {
                    return false;
                }
                if s.ms[i] != 0.0 && (s.ls[i] < -sign_tol || ss < -fl.min(fh)) {
                    return false;
                }
            }
        }
        true
    }
}

impl Stage {
    /// Reads the active sides off the interior-point iterate into `act` (`-1` lower, `1` upper,
    /// `-2`, `2` a penalty on the violated side of a soft entry, `0` inactive), keeps the
    /// multipliers of the active sides only, and sets the Hessian weights for the penalty
    /// `rho`. Returns the largest multiplier kept and the largest one set to zero.
    fn mark_active(&mut self, rho: f64) -> (f64, f64) {
        let s = self;
        let (mut lmax, mut zeroed): (f64, f64) = (0.0, 0.0);
        for i in 0..s.act.len() {
            let lo = s.mlo[i] != 0.0 && s.ll[i] > s.tl[i];
            let hi = s.mhi[i] != 0.0 && s.lh[i] > s.th[i];
            s.act[i] = match (lo, hi) {
                (true, true) if s.ll[i] >= s.lh[i] => -1.0,
                (true, true) | (false, true) => 1.0,
                (true, false) => -1.0,
                (false, false) => 0.0,
            };
            if s.ms[i] != 0.0 && s.act[i] != 0.0 && s.ss[i] > s.ls[i] {
                // a positive slack: the entry is a penalty on the violated side
                s.act[i] = if s.ll[i] >= s.lh[i] { -2.0 } else { 2.0 };
            }
            // both sides active (an equality, kept as two inequalities): the interior point
            // splits its multiplier `lh - ll` between them in no particular way
            if lo && hi {
                let y = s.lh[i] - s.ll[i];
                s.ll[i] = (-y).max(0.0);
                s.lh[i] = y.max(0.0);
            }
            if s.act[i] >= 0.0 {
                zeroed = zeroed.max(s.ll[i]);
                s.ll[i] = 0.0;
            }
            if s.act[i] <= 0.0 {
                zeroed = zeroed.max(s.lh[i]);
                s.lh[i] = 0.0;
            }
            if s.ms[i] != 0.0 {
                s.soft_sync(i, s.cv[i]);
            }
            lmax = lmax.max(s.ll[i]).max(s.lh[i]);
            s.v[i] = weight(s.act[i], rho, s.w2[i]);
        }
        (lmax, zeroed)
    }

    /// The right-hand side of a method-of-multipliers step: `rho` times the active sides'
    /// violations, added to the stationarity residuals. Returns the largest violation.
    fn multiplier_rhs(&mut self, rho: f64) -> f64 {
        let s = self;
        let mut viol: f64 = 0.0;
        for i in 0..s.v.len() {
            let c = active_violation(s.act[i], s.cv[i], s.lo[i], s.hi[i]);
            viol = viol.max(c.abs());
            s.v[i] = rho * c;
        }
        s.gu.copy_from_slice(&s.rsu);
        s.gx.copy_from_slice(&s.rsx);
        s.add_gt();
        viol
    }

    /// Takes the step of the last Riccati solve and updates the active sides' multipliers by
    /// `rho` times their new violations.
    fn multiplier_step(&mut self, rho: f64) {
        let s = self;
        for (z, d) in s.u.iter_mut().zip(&s.du) {
            *z += d;
        }
        for (z, d) in s.x.iter_mut().zip(&s.dx) {
            *z += d;
        }
        for (z, d) in s.pi.iter_mut().zip(&s.dpi) {
            *z += d;
        }
        let mut cv = std::mem::take(&mut s.v);
        s.constraint_values(&s.u, &s.x, &mut cv);
        s.v = cv;
        for i in 0..s.v.len() {
            let c = active_violation(s.act[i], s.v[i], s.lo[i], s.hi[i]);
            if s.act[i] < 0.0 {
                s.ll[i] -= rho * c;
            } else if s.act[i] > 0.0 {
                s.lh[i] += rho * c;
            }
            if s.ms[i] != 0.0 {
                s.soft_sync(i, s.v[i]);
            }
        }
    }
}

/// `G_i z - b_i` of an active side (0 for an inactive one or a penalty).
fn active_violation(act: f64, c: f64, lo: f64, hi: f64) -> f64 {
    if act == -1.0 {
        c - lo
    } else if act == 1.0 {
        c - hi
    } else {
        0.0
    }
}

/// The Hessian weight of an entry: `rho` on an active side, `l2` on a penalty.
fn weight(act: f64, rho: f64, l2: f64) -> f64 {
    if act.abs() == 2.0 {
        l2
    } else {
        rho * act.abs()
    }
}
