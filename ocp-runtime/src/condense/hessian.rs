//! The condensed Hessian by one backward pass over the stages, in dense blocks, for each group
//! of states and controls that the model does not couple (one robot each, say).
//!
//! With `W_N = Q_N`, `W_k = Q_k + A_k' W_{k+1} A_k` (the cost-to-go of a state step with no
//! control) and `F_k = B_k' W_{k+1} A_k + S_k`, the blocks are `H_{k,k} = R_k + B_k' W_{k+1} B_k`
//! and, for `i > j`, `H_{i,j} = F_i A_{i-1} .. A_{j+1} B_j = L_{i,j} B_j` with
//! `L_{i,j-1} = L_{i,j} A_j`, `L_{j,j-1} = F_j`. The rows `L_{i,j}` of all `i > j` are stacked.
//! Stage by stage, the stack times `[A_j B_j]` gives the next stack and the block column `j` of
//! `H`: `N^2 / 2 NU NX (NX + NU)` multiply-adds in all, the bulk of the work for long horizons.
//! So the stages go in blocks of `p` (`top` down to `top - p + 1`): the rows older than the
//! block (`i > top`) are multiplied once, by
//! `E = [A_top .. A_{top-p+1} | B_top | A_top B_{top-1} | .. | A_top .. A_{top-p+2} B_{top-p+1}]`
//! (`NX x (NX + p NU)`, built along the block at `NX^2 (NX + NU)` per stage), which gives their
//! blocks of `H` in all of the block's columns and the stack after the block; only the rows
//! born inside the block go stage by stage. That divides the quadratic term by about
//! `p (NX + NU) / (NX + p NU)`; `p` is the length that minimises the multiply-adds of the
//! horizon (1 for short horizons, 8 for the chain of masses at `N = 80`).
//!
//! # The factor instead of the Hessian
//!
//! The same pass gives the Cholesky factor of `H` in the reverse stage order, which the dense
//! solver would otherwise compute in `(N NU)^3 / 3` flops. With `P_N = Q_N`,
//! `R_k + B_k' P_{k+1} B_k = D_k D_k'` (Cholesky, `NU x NU`),
//! `K_k = D_k^{-1} (B_k' P_{k+1} A_k + S_k)` and `P_k = Q_k + A_k' P_{k+1} A_k - K_k' K_k` (the
//! Riccati recursion), the control steps' quadratic form is `sum_k |D_k' du_k + K_k dx_k|^2`,
//! so `H = C'C` with `C` block lower triangular, `C_{k,k} = D_k'` and
//! `C_{i,j} = K_i A_{i-1} .. A_{j+1} B_j` for `i > j`: the rows of the stacks above with `F_i`
//! replaced by `K_i`. In the QP's order (within a group, stage `N - 1` first) `C'` is the lower
//! triangular `L` of `H = L L'`: block `(j, i)` of `L` is `C_{i,j}'` and its diagonal blocks
//! are the `D_k`. The recursion adds `NU^3 / 6 + NU^2 NX / 2 + NU NX^2` multiply-adds per stage
//! (the factor and `K_k' K_k`), a few percent of the pass; it needs every `R_k + B_k' P_{k+1} B_k`
//! positive definite, which holds exactly when `H` is.
#![allow(non_snake_case)]

use crate::qp::DenseQp;
use crate::qp::kernels::{potrf, trsv_ln};
use crate::stage::Linearization;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Work memory of the backward pass of one group, allocated once.
struct Group {
    /// The group's states and controls (model indices).
    xs: Vec<usize>,
    us: Vec<usize>,
    /// Whether the group is the whole model in its own order (every state and control, QP
    /// variable `(N - 1 - k) NU + c` for control `c` of stage `k`, every control pair
    /// coupled): then the blocks are copied whole instead of gathered and scattered entry by
    /// entry.
    whole: bool,
    /// Entries `(a, b)` (group indices) of a Hessian block that can be nonzero.
    nz: Vec<(usize, usize)>,
    /// Stages per block.
    p: usize,
    /// The pass's matrices.
    work: Work,
}

/// The matrices of one group's backward pass.
struct Work {
    /// `R_k + B_k' P_{k+1} B_k` and then its Cholesky factor `D_k`, `nu x nu`, column-major
    /// (factor only).
    D: Vec<f64>,
    /// `W_{k+1}`, `nx x nx`.
    W: Mat<f64>,
    /// `[A_k B_k]` on the group, `nx x (nx + nu)`.
    AB: Mat<f64>,
    /// `W_{k+1} [A_k B_k]`.
    M: Mat<f64>,
    /// `[A_k B_k]' W_{k+1} [A_k B_k]`, `(nx + nu) x (nx + nu)`.
    T: Mat<f64>,
    /// `[A_top .. A_j | B_top | A_top B_{top-1} | ..]` of the block, `nx x (nx + p nu)`.
    E: Mat<f64>,
    /// `E`'s product with the next `[A_j B_j]`.
    tmp: Mat<f64>,
    /// The young stacks, rows `L_{i,j}` of the current block's stages `i` (first `nx` columns,
    /// at rows `i nu`) and their block column of `H` (last `nu` columns),
    /// `N nu x (nx + nu)`: one read, one written per stage.
    Y: [Mat<f64>; 2],
    /// The old stacks, rows `L_{i,top}` of the stages before the block (first `nx` columns)
    /// and their blocks of `H` in the block's columns, `N nu x (nx + p nu)`: one read, one
    /// written per block.
    O: [Mat<f64>; 2],
}

/// Work memory of the backward passes, allocated once.
pub(super) struct HessianWork {
    groups: Vec<Group>,
    /// Whether each group's controls are QP variables `offset + (N - 1 - k) nu + a` of their
    /// own (control `us[a]` of stage `k`), so that the group's factor is lower triangular.
    factor_ready: bool,
}

impl HessianWork {
    /// For a horizon of `n` stages and the groups `(states, controls)` of a model with `NX`
    /// states and `NU` controls whose control `c` of stage `k` is the QP variable
    /// `col[k NU + c]`; `hp(a, b)` tells whether controls `a` and `b` of one stage can be
    /// coupled. Blocks of `block` stages if given, else of the length that needs the fewest
    /// multiply-adds.
    pub fn new<const NX: usize, const NU: usize>(
        n: usize,
        groups: &[(Vec<usize>, Vec<usize>)],
        col: &[usize],
        hp: impl Fn(usize, usize) -> bool,
        block: Option<usize>,
    ) -> Self {
        let reversed = (0..n * NU).all(|i| col[i] == (n - 1 - i / NU) * NU + i % NU);
        let contiguous = |us: &[usize]| {
            let offset = (0..n * us.len())
                .map(|i| col[(i / us.len()) * NU + us[i % us.len()]])
                .min()
                .unwrap_or(0);
            (0..n).all(|k| {
                us.iter()
                    .enumerate()
                    .all(|(a, &c)| col[k * NU + c] == offset + (n - 1 - k) * us.len() + a)
            })
        };
        let factor_ready = groups.iter().all(|(_, us)| contiguous(us));
        let groups = groups
            .iter()
            .map(|(xs, us)| {
                let (nx, nu) = (xs.len(), us.len());
                let nz: Vec<_> = (0..nu)
                    .flat_map(|a| (0..nu).map(move |b| (a, b)))
                    .filter(|&(a, b)| hp(us[a], us[b]))
                    .collect();
                let whole = reversed
                    && nx == NX
                    && nu == NU
                    && nz.len() == nu * nu
                    && xs.iter().enumerate().all(|(i, &x)| i == x)
                    && us.iter().enumerate().all(|(i, &u)| i == u);
                let p = block.unwrap_or_else(|| block_length(n, nx, nu)).max(1);
                Group {
                    xs: xs.clone(),
                    us: us.clone(),
                    whole,
                    nz,
                    p,
                    work: Work {
                        D: vec![0.0; nu * nu],
                        W: Mat::zeros(nx, nx),
                        AB: Mat::zeros(nx, nx + nu),
                        M: Mat::zeros(nx, nx + nu),
                        T: Mat::zeros(nx + nu, nx + nu),
                        E: Mat::zeros(nx, nx + p * nu),
                        tmp: Mat::zeros(nx, nx + nu),
                        Y: [Mat::zeros(n * nu, nx + nu), Mat::zeros(n * nu, nx + nu)],
                        O: [
                            Mat::zeros(n * nu, nx + p * nu),
                            Mat::zeros(n * nu, nx + p * nu),
                        ],
                    },
                }
            })
            .collect();
        Self {
            groups,
            factor_ready,
        }
    }

    /// Whether [`factor`](Self::factor) can be used: each group's controls have QP variables
    /// of their own, stage `N - 1` first.
    pub fn factor_ready(&self) -> bool {
        self.factor_ready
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
            g.run(lin, col, &mut qp.H, false);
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

    /// Writes the lower triangular `L` with `H = L L'` of the condensed Hessian of `lin` into
    /// `l`, in the QP's order (see the module docs); nothing outside the diagonal blocks and
    /// nothing above the diagonal is written. Returns `false` if `H` is not positive definite
    /// (to rounding error) or not finite; `l` is then partly written.
    pub fn factor<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        col: &[usize],
        l: &mut Mat<f64>,
    ) -> bool {
        debug_assert!(self.factor_ready);
        self.groups.iter_mut().all(|g| g.run(lin, col, l, true))
    }
}

impl Group {
    /// The pass of the group: the blocks of `H` into `out` (both triangles of the diagonal
    /// blocks, the lower triangle elsewhere), or if `factor` those of `L`. Returns `false` if
    /// the factor does not exist.
    fn run<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        col: &[usize],
        out: &mut Mat<f64>,
        factor: bool,
    ) -> bool {
        let n = lin.A.len();
        let p = self.p;
        let g = Layout {
            xs: &self.xs,
            us: &self.us,
            nx: self.xs.len(),
            nu: self.us.len(),
            whole: self.whole,
            nz: &self.nz,
            factor,
            n,
            col,
        };
        let work = &mut self.work;
        load(&mut work.W, 0, &lin.Q[n], g.xs, g.xs, g.whole);
        // `yc`, `oc`: which of the two young and old stacks holds the current rows.
        let (mut yc, mut oc) = (0, 0);
        for j in (0..n).rev() {
            let s = Step::new(n, j, p, g.nx, g.nu);
            work.products(lin, &g, &s);
            if !work.diagonal(lin, &g, j, out) {
                return false;
            }
            work.extend(&g, &s);
            work.young::<NU>(&g, &s, yc, out);
            if j > 0 {
                work.head(lin, &g, j, 1 - yc);
            }
            yc = 1 - yc;
            if s.l + 1 < p && j > 0 {
                continue;
            }
            work.old::<NU>(&g, &s, oc, yc, out);
            oc = 1 - oc;
        }
        true
    }
}

/// Where stage `j` sits in its block, and the columns of `[A_j B_j]` its products need.
struct Step {
    j: usize,
    /// Stage `j` is the `l`-th of its block, which starts at stage `top`.
    l: usize,
    top: usize,
    /// The products use the columns `all..all + w` of `[A_j B_j]`: at stage 0 only the
    /// products with `B_0` are needed.
    all: usize,
    w: usize,
    /// Whether the block has one stage (its last): it uses `[A_j B_j]` itself as `E`.
    single: bool,
}

impl Step {
    /// Stage `j` of a horizon of `n` stages in blocks of `p`, for `nx` states and `nu` controls.
    #[inline]
    fn new(n: usize, j: usize, p: usize, nx: usize, nu: usize) -> Self {
        let l = (n - 1 - j) % p;
        let all = if j > 0 { 0 } else { nx };
        Step {
            j,
            l,
            top: j + l,
            all,
            w: nx + nu - all,
            single: l == 0 && (p == 1 || j == 0),
        }
    }
}

impl Work {
    /// Loads `[A_j B_j]` and forms `M = W_{j+1} [A_j B_j]` and `T = [A_j B_j]' M`, in the
    /// columns the stage needs.
    fn products<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        g: &Layout,
        s: &Step,
    ) {
        let (all, w) = (s.all, s.w);
        load(&mut self.AB, 0, &lin.A[s.j], g.xs, g.xs, g.whole);
        load(&mut self.AB, g.nx, &lin.B[s.j], g.xs, g.us, g.whole);
        let AB = self.AB.as_ref();
        matmul(
            self.M.as_mut().subcols_mut(all, w),
            Accum::Replace,
            self.W.as_ref(),
            AB.subcols(all, w),
            1.0,
            Par::Seq,
        );
        // All of it, though symmetric: at these sizes the lower triangle alone
        // (faer's triangular product) is no faster, and the full `W` it gives needs no
        // mirroring.
        matmul(
            self.T.as_mut().submatrix_mut(all, all, w, w),
            Accum::Replace,
            AB.subcols(all, w).transpose(),
            self.M.as_ref().subcols(all, w),
            1.0,
            Par::Seq,
        );
    }

    /// Writes the diagonal block of stage `j`, `H_{j,j} = R_j + B_j' W_{j+1} B_j` or with
    /// `g.factor` its Cholesky factor `D_j` (kept in `D`). Returns `false` if the factor does
    /// not exist.
    fn diagonal<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        g: &Layout,
        j: usize,
        out: &mut Mat<f64>,
    ) -> bool {
        let (nx, nu, us, col) = (g.nx, g.nu, g.us, g.col);
        let T = self.T.as_ref();
        if !g.factor {
            for &(a, b) in g.nz {
                let v =
                    lin.R[j][(us[a], us[b])] + 0.5 * (T[(nx + a, nx + b)] + T[(nx + b, nx + a)]);
                let (ia, jb) = (col[j * NU + us[a]], col[j * NU + us[b]]);
                out[(ia, jb)] = v;
            }
            return true;
        }
        // D_j D_j' = R_j + B_j' P_{j+1} B_j, symmetrised; a pivot that is not finite or lost to
        // rounding (below `EPSILON` of its diagonal entry) means no factor.
        let D = &mut self.D;
        let mut diag = [0.0; NU];
        for b in 0..nu {
            for a in b..nu {
                D[b * nu + a] =
                    lin.R[j][(us[a], us[b])] + 0.5 * (T[(nx + a, nx + b)] + T[(nx + b, nx + a)]);
            }
            diag[b] = D[b * nu + b];
        }
        if !potrf(nu, D)
            || (0..nu).any(|a| {
                let d = D[a * nu + a];
                !d.is_finite() || d * d <= f64::EPSILON * diag[a].abs()
            })
        {
            return false;
        }
        for b in 0..nu {
            for a in b..nu {
                out[(col[j * NU + us[a]], col[j * NU + us[b]])] = D[b * nu + a];
            }
        }
        true
    }

    /// Extends the block's
    /// `E = [A_top .. A_j | B_top | A_top B_{top-1} | .. | A_top .. A_{j+1} B_j]` by stage `j`.
    /// A block of one stage (its last) uses `[A_j B_j]` itself.
    fn extend(&mut self, g: &Layout, s: &Step) {
        let (nx, nu) = (g.nx, g.nu);
        if s.l == 0 && !s.single {
            self.E
                .as_mut()
                .subcols_mut(0, nx + nu)
                .copy_from(self.AB.as_ref());
        } else if s.l > 0 {
            matmul(
                self.tmp.as_mut().subcols_mut(s.all, s.w),
                Accum::Replace,
                self.E.as_ref().subcols(0, nx),
                self.AB.as_ref().subcols(s.all, s.w),
                1.0,
                Par::Seq,
            );
            let (E, tmp) = (&mut self.E, self.tmp.as_ref());
            if s.j > 0 {
                E.as_mut().subcols_mut(0, nx).copy_from(tmp.subcols(0, nx));
            }
            E.as_mut()
                .subcols_mut(nx + s.l * nu, nu)
                .copy_from(tmp.subcols(nx, nu));
        }
    }

    /// The young rows `L_{i,j}`, top >= i > j, from the young stack `Y[yc]` into the other one,
    /// and their blocks of `H` (or `L`) into `out`.
    fn young<const NU: usize>(&mut self, g: &Layout, s: &Step, yc: usize, out: &mut Mat<f64>) {
        if s.l == 0 {
            return;
        }
        let [Y0, Y1] = &mut self.Y;
        let (src, dst) = if yc == 0 { (&*Y0, Y1) } else { (&*Y1, Y0) };
        let (r0, m) = ((s.j + 1) * g.nu, s.l * g.nu);
        matmul(
            dst.as_mut().submatrix_mut(r0, s.all, m, s.w),
            Accum::Replace,
            src.as_ref().submatrix(r0, 0, m, g.nx),
            self.AB.as_ref().subcols(s.all, s.w),
            1.0,
            Par::Seq,
        );
        g.put::<NU>(out, dst, g.nx, s.j, r0, m);
    }

    /// For stage `j > 0`: `F_j = B_j' W_{j+1} A_j + S_j` heads the next young stack `Y[dst]`
    /// (`K_j = D_j^{-1} F_j` for the factor), and `W` becomes
    /// `W_j = Q_j + A_j' W_{j+1} A_j` (`P_j`, less `K_j' K_j`).
    fn head<const NX: usize, const NU: usize, const NC: usize, const NT: usize>(
        &mut self,
        lin: &Linearization<NX, NU, NC, NT>,
        g: &Layout,
        j: usize,
        dst: usize,
    ) {
        let (xs, us, nx, nu) = (g.xs, g.us, g.nx, g.nu);
        let dst = &mut self.Y[dst];
        let S = &lin.S[j];
        for (x, &sx) in xs.iter().enumerate() {
            let t = &self.T.col_as_slice(x)[nx..nx + nu];
            let f = &mut dst.col_as_slice_mut(x)[j * nu..(j + 1) * nu];
            for (a, &sa) in us.iter().enumerate() {
                f[a] = t[a] + S[(sa, sx)];
            }
            if g.factor {
                trsv_ln(nu, &self.D, f);
            }
        }
        let Q = &lin.Q[j];
        for y in 0..nx {
            let t = &self.T.col_as_slice(y)[..nx];
            let w = &mut self.W.col_as_slice_mut(y)[..nx];
            if g.whole {
                let q = &Q.as_slice()[y * NX..(y + 1) * NX];
                for ((w, &q), &t) in w.iter_mut().zip(q).zip(t) {
                    *w = q + t;
                }
            } else {
                for (x, (w, &t)) in w.iter_mut().zip(t).enumerate() {
                    *w = Q[(xs[x], xs[y])] + t;
                }
            }
        }
        if g.factor {
            let K = dst.as_ref().submatrix(j * nu, 0, nu, nx);
            matmul(
                self.W.as_mut(),
                Accum::Add,
                K.transpose(),
                K,
                -1.0,
                Par::Seq,
            );
        }
    }

    /// At the end of the block: the old rows `L_{i,top}`, i > top, of the old stack `O[oc]`
    /// times `E` at once give their blocks of `H` in the block's columns and, but for the last
    /// block, the next old stack, which the young rows of the young stack `Y[yc]` complete.
    fn old<const NU: usize>(
        &mut self,
        g: &Layout,
        s: &Step,
        oc: usize,
        yc: usize,
        out: &mut Mat<f64>,
    ) {
        let (nx, nu, l, top) = (g.nx, g.nu, s.l, s.top);
        let [O0, O1] = &mut self.O;
        let (src, dst) = if oc == 0 { (&*O0, O1) } else { (&*O1, O0) };
        let (r0, m, width) = ((top + 1) * nu, (g.n - 1 - top) * nu, nx + (l + 1) * nu);
        if m > 0 {
            let all = s.all;
            matmul(
                dst.as_mut().submatrix_mut(r0, all, m, width - all),
                Accum::Replace,
                src.as_ref().submatrix(r0, 0, m, nx),
                if s.single { &self.AB } else { &self.E }
                    .as_ref()
                    .subcols(all, width - all),
                1.0,
                Par::Seq,
            );
            for b in 0..=l {
                g.put::<NU>(out, dst, nx + b * nu, top - b, r0, m);
            }
        }
        if s.j > 0 {
            let young = &self.Y[yc];
            let rows = (l + 1) * nu;
            dst.as_mut()
                .submatrix_mut(s.j * nu, 0, rows, nx)
                .copy_from(young.as_ref().submatrix(s.j * nu, 0, rows, nx));
        }
    }
}

/// A group's variables, and where the blocks of its stacks go in `H` or `L`.
struct Layout<'a> {
    /// The group's states and controls (model indices), and their numbers.
    xs: &'a [usize],
    us: &'a [usize],
    nx: usize,
    nu: usize,
    whole: bool,
    nz: &'a [(usize, usize)],
    /// Whether the stacks hold rows of the factor (every entry of a block can be nonzero).
    factor: bool,
    /// The horizon.
    n: usize,
    col: &'a [usize],
}

impl Layout<'_> {
    /// Rows `r0..r0 + m` (the blocks of stages `i > j`, `nu` rows each) of the `nu` columns
    /// from `c0` of `src` are the blocks `H_{i,j}` (or `C_{i,j}`): written, transposed, below
    /// the diagonal, where the QP's order (stage `j` after the later stages `i`) puts them.
    fn put<const NU: usize>(
        &self,
        h: &mut Mat<f64>,
        src: &Mat<f64>,
        c0: usize,
        j: usize,
        r0: usize,
        m: usize,
    ) {
        let nu = self.nu;
        if self.whole {
            // Block (j, i) of the output: column `(N - 1 - i) NU + a`, rows from
            // `(N - 1 - j) NU`, is row `i NU + a` of the stack.
            let row = (self.n - 1 - j) * NU;
            let cols: [&[f64]; NU] = core::array::from_fn(|b| src.col_as_slice(c0 + b));
            for si in r0..r0 + m {
                let (i, a) = (si / NU, si % NU);
                let dst = &mut h.col_as_slice_mut((self.n - 1 - i) * NU + a)[row..row + NU];
                for (d, c) in dst.iter_mut().zip(&cols) {
                    *d = c[si];
                }
            }
            return;
        }
        let mut put = |a: usize, b: usize| {
            let v = &src.col_as_slice(c0 + b)[r0..r0 + m];
            let row = self.col[j * NU + self.us[b]];
            for (i, &x) in (r0 / nu..).zip(v.iter().skip(a).step_by(nu)) {
                h[(row, self.col[i * NU + self.us[a]])] = x;
            }
        };
        if self.factor {
            for a in 0..nu {
                for b in 0..nu {
                    put(a, b);
                }
            }
        } else {
            for &(a, b) in self.nz {
                put(a, b);
            }
        }
    }
}

/// The number of stages per block that needs the fewest multiply-adds for a horizon of `n`
/// stages, `nx` states and `nu` controls (see [`Group`]).
fn block_length(n: usize, nx: usize, nu: usize) -> usize {
    let cost = |p: usize| -> usize {
        let mut c = 0;
        for j in (0..n).rev() {
            let l = (n - 1 - j) % p;
            let top = j + l;
            // The young rows and the product that extends E.
            c += l * nu * nx * (nx + nu) + usize::from(l > 0) * nx * nx * (nx + nu);
            if l + 1 == p || j == 0 {
                c += (n - 1 - top) * nu * nx * (nx + (l + 1) * nu);
            }
        }
        c
    };
    (1..=MAX_BLOCK).min_by_key(|&p| cost(p)).unwrap_or(1)
}

/// The longest block considered.
const MAX_BLOCK: usize = 8;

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
