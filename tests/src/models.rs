//! Models shared by the test suites.

use ocp_runtime::ocp;

ocp! {
    /// Differential-drive robot driven to a reference pose.
    pub problem Unicycle {
        const RC = 0.25;                 // compile-time constants, folded into the code
        states   [px, py, theta];
        controls [v, omega];
        params   [xr, yr, thr];          // runtime values, one vector per stage 0..=N
        horizon  30;                     // N
        dt       0.3;                    // seconds per step
        integrator rk4;                  // rk4 (default) | rk4(steps = M) | euler | euler(steps = M)

        dynamics {
            dot(px)    = v * cos(theta);
            dot(py)    = v * theta.sin();        // function and method syntax both work
            dot(theta) = omega;
        }

        minimize {
            stage    += 0.5 * sq(px - xr) + 2.0 * sq(py - yr) + 0.5 * sq(theta - thr)
                      + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.25 * sq(px - xr) + 1.0 * sq(py - yr) + 0.25 * sq(theta - thr);
        }

        subject_to {
            v in -0.25..=0.6;                    // two-sided bound
            omega in -0.7..=0.7;
            px in 0.0..=8.0;
            sq(px - 3.0) / sq(1.5) + sq(py - 1.5) / sq(0.5) >= 1.0;   // general nonlinear
        }
    }
}
