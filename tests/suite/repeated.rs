//! `Repeated`: `states`, `controls` and `params` declared in several pieces, plain and as a
//! family; the layout concatenates the pieces in order.

use crate::oracle::{Hand, Method, Point};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::Repeated;
use rand::Rng;
use rand::rngs::StdRng;

pub fn sample(rng: &mut StdRng) -> Point<5, 2, 2> {
    let mut r = || rng.gen_range(-1.0..1.0);
    ([r(), r(), r(), r(), r()], [r(), r()], [r(), r()])
}

/// Layout: x1, x2, x3, y[0], y[1]; u1, u2; p1, p2.
fn ode(x: &[f64; 5], u: &[f64; 2], p: &[f64; 2]) -> [f64; 5] {
    let ([x1, x2, x3, y0, y1], [u1, u2], [p1, p2]) = (*x, *u, *p);
    [
        x2 + u1,
        x3 * u2 - p1 * x1,
        -x3 + y0,
        y1 * x1,
        p2 * y0.cos() + u1 * u2,
    ]
}

fn stage(x: &[f64; 5], u: &[f64; 2], p: &[f64; 2]) -> f64 {
    let ([x1, x2, x3, y0, y1], [u1, u2], [p1, p2]) = (*x, *u, *p);
    (x1 - p1).powi(2) + x2 * x2 + x3 * x3 + y0 * y0 + (y1 - p2).powi(2) + u1 * u1 + u2 * u2
}

pub const HAND: Hand<5, 2, 2, 3, 0> = Hand {
    ode,
    stage,
    terminal: |x, p| (x[0] - p[0]).powi(2) + x[1] * x[2] + x[4].powi(2),
    constraints: |x, u, _| [u[1], x[4], x[2] * u[0]],
    bounds: |p| ([-1.0, -p[1], f64::NEG_INFINITY], [1.0, f64::INFINITY, 1.0]),
    terminal_constraints: |_, _| [],
    terminal_bounds: |_| ([], []),
};

crate::oracle_tests! {
    model: Repeated,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 700,
}

#[test]
fn pieces_concatenate_in_order() {
    assert_eq!(
        <Repeated as Problem<5, 2, 2, 3, 0>>::STATE_NAMES,
        ["x1", "x2", "x3", "y[0]", "y[1]"]
    );
    assert_eq!(
        <Repeated as Problem<5, 2, 2, 3, 0>>::CONTROL_NAMES,
        ["u1", "u2"]
    );
    assert_eq!(
        <Repeated as Problem<5, 2, 2, 3, 0>>::PARAM_NAMES,
        ["p1", "p2"]
    );
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::*;
    crate::oracle::check_kinds::<Repeated, 5, 2, 2, 3, 0>(
        "Repeated",
        [Control, State, Mixed],
        [
            SimpleBound::Control(1),
            SimpleBound::State(4),
            SimpleBound::No,
        ],
        [],
    );
}
