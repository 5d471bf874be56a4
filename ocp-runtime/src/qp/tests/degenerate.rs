//! Degenerate and linearly dependent constraints.

use super::*;

#[test]
fn degenerate_and_dependent_constraints() {
    // Same constraint as a bound and a row, duplicated rows (equal and different bounds), zero
    // rows, rows with both sides infinite, scaled copies, and dependent equalities. The primal
    // solution is unique; multipliers of dependent constraints are not, so check KKT and z.
    let mut rng = StdRng::seed_from_u64(11);
    for case in 0..40 {
        let o = Gen {
            n: rng.gen_range(3..=25),
            m: 0,
            p_side: 0.8,
            p_eq: 0.0,
            g_scale: 5.0,
            cond_exp: 2.0,
        };
        let base = random_qp(&mut rng, Gen { m: 10, ..o });
        let n = base.n();
        // rows: 10 base rows, their duplicates, the bounds as rows, 2 zero rows, 2 free rows,
        // 2 equalities that are sums of base-row pairs
        let m = 10 + 10 + n + 2 + 2 + 2;
        let mut qp = DenseQp::new(n, m);
        qp.H = base.H.clone();
        qp.g = base.g.clone();
        qp.lb = base.lb.clone();
        qp.ub = base.ub.clone();
        let mut r = 0;
        for k in 0..10 {
            for j in 0..n {
                qp.A[(r, j)] = base.A[(k, j)];
            }
            qp.lbA[r] = base.lbA[k];
            qp.ubA[r] = base.ubA[k];
            r += 1;
        }
        for k in 0..10 {
            let scale = if k % 2 == 0 { 1.0 } else { 2.5 };
            for j in 0..n {
                qp.A[(r, j)] = scale * base.A[(k, j)];
            }
            // same bounds, or looser ones
            let loose = if k % 3 == 0 { 0.1 } else { 0.0 };
            qp.lbA[r] = scale * (base.lbA[k] - loose);
            qp.ubA[r] = scale * (base.ubA[k] + loose);
            r += 1;
        }
        for i in 0..n {
            qp.A[(r, i)] = 1.0;
            qp.lbA[r] = base.lb[i];
            qp.ubA[r] = base.ub[i];
            r += 1;
        }
        // zero rows (feasible) and free rows
        qp.lbA[r] = -1.0;
        qp.ubA[r] = 1.0;
        r += 2;
        for _ in 0..2 {
            for j in 0..n {
                qp.A[(r, j)] = rng.gen_range(-1.0..1.0);
            }
            r += 1;
        }
        // equalities on sums of two base rows, at the solution of the base problem (which
        // keeps the QP feasible)
        let zb = dense_solve(&base).unwrap().z;
        for e in 0..2 {
            let mut v = 0.0;
            for j in 0..n {
                qp.A[(r, j)] = base.A[(2 * e, j)] + base.A[(2 * e + 1, j)];
                v += qp.A[(r, j)] * zb[j];
            }
            qp.lbA[r] = v;
            qp.ubA[r] = v;
            r += 1;
        }
        assert_eq!(r, m);
        let d = dense_solve(&qp).unwrap_or_else(|e| panic!("case {case}: {e}"));
        assert_kkt(&qp, &d);
        let c = clarabel_solve(&qp).unwrap();
        assert_vec_close(&format!("case {case} z"), &d.z, &c.z, 1e-7);
    }
}

#[test]
fn dependent_consistent_equalities() {
    // z0 + z1 = 1 given twice and as 2 z0 + 2 z1 = 2, plus a bound equality: consistent.
    let mut qp = identity_qp(3, 3);
    for (k, s) in [1.0, 1.0, 2.0].into_iter().enumerate() {
        qp.A[(k, 0)] = s;
        qp.A[(k, 1)] = s;
        qp.lbA[k] = s;
        qp.ubA[k] = s;
    }
    qp.lb[2] = 0.5;
    qp.ub[2] = 0.5;
    let d = dense_solve(&qp).unwrap();
    assert_vec_close("z", &d.z, &[0.5, 0.5, 0.5], 1e-12);
    assert_kkt(&qp, &d);
}

/// Nearly parallel rows, all active at the solution: every row holds to the feasibility
/// tolerance relative to its scale, or the solve says it could not; never a quiet violation.
#[test]
fn nearly_parallel_active_rows_hold_to_tolerance() {
    let mut solved = 0;
    for (n, eps) in [(12, 1e-3), (30, 1e-5), (60, 1e-7), (60, 1e-9)] {
        let m = n - 1;
        let mut qp = identity_qp(n, m);
        for k in 0..m {
            qp.A[(k, 0)] = 1.0;
            qp.A[(k, k + 1)] = eps;
            qp.ubA[k] = 1.0 - 0.5 * eps * (k as f64 + 1.0) / m as f64;
        }
        qp.g = vec![-5.0; n];
        for warm in [false, true] {
            let mut s = DenseQpSolver::new(n, m, DenseQpSettings::default());
            let mut sol = QpSolution::new(n, m);
            if warm {
                s.solve(&qp, &mut sol).ok();
            }
            match s.solve_warm(&qp, &mut sol) {
                Ok(_) => {
                    solved += 1;
                    for k in 0..m {
                        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * sol.z[j]).sum();
                        let scale = (1.0 + eps * eps).sqrt() + qp.ubA[k].abs();
                        assert!(
                            v - qp.ubA[k] <= 1e-9 * scale,
                            "n {n}, eps {eps:e}, warm {warm}: row {k} violated by {:e}",
                            (v - qp.ubA[k]) / scale
                        );
                    }
                }
                Err(QpError::Inaccurate { residual }) => assert!(residual > 1e-9),
                Err(e) => panic!("n {n}, eps {eps:e}: {e}"),
            }
        }
    }
    assert!(solved >= 4, "only {solved} of 8 solved");
}
