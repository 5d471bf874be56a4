//! The generated code is clean under rustc's warnings and clippy's default lints: the
//! workspace's `cargo clippy --all-targets -- -D warnings` checks this module's expansion, which
//! uses every function, params, families, both constraint blocks and the exact Hessian.
#![deny(warnings, clippy::all)]

use ocp_runtime::ocp;

ocp! {
    /// Every feature of the language in one model.
    pub problem Linted {
        const K = 2;
        const PI_ISH = 3.14159;
        states [x, y; K];
        states [theta];
        controls [v, w];
        params [xr, r];
        horizon 6;
        dt 0.2;
        integrator rk4(steps = 2);
        hessian exact;
        dynamics {
            for i in 0..K {
                dot(x[i]) = v * cos(theta) + 0.1 * sin(y[i]) - tanh(x[i]) / cosh(y[i]);
                dot(y[i]) = v * theta.sin() + atan2(y[i], 1.0 + sq(x[i])) * exp(-sq(w));
            }
            dot(theta) = w + 0.01 * sinh(theta) + 0.01 * tan(0.1 * theta) + atan(theta) * PI_ISH;
        }
        minimize {
            for i in 0..K {
                stage += sq(x[i] - xr) + powi(y[i], 4) + 0.1 * powf(1.0 + sq(v), 1.5);
            }
            stage += sq(w) + ln(2.0 + sq(theta)) + asin(0.5 * tanh(v)) + acos(0.5 * tanh(w));
            terminal += sq(x[0] - xr) + hypot(y[0], 1.0) + sqrt(1.0 + sq(theta));
        }
        subject_to {
            v in -1.0..=1.0;
            w in -r..=r;
            for i in 0..K, j in (i + 1)..K {
                sq(x[i] - x[j]) + sq(y[i] - y[j]) >= 0.01;
            }
            x[0] * v <= 2.0;
            theta >= -3.0;
        }
        terminal_constraints {
            x[1] - y[1] == 0.0;
        }
    }
}

#[test]
fn the_linted_model_is_generated_whole() {
    assert_eq!((Linted::NX, Linted::NU, Linted::NP), (5, 2, 2));
    let d = Linted::ode(&[0.0; 5], &[1.0, 0.0], &[0.0, 1.0]);
    // At the origin with v = 1, w = 0: dot(x[i]) = 1, dot(y[i]) = atan2(0, 1) = 0.
    assert_eq!(d, [1.0, 0.0, 1.0, 0.0, 0.0]);
}
