//! Minimum-time transfer: a double integrator with cubic drag moved from rest at 0 to rest at 1
//! in least time; the last control is the step length h_k in [0.02, 0.2], so the time is
//! sum h_k; 31 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_transfer.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 1.937388422, 57 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = (0, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.001): h_k + 0.0005 a_k^2 at k < N,
//! 0 at the last node.
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's local minimum, 1.937939701 (ours
//! 1.937939713), 2.8e-4 above the published value, which is not reached by FATROP 1.1.8 or IPOPT
//! from this guess either (IPOPT: 1.937808274). IPOPT started from our solution confirms it as a
//! local minimum (`tools/fatrop_suite/confirm.py`: 1.937939628 after 3 iterations, no variable moved
//! more than 1e-6).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time transfer.
    pub problem MinimumTimeTransfer {
        states [p, v];
        controls [a, h];
        horizon 30;
        hessian exact;
        dynamics discrete {
            next(p) = p + h * v;
            next(v) = v + h * (a - 0.1 * v * v * v);
        }
        minimize {
            stage += h + 0.5 * 0.001 * sq(a);
        }
        subject_to {
            a in -1.0..=1.0;
            h in 0.02..=0.2;
        }
        terminal_constraints {
            p == 1.0;
            v == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeTransferSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeTransferSolver {
    let mut s = MinimumTimeTransfer::solver_with(options);
    s.set_initial_state(&[0.0, 0.0]).expect("2 finite entries");
    for k in 0..MinimumTimeTransfer::N {
        s.set_control_guess(k, &[0.0, 0.1])
            .expect("2 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-transfer", solver)
}
