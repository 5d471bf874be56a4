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

ocp! {
    /// Every supported function, each in call syntax (the dynamics) and in method syntax (the
    /// stage cost), with domains safe on the box |a|, |b|, |c|, |u|, |w| <= 0.5, k in [0.5, 1.5].
    pub problem AllFunctions {
        states   [a, b, c];
        controls [u, w];
        params   [k];
        horizon  10;
        dt       0.1;
        dynamics {
            dot(a) = sin(a) * cos(b) + tan(0.5 * c) + asin(0.5 * u) - acos(0.5 * w) + atan(a * b);
            dot(b) = atan2(a, 2.0 + b) + sinh(0.5 * c) - cosh(0.3 * a) + tanh(u + w) + k * exp(-sq(b));
            dot(c) = ln(2.0 + a) + sqrt(1.5 + b) + powi(c, 3) + powf(1.0 + sq(a), k) - hypot(b, 1.0 + w);
        }
        minimize {
            stage += a.sin().sq() + b.cos() + (0.5 * c).tan() * u + (0.5 * u).asin().sq()
                   + (0.5 * w).acos() + (a * w).atan() + b.atan2(2.0 + c) + (0.5 * a).sinh() * b
                   + (0.2 * c).cosh() + (u - a).tanh().sq() + (0.5 * w).exp() + (2.0 + b).ln() * c
                   + (1.5 + c).sqrt() + w.powi(4) + (1.0 + u.sq()).powf(k) + a.hypot(1.0 + u);
            terminal += a.exp() + sq(b - k) + k * c.powi(2) + (1.0 + sq(c)).ln() * a
                      + powi(2.0 + b, -2) + (1.5 + a).powi(-3);
        }
        subject_to {
            sin(a) + u.cos() >= -2.0;
            hypot(a, b) <= 2.0;
            w * exp(c) in -1.0..=1.0;
        }
        terminal_constraints {
            a.tanh() + c.atan() <= 1.0;
        }
    }
}

ocp! {
    /// A chain of K masses joined by springs: families with a `const` size, index arithmetic,
    /// nested loops, the pair shorthand and loop variables as numbers.
    pub problem Chain {
        const K = 4;
        const GAP = 0.1;
        states   [x, v; K];
        controls [f; K];
        params   [spring, xref];
        horizon  20;
        dt       0.05;
        integrator rk4;
        dynamics {
            for i in 0..K {
                dot(x[i]) = v[i];
            }
            dot(v[0]) = f[0] + spring * (x[1] - 2.0 * x[0]) - 0.5 * sin(x[0]);
            for i in 1..K - 1 {
                dot(v[i]) = f[i] + spring * (x[i + 1] - 2.0 * x[i] + x[i - 1]) - 0.5 * sin(x[i]);
            }
            dot(v[K - 1]) = f[K - 1] + spring * (x[K - 2] - x[K - 1]) - 0.5 * sin(x[K - 1]);
        }
        minimize {
            for i in 0..K {
                stage += sq(x[i] - xref * (i + 1)) + 0.1 * sq(v[i]) + 0.01 * sq(f[i]);
                terminal += 10.0 * sq(x[i] - xref * (i + 1)) + sq(v[i]);
            }
            for i in 0..K {
                for j in (i + 1)..K {
                    stage += 0.001 * (j - i) * sq(x[i] - x[j]) * v[i];
                }
            }
        }
        subject_to {
            for i in 0..K {
                f[i] in -1.0..=1.0;
            }
            for i in 0..K - 1 {
                x[i + 1] - x[i] >= GAP;
            }
            for i in 0..K, j in (i + 1)..K {
                sq(x[i] - x[j]) + 0.1 * f[i] * f[j] >= sq(GAP * (j - i));
            }
            x[2 * 1] * v[K - 1 - 1] <= 5.0;
        }
        terminal_constraints {
            for i in 0..=1 {
                v[K - 1 - i] in -0.1..=0.1;
            }
        }
    }
}

ocp! {
    /// A damped pendulum, three RK4 steps per interval.
    pub problem Pendulum {
        const G = 9.81;
        states   [phi, omega];
        controls [tau];
        params   [len, damping];
        horizon  15;
        dt       0.1;
        integrator rk4(steps = 3);
        dynamics {
            dot(phi)   = omega;
            dot(omega) = -G / len * sin(phi) - damping * omega + tau / sq(len);
        }
        minimize {
            stage    += sq(phi - 3.0) + 0.1 * sq(omega) + 0.01 * sq(tau);
            terminal += 100.0 * (1.0 + cos(phi)) + sq(omega);
        }
        subject_to {
            tau in -2.0..=2.0;
            omega in -8.0..=8.0;
        }
    }
}

ocp! {
    /// The Van der Pol oscillator, two explicit Euler steps per interval, no params.
    pub problem VanDerPol {
        const MU = 1.5;
        states   [x1, x2];
        controls [u];
        horizon  25;
        dt       0.05;
        integrator euler(steps = 2);
        dynamics {
            dot(x1) = x2;
            dot(x2) = MU * (1.0 - sq(x1)) * x2 - x1 + u;
        }
        minimize {
            stage    += sq(x1) + sq(x2) + sq(u);
            terminal += 5.0 * (sq(x1) + sq(x2));
        }
        subject_to {
            u in -1.0..=1.0;
            x1 * u <= 0.5;
        }
        terminal_constraints {
            sq(x1) + sq(x2) <= 0.25;
        }
    }
}

ocp! {
    /// A point mass whose bounds and terminal constraints come from the params, in every form
    /// the DSL accepts: `in lo..=hi`, `>=`, `<=`, `==`, flipped sides, expressions of params.
    pub problem ParamBounds {
        states   [pos, vel];
        controls [acc];
        params   [amax, pmin, pmax, target];
        horizon  12;
        dt       0.2;
        dynamics {
            dot(pos) = vel;
            dot(vel) = acc - 0.05 * vel * sq(vel);
        }
        minimize {
            stage    += sq(pos - target) + 0.1 * sq(acc);
            terminal += 10.0 * sq(pos - target);
        }
        subject_to {
            acc in -amax..=amax;
            pos in pmin..=pmax;
            vel <= 2.0 * amax;
            -3.0 * amax <= vel;
            pos + vel >= pmin - 1.0;
            acc * vel <= amax;
            pos in pmin..;
        }
        terminal_constraints {
            pos in target - 0.1..=target + 0.1;
            vel == 0.0;
            sq(vel) + pos >= pmin;
        }
    }
}

ocp! {
    /// Variables declared in several pieces; the layout concatenates them in order.
    pub problem Repeated {
        states   [x1];
        controls [u1];
        states   [x2, x3];
        params   [p1];
        controls [u2];
        states   [y; 2];
        params   [p2];
        horizon  5;
        dt       0.25;
        dynamics {
            dot(x1)   = x2 + u1;
            dot(x2)   = x3 * u2 - p1 * x1;
            dot(x3)   = -x3 + y[0];
            dot(y[0]) = y[1] * x1;
            dot(y[1]) = p2 * cos(y[0]) + u1 * u2;
        }
        minimize {
            stage    += sq(x1 - p1) + sq(x2) + sq(x3) + sq(y[0]) + sq(y[1] - p2) + sq(u1) + sq(u2);
            terminal += sq(x1 - p1) + x2 * x3 + sq(y[1]);
        }
        subject_to {
            u2 in -1.0..=1.0;
            y[1] >= -p2;
            x3 * u1 <= 1.0;
        }
    }
}

/// The paper's centralized problem (docs/scenario.md), declared once, in `formation`.
pub use formation::problems::Centralized3;
