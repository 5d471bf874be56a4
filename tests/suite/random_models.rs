//! Random well-formed models (drawn by `build.rs` from a fixed seed: random expressions over
//! states, controls and params, `sqrt`, `hypot` and `powf` near 0, long sums) through `solve()`
//! and the real-time iteration, from random initial states and params, with every QP backend.
//! Whatever the model does, the solver never panics, never reports `Converged` with a
//! non-finite or unmet KKT residual, never hands back a non-finite control or one outside its
//! bounds, and fails only with the errors documented for a model or a QP (valid input is never
//! called invalid).

use ocp_runtime::{Error, QpBackend, SolveReport, SolveStatus, SqpOptions, ocp};
use proptest::prelude::*;

include!(concat!(env!("OUT_DIR"), "/random_models.rs"));

/// Every control of every model lies in [-1, 1].
const U_MAX: f64 = 1.0;
const TOL: f64 = 1e-6;

/// The error is one a valid call may return: the model's values or derivatives are not finite
/// somewhere, a QP failed (with its reason), or the SQP stalled at a feasible point.
fn assert_documented(e: &Error) {
    assert!(
        matches!(
            e,
            Error::ModelNonFinite { .. } | Error::Qp { .. } | Error::Stalled { .. }
        ),
        "valid input gave {e:?}"
    );
    assert!(!e.to_string().is_empty());
}

/// What a successful call may report.
fn assert_report(r: &SolveReport) {
    if r.status == SolveStatus::Converged {
        let k = r.kkt;
        for part in [k.stationarity, k.feasibility, k.complementarity] {
            assert!(part.is_finite() && part <= TOL, "Converged with {k:?}");
        }
        assert!(r.objective.is_finite());
    }
}

/// Controls handed back: finite and within their bounds.
fn assert_controls(us: impl Iterator<Item = f64>) {
    for u in us {
        assert!(u.is_finite() && u.abs() <= U_MAX + 1e-9, "control {u}");
    }
}

/// One property test per model: random initial states (0 exactly among them, where `sqrt` and
/// `hypot` have no derivative) and params; a solve, then three real-time iterations along the
/// predicted states after a shift, with each QP backend.
macro_rules! check {
    ($m:ident, $test:ident) => {
        proptest! {
            #![proptest_config(ProptestConfig {
                cases: 6,
                failure_persistence: None,
                ..ProptestConfig::default()
            })]
            #[test]
            fn $test(
                x0 in prop::collection::vec(prop_oneof![Just(0.0), -2.0..2.0f64], $m::NX),
                p in prop::collection::vec(-1.0..1.0f64, $m::NP),
            ) {
                for qp in [QpBackend::Dense, QpBackend::Riccati, QpBackend::Clarabel] {
                    let mut s = $m::solver_with(SqpOptions {
                        tol: TOL,
                        max_iter: 50,
                        qp,
                        ..Default::default()
                    });
                    s.set_params(&p).unwrap();
                    s.set_initial_state(&x0).unwrap();
                    match s.solve() {
                        Ok(r) => {
                            assert_report(&r);
                            assert_controls((0..$m::N).flat_map(|k| s.control(k).to_vec()));
                        }
                        Err(e) => assert_documented(&e),
                    }
                    for _ in 0..3 {
                        let x1 = s.state(1).to_vec();
                        s.shift();
                        s.rti_prepare();
                        match s.rti_feedback(&x1) {
                            Ok(r) => {
                                assert_report(&r);
                                assert_controls((0..$m::N).flat_map(|k| s.control(k).to_vec()));
                            }
                            Err(e) => assert_documented(&e),
                        }
                    }
                }
            }
        }
    };
}

each_random_model!(check);
