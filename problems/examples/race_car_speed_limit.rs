//! Race car speed limit: a point-mass car (track position s, speed v) driven with throttle in
//! [0, 1] from rest at s = 0 to s = 1 under the position-dependent speed limit
//! v <= 1 - 0.5 sin(2 pi s), with least control effort; explicit Euler, step 0.05, 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/race_car_speed_limit.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 0.078563504, 40 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = 0.5.
//!
//! The cost is 0.01 u_k^2 at k < N and 0 at the last node. One terminal equality (s = 1; the
//! speed is free). The speed-limit row holds at every node; at k = 0, where x_0 is fixed, it is
//! a constant that holds (-1 <= 0).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's race car with a speed limit.
    pub problem RaceCarSpeedLimit {
        states [s, v];
        controls [u];
        horizon 80;
        hessian exact;
        dynamics discrete {
            next(s) = s + 0.05 * v;
            next(v) = v + 0.05 * (u - v);
        }
        minimize {
            stage += 0.01 * sq(u);
        }
        subject_to {
            u in 0.0..=1.0;
            v - 1.0 + 0.5 * sin(6.283185307179586 * s) <= 0.0;
        }
        terminal_constraints {
            s == 1.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> RaceCarSpeedLimitSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> RaceCarSpeedLimitSolver {
    let mut s = RaceCarSpeedLimit::solver_with(options);
    s.set_initial_state(&[0.0, 0.0]).expect("2 finite entries");
    for k in 0..RaceCarSpeedLimit::N {
        s.set_control_guess(k, &[0.5]).expect("1 finite entry");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("race-car-speed-limit", solver)
}
