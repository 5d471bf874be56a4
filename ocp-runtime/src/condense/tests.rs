//! The condensed Hessian against the textbook formula, on random data.
#![allow(non_snake_case)]

use super::{Condenser, Patterns};
use crate::pattern::Pattern;
use crate::qp::DenseQp;
use crate::stage::Linearization;
use faer::Mat;
use nalgebra::SMatrix;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Random stage data with the patterns `p` (zero off them), the cost Hessians positive definite.
fn random_lin<const NX: usize, const NU: usize>(
    n: usize,
    p: &Patterns,
    rng: &mut StdRng,
) -> Linearization<NX, NU, 0, 0> {
    let mut fill = |m: &mut [f64], pat: &Pattern| {
        for (f, v) in m.iter_mut().enumerate() {
            *v = if pat.get(f % pat.rows, f / pat.rows) {
                rng.gen_range(-1.0..1.0)
            } else {
                0.0
            };
        }
    };
    let mut lin = Linearization::<NX, NU, 0, 0>::new(n);
    for k in 0..n {
        fill(lin.A[k].as_mut_slice(), &p.A);
        fill(lin.B[k].as_mut_slice(), &p.B);
        fill(lin.S[k].as_mut_slice(), &p.S);
        let mut R = SMatrix::<f64, NU, NU>::zeros();
        fill(R.as_mut_slice(), &p.R);
        lin.R[k] = R * R.transpose() + SMatrix::identity();
    }
    for k in 0..=n {
        let mut Q = SMatrix::<f64, NX, NX>::zeros();
        fill(Q.as_mut_slice(), if k < n { &p.Q } else { &p.QN });
        lin.Q[k] = Q * Q.transpose() + SMatrix::identity();
    }
    lin
}

/// `H_{i,j}` by the sensitivities `G_{k,j} = A_{k-1} .. A_{j+1} B_j` and the backward recursion
/// `P_{N,j} = Q_N G_{N,j}`, `P_{k,j} = Q_k G_{k,j} + A_k' P_{k+1,j}`:
/// `H_{i,j} = B_i' P_{i+1,j} + S_i G_{i,j}` (`i > j`), `H_{j,j} = R_j + B_j' P_{j+1,j}`.
fn reference<const NX: usize, const NU: usize>(
    lin: &Linearization<NX, NU, 0, 0>,
    i: usize,
    j: usize,
) -> SMatrix<f64, NU, NU> {
    let n = lin.A.len();
    let mut G = vec![SMatrix::<f64, NX, NU>::zeros(); n + 1];
    G[j + 1] = lin.B[j];
    for k in j + 1..n {
        G[k + 1] = lin.A[k] * G[k];
    }
    let mut P = lin.Q[n] * G[n];
    for k in (i + 1..n).rev() {
        P = lin.Q[k] * G[k] + lin.A[k].transpose() * P;
    }
    if i > j {
        lin.B[i].transpose() * P + lin.S[i] * G[i]
    } else {
        lin.R[j] + lin.B[j].transpose() * P
    }
}

fn check<const NX: usize, const NU: usize>(p: &Patterns, n: usize, seed: u64) {
    for block in [None, Some(1), Some(2), Some(3), Some(5)] {
        check_blocks::<NX, NU>(p, n, seed, block);
    }
}

fn check_blocks<const NX: usize, const NU: usize>(
    p: &Patterns,
    n: usize,
    seed: u64,
    block: Option<usize>,
) {
    let mut rng = StdRng::seed_from_u64(seed);
    let lin = random_lin::<NX, NU>(n, p, &mut rng);
    let mut cond = Condenser::<NX, NU, 0, 0>::with_block_length(n, p, block);
    let mut qp = DenseQp::new(n * NU, 0);
    cond.hessian(&lin, &mut qp);
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..=i {
            let h = reference(&lin, i, j);
            let scale = 1.0 + h.amax();
            for a in 0..NU {
                for b in 0..NU {
                    let (ia, jb) = (cond.col(i, a), cond.col(j, b));
                    worst = worst.max((qp.H[(ia, jb)] - h[(a, b)]).abs() / scale);
                    worst = worst.max((qp.H[(jb, ia)] - h[(a, b)]).abs() / scale);
                }
            }
        }
    }
    assert!(
        worst <= 1e-12,
        "blocks {block:?}, N = {n}: worst relative difference {worst:e}"
    );
    // The QP's blocks are those of the ordering, and nothing couples two of them.
    let mut start = 0;
    for &size in cond.blocks() {
        for c in start..start + size {
            for r in start + size..n * NU {
                assert_eq!(qp.H[(r, c)], 0.0);
            }
        }
        start += size;
    }
    // The backward recursion's factor: lower triangular, L L' = H.
    let nv = n * NU;
    let mut l = Mat::<f64>::zeros(nv, nv);
    assert!(
        cond.factor(&lin, &mut l),
        "blocks {block:?}, N = {n}: no factor"
    );
    let llt = &l * l.transpose();
    let scale = 1.0 + (0..nv).map(|i| qp.H[(i, i)]).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for c in 0..nv {
        for r in 0..nv {
            if r < c {
                assert_eq!(l[(r, c)], 0.0, "L[({r}, {c})] above the diagonal");
            }
            worst = worst.max((llt[(r, c)] - qp.H[(r, c)]).abs() / scale);
        }
    }
    assert!(
        worst <= 1e-12,
        "blocks {block:?}, N = {n}: L L' differs from H by {worst:e}"
    );
}

#[test]
fn no_factor_of_an_indefinite_hessian() {
    let (nx, nu) = (4, 2);
    let p = Patterns {
        A: Pattern::full(nx, nx),
        B: Pattern::full(nx, nu),
        Q: Pattern::full(nx, nx),
        S: Pattern::full(nu, nx),
        R: Pattern::full(nu, nu),
        QN: Pattern::full(nx, nx),
        Cx: Pattern::empty(0, nx),
    };
    let mut rng = StdRng::seed_from_u64(7);
    let mut lin = random_lin::<4, 2>(5, &p, &mut rng);
    let mut cond = Condenser::<4, 2, 0, 0>::new(5, &p);
    let mut l = Mat::<f64>::zeros(10, 10);
    assert!(cond.factor(&lin, &mut l));
    // A control that only costs, negatively, at the first stage: H is indefinite.
    for k in 0..5 {
        lin.B[k].column_mut(1).fill(0.0);
        lin.S[k].row_mut(1).fill(0.0);
        lin.R[k][(0, 1)] = 0.0;
        lin.R[k][(1, 0)] = 0.0;
    }
    lin.R[0][(1, 1)] = -1.0;
    assert!(!cond.factor(&lin, &mut l));
    lin.R[0][(1, 1)] = f64::NAN;
    assert!(!cond.factor(&lin, &mut l));
}

#[test]
fn dense_hessian_equals_the_sensitivity_formula() {
    let (nx, nu) = (7, 3);
    let p = Patterns {
        A: Pattern::full(nx, nx),
        B: Pattern::full(nx, nu),
        Q: Pattern::full(nx, nx),
        S: Pattern::full(nu, nx),
        R: Pattern::full(nu, nu),
        QN: Pattern::full(nx, nx),
        Cx: Pattern::empty(0, nx),
    };
    for (n, seed) in [(1, 1), (2, 2), (9, 3), (12, 5)] {
        check::<7, 3>(&p, n, seed);
    }
}

#[test]
fn block_diagonal_hessian_of_two_decoupled_systems() {
    // States 0..3 and controls 0..2 are one system, states 3..5 and control 2 the other.
    let (nx, nu) = (5, 3);
    let block = |r: usize, c: usize, split: (usize, usize)| {
        let mut p = Pattern::empty(r, c);
        for i in 0..r {
            for j in 0..c {
                p.set(i, j, (i < split.0) == (j < split.1));
            }
        }
        p
    };
    let p = Patterns {
        A: block(nx, nx, (3, 3)),
        B: block(nx, nu, (3, 2)),
        Q: block(nx, nx, (3, 3)),
        S: block(nu, nx, (2, 3)),
        R: block(nu, nu, (2, 2)),
        QN: block(nx, nx, (3, 3)),
        Cx: Pattern::empty(0, nx),
    };
    let cond = Condenser::<5, 3, 0, 0>::new(6, &p);
    assert_eq!(cond.blocks(), &[12, 6]);
    check::<5, 3>(&p, 6, 4);
    check::<5, 3>(&p, 11, 6);
}
