//! Small dense products of the stage blocks: nalgebra's unrolled code for the small ones,
//! faer's SIMD kernels (runtime-dispatched, FMA) from `GEMM_MIN` multiply-adds on, where they
//! are several times faster (a `12 x 12 x 12` product: about 19 against 3 GFLOP/s).
#![allow(non_snake_case)]

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::SMatrix;

/// Products of at least this many multiply-adds go to faer.
const GEMM_MIN: usize = 512;

/// `c += alpha a b`.
#[inline]
pub(super) fn mul_add<const M: usize, const K: usize, const N: usize>(
    c: &mut SMatrix<f64, M, N>,
    alpha: f64,
    a: &SMatrix<f64, M, K>,
    b: &SMatrix<f64, K, N>,
) {
    if M * K * N >= GEMM_MIN {
        let av = MatRef::from_column_major_slice(a.as_slice(), M, K);
        let bv = MatRef::from_column_major_slice(b.as_slice(), K, N);
        let cv = MatMut::from_column_major_slice_mut(c.as_mut_slice(), M, N);
        matmul(cv, Accum::Add, av, bv, alpha, Par::Seq);
    } else {
        c.gemm(alpha, a, b, 1.0);
    }
}

/// `c += alpha a' b`.
#[inline]
pub(super) fn mul_tn_add<const M: usize, const K: usize, const N: usize>(
    c: &mut SMatrix<f64, M, N>,
    alpha: f64,
    a: &SMatrix<f64, K, M>,
    b: &SMatrix<f64, K, N>,
) {
    if M * K * N >= GEMM_MIN {
        let av = MatRef::from_column_major_slice(a.as_slice(), K, M).transpose();
        let bv = MatRef::from_column_major_slice(b.as_slice(), K, N);
        let cv = MatMut::from_column_major_slice_mut(c.as_mut_slice(), M, N);
        matmul(cv, Accum::Add, av, bv, alpha, Par::Seq);
    } else {
        c.gemm_tr(alpha, a, b, 1.0);
    }
}

/// `a b`.
#[inline]
pub(super) fn mul<const M: usize, const K: usize, const N: usize>(
    a: &SMatrix<f64, M, K>,
    b: &SMatrix<f64, K, N>,
) -> SMatrix<f64, M, N> {
    let mut c = SMatrix::zeros();
    mul_add(&mut c, 1.0, a, b);
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_paths_give_the_product() {
        let a = SMatrix::<f64, 12, 12>::from_fn(|i, j| (i as f64 - 2.0 * j as f64).sin());
        let b = SMatrix::<f64, 12, 12>::from_fn(|i, j| (i * j) as f64 * 0.01 - 0.3);
        let want = a * b;
        assert!((mul(&a, &b) - want).amax() < 1e-12);
        let mut c = SMatrix::<f64, 12, 12>::identity();
        mul_tn_add(&mut c, 2.0, &a, &b);
        assert!((c - (SMatrix::identity() + 2.0 * a.transpose() * b)).amax() < 1e-12);
        let a = SMatrix::<f64, 3, 2>::from_fn(|i, j| (i + 2 * j) as f64);
        let b = SMatrix::<f64, 3, 4>::from_fn(|i, j| (i as f64) - (j as f64));
        let mut c = SMatrix::<f64, 2, 4>::zeros();
        mul_tn_add(&mut c, 1.0, &a, &b);
        assert!((c - a.transpose() * b).amax() < 1e-14);
    }
}
