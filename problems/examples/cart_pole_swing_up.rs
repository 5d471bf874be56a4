//! Cart-pole swing-up: a pole hanging below its cart (theta = pi) swung up to rest upright
//! at the origin (all four states 0 at the last node), force bounded by 2; explicit Euler, step
//! 0.1, 61 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/cart_pole_swing_up.hpp`
//! (commit 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`):
//! 113.624036098, 27 iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k =
//! 0.
//!
//! FATROP's stage cost at the last node (state weight 8, no control) is the terminal cost.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's cart-pole swing-up.
    pub problem CartPoleSwingUp {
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
            terminal += 0.5 * 8.0 * (sq(p) + sq(v) + sq(w)) + 8.0 * (1.0 - cos(th));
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

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> CartPoleSwingUpSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> CartPoleSwingUpSolver {
    let mut s = CartPoleSwingUp::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, std::f64::consts::PI, 0.0])
        .expect("4 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("cart-pole-swing-up", solver)
}
