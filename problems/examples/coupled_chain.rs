//! Coupled chain: twelve scalar quadratic systems, each coupled to its predecessor on a ring
//! and driven by one of three shared controls (state i by control i mod 3), steered towards the
//! alternating target 1, -0.5, 1, … with a smoothness penalty on neighbouring states; 50 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/coupled_chain.hpp`
//! (commit 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`):
//! 193.235108790, 8 iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0,
//! u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term); every control in [-2.5, 2.5].

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's coupled chain.
    pub problem CoupledChain {
        const NS = 12;
        const W_N = 8.0;
        states [x; NS];
        controls [u; 3];
        horizon 49;
        hessian exact;
        dynamics discrete {
            for i in 0..NS {
                let prev = x[(i + NS - 1) % NS];
                let v = u[i % 3];
                next(x[i]) = 0.82 * x[i] + 0.04 * prev + 0.02 * x[i] * x[i]
                    + 0.02 * x[i] * prev + 0.18 * v + 0.015 * v * v;
            }
        }
        minimize {
            for j in 0..3 {
                stage += 0.5 * 0.12 * sq(u[j]);
            }
            for i in 0..(NS / 2) {
                stage += 0.5 * (sq(x[2 * i] - 1.0) + sq(x[2 * i + 1] + 0.5));
                terminal += 0.5 * W_N * (sq(x[2 * i] - 1.0) + sq(x[2 * i + 1] + 0.5));
            }
            for i in 1..NS {
                stage += 0.04 * sq(x[i] - x[i - 1]);
                terminal += 0.04 * sq(x[i] - x[i - 1]);
            }
        }
        subject_to {
            for j in 0..3 {
                u[j] in -2.5..=2.5;
            }
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> CoupledChainSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> CoupledChainSolver {
    let mut s = CoupledChain::solver_with(options);
    s.set_initial_state(&[0.0; 12]).expect("12 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("coupled-chain", solver)
}
