//! Minimum-time moon lander: the planar lander of `moon_lander` landed at rest at the origin in
//! least time; the third control is the step length h_k in [0.01, 0.1]; 41 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_moon_lander.hpp` and `moon_lander_model.hpp` (commit
//! 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 2.007676910, 98
//! iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = (0, 0, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 (ux_k^2 + uy_k^2) at
//! k < N, 0 at the last node (no mass reward). Terminal equalities on the first four states.
//!
//! Objective (case (a) of `tests/suite.rs`): the published value, 2.007676910 (ours 2.007676947),
//! also FATROP 1.1.8's; IPOPT started from our solution confirms it as a local minimum
//! (`tools/fatrop_suite/confirm.py`: 2.007676824 after 4 iterations, no variable moved more than
//! 4e-6).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time moon lander.
    pub problem MinimumTimeMoonLander {
        states [px, py, vx, vy, m];
        controls [ux, uy, h];
        horizon 40;
        hessian exact;
        dynamics discrete {
            next(px) = px + h * vx;
            next(py) = py + h * vy;
            next(vx) = vx + h * ux / m;
            next(vy) = vy + h * (uy / m - 0.15);
            next(m) = m - 0.03 * h * (ux * ux + uy * uy);
        }
        minimize {
            stage += h + 0.5 * 0.01 * (sq(ux) + sq(uy));
        }
        subject_to {
            ux in -1.0..=1.0;
            uy in -1.0..=1.0;
            h in 0.01..=0.1;
        }
        terminal_constraints {
            px == 0.0;
            py == 0.0;
            vx == 0.0;
            vy == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeMoonLanderSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeMoonLanderSolver {
    let mut s = MinimumTimeMoonLander::solver_with(options);
    s.set_initial_state(&[0.0, 1.0, 0.2, -0.1, 1.0])
        .expect("5 finite entries");
    for k in 0..MinimumTimeMoonLander::N {
        s.set_control_guess(k, &[0.0, 0.0, 0.1])
            .expect("3 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-moon-lander", solver)
}
