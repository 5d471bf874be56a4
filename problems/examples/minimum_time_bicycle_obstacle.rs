//! Minimum-time bicycle obstacle: a kinematic bicycle (position, heading, speed) driven from rest
//! at (-1, 0) to rest at (1, 0), heading 0, in least time around a disc of radius 0.2 at the
//! origin; controls acceleration in [-1, 1], steering angle in [-0.5, 0.5] and the step length h_k
//! in [0.02, 0.15]; 61 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_bicycle_obstacle.hpp` (commit 32a009ed). Published optimum
//! (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 3.804213012, 294 iterations. Options:
//! `SqpOptions { max_iter: 3000, ..SqpOptions::trajectory() }` (FATROP's cap for this problem).
//! First guess: u_k = (0, 0, 0.1) and, with s = k / 60, dx = 12 s (1 - s), dy = 0.45 pi sin(2 pi
//! s), x_k = (-1 + 2 (3 s^2 - 2 s^3), 0.45 sin^2(pi s), atan2(dy, dx) (0 at s = 1), sqrt(dx^2 +
//! dy^2) / 6).
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 (a_k^2 + delta_k^2) at k
//! < N, 0 at the last node. The obstacle row holds at every node; at k = 0, where x_0 is fixed, it
//! is a constant that holds (1 >= 0.04).
//!
//! Objective (case (b) of `tests/suite.rs`): 3.687579359, 3.1 % below the published value,
//! confirmed as a local minimum by IPOPT started from our solution (`tools/fatrop_suite/confirm.py`:
//! 3.687579005 after 4 iterations, no variable moved more than 3e-6). It is not FATROP 1.1.8's
//! minimum from this guess, 3.684320351 (lower still; IPOPT from this guess: 3.720927719).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time bicycle around an obstacle.
    pub problem MinimumTimeBicycleObstacle {
        states [px, py, th, v];
        controls [a, delta, h];
        horizon 60;
        hessian exact;
        dynamics discrete {
            next(px) = px + h * v * cos(th);
            next(py) = py + h * v * sin(th);
            next(th) = th + h * v * tan(delta);
            next(v) = v + h * a;
        }
        minimize {
            stage += h + 0.5 * 0.01 * (sq(a) + sq(delta));
        }
        subject_to {
            a in -1.0..=1.0;
            delta in -0.5..=0.5;
            h in 0.02..=0.15;
            px * px + py * py >= 0.04;
        }
        terminal_constraints {
            px == 1.0;
            py == 0.0;
            th == 0.0;
            v == 0.0;
        }
    }
}

/// FATROP's state guess at node `k` (MinimumTimeBicycleObstacle::initial_state).
pub fn state_guess(k: usize) -> [f64; 4] {
    let pi = std::f64::consts::PI;
    let (s, duration) = (k as f64 / 60.0, 6.0);
    let dx = 12.0 * s * (1.0 - s);
    let dy = 0.45 * pi * (2.0 * pi * s).sin();
    let heading = if s == 0.0 || s == 1.0 {
        0.0
    } else {
        dy.atan2(dx)
    };
    [
        -1.0 + 2.0 * (3.0 * s * s - 2.0 * s * s * s),
        0.45 * (pi * s).sin() * (pi * s).sin(),
        heading,
        (dx * dx + dy * dy).sqrt() / duration,
    ]
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeBicycleObstacleSolver {
    solver_with(SqpOptions {
        max_iter: 3000,
        ..SqpOptions::trajectory()
    })
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeBicycleObstacleSolver {
    let n = MinimumTimeBicycleObstacle::N;
    let mut s = MinimumTimeBicycleObstacle::solver_with(options);
    s.set_initial_state(&[-1.0, 0.0, 0.0, 0.0])
        .expect("4 finite entries");
    for k in 0..=n {
        s.set_state_guess(k, &state_guess(k))
            .expect("4 finite entries");
    }
    for k in 0..n {
        s.set_control_guess(k, &[0.0, 0.0, 0.1])
            .expect("3 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-bicycle-obstacle", solver)
}
