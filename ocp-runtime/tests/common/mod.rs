//! Problems shared by the solver tests.
#![allow(dead_code)]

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

/// The paper's centralized three-robot problem, with extra sections appended.
macro_rules! three_robots {
    ($(#[$doc:meta])* $name:ident { $($extra:tt)* }) => {
        ocp! {
            $(#[$doc])*
            pub problem $name {
                const K = 3;
                const RC = 0.25;
                states [x, y, theta; K];
                controls [v, omega; K];
                params [xr, yr, thr; K];
                horizon 30;
                dt 0.3;
                dynamics {
                    for i in 0..K {
                        dot(x[i]) = v[i] * cos(theta[i]);
                        dot(y[i]) = v[i] * sin(theta[i]);
                        dot(theta[i]) = omega[i];
                    }
                }
                minimize {
                    for i in 0..K {
                        stage += 0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                               + 0.5 * sq(theta[i] - thr[i])
                               + 20.0 * sq(v[i]) + 60.0 * sq(omega[i]);
                        terminal += 0.5 * (0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                                         + 0.5 * sq(theta[i] - thr[i]));
                    }
                }
                subject_to {
                    for i in 0..K {
                        v[i] in -0.25..=0.6;
                        omega[i] in -0.7..=0.7;
                        x[i] in 0.0..=8.0;
                        y[i] in 0.0..=8.0;
                        sq(x[i] - 3.0) / sq(1.5) + sq(y[i] - 1.5) / sq(0.5) >= 1.0;
                        sq(x[i] - 3.5) / sq(1.5) + sq(y[i] - 6.5) / sq(0.5) >= 1.0;
                    }
                    for i in 0..K, j in (i + 1)..K {
                        sq(x[i] - x[j]) + sq(y[i] - y[j]) >= sq(2.0 * RC);
                    }
                }
                $($extra)*
            }
        }
    };
}

three_robots! {
    /// Three unicycles: the paper's centralized problem.
    Central3 {}
}

three_robots! {
    /// `Central3` with the exact Hessian of the Lagrangian and terminal constraints.
    Central3Exact {
        hessian exact;
        terminal_constraints {
            for i in 0..K {
                sq(x[i] - xr[i]) + sq(y[i] - yr[i]) <= 100.0;
            }
        }
    }
}

/// The paper's initial and reference poses.
pub const STARTS: [[f64; 3]; 3] = [[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [1.0, 3.0, 0.0]];
pub const REFS: [[f64; 3]; 3] = [[6.5, 4.0, 0.0], [6.0, 6.0, 0.0], [6.0, 2.0, 0.0]];
