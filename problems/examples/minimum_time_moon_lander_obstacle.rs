//! Minimum-time moon lander obstacle: the planar lander of `moon_lander` landed at rest at the
//! origin in least time around a disc of radius 0.2 about (0, 0.5), from a first guess that curves
//! around it; the third control is the step length h_k in [0.01, 0.1]; 41 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_moon_lander_obstacle.hpp` and `moon_lander_model.hpp` (commit
//! 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 2.058927126, 134
//! iterations. Options: `SqpOptions::trajectory()`. First guess: u_k = (0, 0, 0.1) and, with s = k
//! / 40, x_k = (0.35 sin(pi s), 1 - s, 0.35 pi / 4 cos(pi s), -0.25, 1).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 (ux_k^2 + uy_k^2) at k <
//! N, 0 at the last node. The obstacle row holds at every node; at k = 0, where x_0 is fixed, it is
//! a constant that holds. FATROP's guess of x_0, (0, 1, 0.35 pi / 4, -0.25, 1), is not the measured
//! x_0 = (0, 1, 0.2, -0.1, 1) (FATROP keeps x_0 = initial as an equality): the interior point
//! starts from the guess too and its first steps close the gap.
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's local minimum, 2.073113080 (ours
//! 2.073113144), 6.9e-3 above the published value, which is not reached by FATROP 1.1.8 or IPOPT
//! from this guess either (IPOPT: 2.076224810). IPOPT started from our solution confirms it as a
//! local minimum (`tools/fatrop_suite/confirm.py`: 2.073112999 after 4 iterations, no variable moved
//! more than 2e-5).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time moon lander around an obstacle.
    pub problem MinimumTimeMoonLanderObstacle {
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
            px * px + (py - 0.5) * (py - 0.5) >= 0.04;
        }
        terminal_constraints {
            px == 0.0;
            py == 0.0;
            vx == 0.0;
            vy == 0.0;
        }
    }
}

/// FATROP's state guess at node `k` of `stages` (MoonObstacleModel::initial_state).
pub fn state_guess(k: usize, stages: usize) -> [f64; 5] {
    let pi = std::f64::consts::PI;
    let s = k as f64 / (stages - 1) as f64;
    [
        0.35 * (pi * s).sin(),
        1.0 - s,
        0.35 * pi / 4.0 * (pi * s).cos(),
        -0.25,
        1.0,
    ]
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeMoonLanderObstacleSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeMoonLanderObstacleSolver {
    let n = MinimumTimeMoonLanderObstacle::N;
    let mut s = MinimumTimeMoonLanderObstacle::solver_with(options);
    s.set_initial_state(&[0.0, 1.0, 0.2, -0.1, 1.0])
        .expect("5 finite entries");
    for k in 0..=n {
        s.set_state_guess(k, &state_guess(k, n + 1))
            .expect("5 finite entries");
    }
    for k in 0..n {
        s.set_control_guess(k, &[0.0, 0.0, 0.1])
            .expect("3 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-moon-lander-obstacle", solver)
}
