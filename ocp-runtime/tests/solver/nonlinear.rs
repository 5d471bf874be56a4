//! Nonlinear problems: full SQP to KKT 1e-6 from a cold start and from the straight-line guess,
//! the same solution from both QP backends.

use crate::models::UnicycleObs;
use ocp_runtime::{QpBackend, SolveStatus, SqpOptions};

fn opts(qp: QpBackend) -> SqpOptions {
    SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        qp,
        ..Default::default()
    }
}

fn line(x0: &[f64], xr: &[f64], k: usize, n: usize) -> Vec<f64> {
    x0.iter()
        .zip(xr)
        .map(|(a, b)| a + (k as f64 / n as f64) * (b - a))
        .collect()
}

fn unicycle(qp: QpBackend, straight: bool) -> (Vec<Vec<f64>>, f64) {
    let mut s = UnicycleObs::solver_with(opts(qp));
    let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    if straight {
        for k in 0..=UnicycleObs::N {
            s.set_state_guess(k, &line(&x0, &xr, k, UnicycleObs::N))
                .unwrap();
        }
    }
    let r = s.solve().unwrap();
    assert_eq!(
        r.status,
        SolveStatus::Converged,
        "{qp:?} straight={straight}: {r:?}"
    );
    assert!(r.kkt.max() <= 1e-6);
    check_unicycle_feasible(&s);
    let u = (0..UnicycleObs::N).map(|k| s.control(k).to_vec()).collect();
    (u, s.objective())
}

fn check_unicycle_feasible(s: &ocp_runtime::Solver<UnicycleObs, 3, 2, 3, 6, 0>) {
    for k in 1..=UnicycleObs::N {
        let x = s.state(k);
        let e1 = (x[0] - 3.0).powi(2) / 2.25 + (x[1] - 1.5).powi(2) / 0.25;
        let e2 = (x[0] - 3.5).powi(2) / 2.25 + (x[1] - 6.5).powi(2) / 0.25;
        assert!(e1 >= 1.0 - 1e-6 && e2 >= 1.0 - 1e-6, "stage {k}: {e1} {e2}");
        let next = UnicycleObs::discrete_dynamics(
            s.state(k - 1).try_into().unwrap(),
            s.control(k - 1).try_into().unwrap(),
            &[6.5, 4.0, 0.0],
        );
        for i in 0..3 {
            assert!((next[i] - x[i]).abs() <= 1e-6, "defect at stage {k}");
        }
    }
}

#[test]
fn unicycle_converges_from_both_guesses_with_both_backends() {
    for straight in [false, true] {
        let (ud, fd) = unicycle(QpBackend::Dense, straight);
        let (uc, fc) = unicycle(QpBackend::Clarabel, straight);
        assert!((fd - fc).abs() <= 1e-6 * fd, "objective {fd} vs {fc}");
        for k in 0..ud.len() {
            for c in 0..2 {
                assert!(
                    (ud[k][c] - uc[k][c]).abs() <= 1e-5,
                    "u[{k}][{c}] {} vs {}",
                    ud[k][c],
                    uc[k][c]
                );
            }
        }
    }
}
