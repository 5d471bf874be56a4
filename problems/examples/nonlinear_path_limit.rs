//! Nonlinear path limit: a two-state system steered towards (1, 0.4) under the path limit
//! x0^2 + u^2 <= 0.5 at every node; 50 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/nonlinear_path_limit.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 6.871959878, 7 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term); the control in [-2.5, 2.5].
//!
//! The limit holds at every node, the last one included, where there is no control: the row
//! `x0^2 + u^2 <= 0.5` holds at k = 0..N-1 (at k = 0, with x_0 fixed, it bounds u_0) and the
//! terminal constraint `x0^2 <= 0.5` is FATROP's row at k = N.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's nonlinear path limit.
    pub problem NonlinearPathLimit {
        states [x0, x1];
        controls [u];
        horizon 49;
        hessian exact;
        dynamics discrete {
            next(x0) = 0.85 * x0 + 0.25 * u;
            next(x1) = 0.8 * x1 + 0.15 * x0 * x0;
        }
        minimize {
            stage += 0.5 * 0.12 * sq(u) + 0.5 * (sq(x0 - 1.0) + sq(x1 - 0.4));
            terminal += 0.5 * 8.0 * (sq(x0 - 1.0) + sq(x1 - 0.4));
        }
        subject_to {
            u in -2.5..=2.5;
            x0 * x0 + u * u <= 0.5;
        }
        terminal_constraints {
            x0 * x0 <= 0.5;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> NonlinearPathLimitSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> NonlinearPathLimitSolver {
    let mut s = NonlinearPathLimit::solver_with(options);
    s.set_initial_state(&[0.0, 0.0]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("nonlinear-path-limit", solver)
}
