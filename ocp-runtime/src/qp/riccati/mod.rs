//! The structured backend: the stage-wise QP ([`OcpQp`]) and the Riccati interior point
//! ([`RiccatiSolver`], whose docs describe the method).
#![allow(non_snake_case)]

mod convert;
mod ipm;
pub(crate) mod kernels;
mod lqr;
mod partial;
mod polish;
mod setup;
mod soft;
#[cfg(test)]
mod soft_tests;
mod stage;
#[cfg(test)]
mod tests;

pub use self::convert::Condenser;
pub use self::ipm::{RiccatiSettings, RiccatiSolver};
pub use self::partial::PartialCondensingSolver;

use super::{QpError, check_len};
use nalgebra::{DMatrix, DVector};

/// The rule of [`QpBackend::Auto`](crate::QpBackend::Auto): whether the Riccati interior point
/// is expected to be faster than condensing plus the dense active-set solver for a horizon of
/// `n` stages, `nx` states, `nu` controls and `rows` general QP rows in all:
///
/// ```text
/// Riccati  iff  N NU >= 3.3 (3 NX + 5 NU)  and  rows <= N + 1   (about one row per stage)
/// ```
///
/// Per interior-point iteration the Riccati recursion costs about `N (3 NX^3 + 5 NX^2 NU)`
/// flops; condensing costs about `2 N^2 NX^2 NU` once. The ratio of the two, times the about
/// 11 iterations, crosses 1 at `N NU = kappa (3 NX + 5 NU)`, and `kappa = 3.3` is fitted to the
/// crossovers measured on cold chain and quadrotor QPs. Many rows favour the dense backend,
/// which screens distant rows out and warm-starts its active set (the paper's centralized
/// problem, 450 rows, is ten times faster with it): hence the bound on the rows. The
/// measurements are in the repository's
/// [`docs/performance.md`](../docs/performance.md#hard-problems-qpprefers_riccati).
pub fn prefers_riccati(n: usize, nx: usize, nu: usize, rows: usize) -> bool {
    let (nf, nxf, nuf) = (n as f64, nx as f64, nu as f64);
    nu > 0 && rows <= n + 1 && nf * nuf >= 3.3 * (3.0 * nxf + 5.0 * nuf)
}

/// The rule of [`QpBackend::Auto`](crate::QpBackend::Auto) for a problem with soft rows
/// (arguments as [`prefers_riccati`], `rows` counting each soft row once):
///
/// ```text
/// Riccati  iff  N NU >= 0.5 (3 NX + 5 NU)  and  rows <= 1.8 N NX
/// ```
///
/// Soft rows cost the dense backend more than hard ones: each kept row brings its slack as a
/// column of the dense QP (which then forms its Hessian instead of reusing the condensing's
/// factor), while the Riccati backend condenses blocks of stages ([`riccati_block`]) and
/// starts each QP from the last one's multipliers, so it is the faster from short horizons on
/// (`kappa = 0.5`: on the chain of masses with acados' soft wall it is faster at `N = 20`,
/// the shortest horizon measured, for 21 and 33 states). Many rows per state and stage still
/// favour the dense backend (screening, warm-started active set): the row bound, 1.8 per state
/// and stage, lies between the paper's centralized soft problem (1.67, where `Riccati` is
/// faster) and its robot's (2.0, about as fast with either). The measurements are in
/// the repository's
/// [`docs/performance.md`](../docs/performance.md#soft-problems-qpprefers_riccati_soft).
pub fn prefers_riccati_soft(n: usize, nx: usize, nu: usize, rows: usize) -> bool {
    let (nf, nxf, nuf) = (n as f64, nx as f64, nu as f64);
    nu > 0 && 5 * rows <= 9 * n * nx && nf * nuf >= 0.5 * (3.0 * nxf + 5.0 * nuf)
}

/// The block size of [`PartialCondensingSolver`] that the structured backend takes by default
/// ([`SqpOptions::qp_block`](crate::SqpOptions::qp_block)` = 0`) for stages of `nx` states and
/// `nu` controls:
///
/// ```text
/// block = clamp(round(NX / NU), 1, 8)
/// ```
///
/// so that a block has about as many controls as states. The factorisation of a block costs
/// about `3 NX^3 + 5 b NX^2 NU + 2 b^2 NX NU^2` against `b (3 NX^3 + 5 NX^2 NU)` for its stages
/// uncondensed: the cubic term in the states is paid once per block instead of once per
/// stage, while the terms in the block's controls grow, and condensing itself and the rows
/// that become dense over the block add about as much again once `b NU` passes `NX`. Longer
/// blocks of unstable dynamics also condition the condensed QP worse (the quadrotor of the
/// benches, `NX = 12, NU = 4`, needs the uncondensed fallback from `b = 4` on in the last
/// interior-point iterations when the QP is asked for `1e-10`, the SQP for `1e-8`). Measured
/// per real-time iteration in the repository's
/// [`docs/performance.md`](../docs/performance.md#partial-condensing).
pub fn riccati_block(nx: usize, nu: usize) -> usize {
    if nu == 0 {
        return 1;
    }
    ((nx + nu / 2) / nu).clamp(1, 8)
}

/// Stage sizes of an [`OcpQp`]: `nx`, `nu`, `ng` per stage `0..=N`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OcpQpDims {
    /// States per stage, length `N + 1`.
    pub nx: Vec<usize>,
    /// Controls per stage, length `N + 1` (the last is usually 0).
    pub nu: Vec<usize>,
    /// General rows per stage, length `N + 1`.
    pub ng: Vec<usize>,
}

impl OcpQpDims {
    /// Sizes from per-stage lists, which must have one common length `N + 1 >= 1`.
    pub fn new(nx: Vec<usize>, nu: Vec<usize>, ng: Vec<usize>) -> Result<Self, QpError> {
        if nx.is_empty() {
            return Err(QpError::DimensionMismatch {
                what: "nx (stages)",
                expected: 1,
                found: 0,
            });
        }
        for (what, v) in [("nu (stages)", &nu), ("ng (stages)", &ng)] {
            if v.len() != nx.len() {
                return Err(QpError::DimensionMismatch {
                    what,
                    expected: nx.len(),
                    found: v.len(),
                });
            }
        }
        Ok(Self { nx, nu, ng })
    }

    /// `N` stages of `nx` states and `nu` controls with `ng` rows on stages `0..N` and `ng_n`
    /// on the terminal stage, which has no controls.
    pub fn uniform(n: usize, nx: usize, nu: usize, ng: usize, ng_n: usize) -> Self {
        let mut nus = vec![nu; n + 1];
        nus[n] = 0;
        let mut ngs = vec![ng; n + 1];
        ngs[n] = ng_n;
        Self {
            nx: vec![nx; n + 1],
            nu: nus,
            ng: ngs,
        }
    }

    /// The horizon `N`.
    pub fn horizon(&self) -> usize {
        self.nx.len() - 1
    }

    /// Total number of primal variables.
    pub fn n_vars(&self) -> usize {
        self.nx.iter().sum::<usize>() + self.nu.iter().sum::<usize>()
    }
}

/// Data of a stage-wise QP (see [`RiccatiSolver`]); matrices are `nalgebra` column-major.
#[derive(Clone, Debug, PartialEq)]
pub struct OcpQp {
    /// Stage sizes.
    pub dims: OcpQpDims,
    /// Dynamics `A_k`, `nx_{k+1} x nx_k`, `k < N`.
    pub A: Vec<DMatrix<f64>>,
    /// Dynamics `B_k`, `nx_{k+1} x nu_k`, `k < N`.
    pub B: Vec<DMatrix<f64>>,
    /// Dynamics offsets `b_k`, `nx_{k+1}`, `k < N`.
    pub b: Vec<DVector<f64>>,
    /// State Hessians `Q_k`, `nx_k x nx_k`, symmetric.
    pub Q: Vec<DMatrix<f64>>,
    /// Cross terms `S_k`, `nu_k x nx_k`.
    pub S: Vec<DMatrix<f64>>,
    /// Control Hessians `R_k`, `nu_k x nu_k`, symmetric.
    pub R: Vec<DMatrix<f64>>,
    /// State gradients `q_k`.
    pub q: Vec<DVector<f64>>,
    /// Control gradients `r_k`.
    pub r: Vec<DVector<f64>>,
    /// Row matrices on the states `C_k`, `ng_k x nx_k`.
    pub C: Vec<DMatrix<f64>>,
    /// Row matrices on the controls `D_k`, `ng_k x nu_k`.
    pub D: Vec<DMatrix<f64>>,
    /// Lower row bounds `lg_k` (`-inf` for none).
    pub lg: Vec<DVector<f64>>,
    /// Upper row bounds `ug_k` (`+inf` for none).
    pub ug: Vec<DVector<f64>>,
    /// Lower state bounds `lbx_k` (`-inf` for none).
    pub lbx: Vec<DVector<f64>>,
    /// Upper state bounds `ubx_k` (`+inf` for none).
    pub ubx: Vec<DVector<f64>>,
    /// Lower control bounds `lbu_k` (`-inf` for none).
    pub lbu: Vec<DVector<f64>>,
    /// Upper control bounds `ubu_k` (`+inf` for none).
    pub ubu: Vec<DVector<f64>>,
    /// Which general rows are soft, per stage (`ng_k` flags): a soft row `i` of stage `k` is
    /// `lg - s <= (C x + D u)_i <= ug + s` with a slack `s >= 0` of its own, which adds
    /// `l1 s + l2/2 s^2` to the cost (with `lg == ug`: `|row - lg| <= s`). A soft row needs a
    /// finite side.
    pub soft: Vec<Vec<bool>>,
    /// Linear slack weights `l1 >= 0` of the rows, per stage (read where `soft`).
    pub l1: Vec<DVector<f64>>,
    /// Quadratic slack weights `l2 >= 0` of the rows, per stage (read where `soft`; `l1 + l2`
    /// must be positive).
    pub l2: Vec<DVector<f64>>,
}

impl OcpQp {
    /// A QP of the given sizes: all data zero, all bounds infinite.
    pub fn new(dims: &OcpQpDims) -> Self {
        let n = dims.horizon();
        let (nx, nu, ng) = (&dims.nx, &dims.nu, &dims.ng);
        let inf = |len: usize, v: f64| DVector::from_element(len, v);
        Self {
            dims: dims.clone(),
            A: (0..n).map(|k| DMatrix::zeros(nx[k + 1], nx[k])).collect(),
            B: (0..n).map(|k| DMatrix::zeros(nx[k + 1], nu[k])).collect(),
            b: (0..n).map(|k| DVector::zeros(nx[k + 1])).collect(),
            Q: nx.iter().map(|&a| DMatrix::zeros(a, a)).collect(),
            S: (0..=n).map(|k| DMatrix::zeros(nu[k], nx[k])).collect(),
            R: nu.iter().map(|&a| DMatrix::zeros(a, a)).collect(),
            q: nx.iter().map(|&a| DVector::zeros(a)).collect(),
            r: nu.iter().map(|&a| DVector::zeros(a)).collect(),
            C: (0..=n).map(|k| DMatrix::zeros(ng[k], nx[k])).collect(),
            D: (0..=n).map(|k| DMatrix::zeros(ng[k], nu[k])).collect(),
            lg: ng.iter().map(|&a| inf(a, f64::NEG_INFINITY)).collect(),
            ug: ng.iter().map(|&a| inf(a, f64::INFINITY)).collect(),
            lbx: nx.iter().map(|&a| inf(a, f64::NEG_INFINITY)).collect(),
            ubx: nx.iter().map(|&a| inf(a, f64::INFINITY)).collect(),
            lbu: nu.iter().map(|&a| inf(a, f64::NEG_INFINITY)).collect(),
            ubu: nu.iter().map(|&a| inf(a, f64::INFINITY)).collect(),
            soft: ng.iter().map(|&a| vec![false; a]).collect(),
            l1: ng.iter().map(|&a| DVector::zeros(a)).collect(),
            l2: ng.iter().map(|&a| DVector::zeros(a)).collect(),
        }
    }

    /// Makes row `i` of stage `k` soft with the weights `l1`, `l2` (see [`OcpQp::soft`]).
    pub fn soften(&mut self, k: usize, i: usize, l1: f64, l2: f64) {
        self.soft[k][i] = true;
        self.l1[k][i] = l1;
        self.l2[k][i] = l2;
    }

    /// Whether any row is soft.
    pub fn has_soft_rows(&self) -> bool {
        self.soft.iter().any(|s| s.iter().any(|&b| b))
    }

    /// Fixes the initial state: `lbx_0 = ubx_0 = x0`.
    pub fn fix_initial_state(&mut self, x0: &[f64]) -> Result<(), QpError> {
        check_len("x0", self.lbx[0].len(), x0.len())?;
        self.lbx[0].copy_from_slice(x0);
        self.ubx[0].copy_from_slice(x0);
        Ok(())
    }

    /// Whether `x_0` is fixed by its bounds (`lbx_0 == ubx_0`, finite, and `nx_0 > 0`).
    pub fn initial_state_fixed(&self) -> bool {
        self.dims.nx[0] > 0
            && self.lbx[0]
                .iter()
                .zip(self.ubx[0].iter())
                .all(|(l, h)| l == h && l.is_finite())
    }

    /// The objective at a primal point, slack penalties included.
    pub fn objective(&self, sol: &OcpQpSolution) -> f64 {
        let mut f = 0.0;
        for k in 0..=self.dims.horizon() {
            let (x, u) = (&sol.x[k], &sol.u[k]);
            f += 0.5 * x.dot(&(&self.Q[k] * x)) + 0.5 * u.dot(&(&self.R[k] * u));
            f += u.dot(&(&self.S[k] * x)) + self.q[k].dot(x) + self.r[k].dot(u);
            for (i, &soft) in self.soft[k].iter().enumerate() {
                if soft {
                    let s = sol.s[k][i];
                    f += self.l1[k][i] * s + 0.5 * self.l2[k][i] * s * s;
                }
            }
        }
        f
    }

    /// Checks every size against `dims` and every value for NaN (bounds may be infinite, all
    /// other data must be finite).
    pub fn validate(&self) -> Result<(), QpError> {
        let d = &self.dims;
        let n = d.horizon();
        for (what, len) in [
            ("A", self.A.len()),
            ("B", self.B.len()),
            ("b", self.b.len()),
        ] {
            check_len(what, n, len)?;
        }
        for (what, len) in [
            ("Q", self.Q.len()),
            ("S", self.S.len()),
            ("R", self.R.len()),
            ("q", self.q.len()),
            ("r", self.r.len()),
            ("C", self.C.len()),
            ("D", self.D.len()),
            ("lg", self.lg.len()),
            ("ug", self.ug.len()),
            ("lbx", self.lbx.len()),
            ("ubx", self.ubx.len()),
            ("lbu", self.lbu.len()),
            ("ubu", self.ubu.len()),
            ("soft", self.soft.len()),
            ("l1", self.l1.len()),
            ("l2", self.l2.len()),
        ] {
            check_len(what, n + 1, len)?;
        }
        let mat = |what: &'static str, m: &DMatrix<f64>, r: usize, c: usize| {
            check_len(what, r, m.nrows())?;
            check_len(what, c, m.ncols())?;
            // a fold without early exit vectorises (the data are finite but for errors)
            if m.iter().fold(true, |ok, v| ok & v.is_finite()) {
                Ok(())
            } else {
                Err(QpError::NonFinite { what })
            }
        };
        let vec = |what: &'static str, v: &DVector<f64>, len: usize, bound: bool| {
            check_len(what, len, v.len())?;
            let ok = if bound {
                v.iter().fold(true, |ok, x| ok & !x.is_nan())
            } else {
                v.iter().fold(true, |ok, x| ok & x.is_finite())
            };
            if ok {
                Ok(())
            } else {
                Err(QpError::NonFinite { what })
            }
        };
        for k in 0..=n {
            let (nx, nu, ng) = (d.nx[k], d.nu[k], d.ng[k]);
            if k < n {
                let nx1 = d.nx[k + 1];
                mat("A", &self.A[k], nx1, nx)?;
                mat("B", &self.B[k], nx1, nu)?;
                vec("b", &self.b[k], nx1, false)?;
            }
            mat("Q", &self.Q[k], nx, nx)?;
            mat("S", &self.S[k], nu, nx)?;
            mat("R", &self.R[k], nu, nu)?;
            mat("C", &self.C[k], ng, nx)?;
            mat("D", &self.D[k], ng, nu)?;
            vec("q", &self.q[k], nx, false)?;
            vec("r", &self.r[k], nu, false)?;
            vec("lg", &self.lg[k], ng, true)?;
            vec("ug", &self.ug[k], ng, true)?;
            vec("lbx", &self.lbx[k], nx, true)?;
            vec("ubx", &self.ubx[k], nx, true)?;
            vec("lbu", &self.lbu[k], nu, true)?;
            vec("ubu", &self.ubu[k], nu, true)?;
            check_len("soft", ng, self.soft[k].len())?;
            vec("l1", &self.l1[k], ng, false)?;
            vec("l2", &self.l2[k], ng, false)?;
            for i in 0..ng {
                if !self.soft[k][i] {
                    continue;
                }
                let (l1, l2) = (self.l1[k][i], self.l2[k][i]);
                if l1 < 0.0 || l2 < 0.0 || l1 + l2 <= 0.0 {
                    return Err(QpError::Backend {
                        message: format!(
                            "soft row {i} of stage {k}: weights l1 = {l1}, l2 = {l2} must be \
                             non-negative, not both zero"
                        ),
                    });
                }
                if !(self.lg[k][i].is_finite() || self.ug[k][i].is_finite()) {
                    return Err(QpError::Backend {
                        message: format!("soft row {i} of stage {k} has no finite side"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Primal-dual solution of an [`OcpQp`], preallocated by [`OcpQpSolution::new`]; the signs are
/// those of [`RiccatiSolver`].
#[derive(Clone, Debug, PartialEq)]
pub struct OcpQpSolution {
    /// States `x_k`, `k = 0..=N`.
    pub x: Vec<DVector<f64>>,
    /// Controls `u_k`, `k = 0..=N`.
    pub u: Vec<DVector<f64>>,
    /// Multipliers `pi_k` of the dynamics `x_{k+1} = ...`, `k < N`.
    pub pi: Vec<DVector<f64>>,
    /// Multipliers of the state bounds.
    pub lam_x: Vec<DVector<f64>>,
    /// Multipliers of the control bounds.
    pub lam_u: Vec<DVector<f64>>,
    /// Multipliers of the general rows; a soft row's satisfies `|lam_g| <= l1 + l2 s`.
    pub lam_g: Vec<DVector<f64>>,
    /// Slacks of the general rows (zero for the hard ones).
    pub s: Vec<DVector<f64>>,
}

impl OcpQpSolution {
    /// A zero solution of the given sizes.
    pub fn new(dims: &OcpQpDims) -> Self {
        let n = dims.horizon();
        let z = |v: &[usize]| v.iter().map(|&a| DVector::zeros(a)).collect::<Vec<_>>();
        Self {
            x: z(&dims.nx),
            u: z(&dims.nu),
            pi: z(&dims.nx[1..=n]),
            lam_x: z(&dims.nx),
            lam_u: z(&dims.nu),
            lam_g: z(&dims.ng),
            s: z(&dims.ng),
        }
    }
}
