//! Every error path: wrong lengths, non-finite input, invalid options, the iteration limit, an
//! infeasible constraint set. Never a panic, never a NaN control.

use crate::models::UnicycleObs;
use ocp_runtime::qp::QpError;
use ocp_runtime::{Error, HessianApprox, QpBackend, SolveStatus, SqpOptions, ocp};

#[test]
fn wrong_lengths_are_errors() {
    let mut s = UnicycleObs::solver();
    assert_eq!(
        s.set_initial_state(&[1.0, 2.0]),
        Err(Error::WrongLength {
            what: "initial state",
            expected: 3,
            found: 2
        })
    );
    assert!(matches!(
        s.set_params(&[1.0; 4]),
        Err(Error::WrongLength {
            expected: 3,
            found: 4,
            ..
        })
    ));
    assert!(matches!(
        s.set_control_guess(0, &[1.0]),
        Err(Error::WrongLength { .. })
    ));
    assert!(matches!(
        s.set_state_guess(31, &[0.0; 3]),
        Err(Error::StageOutOfRange {
            stage: 31,
            last: 30,
            ..
        })
    ));
    assert!(matches!(
        s.set_control_guess(30, &[0.0; 2]),
        Err(Error::StageOutOfRange {
            stage: 30,
            last: 29,
            ..
        })
    ));
    assert!(matches!(
        s.set_stage_params(31, &[0.0; 3]),
        Err(Error::StageOutOfRange { .. })
    ));
    assert!(matches!(
        s.rti_feedback(&[0.0; 2]),
        Err(Error::WrongLength { .. })
    ));
}

#[test]
fn non_finite_inputs_are_errors() {
    let mut s = UnicycleObs::solver();
    assert_eq!(
        s.set_initial_state(&[1.0, f64::NAN, 0.0]),
        Err(Error::NonFinite {
            what: "initial state",
            index: 1
        })
    );
    assert!(matches!(
        s.set_params(&[f64::INFINITY, 0.0, 0.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        s.set_state_guess(3, &[0.0, 0.0, f64::NEG_INFINITY]),
        Err(Error::NonFinite { index: 2, .. })
    ));
    assert!(matches!(
        s.set_control_guess(3, &[f64::NAN, 0.0]),
        Err(Error::NonFinite { .. })
    ));
    s.rti_prepare();
    assert!(matches!(
        s.rti_feedback(&[f64::NAN, 0.0, 0.0]),
        Err(Error::NonFinite { .. })
    ));
}

#[test]
fn accessors_past_the_horizon_are_none() {
    let mut s = UnicycleObs::solver();
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    assert_eq!(s.try_control(UnicycleObs::N), None);
    assert_eq!(s.try_state(UnicycleObs::N + 1), None);
    assert_eq!(
        s.try_control(UnicycleObs::N - 1),
        Some(s.control(UnicycleObs::N - 1))
    );
    assert_eq!(s.try_state(UnicycleObs::N), Some(&[1.0, 1.0, 0.0][..]));
}

#[test]
fn solve_needs_an_initial_state_and_feedback_needs_prepare() {
    let mut s = UnicycleObs::solver();
    assert_eq!(s.solve(), Err(Error::MissingInitialState));
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    assert_eq!(s.rti_feedback(&[1.0, 1.0, 0.0]), Err(Error::NotPrepared));
}

#[test]
fn invalid_options_are_reported_by_the_first_fallible_call() {
    for (opts, field) in [
        (
            SqpOptions {
                tol: -1.0,
                ..Default::default()
            },
            "tol",
        ),
        (
            SqpOptions {
                tol: f64::NAN,
                ..Default::default()
            },
            "tol",
        ),
        (
            SqpOptions {
                max_iter: 0,
                ..Default::default()
            },
            "max_iter",
        ),
        (
            SqpOptions {
                regularization: 1e300,
                ..Default::default()
            },
            "regularization",
        ),
        (
            SqpOptions {
                regularization: 0.0,
                ..Default::default()
            },
            "regularization",
        ),
        (
            SqpOptions {
                backtrack: 1.5,
                ..Default::default()
            },
            "backtrack",
        ),
        (
            SqpOptions {
                screening: -0.1,
                ..Default::default()
            },
            "screening",
        ),
        (
            SqpOptions {
                screening: f64::NAN,
                ..Default::default()
            },
            "screening",
        ),
        // The problem does not declare `hessian exact;`.
        (
            SqpOptions {
                hessian: HessianApprox::Exact,
                ..Default::default()
            },
            "hessian",
        ),
        (
            SqpOptions {
                hessian: HessianApprox::Exact,
                qp: QpBackend::Clarabel,
                ..Default::default()
            },
            "hessian",
        ),
    ] {
        let mut s = UnicycleObs::solver_with(opts);
        match s.set_initial_state(&[1.0, 1.0, 0.0]) {
            Err(Error::InvalidOption { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected an invalid `{field}`, got {other:?}"),
        }
    }
}

#[test]
fn iteration_limit_is_a_status() {
    let mut s = UnicycleObs::solver_with(SqpOptions {
        max_iter: 2,
        ..Default::default()
    });
    s.set_params(&[6.5, 4.0, 0.0]).unwrap();
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::IterationLimit);
    assert_eq!(r.iterations, 2);
    assert!(r.kkt.max() > 1e-6);
    assert!((0..30).all(|k| s.control(k).iter().all(|v| v.is_finite())));
}

ocp! {
    /// Bounds from params: `lo > hi` makes the problem infeasible.
    pub problem ParamBox {
        states [p];
        controls [a];
        params [lo, hi];
        horizon 5;
        dt 0.1;
        dynamics { dot(p) = a; }
        minimize { stage += sq(p) + sq(a); }
        subject_to { a in lo..=hi; }
    }
}

#[test]
fn infeasible_bounds_are_an_error_not_a_panic() {
    let mut s = ParamBox::solver();
    s.set_initial_state(&[1.0]).unwrap();
    s.set_params(&[1.0, -1.0]).unwrap();
    match s.solve() {
        Err(Error::Qp {
            source: QpError::Infeasible,
            ..
        }) => {}
        other => panic!("expected an infeasible QP, got {other:?}"),
    }
    // Feasible again once the params are fixed: nothing was lost.
    s.set_params(&[-1.0, 1.0]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged);
}

#[test]
fn unreachable_state_constraint_is_a_status() {
    ocp! {
        problem Unreachable {
            states [p, v];
            controls [a];
            horizon 10;
            dt 0.1;
            dynamics { dot(p) = v; dot(v) = a; }
            minimize { stage += sq(a); }
            subject_to { a in -1.0..=1.0; p >= 5.0; }
        }
    }
    let mut s = Unreachable::solver();
    s.set_initial_state(&[0.0, 0.0]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Infeasible, "{r:?}");
    assert!(r.kkt.feasibility > 1.0);
    // The returned point is the least-violating one the elastic steps reached: full throttle.
    assert!((0..10).all(|k| s.control(k)[0].is_finite()));
    assert!(s.control(0)[0] > 0.99, "{:?}", s.control(0));
}
