//! The condensed Hessian by one backward pass over the stages, in dense blocks, for each group
//! of states and controls that the model does not couple (one robot each, say).
//!
//! With `W_N = Q_N`, `W_k = Q_k + A_k' W_{k+1} A_k` (the cost-to-go of a state step with no
//! control) and `F_k = B_k' W_{k+1} A_k + S_k`, the blocks are `H_{k,k} = R_k + B_k' W_{k+1} B_k`
//! and, for `i > j`, `H_{i,j} = F_i A_{i-1} .. A_{j+1} B_j = L_{i,j} B_j` with
//! `L_{i,j-1} = L_{i,j} A_j`, `L_{j,j-1} = F_j`. The rows `L_{i,j}` of all `i > j` are stacked,
//! so stage `j` costs one product of the `(N - 1 - j) NU x NX` stack with `[A_j B_j]` (the next
//! stack and the block column `j` of `H` at once) and two of `NX x (NX + NU)` blocks for `W`,
//! `F` and `H_{j,j}`.
#![allow(non_snake_case)]

use crate::qp::DenseQp;
use crate::stage::Linearization;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Work memory of the backward pass of one group, allocated once.
struct Group {
    /// The group's states and controls (model indices).
    xs: Vec<usize>,
    us: Vec<usize>,
    /// Whether the group is the whole model in its own order (every state and control, QP
    /// variable `k NU + c` for control `c` of stage `k`, every control pair coupled): then the
    /// blocks are copied whole instead of gathered and scattered entry by entry.
    whole: bool,
    /// Entries `(a, b)` (group indices) of a Hessian block that can be nonzero.
    nz: Vec<(usize, usize)>,
    /// `W_{k+1}`, `nx x nx`.
    W: Mat<f64>,
    /// `[A_k B_k]` on the group, `nx x (nx + nu)`.
    AB: Mat<f64>,
    /// `W_{k+1} [A_k B_k]`.
    M: Mat<f64>,
    /// `[A_k B_k]' W_{k+1} [A_k B_k]`, `(nx + nu) x (nx + nu)`.
    T: Mat<f64>,
    /// The two stacks of rows `L_{i,j}` (first `nx` columns, at rows `i nu`) and the block
    /// column of `H` (last `nu` columns), `N nu x (nx + nu)`: one read, one written per stage.
    L: [Mat<f64>; 2],
}

/// Work memory of the backward passes, allocated once.
pub(super) struct HessianWork {
    groups: Vec<Group>,
}

impl HessianWork {
    /// For a horizon of `n` stages and the groups `(states, controls)` of a model with `NX`
    /// states and `NU` controls whose control `c` of stage `k` is the QP variable
    /// `col[k NU + c]`; `hp(a, b)` tells whether controls `a` and `b` of one stage can be
    /// coupled.
    pub fn new<const NX: usize, const NU: usize>(
        n: usize,
        groups: &[(Vec<usize>, Vec<usize>)],
        col: &[usize],
        hp: impl Fn(usize, usize) -> bool,
    ) -> Self {
        let identity = col.iter().enumerate().all(|(i, &c)| i == c);
        let groups = groups
            .iter()
            .map(|(xs, us)| {
                let (nx, nu) = (xs.len(), us.len());
                let nz: Vec<_> = (0..nu)
                    .flat_map(|a| (0..nu).map(move |b| (a, b)))
                    .filter(|&(a, b)| hp(us[a], us[b]))
                    .collect();
                let whole = identity
                    && nx == NX
                    && nu == NU
                    && nz.len() == nu * nu
                    && xs.iter().enumerate().all(|(i, &x)| i == x)
                    && us.iter().enumerate().all(|(i, &u)| i == u);
                Group {
                    xs: xs.clone(),
                    us: us.clone(),
                    whole,
                    nz,
                    W: Mat::zeros(nx, nx),
                    AB: Mat::zeros(nx, nx + nu),
                    M: Mat::zeros(nx, nx + nu),
                    T: Mat::zeros(nx + nu, nx + nu),
                    L: [Mat::zeros(n * nu, nx + nu), Mat::zeros(n * nu, nx + nu)],
                }
            })
            .collect();
        Self { groups }
    }

    /// Writes the condensed Hessian of `lin` into `qp.H`, control `c` of stage `k` at the QP
    /// variable `col[k NU + c]`, the diagonal blocks of `H` of sizes `blocks` (nothing outside
    /// them is written): the lower triangle, which is all the dense solver reads, and the upper
    /// one too if `full`.
    pub fn run<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        col: &[usize],
        blocks: &[usize],
        full: bool,
        qp: &mut DenseQp,
    ) {
        for g in &mut self.groups {
            g.run(lin, col, qp);
        }
        if !full {
            return;
        }
        let mut start = 0;
        for &size in blocks {
            mirror(&mut qp.H, start, size);
            start += size;
        }
    }
}

impl Group {
    fn run<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        col: &[usize],
        qp: &mut DenseQp,
    ) {
        let n = lin.A.len();
        let (nx, nu) = (self.xs.len(), self.us.len());
        let (xs, us) = (&self.xs[..], &self.us[..]);
        let whole = self.whole;
        load(&mut self.W, 0, &lin.Q[n], xs, xs, whole);
        let mut cur = 0;
        for j in (0..n).rev() {
            load(&mut self.AB, 0, &lin.A[j], xs, xs, whole);
            load(&mut self.AB, nx, &lin.B[j], xs, us, whole);
            let AB = self.AB.as_ref();
            let all = if j > 0 { 0 } else { nx };
            matmul(
                self.M.as_mut().subcols_mut(all, nx + nu - all),
                Accum::Replace,
                self.W.as_ref(),
                AB.subcols(all, nx + nu - all),
                1.0,
                Par::Seq,
            );
            // At stage 0 only B_0' W_1 B_0 is needed.
            matmul(
                self.T
                    .as_mut()
                    .submatrix_mut(all, all, nx + nu - all, nx + nu - all),
                Accum::Replace,
                AB.subcols(all, nx + nu - all).transpose(),
                self.M.as_ref().subcols(all, nx + nu - all),
                1.0,
                Par::Seq,
            );
            let T = self.T.as_ref();
            // H_{j,j} = R_j + B_j' W_{j+1} B_j, symmetrised.
            for &(a, b) in &self.nz {
                let v =
                    lin.R[j][(us[a], us[b])] + 0.5 * (T[(nx + a, nx + b)] + T[(nx + b, nx + a)]);
                let (ia, jb) = (col[j * NU + us[a]], col[j * NU + us[b]]);
                qp.H[(ia, jb)] = v;
            }
            let [L0, L1] = &mut self.L;
            let (src, dst) = if cur == 0 { (&*L0, L1) } else { (&*L1, L0) };
            if j + 1 < n {
                let (r0, m) = ((j + 1) * nu, (n - 1 - j) * nu);
                matmul(
                    dst.as_mut().submatrix_mut(r0, all, m, nx + nu - all),
                    Accum::Replace,
                    src.as_ref().submatrix(r0, 0, m, nx),
                    AB.subcols(all, nx + nu - all),
                    1.0,
                    Par::Seq,
                );
                // The lower triangle only, a column at a time; `mirror` fills the upper one.
                if whole {
                    // QP rows `i NU + a` are the stack's rows.
                    for b in 0..nu {
                        let h = &dst.col_as_slice(nx + b)[r0..r0 + m];
                        qp.H.col_as_slice_mut(j * nu + b)[r0..r0 + m].copy_from_slice(h);
                    }
                }
                for &(a, b) in self.nz.iter().filter(|_| !whole) {
                    let h = &dst.col_as_slice(nx + b)[r0..];
                    let hc = qp.H.col_as_slice_mut(col[j * NU + us[b]]);
                    for (i, &v) in (j + 1..n).zip(h.iter().skip(a).step_by(nu)) {
                        hc[col[i * NU + us[a]]] = v;
                    }
                }
            }
            if j > 0 {
                // F_j = B_j' W_{j+1} A_j + S_j heads the next stack; W_j = Q_j + A_j' W_{j+1} A_j.
                for (x, &sx) in xs.iter().enumerate() {
                    let (t, s) = (&T.col(x), lin.S[j].column(sx));
                    let f = &mut dst.col_as_slice_mut(x)[j * nu..(j + 1) * nu];
                    for (a, &sa) in us.iter().enumerate() {
                        f[a] = t[nx + a] + s[sa];
                    }
                }
                load(&mut self.W, 0, &lin.Q[j], xs, xs, whole);
                for y in 0..nx {
                    let t = T.col(y);
                    let w = self.W.col_as_slice_mut(y);
                    for x in 0..nx {
                        w[x] += t[x];
                    }
                }
                cur = 1 - cur;
            }
        }
    }
}

/// Columns `c0..` of `dst` (rows from 0) become `m[rows, cols]`; all of `m`, column by column,
/// if `whole`.
fn load<const R: usize, const C: usize>(
    dst: &mut Mat<f64>,
    c0: usize,
    m: &nalgebra::SMatrix<f64, R, C>,
    rows: &[usize],
    cols: &[usize],
    whole: bool,
) {
    if whole {
        for (y, src) in m.as_slice().chunks_exact(R).enumerate() {
            dst.col_as_slice_mut(c0 + y)[..R].copy_from_slice(src);
        }
        return;
    }
    for (y, &sy) in cols.iter().enumerate() {
        let (src, d) = (m.column(sy), dst.col_as_slice_mut(c0 + y));
        rows.iter()
            .zip(d.iter_mut())
            .for_each(|(&sx, v)| *v = src[sx]);
    }
}

/// Copies the lower triangle of the diagonal block `start..start + size` of `h` to its upper
/// triangle, in tiles that keep the strided reads in cache.
fn mirror(h: &mut Mat<f64>, start: usize, size: usize) {
    const TILE: usize = 8;
    for c0 in (start..start + size).step_by(TILE) {
        let c1 = (c0 + TILE).min(start + size);
        for r0 in (c0..start + size).step_by(TILE) {
            let r1 = (r0 + TILE).min(start + size);
            // Entries (r, c) with r > c, r in r0..r1, c in c0..c1, go to (c, r).
            for r in r0..r1 {
                for c in c0..c1.min(r) {
                    let v = h[(r, c)];
                    h[(c, r)] = v;
                }
            }
        }
    }
}
