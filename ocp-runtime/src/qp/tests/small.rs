//! Hand-derived tiny QPs, the sign convention shared with Clarabel, and degenerate shapes.

use super::*;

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
        soft: Vec::new(),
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
