//! `ParamBounds`: bounds and terminal constraints that depend on the params, in every form of
//! the DSL (`in lo..=hi`, `in lo..`, `>=`, `<=`, `==`, flipped sides, expressions of params).

use crate::oracle::{Hand, Method, Point};
use ocp_runtime::nalgebra::SVector;
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::ParamBounds;
use rand::Rng;
use rand::rngs::StdRng;

const INF: f64 = f64::INFINITY;

pub fn sample(rng: &mut StdRng) -> Point<2, 1, 4> {
    (
        [rng.gen_range(-2.0..2.0), rng.gen_range(-1.0..1.0)],
        [rng.gen_range(-1.0..1.0)],
        [
            rng.gen_range(0.5..2.0),
            rng.gen_range(-3.0..-1.0),
            rng.gen_range(1.0..3.0),
            rng.gen_range(-1.0..1.0),
        ],
    )
}

fn ode(x: &[f64; 2], u: &[f64; 1], _p: &[f64; 4]) -> [f64; 2] {
    [x[1], u[0] - 0.05 * x[1] * (x[1] * x[1])]
}

fn constraints(x: &[f64; 2], u: &[f64; 1], _p: &[f64; 4]) -> [f64; 7] {
    let ([pos, vel], [acc]) = (*x, *u);
    [acc, pos, vel, vel, pos + vel, acc * vel, pos]
}

fn bounds(p: &[f64; 4]) -> ([f64; 7], [f64; 7]) {
    let [amax, pmin, pmax, _] = *p;
    (
        [-amax, pmin, -INF, -3.0 * amax, pmin - 1.0, -INF, pmin],
        [amax, pmax, 2.0 * amax, INF, INF, amax, INF],
    )
}

pub const HAND: Hand<2, 1, 4, 7, 3> = Hand {
    ode,
    stage: |x, u, p| (x[0] - p[3]).powi(2) + 0.1 * u[0].powi(2),
    terminal: |x, p| 10.0 * (x[0] - p[3]).powi(2),
    constraints,
    bounds,
    terminal_constraints: |x, _| [x[0], x[1], x[1].powi(2) + x[0]],
    terminal_bounds: |p| ([p[3] - 0.1, 0.0, p[1]], [p[3] + 0.1, 0.0, INF]),
};

crate::oracle_tests! {
    model: ParamBounds,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 600,
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::{Control, Mixed, State};
    use SimpleBound::No;
    crate::oracle::check_kinds::<ParamBounds, 2, 1, 4, 7, 3>(
        "ParamBounds",
        [Control, State, State, State, State, Mixed, State],
        [
            SimpleBound::Control(0),
            SimpleBound::State(0),
            SimpleBound::State(1),
            SimpleBound::State(1),
            No,
            No,
            SimpleBound::State(0),
        ],
        [SimpleBound::State(0), SimpleBound::State(1), No],
    );
}

#[test]
fn bounds_follow_the_params_at_every_stage() {
    // The same problem with two param vectors gives two sets of bounds: nothing is frozen at
    // compile time.
    let (mut lo, mut hi) = (SVector::<f64, 7>::zeros(), SVector::<f64, 7>::zeros());
    let p1 = SVector::from([1.0, -2.0, 2.0, 0.5]);
    let p2 = SVector::from([0.5, -1.0, 3.0, -0.5]);
    <ParamBounds as Problem<2, 1, 4, 7, 3>>::constraint_bounds(&p1, &mut lo, &mut hi);
    assert_eq!(
        (lo[0], hi[0], lo[1], hi[1]),
        (-1.0, 1.0, -2.0, 2.0),
        "ParamBounds: bounds at p1"
    );
    <ParamBounds as Problem<2, 1, 4, 7, 3>>::constraint_bounds(&p2, &mut lo, &mut hi);
    assert_eq!(
        (lo[0], hi[0], lo[1], hi[1]),
        (-0.5, 0.5, -1.0, 3.0),
        "ParamBounds: bounds at p2"
    );
    let (mut lo, mut hi) = (SVector::<f64, 3>::zeros(), SVector::<f64, 3>::zeros());
    <ParamBounds as Problem<2, 1, 4, 7, 3>>::terminal_constraint_bounds(&p2, &mut lo, &mut hi);
    assert_eq!(
        (lo[0], hi[0]),
        (-0.6, -0.4),
        "ParamBounds: terminal bounds at p2"
    );
    assert_eq!(
        (lo[1], hi[1]),
        (0.0, 0.0),
        "ParamBounds: `vel == 0.0` is an equality"
    );
}
