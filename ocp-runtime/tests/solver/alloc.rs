//! The solver allocates nothing after construction: the counting allocator watches `solve`,
//! `rti_prepare`, `rti_feedback` and `shift`.

use crate::counting::allocations;
use crate::models::{UnicycleExact, UnicycleObs};
use ocp_runtime::{HessianApprox, SqpOptions};

#[test]
fn solve_rti_and_shift_allocate_nothing() {
    let mut s = UnicycleObs::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    for k in 0..=UnicycleObs::N {
        let a = k as f64 / UnicycleObs::N as f64;
        let x: Vec<f64> = x0.iter().zip(&xr).map(|(s, r)| s + a * (r - s)).collect();
        s.set_state_guess(k, &x).unwrap();
    }
    let (n, r) = allocations(|| s.solve());
    assert!(r.unwrap().iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
    let (n, ()) = allocations(|| s.shift());
    assert_eq!(n, 0, "shift allocated {n} times");
    let (n, r) = allocations(|| s.solve());
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
    let x1 = s.state(1).to_vec();
    s.shift();
    let (n, ()) = allocations(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
    let (n, r) = allocations(|| s.rti_feedback(&x1));
    r.unwrap();
    assert_eq!(n, 0, "rti_feedback allocated {n} times");
}

#[test]
fn exact_hessian_solve_allocates_nothing() {
    let mut s = UnicycleExact::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        hessian: HessianApprox::Exact,
        ..Default::default()
    });
    s.set_params(&[6.5, 4.0, 0.0]).unwrap();
    s.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let (n, r) = allocations(|| s.solve());
    assert!(r.unwrap().iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
}

/// A first solve right after construction allocates nothing either, on matrices large enough
/// for the dense products' blocked paths (their packing memory is taken when the solver is
/// made).
#[test]
fn first_solve_of_a_long_horizon_allocates_nothing() {
    let mut s = crate::models::Masses::solver();
    s.set_initial_state(&[0.0; 20]).unwrap();
    let (n, r) = allocations(|| s.solve());
    r.unwrap();
    assert_eq!(n, 0, "first solve allocated {n} times");
    let (n, ()) = allocations(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
}

ocp_runtime::ocp! {
    /// A stiff relaxation under Radau IIA steps, with the exact Hessian through them.
    problem StiffExact {
        states [y, z];
        controls [u];
        horizon 20;
        dt 1.0;
        integrator radau(stages = 3, steps = 2);
        hessian exact;
        dynamics {
            dot(y) = -1000.0 * (y - cos(z));
            dot(z) = u;
        }
        minimize {
            stage += sq(y - 0.5) + 0.1 * sq(u);
            terminal += 10.0 * sq(y - 0.5);
        }
        subject_to { u in -1.0..=1.0; z in 0.0..=3.0; }
    }
}

/// The implicit integrators' Newton iterations, sensitivities and Hessians live on the stack:
/// solves with them allocate nothing either, by the SQP and by the interior point.
#[test]
fn implicit_integrator_solves_allocate_nothing() {
    let sqp = SqpOptions {
        tol: 1e-8,
        max_iter: 200,
        hessian: HessianApprox::Exact,
        ..Default::default()
    };
    for options in [sqp, SqpOptions::trajectory()] {
        let mut s = StiffExact::solver_with(options);
        s.set_initial_state(&[0.0, 0.2]).unwrap();
        let (n, r) = allocations(|| s.solve());
        assert!(r.unwrap().iterations > 1);
        assert_eq!(n, 0, "{:?}: solve allocated {n} times", options.algorithm);
    }
}
