//! The Riccati recursion on the Newton system of one interior-point iteration: the
//! equality-constrained LQ problem
//!
//! ```text
//! minimise sum_k 1/2 [du; dx]' Ht_k [du; dx] + gu_k'du + gx_k'dx
//! subject to dx_{k+1} = A_k dx_k + B_k du_k + rd_k      (dx_0 = 0 when x_0 is fixed)
//! ```
//!
//! [`factor`] depends on the Hessians only (shared by predictor and corrector), [`solve`] on
//! the right-hand side.

use super::kernels::*;
use super::stage::Stage;

/// Flops of one [`factor`] on stages of `nx` states, `nu` controls and `nx1` next states
/// (the dominant terms, as counted for the reported rate).
pub fn factor_flops(nx: usize, nu: usize, nx1: usize) -> f64 {
    let (n, m, n1) = (nx as f64, nu as f64, nx1 as f64);
    // P A, A'(P A) lower, P B, A'(P B), B'(P B) lower, chol, trsm, syrk
    2.0 * n1 * n1 * n
        + n * n * n1
        + 2.0 * n1 * n1 * m
        + 2.0 * n * n1 * m
        + m * m * n1
        + m * m * m / 3.0
        + n * m * m
        + n * n * m
}

/// Backward factorisation. Each stage's `hq`, `hst`, `hr` hold the stage blocks of `Ht`
/// (`Q`, `S'`, `R` plus the barrier terms) on entry. `Err(k)` if the reduced Hessian of stage
/// `k` is not positive definite.
pub fn factor(st: &mut [Stage], x0_fixed: bool) -> Result<(), usize> {
    let nst = st.len();
    for k in (0..nst).rev() {
        let (head, tail) = st.split_at_mut(k + 1);
        let s = &mut head[k];
        let (n, m, n1) = (s.nx, s.nu, s.nx1);
        let skip_p = k == 0 && x0_fixed;
        // P_k <- Q, Se' <- S', Re <- R
        if !skip_p {
            s.p.copy_from_slice(&s.hq);
        }
        s.wt.copy_from_slice(&s.hst);
        s.l.copy_from_slice(&s.hr);
        if n1 > 0 {
            let next = &tail[0];
            let p1 = &next.p;
            s.pb.fill(0.0);
            gemm_nn(n1, m, n1, 1.0, p1, &s.bm, &mut s.pb, false);
            gemm_nn(n, m, n1, 1.0, &s.at, &s.pb, &mut s.wt, false);
            gemm_nn(m, m, n1, 1.0, &s.bt, &s.pb, &mut s.l, true);
            if !skip_p {
                s.pa.fill(0.0);
                gemm_nn(n1, n, n1, 1.0, p1, &s.a, &mut s.pa, false);
                gemm_nn(n, n, n1, 1.0, &s.at, &s.pa, &mut s.p, true);
            }
        }
        if !potrf(m, &mut s.l) && !regularized(s) {
            return Err(k);
        }
        trsm_rlt(n, m, &s.l, &mut s.wt);
        if !skip_p {
            syrk_ln_sub(n, m, &s.wt, &mut s.p);
            symmetrize(n, &mut s.p);
        }
        if k == 0 && !x0_fixed {
            s.lp0.copy_from_slice(&s.p);
            if !potrf(n, &mut s.lp0) {
                return Err(0);
            }
        }
    }
    Ok(())
}

/// After the Cholesky factorisation of `Re = R + B'P B` failed: factors `Re + delta I` for
/// `delta` 1e-14, 1e-12, then 1e-10 times the largest diagonal entry of `Re`, whichever is
/// positive definite first (`false` if none is). Rounding makes `Re` indefinite where barrier
/// weights near convergence reach `1e16` (`P` is then a difference of terms of that size):
/// the regularised system still gives a descent direction, and the iteration's residuals stay
/// those of the QP. A negative curvature of the QP itself is larger and stays an error.
fn regularized(s: &mut Stage) -> bool {
    let (m, n1) = (s.nu, s.nx1);
    for rel in [1e-14, 1e-12, 1e-10] {
        s.l.copy_from_slice(&s.hr);
        if n1 > 0 {
            gemm_nn(m, m, n1, 1.0, &s.bt, &s.pb, &mut s.l, true);
        }
        let dmax = (0..m).map(|i| s.l[i * m + i].abs()).fold(0.0, f64::max);
        if !dmax.is_finite() {
            return false;
        }
        let delta = rel * dmax;
        for i in 0..m {
            s.l[i * m + i] += delta;
        }
        if potrf(m, &mut s.l) {
            return true;
        }
    }
    false
}

/// Backward and forward substitution with the factors of [`factor`]: reads each stage's `gu`,
/// `gx`, `rd`, writes `du`, `dx`, `dpi`.
pub fn solve(st: &mut [Stage], x0_fixed: bool) {
    let nst = st.len();
    for k in (0..nst).rev() {
        let (head, tail) = st.split_at_mut(k + 1);
        let s = &mut head[k];
        let (n, m, n1) = (s.nx, s.nu, s.nx1);
        s.y.copy_from_slice(&s.gu);
        s.pv.copy_from_slice(&s.gx);
        if n1 > 0 {
            let next = &tail[0];
            // pe = p_{k+1} + P_{k+1} rd
            s.pe.copy_from_slice(&next.pv);
            gemv_n(n1, n1, 1.0, &next.p, &s.rd, &mut s.pe);
            gemv_n(m, n1, 1.0, &s.bt, &s.pe, &mut s.y);
            gemv_n(n, n1, 1.0, &s.at, &s.pe, &mut s.pv);
        }
        trsv_ln(m, &s.l, &mut s.y);
        gemv_n(n, m, -1.0, &s.wt, &s.y, &mut s.pv);
    }
    // forward
    for k in 0..nst {
        let (head, tail) = st.split_at_mut(k + 1);
        let s = &mut head[k];
        let (n, m, n1) = (s.nx, s.nu, s.nx1);
        if k == 0 {
            if x0_fixed || n == 0 {
                s.dx.fill(0.0);
            } else {
                for (d, p) in s.dx.iter_mut().zip(&s.pv) {
                    *d = -p;
                }
                trsv_ln(n, &s.lp0, &mut s.dx);
                trsv_lt(n, &s.lp0, &mut s.dx);
            }
        }
        // du = -L^-T (W dx + y)
        for (d, y) in s.du.iter_mut().zip(&s.y) {
            *d = -y;
        }
        gemv_t(n, m, -1.0, &s.wt, &s.dx, &mut s.du);
        trsv_lt(m, &s.l, &mut s.du);
        if n1 > 0 {
            let next = &mut tail[0];
            next.dx.copy_from_slice(&s.rd);
            gemv_n(n1, n, 1.0, &s.a, &s.dx, &mut next.dx);
            gemv_n(n1, m, 1.0, &s.bm, &s.du, &mut next.dx);
            s.dpi.copy_from_slice(&next.pv);
            gemv_n(n1, n1, 1.0, &next.p, &next.dx, &mut s.dpi);
        }
    }
}
