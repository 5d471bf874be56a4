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
