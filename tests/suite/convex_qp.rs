//! Costs whose exact Hessian is not convex: under Gauss-Newton every QP stays convex because a
//! stage Hessian block is regularised by clipping its eigenvalues at `regularization` (the
//! documented meaning of that option), not by shifting its whole diagonal: a direction of
//! curvature -1e14 then costs 1e-8 in the QP instead of making the condensed Hessian
//! ill-conditioned.

use crate::fleet::counting::allocations;
use ocp_runtime::{HessianApprox, QpBackend, SolveReport, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A level driven down to a floor, its cost concave in the level (`sqrt`).
    pub problem Concave {
        states [x];
        controls [u];
        params [floor];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(x) = u;
        }
        minimize {
            stage += sqrt(x) + 0.01 * sq(u);
            terminal += sqrt(x);
        }
        subject_to {
            x >= floor;
            u in -2.0..=2.0;
        }
    }
}

fn solve(floor: f64, qp: QpBackend, tol: f64) -> (SolveReport, Vec<f64>) {
    let mut s = Concave::solver_with(SqpOptions {
        tol,
        max_iter: 200,
        hessian: HessianApprox::GaussNewton,
        qp,
        ..Default::default()
    });
    s.set_initial_state(&[1.0]).unwrap();
    s.set_params(&[floor]).unwrap();
    let r = s.solve().unwrap();
    (r, (0..=Concave::N).map(|k| s.state(k)[0]).collect())
}

/// The level runs down to its floor, where the cost's curvature is `-1 / (4 floor^1.5)`: every
/// backend converges to the same optimum with every state on or above the floor.
#[test]
fn concave_cost_converges_with_every_backend() {
    for floor in [1e-2, 1e-4] {
        let (dense, x) = solve(floor, QpBackend::Dense, 1e-6);
        assert_eq!(dense.status, SolveStatus::Converged, "floor {floor}");
        assert!(x.iter().all(|&x| x >= floor - 1e-9), "{x:?}");
        assert!((x[Concave::N] - floor).abs() < 1e-9, "ends on the floor");
        for qp in [QpBackend::Riccati, QpBackend::Clarabel] {
            let (r, y) = solve(floor, qp, 1e-6);
            assert_eq!(r.status, SolveStatus::Converged, "{qp:?}, floor {floor}");
            assert!((r.objective - dense.objective).abs() < 1e-8, "{qp:?}");
            assert!(x.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-6));
        }
    }
}

/// At a floor of 1e-8 the curvature is -2.5e11. A diagonal shift as large makes the QP
/// ill-conditioned and the SQP crawl (200 iterations without meeting 1e-8); clipped, it
/// converges in a few, with the structured and the sparse backend (the condensed one meets the
/// active state rows only to the rounding of the forward simulation, 1e-12 here, which this
/// curvature turns into a gradient error of 1e-1: it needs a floor of 1e-4 or above).
#[test]
fn strong_negative_curvature_is_clipped_not_shifted() {
    for qp in [QpBackend::Riccati, QpBackend::Clarabel] {
        let (r, x) = solve(1e-8, qp, 1e-8);
        assert_eq!(r.status, SolveStatus::Converged, "{qp:?}: {r:?}");
        assert!(r.iterations <= 10, "{qp:?}: {} iterations", r.iterations);
        assert!(x.iter().all(|&x| x >= 1e-8 - 1e-12));
    }
}

/// Clipping works in memory allocated with the solver.
#[test]
fn clipping_allocates_nothing() {
    let mut s = Concave::solver_with(SqpOptions {
        hessian: HessianApprox::GaussNewton,
        qp: QpBackend::Riccati,
        ..Default::default()
    });
    s.set_initial_state(&[1.0]).unwrap();
    s.set_params(&[1e-4]).unwrap();
    let (n, r) = allocations(|| s.solve());
    assert_eq!(r.unwrap().status, SolveStatus::Converged);
    assert_eq!(n, 0, "solve allocated {n} times");
}
