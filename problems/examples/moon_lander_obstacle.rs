//! Moon lander obstacle: the planar lander of `moon_lander` (fixed step 0.05, 81 nodes) landed at
//! rest at the origin around a disc of radius 0.2 about (0, 0.5), from a first guess that curves
//! around it.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/moon_lander_obstacle.hpp` and `moon_lander_model.hpp` (commit 32a009ed).
//! Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): -0.045674933, 17 iterations.
//! Options: `SqpOptions::trajectory()`. First guess: u_k = 0 and, with s = k / 80, x_k = (0.35
//! sin(pi s), 1 - s, 0.35 pi / 4 cos(pi s), -0.25, 1).
//!
//! FATROP's stage cost at the last node (-0.2 m, no control) is the terminal cost. The obstacle row
//! holds at every node; at k = 0, where x_0 is fixed, it is a constant that holds (0 + 0.25 >=
//! 0.04). FATROP's guess of x_0, (0, 1, 0.35 pi / 4, -0.25, 1), is not the measured x_0 = (0, 1,
//! 0.2, -0.1, 1) (FATROP keeps x_0 = initial as an equality): the interior point starts from the
//! guess too and its first steps close the gap.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's moon lander around an obstacle.
    pub problem MoonLanderObstacle {
        const H = 0.05;
        states [px, py, vx, vy, m];
        controls [ux, uy];
        horizon 80;
        hessian exact;
        dynamics discrete {
            next(px) = px + H * vx;
            next(py) = py + H * vy;
            next(vx) = vx + H * ux / m;
            next(vy) = vy + H * (uy / m - 0.15);
            next(m) = m - 0.03 * H * (ux * ux + uy * uy);
        }
        minimize {
            stage += 0.025 * (sq(ux) + sq(uy));
            terminal += -0.2 * m;
        }
        subject_to {
            ux in -1.0..=1.0;
            uy in -1.0..=1.0;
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
pub fn solver() -> MoonLanderObstacleSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MoonLanderObstacleSolver {
    let n = MoonLanderObstacle::N;
    let mut s = MoonLanderObstacle::solver_with(options);
    s.set_initial_state(&[0.0, 1.0, 0.2, -0.1, 1.0])
        .expect("5 finite entries");
    for k in 0..=n {
        s.set_state_guess(k, &state_guess(k, n + 1))
            .expect("5 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("moon-lander-obstacle", solver)
}
