//! The integrators: `Pendulum` with `rk4(steps = 3)` and `VanDerPol` with `euler(steps = 2)`
//! (and no params), each against the same scheme written by hand.

use crate::oracle::{self, Method, Point};
use ocp_runtime::{ConstraintKind, SimpleBound};
use rand::Rng;
use rand::rngs::StdRng;
use std::f64::consts::PI;

const INF: f64 = f64::INFINITY;

mod pendulum {
    use super::*;
    use ocp_tests::models::Pendulum;

    pub fn sample(rng: &mut StdRng) -> Point<2, 1, 2> {
        (
            [rng.gen_range(-PI..PI), rng.gen_range(-3.0..3.0)],
            [rng.gen_range(-2.0..2.0)],
            [rng.gen_range(0.5..2.0), rng.gen_range(0.0..0.5)],
        )
    }

    fn ode(x: &[f64; 2], u: &[f64; 1], p: &[f64; 2]) -> [f64; 2] {
        let ([phi, omega], [tau], [len, damping]) = (*x, *u, *p);
        [
            omega,
            -9.81 / len * phi.sin() - damping * omega + tau / (len * len),
        ]
    }

    pub const HAND: oracle::Hand<2, 1, 2, 2, 0> = oracle::Hand {
        ode,
        stage: |x, u, _| (x[0] - 3.0).powi(2) + 0.1 * x[1].powi(2) + 0.01 * u[0].powi(2),
        terminal: |x, _| 100.0 * (1.0 + x[0].cos()) + x[1].powi(2),
        constraints: |x, u, _| [u[0], x[1]],
        bounds: |_| ([-2.0, -8.0], [2.0, 8.0]),
        terminal_constraints: |_, _| [],
        terminal_bounds: |_| ([], []),
    };

    crate::oracle_tests! {
        model: Pendulum,
        sample: sample,
        hand: HAND,
        integrator: Method::Rk4, 3,
        seed: 400,
    }

    #[test]
    fn three_steps_differ_from_one() {
        // The map really takes three steps: one RK4 step of the same ode lands elsewhere.
        let mut rng = oracle::rng(401);
        let point = sample(&mut rng);
        let (x, u, p) = &point;
        let map = Pendulum::discrete_dynamics(x, u, p);
        let one = oracle::integrate(Pendulum::ode, Method::Rk4, 1, Pendulum::DT, &point);
        let three = oracle::integrate(Pendulum::ode, Method::Rk4, 3, Pendulum::DT, &point);
        assert!(
            (map[1] - one[1]).abs() > 1e-9,
            "rk4(steps = 3) equals one step: {map:?}"
        );
        oracle::assert_close(
            "Pendulum: rk4(steps = 3)",
            map[1],
            three[1],
            oracle::MAP_TOL,
        );
    }

    #[test]
    fn constraint_kinds_follow_the_rules() {
        use ConstraintKind::*;
        oracle::check_kinds::<Pendulum, 2, 1, 2, 2, 0>(
            "Pendulum",
            [Control, State],
            [SimpleBound::Control(0), SimpleBound::State(1)],
            [],
        );
    }
}

mod van_der_pol {
    use super::*;
    use ocp_tests::models::VanDerPol;

    pub fn sample(rng: &mut StdRng) -> Point<2, 1, 0> {
        (
            [rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0)],
            [rng.gen_range(-1.0..1.0)],
            [],
        )
    }

    fn ode(x: &[f64; 2], u: &[f64; 1], _p: &[f64; 0]) -> [f64; 2] {
        [x[1], 1.5 * (1.0 - x[0] * x[0]) * x[1] - x[0] + u[0]]
    }

    pub const HAND: oracle::Hand<2, 1, 0, 2, 1> = oracle::Hand {
        ode,
        stage: |x, u, _| x[0].powi(2) + x[1].powi(2) + u[0].powi(2),
        terminal: |x, _| 5.0 * (x[0].powi(2) + x[1].powi(2)),
        constraints: |x, u, _| [u[0], x[0] * u[0]],
        bounds: |_| ([-1.0, -INF], [1.0, 0.5]),
        terminal_constraints: |x, _| [x[0].powi(2) + x[1].powi(2)],
        terminal_bounds: |_| ([-INF], [0.25]),
    };

    crate::oracle_tests! {
        model: VanDerPol,
        sample: sample,
        hand: HAND,
        integrator: Method::Euler, 2,
        seed: 500,
    }

    #[test]
    fn two_euler_steps_written_out() {
        let (x, u) = ([0.7, -0.3], [0.2]);
        let h = VanDerPol::DT / 2.0;
        let f = |x: [f64; 2]| [x[1], 1.5 * (1.0 - x[0] * x[0]) * x[1] - x[0] + u[0]];
        let k1 = f(x);
        let x1 = [x[0] + h * k1[0], x[1] + h * k1[1]];
        let k2 = f(x1);
        let x2 = [x1[0] + h * k2[0], x1[1] + h * k2[1]];
        let map = VanDerPol::discrete_dynamics(&x, &u, &[]);
        for i in 0..2 {
            oracle::assert_close(
                &format!("VanDerPol: euler(steps = 2)[{i}]"),
                map[i],
                x2[i],
                oracle::MAP_TOL,
            );
        }
    }

    #[test]
    fn constraint_kinds_follow_the_rules() {
        use ConstraintKind::*;
        oracle::check_kinds::<VanDerPol, 2, 1, 0, 2, 1>(
            "VanDerPol",
            [Control, Mixed],
            [SimpleBound::Control(0), SimpleBound::No],
            [SimpleBound::No],
        );
    }
}
