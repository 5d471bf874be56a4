//! The reference example of the language, `Unicycle`: one robot, params as the reference pose.

use crate::oracle::{Hand, Method, Point};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::Unicycle;
use rand::Rng;
use rand::rngs::StdRng;
use std::f64::consts::PI;

pub fn sample(rng: &mut StdRng) -> Point<3, 2, 3> {
    (
        [
            rng.gen_range(-1.0..9.0),
            rng.gen_range(-1.0..9.0),
            rng.gen_range(-PI..PI),
        ],
        [rng.gen_range(-0.5..1.0), rng.gen_range(-1.0..1.0)],
        [
            rng.gen_range(0.0..8.0),
            rng.gen_range(0.0..8.0),
            rng.gen_range(-1.0..1.0),
        ],
    )
}

fn ode(x: &[f64; 3], u: &[f64; 2], _p: &[f64; 3]) -> [f64; 3] {
    [u[0] * x[2].cos(), u[0] * x[2].sin(), u[1]]
}

fn stage(x: &[f64; 3], u: &[f64; 2], p: &[f64; 3]) -> f64 {
    0.5 * (x[0] - p[0]).powi(2)
        + 2.0 * (x[1] - p[1]).powi(2)
        + 0.5 * (x[2] - p[2]).powi(2)
        + 20.0 * u[0].powi(2)
        + 60.0 * u[1].powi(2)
}

fn terminal(x: &[f64; 3], p: &[f64; 3]) -> f64 {
    0.25 * (x[0] - p[0]).powi(2) + 1.0 * (x[1] - p[1]).powi(2) + 0.25 * (x[2] - p[2]).powi(2)
}

fn constraints(x: &[f64; 3], u: &[f64; 2], _p: &[f64; 3]) -> [f64; 4] {
    [
        u[0],
        u[1],
        x[0],
        (x[0] - 3.0).powi(2) / 2.25 + (x[1] - 1.5).powi(2) / 0.25,
    ]
}

fn bounds(_p: &[f64; 3]) -> ([f64; 4], [f64; 4]) {
    ([-0.25, -0.7, 0.0, 1.0], [0.6, 0.7, 8.0, f64::INFINITY])
}

pub const HAND: Hand<3, 2, 3, 4, 0> = Hand {
    ode,
    stage,
    terminal,
    constraints,
    bounds,
    terminal_constraints: |_, _| [],
    terminal_bounds: |_| ([], []),
};

crate::oracle_tests! {
    model: Unicycle,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 100,
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::*;
    crate::oracle::check_kinds::<Unicycle, 3, 2, 3, 4, 0>(
        "Unicycle",
        [Control, Control, State, State],
        [
            SimpleBound::Control(0),
            SimpleBound::Control(1),
            SimpleBound::State(0),
            SimpleBound::No,
        ],
        [],
    );
}

#[test]
fn names_and_constants() {
    assert_eq!(
        <Unicycle as Problem<3, 2, 3, 4, 0>>::STATE_NAMES,
        ["px", "py", "theta"]
    );
    assert_eq!(
        <Unicycle as Problem<3, 2, 3, 4, 0>>::CONTROL_NAMES,
        ["v", "omega"]
    );
    assert_eq!(
        <Unicycle as Problem<3, 2, 3, 4, 0>>::PARAM_NAMES,
        ["xr", "yr", "thr"]
    );
    assert_eq!(<Unicycle as Problem<3, 2, 3, 4, 0>>::N, 30);
    assert_eq!(<Unicycle as Problem<3, 2, 3, 4, 0>>::DT, 0.3);
    const {
        assert!(
            <Unicycle as Problem<3, 2, 3, 4, 0>>::CONSTANT_COST_HESSIAN,
            "the cost is quadratic"
        )
    };
}
