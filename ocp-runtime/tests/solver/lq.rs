//! Linear-quadratic problems: the SQP against the discrete Riccati recursion, and the two QP
//! backends against each other on constrained problems.

use crate::models::{Lq, LqBox};
use nalgebra::{SMatrix, SVector};
use ocp_runtime::{Problem, QpBackend, SolveStatus, SqpOptions};

const X0: [f64; 4] = [1.0, -0.5, 0.8, 0.3];

#[test]
fn unconstrained_lq_equals_riccati_in_one_iteration() {
    let z = [0.0; 2];
    let (a, b) = Lq::discrete_dynamics_jacobian(&[0.0; 4], &z, &[]);
    let A = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[i][j]);
    let B = SMatrix::<f64, 4, 2>::from_fn(|i, j| b[i][j]);
    let (x, u, p) = (
        SVector::<f64, 4>::zeros(),
        SVector::<f64, 2>::zeros(),
        SVector::<f64, 0>::zeros(),
    );
    let mut Q = SMatrix::<f64, 4, 4>::zeros();
    let mut S = SMatrix::<f64, 2, 4>::zeros();
    let mut R = SMatrix::<f64, 2, 2>::zeros();
    <Lq as Problem<4, 2, 0, 0, 0>>::stage_cost_hess(&x, &u, &p, &mut Q, &mut S, &mut R);
    let mut Pn = SMatrix::<f64, 4, 4>::zeros();
    <Lq as Problem<4, 2, 0, 0, 0>>::terminal_cost_hess(&x, &p, &mut Pn);
    // Riccati with the cross term S (cost 1/2 x'Qx + u'Sx + 1/2 u'Ru).
    let n = Lq::N;
    let mut K = vec![SMatrix::<f64, 2, 4>::zeros(); n];
    let mut P = Pn;
    for k in (0..n).rev() {
        let M = R + B.transpose() * P * B;
        let N_ = S + B.transpose() * P * A;
        K[k] = M.cholesky().unwrap().solve(&N_);
        P = Q + A.transpose() * P * A - N_.transpose() * K[k];
        P = (P + P.transpose()) * 0.5;
    }
    let mut s = Lq::solver_with(SqpOptions {
        tol: 1e-10,
        ..Default::default()
    });
    s.set_initial_state(&X0).unwrap();
    let report = s.solve().unwrap();
    assert_eq!(report.status, SolveStatus::Converged);
    assert_eq!(report.iterations, 1, "a QP solves an LQ problem exactly");
    let mut xk = SVector::<f64, 4>::from(X0);
    for k in 0..n {
        let uk = -K[k] * xk;
        for c in 0..2 {
            let got = s.control(k)[c];
            assert!(
                (got - uk[c]).abs() <= 1e-10,
                "u[{k}][{c}]: sqp {got} vs riccati {}",
                uk[c]
            );
        }
        xk = A * xk + B * uk;
        for i in 0..4 {
            let got = s.state(k + 1)[i];
            assert!(
                (got - xk[i]).abs() <= 1e-10,
                "x[{}][{i}]: sqp {got} vs riccati {}",
                k + 1,
                xk[i]
            );
        }
    }
    // The optimal cost is 1/2 x0' P_0 x0.
    let x0 = SVector::<f64, 4>::from(X0);
    let j = 0.5 * (x0.transpose() * P * x0)[0];
    assert!(
        (s.objective() - j).abs() <= 1e-10 * j,
        "objective {} vs {j}",
        s.objective()
    );
}

/// Per-stage vectors of a solution.
type Stages = Vec<Vec<f64>>;

/// Controls, states, constraint multipliers and objective of the box-constrained problem.
fn solve_box(backend: QpBackend) -> (Stages, Stages, Stages, f64) {
    let mut s = LqBox::solver_with(SqpOptions {
        tol: 1e-9,
        qp: backend,
        ..Default::default()
    });
    s.set_initial_state(&X0).unwrap();
    let report = s.solve().unwrap();
    assert_eq!(
        report.status,
        SolveStatus::Converged,
        "{backend:?}: {report:?}"
    );
    assert!(report.kkt.max() <= 1e-9, "{backend:?}: {:?}", report.kkt);
    let n = LqBox::N;
    let u = (0..n).map(|k| s.control(k).to_vec()).collect();
    let x = (0..=n).map(|k| s.state(k).to_vec()).collect();
    let mu = (0..=n)
        .map(|k| s.constraint_multipliers(k).to_vec())
        .collect();
    (u, x, mu, s.objective())
}

#[test]
fn constrained_lq_backends_agree_and_kkt_holds() {
    let (ud, xd, md, fd) = solve_box(QpBackend::Dense);
    let (uc, xc, mc, fc) = solve_box(QpBackend::Clarabel);
    for k in 0..ud.len() {
        for c in 0..2 {
            assert!(
                (ud[k][c] - uc[k][c]).abs() <= 1e-8,
                "u[{k}][{c}]: {} vs {}",
                ud[k][c],
                uc[k][c]
            );
        }
    }
    for k in 0..xd.len() {
        for i in 0..4 {
            assert!((xd[k][i] - xc[k][i]).abs() <= 1e-8, "x[{k}][{i}]");
        }
        for r in 0..md[k].len() {
            assert!(
                (md[k][r] - mc[k][r]).abs() <= 1e-7,
                "mu[{k}][{r}]: {} vs {}",
                md[k][r],
                mc[k][r]
            );
        }
    }
    assert!((fd - fc).abs() <= 1e-9 * fd.abs().max(1.0));
    // Constraints are active, so the test exercises the active set.
    let active = md.iter().flatten().filter(|m| m.abs() > 1e-6).count();
    assert!(active >= 3, "only {active} active constraints");
    // Feasibility of the returned trajectory.
    for k in 0..ud.len() {
        assert!(ud[k][0].abs() <= 1.0 + 1e-9 && ud[k][1].abs() <= 0.8 + 1e-9);
        assert!(ud[k][0] + ud[k][1] <= 1.2 + 1e-9);
    }
    for x in xd.iter().skip(1) {
        assert!(x[1] >= -0.6 - 1e-9 && x[2] + 0.5 * x[3] <= 1.0 + 1e-9);
    }
    assert!(xd.last().unwrap()[0].abs() <= 0.3 + 1e-9);
}
