//! Moon lander: a planar lander (position, velocity, mass) under lunar gravity 0.15, thrust
//! components in [-1, 1] that burn mass, landed at rest at the origin; fixed step 0.05, 81
//! nodes. The cost is the control effort minus 0.2 times the final mass.
//!
//! Source: FATROP's benchmark suite, meco-group/fatrop `benchmarks/problems/moon_lander.hpp` and
//! `moon_lander_model.hpp` (commit 32a009ed). Published optimum (exact Hessian,
//! `benchmarks/ocp_bfgs_report.md`): -0.058215619, 7 iterations. Options:
//! `SqpOptions::trajectory()`. First guess: x_k = x_0, u_k = 0.
//!
//! FATROP's stage cost at the last node (-0.2 m, no control) is the terminal cost. Terminal
//! equalities on the first four states (the mass is free).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// FATROP's moon lander.
    pub problem MoonLander {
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
        }
        terminal_constraints {
            px == 0.0;
            py == 0.0;
            vx == 0.0;
            vy == 0.0;
        }
    }
}

/// The solver with the benchmark's options and FATROP's first guess.
pub fn solver() -> MoonLanderSolver {
    solver_with(SqpOptions::trajectory())
}

/// The solver with `options` and FATROP's first guess.
pub fn solver_with(options: SqpOptions) -> MoonLanderSolver {
    let mut s = MoonLander::solver_with(options);
    s.set_initial_state(&[0.0, 1.0, 0.2, -0.1, 1.0])
        .expect("5 finite entries");
    s
}

fn main() -> std::process::ExitCode {
    ocp_problems::run("moon-lander", solver)
}
