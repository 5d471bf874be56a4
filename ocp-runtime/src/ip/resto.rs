//! The feasibility restoration phase (IPOPT's, in FATROP's form on the OCP structure): when
//! the line search finds no acceptable point, the interior point minimises the rows'
//! violation instead,
//!
//! ```text
//! minimise   rho sum (p + n) + zeta/2 |D (z - z_R)|^2
//! subject to the dynamics, g - s + p - n = 0 (inequality rows), g - lo + p - n = 0 (equalities),
//!            lo <= s <= hi, p, n >= 0
//! ```
//!
//! from the point `z_R` where it started (`D = diag(1 / max(1, |z_R|))`, `zeta = sqrt(mu)`),
//! with the same iterations, until the problem's own violation is down to a fraction of what it
//! was and the point is acceptable to the problem's filter. The dynamics stay exact (every
//! multiple-shooting defect is then closed by the Newton steps as before). A restoration that
//! converges while the violation stays is a stationary point of the violation: the certificate
//! of local infeasibility.
#![allow(non_snake_case)]

use super::Derivs;
use super::iterate::{Iterate, Row};
use nalgebra::{SMatrix, SVector};

/// The penalty of the elastic variables.
pub(super) const RHO: f64 = 1000.0;
/// The restoration ends when the problem's violation is below this fraction of its start.
pub(super) const KAPPA_RESTO: f64 = 0.9;

/// The restoration phase's data: its reference point and weights.
pub(super) struct Resto<const NX: usize, const NU: usize> {
    pub rho: f64,
    pub zeta: f64,
    xr: Vec<SVector<f64, NX>>,
    ur: Vec<SVector<f64, NU>>,
    sr: Vec<f64>,
    dx2: Vec<SVector<f64, NX>>,
    du2: Vec<SVector<f64, NU>>,
    pub ds2: Vec<f64>,
    /// The problem's violation (l1) where the phase started.
    pub theta0: f64,
    /// The problem's barrier parameter when the phase started.
    pub mu_orig: f64,
}

fn weight(v: f64) -> f64 {
    let w = 1.0 / v.abs().max(1.0);
    w * w
}

impl<const NX: usize, const NU: usize> Resto<NX, NU> {
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            rho: RHO,
            zeta: 0.0,
            xr: vec![SVector::zeros(); n + 1],
            ur: vec![SVector::zeros(); n],
            sr: vec![0.0; m],
            dx2: vec![SVector::zeros(); n + 1],
            du2: vec![SVector::zeros(); n],
            ds2: vec![0.0; m],
            theta0: 0.0,
            mu_orig: 0.0,
        }
    }

    /// Takes `it` as the reference point, with the barrier parameter `mu`.
    pub fn start(&mut self, it: &Iterate<NX, NU>, class: &[Row], mu: f64, free0: &[bool; NX]) {
        self.zeta = mu.sqrt();
        self.xr.copy_from_slice(&it.x);
        self.ur.copy_from_slice(&it.u);
        self.sr.copy_from_slice(&it.rows.s);
        for (k, (d, x)) in self.dx2.iter_mut().zip(&it.x).enumerate() {
            *d = x.map(weight);
            if k == 0 {
                for i in (0..NX).filter(|&i| !free0[i]) {
                    d[i] = 0.0;
                }
            }
        }
        for (d, u) in self.du2.iter_mut().zip(&it.u) {
            *d = u.map(weight);
        }
        for (j, d) in self.ds2.iter_mut().enumerate() {
            *d = match class[j] {
                Row::Ineq { .. } => weight(it.rows.s[j]),
                _ => 0.0,
            };
        }
    }

    /// The restoration objective at `it`, without the soft rows' price (which the caller adds).
    pub fn objective(&self, it: &Iterate<NX, NU>, class: &[Row], soft: &[bool]) -> f64 {
        let mut f = 0.0;
        let mut prox = 0.0;
        for (j, row) in class.iter().enumerate() {
            if *row != Row::Off && !soft[j] {
                f += self.rho * (it.rows.p[j] + it.rows.n[j]);
            }
            let e = it.rows.s[j] - self.sr[j];
            prox += self.ds2[j] * e * e;
        }
        for k in 0..it.x.len() {
            let e = it.x[k] - self.xr[k];
            prox += self.dx2[k].dot(&e.component_mul(&e));
            if k < it.u.len() {
                let e = it.u[k] - self.ur[k];
                prox += self.du2[k].dot(&e.component_mul(&e));
            }
        }
        f + 0.5 * self.zeta * prox
    }

    /// The gradient of the restoration objective in `x`, `u` (into `d.q`, `d.r`) and its
    /// Hessian added to the constraints' curvature in `d.Q`, `d.R`.
    pub fn gradient_and_hessian<const NC: usize, const NT: usize>(
        &self,
        it: &Iterate<NX, NU>,
        d: &mut Derivs<NX, NU, NC, NT>,
    ) {
        for k in 0..it.x.len() {
            d.q[k] = self.zeta * self.dx2[k].component_mul(&(it.x[k] - self.xr[k]));
            d.Q[k] += SMatrix::from_diagonal(&(self.zeta * self.dx2[k]));
            if k < it.u.len() {
                d.r[k] = self.zeta * self.du2[k].component_mul(&(it.u[k] - self.ur[k]));
                d.R[k] += SMatrix::from_diagonal(&(self.zeta * self.du2[k]));
            }
        }
    }

    /// Takes the proximal weight `zeta = sqrt(mu)` for a new barrier parameter, as IPOPT
    /// does, updating the objective and derivatives of `it` held in `d`.
    pub fn set_mu<const NC: usize, const NT: usize>(
        &mut self,
        mu: f64,
        it: &mut Iterate<NX, NU>,
        (class, soft, soft_penalty): (&[Row], &[bool], f64),
        d: &mut Derivs<NX, NU, NC, NT>,
    ) {
        let old = self.zeta;
        self.zeta = mu.sqrt();
        let dz = self.zeta - old;
        for k in 0..it.x.len() {
            d.q[k] += dz * self.dx2[k].component_mul(&(it.x[k] - self.xr[k]));
            d.Q[k] += SMatrix::from_diagonal(&(dz * self.dx2[k]));
            if k < it.u.len() {
                d.r[k] += dz * self.du2[k].component_mul(&(it.u[k] - self.ur[k]));
                d.R[k] += SMatrix::from_diagonal(&(dz * self.du2[k]));
            }
        }
        it.f = self.objective(it, class, soft) + soft_penalty;
    }

    /// The gradient of the restoration objective in the slack of row `j`.
    #[inline]
    pub fn slack_gradient(&self, j: usize, s: f64) -> f64 {
        self.zeta * self.ds2[j] * (s - self.sr[j])
    }
}

/// IPOPT's start of the elastic pair of a row with residual `c` (of `... + p - n = 0`): the
/// minimiser of `rho (p + n) - mu (ln p + ln n)` with `p - n = -c`.
pub(super) fn elastic_start(c: f64, rho: f64, mu: f64) -> (f64, f64) {
    let a = -c;
    let b = (mu - rho * a) / (2.0 * rho);
    let n = b + (b * b + mu * a / (2.0 * rho)).sqrt();
    (a + n, n)
}
