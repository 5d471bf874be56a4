//! Quadrotor transfer: a planar two-rotor quadrotor (position, velocity, pitch, pitch rate; rotor
//! thrusts in [0, 1.2], gravity 0.5) moved from rest at (-1, 0) to rest at (1, 0); fixed step 0.08;
//! 81 nodes.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/quadrotor_transfer.hpp`
//! and `quadrotor_model.hpp` (commit 32a009ed). Published optimum (exact Hessian,
//! `benchmarks/ocp_bfgs_report.md`): 81.025230435, 45 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: u_k = (0.25, 0.25) and x_k = (-1 + 2 (3 s^2 - 2 s^3),
//! 0, 12 s (1 - s) / 6.4, 0, -0.5 sin(2 pi s), -pi cos(2 pi s) / 6.4), s = k / 80.
//!
//! FATROP's quadratic cost (problem_base.hpp): control weight 0.12, state weight 1, and 8 at the
//! last node (the terminal cost, which has no control term). FATROP's guess of x_0, (-1, 0, 0, 0,
//! 0, -pi / 6.4), is not the measured x_0 = (-1, 0, 0, 0, 0, 0) (FATROP keeps x_0 = initial as an
//! equality): the interior point starts from the guess too and its first steps close the gap.

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's quadrotor transfer.
    pub problem QuadrotorTransfer {
        const H = 0.08;
        states [px, pz, vx, vz, pitch, rate];
        controls [t1, t2];
        horizon 80;
        hessian exact;
        let thrust = t1 + t2;
        dynamics discrete {
            next(px) = px + H * vx;
            next(pz) = pz + H * vz;
            next(vx) = vx - H * thrust * sin(pitch);
            next(vz) = vz + H * (thrust * cos(pitch) - 0.5);
            next(pitch) = pitch + H * rate;
            next(rate) = rate + 2.0 * H * (t2 - t1);
        }
        minimize {
            stage += 0.5 * 0.12 * (sq(t1) + sq(t2))
                + 0.5 * (sq(px - 1.0) + sq(pz) + sq(vx) + sq(vz) + sq(pitch) + sq(rate));
            terminal += 0.5 * 8.0
                * (sq(px - 1.0) + sq(pz) + sq(vx) + sq(vz) + sq(pitch) + sq(rate));
        }
        subject_to {
            t1 in 0.0..=1.2;
            t2 in 0.0..=1.2;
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
pub fn solver() -> QuadrotorTransferSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> QuadrotorTransferSolver {
    let n = QuadrotorTransfer::N;
    let mut s = QuadrotorTransfer::solver_with(options);
    s.set_initial_state(&[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .expect("6 finite entries");
    for k in 0..=n {
        s.set_state_guess(k, &state_guess(k))
            .expect("6 finite entries");
    }
    for k in 0..n {
        s.set_control_guess(k, &[0.25, 0.25])
            .expect("2 finite entries");
    }
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("quadrotor-transfer", solver)
}
