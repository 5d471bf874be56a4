//! Minimum-time powered ascent: a vertical rocket (altitude, speed, a fuel state m whose thrust
//! efficiency is exp(-m)) lifted from rest at 0 to rest at altitude 1 in least time; controls
//! thrust in [0, 2] and the step length h_k in [0.02, 0.2]; 41 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_powered_ascent.hpp` (commit 32a009ed). Published optimum
//! (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 3.457894721, 89 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = (0, 0, 1), u_k = (0, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 thrust_k^2 at k < N,
//! 0 at the last node. Terminal equalities on the first two states only (m is free).
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's local minimum, 3.619665738 (ours
//! 3.619665818), 4.7 % above the published value, which FATROP 1.1.8 does not reach from this guess
//! either; IPOPT from the same guess ends at another minimum, 3.457869766, 7.2e-6 below the
//! published value. IPOPT started from our solution confirms ours as a local minimum
//! (`tools/fatrop_suite/confirm.py`: 3.619665670 after 4 iterations, no variable moved more than
//! 6e-5).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time powered ascent.
    pub problem MinimumTimePoweredAscent {
        states [alt, v, m];
        controls [thrust, h];
        horizon 40;
        hessian exact;
        dynamics discrete {
            next(alt) = alt + h * v;
            next(v) = v + h * (thrust * exp(-m) - 0.4 - 0.05 * v * v * v);
            next(m) = m - 0.015 * h * thrust * thrust;
        }
        minimize {
            stage += h + 0.5 * 0.01 * sq(thrust);
        }
        subject_to {
            thrust in 0.0..=2.0;
            h in 0.02..=0.2;
        }
        terminal_constraints {
            alt == 1.0;
            v == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimePoweredAscentSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimePoweredAscentSolver {
    let mut s = MinimumTimePoweredAscent::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 1.0])
        .expect("3 finite entries");
    for k in 0..MinimumTimePoweredAscent::N {
        s.set_control_guess(k, &[0.0, 0.1])
            .expect("2 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-powered-ascent", solver)
}
