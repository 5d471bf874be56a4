//! Models whose value is finite where a derivative is not (`sqrt`, `hypot` at 0): every solve
//! must fail with `Error::ModelNonFinite`, never report `Converged`, never hand back a control
//! outside its bounds; started away from 0 the same models solve, and the smooth rewrite
//! solves with both QP backends.

use ocp_runtime::{Error, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A point mass with a speed limit written with `hypot`.
    pub problem SpeedHypot {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 1.0) + 0.01 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 1.0));
        }
        subject_to {
            ax in -5.0..=5.0;
            ay in -5.0..=5.0;
            hypot(vx, vy) <= 1.0;
        }
    }
}

ocp! {
    /// The same point mass with quadratic drag `|v| v` at rest.
    pub problem Drag {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax - 0.5 * sqrt(sq(vx) + sq(vy)) * vx;
            dot(vy) = ay - 0.5 * sqrt(sq(vx) + sq(vy)) * vy;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 1.0) + 0.01 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 1.0));
        }
        subject_to {
            ax in -5.0..=5.0;
            ay in -5.0..=5.0;
        }
    }
}

ocp! {
    /// A tank that drains as `sqrt` of its level, started empty.
    pub problem Tank {
        states [h];
        controls [q];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(h) = q - sqrt(h);
        }
        minimize {
            stage += sq(h - 1.0) + 0.1 * sq(q);
        }
        subject_to {
            q in 0.0..=3.0;
        }
    }
}

/// Asserts that `r` is the documented error, with a message that names the likely cause.
fn assert_model_non_finite<T: std::fmt::Debug>(what: &str, r: Result<T, Error>) {
    match r {
        Err(e @ Error::ModelNonFinite { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("sqrt") && msg.contains("sq("),
                "{what}: message {msg}"
            );
        }
        other => panic!("{what}: expected ModelNonFinite, got {other:?}"),
    }
}

#[test]
fn hypot_speed_limit_at_rest_is_an_error_not_converged() {
    let mut s = SpeedHypot::solver();
    s.set_initial_state(&[0.0; 4]).unwrap();
    assert_model_non_finite("solve", s.solve());
    let mut s = SpeedHypot::solver();
    s.set_initial_state(&[0.0; 4]).unwrap();
    s.rti_prepare();
    assert_model_non_finite("rti", s.rti_feedback(&[0.0; 4]));
    for k in 0..SpeedHypot::N {
        let u = s.control(k);
        assert!(u.iter().all(|v| v.abs() <= 5.0), "u[{k}] = {u:?}");
    }
}

#[test]
fn hypot_speed_limit_away_from_rest_solves() {
    let mut s = SpeedHypot::solver_with(SqpOptions {
        max_iter: 200,
        ..Default::default()
    });
    s.set_initial_state(&[0.0, 0.0, 1e-3, 1e-3]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
    for k in 1..=SpeedHypot::N {
        let x = s.state(k);
        assert!(x[2].hypot(x[3]) <= 1.0 + 1e-6, "speed at {k}: {x:?}");
    }
}

#[test]
fn drag_at_rest_is_an_error_not_converged() {
    let mut s = Drag::solver();
    s.set_initial_state(&[0.0; 4]).unwrap();
    assert_model_non_finite("solve", s.solve());
    s.rti_prepare();
    assert_model_non_finite("rti", s.rti_feedback(&[0.0; 4]));
}

#[test]
fn sqrt_drain_at_zero_is_an_error_not_converged() {
    let mut s = Tank::solver();
    s.set_initial_state(&[0.0]).unwrap();
    assert_model_non_finite("solve", s.solve());
    let mut s = Tank::solver();
    s.set_initial_state(&[0.5]).unwrap();
    let r = s.solve().unwrap();
    assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
}

ocp! {
    /// The speed limit written smoothly, as the error message advises.
    pub problem SpeedSq {
        states [px, py, vx, vy];
        controls [ax, ay];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(px) = vx;
            dot(py) = vy;
            dot(vx) = ax;
            dot(vy) = ay;
        }
        minimize {
            stage += sq(px - 2.0) + sq(py - 1.0) + 0.01 * (sq(ax) + sq(ay));
            terminal += 10.0 * (sq(px - 2.0) + sq(py - 1.0));
        }
        subject_to {
            ax in -5.0..=5.0;
            ay in -5.0..=5.0;
            sq(vx) + sq(vy) <= 1.0;
        }
    }
}

/// From rest, the smooth speed limit solves with both backends, to the same point, and keeps
/// the limit and the bounds.
#[test]
fn smooth_speed_limit_solves_with_both_backends() {
    use ocp_runtime::QpBackend;
    let run = |qp| {
        let mut s = SpeedSq::solver_with(SqpOptions {
            qp,
            max_iter: 200,
            ..Default::default()
        });
        s.set_initial_state(&[0.0; 4]).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "{qp:?}: {r:?}");
        for k in 1..=SpeedSq::N {
            let x = s.state(k);
            assert!(
                x[2] * x[2] + x[3] * x[3] <= 1.0 + 1e-6,
                "{qp:?}: speed at {k}: {x:?}"
            );
        }
        for k in 0..SpeedSq::N {
            assert!(
                s.control(k).iter().all(|u| u.abs() <= 5.0),
                "{qp:?}: u[{k}]"
            );
        }
        (r.objective, s.control(0).to_vec())
    };
    let (fd, ud) = run(QpBackend::Dense);
    let (fc, uc) = run(QpBackend::Clarabel);
    assert!(
        (fd - fc).abs() <= 1e-6 * fd.abs().max(1.0),
        "objective {fd} vs {fc}"
    );
    for c in 0..2 {
        assert!((ud[c] - uc[c]).abs() <= 1e-4, "u0: {ud:?} vs {uc:?}");
    }
}
