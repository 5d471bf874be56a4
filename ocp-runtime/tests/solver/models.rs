//! Problems shared by the solver tests.

use ocp_runtime::ocp;

ocp! {
    /// A damped double integrator per axis: linear dynamics, quadratic cost, no constraints.
    pub problem Lq {
        states [p1, v1, p2, v2];
        controls [a1, a2];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p1) = v1;
            dot(v1) = -0.3 * v1 + 0.5 * p2 + a1;
            dot(p2) = v2;
            dot(v2) = -0.2 * v2 - 0.4 * p1 + a2 + 0.1 * a1;
        }
        minimize {
            stage += 0.5 * (2.0 * sq(p1) + 0.1 * sq(v1) + 1.0 * sq(p2) + 0.2 * sq(v2))
                   + 0.5 * (0.3 * sq(a1) + 0.2 * sq(a2)) + 0.05 * p1 * v1 + 0.02 * a1 * p2;
            terminal += 0.5 * (5.0 * sq(p1) + 1.0 * sq(v1) + 4.0 * sq(p2) + 1.0 * sq(v2));
        }
    }
}

ocp! {
    /// The same system with control bounds and a state constraint that become active.
    pub problem LqBox {
        states [p1, v1, p2, v2];
        controls [a1, a2];
        horizon 20;
        dt 0.1;
        dynamics {
            dot(p1) = v1;
            dot(v1) = -0.3 * v1 + 0.5 * p2 + a1;
            dot(p2) = v2;
            dot(v2) = -0.2 * v2 - 0.4 * p1 + a2 + 0.1 * a1;
        }
        minimize {
            stage += 0.5 * (2.0 * sq(p1) + 0.1 * sq(v1) + 1.0 * sq(p2) + 0.2 * sq(v2))
                   + 0.5 * (0.3 * sq(a1) + 0.2 * sq(a2));
            terminal += 0.5 * (5.0 * sq(p1) + 1.0 * sq(v1) + 4.0 * sq(p2) + 1.0 * sq(v2));
        }
        subject_to {
            a1 in -1.0..=1.0;
            a2 in -0.8..=0.8;
            v1 >= -0.6;
            p2 + 0.5 * v2 <= 1.0;
            a1 + a2 <= 1.2;
        }
        terminal_constraints {
            p1 in -0.3..=0.3;
        }
    }
}

ocp! {
    /// Unicycle to a pose past two elliptic obstacles.
    pub problem UnicycleObs {
        states [px, py, theta];
        controls [v, omega];
        params [xr, yr, thr];
        horizon 30;
        dt 0.3;
        dynamics {
            dot(px) = v * cos(theta);
            dot(py) = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage += 0.5 * sq(px - xr) + 2.0 * sq(py - yr) + 0.5 * sq(theta - thr)
                   + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.25 * sq(px - xr) + 1.0 * sq(py - yr) + 0.25 * sq(theta - thr);
        }
        subject_to {
            v in -0.25..=0.6;
            omega in -0.7..=0.7;
            px in 0.0..=8.0;
            py in 0.0..=8.0;
            sq(px - 3.0) / sq(1.5) + sq(py - 1.5) / sq(0.5) >= 1.0;
            sq(px - 3.5) / sq(1.5) + sq(py - 6.5) / sq(0.5) >= 1.0;
        }
    }
}

ocp! {
    /// `UnicycleObs` with the exact Hessian of the Lagrangian and terminal constraints.
    pub problem UnicycleExact {
        states [px, py, theta];
        controls [v, omega];
        params [xr, yr, thr];
        horizon 30;
        dt 0.3;
        hessian exact;
        dynamics {
            dot(px) = v * cos(theta);
            dot(py) = v * sin(theta);
            dot(theta) = omega;
        }
        minimize {
            stage += 0.5 * sq(px - xr) + 2.0 * sq(py - yr) + 0.5 * sq(theta - thr)
                   + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.25 * sq(px - xr) + 1.0 * sq(py - yr) + 0.25 * sq(theta - thr);
        }
        subject_to {
            v in -0.25..=0.6;
            omega in -0.7..=0.7;
            px in 0.0..=8.0;
            py in 0.0..=8.0;
            sq(px - 3.0) / sq(1.5) + sq(py - 1.5) / sq(0.5) >= 1.0;
            sq(px - 3.5) / sq(1.5) + sq(py - 6.5) / sq(0.5) >= 1.0;
        }
        terminal_constraints {
            sq(px - xr) + sq(py - yr) <= 100.0;
            sin(theta) * px <= 50.0;
        }
    }
}

ocp! {
    /// A string of ten masses pulled at both ends, long enough a horizon that the condensing
    /// works on matrices of a hundred rows and more.
    pub problem Masses {
        const K = 10;
        states [x, v; K];
        controls [a, b];
        horizon 60;
        dt 0.1;
        dynamics {
            for i in 0..K { dot(x[i]) = v[i]; }
            dot(v[0]) = a + x[1] - 2.0 * x[0];
            for i in 1..K - 1 { dot(v[i]) = x[i - 1] - 2.0 * x[i] + x[i + 1]; }
            dot(v[K - 1]) = b + x[K - 2] - 2.0 * x[K - 1];
        }
        minimize {
            for i in 0..K { stage += sq(x[i] - 0.1) + 0.1 * sq(v[i]); }
            stage += 0.01 * (sq(a) + sq(b));
        }
        subject_to {
            a in -1.0..=1.0;
            b in -1.0..=1.0;
        }
    }
}
