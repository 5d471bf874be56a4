//! The paper's optimal control problems, declared with `ocp!`.
//!
//! The numbers are those of [`crate::scenario`] (the macro needs literals); the unit tests below
//! check both against each other.

use ocp_runtime::ocp;

ocp! {
    /// The centralized problem (paper, eq. 4-11): the augmented model of three unicycles, their
    /// reference poses as params, all pairwise distance constraints, both ellipses, map and input
    /// bounds. Explicit RK4, one step per interval (SCENARIO.md).
    pub problem Centralized3 {
        const K = 3;
        const RC = 0.25;
        states   [x, y, theta; K];
        controls [v, omega; K];
        params   [xr, yr, thr; K];
        horizon  30;
        dt       0.3;
        integrator rk4;

        dynamics {
            for i in 0..K {
                dot(x[i])     = v[i] * cos(theta[i]);
                dot(y[i])     = v[i] * sin(theta[i]);
                dot(theta[i]) = omega[i];
            }
        }

        minimize {
            for i in 0..K {
                stage += 0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                       + 0.5 * sq(theta[i] - thr[i])
                       + 20.0 * sq(v[i]) + 60.0 * sq(omega[i]);
                terminal += 0.5 * (0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                                 + 0.5 * sq(theta[i] - thr[i]));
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

ocp! {
    /// One robot of the distributed scheme (paper, Sec. III-B): its own pose and reference
    /// (`xr, yr, thr`), and the predicted positions of the two other robots as per-stage params
    /// (`ox[j], oy[j]` at stage `k` is robot `j`'s predicted position at time `k dt`), with the
    /// same weights, bounds and obstacles as [`Centralized3`].
    pub problem Robot {
        const RC = 0.25;
        states   [x, y, theta];
        controls [v, omega];
        params   [xr, yr, thr];
        params   [ox, oy; 2];
        horizon  30;
        dt       0.3;
        integrator rk4;

        dynamics {
            dot(x)     = v * cos(theta);
            dot(y)     = v * sin(theta);
            dot(theta) = omega;
        }

        minimize {
            stage += 0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr)
                   + 20.0 * sq(v) + 60.0 * sq(omega);
            terminal += 0.5 * (0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr));
        }

        subject_to {
            v in -0.25..=0.6;
            omega in -0.7..=0.7;
            x in 0.0..=8.0;
            y in 0.0..=8.0;
            sq(x - 3.0) / sq(1.5) + sq(y - 1.5) / sq(0.5) >= 1.0;
            sq(x - 3.5) / sq(1.5) + sq(y - 6.5) / sq(0.5) >= 1.0;
            for j in 0..2 {
                sq(x - ox[j]) + sq(y - oy[j]) >= sq(2.0 * RC);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{self, DT, K, N, OBSTACLES, RC};
    use ocp_runtime::Problem;
    use ocp_runtime::nalgebra::SVector;

    const NC3: usize = Centralized3::NC;
    const NCR: usize = Robot::NC;

    fn point(seed: u64, len: usize, scale: f64) -> Vec<f64> {
        // A small deterministic generator: the test needs varied points, not randomness.
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..len)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                scale * (((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
            })
            .collect()
    }

    #[test]
    fn horizon_and_step_match_the_scenario() {
        assert_eq!(Centralized3::N, N);
        assert_eq!(Robot::N, N);
        assert_eq!(Centralized3::DT, DT);
        assert_eq!(Robot::DT, DT);
        assert_eq!(
            (Centralized3::NX, Centralized3::NU, Centralized3::NP),
            (9, 6, 9)
        );
        assert_eq!((Robot::NX, Robot::NU, Robot::NP), (3, 2, 7));
    }

    #[test]
    fn costs_match_the_scenario() {
        for seed in 0..20 {
            let x = SVector::<f64, 9>::from_column_slice(&point(seed, 9, 4.0));
            let u = SVector::<f64, 6>::from_column_slice(&point(seed + 100, 6, 0.7));
            let p = SVector::<f64, 9>::from_column_slice(&point(seed + 200, 9, 4.0));
            let mut want = 0.0;
            let mut want_t = 0.0;
            for i in 0..K {
                let xi = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let pi = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                want += scenario::stage_cost(&xi, &pi, &[u[2 * i], u[2 * i + 1]]);
                want_t += scenario::terminal_cost(&xi, &pi);
            }
            let got = <Centralized3 as Problem<9, 6, 9, NC3, 0>>::stage_cost(&x, &u, &p);
            let got_t = <Centralized3 as Problem<9, 6, 9, NC3, 0>>::terminal_cost(&x, &p);
            assert!((got - want).abs() <= 1e-12 * want.max(1.0), "stage cost");
            assert!(
                (got_t - want_t).abs() <= 1e-12 * want_t.max(1.0),
                "terminal"
            );

            let xr = SVector::<f64, 3>::from_column_slice(&point(seed + 300, 3, 4.0));
            let ur = SVector::<f64, 2>::from_column_slice(&point(seed + 400, 2, 0.7));
            let pr = SVector::<f64, 7>::from_column_slice(&point(seed + 500, 7, 4.0));
            let want = scenario::stage_cost(
                &[xr[0], xr[1], xr[2]],
                &[pr[0], pr[1], pr[2]],
                &[ur[0], ur[1]],
            );
            let got = <Robot as Problem<3, 2, 7, NCR, 0>>::stage_cost(&xr, &ur, &pr);
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1.0),
                "robot stage cost"
            );
        }
    }

    /// The constraint rows of `Robot`, in declaration order, against the scenario's numbers.
    #[test]
    fn robot_constraints_match_the_scenario() {
        let x = SVector::<f64, 3>::new(2.0, 5.0, 0.3);
        let u = SVector::<f64, 2>::new(0.1, -0.2);
        let p = SVector::<f64, 7>::from_column_slice(&[6.5, 4.0, 0.0, 2.5, 5.5, 1.0, 4.0]);
        let mut g = SVector::<f64, NCR>::zeros();
        let (mut lo, mut hi) = (SVector::<f64, NCR>::zeros(), SVector::<f64, NCR>::zeros());
        <Robot as Problem<3, 2, 7, NCR, 0>>::constraints(&x, &u, &p, &mut g);
        <Robot as Problem<3, 2, 7, NCR, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
        let d2 = |ox: f64, oy: f64| (x[0] - ox).powi(2) + (x[1] - oy).powi(2);
        let want = [
            (u[0], scenario::V_BOUNDS.0, scenario::V_BOUNDS.1),
            (u[1], scenario::OMEGA_BOUNDS.0, scenario::OMEGA_BOUNDS.1),
            (x[0], scenario::MAP.0, scenario::MAP.1),
            (x[1], scenario::MAP.0, scenario::MAP.1),
            (OBSTACLES[0].level(x[0], x[1]), 1.0, f64::INFINITY),
            (OBSTACLES[1].level(x[0], x[1]), 1.0, f64::INFINITY),
            (d2(2.5, 5.5), (2.0 * RC).powi(2), f64::INFINITY),
            (d2(1.0, 4.0), (2.0 * RC).powi(2), f64::INFINITY),
        ];
        assert_eq!(NCR, want.len());
        for (r, (gw, lw, hw)) in want.iter().enumerate() {
            assert!((g[r] - gw).abs() <= 1e-12, "row {r}: {} vs {gw}", g[r]);
            assert!(lo[r] == *lw && hi[r] == *hw, "row {r} bounds");
        }
    }
}
