//! The real-time iteration: exact on linear-quadratic problems, and a closed loop that reaches
//! its target while keeping the constraints.

use crate::models::{LqBox, UnicycleObs};
use ocp_runtime::{SolveStatus, SqpOptions};

#[test]
fn one_rti_step_solves_a_linear_quadratic_problem() {
    let x0 = [1.0, -0.5, 0.8, 0.3];
    let mut full = LqBox::solver_with(SqpOptions {
        tol: 1e-10,
        ..Default::default()
    });
    full.set_initial_state(&x0).unwrap();
    full.solve().unwrap();

    // RTI: prepared at an unrelated guess, then fed the state.
    let mut rti = LqBox::solver();
    rti.set_initial_state(&[0.0; 4]).unwrap();
    rti.rti_prepare();
    let r = rti.rti_feedback(&x0).unwrap();
    assert_eq!(r.status, SolveStatus::RealTimeIteration);
    assert_eq!(r.iterations, 1);
    for k in 0..LqBox::N {
        for c in 0..2 {
            let (a, b) = (rti.control(k)[c], full.control(k)[c]);
            assert!((a - b).abs() <= 1e-9, "u[{k}][{c}]: rti {a} vs sqp {b}");
        }
    }
    assert_eq!(rti.state(0), &x0);
}

/// The exact unicycle over one interval (constant controls).
fn plant(x: &[f64], u: &[f64], dt: f64) -> [f64; 3] {
    let (v, w) = (u[0], u[1]);
    let th = x[2] + w * dt;
    if w.abs() < 1e-9 {
        [x[0] + v * dt * x[2].cos(), x[1] + v * dt * x[2].sin(), th]
    } else {
        [
            x[0] + v / w * (th.sin() - x[2].sin()),
            x[1] - v / w * (th.cos() - x[2].cos()),
            th,
        ]
    }
}

/// Closed loop of `updates` steps from (1, 1, 0), RTI or full SQP after the first full solve;
/// returns the final pose and the smallest obstacle level along the nodes.
fn closed_loop(rti: bool, updates: usize) -> ([f64; 3], f64) {
    let xr = [6.5, 4.0, 0.0];
    let mut s = UnicycleObs::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    s.set_params(&xr).unwrap();
    let mut x = [1.0, 1.0, 0.0];
    s.set_initial_state(&x).unwrap();
    s.solve().unwrap();
    let mut worst = f64::INFINITY;
    for _ in 0..updates {
        let u = [s.control(0)[0], s.control(0)[1]];
        assert!(
            (-0.25 - 1e-9..=0.6 + 1e-9).contains(&u[0]) && u[1].abs() <= 0.7 + 1e-9,
            "{u:?}"
        );
        x = plant(&x, &u, UnicycleObs::DT);
        worst = worst.min((x[0] - 3.0).powi(2) / 2.25 + (x[1] - 1.5).powi(2) / 0.25);
        s.shift();
        if rti {
            s.rti_prepare();
            let r = s.rti_feedback(&x).unwrap();
            assert!(r.objective.is_finite());
        } else {
            s.set_initial_state(&x).unwrap();
            assert_eq!(s.solve().unwrap().status, SolveStatus::Converged);
        }
    }
    (x, worst)
}

#[test]
fn rti_closed_loop_tracks_the_full_sqp_closed_loop() {
    let (xs, ws) = closed_loop(false, 200);
    let (xr, wr) = closed_loop(true, 200);
    let err = ((xs[0] - 6.5).powi(2) + (xs[1] - 4.0).powi(2)).sqrt();
    assert!(err <= 0.25, "full SQP final position error {err}: {xs:?}");
    for i in 0..3 {
        assert!(
            (xs[i] - xr[i]).abs() <= 0.05,
            "final pose: sqp {xs:?} vs rti {xr:?}"
        );
    }
    assert!(
        ws >= 1.0 - 1e-6,
        "sqp: the nodes entered the obstacle: {ws}"
    );
    assert!(
        wr >= 1.0 - 1e-2,
        "rti: the path cut into the obstacle: {wr}"
    );
}
