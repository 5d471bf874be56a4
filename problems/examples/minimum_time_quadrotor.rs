//! Minimum-time quadrotor: a planar two-rotor quadrotor (position, velocity, pitch, pitch rate;
//! rotor thrusts in [0, 1.2], gravity 0.5) moved from rest at (-1, 0) to rest at (1, 0) in least
//! time; the third control is the step length h_k in [0.02, 0.1]; 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop
//! `benchmarks/problems/minimum_time_quadrotor.hpp` and `quadrotor_model.hpp` (commit 32a009ed).
//! Published optimum (exact Hessian, `benchmarks/ocp_bfgs_report.md`): 5.078520055, 97 iterations.
//! Options: `SqpOptions::trajectory()`. First guess: u_k = (0.25, 0.25, 0.1) and x_k = (-1 + 2 (3
//! s^2 - 2 s^3), 0, 12 s (1 - s) / 6.4, 0, -0.5 sin(2 pi s), -pi cos(2 pi s) / 6.4), s = k / 80.
//!
//! FATROP's minimum-time cost (problem_base.hpp, weight 0.01): h_k + 0.005 (t1_k^2 + t2_k^2) at k <
//! N, 0 at the last node. FATROP's guess of x_0, (-1, 0, 0, 0, 0, -pi / 6.4), is not the measured
//! x_0 = (-1, 0, 0, 0, 0, 0) (FATROP keeps x_0 = initial as an equality): the interior point starts
//! from the guess too and its first steps close the gap.
//!
//! Objective (case (c) of `tests/suite.rs`): FATROP 1.1.8's point, 5.078504124 (ours 5.078504185),
//! 3.1e-6 below the published value, which IPOPT reaches from this guess (5.078520358). Not
//! confirmed by IPOPT under the thresholds of `tools/fatrop_suite/confirm.py`: started from our
//! solution it ends at 5.078503687 (9.8e-8 lower, within the barrier gap; 43 iterations) after
//! moving the step length h_41 by 1.6e-3. Eight of the steps of stages 38-46 sit at 0.09982, just
//! inside the bound 0.1; IPOPT moves seven to the bound and h_41 to 0.0982, and with those eight
//! constrained equal it ends at the same objective to 1e-14, so the move is along a flat
//! direction; with its barrier held at 1e-9 it stays within 4e-5 of ours. The test therefore
//! asserts FATROP 1.1.8's objective rather than case (b).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's minimum-time quadrotor.
    pub problem MinimumTimeQuadrotor {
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

/// FATROP's state guess at node `k` (QuadrotorModel::initial_state, no arc): with
/// s = k / 80, a smooth step in px, pz = 0, a pitch wave.
pub fn state_guess(k: usize) -> [f64; 6] {
    let pi = std::f64::consts::PI;
    let (s, duration) = (k as f64 / 80.0, 6.4);
    [
        -1.0 + 2.0 * (3.0 * s * s - 2.0 * s * s * s),
        0.0,
        12.0 * s * (1.0 - s) / duration,
        0.0,
        -0.5 * (2.0 * pi * s).sin(),
        -pi * (2.0 * pi * s).cos() / duration,
    ]
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MinimumTimeQuadrotorSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MinimumTimeQuadrotorSolver {
    let n = MinimumTimeQuadrotor::N;
    let mut s = MinimumTimeQuadrotor::solver_with(options);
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
    ocp_problems::run("minimum-time-quadrotor", solver)
}
