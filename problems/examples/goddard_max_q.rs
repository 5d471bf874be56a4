//! Goddard max-q: the Goddard rocket of `goddard_rocket` (greatest final height, at least half
//! its mass left) under the dynamic-pressure limit exp(-height) v^2 <= 0.5 at every node;
//! explicit Euler, step 0.05, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/goddard_max_q.hpp` and
//! `goddard_model.hpp` (commit 32a009ed). Published optimum (exact Hessian,
//! `benchmarks/ocp_bfgs_report.md`): -6.359206911, 25 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.6.
//!
//! FATROP's stage cost at the last node (-height, no control) is the terminal cost, and its
//! extra inequality m >= 0.5, which it has at the last node only, is a terminal constraint.
//! The pressure row holds at every node; at k = 0, where x_0 is fixed, it is a constant that
//! holds (0 <= 0.5).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's Goddard rocket with a dynamic-pressure limit.
    pub problem GoddardMaxQ {
        states [alt, v, m];
        controls [thrust];
        horizon 80;
        hessian exact;
        dynamics discrete {
            next(alt) = alt + 0.05 * v;
            next(v) = v + 0.05 * (thrust / m - 0.2 - 0.04 * exp(-alt) * v * v);
            next(m) = m - 0.01 * thrust;
        }
        minimize {
            stage += 0.001 * sq(thrust);
            terminal += -alt;
        }
        subject_to {
            thrust in 0.0..=1.0;
            exp(-alt) * v * v <= 0.5;
        }
        terminal_constraints {
            m >= 0.5;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> GoddardMaxQSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> GoddardMaxQSolver {
    let mut s = GoddardMaxQ::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 1.0])
        .expect("3 finite entries");
    for k in 0..GoddardMaxQ::N {
        s.set_control_guess(k, &[0.6]).expect("1 finite entry");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("goddard-max-q", solver)
}
