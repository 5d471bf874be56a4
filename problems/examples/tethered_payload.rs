//! Tethered payload: a cart (position x, speed v) pulling a payload (position y, speed w) on a
//! tether modelled as a cubic spring of rest length 1; both moved by 1 and brought to rest, the
//! force on the cart in [-2, 2]; explicit Euler, step 0.08, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/tethered_payload.hpp`
//! (commit 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`):
//! 20.093477131, 12 iterations. Options: `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k =
//! 0.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term), about the target (1, 0, 2, 0).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's tethered payload.
    pub problem TetheredPayload {
        states [x, v, y, w];
        controls [f];
        horizon 80;
        hessian exact;
        let d = y - x - 1.0;
        let spring = 0.8 * d + 0.5 * d * d * d;
        dynamics discrete {
            next(x) = x + 0.08 * v;
            next(v) = v + 0.08 * (f + spring - 0.1 * v);
            next(y) = y + 0.08 * w;
            next(w) = w + 0.08 * (-spring - 0.1 * w);
        }
        minimize {
            stage += 0.5 * 0.12 * sq(f) + 0.5 * (sq(x - 1.0) + sq(v) + sq(y - 2.0) + sq(w));
            terminal += 0.5 * 8.0 * (sq(x - 1.0) + sq(v) + sq(y - 2.0) + sq(w));
        }
        subject_to {
            f in -2.0..=2.0;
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
pub fn solver() -> TetheredPayloadSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> TetheredPayloadSolver {
    let mut s = TetheredPayload::solver_with(options);
    s.set_initial_state(&[0.0, 0.0, 1.5, 0.0])
        .expect("4 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("tethered-payload", solver)
}
