//! Saturating actuator: six stable scalar systems driven through tanh-saturated actuators (state
//! i by control i mod 2) from 0 towards 0.8; 50 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/saturating_actuator.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 4.491738098, 6 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term); every control in [-2.5, 2.5].

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's saturating actuator.
    pub problem SaturatingActuator {
        const NS = 6;
        states [x; NS];
        controls [u; 2];
        horizon 49;
        hessian exact;
        dynamics discrete {
            for i in 0..NS {
                next(x[i]) = 0.9 * x[i] + 0.03 * sin(x[i]) + 0.25 * tanh(u[i % 2]);
            }
        }
        minimize {
            for j in 0..2 {
                stage += 0.5 * 0.12 * sq(u[j]);
            }
            for i in 0..NS {
                stage += 0.5 * sq(x[i] - 0.8);
                terminal += 0.5 * 8.0 * sq(x[i] - 0.8);
            }
        }
        subject_to {
            for j in 0..2 {
                u[j] in -2.5..=2.5;
            }
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> SaturatingActuatorSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> SaturatingActuatorSolver {
    let mut s = SaturatingActuator::solver_with(options);
    s.set_initial_state(&[0.0; 6]).expect("6 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("saturating-actuator", solver)
}
