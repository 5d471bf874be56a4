//! Duffing well transfer: a damped Duffing oscillator moved from rest in its left well (-1, 0)
//! to rest in its right well (1, 0), force bounded by 0.6; explicit Euler, step 0.1, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/duffing_well_transfer.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 8.603645950, 38 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp) with this problem's weights: control 0.05, state
//! 0.2, and 2 at the last node (the terminal cost, which has no control term).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's Duffing well transfer.
    pub problem DuffingWellTransfer {
        states [x, v];
        controls [u];
        horizon 80;
        hessian exact;
        dynamics discrete {
            next(x) = x + 0.1 * v;
            next(v) = v + 0.1 * (x - x * x * x - 0.2 * v + u);
        }
        minimize {
            stage += 0.5 * 0.05 * sq(u) + 0.5 * 0.2 * (sq(x - 1.0) + sq(v));
            terminal += 0.5 * 2.0 * (sq(x - 1.0) + sq(v));
        }
        subject_to {
            u in -0.6..=0.6;
        }
        terminal_constraints {
            x == 1.0;
            v == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> DuffingWellTransferSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> DuffingWellTransferSolver {
    let mut s = DuffingWellTransfer::solver_with(options);
    s.set_initial_state(&[-1.0, 0.0]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("duffing-well-transfer", solver)
}
