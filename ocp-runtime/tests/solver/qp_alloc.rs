//! `DenseQpSolver::solve` / `solve_warm` must not allocate once the solver is constructed.
#![allow(non_snake_case)]

use crate::counting::allocations;
use ocp_runtime::qp::{DenseQp, DenseQpSettings, DenseQpSolver, QpError, QpSolution};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Random strictly convex QP with a feasible point, some equalities, duplicated rows and rows
/// equal to bounds.
fn random_qp(rng: &mut StdRng, n: usize, m: usize, g_scale: f64) -> DenseQp {
    let mut qp = DenseQp::new(n, m);
    for j in 0..n {
        for i in 0..n {
            qp.H[(i, j)] = 0.0;
        }
    }
    let B: Vec<f64> = (0..n * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    for i in 0..n {
        for j in 0..n {
            let s: f64 = (0..n).map(|k| B[i * n + k] * B[j * n + k]).sum();
            qp.H[(i, j)] = s / n as f64 + if i == j { 1.0 } else { 0.0 };
        }
    }
    qp.g = (0..n).map(|_| g_scale * rng.gen_range(-1.0..1.0)).collect();
    let z0: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.5..0.5)).collect();
    for i in 0..n {
        qp.lb[i] = z0[i] - rng.gen_range(0.0..1.0);
        qp.ub[i] = z0[i] + rng.gen_range(0.0..1.0);
    }
    for k in 0..m {
        if k >= 2 && k % 10 == 0 {
            // duplicate of the previous row
            for j in 0..n {
                qp.A[(k, j)] = qp.A[(k - 1, j)];
            }
        } else if k % 17 == 0 {
            // a bound as a row
            qp.A[(k, k % n)] = 1.0;
        } else {
            for j in 0..n {
                qp.A[(k, j)] = rng.gen_range(-1.0..1.0);
            }
        }
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z0[j]).sum();
        if k % 23 == 5 {
            qp.lbA[k] = v;
            qp.ubA[k] = v;
        } else {
            qp.lbA[k] = v - rng.gen_range(0.0..3.0);
            qp.ubA[k] = v + rng.gen_range(0.0..3.0);
        }
    }
    qp
}

#[test]
fn dense_solves_do_not_allocate() {
    let mut rng = StdRng::seed_from_u64(42);
    if std::env::var_os("QP_ALLOC_TRACE").is_some() {
        crate::counting::TRACE.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    for &(n, m) in &[(12, 30), (40, 90), (180, 450)] {
        // all data prepared before counting
        let qps: Vec<DenseQp> = (0..3)
            .map(|k| random_qp(&mut rng, n, m, 1.0 + k as f64))
            .collect();
        let mut perturbed = qps[0].clone();
        for g in &mut perturbed.g {
            *g += 0.1 * rng.gen_range(-1.0..1.0);
        }
        let mut infeasible = qps[1].clone();
        for j in 0..n {
            infeasible.A[(0, j)] = 1.0;
            infeasible.A[(1, j)] = 1.0;
        }
        infeasible.lbA[0] = 1.0;
        infeasible.ubA[0] = 2.0;
        infeasible.lbA[1] = -2.0;
        infeasible.ubA[1] = -1.0;
        let mut nan = qps[2].clone();
        nan.g[n / 2] = f64::NAN;

        let mut solver = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut limited = DenseQpSolver::new(
            n,
            m,
            DenseQpSettings {
                max_iter: Some(3),
                ..DenseQpSettings::default()
            },
        );
        let mut sol = QpSolution::new(n, m);

        let (allocs, iterations) = allocations(|| {
            let mut iterations = 0;
            for qp in &qps {
                iterations += solver.solve(qp, &mut sol).unwrap().iterations;
                iterations += solver.solve_warm(qp, &mut sol).unwrap().iterations;
            }
            iterations += solver.solve_warm(&perturbed, &mut sol).unwrap().iterations;
            assert_eq!(
                solver.solve(&infeasible, &mut sol),
                Err(QpError::Infeasible)
            );
            assert!(matches!(
                solver.solve(&nan, &mut sol),
                Err(QpError::NonFinite { .. })
            ));
            assert!(matches!(
                limited.solve(&qps[0], &mut sol),
                Err(QpError::IterationLimit { .. })
            ));
            iterations += solver.solve(&qps[0], &mut sol).unwrap().iterations;
            iterations
        });
        assert!(iterations > 0);
        assert_eq!(
            allocs, 0,
            "n = {n}, m = {m}: {allocs} allocations during the solves"
        );
    }
}

#[test]
fn solves_on_another_thread_do_not_allocate_after_warm_up() {
    let mut rng = StdRng::seed_from_u64(7);
    let (n, m) = (60, 120);
    let qp = random_qp(&mut rng, n, m, 2.0);
    let mut solver = DenseQpSolver::new(n, m, DenseQpSettings::default());
    std::thread::spawn(move || {
        let mut sol = QpSolution::new(n, m);
        solver.warm_up_thread();
        let (allocs, ()) = allocations(|| {
            solver.solve(&qp, &mut sol).unwrap();
            solver.solve_warm(&qp, &mut sol).unwrap();
        });
        assert_eq!(allocs, 0);
    })
    .join()
    .unwrap();
}

#[test]
fn counter_sees_allocations() {
    // the harness itself must be able to see an allocation
    let (allocs, v) = allocations(|| vec![1.0f64; 16]);
    assert_eq!(v.len(), 16);
    assert!(allocs >= 1);
}
