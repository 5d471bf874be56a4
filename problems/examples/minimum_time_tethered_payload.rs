//! Minimum-time tethered payload: the cart and payload of `tethered_payload` moved by 1 and
//! brought to rest in least time; the second control is the step length h_k in [0.02, 0.1];
//! 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_tethered_payload.hpp` (commit 32a009ed). Published optimum
//! (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 4.275589059, 111 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = (0, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 f_k^2 at k < N, 0 at
//! the last node.
//!
//! Objective (case (d) of `tests/suite.rs`): ours, 4.296154893, is a local minimum that IPOPT
//! started from our solution confirms (`tools/fatrop_suite/confirm.py`: 4.296154693 after 4
//! iterations, no variable moved more than 2e-5); it is 4.8e-3 above the published value and
//! 5.2e-4 above FATROP 1.1.8's 4.293914250 from the same guess (IPOPT from this guess:
//! 4.301331076, above both). The discrete problem has many local minima close together: IPOPT
//! from 60 first guesses (`tools/fatrop_suite/multistart.py`, seed 0) converged every time, to
//! 39 distinct minima between 4.270716 and 4.357622, 20 of them below the published value and
//! none equal to it. Which one a solver reaches from a given guess depends on its path.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time tethered payload.
    pub problem MinimumTimeTetheredPayload {
        states [x, v, y, w];
        controls [f, h];
        horizon 80;
        hessian exact;
        let d = y - x - 1.0;
        let spring = 0.8 * d + 0.5 * d * d * d;
        dynamics discrete {
            next(x) = x + h * v;
            next(v) = v + h * (f + spring - 0.1 * v);
            next(y) = y + h * w;
            next(w) = w + h * (-spring - 0.1 * w);
        }
        minimize {
            stage += h + 0.5 * 0.01 * sq(f);
        }
        subject_to {
            f in -2.0..=2.0;
            h in 0.02..=0.1;
        }
        terminal_constraints {
            x == 1.0;
            v == 0.0;
            y == 2.0;
            w == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeTetheredPayloadSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeTetheredPayloadSolver {
    let mut s = MinimumTimeTetheredPayload::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 1.5, 0.0])
        .expect("4 finite entries");
    for k in 0..MinimumTimeTetheredPayload::N {
        s.set_control_guess(k, &[0.0, 0.1])
            .expect("2 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-tethered-payload", solver)
}
