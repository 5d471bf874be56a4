//! The documented MPC loop keeps its warm start: `shift(); set_initial_state(&x); solve()`
//! replaces `x_0` only, so the updates after the first take few iterations; and the real-time
//! pair `rti_prepare(); set_initial_state(&y); rti_feedback(&x)` is correct for `x`.

use ocp_runtime::{Error, SolveStatus, SqpOptions, ocp};

ocp! {
    /// A planar quadrotor flown to a hover point: thrusts bounded, tilt limited.
    pub problem Quad2d {
        states [px, pz, th, vx, vz, w];
        controls [t1, t2];
        horizon 40;
        dt 0.05;
        dynamics {
            dot(px) = vx;
            dot(pz) = vz;
            dot(th) = w;
            dot(vx) = -(t1 + t2) * sin(th);
            dot(vz) = (t1 + t2) * cos(th) - 9.81;
            dot(w) = 4.0 * (t2 - t1);
        }
        minimize {
            stage += 10.0 * (sq(px - 1.0) + sq(pz - 1.0)) + sq(th) + 0.1 * (sq(vx) + sq(vz) + sq(w))
                   + 0.01 * (sq(t1 - 4.905) + sq(t2 - 4.905));
            terminal += 50.0 * (sq(px - 1.0) + sq(pz - 1.0) + sq(vx) + sq(vz));
        }
        subject_to {
            t1 in 0.0..=10.0;
            t2 in 0.0..=10.0;
            th in -0.6..=0.6;
        }
    }
}

fn options() -> SqpOptions {
    SqpOptions {
        tol: 1e-6,
        max_iter: 200,
        ..Default::default()
    }
}

#[test]
fn mpc_loop_keeps_the_warm_start() {
    let mut s = Quad2d::solver_with(options());
    let mut x = [0.0; 6];
    s.set_initial_state(&x).unwrap();
    let first = s.solve().unwrap();
    assert_eq!(first.status, SolveStatus::Converged, "{first:?}");
    let mut iterations = Vec::new();
    let mut first_x = None;
    for update in 0..20 {
        // The plant is the model, slightly perturbed.
        x = s.state(1).try_into().unwrap();
        x[0] += 1e-3 * (update as f64).sin();
        first_x.get_or_insert(x);
        s.shift();
        s.set_initial_state(&x).unwrap();
        let r = s.solve().unwrap();
        assert_eq!(r.status, SolveStatus::Converged, "update {update}: {r:?}");
        assert_eq!(s.state(0), &x);
        iterations.push(r.iterations);
    }
    // The first update's state from a cold start (what a lost warm start does) takes at least
    // twice as many iterations as any warm update.
    let mut cold = Quad2d::solver_with(options());
    cold.set_initial_state(&first_x.unwrap()).unwrap();
    let cold = cold.solve().unwrap().iterations;
    let worst = *iterations.iter().max().unwrap();
    assert!(
        worst <= 7 && 2 * worst <= cold,
        "iterations per update {iterations:?}, cold start {cold} (first solve {})",
        first.iterations
    );
}

#[test]
fn rti_feedback_is_for_the_state_it_is_given() {
    // Converged trajectory, then one real-time iteration from a state off the prediction.
    let mut s = Quad2d::solver_with(options());
    s.set_initial_state(&[0.0; 6]).unwrap();
    s.solve().unwrap();
    let mut x: [f64; 6] = s.state(1).try_into().unwrap();
    x[0] += 0.02;
    x[4] -= 0.05;
    s.shift();
    let mut plain = Quad2d::solver_with(options());
    plain.set_initial_state(&[0.0; 6]).unwrap();
    plain.solve().unwrap();
    plain.shift();
    // The documented pair, and the same with `set_initial_state` of another state in between.
    plain.rti_prepare();
    let a = plain.rti_feedback(&x).unwrap();
    s.rti_prepare();
    s.set_initial_state(&[0.3; 6]).unwrap();
    let b = s.rti_feedback(&x).unwrap();
    assert_eq!(s.state(0), &x);
    assert!((a.objective - b.objective).abs() <= 1e-12 * a.objective.abs());
    for k in 0..Quad2d::N {
        assert_eq!(s.control(k), plain.control(k), "u[{k}]");
    }
    // It agrees with a full solve from `x` to first order: the defect is included, so the
    // step's first control is close to the converged one.
    let mut full = Quad2d::solver_with(SqpOptions {
        tol: 1e-9,
        ..options()
    });
    full.set_initial_state(&x).unwrap();
    full.solve().unwrap();
    for c in 0..2 {
        let (u, v) = (s.control(0)[c], full.control(0)[c]);
        assert!(
            (u - v).abs() <= 0.05 * (1.0 + v.abs()),
            "u0[{c}]: rti {u} vs {v}"
        );
    }
    // A fresh solver whose states `set_initial_state` replaces after `rti_prepare`: an error.
    let mut fresh = Quad2d::solver_with(options());
    fresh.set_initial_state(&[0.0; 6]).unwrap();
    fresh.rti_prepare();
    fresh.set_initial_state(&x).unwrap();
    assert_eq!(fresh.rti_feedback(&x), Err(Error::NotPrepared));
}
