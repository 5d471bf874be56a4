//! The QP layer alone: the native dense dual active-set solver (cold, warm from the same QP,
//! warm from the previous QP of an SQP run) and the Clarabel reference, on
//!
//! * condensed QPs of the paper's centralized 3-robot problem (N = 30: 180 variables, 180 simple
//!   bounds, 450 general rows), exported after 3 and 6 SQP iterations of the first update;
//! * a random dense QP of the same size (180 variables, 180 two-sided bounds, 450 two-sided
//!   dense rows), with a neighbouring QP for the warm start.
//!
//! ```sh
//! cargo bench -p ocp-benches --bench qp -- --warm-up-time 1 --measurement-time 3
//! ```
// `criterion_group!` defines an undocumented `pub fn`.
#![allow(missing_docs, non_snake_case)]

use criterion::{Criterion, criterion_group, criterion_main};
use ocp_benches::central::first_update;
use ocp_runtime::SqpOptions;
use ocp_runtime::qp::{
    ClarabelQpSettings, ClarabelQpSolver, DenseQp, DenseQpSettings, DenseQpSolver, QpSolution,
    SparseQpSolution, dense_to_sparse,
};
use std::hint::black_box;

/// xorshift64: deterministic data without a rand dependency.
struct Rng(u64);

impl Rng {
    fn unif(&mut self, a: f64, b: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        a + (b - a) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A random strictly convex QP with `n` variables, `m` dense rows and a known feasible point;
/// `slack` scales the distance of the row bounds from it.
fn random_qp(seed: u64, n: usize, m: usize, g_scale: f64, slack: f64) -> DenseQp {
    let mut rng = Rng(seed);
    let mut qp = DenseQp::new(n, m);
    let B: Vec<f64> = (0..n * n).map(|_| rng.unif(-1.0, 1.0)).collect();
    for j in 0..n {
        for i in j..n {
            let s: f64 = (0..n).map(|k| B[i * n + k] * B[j * n + k]).sum();
            let h = s / n as f64 + if i == j { 1.0 } else { 0.0 };
            qp.H[(i, j)] = h;
            qp.H[(j, i)] = h;
        }
    }
    qp.g = (0..n).map(|_| g_scale * rng.unif(-1.0, 1.0)).collect();
    for i in 0..m {
        for j in 0..n {
            qp.A[(i, j)] = rng.unif(-1.0, 1.0);
        }
    }
    let z0: Vec<f64> = (0..n).map(|_| rng.unif(-0.5, 0.5)).collect();
    for i in 0..n {
        qp.lb[i] = z0[i] - rng.unif(0.0, 1.0);
        qp.ub[i] = z0[i] + rng.unif(0.0, 1.0);
    }
    for k in 0..m {
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z0[j]).sum();
        qp.lbA[k] = v - slack * rng.unif(0.0, 1.0);
        qp.ubA[k] = v + slack * rng.unif(0.0, 1.0);
    }
    qp
}

/// Prints the size of the problem and of its solution once, for the record.
fn describe(name: &str, qp: &DenseQp, solver: &mut DenseQpSolver) {
    let (n, m) = (qp.n(), qp.m());
    let mut sol = QpSolution::new(n, m);
    let cold = solver.solve(qp, &mut sol).unwrap().iterations;
    let act = solver.active_set();
    let bounds = act.iter().filter(|c| c.index < n).count();
    let rows = act.len() - bounds;
    let warm = solver.solve_warm(qp, &mut sol).unwrap().iterations;
    eprintln!(
        "{name}: n {n}, m {m}; active: {bounds} bounds, {rows} rows; iterations: cold {cold}, \
         warm (same QP) {warm}"
    );
}

fn qp(c: &mut Criterion) {
    let mut g = c.benchmark_group("qp");

    // ---- centralized 3-robot problem ------------------------------------------------------
    let mut exported = Vec::new();
    for iters in [3, 6] {
        let mut s = first_update(SqpOptions {
            tol: 1e-6,
            max_iter: iters,
            ..Default::default()
        });
        let _ = s.solve();
        exported.push((iters, s.export_qp().unwrap()));
    }
    for (iters, (dense, sparse)) in &exported {
        let (n, m) = (dense.n(), dense.m());
        let mut native = DenseQpSolver::new(n, m, DenseQpSettings::default());
        describe(&format!("central it{iters}"), dense, &mut native);
        let mut sol = QpSolution::new(n, m);
        g.bench_function(format!("central_it{iters}_dense_cold"), |b| {
            b.iter(|| black_box(native.solve(dense, &mut sol).unwrap()))
        });
        native.solve(dense, &mut sol).unwrap();
        g.bench_function(format!("central_it{iters}_dense_warm_same"), |b| {
            b.iter(|| black_box(native.solve_warm(dense, &mut sol).unwrap()))
        });
        let mut clarabel = ClarabelQpSolver::new(ClarabelQpSettings::default());
        let mut ssol = SparseQpSolution::new(sparse.n, sparse.n_eq, sparse.n_ineq);
        g.bench_function(format!("central_it{iters}_clarabel_sparse"), |b| {
            b.iter(|| black_box(clarabel.solve(sparse, &mut ssol).unwrap()))
        });
    }
    // warm start across SQP iterations: QP after 6 iterations from the active set after 3
    {
        let (prev, next) = (&exported[0].1.0, &exported[1].1.0);
        let (n, m) = (next.n(), next.m());
        let mut native = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut sol = QpSolution::new(n, m);
        native.solve(prev, &mut sol).unwrap();
        let set = native.warm_start().to_vec();
        let warm = native.solve_warm(next, &mut sol).unwrap().iterations;
        eprintln!("central it3 -> it6: warm iterations {warm}");
        g.bench_function("central_it3_to_it6_dense_warm", |b| {
            b.iter(|| {
                native.set_warm_start(&set);
                black_box(native.solve_warm(next, &mut sol).unwrap())
            })
        });
    }

    // ---- random dense QP of the same size ------------------------------------------------------
    let (n, m) = (180, 450);
    let qp = random_qp(1, n, m, 1.0, 20.0);
    let mut near = qp.clone();
    let mut rng = Rng(99);
    for g in &mut near.g {
        *g += 0.1 * rng.unif(-1.0, 1.0);
    }
    let mut native = DenseQpSolver::new(n, m, DenseQpSettings::default());
    describe("random", &qp, &mut native);
    let mut sol = QpSolution::new(n, m);
    g.bench_function("random_dense_cold", |b| {
        b.iter(|| black_box(native.solve(&qp, &mut sol).unwrap()))
    });
    native.solve(&qp, &mut sol).unwrap();
    let set = native.warm_start().to_vec();
    g.bench_function("random_dense_warm_neighbour", |b| {
        b.iter(|| {
            native.set_warm_start(&set);
            black_box(native.solve_warm(&near, &mut sol).unwrap())
        })
    });
    let sparse = dense_to_sparse(&qp);
    let mut clarabel = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut ssol = SparseQpSolution::new(sparse.n, sparse.n_eq, sparse.n_ineq);
    g.sample_size(10);
    g.bench_function("random_clarabel", |b| {
        b.iter(|| black_box(clarabel.solve(&sparse, &mut ssol).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, qp);
criterion_main!(benches);
