//! The convex part of the rows' curvature in the Gauss-Newton Hessian, on two carts that only a
//! convex row couples (a tether): every backend converges to the exact-Hessian interior point's
//! optimum, and the condensed Hessian keeps the carts apart even with the tether active.

use ocp_runtime::{Algorithm, HessianApprox, QpBackend, SolveStatus, SqpOptions, ocp};

ocp! {
    /// Two carts pulled to 0 and 3 by their costs and held within 1 of each other.
    problem Tethered {
        states [p1, v1, p2, v2];
        controls [a1, a2];
        horizon 20;
        dt 0.1;
        hessian exact;
        dynamics {
            dot(p1) = v1;
            dot(v1) = a1;
            dot(p2) = v2;
            dot(v2) = a2;
        }
        minimize {
            stage += sq(p1) + sq(p2 - 3.0) + 0.1 * (sq(a1) + sq(a2));
            terminal += 10.0 * (sq(p1) + sq(p2 - 3.0));
        }
        subject_to {
            a1 in -3.0..=3.0;
            a2 in -3.0..=3.0;
            sq(p1 - p2) <= 1.0;
        }
    }
}

const START: [f64; 4] = [0.5, 0.0, 1.0, 0.0];

#[test]
fn a_convex_coupling_row_converges_with_every_backend_and_keeps_the_groups() {
    let mut ip = Tethered::solver_with(SqpOptions::trajectory());
    ip.set_initial_state(&START).unwrap();
    let exact = ip.solve().unwrap();
    assert_eq!(exact.status, SolveStatus::Converged, "{exact}");
    let n = Tethered::N;
    let gap = |s: &TetheredSolver| {
        (1..=n)
            .map(|k| (s.state(k)[0] - s.state(k)[2]).abs())
            .fold(0.0, f64::max)
    };
    assert!((gap(&ip) - 1.0).abs() < 1e-6, "the tether is active");
    for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
        let mut s = Tethered::solver_with(SqpOptions {
            tol: 1e-8,
            qp,
            hessian: HessianApprox::GaussNewton,
            algorithm: Algorithm::Sqp,
            ..Default::default()
        });
        s.set_initial_state(&START).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{qp:?}: {r}");
        assert!(
            (r.objective - exact.objective).abs() <= 1e-7 * exact.objective,
            "{qp:?}: {} vs {}",
            r.objective,
            exact.objective
        );
        assert!(gap(&s) <= 1.0 + 1e-8, "{qp:?}");
        if qp == QpBackend::Dense {
            // One block per cart, a1 then a2 stage by stage, with the tether's multipliers set.
            assert_eq!(s.qp_blocks(), [n, n]);
            let (dense, _) = s.export_qp().unwrap();
            for i in 0..2 * n {
                for j in 0..2 * n {
                    if i / n != j / n {
                        assert_eq!(dense.H[(i, j)], 0.0, "H[({i}, {j})]");
                    }
                }
            }
        }
    }
}
