//! Random QPs: the dense solver against Clarabel and the KKT conditions.

use super::*;

#[test]
fn random_dense_matches_clarabel_and_kkt() {
    let mut rng = StdRng::seed_from_u64(20240611);
    let mut total_active = 0;
    for case in 0..120 {
        let o = random_gen(&mut rng);
        let qp = random_qp(&mut rng, o);
        let d = dense_solve(&qp).unwrap_or_else(|e| panic!("case {case}: dense failed: {e}"));
        assert_kkt(&qp, &d);
        let c = clarabel_solve(&qp).unwrap_or_else(|e| panic!("case {case}: clarabel failed: {e}"));
        let ctx = format!("case {case} (n {}, m {})", o.n, o.m);
        assert_vec_close(&format!("{ctx} z"), &d.z, &c.z, 1e-8);
        assert_vec_close(&format!("{ctx} y_bounds"), &d.y_bounds, &c.y_bounds, 1e-8);
        assert_vec_close(
            &format!("{ctx} y_constraints"),
            &d.y_constraints,
            &c.y_constraints,
            1e-8,
        );
        total_active += d
            .y_bounds
            .iter()
            .chain(&d.y_constraints)
            .filter(|y| **y != 0.0)
            .count();
    }
    // the generator must actually produce constrained problems
    assert!(
        total_active > 500,
        "only {total_active} active constraints in total"
    );
}

/// The study behind the default Clarabel settings (run with `--ignored --nocapture`): worst
/// disagreement with the dense solver over 500 random QPs, with and without polishing, and how
/// often Clarabel does not report `Solved`.
#[test]
#[ignore]
fn clarabel_tolerance_study() {
    for polish in [false, true] {
        for tol in [1e-10, 1e-12, 1e-13, 1e-14] {
            let mut rng = StdRng::seed_from_u64(20240611);
            let (mut worst, mut not_solved) = (0.0f64, 0);
            for _ in 0..500 {
                let o = random_gen(&mut rng);
                let qp = random_qp(&mut rng, o);
                let d = dense_solve(&qp).unwrap();
                let sp = dense_to_sparse(&qp);
                let settings = ClarabelQpSettings {
                    tol,
                    polish,
                    accept_almost_solved: false,
                    ..Default::default()
                };
                let mut sol = SparseQpSolution::default();
                match ClarabelQpSolver::new(settings).solve(&sp, &mut sol) {
                    Ok(_) => worst = worst.max(max_rel_diff(&d, &sol, qp.n())),
                    Err(_) => not_solved += 1,
                }
            }
            eprintln!("polish {polish}, tol {tol:e}: worst {worst:e}, not Solved {not_solved}");
        }
    }
}

#[test]
fn declared_diagonal_blocks_give_the_same_solution() {
    let mut rng = StdRng::seed_from_u64(41);
    let (sizes, m) = ([4usize, 5, 3], 14);
    let n: usize = sizes.iter().sum();
    for trial in 0..20 {
        let mut qp = DenseQp::new(n, m);
        let mut start = 0;
        for &b in &sizes {
            // An SPD block M M' + I.
            let M = Mat::<f64>::from_fn(b, b, |_, _| rng.gen_range(-1.0..1.0));
            for i in 0..b {
                for j in 0..b {
                    let v: f64 = (0..b).map(|l| M[(i, l)] * M[(j, l)]).sum();
                    qp.H[(start + i, start + j)] = v + if i == j { 1.0 } else { 0.0 };
                }
            }
            start += b;
        }
        for i in 0..n {
            qp.g[i] = rng.gen_range(-3.0..3.0);
            qp.lb[i] = -1.0;
            qp.ub[i] = 1.0;
        }
        for r in 0..m {
            for j in 0..n {
                qp.A[(r, j)] = rng.gen_range(-1.0..1.0);
            }
            qp.lbA[r] = -0.5;
            qp.ubA[r] = 0.7;
        }
        let plain = dense_solve(&qp).unwrap();
        let mut blocked = DenseQpSolver::new(n, m, DenseQpSettings::default());
        blocked.set_diagonal_blocks(&sizes).unwrap();
        let mut sol = QpSolution::new(n, m);
        blocked.solve(&qp, &mut sol).unwrap();
        assert_vec_close(&format!("trial {trial} z"), &sol.z, &plain.z, 1e-10);
        assert_vec_close(
            &format!("trial {trial} y_bounds"),
            &sol.y_bounds,
            &plain.y_bounds,
            1e-10,
        );
        assert_vec_close(
            &format!("trial {trial} y_constraints"),
            &sol.y_constraints,
            &plain.y_constraints,
            1e-10,
        );
    }
    let mut s = DenseQpSolver::new(n, m, DenseQpSettings::default());
    assert!(matches!(
        s.set_diagonal_blocks(&[4, 4]),
        Err(QpError::DimensionMismatch { .. })
    ));
}
