//! Minimum-time quadrotor obstacle: a planar two-rotor quadrotor (position, velocity, pitch, pitch
//! rate; rotor thrusts in [0, 1.2], gravity 0.5) moved from rest at (-1, 0) to rest at (1, 0) in
//! least time around a disc of radius 0.3 about (0.15, 0.32), from a first guess on a high arc; the
//! third control is the step length h_k in [0.02, 0.1]; 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_quadrotor_obstacle.hpp` and `quadrotor_model.hpp` (commit
//! 32a009ed). Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 5.152004885, 59
//! iterations. Options: `SqpOptions::trajectory()`. First guess: u_k = (0.25, 0.25, 0.1) and x_k =
//! (-1 + 2 (3 s^2 - 2 s^3), 0.8 sin(pi s), 12 s (1 - s) / 6.4, 0.8 pi cos(pi s) / 6.4, -0.5 sin(2
//! pi s), -pi cos(2 pi s) / 6.4), s = k / 80.
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 (t1_k^2 + t2_k^2) at k <
//! N, 0 at the last node. The obstacle row (px - 0.15)^2 + (pz - 0.32)^2 >= 0.09 holds at every
//! node; at k = 0, where x_0 is fixed, it is a constant that holds. FATROP's guess of x_0, (-1, 0,
//! 0, 0.8 pi / 6.4, 0, -pi / 6.4), is not the measured x_0 = (-1, 0, 0, 0, 0, 0) (FATROP keeps x_0
//! = initial as an equality): the interior point starts from the guess too and its first steps
//! close the gap.
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's local minimum, 5.154098712 (ours
//! 5.154098800), 4.1e-4 above the published value, which is not reached by FATROP 1.1.8 or IPOPT
//! from this guess either (IPOPT: 5.152669363). IPOPT started from our solution confirms it as a
//! local minimum (`tools/fatrop_suite/confirm.py`: 5.154098626 after 3 iterations, no variable moved
//! more than 8e-5).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time quadrotor around an obstacle.
    pub problem MinimumTimeQuadrotorObstacle {
        states [px, pz, vx, vz, pitch, rate];
        controls [t1, t2, h];
        horizon 80;
        hessian exact;
        let thrust = t1 + t2;
        dynamics discrete {
            next(px) = px + h * vx;
            next(pz) = pz + h * vz;
            next(vx) = vx - h * thrust * sin(pitch);
            next(vz) = vz + h * (thrust * cos(pitch) - 0.5);
            next(pitch) = pitch + h * rate;
            next(rate) = rate + 2.0 * h * (t2 - t1);
        }
        minimize {
            stage += h + 0.5 * 0.01 * (sq(t1) + sq(t2));
        }
        subject_to {
            t1 in 0.0..=1.2;
            t2 in 0.0..=1.2;
            h in 0.02..=0.1;
            sq(px - 0.15) + sq(pz - 0.32) >= 0.09;
        }
        terminal_constraints {
            px == 1.0;
            pz == 0.0;
            vx == 0.0;
            vz == 0.0;
            pitch == 0.0;
            rate == 0.0;
        }
    }
}

/// FATROP's state guess at node `k` (QuadrotorModel::initial_state, the high arc): with
/// s = k / 80, a smooth step in px, pz = 0.8 sin(pi s), a pitch wave.
pub fn state_guess(k: usize) -> [f64; 6] {
    let pi = std::f64::consts::PI;
    let (s, duration) = (k as f64 / 80.0, 6.4);
    [
        -1.0 + 2.0 * (3.0 * s * s - 2.0 * s * s * s),
        0.8 * (pi * s).sin(),
        12.0 * s * (1.0 - s) / duration,
        0.8 * pi * (pi * s).cos() / duration,
        -0.5 * (2.0 * pi * s).sin(),
        -pi * (2.0 * pi * s).cos() / duration,
    ]
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeQuadrotorObstacleSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeQuadrotorObstacleSolver {
    let n = MinimumTimeQuadrotorObstacle::N;
    let mut s = MinimumTimeQuadrotorObstacle::solver_with(options);
    s.set_initial_state(&[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .expect("6 finite entries");
    for k in 0..=n {
        s.set_state_guess(k, &state_guess(k))
            .expect("6 finite entries");
    }
    for k in 0..n {
        s.set_control_guess(k, &[0.25, 0.25, 0.1])
            .expect("3 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("minimum-time-quadrotor-obstacle", solver)
}
