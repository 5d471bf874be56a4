//! Warm starts: the same solution as a cold start, from good, bad and dependent sets.

use super::*;

#[test]
fn warm_start_equals_cold() {
    let mut rng = StdRng::seed_from_u64(7);
    for case in 0..40 {
        let o = random_gen(&mut rng);
        let qp = random_qp(&mut rng, o);
        let (n, m) = (qp.n(), qp.m());
        let mut solver = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut cold = QpSolution::new(n, m);
        let mut warm = QpSolution::new(n, m);
        solver.solve(&qp, &mut cold).unwrap();
        // same QP from its own active set
        let st = solver.solve_warm(&qp, &mut warm).unwrap();
        assert_eq!(
            st.iterations, 0,
            "case {case}: warm start from the optimal active set"
        );
        assert_vec_close("z", &warm.z, &cold.z, 1e-10);
        assert_vec_close("y_bounds", &warm.y_bounds, &cold.y_bounds, 1e-10);
        assert_vec_close(
            "y_constraints",
            &warm.y_constraints,
            &cold.y_constraints,
            1e-10,
        );
        // a perturbed QP (as between SQP iterations), warm from the previous active set
        let mut qp2 = qp.clone();
        for g in &mut qp2.g {
            *g += 0.3 * rng.gen_range(-1.0..1.0);
        }
        for k in 0..m {
            let dk = 0.05 * rng.gen_range(-1.0..1.0);
            qp2.lbA[k] += dk;
            qp2.ubA[k] += dk;
        }
        solver.solve_warm(&qp2, &mut warm).unwrap();
        assert_kkt(&qp2, &warm);
        let cold2 = dense_solve(&qp2).unwrap();
        assert_vec_close("z", &warm.z, &cold2.z, 1e-9);
        assert_vec_close("y_bounds", &warm.y_bounds, &cold2.y_bounds, 1e-9);
        assert_vec_close(
            "y_constraints",
            &warm.y_constraints,
            &cold2.y_constraints,
            1e-9,
        );
    }
}

#[test]
fn fewer_rows_than_capacity() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut cases = 0;
    while cases < 25 {
        let o = random_gen(&mut rng);
        if o.m < 10 {
            continue;
        }
        cases += 1;
        let qp = random_qp(&mut rng, o);
        let (n, m) = (qp.n(), qp.m());
        let mut solver = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut full = QpSolution::new(n, m);
        solver.solve(&qp, &mut full).unwrap();
        // Half the rows, warm from the full QP's active set (rows beyond are ignored), and cold.
        let half = first_rows(&qp, m / 2);
        let alone = dense_solve(&half).unwrap();
        for warm in [true, false] {
            let mut sol = QpSolution::new(n, m / 2);
            if warm {
                solver.solve_warm(&half, &mut sol).unwrap();
            } else {
                solver.solve(&half, &mut sol).unwrap();
            }
            assert_kkt(&half, &sol);
            assert_vec_close("z", &sol.z, &alone.z, 1e-9);
            assert_vec_close("y", &sol.y_constraints, &alone.y_constraints, 1e-9);
        }
        // All rows again, warm from the half QP's active set.
        let mut sol = QpSolution::new(n, m);
        solver.solve_warm(&qp, &mut sol).unwrap();
        assert_vec_close("z", &sol.z, &full.z, 1e-9);
        assert_vec_close("y", &sol.y_constraints, &full.y_constraints, 1e-9);
    }
    // More rows than the capacity is an error.
    let qp = identity_qp(2, 3);
    let mut s = DenseQpSolver::new(2, 2, DenseQpSettings::default());
    assert!(matches!(
        s.solve(&qp, &mut QpSolution::new(2, 3)),
        Err(QpError::DimensionMismatch { .. })
    ));
}

#[test]
fn warm_start_with_bad_active_set() {
    // A warm-start set with wrong constraints (wrong sides, inactive constraints) must still
    // give the cold solution.
    let mut rng = StdRng::seed_from_u64(99);
    for _ in 0..20 {
        let o = random_gen(&mut rng);
        let qp = random_qp(&mut rng, o);
        let (n, m) = (qp.n(), qp.m());
        let cold = dense_solve(&qp).unwrap();
        let mut solver = DenseQpSolver::new(n, m, DenseQpSettings::default());
        let mut set = Vec::new();
        for index in 0..n + m {
            if rng.gen_bool(0.3) {
                let side = if rng.gen_bool(0.5) {
                    ActiveSide::Lower
                } else {
                    ActiveSide::Upper
                };
                set.push(ActiveConstraint { index, side });
            }
        }
        solver.set_warm_start(&set);
        let mut warm = QpSolution::new(n, m);
        solver.solve_warm(&qp, &mut warm).unwrap();
        assert_vec_close("z", &warm.z, &cold.z, 1e-9);
        assert_vec_close("y_bounds", &warm.y_bounds, &cold.y_bounds, 1e-9);
        assert_vec_close(
            "y_constraints",
            &warm.y_constraints,
            &cold.y_constraints,
            1e-9,
        );
    }
}

#[test]
fn equality_heavy_block_and_sequential_paths() {
    // Many equalities (block factorisation of the initial set) plus inequalities; then the same
    // with a duplicated equality (the block path detects the dependence and falls back).
    let mut rng = StdRng::seed_from_u64(77);
    for case in 0..20 {
        let n = rng.gen_range(12..=40);
        let m = rng.gen_range(10..=60);
        let o = Gen {
            n,
            m,
            p_side: 0.7,
            p_eq: 0.3,
            g_scale: 3.0,
            cond_exp: 2.0,
        };
        let qp = random_qp(&mut rng, o);
        let d = dense_solve(&qp).unwrap_or_else(|e| panic!("case {case}: {e}"));
        assert_kkt(&qp, &d);
        let c = clarabel_solve(&qp).unwrap();
        assert_vec_close("z", &d.z, &c.z, 1e-8);
        assert_vec_close("y_constraints", &d.y_constraints, &c.y_constraints, 1e-8);
        // duplicate an equality row (if any) into an extra row
        if let Some(k) = (0..m).find(|&k| qp.lbA[k] == qp.ubA[k]) {
            let qp2 = with_row(
                &qp,
                |j| 2.0 * qp.A[(k, j)],
                2.0 * qp.lbA[k],
                2.0 * qp.ubA[k],
            );
            let d2 = dense_solve(&qp2).unwrap_or_else(|e| panic!("case {case} dup: {e}"));
            assert_kkt(&qp2, &d2);
            assert_vec_close("z (duplicated equality)", &d2.z, &d.z, 1e-8);
        }
    }
}

#[test]
fn warm_start_from_dependent_set_falls_back() {
    // A warm-start set containing rows that duplicate bounds: the block factorisation sees the
    // dependence and falls back to the sequential path, which skips the duplicates; the result
    // is the cold one.
    let n = 10;
    let mut qp = identity_qp(n, 3);
    qp.g = vec![-2.0; n];
    qp.ub = vec![1.0; n];
    qp.A[(0, 0)] = 1.0; // same as the bound on z0
    qp.ubA[0] = 1.0;
    qp.A[(1, 1)] = 2.0; // twice the bound on z1
    qp.ubA[1] = 2.0;
    for j in 0..n {
        qp.A[(2, j)] = 1.0;
    }
    qp.ubA[2] = 20.0;
    let cold = dense_solve(&qp).unwrap();
    assert_kkt(&qp, &cold);
    assert_vec_close("z", &cold.z, &[1.0; 10], 1e-12);
    let mut s = DenseQpSolver::new(n, 3, DenseQpSettings::default());
    let upper = |index| ActiveConstraint {
        index,
        side: ActiveSide::Upper,
    };
    let mut set: Vec<ActiveConstraint> = (0..7).map(upper).collect();
    set.extend([upper(n), upper(n + 1), upper(n), upper(99)]);
    s.set_warm_start(&set);
    let mut warm = QpSolution::new(n, 3);
    dense::stats::take();
    s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(
        dense::stats::take(),
        [0, 1, 0],
        "block factorisation must have fallen back"
    );
    assert_kkt(&qp, &warm);
    assert_vec_close("z", &warm.z, &cold.z, 1e-12);
    // a bound and the row that duplicates it: only the combined multiplier is determined
    for i in 0..2 {
        let a = qp.A[(i, i)];
        let yw = warm.y_bounds[i] + a * warm.y_constraints[i];
        let yc = cold.y_bounds[i] + a * cold.y_constraints[i];
        assert!(close(yw, yc, 1e-12), "{yw} vs {yc}");
    }
}

#[test]
fn large_warm_start_uses_block_factorisation() {
    // n = 80 with many active constraints: the warm start from the optimal set takes no
    // iteration and reproduces the cold solution (block Cholesky-QR path).
    let mut rng = StdRng::seed_from_u64(123);
    let o = Gen {
        n: 80,
        m: 160,
        p_side: 1.0,
        p_eq: 0.05,
        g_scale: 10.0,
        cond_exp: 1.0,
    };
    let qp = random_qp(&mut rng, o);
    let mut s = DenseQpSolver::new(80, 160, DenseQpSettings::default());
    let mut cold = QpSolution::new(80, 160);
    let st = s.solve(&qp, &mut cold).unwrap();
    assert!(s.active_set().len() > 20, "{} active", s.active_set().len());
    assert!(st.iterations >= s.active_set().len());
    let mut warm = QpSolution::new(80, 160);
    dense::stats::take();
    let st = s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(st.iterations, 0);
    let paths = dense::stats::take();
    assert!(
        paths[0] >= 1 && paths[1] == 0,
        "block factorisation must have been used: {paths:?}"
    );
    assert_kkt(&qp, &warm);
    assert_vec_close("z", &warm.z, &cold.z, 1e-10);
    assert_vec_close("y_bounds", &warm.y_bounds, &cold.y_bounds, 1e-10);
    assert_vec_close(
        "y_constraints",
        &warm.y_constraints,
        &cold.y_constraints,
        1e-10,
    );
}

#[test]
fn warm_start_ill_conditioned_block_needs_second_pass() {
    // Nearly parallel active rows a_k = e_0 + eps e_k: one Cholesky-QR pass loses orthogonality
    // (about eps_mach / eps^2), the probe detects it and the second pass restores it.
    let n = 12;
    let m = n - 1;
    let eps = 2e-3;
    let mut qp = identity_qp(n, m);
    for k in 0..m {
        qp.A[(k, 0)] = 1.0;
        qp.A[(k, k + 1)] = eps;
        qp.ubA[k] = 1.0 - 0.5 * eps * (k as f64 + 1.0) / m as f64;
    }
    qp.g = vec![-5.0; n];
    let cold = dense_solve(&qp).unwrap();
    assert_kkt(&qp, &cold);
    let mut s = DenseQpSolver::new(n, m, DenseQpSettings::default());
    let set: Vec<ActiveConstraint> = (0..m)
        .map(|k| ActiveConstraint {
            index: n + k,
            side: ActiveSide::Upper,
        })
        .collect();
    s.set_warm_start(&set);
    let mut warm = QpSolution::new(n, m);
    dense::stats::take();
    s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(
        dense::stats::take(),
        [1, 0, 1],
        "second Cholesky-QR pass expected"
    );
    assert_kkt(&qp, &warm);
    assert_vec_close("z", &warm.z, &cold.z, 1e-9);
    assert_vec_close(
        "y_constraints",
        &warm.y_constraints,
        &cold.y_constraints,
        1e-7,
    );
}
