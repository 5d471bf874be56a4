//! The filter line search of IPOPT (Wächter and Biegler 2006): backtracking from the largest
//! step that keeps the slacks inside their bounds (fraction to the boundary), accepting a trial
//! point that decreases the barrier objective enough (Armijo, when the step is a descent step
//! for it and the iterate nearly feasible) or else the constraint violation or the barrier
//! objective against the current point and the filter of past points; second-order
//! corrections when the first trial increases the violation; a tiny-step exit; and a "soft
//! restoration" step that accepts a point reducing the primal-dual error.

use super::InteriorPoint;
use super::iterate::{Iterate, Row};
use crate::problem::Problem;
use nalgebra::SVector;

// IPOPT's line-search constants.
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const ETA_PHI: f64 = 1e-8;
const DELTA: f64 = 1.0;
const S_PHI: f64 = 2.3;
const S_THETA: f64 = 1.1;
const THETA_MIN_FACT: f64 = 1e-4;
const THETA_MAX_FACT: f64 = 1e4;
const ALPHA_MIN_FRAC: f64 = 0.05;
const MAX_SOC: usize = 4;
const KAPPA_SOC: f64 = 0.99;
const OBJ_MAX_INCR: f64 = 5.0;
const FILTER_RESET_TRIGGER: usize = 5;
const SOFT_RESTO_FACTOR: f64 = 1.0 - 1e-4;
const MAX_SOFT_RESTO: usize = 10;
const TINY_STEP_TOL: f64 = 10.0 * f64::EPSILON;
const TINY_STEP_Y_TOL: f64 = 1e-2;
const KAPPA_SIGMA: f64 = 1e10;

/// `a <= b` up to rounding relative to `reference`.
fn le(a: f64, b: f64, reference: f64) -> bool {
    a - b <= 10.0 * f64::EPSILON * reference.abs().max(1.0)
}

/// The filter: pairs `(phi, theta)` a trial point must not be dominated by.
pub(super) struct Filter {
    entries: Vec<(f64, f64)>,
}

impl Filter {
    pub fn new(cap: usize) -> Self {
        Self {
            entries: Vec::with_capacity(cap),
        }
    }

    pub fn clear(&mut self) {
        self.entries.clear();
    }

    pub fn acceptable(&self, phi: f64, theta: f64) -> bool {
        self.entries
            .iter()
            .all(|&(p, t)| le(phi, p, p) || le(theta, t, t))
    }

    /// Adds `(phi, theta)`, dropping the entries it dominates (so that the filter never
    /// outgrows its memory).
    fn add(&mut self, phi: f64, theta: f64) {
        self.entries.retain(|&(p, t)| !(phi <= p && theta <= t));
        if self.entries.len() == self.entries.capacity() {
            self.entries.remove(0);
        }
        self.entries.push((phi, theta));
    }
}

/// What the line search did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Outcome {
    /// A trial point was accepted (it is in `trial`, duals included).
    Accepted,
    /// The step was tiny: taken, and the barrier parameter may go down.
    Tiny,
    /// No acceptable point: the iterate is where the method stops.
    Failed,
}

/// The line search's state across iterations.
pub(super) struct LineSearch {
    pub filter: Filter,
    theta_min: f64,
    theta_max: f64,
    reject_count: usize,
    last_by_filter: bool,
    tiny_last: bool,
    in_soft_resto: bool,
    soft_resto_count: usize,
    /// The reference values of the current iterate.
    theta: f64,
    phi: f64,
    grad_phi_d: f64,
}

impl LineSearch {
    pub fn new(cap: usize) -> Self {
        Self {
            filter: Filter::new(cap),
            theta_min: -1.0,
            theta_max: -1.0,
            reject_count: 0,
            last_by_filter: false,
            tiny_last: false,
            in_soft_resto: false,
            soft_resto_count: 0,
            theta: 0.0,
            phi: 0.0,
            grad_phi_d: 0.0,
        }
    }

    /// Forgets everything (a new solve).
    pub fn reset(&mut self) {
        self.theta_min = -1.0;
        self.theta_max = -1.0;
        self.tiny_last = false;
        self.in_soft_resto = false;
        self.soft_resto_count = 0;
        self.reset_filter();
    }

    /// A new barrier parameter: a new filter.
    pub fn reset_filter(&mut self) {
        self.filter.clear();
        self.reject_count = 0;
        self.last_by_filter = false;
    }

    fn is_f_type(&mut self, alpha: f64) -> bool {
        if self.theta == 0.0 && self.grad_phi_d > 0.0 && self.grad_phi_d < 100.0 * f64::EPSILON {
            self.grad_phi_d = -f64::EPSILON;
        }
        self.grad_phi_d < 0.0
            && alpha * (-self.grad_phi_d).powf(S_PHI) > DELTA * self.theta.powf(S_THETA)
    }

    fn armijo(&self, phi_trial: f64, alpha: f64) -> bool {
        le(
            phi_trial - self.phi,
            ETA_PHI * alpha * self.grad_phi_d,
            self.phi,
        )
    }

    fn acceptable_to_current(&self, phi_trial: f64, theta_trial: f64) -> bool {
        if phi_trial > self.phi {
            let base = if self.phi.abs() > 10.0 {
                self.phi.abs().log10()
            } else {
                1.0
            };
            if (phi_trial - self.phi).log10() > OBJ_MAX_INCR + base {
                return false;
            }
        }
        le(theta_trial, (1.0 - GAMMA_THETA) * self.theta, self.theta)
            || le(phi_trial - self.phi, -GAMMA_PHI * self.theta, self.phi)
    }

    /// Whether a trial point with `(phi, theta)` is accepted for the step `alpha`.
    fn accept(&mut self, phi: f64, theta: f64, alpha: f64) -> bool {
        if self.theta_max < 0.0 {
            self.theta_max = THETA_MAX_FACT * self.theta.max(1.0);
        }
        if self.theta_min < 0.0 {
            self.theta_min = THETA_MIN_FACT * self.theta.max(1.0);
        }
        if theta > self.theta_max || !phi.is_finite() {
            return false;
        }
        let ok = if alpha > 0.0 && self.is_f_type(alpha) && self.theta < self.theta_min {
            self.armijo(phi, alpha)
        } else {
            self.acceptable_to_current(phi, theta)
        };
        if !ok {
            return false;
        }
        if !self.filter.acceptable(phi, theta) {
            self.last_by_filter = true;
            return false;
        }
        if self.last_by_filter {
            self.reject_count += 1;
            if self.reject_count >= FILTER_RESET_TRIGGER {
                self.filter.clear();
                self.reject_count = 0;
            }
        } else {
            self.reject_count = 0;
        }
        self.last_by_filter = false;
        true
    }

    fn augment(&mut self) {
        self.filter.add(
            self.phi - GAMMA_PHI * self.theta,
            (1.0 - GAMMA_THETA) * self.theta,
        );
    }

    fn alpha_min(&self) -> f64 {
        let mut a = GAMMA_THETA;
        if self.grad_phi_d < 0.0 && self.theta > 0.0 {
            a = a.min(GAMMA_PHI * self.theta / -self.grad_phi_d);
            if self.theta <= self.theta_min {
                a = a.min(DELTA * self.theta.powf(S_THETA) / (-self.grad_phi_d).powf(S_PHI));
            }
        }
        ALPHA_MIN_FRAC * a
    }
}

impl<const NX: usize, const NU: usize, const NC: usize, const NT: usize>
    InteriorPoint<NX, NU, NC, NT>
{
    /// The largest step in `[0, 1]` that keeps every slack (and elastic variable) a fraction
    /// `tau` of its distance inside its bounds.
    pub(super) fn max_step_primal(&self, tau: f64) -> f64 {
        let (rv, dr) = (&self.cur.rows, &self.dir.rows);
        let mut a = 1.0_f64;
        let mut to = |gap: f64, d: f64| {
            if d < 0.0 {
                a = a.min(-tau * gap / d);
            }
        };
        for j in 0..self.m {
            let row = self.class[j];
            if let Row::Ineq { lo, hi } = row {
                if lo {
                    to(rv.s[j] - self.lo[j], dr.s[j]);
                }
                if hi {
                    to(self.hi[j] - rv.s[j], -dr.s[j]);
                }
            }
            if self.elastic(j) {
                to(rv.p[j], dr.p[j]);
                to(rv.n[j], dr.n[j]);
            }
        }
        a
    }

    /// The largest step in `[0, 1]` that keeps every bound multiplier a fraction `tau` of
    /// its value above 0.
    pub(super) fn max_step_dual(&self, tau: f64) -> f64 {
        let (rv, dr) = (&self.cur.rows, &self.dir.rows);
        let mut a = 1.0_f64;
        let mut to = |z: f64, d: f64| {
            if d < 0.0 {
                a = a.min(-tau * z / d);
            }
        };
        for j in 0..self.m {
            let row = self.class[j];
            if let Row::Ineq { lo, hi } = row {
                if lo {
                    to(rv.zl[j], dr.zl[j]);
                }
                if hi {
                    to(rv.zu[j], dr.zu[j]);
                }
            }
            if self.elastic(j) {
                to(rv.zp[j], dr.zp[j]);
                to(rv.zn[j], dr.zn[j]);
            }
        }
        a
    }

    /// The directional derivative of the barrier objective along the primal step.
    fn grad_phi_d(&self, mu: f64) -> f64 {
        let (d, dir) = (&self.d, &self.dir);
        let mut g = 0.0;
        for k in 0..=self.n {
            g += d.q[k].dot(&dir.dx[k]);
            if k < self.n {
                g += d.r[k].dot(&dir.du[k]);
            }
        }
        let (rv, dr) = (&self.cur.rows, &dir.rows);
        for j in 0..self.m {
            let row = self.class[j];
            if let Row::Ineq { lo: l, hi: h } = row {
                let s = rv.s[j];
                let mut gs = self.resto().map_or(0.0, |r| r.slack_gradient(j, s));
                if l {
                    gs -= mu / (s - self.lo[j]);
                    if !h {
                        gs += super::eval::KAPPA_D * mu;
                    }
                }
                if h {
                    gs += mu / (self.hi[j] - s);
                    if !l {
                        gs -= super::eval::KAPPA_D * mu;
                    }
                }
                g += gs * dr.s[j];
            }
            if self.elastic(j) {
                let (c1, c2) = self.elastic_price(j);
                let (p, n) = (rv.p[j], rv.n[j]);
                g += (c1 + c2 * p - mu / p) * dr.p[j] + (c1 + c2 * n - mu / n) * dr.n[j];
            }
        }
        g
    }

    /// The primal trial point `cur + alpha dir` with its values, and its barrier objective and
    /// violation; `None` if they are not finite.
    pub(super) fn trial_point<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        alpha: f64,
        mu: f64,
    ) -> Option<(f64, f64)>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let n = self.n;
        let (cur, dir, trial) = (&self.cur, &self.dir, &mut self.trial);
        for k in 0..=n {
            trial.x[k] = cur.x[k] + alpha * dir.dx[k];
            if k < n {
                trial.u[k] = cur.u[k] + alpha * dir.du[k];
            }
        }
        let (rv, dr, tr) = (&cur.rows, &dir.rows, &mut trial.rows);
        for j in 0..self.m {
            tr.s[j] = rv.s[j] + alpha * dr.s[j];
            tr.p[j] = rv.p[j] + alpha * dr.p[j];
            tr.n[j] = rv.n[j] + alpha * dr.n[j];
        }
        let mut trial = std::mem::replace(&mut self.trial, Iterate::empty());
        let ok = self.values::<P, NP>(&mut trial, p);
        self.trial = trial;
        if !ok {
            return None;
        }
        let theta = self.theta(&self.trial, false);
        let phi = self.trial.f + self.barrier(&self.trial, mu);
        (phi.is_finite() && theta.is_finite()).then_some((phi, theta))
    }

    /// The step of the duals with `alpha_primal` (equality multipliers) and `alpha_dual`
    /// (bound multipliers), the bound multipliers kept within `kappa_sigma` of `mu / s`.
    pub(super) fn dual_step(&mut self, alpha_primal: f64, alpha_dual: f64, mu: f64) {
        let n = self.n;
        let (cur, dir, trial) = (&self.cur, &self.dir, &mut self.trial);
        for k in 0..=n {
            trial.lam[k] = cur.lam[k] + alpha_primal * dir.dlam[k];
        }
        let (rv, dr, tr) = (&cur.rows, &dir.rows, &mut trial.rows);
        let clamp = |z: f64, gap: f64| {
            let v = mu / gap;
            z.max(v / KAPPA_SIGMA).min(KAPPA_SIGMA * v)
        };
        for j in 0..self.m {
            let row = self.class[j];
            tr.y[j] = rv.y[j] + alpha_primal * dr.y[j];
            tr.zl[j] = rv.zl[j] + alpha_dual * dr.zl[j];
            tr.zu[j] = rv.zu[j] + alpha_dual * dr.zu[j];
            tr.zp[j] = rv.zp[j] + alpha_dual * dr.zp[j];
            tr.zn[j] = rv.zn[j] + alpha_dual * dr.zn[j];
            if let Row::Ineq { lo, hi } = row {
                if lo {
                    tr.zl[j] = clamp(tr.zl[j], tr.s[j] - self.lo[j]);
                }
                if hi {
                    tr.zu[j] = clamp(tr.zu[j], self.hi[j] - tr.s[j]);
                }
            }
            if row != Row::Off && (self.soft[j] || self.in_resto) {
                tr.zp[j] = clamp(tr.zp[j], tr.p[j]);
                tr.zn[j] = clamp(tr.zn[j], tr.n[j]);
            }
        }
    }

    /// Whether the step is negligible relative to the iterate while it is nearly feasible.
    fn tiny_step(&self) -> bool {
        let (it, dir) = (&self.cur, &self.dir);
        let small = |v: f64, d: f64| d.abs() / (v.abs() + 1.0) <= TINY_STEP_TOL;
        for k in 0..=self.n {
            if !(0..NX).all(|i| small(it.x[k][i], dir.dx[k][i])) {
                return false;
            }
            if k < self.n && !(0..NU).all(|i| small(it.u[k][i], dir.du[k][i])) {
                return false;
            }
        }
        if !(0..self.m).all(|j| small(it.rows.s[j], dir.rows.s[j])) {
            return false;
        }
        self.theta(it, false) <= 1e-4
    }

    /// The line search from the current iterate along `dir` for `mu`; on success the new
    /// point, duals included, is in `trial`. `alpha` is the primal step taken.
    pub(super) fn line_search<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        mu: f64,
    ) -> (Outcome, f64)
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let tau = (1.0 - mu).max(0.99);
        let theta = self.theta(&self.cur, false);
        let phi = self.cur.f + self.barrier(&self.cur, mu);
        let gd = self.grad_phi_d(mu);
        {
            let ls = &mut self.search;
            ls.theta = theta;
            ls.phi = phi;
            ls.grad_phi_d = gd;
        }
        let alpha_max = self.max_step_primal(tau);
        let alpha_dual = self.max_step_dual(tau);
        if self.tiny_step() {
            let ok = self.trial_point::<P, NP>(p, alpha_max, mu).is_some();
            if ok {
                let dy = self.dir.rows.y.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                let tiny_flag = self.search.tiny_last;
                self.search.tiny_last = dy >= TINY_STEP_Y_TOL;
                self.dual_step(alpha_max, alpha_dual, mu);
                return (
                    if tiny_flag {
                        Outcome::Tiny
                    } else {
                        Outcome::Accepted
                    },
                    alpha_max,
                );
            }
        }
        self.search.tiny_last = false;
        if self.search.in_soft_resto {
            self.search.soft_resto_count += 1;
            if self.search.soft_resto_count <= MAX_SOFT_RESTO
                && let Some(original) = self.soft_restoration::<P, NP>(p, mu, tau)
            {
                if original {
                    self.search.in_soft_resto = false;
                    self.search.soft_resto_count = 0;
                }
                return (Outcome::Accepted, alpha_max.min(alpha_dual));
            }
            return (Outcome::Failed, 0.0);
        }
        let alpha_min = self.search.alpha_min();
        let mut alpha = alpha_max;
        let mut first = true;
        let mut accepted = None;
        while alpha > alpha_min || first {
            if let Some((phi_t, theta_t)) = self.trial_point::<P, NP>(p, alpha, mu) {
                if self.search.accept(phi_t, theta_t, alpha) {
                    accepted = Some((alpha, alpha, phi_t));
                    break;
                }
                if first
                    && theta <= theta_t
                    && let Some((a, phi_soc)) =
                        self.second_order_correction::<P, NP>(p, mu, tau, alpha, theta_t)
                {
                    accepted = Some((a, alpha, phi_soc));
                    break;
                }
            }
            first = false;
            alpha *= 0.5;
        }
        if let Some((alpha, alpha_test, phi_t)) = accepted {
            // A step that was not an Armijo step of a descent direction adds to the filter.
            if !(self.search.is_f_type(alpha_test) && self.search.armijo(phi_t, alpha_test)) {
                self.search.augment();
            }
            self.dual_step(alpha, alpha_dual, mu);
            return (Outcome::Accepted, alpha);
        }
        // No acceptable point along the step: the filter takes the current point, and the
        // soft restoration step is tried (not inside the restoration phase itself).
        self.search.augment();
        if self.in_resto {
            return (Outcome::Failed, 0.0);
        }
        match self.soft_restoration::<P, NP>(p, mu, tau) {
            Some(original) => {
                if !original {
                    self.search.in_soft_resto = true;
                }
                (Outcome::Accepted, alpha_max.min(alpha_dual))
            }
            None => (Outcome::Failed, 0.0),
        }
    }

    /// Up to four second-order corrections of the first trial step; on success `trial` holds
    /// the point, and the step and the point's barrier objective are returned (the direction
    /// is then the corrected one).
    fn second_order_correction<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        mu: f64,
        tau: f64,
        alpha: f64,
        theta_trial: f64,
    ) -> Option<(f64, f64)>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        // The residual of the correction accumulates alpha * c(trial) on c(current).
        self.current_residuals();
        self.dir_saved.assign(&self.dir);
        let mut alpha_soc = alpha;
        let mut theta_t = theta_trial;
        let mut theta_old = 0.0;
        let mut count = 0;
        while count < MAX_SOC && (count == 0 || theta_t < KAPPA_SOC * theta_old) {
            theta_old = theta_t;
            self.accumulate_residuals(alpha_soc);
            if !self.correction(mu) {
                break;
            }
            alpha_soc = self.max_step_primal(tau);
            let Some((phi_t, th)) = self.trial_point::<P, NP>(p, alpha_soc, mu) else {
                break;
            };
            if self.search.accept(phi_t, th, alpha) {
                return Some((alpha_soc, phi_t));
            }
            theta_t = th;
            count += 1;
        }
        // The corrections failed: back to the plain direction for the backtracking.
        std::mem::swap(&mut self.dir, &mut self.dir_saved);
        None
    }

    /// `res += alpha * residuals(trial)`.
    fn accumulate_residuals(&mut self, alpha: f64) {
        for k in 0..self.n {
            self.res.c[k] += alpha * self.trial.c[k];
        }
        self.res.x0 += alpha * self.x0_gap(&self.trial);
        for j in 0..self.m {
            self.res.r[j] += alpha * self.row_resid(&self.trial, j, false);
        }
    }

    /// The soft restoration step: the whole step with the smaller of the two step lengths,
    /// taken if it is acceptable (then `Some(true)`) or reduces the primal-dual error of the
    /// barrier problem (`Some(false)`).
    fn soft_restoration<P, const NP: usize>(
        &mut self,
        p: &[SVector<f64, NP>],
        mu: f64,
        tau: f64,
    ) -> Option<bool>
    where
        P: Problem<NX, NU, NP, NC, NT>,
    {
        let alpha = self.max_step_primal(tau).min(self.max_step_dual(tau));
        let (phi_t, theta_t) = self.trial_point::<P, NP>(p, alpha, mu)?;
        self.dual_step(alpha, alpha, mu);
        if self.search.accept(phi_t, theta_t, 0.0) {
            return Some(true);
        }
        let before = self.error(mu).pd;
        // The trial point's primal-dual error needs its derivatives.
        self.swap_trial();
        let after = self
            .derivatives::<P, NP>(p)
            .ok()
            .map(|()| self.error(mu).pd);
        self.swap_trial();
        let after = after?;
        (after <= SOFT_RESTO_FACTOR * before).then_some(false)
    }
}
