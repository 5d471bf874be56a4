//! The solve of a factorised system: the backward and forward sweeps, and the refinement
//! against the exact system.
#![allow(non_snake_case)]

use super::{Riccati, Step};
use nalgebra::{SMatrix, SVector};

/// Most refinement steps of one solve.
const MAX_REFINE: usize = 5;

/// `true` when every entry is finite.
fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl<const NX: usize, const NU: usize> Riccati<NX, NU> {
    /// Solves the factorised system for the vectors `q`, `r`, `b`, `d0` and the equality
    /// residuals `eq[k].e` into [`out`](Self::out), refined against the exact system when the
    /// factorisation neglected small terms. Returns `false` if the solution is not finite.
    pub fn solve(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> bool {
        if !self.solve_once(A, B) {
            return false;
        }
        if !self.approximate {
            return true;
        }
        self.save_rhs();
        let mut last = f64::INFINITY;
        for _ in 0..MAX_REFINE {
            let res = self.residual(A, B);
            if res >= last || res.is_nan() || res <= 1e-14 {
                break;
            }
            last = res;
            copy_step(&self.out, &mut self.acc);
            if !self.solve_once(A, B) {
                return false;
            }
            add_step(&self.acc, &mut self.out);
        }
        self.restore_rhs();
        true
    }

    fn save_rhs(&mut self) {
        let s = &mut self.rhs0;
        s.q.copy_from_slice(&self.q);
        s.r.copy_from_slice(&self.r);
        s.b.copy_from_slice(&self.b);
        for (k, e) in s.e.iter_mut().enumerate() {
            e[..self.eq[k].len()].copy_from_slice(&self.eq[k].e);
        }
        s.d0 = self.d0;
    }

    fn restore_rhs(&mut self) {
        let s = &self.rhs0;
        self.q.copy_from_slice(&s.q);
        self.r.copy_from_slice(&s.r);
        self.b.copy_from_slice(&s.b);
        for (k, e) in s.e.iter().enumerate() {
            let m = self.eq[k].len();
            self.eq[k].e.copy_from_slice(&e[..m]);
        }
        self.d0 = s.d0;
    }

    /// The residual of `out` in the exact system with the saved right-hand side, written as
    /// the right-hand side of the correction; returns its largest entry relative to the
    /// solution's size.
    fn residual(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> f64 {
        let n = self.n;
        let (out, s) = (&self.out, &self.rhs0);
        let mut big = 0.0_f64;
        let mut scale = 1.0_f64;
        for k in 0..=n {
            let (gx, gu) = (&self.eq[k].gx, &self.eq[k].gu);
            let y = &out.y[k];
            let mut rx = self.Q[k] * out.dx[k] + s.q[k] - out.lam[k];
            if k < n {
                rx += self.S[k].tr_mul(&out.du[k]) + A[k].tr_mul(&out.lam[k + 1]);
                let mut ru = self.R[k] * out.du[k]
                    + self.S[k] * out.dx[k]
                    + s.r[k]
                    + B[k].tr_mul(&out.lam[k + 1]);
                for (i, g) in gu.iter().enumerate() {
                    ru += g * y[i];
                }
                let rb = A[k] * out.dx[k] + B[k] * out.du[k] + s.b[k] - out.dx[k + 1];
                big = big.max(ru.amax()).max(rb.amax());
                self.r[k] = ru;
                self.b[k] = rb;
                scale = scale.max(out.du[k].amax());
            }
            for (i, g) in gx.iter().enumerate() {
                rx += g * y[i];
            }
            if k == 0 {
                // The fixed components of x_0 have no stationarity condition.
                for i in (0..NX).filter(|&i| !self.free0[i]) {
                    rx[i] = 0.0;
                }
            }
            big = big.max(rx.amax());
            for i in 0..self.eq[k].len() {
                let eq = &self.eq[k];
                let mut v = eq.gx[i].dot(&out.dx[k]) + s.e[k][i];
                if k < n {
                    v += eq.gu[i].dot(&out.du[k]);
                }
                big = big.max(v.abs());
                self.eq[k].e[i] = v;
            }
            self.q[k] = rx;
            scale = scale.max(out.dx[k].amax()).max(out.lam[k].amax());
        }
        for i in (0..NX).filter(|&i| !self.free0[i]) {
            let v = out.dx[0][i] - s.d0[i];
            big = big.max(v.abs());
            self.d0[i] = -v;
        }
        big / scale
    }

    /// One solve with the factorisation as it is.
    fn solve_once(&mut self, A: &[SMatrix<f64, NX, NX>], B: &[SMatrix<f64, NX, NU>]) -> bool {
        let n = self.n;
        self.p[n] = self.q[n];
        let mp = self.pending(n);
        let (h, e) = (&mut self.h[n], &self.eq[n].e);
        h[..mp].copy_from_slice(&e[..mp]);
        for k in (0..n).rev() {
            self.solve_back(k, &A[k], &B[k]);
        }
        self.solve_x0();
        for k in 0..n {
            self.solve_forward(k, &A[k], &B[k]);
        }
        // The rows of stage N are the constraints it handed on, untransformed.
        let y = &mut self.out.y[n];
        y[..mp].copy_from_slice(&self.eta[n][..mp]);
        let out = &self.out;
        out.dx.iter().all(|v| finite(v.as_slice()))
            && out.du.iter().all(|v| finite(v.as_slice()))
            && out.lam.iter().all(|v| finite(v.as_slice()))
            && out.y.iter().all(|v| finite(v))
    }

    fn solve_back(&mut self, k: usize, A: &SMatrix<f64, NX, NX>, B: &SMatrix<f64, NX, NU>) {
        let Pb = self.P[k + 1] * self.b[k] + self.p[k + 1];
        let ru = self.r[k] + B.tr_mul(&Pb);
        let qx = self.q[k] + A.tr_mul(&Pb);
        self.ru[k] = ru;
        let fa = &self.f[k];
        if !fa.general {
            let kk = solve_chol(&fa.L, &ru);
            self.p[k] = qx - fa.Sx.tr_mul(&kk);
            self.k[k] = kk;
            return;
        }
        let (ne, rows, rank) = (fa.ne, fa.el.rows, fa.el.rank);
        let next = &self.f[k + 1].el;
        let e = &self.eq[k].e;
        self.rhs[..ne].copy_from_slice(&e[..ne]);
        for i in 0..rows - ne {
            let hrow = &next.row(next.rank + i)[NU..];
            let hb: f64 = hrow.iter().zip(self.b[k].iter()).map(|(a, b)| a * b).sum();
            self.rhs[ne + i] = hb + self.h[k + 1][i];
        }
        fa.el.apply(&self.rhs[..rows], &mut self.tr[..rows]);
        let mut t = SVector::<f64, NU>::zeros();
        for i in 0..rank {
            t[fa.el.pivots[i]] = -self.tr[i];
        }
        let w = fa.Ru * t + ru;
        let rf = fa.Z.tr_mul(&w);
        let kf = solve_chol(&fa.L, &rf);
        self.p[k] = qx + fa.Tx.tr_mul(&w) + fa.Sx.tr_mul(&t) - fa.Sf.tr_mul(&kf);
        self.t[k] = t;
        self.k[k] = kf;
        let h = &mut self.h[k];
        h[..rows - rank].copy_from_slice(&self.tr[rank..rows]);
    }

    fn solve_x0(&mut self) {
        let mp = self.pending(0);
        let free = self.free0;
        let rank = self.x0.rank;
        // x_0 = Z0 f + t0: the fixed components' steps, the pivots from the constraints.
        self.x0.apply(&self.h[0][..mp], &mut self.tr[..mp]);
        let mut t0 = self.T0 * self.d0;
        for i in 0..rank {
            t0[self.x0.pivots[i]] -= self.tr[i];
        }
        let dx0 = if free.iter().any(|&f| f) {
            let g = self.Z0.tr_mul(&(self.P[0] * t0 + self.p[0]));
            let f = solve_chol(&self.L0, &g);
            self.Z0 * (-f) + t0
        } else {
            t0
        };
        self.out.dx[0] = dx0;
        let rho = self.P[0] * dx0 + self.p[0];
        for i in 0..rank {
            self.rhs[i] = -rho[self.x0.pivots[i]];
        }
        let (rhs, eta) = (&self.rhs, &mut self.eta[0]);
        self.x0.apply_transpose(&rhs[..rank], &mut eta[..rank]);
    }

    fn solve_forward(&mut self, k: usize, A: &SMatrix<f64, NX, NX>, B: &SMatrix<f64, NX, NU>) {
        let dx = self.out.dx[k];
        let fa = &self.f[k];
        let du = if fa.general {
            let f = -(fa.K * dx + self.k[k]);
            fa.Z * f + fa.Tx * dx + self.t[k]
        } else {
            -(fa.K * dx + self.k[k])
        };
        let dx1 = A * dx + B * du + self.b[k];
        self.out.du[k] = du;
        self.out.dx[k + 1] = dx1;
        let mut lam = self.P[k + 1] * dx1 + self.p[k + 1];
        if fa.general {
            let (ne, rows, rank) = (fa.ne, fa.el.rows, fa.el.rank);
            let rho = fa.Ru * du + fa.Sx * dx + self.ru[k];
            for i in 0..rank {
                self.rhs[i] = -rho[fa.el.pivots[i]];
            }
            self.rhs[rank..rows].copy_from_slice(&self.eta[k][..rows - rank]);
            fa.el
                .apply_transpose(&self.rhs[..rows], &mut self.tr[..rows]);
            self.out.y[k][..ne].copy_from_slice(&self.tr[..ne]);
            let next = &self.f[k + 1].el;
            let eta = &mut self.eta[k + 1];
            for i in 0..rows - ne {
                let v = self.tr[ne + i];
                eta[i] = v;
                let hrow = &next.row(next.rank + i)[NU..];
                for c in 0..NX {
                    lam[c] += v * hrow[c];
                }
            }
        }
        self.out.lam[k + 1] = lam;
    }
}

fn copy_step<const NX: usize, const NU: usize>(from: &Step<NX, NU>, to: &mut Step<NX, NU>) {
    to.dx.copy_from_slice(&from.dx);
    to.du.copy_from_slice(&from.du);
    to.lam.copy_from_slice(&from.lam);
    for (t, f) in to.y.iter_mut().zip(&from.y) {
        t.copy_from_slice(f);
    }
}

/// `to += from`.
fn add_step<const NX: usize, const NU: usize>(from: &Step<NX, NU>, to: &mut Step<NX, NU>) {
    for (t, f) in to.dx.iter_mut().zip(&from.dx) {
        *t += f;
    }
    for (t, f) in to.du.iter_mut().zip(&from.du) {
        *t += f;
    }
    for (t, f) in to.lam.iter_mut().zip(&from.lam) {
        *t += f;
    }
    for (t, f) in to.y.iter_mut().zip(&from.y) {
        for (a, b) in t.iter_mut().zip(f) {
            *a += b;
        }
    }
}

/// `L L' x = b` for the lower Cholesky factor `L`.
fn solve_chol<const M: usize>(L: &SMatrix<f64, M, M>, b: &SVector<f64, M>) -> SVector<f64, M> {
    let mut x = *b;
    for i in 0..M {
        let mut v = x[i];
        for j in 0..i {
            v -= L[(i, j)] * x[j];
        }
        x[i] = v / L[(i, i)];
    }
    for i in (0..M).rev() {
        let mut v = x[i];
        for j in i + 1..M {
            v -= L[(j, i)] * x[j];
        }
        x[i] = v / L[(i, i)];
    }
    x
}
