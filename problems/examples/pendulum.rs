//! Pendulum: a damped pendulum released at 2 rad brought to rest hanging down, torque bounded
//! by 2; explicit Euler, step 0.12, 60 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/pendulum.hpp` (commit
//! 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 14.067379884, 11
//! iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's stage cost at the last node (state weight 8, no control) is the terminal cost.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's pendulum.
    pub problem Pendulum {
        states [th, w];
        controls [tau];
        horizon 59;
        hessian exact;
        dynamics discrete {
            next(th) = th + 0.12 * w;
            next(w) = w + 0.12 * (-sin(th) - 0.15 * w + tau);
        }
        minimize {
            stage += 0.04 * sq(tau) + (1.0 - cos(th)) + 0.1 * sq(w);
            terminal += 8.0 * (1.0 - cos(th)) + 0.1 * 8.0 * sq(w);
        }
        subject_to {
            tau in -2.0..=2.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> PendulumSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> PendulumSolver {
    let mut s = Pendulum::solver_with(options);
    s.set_initial_state(&[2.0, 0.0]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("pendulum", solver)
}
