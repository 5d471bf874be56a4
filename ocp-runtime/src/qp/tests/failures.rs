//! Infeasible, invalid and non-finite data: errors, never a wrong solution.

use super::*;

#[test]
fn infeasible_contradictory_rows() {
    // x1 >= 1 and x1 <= 0 through two rows
    let mut qp = identity_qp(2, 2);
    qp.A[(0, 1)] = 1.0;
    qp.A[(1, 1)] = 1.0;
    qp.lbA[0] = 1.0;
    qp.ubA[1] = 0.0;
    both_infeasible(&qp);
}

#[test]
fn infeasible_row_bounds_crossed() {
    let mut qp = identity_qp(2, 1);
    qp.A[(0, 0)] = 1.0;
    qp.lbA[0] = 1.0;
    qp.ubA[0] = 0.5;
    both_infeasible(&qp);
    let mut qp = identity_qp(2, 0);
    qp.lb[1] = 1.0;
    qp.ub[1] = 0.0;
    both_infeasible(&qp);
}

#[test]
fn infeasible_rows_against_bounds() {
    // z in [0, 1]^3 but z0 + z1 + z2 >= 4, and a second variant through an equality
    let mut qp = identity_qp(3, 1);
    qp.lb = vec![0.0; 3];
    qp.ub = vec![1.0; 3];
    for j in 0..3 {
        qp.A[(0, j)] = 1.0;
    }
    qp.lbA[0] = 4.0;
    both_infeasible(&qp);
    qp.ubA[0] = 4.0;
    both_infeasible(&qp);
    // inconsistent duplicated equalities
    let mut qp = identity_qp(2, 2);
    for k in 0..2 {
        qp.A[(k, 0)] = 1.0;
        qp.A[(k, 1)] = 2.0;
    }
    qp.lbA = vec![1.0, 2.0];
    qp.ubA = vec![1.0, 2.0];
    both_infeasible(&qp);
    // zero row that cannot be satisfied
    let mut qp = identity_qp(2, 1);
    qp.lbA[0] = 1.0;
    assert_eq!(dense_solve(&qp).unwrap_err(), QpError::Infeasible);
}

#[test]
fn random_infeasible() {
    // Random feasible QP plus a row that contradicts the box: sum z >= (sum of the ub) + 1.
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..20 {
        let mut o = random_gen(&mut rng);
        o.p_side = 1.0;
        o.p_eq = 0.0;
        let base = random_qp(&mut rng, o);
        let qp = with_row(&base, |_| 1.0, base.ub.iter().sum::<f64>() + 1.0, INF);
        assert_eq!(dense_solve(&qp).unwrap_err(), QpError::Infeasible);
        assert_eq!(clarabel_solve(&qp).unwrap_err(), QpError::Infeasible);
    }
}

#[test]
fn non_finite_data() {
    let mut qp = identity_qp(2, 1);
    qp.A[(0, 0)] = 1.0;
    qp.ubA[0] = 1.0;
    let mut bad = qp.clone();
    bad.g[1] = f64::NAN;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "g" }
    );
    assert_eq!(
        clarabel_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "q" }
    );
    let mut bad = qp.clone();
    bad.H[(1, 0)] = f64::NAN;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "H" }
    );
    assert_eq!(
        clarabel_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "P" }
    );
    let mut bad = qp.clone();
    bad.H[(0, 0)] = f64::INFINITY;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "H" }
    );
    let mut bad = qp.clone();
    bad.A[(0, 1)] = f64::NAN;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "A" }
    );
    let mut bad = qp.clone();
    bad.lbA[0] = f64::NAN;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "lbA/ubA" }
    );
    let mut bad = qp.clone();
    bad.ub[0] = f64::NAN;
    assert_eq!(
        dense_solve(&bad).unwrap_err(),
        QpError::NonFinite { what: "lb/ub" }
    );
}

#[test]
fn not_convex_and_dimension_errors() {
    let mut qp = identity_qp(2, 0);
    qp.H[(1, 1)] = -1.0;
    assert_eq!(dense_solve(&qp).unwrap_err(), QpError::NotConvex);
    let qp = identity_qp(3, 0);
    let mut s = DenseQpSolver::new(2, 0, DenseQpSettings::default());
    let mut sol = QpSolution::new(2, 0);
    assert!(matches!(
        s.solve(&qp, &mut sol),
        Err(QpError::DimensionMismatch { .. })
    ));
    let mut sol = QpSolution::new(3, 1);
    let mut s = DenseQpSolver::new(3, 0, DenseQpSettings::default());
    assert!(matches!(
        s.solve(&qp, &mut sol),
        Err(QpError::DimensionMismatch { .. })
    ));
    // invalid sparse data is an error, not a panic
    let mut c = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut ssol = SparseQpSolution::default();
    let sp = SparseQp {
        n: 1,
        P: vec![(0, 3, 1.0)],
        q: vec![0.0],
        ..SparseQp::default()
    };
    assert!(matches!(
        c.solve(&sp, &mut ssol),
        Err(QpError::Backend { .. })
    ));
    let sp = SparseQp {
        n: 2,
        P: vec![(1, 0, 1.0)],
        q: vec![0.0; 2],
        ..SparseQp::default()
    };
    assert!(matches!(
        c.solve(&sp, &mut ssol),
        Err(QpError::Backend { .. })
    ));
}

#[test]
fn iteration_limit() {
    let mut rng = StdRng::seed_from_u64(5);
    let o = Gen {
        n: 30,
        m: 60,
        p_side: 1.0,
        p_eq: 0.0,
        g_scale: 30.0,
        cond_exp: 1.0,
    };
    let qp = random_qp(&mut rng, o);
    let settings = DenseQpSettings {
        max_iter: Some(2),
        ..DenseQpSettings::default()
    };
    let mut s = DenseQpSolver::new(30, 60, settings);
    let mut sol = QpSolution::new(30, 60);
    assert_eq!(
        s.solve(&qp, &mut sol).unwrap_err(),
        QpError::IterationLimit { iterations: 2 }
    );
    // the solver is still usable afterwards
    s.settings_mut().max_iter = None;
    s.solve(&qp, &mut sol).unwrap();
    assert_kkt(&qp, &sol);
}

#[test]
fn solution_untouched_on_error_and_solver_reusable() {
    let mut qp = identity_qp(2, 2);
    qp.A[(0, 1)] = 1.0;
    qp.A[(1, 1)] = 1.0;
    qp.lbA[0] = 1.0;
    qp.ubA[1] = 0.0;
    let mut s = DenseQpSolver::new(2, 2, DenseQpSettings::default());
    let mut sol = QpSolution::new(2, 2);
    sol.z[0] = 42.0;
    assert_eq!(s.solve(&qp, &mut sol).unwrap_err(), QpError::Infeasible);
    assert_eq!(sol.z[0], 42.0);
    assert!(s.active_set().is_empty());
    qp.ubA[1] = 2.0;
    s.solve(&qp, &mut sol).unwrap();
    assert_kkt(&qp, &sol);
    assert!(close(sol.z[1], 1.0, 1e-12));
}

#[test]
fn overflow_is_an_error_not_nan() {
    // finite data whose solution overflows
    let mut qp = identity_qp(2, 0);
    qp.H[(0, 0)] = 1e-300;
    qp.H[(1, 1)] = 1e-300;
    qp.g = vec![1e300, -1e300];
    match dense_solve(&qp) {
        Ok(sol) => assert!(sol.z.iter().all(|v| v.is_finite())),
        Err(e) => assert!(
            matches!(e, QpError::NonFinite { .. } | QpError::NotConvex),
            "{e}"
        ),
    }
}
