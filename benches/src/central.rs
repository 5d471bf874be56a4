//! The paper's centralized problem and its first update (straight-line guess).

use ocp_runtime::{SqpOptions, ocp};

ocp! {
    /// Three unicycles: the paper's centralized problem.
    pub problem Centralized3 {
        const K = 3;
        const RC = 0.25;
        states [x, y, theta; K];
        controls [v, omega; K];
        params [xr, yr, thr; K];
        horizon 30;
        dt 0.3;
        dynamics {
            for i in 0..K {
                dot(x[i]) = v[i] * cos(theta[i]);
                dot(y[i]) = v[i] * sin(theta[i]);
                dot(theta[i]) = omega[i];
            }
        }
        minimize {
            for i in 0..K {
                stage += 0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i]) + 0.5 * sq(theta[i] - thr[i])
                       + 20.0 * sq(v[i]) + 60.0 * sq(omega[i]);
                terminal += 0.5 * (0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i]) + 0.5 * sq(theta[i] - thr[i]));
            }
        }
        subject_to {
            for i in 0..K {
                v[i] in -0.25..=0.6;
                omega[i] in -0.7..=0.7;
                x[i] in 0.0..=8.0;
                y[i] in 0.0..=8.0;
                sq(x[i] - 3.0) / sq(1.5) + sq(y[i] - 1.5) / sq(0.5) >= 1.0;
                sq(x[i] - 3.5) / sq(1.5) + sq(y[i] - 6.5) / sq(0.5) >= 1.0;
            }
            for i in 0..K, j in (i + 1)..K {
                sq(x[i] - x[j]) + sq(y[i] - y[j]) >= sq(2.0 * RC);
            }
        }
    }
}

/// Initial poses.
pub const STARTS: [f64; 9] = [1.0, 1.0, 0.0, 1.0, 2.0, 0.0, 1.0, 3.0, 0.0];
/// Reference poses.
pub const REFS: [f64; 9] = [6.5, 4.0, 0.0, 6.0, 6.0, 0.0, 6.0, 2.0, 0.0];

/// A solver at the first update: initial poses, references, straight-line state guess.
pub fn first_update(options: SqpOptions) -> Centralized3Solver {
    let mut s = Centralized3::solver_with(options);
    s.set_params(&REFS).unwrap();
    s.set_initial_state(&STARTS).unwrap();
    for k in 0..=Centralized3::N {
        let a = k as f64 / Centralized3::N as f64;
        let x: Vec<f64> = STARTS
            .iter()
            .zip(&REFS)
            .map(|(s, r)| s + a * (r - s))
            .collect();
        s.set_state_guess(k, &x).unwrap();
    }
    s
}
