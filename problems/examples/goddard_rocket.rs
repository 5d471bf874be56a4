//! Goddard rocket: a vertical rocket (height, speed, mass) with drag 0.04 exp(-height) v^2
//! and gravity 0.2, thrust in [0, 1], flown to the greatest final height with at least half its
//! mass left; explicit Euler, step 0.05, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/goddard_rocket.hpp` and
//! `goddard_model.hpp` (commit 32a009ed). Published optimum (exact Hessian,
//! `benchmarks/ocp_bfgs_report.md`): -7.135605085, 30 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.6.
//!
//! FATROP's stage cost at the last node (-height, no control) is the terminal cost, and its
//! extra inequality m >= 0.5, which it has at the last node only, is a terminal constraint.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's Goddard rocket.
    pub problem GoddardRocket {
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
        }
        terminal_constraints {
            m >= 0.5;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> GoddardRocketSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> GoddardRocketSolver {
    let mut s = GoddardRocket::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 1.0])
        .expect("3 finite entries");
    for k in 0..GoddardRocket::N {
        s.set_control_guess(k, &[0.6]).expect("1 finite entry");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("goddard-rocket", solver)
}
