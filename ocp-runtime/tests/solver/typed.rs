//! The solver where the sizes are known: options refused when the solver is made
//! (`try_solver_with`), and the array forms of the setters and getters, which do what the slice
//! forms do.

use crate::models::{LqBox, UnicycleExact, UnicycleObs};
use ocp_runtime::{Error, HessianApprox, QpBackend, SolveStatus, SqpOptions};

#[test]
fn invalid_options_are_refused_when_the_solver_is_made() {
    let bad = [
        (
            SqpOptions {
                tol: 0.0,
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
                hessian: HessianApprox::Exact,
                qp: QpBackend::Clarabel,
                ..Default::default()
            },
            "hessian",
        ),
        // A problem that declares no exact Hessian cannot use it.
        (
            SqpOptions {
                hessian: HessianApprox::Exact,
                ..Default::default()
            },
            "hessian",
        ),
    ];
    for (o, field) in bad {
        match UnicycleObs::try_solver_with(o) {
            Err(Error::InvalidOption { field: f, .. }) => assert_eq!(f, field),
            Err(e) => panic!("{field}: {e}"),
            Ok(_) => panic!("{field}: accepted"),
        }
        // The solver made without the check reports the same error from its first call.
        let mut s = UnicycleObs::solver_with(o);
        let later = s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap_err();
        assert!(matches!(later, Error::InvalidOption { field: f, .. } if f == field));
    }
    let exact = SqpOptions {
        hessian: HessianApprox::Exact,
        ..Default::default()
    };
    assert!(UnicycleExact::try_solver_with(exact).is_ok());
    let s = LqBox::try_solver_with(SqpOptions::default()).expect("the defaults are valid");
    assert_eq!(s.options(), &SqpOptions::default());
}

#[test]
fn array_forms_do_what_the_slice_forms_do() {
    let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
    let o = SqpOptions {
        tol: 1e-8,
        max_iter: 200,
        ..Default::default()
    };
    let mut a = UnicycleObs::try_solver_with(o).unwrap();
    let mut b = UnicycleObs::try_solver_with(o).unwrap();
    a.set_params_array(&xr).unwrap();
    b.set_params(&xr).unwrap();
    a.set_stage_params_array(UnicycleObs::N, &[6.0, 4.0, 0.0])
        .unwrap();
    b.set_stage_params(UnicycleObs::N, &[6.0, 4.0, 0.0])
        .unwrap();
    a.set_initial_state_array(&x0).unwrap();
    b.set_initial_state(&x0).unwrap();
    for k in 0..=UnicycleObs::N {
        let s = k as f64 / UnicycleObs::N as f64;
        let x: [f64; 3] = core::array::from_fn(|c| x0[c] + s * (xr[c] - x0[c]));
        a.set_state_guess_array(k, &x).unwrap();
        b.set_state_guess(k, &x).unwrap();
    }
    a.set_control_guess_array(0, &[0.1, 0.0]).unwrap();
    b.set_control_guess(0, &[0.1, 0.0]).unwrap();
    let (ra, rb) = (a.solve().unwrap(), b.solve().unwrap());
    assert_eq!(ra.status, SolveStatus::Converged);
    assert_eq!((ra.iterations, ra.objective), (rb.iterations, rb.objective));
    for k in 0..UnicycleObs::N {
        assert_eq!(a.control_array(k), b.control(k), "control {k}");
    }
    for k in 0..=UnicycleObs::N {
        assert_eq!(a.state_array(k), b.state(k), "state {k}");
        assert_eq!(a.params_array(k), b.params(k), "params {k}");
        assert_eq!(a.path_slack_array(k), b.path_slack(k), "slack {k}");
    }
    assert_eq!(a.terminal_slack_array(), b.terminal_slack());
    // The arrays are what the generated functions take: the model's next state from the
    // solution's first control is its stage 1.
    let next = UnicycleObs::discrete_dynamics(&a.state_array(0), &a.control_array(0), &xr);
    for (n, s) in next.iter().zip(a.state_array(1)) {
        assert!((n - s).abs() < 1e-7, "{n} vs {s}");
    }
    // The real-time iteration takes the measured state as an array too.
    a.shift();
    b.shift();
    a.rti_prepare();
    b.rti_prepare();
    let ra = a.rti_feedback_array(&next).unwrap();
    let rb = b.rti_feedback(&next).unwrap();
    assert_eq!(ra.status, SolveStatus::RealTimeIteration);
    assert_eq!(a.control_array(0), b.control(0));
    assert_eq!(ra.objective, rb.objective);
    // Non-finite values are still refused.
    assert!(matches!(
        a.set_initial_state_array(&[f64::NAN, 0.0, 0.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
}
