//! Van der Pol: the oscillator with mu = 1.2 regulated from (1.5, 0) to the origin; explicit
//! Euler, step 0.08, 60 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/van_der_pol.hpp`
//! (commit 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`):
//! 20.527667945, 13 iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k =
//! 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term); the control in [-2.5, 2.5].

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's Van der Pol oscillator.
    pub problem VanDerPol {
        states [x, y];
        controls [u];
        horizon 59;
        hessian exact;
        dynamics discrete {
            next(x) = x + 0.08 * y;
            next(y) = y + 0.08 * (1.2 * (1.0 - x * x) * y - x + u);
        }
        minimize {
            stage += 0.5 * 0.12 * sq(u) + 0.5 * (sq(x) + sq(y));
            terminal += 0.5 * 8.0 * (sq(x) + sq(y));
        }
        subject_to {
            u in -2.5..=2.5;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> VanDerPolSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> VanDerPolSolver {
    let mut s = VanDerPol::solver_with(options);
    s.set_initial_state(&[1.5, 0.0]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("van-der-pol", solver)
}
