//! The solver on the paper's centralized 3-robot problem (N = 30) at its first update: one
//! real-time iteration (from the straight-line guess, and at the solution), one full SQP
//! solve, and the QP alone with each backend.

#![allow(missing_docs)] // criterion's macros generate undocumented items

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ocp_benches::central::first_update;
use ocp_runtime::qp::{
    ClarabelQpSettings, ClarabelQpSolver, DenseQpSettings, DenseQpSolver, QpSolution,
    SparseQpSolution,
};
use ocp_runtime::{HessianApprox, SqpOptions};
use std::hint::black_box;

fn solver(c: &mut Criterion) {
    let mut g = c.benchmark_group("centralized3");
    g.bench_function("full_sqp_first_update", |b| {
        b.iter_batched(
            || {
                first_update(SqpOptions {
                    tol: 1e-6,
                    max_iter: 1000,
                    ..Default::default()
                })
            },
            |mut s| black_box(s.solve().unwrap()),
            BatchSize::SmallInput,
        )
    });
    g.bench_function("full_sqp_first_update_exact_hessian", |b| {
        b.iter_batched(
            || {
                first_update(SqpOptions {
                    tol: 1e-6,
                    max_iter: 1000,
                    hessian: HessianApprox::Exact,
                    ..Default::default()
                })
            },
            |mut s| black_box(s.solve().unwrap()),
            BatchSize::SmallInput,
        )
    });
    // One real-time iteration from the straight-line guess: the first update in RTI mode, whose
    // linearisation is inconsistent (two robots coincide), so it takes the elastic QP.
    g.bench_function("rti_first_update", |b| {
        b.iter_batched(
            || first_update(SqpOptions::default()),
            |mut s| {
                let x0 = s.state(0).to_vec();
                s.rti_prepare();
                black_box(s.rti_feedback(&x0).unwrap())
            },
            BatchSize::SmallInput,
        )
    });
    let mut s = first_update(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    s.solve().unwrap();
    let x0 = s.state(0).to_vec();
    g.bench_function("rti_prepare", |b| b.iter(|| s.rti_prepare()));
    g.bench_function("rti_prepare_feedback", |b| {
        b.iter(|| {
            s.rti_prepare();
            black_box(s.rti_feedback(&x0).unwrap())
        })
    });

    // A QP from the middle of the first solve (third SQP iteration).
    let mut s = first_update(SqpOptions {
        tol: 1e-6,
        max_iter: 3,
        ..Default::default()
    });
    s.solve().unwrap();
    let (dense, sparse) = s.export_qp().unwrap();
    let (n, m) = (dense.H.nrows(), dense.A.nrows());
    let mut native = DenseQpSolver::new(n, m, DenseQpSettings::default());
    native.set_diagonal_blocks(s.qp_blocks()).unwrap();
    let mut sol = QpSolution::new(n, m);
    g.bench_function("qp_native_dense", |b| {
        b.iter(|| black_box(native.solve(&dense, &mut sol).unwrap()))
    });
    native.solve(&dense, &mut sol).unwrap();
    g.bench_function("qp_native_dense_warm", |b| {
        b.iter(|| black_box(native.solve_warm(&dense, &mut sol).unwrap()))
    });
    let mut clarabel = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut ssol = SparseQpSolution::new(sparse.n, sparse.n_eq, sparse.n_ineq);
    g.bench_function("qp_clarabel_sparse", |b| {
        b.iter(|| black_box(clarabel.solve(&sparse, &mut ssol).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, solver);
criterion_main!(benches);
