//! Minimum-time unicycle: from the origin heading along x to (1, 1) heading along y in least
//! time; controls speed in [0, 1], turn rate in [-1, 1] and the step length h_k in [0.02, 0.2];
//! 31 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_unicycle.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 2.067734414, 49 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = (0.5, 0.5, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.02): h_k + 0.01 (v_k^2 + w_k^2) at
//! k < N, 0 at the last node.
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's local minimum, 2.074115258 (ours
//! 2.074115347), 3.1e-3 above the published value, which is not reached by FATROP 1.1.8 or IPOPT
//! from this guess either (IPOPT: 2.074586881). IPOPT started from our solution confirms it as a
//! local minimum (`tools/fatrop_suite/confirm.py`: 2.074115241 after 4 iterations, no variable moved
//! more than 1e-6).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time unicycle.
    pub problem MinimumTimeUnicycle {
        states [px, py, th];
        controls [v, w, h];
        horizon 30;
        hessian exact;
        dynamics discrete {
            next(px) = px + h * v * cos(th);
            next(py) = py + h * v * sin(th);
            next(th) = th + h * w;
        }
        minimize {
            stage += h + 0.5 * 0.02 * (sq(v) + sq(w));
        }
        subject_to {
            v in 0.0..=1.0;
            w in -1.0..=1.0;
            h in 0.02..=0.2;
        }
        terminal_constraints {
            px == 1.0;
            py == 1.0;
            th == 1.5707963267948966;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeUnicycleSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeUnicycleSolver {
    let mut s = MinimumTimeUnicycle::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 0.0])
        .expect("3 finite entries");
    for k in 0..MinimumTimeUnicycle::N {
        s.set_control_guess(k, &[0.5, 0.5, 0.1])
            .expect("3 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-unicycle", solver)
}
