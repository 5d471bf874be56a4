//! Tests of the QP backends: hand-derived tiny QPs, random QPs against Clarabel and the KKT
//! conditions, warm starts, infeasible and invalid data.
#![allow(non_snake_case)]

use super::*;
use faer::Mat;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const INF: f64 = f64::INFINITY;

fn dense_solve(qp: &DenseQp) -> Result<QpSolution, QpError> {
    let mut s = DenseQpSolver::new(qp.n(), qp.m(), DenseQpSettings::default());
    let mut sol = QpSolution::new(qp.n(), qp.m());
    s.solve(qp, &mut sol).map(|_| sol)
}

/// Solves the dense QP with Clarabel through [`dense_to_sparse`] and maps the multipliers back.
fn clarabel_solve(qp: &DenseQp) -> Result<QpSolution, QpError> {
    let sp = dense_to_sparse(qp);
    let mut s = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut sol = SparseQpSolution::default();
    s.solve(&sp, &mut sol)?;
    let n = qp.n();
    Ok(QpSolution {
        z: sol.z,
        y_bounds: sol.y_ineq[..n].to_vec(),
        y_constraints: sol.y_ineq[n..].to_vec(),
    })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

fn assert_vec_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            close(*x, *y, tol),
            "{what}[{i}]: {x} vs {y} (diff {:e})",
            x - y
        );
    }
}

/// Maximum KKT violations at `sol`: (stationarity, primal infeasibility, complementarity,
/// wrong multiplier sign), each scaled to the data.
fn kkt_residuals(qp: &DenseQp, sol: &QpSolution) -> [f64; 4] {
    let (n, m) = (qp.n(), qp.m());
    let z = &sol.z;
    let mut stat: f64 = 0.0;
    let mut scale: f64 = 1.0;
    for i in 0..n {
        let mut r = qp.g[i] + sol.y_bounds[i];
        let mut s = qp.g[i].abs() + sol.y_bounds[i].abs();
        for j in 0..n {
            let h = if i >= j { qp.H[(i, j)] } else { qp.H[(j, i)] };
            r += h * z[j];
            s += (h * z[j]).abs();
        }
        for k in 0..m {
            r += qp.A[(k, i)] * sol.y_constraints[k];
            s += (qp.A[(k, i)] * sol.y_constraints[k]).abs();
        }
        stat = stat.max(r.abs());
        scale = scale.max(s);
    }
    let mut prim: f64 = 0.0;
    let mut comp: f64 = 0.0;
    let mut sign: f64 = 0.0;
    let mut side = |v: f64, l: f64, u: f64, y: f64| {
        let sc = 1.0 + v.abs();
        prim = prim.max((l - v) / sc).max((v - u) / sc);
        if y > 0.0 {
            comp = comp.max(y.min(1.0) * (u - v).abs() / sc);
            if u == INF {
                sign = sign.max(y);
            }
        } else if y < 0.0 {
            comp = comp.max((-y).min(1.0) * (v - l).abs() / sc);
            if l == -INF {
                sign = sign.max(-y);
            }
        }
    };
    for i in 0..n {
        side(z[i], qp.lb[i], qp.ub[i], sol.y_bounds[i]);
    }
    for k in 0..m {
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z[j]).sum();
        side(v, qp.lbA[k], qp.ubA[k], sol.y_constraints[k]);
    }
    [stat / scale, prim, comp, sign]
}

fn assert_kkt(qp: &DenseQp, sol: &QpSolution) {
    let [stat, prim, comp, sign] = kkt_residuals(qp, sol);
    assert!(stat <= 1e-9, "stationarity residual {stat:e}");
    assert!(prim <= 1e-8, "primal infeasibility {prim:e}");
    assert!(comp <= 1e-8, "complementarity {comp:e}");
    assert!(sign == 0.0, "multiplier of an absent side {sign:e}");
}

fn identity_qp(n: usize, m: usize) -> DenseQp {
    let mut qp = DenseQp::new(n, m);
    for i in 0..n {
        qp.H[(i, i)] = 1.0;
    }
    qp
}

/// Both backends on a tiny QP with a known solution.
fn check_tiny(qp: &DenseQp, z: &[f64], yb: &[f64], yc: &[f64]) {
    for (name, sol) in [
        ("dense", dense_solve(qp).unwrap()),
        ("clarabel", clarabel_solve(qp).unwrap()),
    ] {
        let tol = if name == "dense" { 1e-12 } else { 1e-8 };
        assert_vec_close(&format!("{name} z"), &sol.z, z, tol);
        assert_vec_close(&format!("{name} y_bounds"), &sol.y_bounds, yb, tol);
        assert_vec_close(
            &format!("{name} y_constraints"),
            &sol.y_constraints,
            yc,
            tol,
        );
        assert_kkt(qp, &sol);
    }
}

#[test]
fn tiny_upper_bound_active() {
    // min 1/2 |z|^2 - z0 - z1, z0 <= 0.5: z = (0.5, 1), H z + g = (-0.5, 0) so y0 = 0.5 >= 0.
    let mut qp = identity_qp(2, 0);
    qp.g = vec![-1.0, -1.0];
    qp.ub[0] = 0.5;
    qp.lb[1] = -3.0;
    check_tiny(&qp, &[0.5, 1.0], &[0.5, 0.0], &[]);
}

#[test]
fn tiny_lower_bound_active() {
    // min 1/2 z^2 + z, z >= 0 (and z <= 5): z = 0, H z + g = 1 so y = -1 <= 0.
    let mut qp = identity_qp(1, 0);
    qp.g = vec![1.0];
    qp.lb[0] = 0.0;
    qp.ub[0] = 5.0;
    check_tiny(&qp, &[0.0], &[-1.0], &[]);
}

#[test]
fn tiny_equality_row() {
    // min 1/2 |z|^2, z0 + z1 = 1: z = (0.5, 0.5), z + y (1, 1) = 0 so y = -0.5.
    let mut qp = identity_qp(2, 1);
    qp.A[(0, 0)] = 1.0;
    qp.A[(0, 1)] = 1.0;
    qp.lbA[0] = 1.0;
    qp.ubA[0] = 1.0;
    check_tiny(&qp, &[0.5, 0.5], &[0.0, 0.0], &[-0.5]);
}

#[test]
fn tiny_row_upper_active() {
    // min z0^2 + 1/2 z1^2 - 2 z0 - z1, z0 + z1 <= 1:
    // 2 z0 - 2 + y = 0, z1 - 1 + y = 0, z0 + z1 = 1  =>  y = 2/3, z = (2/3, 1/3).
    let mut qp = identity_qp(2, 1);
    qp.H[(0, 0)] = 2.0;
    qp.g = vec![-2.0, -1.0];
    qp.A[(0, 0)] = 1.0;
    qp.A[(0, 1)] = 1.0;
    qp.lbA[0] = -10.0;
    qp.ubA[0] = 1.0;
    check_tiny(&qp, &[2.0 / 3.0, 1.0 / 3.0], &[0.0, 0.0], &[2.0 / 3.0]);
}

#[test]
fn tiny_row_lower_active_and_bound() {
    // min 1/2 |z|^2, z0 - z1 >= 1, z1 >= -0.25:
    // without the bound z = (0.5, -0.5); with it z1 = -0.25, z0 = 0.75.
    // Stationarity: z0 + y = 0 => y = -0.75; z1 - y + yb = 0 => yb = 0.25 - 0.75 = -0.5.
    let mut qp = identity_qp(2, 1);
    qp.A[(0, 0)] = 1.0;
    qp.A[(0, 1)] = -1.0;
    qp.lbA[0] = 1.0;
    qp.lb[1] = -0.25;
    check_tiny(&qp, &[0.75, -0.25], &[0.0, -0.5], &[-0.75]);
}

#[test]
fn tiny_equality_bound_and_inactive_row() {
    // min 1/2 |z - (1, 2)|^2, z1 = 0 (bound equality), z0 + z1 <= 10 inactive:
    // z = (1, 0), y_b1 = -(z1 - 2) = 2.
    let mut qp = identity_qp(2, 1);
    qp.g = vec![-1.0, -2.0];
    qp.lb[1] = 0.0;
    qp.ub[1] = 0.0;
    qp.A[(0, 0)] = 1.0;
    qp.A[(0, 1)] = 1.0;
    qp.ubA[0] = 10.0;
    check_tiny(&qp, &[1.0, 0.0], &[0.0, 2.0], &[0.0]);
}

#[test]
fn clarabel_sign_convention_with_equality_rows() {
    // min 1/2 |z|^2 - 2 z0, E: z0 + z1 = 1, G: z0 <= 0.5 (two-sided with an infinite side).
    // z = (0.5, 0.5); stationarity: z0 - 2 + y_e + y_g = 0, z1 + y_e = 0
    // => y_e = -0.5, y_g = 2 - 0.5 + 0.5 = 2.
    let qp = SparseQp {
        n: 2,
        n_eq: 1,
        n_ineq: 2,
        P: vec![(0, 0, 0.5), (0, 0, 0.5), (1, 1, 1.0)], // duplicates are summed
        q: vec![-2.0, 0.0],
        E: vec![(0, 0, 1.0), (0, 1, 1.0)],
        e: vec![1.0],
        G: vec![(0, 0, 1.0), (1, 1, 1.0)],
        lo: vec![-INF, -INF],
        hi: vec![0.5, INF],
    };
    let mut s = ClarabelQpSolver::new(ClarabelQpSettings::default());
    let mut sol = SparseQpSolution::default();
    s.solve(&qp, &mut sol).unwrap();
    assert_vec_close("z", &sol.z, &[0.5, 0.5], 1e-8);
    assert_vec_close("y_eq", &sol.y_eq, &[-0.5], 1e-8);
    assert_vec_close("y_ineq", &sol.y_ineq, &[2.0, 0.0], 1e-8);
    // Lower side active instead.
    let qp2 = SparseQp {
        q: vec![0.0, 0.0],
        lo: vec![0.8, -INF],
        hi: vec![INF, INF],
        ..qp
    };
    s.solve(&qp2, &mut sol).unwrap();
    // min 1/2 |z|^2, z0 + z1 = 1, z0 >= 0.8: z = (0.8, 0.2); z1 + y_e = 0 => y_e = -0.2;
    // z0 + y_e + y_g = 0 => y_g = -0.6 <= 0 (lower side active).
    assert_vec_close("z", &sol.z, &[0.8, 0.2], 1e-8);
    assert_vec_close("y_eq", &sol.y_eq, &[-0.2], 1e-8);
    assert_vec_close("y_ineq", &sol.y_ineq, &[-0.6, 0.0], 1e-8);
}

/// Options of the random QP generator.
#[derive(Clone, Copy)]
struct Gen {
    n: usize,
    m: usize,
    /// Probability that a bound / row side is present (finite).
    p_side: f64,
    /// Probability of an equality row / bound.
    p_eq: f64,
    /// Scale of the gradient (larger pushes the unconstrained minimiser out of the box).
    g_scale: f64,
    /// Condition-number exponent of H.
    cond_exp: f64,
}

/// A random strictly convex QP with a known feasible point.
fn random_qp(rng: &mut StdRng, o: Gen) -> DenseQp {
    let (n, m) = (o.n, o.m);
    let mut qp = DenseQp::new(n, m);
    // H = U diag(d) U' with random U via B B' + diag (cheap, well defined)
    let B = Mat::<f64>::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    let mut H = &B * B.transpose();
    for i in 0..n {
        let d = 10f64.powf(rng.gen_range(0.0..o.cond_exp));
        H[(i, i)] += d;
    }
    let s = 1.0 / n as f64;
    for j in 0..n {
        for i in 0..n {
            qp.H[(i, j)] = H[(i, j)] * s;
        }
    }
    qp.g = (0..n)
        .map(|_| o.g_scale * rng.gen_range(-1.0..1.0))
        .collect();
    for i in 0..m {
        for j in 0..n {
            if rng.gen_bool(0.7) {
                qp.A[(i, j)] = rng.gen_range(-1.0..1.0);
            }
        }
    }
    let z0: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut n_eq = 0;
    let max_eq = n / 3;
    for i in 0..n {
        if n_eq < max_eq && rng.gen_bool(o.p_eq) {
            qp.lb[i] = z0[i];
            qp.ub[i] = z0[i];
            n_eq += 1;
            continue;
        }
        if rng.gen_bool(o.p_side) {
            qp.lb[i] = z0[i] - rng.gen_range(0.0..1.0);
        }
        if rng.gen_bool(o.p_side) {
            qp.ub[i] = z0[i] + rng.gen_range(0.0..1.0);
        }
    }
    for k in 0..m {
        let v: f64 = (0..n).map(|j| qp.A[(k, j)] * z0[j]).sum();
        if n_eq < max_eq && rng.gen_bool(o.p_eq) {
            qp.lbA[k] = v;
            qp.ubA[k] = v;
            n_eq += 1;
            continue;
        }
        if rng.gen_bool(o.p_side) {
            qp.lbA[k] = v - rng.gen_range(0.0..1.0);
        }
        if rng.gen_bool(o.p_side) {
            qp.ubA[k] = v + rng.gen_range(0.0..1.0);
        }
    }
    qp
}

fn random_gen(rng: &mut StdRng) -> Gen {
    Gen {
        n: rng.gen_range(2..=60),
        m: rng.gen_range(0..=100),
        p_side: rng.gen_range(0.3..1.0),
        p_eq: if rng.gen_bool(0.5) { 0.0 } else { 0.05 },
        g_scale: 10f64.powf(rng.gen_range(-1.0..1.5)),
        cond_exp: rng.gen_range(0.0..4.0),
    }
}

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

/// `qp` with one more row, `lo <= sum_j a(j) z_j <= hi`.
fn with_row(qp: &DenseQp, a: impl Fn(usize) -> f64, lo: f64, hi: f64) -> DenseQp {
    let (n, m) = (qp.n(), qp.m());
    let mut q = qp.clone();
    q.A.resize_with(m + 1, n, |_, j| a(j));
    q.lbA.push(lo);
    q.ubA.push(hi);
    q
}

/// The rows of `qp` truncated to the first `m`.
fn first_rows(qp: &DenseQp, m: usize) -> DenseQp {
    let mut q = qp.clone();
    q.A.resize_with(m, qp.n(), |_, _| 0.0);
    q.lbA.truncate(m);
    q.ubA.truncate(m);
    q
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

fn both_infeasible(qp: &DenseQp) {
    assert_eq!(dense_solve(qp).unwrap_err(), QpError::Infeasible);
    assert_eq!(clarabel_solve(qp).unwrap_err(), QpError::Infeasible);
}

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

#[test]
fn clarabel_dense_to_sparse_layout() {
    let mut qp = identity_qp(2, 1);
    qp.H[(1, 0)] = 0.5;
    qp.H[(0, 1)] = 0.5;
    qp.A[(0, 1)] = 3.0;
    qp.lbA[0] = -1.0;
    let sp = dense_to_sparse(&qp);
    assert_eq!(sp.n, 2);
    assert_eq!(sp.n_ineq, 3);
    assert_eq!(sp.P, vec![(0, 0, 1.0), (0, 1, 0.5), (1, 1, 1.0)]);
    assert_eq!(sp.G, vec![(0, 0, 1.0), (1, 1, 1.0), (2, 1, 3.0)]);
    assert_eq!(sp.lo[2], -1.0);
    assert_eq!(sp.hi[2], INF);
}

/// Largest relative difference between the dense solution and Clarabel's (through
/// [`dense_to_sparse`]) over `z` and all multipliers.
fn max_rel_diff(d: &QpSolution, c: &SparseQpSolution, n: usize) -> f64 {
    let dense = d.z.iter().chain(&d.y_bounds).chain(&d.y_constraints);
    let clar = c.z.iter().chain(&c.y_ineq[..n]).chain(&c.y_ineq[n..]);
    dense
        .zip(clar)
        .map(|(a, b)| (a - b).abs() / a.abs().max(b.abs()).max(1.0))
        .fold(0.0, f64::max)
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
    s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(
        s.block_paths,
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
    let st = s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(st.iterations, 0);
    let paths = s.block_paths;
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
    s.solve_warm(&qp, &mut warm).unwrap();
    assert_eq!(s.block_paths, [1, 0, 1], "second Cholesky-QR pass expected");
    assert_kkt(&qp, &warm);
    assert_vec_close("z", &warm.z, &cold.z, 1e-9);
    assert_vec_close(
        "y_constraints",
        &warm.y_constraints,
        &cold.y_constraints,
        1e-7,
    );
}

#[test]
fn unconstrained_and_free_rows() {
    // all sides infinite: the unconstrained minimiser -H^{-1} g, zero multipliers
    let mut qp = identity_qp(3, 2);
    qp.H[(0, 0)] = 2.0;
    qp.g = vec![2.0, -1.0, 0.5];
    qp.A[(0, 0)] = 1.0;
    qp.A[(1, 2)] = 3.0;
    check_tiny(&qp, &[-1.0, 1.0, -0.5], &[0.0; 3], &[0.0; 2]);
    // empty problem
    let qp = DenseQp::new(0, 0);
    let mut s = DenseQpSolver::new(0, 0, DenseQpSettings::default());
    let mut sol = QpSolution::new(0, 0);
    assert_eq!(s.solve(&qp, &mut sol).unwrap().iterations, 0);
    assert_eq!(s.solve_warm(&qp, &mut sol).unwrap().iterations, 0);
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
