//! Data in and out of the stages: the copy of a QP with the starting point, and the solution.

use super::ipm::RiccatiSolver;
use super::kernels::transpose;
use super::{OcpQp, OcpQpSolution};
use crate::qp::QpError;

/// The smallest slack and multiplier of a start from the previous multipliers
/// ([`RiccatiSettings::warm_dual`](super::RiccatiSettings::warm_dual)).
const WARM_DUAL_FLOOR: f64 = 1e-4;

/// The smallest complementarity product of a start from the previous multipliers, relative to
/// their mean. The previous QP's solution has some products at the floor and, where soft rows
/// are violated, others of the size of their `l1` weights: far from the central path, such a
/// start takes short steps. Raising the smallest products to 1 % of the mean cut the
/// interior-point iterations of the soft chain's closed loops (50 updates, M = 3 and 5, N = 20
/// to 320) by 6 to 17 % in both SQP and RTI, and left the quadrotor's within 3 %.
const WARM_CENTRALITY: f64 = 1e-2;

impl RiccatiSolver {
    /// Copies the data into the stages, sets the bounds' and soft rows' masks and the starting
    /// point; returns the scale of the tolerances and that of the multipliers (1, or the
    /// largest `l1` of a soft row: the multiplier of a violated soft row), which scales the
    /// slacks' stationarity.
    pub(super) fn load(
        &mut self,
        qp: &OcpQp,
        x0_fixed: bool,
        warm: bool,
    ) -> Result<(f64, f64), QpError> {
        let mut scale: f64 = 1.0;
        let mut dual: f64 = 1.0;
        let nst = self.st.len();
        let (warm_primal, warm_dual) = (self.settings().warm_primal, self.settings().warm_dual);
        for k in 0..nst {
            let s = &mut self.st[k];
            let (n, m, n1, ng) = (s.nx, s.nu, s.nx1, s.ng);
            if n1 > 0 {
                s.a.copy_from_slice(qp.A[k].as_slice());
                s.bm.copy_from_slice(qp.B[k].as_slice());
                transpose(n1, n, &s.a, &mut s.at);
                transpose(n1, m, &s.bm, &mut s.bt);
                for v in qp.b[k].iter() {
                    scale = scale.max(v.abs());
                }
            }
            transpose(ng, n, qp.C[k].as_slice(), &mut s.ct);
            transpose(ng, m, qp.D[k].as_slice(), &mut s.dt);
            // rows with at least a quarter of their entries nonzero, and enough of them for
            // the matrix products to pay off (a row on one state stays a rank-1 update of O(n))
            let nnz = s.ct.iter().chain(&s.dt).filter(|v| **v != 0.0).count();
            s.dense_rows = ng >= 4 && 4 * nnz >= (n + m) * ng;
            transpose(m, n, qp.S[k].as_slice(), &mut s.st);
            for v in qp.q[k].iter().chain(qp.r[k].iter()) {
                scale = scale.max(v.abs());
            }
            let lo = [&qp.lbu[k], &qp.lbx[k], &qp.lg[k]];
            let hi = [&qp.ubu[k], &qp.ubx[k], &qp.ug[k]];
            let mut i = 0;
            s.nidx = 0;
            for (part, (l, h)) in lo.iter().zip(hi).enumerate() {
                for (j, (l, h)) in l.iter().zip(h.iter()).enumerate() {
                    if l > h || *l == f64::INFINITY || *h == f64::NEG_INFINITY {
                        return Err(QpError::Infeasible);
                    }
                    let fixed = k == 0 && part == 1 && x0_fixed;
                    s.lo[i] = *l;
                    s.hi[i] = *h;
                    s.mlo[i] = if l.is_finite() && !fixed { 1.0 } else { 0.0 };
                    s.mhi[i] = if h.is_finite() && !fixed { 1.0 } else { 0.0 };
                    for b in [l, h] {
                        if b.is_finite() {
                            scale = scale.max(b.abs());
                        }
                    }
                    let soft = part == 2 && qp.soft[k][j] && (s.mlo[i] + s.mhi[i]) > 0.0;
                    s.ms[i] = if soft { 1.0 } else { 0.0 };
                    s.mb[i] = if soft && qp.l1[k][j] > 0.0 { 1.0 } else { 0.0 };
                    s.w1[i] = if soft { qp.l1[k][j] } else { 0.0 };
                    s.w2[i] = if soft { qp.l2[k][j] } else { 0.0 };
                    dual = dual.max(s.w1[i]);
                    if s.mlo[i] + s.mhi[i] > 0.0 {
                        s.idx[s.nidx] = i;
                        s.nidx += 1;
                    }
                    i += 1;
                }
            }
            if !warm || !warm_primal {
                s.u.fill(0.0);
                s.x.fill(0.0);
            }
            s.pi.fill(0.0);
            // the loops over `idx` leave the other entries' residuals and steps at zero
            for v in [
                &mut s.rl, &mut s.rh, &mut s.dtl, &mut s.dth, &mut s.dll, &mut s.dlh,
            ] {
                v.fill(0.0);
            }
            s.dss.fill(0.0);
            s.dls.fill(0.0);
            if k == 0 && x0_fixed {
                s.x.copy_from_slice(qp.lbx[0].as_slice());
            }
            let mut cv = std::mem::take(&mut s.cv);
            s.constraint_values(&s.u, &s.x, &mut cv);
            s.cv = cv;
            // the smallest starting slack: 1 cold, 1e-2 warm, and `WARM_DUAL_FLOOR` when the
            // multipliers are kept (a kept active constraint starts close to its boundary)
            let thr = match (warm, warm_dual) {
                (false, _) => 1.0,
                (true, false) => 1e-2,
                (true, true) => WARM_DUAL_FLOOR,
            };
            for i in 0..s.cv.len() {
                // a soft entry's slack starts at `thr` (or its warm value)
                s.ss[i] = if s.ms[i] == 0.0 {
                    0.0
                } else if warm {
                    s.ss[i].max(thr)
                } else {
                    thr
                };
                s.tl[i] = if s.mlo[i] != 0.0 {
                    (s.cv[i] - s.lo[i] + s.ss[i]).max(thr)
                } else {
                    1.0
                };
                s.th[i] = if s.mhi[i] != 0.0 {
                    (s.hi[i] - s.cv[i] + s.ss[i]).max(thr)
                } else {
                    1.0
                };
                if warm && warm_dual {
                    s.ll[i] = s.mlo[i] * s.ll[i].max(WARM_DUAL_FLOOR);
                    s.lh[i] = s.mhi[i] * s.lh[i].max(WARM_DUAL_FLOOR);
                } else {
                    s.ll[i] = s.mlo[i] * if warm { 1e-2 / s.tl[i] } else { 1.0 };
                    s.lh[i] = s.mhi[i] * if warm { 1e-2 / s.th[i] } else { 1.0 };
                }
                // the slack's stationarity `l1 + l2 s = ll + lh + ls` holds at the start: `ls`
                // takes up the rest (a large `l1` makes it large, and the slack's bound is then
                // weighted like an active constraint); without the bound, `s` is set from it
                s.ls[i] = 0.0;
                if s.mb[i] != 0.0 {
                    let rest = s.w1[i] + s.w2[i] * s.ss[i] - s.ll[i] - s.lh[i];
                    s.ls[i] = rest.max(match (warm, warm_dual) {
                        (false, _) => 1.0,
                        (true, false) => 1e-2 / s.ss[i],
                        (true, true) => WARM_DUAL_FLOOR,
                    });
                } else if s.ms[i] != 0.0 {
                    s.ss[i] = (s.ll[i] + s.lh[i]) / s.w2[i];
                }
            }
        }
        if warm && warm_dual {
            self.center_warm_start();
        }
        Ok((scale, dual))
    }

    /// Raises the multipliers of a start from the previous ones whose complementarity product
    /// is below [`WARM_CENTRALITY`] times the mean, so that the start is near the central path.
    fn center_warm_start(&mut self) {
        let (mut sum, mut count) = (0.0, 0.0);
        for s in &self.st {
            for i in 0..s.cv.len() {
                sum += s.mlo[i] * s.tl[i] * s.ll[i]
                    + s.mhi[i] * s.th[i] * s.lh[i]
                    + s.mb[i] * s.ss[i] * s.ls[i];
                count += s.mlo[i] + s.mhi[i] + s.mb[i];
            }
        }
        if count == 0.0 {
            return;
        }
        let low = WARM_CENTRALITY * sum / count;
        for s in &mut self.st {
            for i in 0..s.cv.len() {
                if s.mlo[i] != 0.0 && s.tl[i] * s.ll[i] < low {
                    s.ll[i] = low / s.tl[i];
                }
                if s.mhi[i] != 0.0 && s.th[i] * s.lh[i] < low {
                    s.lh[i] = low / s.th[i];
                }
                if s.mb[i] != 0.0 && s.ss[i] * s.ls[i] < low {
                    s.ls[i] = low / s.ss[i];
                }
            }
        }
    }

    /// Writes the iterate into `sol`.
    pub(super) fn write_solution(&mut self, x0_fixed: bool, sol: &mut OcpQpSolution) {
        let nst = self.st.len();
        for k in 0..nst {
            let s = &self.st[k];
            let (m, n) = (s.nu, s.nx);
            sol.u[k].copy_from_slice(&s.u);
            sol.x[k].copy_from_slice(&s.x);
            if k + 1 < nst {
                sol.pi[k].copy_from_slice(&s.pi);
            }
            let y = |i: usize| s.lh[i] - s.ll[i];
            for i in 0..m {
                sol.lam_u[k][i] = y(i);
            }
            for i in 0..n {
                sol.lam_x[k][i] = y(m + i);
            }
            for i in 0..s.ng {
                sol.lam_g[k][i] = y(m + n + i);
                sol.s[k][i] = s.ss[m + n + i];
            }
        }
        if x0_fixed {
            // the equality multiplier of x_0: minus the rest of its stationarity residual
            let s = &self.st[0];
            for i in 0..s.nx {
                sol.lam_x[0][i] = -s.rsx[i];
            }
        }
    }
}
