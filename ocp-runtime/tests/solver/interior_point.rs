//! The interior point on trajectory-optimisation problems with known optima.

use ocp_runtime::{Algorithm, SolveStatus, SqpOptions, ocp};

ocp! {
    /// FATROP's cart-pole swing-up: explicit Euler, 61 nodes, terminal equalities.
    problem CartPole {
        states [p, v, th, w];
        controls [f];
        horizon 60;
        hessian exact;
        dynamics discrete {
            next(p) = p + 0.1 * v;
            next(v) = v + 0.1 * (f - 0.1 * v + 0.2 * sin(th) * w * w);
            next(th) = th + 0.1 * w;
            next(w) = w + 0.1 * (sin(th) - f * cos(th) - 0.1 * w);
        }
        minimize {
            stage += 0.06 * sq(f) + 0.5 * (sq(p) + sq(v) + sq(w)) + (1.0 - cos(th));
            terminal += 4.0 * (sq(p) + sq(v) + sq(w)) + 8.0 * (1.0 - cos(th));
        }
        subject_to {
            f in -2.0..=2.0;
        }
        terminal_constraints {
            p == 0.0;
            v == 0.0;
            th == 0.0;
            w == 0.0;
        }
    }
}

#[test]
fn cart_pole_swing_up_reaches_the_published_optimum() {
    let mut s = CartPole::solver_with(SqpOptions::trajectory());
    s.set_initial_state(&[0.0, 0.0, std::f64::consts::PI, 0.0])
        .unwrap();
    let r = s.solve().unwrap();
    eprintln!("{r:?}");
    assert_eq!(r.status, SolveStatus::Converged);
    assert!(
        (r.objective - 113.624036098).abs() < 1e-6 * 113.6,
        "{}",
        r.objective
    );
    let _ = Algorithm::Auto;
}
