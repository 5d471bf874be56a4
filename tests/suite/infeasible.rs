//! Problems without a feasible point end `Infeasible` at the point that minimises the
//! violation, with its size in the report.

use ocp_runtime::{QpBackend, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A double integrator asked to reach `p = 10` at rest in one second with `|a| <= 1`.
    pub problem Unreachable {
        states [p, v];
        controls [a];
        horizon 10;
        dt 0.1;
        dynamics {
            dot(p) = v;
            dot(v) = a;
        }
        minimize {
            stage += 0.01 * sq(a);
        }
        subject_to {
            a in -1.0..=1.0;
        }
        terminal_constraints {
            p == 10.0;
            v == 0.0;
        }
    }
}

fn options() -> SqpOptions {
    SqpOptions {
        tol: 1e-8,
        max_iter: 200,
        ..Default::default()
    }
}

/// From rest, `|a| <= 1` for one second reaches at most `p = 0.5` (at `a = 1` throughout), while
/// `|v| <= 1` stays below `10 - p`: the least largest violation is `10 - 0.5 = 9.5`, there.
#[test]
fn an_unreachable_terminal_state_ends_at_the_least_violation() {
    for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
        let mut s = Unreachable::solver_with(SqpOptions { qp, ..options() });
        s.set_initial_state(&[0.0, 0.0]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Infeasible, "{qp:?}: {r:?}");
        assert!((r.violation - 9.5).abs() < 1e-8, "{qp:?}: {r:?}");
        assert_eq!(r.violation, r.kkt.feasibility);
        for k in 0..Unreachable::N {
            let u = s.control(k)[0];
            assert!((u - 1.0).abs() < 1e-8, "{qp:?}: u{k} = {u}");
        }
        let end = s.state(Unreachable::N);
        assert!(
            (end[0] - 0.5).abs() < 1e-8 && (end[1] - 1.0).abs() < 1e-8,
            "{end:?}"
        );
        // Both methods together: the SQP's elastic steps, then the interior point's certificate.
        assert!(r.iterations <= 15, "{qp:?}: {r:?}");
    }
}

/// Within reach, the same rows converge with no violation left.
#[test]
fn a_reachable_terminal_state_converges() {
    let mut s = Unreachable::solver_with(options());
    s.set_initial_state(&[9.8, 0.5]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
    assert!(r.violation <= 1e-8, "{r:?}");
    let end = s.state(Unreachable::N);
    assert!(
        (end[0] - 10.0).abs() <= 1e-8 && end[1].abs() <= 1e-8,
        "{end:?}"
    );
}

/// `sqrt(x)` in the cost with `x >= 0`: the level runs down to 0, where the cost's derivative
/// is infinite, so no KKT point exists. Every backend says so, naming the likely cause (the
/// dense one ended `Infeasible` at a feasible point after 87 iterations), or stops at the
/// iteration limit with the stationarity residual it could not bring down (the interior points:
/// Clarabel, and the Riccati one, whose warm-started QPs creep towards the level 0 without
/// reaching it); none reports `Converged` or `Infeasible`.
#[test]
fn an_infinite_derivative_at_the_minimiser_is_reported_as_such() {
    use crate::convex_qp::Concave;
    use ocp_runtime::{Error, HessianApprox};
    for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
        let mut s = Concave::solver_with(SqpOptions {
            tol: 1e-6,
            max_iter: 100,
            qp,
            hessian: HessianApprox::GaussNewton,
            ..Default::default()
        });
        s.set_initial_state(&[1.0]).unwrap();
        s.set_params(&[0.0]).unwrap();
        match s.solve() {
            Err(e @ (Error::ModelNonFinite { .. } | Error::Stalled { .. })) => {
                assert!(e.to_string().contains("sqrt"), "{e}");
            }
            Ok(r) if qp != QpBackend::Dense => {
                assert_eq!(r.status, SolveStatus::IterationLimit, "{r:?}");
                assert!(r.kkt.stationarity > 1e3, "{r:?}");
            }
            other => panic!("{qp:?}: {other:?}"),
        }
    }
}
