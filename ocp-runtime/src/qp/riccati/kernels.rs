//! Small dense kernels on column-major slices (leading dimension = number of rows).
//!
//! Written for the sizes of the stage blocks (tens of rows): no packing, the inner loops run
//! down contiguous columns (axpy form, so they vectorise without reassociating sums), four
//! columns of the left factor at a time so each column of the result is loaded and stored once
//! per four rank-1 updates. Matrix products from about `8 x 8 x 8` on go to faer, whose
//! runtime-dispatched SIMD kernels (AVX2 + FMA here) measure 2-6x faster at these sizes
//! (`12^3`: 3.1 against 18.8 GFLOP/s, `33^3`: 10.9 against 30.8, `33 x 3 x 33`: 10.9
//! against 23.9).
//!
//! The loops of the kernels run inside [`simd`]: compiled once more for AVX2 with FMA and
//! chosen at run time where the CPU has them (as faer's kernels are), they vectorise four wide
//! with fused multiply-adds instead of the two wide of the baseline `x86_64` target.

use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::{Accum, MatMut, MatRef, Par};

/// Products of at least this many multiply-adds go to faer.
const FAER_MIN: usize = 512;
/// From this size on a product of which only the lower triangle is needed computes only that
/// (at `33^3` 1.2x faster than the whole product; below about 20 slower).
const TRIANGULAR_MIN: usize = 24;

/// `simd!(Out; v: T, ... => body)` evaluates `body` (of type `Out`, with the variables `v`
/// moved in; `'a` is the lifetime of borrowed ones) compiled for the best instruction set the
/// CPU offers (AVX2 with FMA on `x86_64` where present, else the baseline), chosen at run time:
/// the loops of `body`, and the `#[inline(always)]` functions it calls, vectorise for that set.
/// (A closure handed to the dispatch is not inlined into it, hence the struct.)
macro_rules! simd {
    ($out:ty; $($v:ident: $t:ty),* => $body:expr) => {{
        struct Op<'a> {
            $($v: $t,)*
            _life: ::core::marker::PhantomData<&'a ()>,
        }
        impl pulp::WithSimd for Op<'_> {
            type Output = $out;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> $out {
                let Op { $($v,)* .. } = self;
                $body
            }
        }
        pulp::Arch::new().dispatch(Op { $($v,)* _life: ::core::marker::PhantomData })
    }};
}

/// Makes faer's matrix-multiply backend create its per-thread packing buffers now.
pub fn warm_up_thread() {
    let a = vec![0.0; 32 * 32];
    let mut c = vec![0.0; 32 * 32];
    gemm_nn(32, 32, 32, 1.0, &a, &a, &mut c, false);
    gemm_nn(32, 32, 32, 1.0, &a, &a, &mut c, true);
}

/// `c[m x n] += alpha * a[m x k] * b[k x n]`; with `lower`, only the entries `i >= j` of `c`
/// (then `m == n`).
#[allow(clippy::too_many_arguments)]
pub fn gemm_nn(
    m: usize,
    n: usize,
    k: usize,
    alpha: f64,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    lower: bool,
) {
    debug_assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    if m * n * k >= FAER_MIN && n > 1 {
        // faer's kernels (runtime-dispatched SIMD with FMA) are 2-4x faster from about
        // 12 x 12 x 12 on; they compute the whole product, of which `lower` reads the lower half
        let av = MatRef::from_column_major_slice(&a[..m * k], m, k);
        let bv = MatRef::from_column_major_slice(&b[..k * n], k, n);
        let cv = MatMut::from_column_major_slice_mut(&mut c[..m * n], m, n);
        if lower && m >= TRIANGULAR_MIN {
            let (r, l) = (BlockStructure::Rectangular, BlockStructure::TriangularLower);
            triangular::matmul(cv, l, Accum::Add, av, r, bv, r, alpha, Par::Seq);
        } else {
            matmul(cv, Accum::Add, av, bv, alpha, Par::Seq);
        }
        return;
    }
    simd!((); m: usize, n: usize, k: usize, alpha: f64, a: &'a [f64], b: &'a [f64], c: &'a mut [f64], lower: bool
        => gemm_loops(m, n, k, alpha, a, b, c, lower));
}

/// The loops of [`gemm_nn`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn gemm_loops(
    m: usize,
    n: usize,
    k: usize,
    alpha: f64,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    lower: bool,
) {
    for j in 0..n {
        let i0 = if lower { j } else { 0 };
        let cj = &mut c[j * m + i0..j * m + m];
        let bj = &b[j * k..j * k + k];
        let mut p = 0;
        while p + 4 <= k {
            let (b0, b1, b2, b3) = (
                alpha * bj[p],
                alpha * bj[p + 1],
                alpha * bj[p + 2],
                alpha * bj[p + 3],
            );
            let a0 = &a[p * m + i0..p * m + m];
            let a1 = &a[(p + 1) * m + i0..(p + 1) * m + m];
            let a2 = &a[(p + 2) * m + i0..(p + 2) * m + m];
            let a3 = &a[(p + 3) * m + i0..(p + 3) * m + m];
            for ((((c, x0), x1), x2), x3) in cj.iter_mut().zip(a0).zip(a1).zip(a2).zip(a3) {
                *c = x3.mul_add(b3, x2.mul_add(b2, x1.mul_add(b1, x0.mul_add(b0, *c))));
            }
            p += 4;
        }
        while p < k {
            let b0 = alpha * bj[p];
            let a0 = &a[p * m + i0..p * m + m];
            for (c, x0) in cj.iter_mut().zip(a0) {
                *c = x0.mul_add(b0, *c);
            }
            p += 1;
        }
    }
}

/// `y[m] += alpha * a[m x n] * x[n]`.
pub fn gemv_n(m: usize, n: usize, alpha: f64, a: &[f64], x: &[f64], y: &mut [f64]) {
    gemm_nn(m, 1, n, alpha, a, x, y, false);
}

/// `y[n] += alpha * a[m x n]' * x[m]` (dot products with four partial sums).
pub fn gemv_t(m: usize, n: usize, alpha: f64, a: &[f64], x: &[f64], y: &mut [f64]) {
    simd!((); m: usize, n: usize, alpha: f64, a: &'a [f64], x: &'a [f64], y: &'a mut [f64] => {
        for (j, yj) in y.iter_mut().enumerate().take(n) {
            *yj += alpha * dot(&a[j * m..j * m + m], &x[..m]);
        }
    })
}

/// `x . y` with four partial sums.
#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for i in 0..4 {
            s[i] = a[i].mul_add(b[i], s[i]);
        }
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for (a, b) in xr.iter().zip(yr) {
        t = a.mul_add(*b, t);
    }
    t
}

/// `t[n x m] = a[m x n]'`.
pub fn transpose(m: usize, n: usize, a: &[f64], t: &mut [f64]) {
    for j in 0..n {
        for i in 0..m {
            t[i * n + j] = a[j * m + i];
        }
    }
}

/// Copies the strictly lower triangle of the `n x n` matrix `a` to its upper triangle.
pub fn symmetrize(n: usize, a: &mut [f64]) {
    for j in 0..n {
        for i in j + 1..n {
            a[i * n + j] = a[j * n + i];
        }
    }
}

/// In-place Cholesky factorisation `a = L L'` of the lower triangle of the `n x n` matrix `a`
/// (the strictly upper triangle is left as it is). `false` if a pivot is not positive.
pub fn potrf(n: usize, a: &mut [f64]) -> bool {
    simd!(bool; n: usize, a: &'a mut [f64] => potrf_loops(n, a))
}

#[inline(always)]
fn potrf_loops(n: usize, a: &mut [f64]) -> bool {
    for j in 0..n {
        // column j: a[j.., j] -= sum_{p<j} L[j.., p] L[j, p]
        for p in 0..j {
            let ljp = a[p * n + j];
            let (left, right) = a.split_at_mut(j * n);
            let colp = &left[p * n + j..p * n + n];
            for (c, l) in right[j..n].iter_mut().zip(colp) {
                *c -= l * ljp;
            }
        }
        let d = a[j * n + j];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        let inv = 1.0 / d;
        a[j * n + j] = d;
        for c in &mut a[j * n + j + 1..j * n + n] {
            *c *= inv;
        }
    }
    true
}

/// Solves `L y = b` in place (`L` the lower Cholesky factor of [`potrf`]).
pub fn trsv_ln(n: usize, l: &[f64], b: &mut [f64]) {
    simd!((); n: usize, l: &'a [f64], b: &'a mut [f64] => {
        for j in 0..n {
            let v = b[j] / l[j * n + j];
            b[j] = v;
            let (_, rest) = b.split_at_mut(j + 1);
            for (bi, li) in rest[..n - j - 1].iter_mut().zip(&l[j * n + j + 1..j * n + n]) {
                *bi -= li * v;
            }
        }
    })
}

/// Solves `L' y = b` in place.
pub fn trsv_lt(n: usize, l: &[f64], b: &mut [f64]) {
    simd!((); n: usize, l: &'a [f64], b: &'a mut [f64] => {
        for j in (0..n).rev() {
            let s = dot(&l[j * n + j + 1..j * n + n], &b[j + 1..n]);
            b[j] = (b[j] - s) / l[j * n + j];
        }
    })
}

/// Solves `X L' = B` in place for `X` (`B`, `X`: `m x n`; `L`: `n x n` lower).
pub fn trsm_rlt(m: usize, n: usize, l: &[f64], b: &mut [f64]) {
    simd!((); m: usize, n: usize, l: &'a [f64], b: &'a mut [f64] => trsm_loops(m, n, l, b))
}

#[inline(always)]
fn trsm_loops(m: usize, n: usize, l: &[f64], b: &mut [f64]) {
    for i in 0..n {
        // X[:, i] = (B[:, i] - sum_{j<i} X[:, j] L[i, j]) / L[i, i]
        let (done, rest) = b.split_at_mut(i * m);
        let xi = &mut rest[..m];
        for j in 0..i {
            let lij = l[j * n + i];
            for (x, y) in xi.iter_mut().zip(&done[j * m..j * m + m]) {
                *x = (-y).mul_add(lij, *x);
            }
        }
        let inv = 1.0 / l[i * n + i];
        for x in xi.iter_mut() {
            *x *= inv;
        }
    }
}

/// `c[n x n] -= a[n x k] a'` on the lower triangle of `c` (a symmetric rank-k update).
pub fn syrk_ln_sub(n: usize, k: usize, a: &[f64], c: &mut [f64]) {
    if n * n * k >= 2 * FAER_MIN {
        let av = MatRef::from_column_major_slice(&a[..n * k], n, k);
        let cv = MatMut::from_column_major_slice_mut(&mut c[..n * n], n, n);
        let (r, l) = (BlockStructure::Rectangular, BlockStructure::TriangularLower);
        let l = if n >= TRIANGULAR_MIN { l } else { r };
        triangular::matmul(cv, l, Accum::Add, av, r, av.transpose(), r, -1.0, Par::Seq);
        return;
    }
    simd!((); n: usize, k: usize, a: &'a [f64], c: &'a mut [f64] => {
        for j in 0..n {
            let cj = &mut c[j * n + j..j * n + n];
            for p in 0..k {
                let ajp = a[p * n + j];
                for (c, x) in cj.iter_mut().zip(&a[p * n + j..p * n + n]) {
                    *c = (-x).mul_add(ajp, *c);
                }
            }
        }
    })
}

/// `Q += C' Sig C`, `S' += C' Sig D`, `R += D' Sig D` for the rows `C` (`ct` = `C'`, `n x ng`),
/// `D` (`dt` = `D'`, `m x ng`) with the weights `sig`, one rank-1 term per row; zero weights
/// and zero entries are skipped, so a row on one state (a bound written as a row) costs `O(n)`.
#[allow(clippy::too_many_arguments)]
pub fn add_row_weights(
    n: usize,
    m: usize,
    sig: &[f64],
    ct: &[f64],
    dt: &[f64],
    hq: &mut [f64],
    hst: &mut [f64],
    hr: &mut [f64],
) {
    simd!((); n: usize, m: usize, sig: &'a [f64], ct: &'a [f64], dt: &'a [f64],
        hq: &'a mut [f64], hst: &'a mut [f64], hr: &'a mut [f64] => {
        for (r, &sig) in sig.iter().enumerate() {
            if sig == 0.0 {
                continue;
            }
            let c = &ct[r * n..r * n + n];
            let d = &dt[r * m..r * m + m];
            for j in 0..n {
                let f = sig * c[j];
                if f == 0.0 {
                    continue;
                }
                for (h, ci) in hq[j * n..j * n + n].iter_mut().zip(c) {
                    *h = ci.mul_add(f, *h);
                }
            }
            for j in 0..m {
                let f = sig * d[j];
                if f == 0.0 {
                    continue;
                }
                for (h, ci) in hst[j * n..j * n + n].iter_mut().zip(c) {
                    *h = ci.mul_add(f, *h);
                }
                for (h, di) in hr[j * m..j * m + m].iter_mut().zip(d) {
                    *h = di.mul_add(f, *h);
                }
            }
        }
    })
}

/// [`add_row_weights`] for dense rows, by matrix products: the weighted rows `Sig C`, `Sig D`
/// are formed in `w` (`(n + m) ng` entries), then `Q += C' (Sig C)`, `S' += C' (Sig D)`,
/// `R += D' (Sig D)` (at the sizes of condensed blocks, `ng` rows over tens of variables,
/// 3-5x faster than the rank-1 updates, which load and store the whole Hessian once per row).
#[allow(clippy::too_many_arguments)]
pub fn add_row_weights_dense(
    n: usize,
    m: usize,
    sig: &[f64],
    ct: &[f64],
    dt: &[f64],
    w: &mut [f64],
    hq: &mut [f64],
    hst: &mut [f64],
    hr: &mut [f64],
) {
    let ng = sig.len();
    let (cs, ds) = w[..(n + m) * ng].split_at_mut(n * ng);
    for (r, &sg) in sig.iter().enumerate() {
        for (w, c) in cs[r * n..r * n + n].iter_mut().zip(&ct[r * n..r * n + n]) {
            *w = sg * c;
        }
        for (w, d) in ds[r * m..r * m + m].iter_mut().zip(&dt[r * m..r * m + m]) {
            *w = sg * d;
        }
    }
    let c = MatRef::from_column_major_slice(&ct[..n * ng], n, ng);
    let d = MatRef::from_column_major_slice(&dt[..m * ng], m, ng);
    let cs = MatRef::from_column_major_slice(cs, n, ng);
    let ds = MatRef::from_column_major_slice(ds, m, ng);
    let q = MatMut::from_column_major_slice_mut(&mut hq[..n * n], n, n);
    matmul(q, Accum::Add, c, cs.transpose(), 1.0, Par::Seq);
    if m > 0 {
        let st = MatMut::from_column_major_slice_mut(&mut hst[..n * m], n, m);
        matmul(st, Accum::Add, c, ds.transpose(), 1.0, Par::Seq);
        let r = MatMut::from_column_major_slice_mut(&mut hr[..m * m], m, m);
        matmul(r, Accum::Add, d, ds.transpose(), 1.0, Par::Seq);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn m(r: usize, c: usize, seed: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |i, j| ((i * 7 + j * 13 + seed * 5) % 11) as f64 - 5.0)
    }

    #[test]
    fn kernels_match_nalgebra() {
        for &(r, c, k) in &[(5, 3, 7), (1, 1, 1), (9, 6, 4), (4, 4, 0)] {
            let a = m(r, k, 1);
            let b = m(k, c, 2);
            let mut cc = m(r, c, 3);
            let want = &cc + 0.5 * &a * &b;
            gemm_nn(
                r,
                c,
                k,
                0.5,
                a.as_slice(),
                b.as_slice(),
                cc.as_mut_slice(),
                false,
            );
            assert!((cc - want).abs().max() < 1e-12);
        }
        let n = 6;
        let a = m(n, n, 4);
        let spd = &a * a.transpose() + DMatrix::identity(n, n) * 3.0;
        let mut l = spd.clone();
        assert!(potrf(n, l.as_mut_slice()));
        let lo = l.lower_triangle();
        assert!((&lo * lo.transpose() - &spd).abs().max() < 1e-9);
        let b = m(n, 1, 5);
        let mut y = b.clone();
        trsv_ln(n, l.as_slice(), y.as_mut_slice());
        trsv_lt(n, l.as_slice(), y.as_mut_slice());
        assert!((&spd * &y - &b).abs().max() < 1e-9);
        let bm = m(3, n, 6);
        let mut x = bm.clone();
        trsm_rlt(3, n, l.as_slice(), x.as_mut_slice());
        assert!((&x * lo.transpose() - &bm).abs().max() < 1e-9);
        let w = m(n, 2, 7);
        let mut c = spd.clone();
        syrk_ln_sub(n, 2, w.as_slice(), c.as_mut_slice());
        symmetrize(n, c.as_mut_slice());
        assert!((c - (&spd - &w * w.transpose())).abs().max() < 1e-9);
        let mut yt = vec![1.0; n];
        gemv_t(n, n, 2.0, a.as_slice(), b.as_slice(), &mut yt);
        let want = a.transpose() * &b * 2.0;
        for i in 0..n {
            assert!((yt[i] - 1.0 - want[i]).abs() < 1e-9);
        }
    }

    /// Both ways of adding row weights give `H + G' Sig G` (a zero weight included).
    #[test]
    fn row_weights_by_rank_1_updates_and_by_products_agree() {
        for &(n, mu, ng) in &[(21, 21, 21), (12, 4, 5), (7, 0, 4)] {
            let c = m(ng, n, 1);
            let d = m(ng, mu, 2);
            let sig: Vec<f64> = (0..ng)
                .map(|i| if i == 1 { 0.0 } else { 0.5 + i as f64 })
                .collect();
            let (ct, dt) = (c.transpose(), d.transpose());
            let (q0, st0, r0) = (m(n, n, 3), m(n, mu, 4), m(mu, mu, 5));
            let s = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(sig.clone()));
            let want = (
                &q0 + c.transpose() * &s * &c,
                &st0 + c.transpose() * &s * &d,
                &r0 + d.transpose() * &s * &d,
            );
            let (mut q1, mut st1, mut r1) = (q0.clone(), st0.clone(), r0.clone());
            let (ct, dt) = (ct.as_slice(), dt.as_slice());
            add_row_weights(
                n,
                mu,
                &sig,
                ct,
                dt,
                q1.as_mut_slice(),
                st1.as_mut_slice(),
                r1.as_mut_slice(),
            );
            let (mut q2, mut st2, mut r2) = (q0.clone(), st0.clone(), r0.clone());
            let mut w = vec![f64::NAN; (n + mu) * ng];
            let (q, st, r) = (q2.as_mut_slice(), st2.as_mut_slice(), r2.as_mut_slice());
            add_row_weights_dense(n, mu, &sig, ct, dt, &mut w, q, st, r);
            for (got, want) in [(&q1, &want.0), (&st1, &want.1), (&r1, &want.2)] {
                assert!((got - want).abs().max() < 1e-9 * (1.0 + want.abs().max()));
            }
            for (got, want) in [(&q2, &want.0), (&st2, &want.1), (&r2, &want.2)] {
                assert!((got - want).abs().max() < 1e-9 * (1.0 + want.abs().max()));
            }
        }
    }
}
