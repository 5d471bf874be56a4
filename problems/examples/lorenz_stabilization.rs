//! Lorenz stabilization: the Lorenz system (sigma 10, rho 28, beta 8/3) regulated from
//! (0.2, 0.2, 0.2) to the origin by a force on its second state in [-10, 10]; explicit Euler,
//! step 0.02, 61 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/lorenz_stabilization.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 16.710067192, 8 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term). As in the header, the first state's
//! update is `x + 0.2 (y - x)` (sigma times the step).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's Lorenz stabilization.
    pub problem LorenzStabilization {
        states [x, y, z];
        controls [u];
        horizon 60;
        hessian exact;
        dynamics discrete {
            next(x) = x + 0.2 * (y - x);
            next(y) = y + 0.02 * (x * (28.0 - z) - y + u);
            next(z) = z + 0.02 * (x * y - (8.0 / 3.0) * z);
        }
        minimize {
            stage += 0.5 * 0.12 * sq(u) + 0.5 * (sq(x) + sq(y) + sq(z));
            terminal += 0.5 * 8.0 * (sq(x) + sq(y) + sq(z));
        }
        subject_to {
            u in -10.0..=10.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> LorenzStabilizationSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> LorenzStabilizationSolver {
    let mut s = LorenzStabilization::solver_with(options);
    s.set_initial_state(&[0.2, 0.2, 0.2])
        .expect("3 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("lorenz-stabilization", solver)
}
