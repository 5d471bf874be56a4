//! Predator-prey harvest: a Lotka-Volterra prey (x) and predator (y) population, the prey
//! harvested with effort u in [0, 1], steered from (1.2, 0.6) towards (0.8, 0.8); explicit
//! Euler, step 0.1, 70 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/predator_prey_harvest.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 0.778658206, 11 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's predator-prey harvest.
    pub problem PredatorPreyHarvest {
        states [x, y];
        controls [u];
        horizon 69;
        hessian exact;
        dynamics discrete {
            next(x) = x + 0.1 * (0.5 * x - 0.6 * x * y - u * x);
            next(y) = y + 0.1 * (-0.4 * y + 0.5 * x * y);
        }
        minimize {
            stage += 0.5 * 0.12 * sq(u) + 0.5 * (sq(x - 0.8) + sq(y - 0.8));
            terminal += 0.5 * 8.0 * (sq(x - 0.8) + sq(y - 0.8));
        }
        subject_to {
            u in 0.0..=1.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> PredatorPreyHarvestSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> PredatorPreyHarvestSolver {
    let mut s = PredatorPreyHarvest::solver_with(options);
    s.set_initial_state(&[1.2, 0.6]).expect("2 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("predator-prey-harvest", solver)
}
