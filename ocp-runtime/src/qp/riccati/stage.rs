//! Work memory of one stage.

use super::kernels::{gemv_n, gemv_t};

/// Work memory of one stage: copies of its data, Riccati factors and interior-point iterates.
/// Constraint entries are ordered `[u bounds (nu), x bounds (nx), rows (ng)]`.
#[derive(Clone, Debug, Default)]
pub struct Stage {
    pub nx: usize,
    pub nu: usize,
    pub nx1: usize,
    pub ng: usize,
    /// The constraint entries with a finite side, `idx[..nidx]` (the others are never read by
    /// the interior point's loops), set by `load`.
    pub idx: Vec<usize>,
    pub nidx: usize,
    // data
    pub a: Vec<f64>,
    pub bm: Vec<f64>,
    pub at: Vec<f64>,
    pub bt: Vec<f64>,
    pub ct: Vec<f64>,
    pub dt: Vec<f64>,
    pub st: Vec<f64>,
    // Newton-system Hessian blocks
    pub hq: Vec<f64>,
    pub hst: Vec<f64>,
    pub hr: Vec<f64>,
    // Riccati
    pub p: Vec<f64>,
    pub pv: Vec<f64>,
    pub pa: Vec<f64>,
    pub pb: Vec<f64>,
    pub l: Vec<f64>,
    pub wt: Vec<f64>,
    pub y: Vec<f64>,
    pub pe: Vec<f64>,
    pub lp0: Vec<f64>,
    // LQ right-hand side and step
    pub gu: Vec<f64>,
    pub gx: Vec<f64>,
    pub rd: Vec<f64>,
    pub du: Vec<f64>,
    pub dx: Vec<f64>,
    pub dpi: Vec<f64>,
    // iterate
    pub u: Vec<f64>,
    pub x: Vec<f64>,
    pub pi: Vec<f64>,
    // inequalities
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub mlo: Vec<f64>,
    pub mhi: Vec<f64>,
    pub tl: Vec<f64>,
    pub th: Vec<f64>,
    pub ll: Vec<f64>,
    pub lh: Vec<f64>,
    pub dtl: Vec<f64>,
    pub dth: Vec<f64>,
    pub dll: Vec<f64>,
    pub dlh: Vec<f64>,
    pub rl: Vec<f64>,
    pub rh: Vec<f64>,
    pub cv: Vec<f64>,
    pub v: Vec<f64>,
    pub rsu: Vec<f64>,
    pub rsx: Vec<f64>,
    // soft entries: mask, mask of the slack's bound `s >= 0` (absent where `l1 = 0`: then it
    // is implied), weights, slack and its bound's multiplier, their steps, the slack's
    // stationarity residual, and the eliminated Newton system's `w` and `Delta`
    pub ms: Vec<f64>,
    pub mb: Vec<f64>,
    pub w1: Vec<f64>,
    pub w2: Vec<f64>,
    pub ss: Vec<f64>,
    pub ls: Vec<f64>,
    pub dss: Vec<f64>,
    pub dls: Vec<f64>,
    pub rs: Vec<f64>,
    pub sw: Vec<f64>,
    pub sd: Vec<f64>,
    // polishing: active side (-1 lower, 1 upper, 0 none) and the interior-point point
    pub act: Vec<f64>,
    pub bu: Vec<f64>,
    pub bx: Vec<f64>,
    pub bpi: Vec<f64>,
    pub bll: Vec<f64>,
    pub blh: Vec<f64>,
    pub bss: Vec<f64>,
    pub bls: Vec<f64>,
    /// Whether the rows `[D C]` are dense (condensed blocks' rows): their weights then go into
    /// the Hessian by matrix products (`kernels::add_row_weights_dense`), with `rw` as scratch.
    pub dense_rows: bool,
    pub rw: Vec<f64>,
}

impl Stage {
    pub(super) fn new(nx: usize, nu: usize, nx1: usize, ng: usize, first: bool) -> Self {
        let z = |len: usize| vec![0.0; len];
        let nc = nu + nx + ng;
        Self {
            nx,
            nu,
            nx1,
            ng,
            idx: vec![0; nc],
            nidx: 0,
            a: z(nx1 * nx),
            bm: z(nx1 * nu),
            at: z(nx * nx1),
            bt: z(nu * nx1),
            ct: z(nx * ng),
            dt: z(nu * ng),
            st: z(nx * nu),
            hq: z(nx * nx),
            hst: z(nx * nu),
            hr: z(nu * nu),
            p: z(nx * nx),
            pv: z(nx),
            pa: z(nx1 * nx),
            pb: z(nx1 * nu),
            l: z(nu * nu),
            wt: z(nx * nu),
            y: z(nu),
            pe: z(nx1),
            lp0: if first { z(nx * nx) } else { Vec::new() },
            gu: z(nu),
            gx: z(nx),
            rd: z(nx1),
            du: z(nu),
            dx: z(nx),
            dpi: z(nx1),
            u: z(nu),
            x: z(nx),
            pi: z(nx1),
            lo: z(nc),
            hi: z(nc),
            mlo: z(nc),
            mhi: z(nc),
            tl: z(nc),
            th: z(nc),
            ll: z(nc),
            lh: z(nc),
            dtl: z(nc),
            dth: z(nc),
            dll: z(nc),
            dlh: z(nc),
            rl: z(nc),
            rh: z(nc),
            cv: z(nc),
            v: z(nc),
            rsu: z(nu),
            rsx: z(nx),
            ms: z(nc),
            mb: z(nc),
            w1: z(nc),
            w2: z(nc),
            ss: z(nc),
            ls: z(nc),
            dss: z(nc),
            dls: z(nc),
            rs: z(nc),
            sw: z(nc),
            sd: z(nc),
            act: z(nc),
            bu: z(nu),
            bx: z(nx),
            bpi: z(nx1),
            bll: z(nc),
            blh: z(nc),
            bss: z(nc),
            bls: z(nc),
            dense_rows: false,
            rw: z((nx + nu) * ng),
        }
    }

    /// The interior-point iterate (`u, x, pi`, the multipliers `ll, lh`, the slacks and their
    /// multipliers `ss, ls`), each with its copy kept for polishing.
    fn iterate_and_copy(&mut self) -> [(&mut Vec<f64>, &mut Vec<f64>); 7] {
        [
            (&mut self.u, &mut self.bu),
            (&mut self.x, &mut self.bx),
            (&mut self.pi, &mut self.bpi),
            (&mut self.ll, &mut self.bll),
            (&mut self.lh, &mut self.blh),
            (&mut self.ss, &mut self.bss),
            (&mut self.ls, &mut self.bls),
        ]
    }

    /// Keeps a copy of the interior-point iterate.
    pub(super) fn keep_iterate(&mut self) {
        for (z, kept) in self.iterate_and_copy() {
            kept.copy_from_slice(z);
        }
    }

    /// Puts back the iterate kept by [`keep_iterate`](Self::keep_iterate).
    pub(super) fn restore_iterate(&mut self) {
        for (z, kept) in self.iterate_and_copy() {
            z.copy_from_slice(kept);
        }
    }

    /// `out = G [du; dx]` for the constraint entries (`u`, `x`, `D u + C x`).
    pub(super) fn constraint_values(&self, u: &[f64], x: &[f64], out: &mut [f64]) {
        let (m, n, ng) = (self.nu, self.nx, self.ng);
        out[..m].copy_from_slice(u);
        out[m..m + n].copy_from_slice(x);
        let rows = &mut out[m + n..];
        rows.fill(0.0);
        // rows = D u + C x = (D')'u + (C')'x
        gemv_t(m, ng, 1.0, &self.dt, u, rows);
        gemv_t(n, ng, 1.0, &self.ct, x, rows);
    }

    /// `gu += G_u' w`, `gx += G_x' w` for a constraint-space vector `w`.
    pub(super) fn add_gt(&mut self) {
        let (m, n, ng) = (self.nu, self.nx, self.ng);
        let w = &self.v;
        for i in 0..m {
            self.gu[i] += w[i];
        }
        for i in 0..n {
            self.gx[i] += w[m + i];
        }
        gemv_n(m, ng, 1.0, &self.dt, &w[m + n..], &mut self.gu);
        gemv_n(n, ng, 1.0, &self.ct, &w[m + n..], &mut self.gx);
    }
}
