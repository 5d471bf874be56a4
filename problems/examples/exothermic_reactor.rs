//! Exothermic reactor: a reactor's concentration c and temperature t, the reaction rate
//! c^2 exp(0.3 t), cooled by u in [-1, 1] from (1.2, 0.4) towards (0.3, 0.6); explicit Euler,
//! step 0.08, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/exothermic_reactor.hpp`
//! (commit 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`):
//! 9.086529004, 6 iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's exothermic reactor.
    pub problem ExothermicReactor {
        states [c, t];
        controls [u];
        horizon 80;
        hessian exact;
        let rate = c * c * exp(0.3 * t);
        dynamics discrete {
            next(c) = c + 0.08 * (1.0 - c - 0.5 * rate);
            next(t) = t + 0.08 * (-0.7 * t + rate + u);
        }
        minimize {
            stage += 0.5 * 0.12 * sq(u) + 0.5 * (sq(c - 0.3) + sq(t - 0.6));
            terminal += 0.5 * 8.0 * (sq(c - 0.3) + sq(t - 0.6));
        }
        subject_to {
            u in -1.0..=1.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> ExothermicReactorSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> ExothermicReactorSolver {
    let mut s = ExothermicReactor::solver_with(options);
    s.set_initial_state(&[1.2, 0.4]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("exothermic-reactor", solver)
}
