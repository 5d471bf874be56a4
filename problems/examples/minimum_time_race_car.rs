//! Minimum-time race car: the speed-limited car of `race_car_speed_limit` driven from rest at
//! s = 0 to s = 1 in least time; the second control is the step length h_k in [0.02, 0.1];
//! 61 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_race_car.hpp` (commit 32a009ed). Published optimum (exact
//! Hessian, `benchmarks/ocp_bfgs_report.md`): 2.146834312, 47 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0 = 0, u_k = (0.5, 0.1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 u_k^2 at k < N, 0 at
//! the last node. One terminal equality (s = 1; the speed is free). The speed-limit row holds at
//! every node; at k = 0, where x_0 is fixed, it is a constant that holds (-1 <= 0).
//!
//! Objective (case (b) of `tests/suite.rs`): 2.145128306, 7.9e-4 below the published value,
//! confirmed as a local minimum by IPOPT started from our solution (`tools/fatrop_suite/confirm.py`:
//! 2.145128244 after 4 iterations; the largest move, 5e-4, is the last acceleration going to its
//! bound 0 as the barrier vanishes). FATROP 1.1.8 (2.145128241) and IPOPT (2.145128351) reach the
//! same minimum from this guess.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time race car.
    pub problem MinimumTimeRaceCar {
        states [s, v];
        controls [u, h];
        horizon 60;
        hessian exact;
        dynamics discrete {
            next(s) = s + h * v;
            next(v) = v + h * (u - v);
        }
        minimize {
            stage += h + 0.5 * 0.01 * sq(u);
        }
        subject_to {
            u in 0.0..=1.0;
            h in 0.02..=0.1;
            v - 1.0 + 0.5 * sin(6.283185307179586 * s) <= 0.0;
        }
        terminal_constraints {
            s == 1.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeRaceCarSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeRaceCarSolver {
    let mut s = MinimumTimeRaceCar::solver_with(options);
    s.set_initial_state(&[0.0, 0.0]).expect("2 finite entries");
    for k in 0..MinimumTimeRaceCar::N {
        s.set_control_guess(k, &[0.5, 0.1])
            .expect("2 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-race-car", solver)
}
