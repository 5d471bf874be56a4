//! Partial condensing: [`PartialCondensingSolver`].

use super::ipm::{RiccatiSettings, RiccatiSolver};
use super::kernels::{gemv_n, gemv_t};
use super::{OcpQp, OcpQpDims, OcpQpSolution};
use crate::qp::{QpError, QpStats};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};

/// The Riccati interior point on the partially condensed QP: [`RiccatiSolver`]'s problem and
/// solution, with blocks of `block` consecutive stages condensed into one stage each (HPIPM's
/// block condensing); `block = 1` solves the QP as it is. Where the interior point fails on the
/// condensed QP (condensing unstable dynamics over a block worsens its conditioning), the QP is
/// solved uncondensed instead. All memory is allocated by [`PartialCondensingSolver::new`];
/// [`PartialCondensingSolver::solve`] allocates nothing.
///
/// # The method
///
/// A block of stages `k0..k1` becomes one stage whose state is `x_k0` and whose controls are
/// `[u_k0; ...; u_{k1-1}]` (`z = [x_k0; u_k0; ...]`). Inside the block every state is an affine
/// function of `z`, `x_k = T_k z + g_k`, from the forward recursion
///
/// ```text
/// T_k0 = [I 0],  g_k0 = 0,  T_{k+1} = A_k T_k + B_k E_k,  g_{k+1} = A_k g_k + b_k
/// ```
///
/// (`E_k` picks `u_k` out of `z`; `T_k` has `nx + sum_{i<k} nu_i` non-zero columns, which are
/// all the products below use). The block's cost is the sum of its stages' costs on `z`
/// (`T_k' Q_k T_k`, the cross terms `S_k T_k` and `R_k` placed at `u_k`), its dynamics is
/// `x_k1 = T_k1 z + g_k1`, its rows are the stages' rows on `z` (`C_k T_k + D_k E_k`, bounds
/// shifted by `C_k g_k`; soft rows stay soft) and the finite state bounds of its inner stages
/// as rows `T_k[i, :] z`. The terminal stage is its own block. The solution is expanded back:
/// states by the same recursion, the inner dynamics multipliers backwards from the state
/// stationarity `pi_{k-1} = Q x + S'u + q + A'pi_k + lam_x + C'lam_g`.
///
/// # Flops
///
/// Condensing a block of `b` stages of `n` states and `m` controls costs, per stage `i` of it
/// (`z_i = n + i m` non-zero columns of `T`), `2 n^2 z_i` for `A T`, `2 n^2 z_i + 2 n z_i^2`
/// for `T'Q T` and `2 ng n z_i` for the rows: about `6 b n^3 + 4 b^2 n^2 m + 2/3 b^3 n m^2` per
/// block, once per QP (on the chain of masses, `n = 21`, `m = 3`, `b = 7`: 92 kflop per stage,
/// about three uncondensed factorisations' worth). The interior point then factors `N / b`
/// stages of `n` states and `b m` controls,
/// `3 n^3 + 5 b n^2 m + 2 b^2 n m^2 + b^3 m^3 / 3` each, instead of `N` of `m` controls: from
/// `n >= m` on the cubic term in `n`, which dominates, is paid `b` times less often. The rows
/// become dense over `z`: `ng (n + b m)^2` per block and iteration, where a row on one state
/// cost `O(n)`.
#[derive(Clone, Debug)]
pub struct PartialCondensingSolver {
    dims: OcpQpDims,
    /// First stage of each block, then `N` (the terminal stage is the last condensed stage).
    starts: Vec<usize>,
    /// Whether every block is one stage (the QP is solved as it is).
    direct: bool,
    /// Offset of `u_k` in its block's controls.
    ou: Vec<usize>,
    /// The state entries of each stage with a finite bound that become rows (inner stages).
    xb: Vec<Vec<usize>>,
    /// First condensed row of stage `k`'s rows, and of its state-bound rows.
    rg: Vec<usize>,
    rb: Vec<usize>,
    /// Per block `j` of stages `k0..k1`: `T_k` (`nx_k x nz_j`) and `g_k` for `k = k0..=k1`.
    t: Vec<Vec<DMatrix<f64>>>,
    g: Vec<Vec<DVector<f64>>>,
    /// The block Hessian and gradient on `z`, and work space.
    h: Vec<DMatrix<f64>>,
    gz: Vec<DVector<f64>>,
    work: DMatrix<f64>,
    vec: DVector<f64>,
    z: DVector<f64>,
    cqp: OcpQp,
    csol: OcpQpSolution,
    solver: RiccatiSolver,
    /// The uncondensed QP's solver, for a condensed QP the interior point fails on (`None` when
    /// the QP is not condensed).
    fallback: Option<RiccatiSolver>,
}

fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
    let (r, c) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

/// `dst (+)= alpha a b`.
fn mm(dst: MatMut<'_, f64>, add: bool, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    if dst.nrows() == 0 || dst.ncols() == 0 {
        return;
    }
    let accum = if add { Accum::Add } else { Accum::Replace };
    matmul(dst, accum, a, b, alpha, Par::Seq);
}

impl PartialCondensingSolver {
    /// A solver for QPs of `pattern`'s sizes and with its finite state bounds (the inner
    /// stages' bounds become rows of the condensed QP; a later QP may not bound other state
    /// entries), with blocks of `block >= 1` stages (the last blocks one stage shorter where
    /// `block` does not divide `N`).
    pub fn new(pattern: &OcpQp, block: usize, settings: RiccatiSettings) -> Result<Self, QpError> {
        pattern.validate()?;
        let dims = pattern.dims.clone();
        let n = dims.horizon();
        let nblk = n.div_ceil(block.max(1));
        let mut starts = Vec::with_capacity(nblk + 1);
        for j in 0..nblk {
            // sizes differ by at most one, the longer blocks first
            starts.push(j * (n / nblk) + j.min(n % nblk));
        }
        starts.push(n);
        let mut ou = vec![0; n];
        for j in 0..nblk {
            let mut o = 0;
            for k in starts[j]..starts[j + 1] {
                ou[k] = o;
                o += dims.nu[k];
            }
        }
        let xb: Vec<Vec<usize>> = (0..=n)
            .map(|k| {
                if k == n || starts.contains(&k) {
                    return Vec::new();
                }
                (0..dims.nx[k])
                    .filter(|&i| pattern.lbx[k][i].is_finite() || pattern.ubx[k][i].is_finite())
                    .collect()
            })
            .collect();
        let (mut rg, mut rb) = (vec![0; n + 1], vec![0; n + 1]);
        let (mut cnx, mut cnu, mut cng) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..nblk {
            let (k0, k1) = (starts[j], starts[j + 1]);
            let mut rows = 0;
            for k in k0..k1 {
                rg[k] = rows;
                rb[k] = rows + dims.ng[k];
                rows += dims.ng[k] + xb[k].len();
            }
            cnx.push(dims.nx[k0]);
            cnu.push(dims.nu[k0..k1].iter().sum());
            cng.push(rows);
        }
        cnx.push(dims.nx[n]);
        cnu.push(dims.nu[n]);
        cng.push(dims.ng[n]);
        let cdims = OcpQpDims::new(cnx, cnu, cng)?;
        let nz: Vec<usize> = (0..nblk).map(|j| cdims.nx[j] + cdims.nu[j]).collect();
        let t = (0..nblk)
            .map(|j| {
                (starts[j]..=starts[j + 1])
                    .map(|k| DMatrix::zeros(dims.nx[k], nz[j]))
                    .collect()
            })
            .collect();
        let g = (0..nblk)
            .map(|j| {
                (starts[j]..=starts[j + 1])
                    .map(|k| DVector::zeros(dims.nx[k]))
                    .collect()
            })
            .collect();
        let h = nz.iter().map(|&z| DMatrix::zeros(z, z)).collect();
        let gz = nz.iter().map(|&z| DVector::zeros(z)).collect();
        let zmax = nz.iter().copied().max().unwrap_or(0);
        let rmax = dims
            .nx
            .iter()
            .chain(&dims.nu)
            .chain(&dims.ng)
            .copied()
            .max()
            .unwrap_or(0);
        let cqp = OcpQp::new(&cdims);
        let mut this = Self {
            direct: nblk == n,
            dims,
            starts,
            ou,
            xb,
            rg,
            rb,
            t,
            g,
            h,
            gz,
            work: DMatrix::zeros(rmax, zmax),
            vec: DVector::zeros(rmax.max(zmax)),
            z: DVector::zeros(zmax),
            csol: OcpQpSolution::new(&cdims),
            solver: RiccatiSolver::new(&cdims, settings),
            fallback: (nblk < n).then(|| RiccatiSolver::new(&pattern.dims, settings)),
            cqp,
        };
        this.condense(pattern);
        Ok(this)
    }

    /// The original QP's sizes.
    pub fn dims(&self) -> &OcpQpDims {
        &self.dims
    }

    /// The condensed QP's sizes.
    pub fn condensed_dims(&self) -> &OcpQpDims {
        &self.cqp.dims
    }

    /// The solver of the condensed QP (its settings, its factorisation's flops).
    pub fn solver(&self) -> &RiccatiSolver {
        &self.solver
    }

    /// Changes the settings of the condensed QP's solver and of the fallback's.
    pub fn set_settings(&mut self, settings: RiccatiSettings) {
        *self.solver.settings_mut() = settings;
        if let Some(f) = &mut self.fallback {
            *f.settings_mut() = settings;
        }
    }

    /// The condensed QP built by the last [`solve`](Self::solve) (or by `new`, of the pattern).
    pub fn condensed(&self) -> &OcpQp {
        &self.cqp
    }

    /// Solves `qp` (of this solver's sizes and state-bound pattern) into `sol`.
    /// `QpStats::iterations` counts the interior-point iterations on the condensed QP.
    pub fn solve(&mut self, qp: &OcpQp, sol: &mut OcpQpSolution) -> Result<QpStats, QpError> {
        if qp.dims != self.dims {
            return Err(QpError::Backend {
                message: "OcpQp sizes differ from the solver's".into(),
            });
        }
        qp.validate()?;
        self.check_pattern(qp)?;
        self.solve_valid(qp, sol, true)
    }

    /// `Err` if `qp` bounds an inner stage's state that the pattern of `new` leaves free.
    fn check_pattern(&self, qp: &OcpQp) -> Result<(), QpError> {
        for k in 0..self.dims.horizon() {
            if self.starts.contains(&k) {
                continue;
            }
            let bounded = |i: usize| qp.lbx[k][i].is_finite() || qp.ubx[k][i].is_finite();
            if (0..self.dims.nx[k]).any(|i| bounded(i) && !self.xb[k].contains(&i)) {
                return Err(QpError::Backend {
                    message: format!(
                        "stage {k} bounds a state the partial condensing's pattern leaves free"
                    ),
                });
            }
        }
        Ok(())
    }

    /// [`solve`](Self::solve) of a valid QP of this solver's sizes and state-bound pattern
    /// (built by the crate from checked data); without `full`, only the
    /// controls and the multipliers of the control bounds and the rows are written (the
    /// states, slacks, state-bound and dynamics multipliers are left as they are).
    pub(crate) fn solve_valid(
        &mut self,
        qp: &OcpQp,
        sol: &mut OcpQpSolution,
        full: bool,
    ) -> Result<QpStats, QpError> {
        if self.direct {
            return self.solver.solve_valid(qp, sol);
        }
        self.condense(qp);
        let e = match self.solver.solve_valid(&self.cqp, &mut self.csol) {
            Ok(stats) => {
                self.expand(qp, sol, full);
                return Ok(stats);
            }
            Err(e) => e,
        };
        // condensing multiplies the conditioning of unstable dynamics over a block: where the
        // interior point loses its accuracy on the condensed QP, the QP as it is
        let retry = matches!(
            e,
            QpError::NotConvex | QpError::IterationLimit { .. } | QpError::Backend { .. }
        );
        match &mut self.fallback {
            Some(f) if retry => {
                let stats = f.solve_valid(qp, sol)?;
                Ok(QpStats {
                    iterations: stats.iterations + self.solver.iterations(),
                })
            }
            _ => Err(e),
        }
    }

    /// Writes the condensed QP of `qp`.
    fn condense(&mut self, qp: &OcpQp) {
        let n = self.dims.horizon();
        for j in 0..self.starts.len() - 1 {
            self.propagate(qp, j);
            self.block_cost(qp, j);
            self.block_rows(qp, j);
        }
        let (c, nb) = (&mut self.cqp, self.starts.len() - 1);
        c.Q[nb].copy_from(&qp.Q[n]);
        c.S[nb].copy_from(&qp.S[n]);
        c.R[nb].copy_from(&qp.R[n]);
        c.q[nb].copy_from(&qp.q[n]);
        c.r[nb].copy_from(&qp.r[n]);
        c.C[nb].copy_from(&qp.C[n]);
        c.D[nb].copy_from(&qp.D[n]);
        c.lg[nb].copy_from(&qp.lg[n]);
        c.ug[nb].copy_from(&qp.ug[n]);
        c.lbx[nb].copy_from(&qp.lbx[n]);
        c.ubx[nb].copy_from(&qp.ubx[n]);
        c.lbu[nb].copy_from(&qp.lbu[n]);
        c.ubu[nb].copy_from(&qp.ubu[n]);
        c.soft[nb].copy_from_slice(&qp.soft[n]);
        c.l1[nb].copy_from(&qp.l1[n]);
        c.l2[nb].copy_from(&qp.l2[n]);
    }

    /// `T_k`, `g_k` of block `j`'s stages and its end, and the block's dynamics.
    fn propagate(&mut self, qp: &OcpQp, j: usize) {
        let (k0, k1) = (self.starts[j], self.starts[j + 1]);
        let nx0 = self.dims.nx[k0];
        let (t, g) = (&mut self.t[j], &mut self.g[j]);
        t[0].fill(0.0);
        t[0].view_mut((0, 0), (nx0, nx0)).fill_with_identity();
        g[0].fill(0.0);
        for k in k0..k1 {
            let i = k - k0;
            let nzk = nx0 + self.ou[k];
            let (nx, nx1, nu) = (self.dims.nx[k], self.dims.nx[k + 1], self.dims.nu[k]);
            let (done, rest) = t.split_at_mut(i + 1);
            let tn = &mut rest[0];
            let a = view(&qp.A[k]);
            mm(
                view_mut(tn).subcols_mut(0, nzk),
                false,
                a,
                view(&done[i]).subcols(0, nzk),
                1.0,
            );
            tn.view_mut((0, nzk), (nx1, nu)).copy_from(&qp.B[k]);
            let (done, rest) = g.split_at_mut(i + 1);
            rest[0].copy_from(&qp.b[k]);
            gemv_n(
                nx1,
                nx,
                1.0,
                qp.A[k].as_slice(),
                done[i].as_slice(),
                rest[0].as_mut_slice(),
            );
        }
        let c = &mut self.cqp;
        let te = &t[k1 - k0];
        c.A[j].copy_from(&te.columns(0, nx0));
        c.B[j].copy_from(&te.columns(nx0, c.dims.nu[j]));
        c.b[j].copy_from(&g[k1 - k0]);
    }

    /// Block `j`'s Hessian and gradient on `z`, split into the condensed stage's blocks.
    fn block_cost(&mut self, qp: &OcpQp, j: usize) {
        let (k0, k1) = (self.starts[j], self.starts[j + 1]);
        let nx0 = self.dims.nx[k0];
        let (h, gz) = (&mut self.h[j], &mut self.gz[j]);
        h.fill(0.0);
        gz.fill(0.0);
        for k in k0..k1 {
            let (nx, nu) = (self.dims.nx[k], self.dims.nu[k]);
            let (tk, gk) = (&self.t[j][k - k0], &self.g[j][k - k0]);
            // `u_k` sits right after the columns `T_k` uses
            let e = nx0 + self.ou[k];
            let tv = view(tk).subcols(0, e);
            // T'Q T
            mm(
                view_mut(&mut self.work).submatrix_mut(0, 0, nx, e),
                false,
                view(&qp.Q[k]),
                tv,
                1.0,
            );
            mm(
                view_mut(h).submatrix_mut(0, 0, e, e),
                true,
                tv.transpose(),
                view(&self.work).submatrix(0, 0, nx, e),
                1.0,
            );
            // S T at u_k's rows and its transpose at u_k's columns, R at u_k's block
            mm(
                view_mut(&mut self.work).submatrix_mut(0, 0, nu, e),
                false,
                view(&qp.S[k]),
                tv,
                1.0,
            );
            for c in 0..e {
                for r in 0..nu {
                    let v = self.work[(r, c)];
                    h[(e + r, c)] += v;
                    h[(c, e + r)] += v;
                }
            }
            let mut hr = h.view_mut((e, e), (nu, nu));
            hr += &qp.R[k];
            // gradient: T'(Q g + q) and S g + r at u_k
            let w = &mut self.vec.as_mut_slice()[..nx];
            w.copy_from_slice(qp.q[k].as_slice());
            gemv_n(nx, nx, 1.0, qp.Q[k].as_slice(), gk.as_slice(), w);
            gemv_t(nx, e, 1.0, tk.as_slice(), w, &mut gz.as_mut_slice()[..e]);
            let gu = &mut gz.as_mut_slice()[e..e + nu];
            for (a, b) in gu.iter_mut().zip(qp.r[k].iter()) {
                *a += b;
            }
            gemv_n(nu, nx, 1.0, qp.S[k].as_slice(), gk.as_slice(), gu);
        }
        let c = &mut self.cqp;
        let nu = c.dims.nu[j];
        c.Q[j].copy_from(&h.view((0, 0), (nx0, nx0)));
        c.S[j].copy_from(&h.view((nx0, 0), (nu, nx0)));
        c.R[j].copy_from(&h.view((nx0, nx0), (nu, nu)));
        c.q[j].copy_from(&gz.rows(0, nx0));
        c.r[j].copy_from(&gz.rows(nx0, nu));
    }

    /// Block `j`'s rows, state-bound rows and bounds.
    fn block_rows(&mut self, qp: &OcpQp, j: usize) {
        let (k0, k1) = (self.starts[j], self.starts[j + 1]);
        let nx0 = self.dims.nx[k0];
        let c = &mut self.cqp;
        c.lbx[j].copy_from(&qp.lbx[k0]);
        c.ubx[j].copy_from(&qp.ubx[k0]);
        for k in k0..k1 {
            let (nx, nu, ng) = (self.dims.nx[k], self.dims.nu[k], self.dims.ng[k]);
            let (tk, gk) = (&self.t[j][k - k0], &self.g[j][k - k0]);
            let (o, r0) = (self.ou[k], self.rg[k]);
            let ck = view(&qp.C[k]);
            mm(
                view_mut(&mut c.C[j]).submatrix_mut(r0, 0, ng, nx0),
                false,
                ck,
                view(tk).subcols(0, nx0),
                1.0,
            );
            mm(
                view_mut(&mut c.D[j]).submatrix_mut(r0, 0, ng, o),
                false,
                ck,
                view(tk).subcols(nx0, o),
                1.0,
            );
            c.D[j].view_mut((r0, o), (ng, nu)).copy_from(&qp.D[k]);
            let cg = &mut self.vec.as_mut_slice()[..ng];
            cg.fill(0.0);
            gemv_n(ng, nx, 1.0, qp.C[k].as_slice(), gk.as_slice(), cg);
            for (r, &shift) in cg.iter().enumerate() {
                c.lg[j][r0 + r] = qp.lg[k][r] - shift;
                c.ug[j][r0 + r] = qp.ug[k][r] - shift;
                c.soft[j][r0 + r] = qp.soft[k][r];
                c.l1[j][r0 + r] = qp.l1[k][r];
                c.l2[j][r0 + r] = qp.l2[k][r];
            }
            for (q, &s) in self.xb[k].iter().enumerate() {
                let row = self.rb[k] + q;
                for col in 0..nx0 {
                    c.C[j][(row, col)] = tk[(s, col)];
                }
                for col in 0..o {
                    c.D[j][(row, col)] = tk[(s, nx0 + col)];
                }
                c.lg[j][row] = qp.lbx[k][s] - gk[s];
                c.ug[j][row] = qp.ubx[k][s] - gk[s];
            }
            c.lbu[j].rows_mut(o, nu).copy_from(&qp.lbu[k]);
            c.ubu[j].rows_mut(o, nu).copy_from(&qp.ubu[k]);
        }
    }

    /// The original QP's solution from the condensed one.
    fn expand(&mut self, qp: &OcpQp, sol: &mut OcpQpSolution, full: bool) {
        let n = self.dims.horizon();
        let nb = self.starts.len() - 1;
        let cs = &self.csol;
        for j in 0..nb {
            let (k0, k1) = (self.starts[j], self.starts[j + 1]);
            let nx0 = self.dims.nx[k0];
            let z = self.z.as_mut_slice();
            z[..nx0].copy_from_slice(cs.x[j].as_slice());
            z[nx0..nx0 + cs.u[j].len()].copy_from_slice(cs.u[j].as_slice());
            for k in k0..k1 {
                let (nx, nu, ng) = (self.dims.nx[k], self.dims.nu[k], self.dims.ng[k]);
                let (o, r0) = (self.ou[k], self.rg[k]);
                sol.u[k].copy_from(&cs.u[j].rows(o, nu));
                sol.lam_u[k].copy_from(&cs.lam_u[j].rows(o, nu));
                sol.lam_g[k].copy_from(&cs.lam_g[j].rows(r0, ng));
                if !full {
                    continue;
                }
                sol.s[k].copy_from(&cs.s[j].rows(r0, ng));
                if k == k0 {
                    sol.x[k].copy_from(&cs.x[j]);
                    sol.lam_x[k].copy_from(&cs.lam_x[j]);
                    continue;
                }
                let (tk, gk) = (&self.t[j][k - k0], &self.g[j][k - k0]);
                let e = nx0 + o;
                sol.x[k].copy_from(gk);
                gemv_n(nx, e, 1.0, tk.as_slice(), &z[..e], sol.x[k].as_mut_slice());
                sol.lam_x[k].fill(0.0);
                for (q, &s) in self.xb[k].iter().enumerate() {
                    sol.lam_x[k][s] = cs.lam_g[j][self.rb[k] + q];
                }
            }
            if !full {
                continue;
            }
            sol.pi[k1 - 1].copy_from(&cs.pi[j]);
            // pi_{k-1} = Q x + S'u + q + A'pi_k + lam_x + C'lam_g
            for k in (k0 + 1..k1).rev() {
                let (nx, nx1, nu, ng) = (
                    self.dims.nx[k],
                    self.dims.nx[k + 1],
                    self.dims.nu[k],
                    self.dims.ng[k],
                );
                let (lo, hi) = sol.pi.split_at_mut(k);
                let p = lo[k - 1].as_mut_slice();
                for ((p, q), l) in p.iter_mut().zip(qp.q[k].iter()).zip(sol.lam_x[k].iter()) {
                    *p = q + l;
                }
                gemv_n(nx, nx, 1.0, qp.Q[k].as_slice(), sol.x[k].as_slice(), p);
                gemv_t(nu, nx, 1.0, qp.S[k].as_slice(), sol.u[k].as_slice(), p);
                gemv_t(nx1, nx, 1.0, qp.A[k].as_slice(), hi[0].as_slice(), p);
                gemv_t(ng, nx, 1.0, qp.C[k].as_slice(), sol.lam_g[k].as_slice(), p);
            }
        }
        sol.u[n].copy_from(&cs.u[nb]);
        sol.lam_u[n].copy_from(&cs.lam_u[nb]);
        sol.lam_g[n].copy_from(&cs.lam_g[nb]);
        if full {
            sol.x[n].copy_from(&cs.x[nb]);
            sol.lam_x[n].copy_from(&cs.lam_x[nb]);
            sol.s[n].copy_from(&cs.s[nb]);
        }
    }
}

#[cfg(test)]
#[path = "partial_tests.rs"]
mod tests;
