//! `AllFunctions`: every supported function, in call syntax (the dynamics) and in method syntax
//! (the stage cost), in values and in first and second derivatives.

use crate::oracle::{Hand, Method, Point};
use ocp_runtime::{ConstraintKind, Problem, SimpleBound};
use ocp_tests::models::AllFunctions;
use rand::Rng;
use rand::rngs::StdRng;

const INF: f64 = f64::INFINITY;

pub fn sample(rng: &mut StdRng) -> Point<3, 2, 1> {
    let mut r = || rng.gen_range(-0.5..0.5);
    let x = [r(), r(), r()];
    let u = [r(), r()];
    (x, u, [rng.gen_range(0.5..1.5)])
}

fn ode(x: &[f64; 3], u: &[f64; 2], p: &[f64; 1]) -> [f64; 3] {
    let ([a, b, c], [u, w], [k]) = (*x, *u, *p);
    [
        a.sin() * b.cos() + (0.5 * c).tan() + (0.5 * u).asin() - (0.5 * w).acos() + (a * b).atan(),
        a.atan2(2.0 + b) + (0.5 * c).sinh() - (0.3 * a).cosh()
            + (u + w).tanh()
            + k * (-(b * b)).exp(),
        (2.0 + a).ln() + (1.5 + b).sqrt() + c.powi(3) + (1.0 + a * a).powf(k) - b.hypot(1.0 + w),
    ]
}

fn stage(x: &[f64; 3], u: &[f64; 2], p: &[f64; 1]) -> f64 {
    let ([a, b, c], [u, w], [k]) = (*x, *u, *p);
    a.sin().powi(2)
        + b.cos()
        + (0.5 * c).tan() * u
        + (0.5 * u).asin().powi(2)
        + (0.5 * w).acos()
        + (a * w).atan()
        + b.atan2(2.0 + c)
        + (0.5 * a).sinh() * b
        + (0.2 * c).cosh()
        + (u - a).tanh().powi(2)
        + (0.5 * w).exp()
        + (2.0 + b).ln() * c
        + (1.5 + c).sqrt()
        + w.powi(4)
        + (1.0 + u * u).powf(k)
        + a.hypot(1.0 + u)
}

fn terminal(x: &[f64; 3], p: &[f64; 1]) -> f64 {
    let ([a, b, c], [k]) = (*x, *p);
    a.exp()
        + (b - k).powi(2)
        + k * c.powi(2)
        + (1.0 + c * c).ln() * a
        + (2.0 + b).powi(-2)
        + (1.5 + a).powi(-3)
}

fn constraints(x: &[f64; 3], u: &[f64; 2], _p: &[f64; 1]) -> [f64; 3] {
    let ([a, b, c], [u, w]) = (*x, *u);
    [a.sin() + u.cos(), a.hypot(b), w * c.exp()]
}

pub const HAND: Hand<3, 2, 1, 3, 1> = Hand {
    ode,
    stage,
    terminal,
    constraints,
    bounds: |_| ([-2.0, -INF, -1.0], [INF, 2.0, 1.0]),
    terminal_constraints: |x, _| [x[0].tanh() + x[2].atan()],
    terminal_bounds: |_| ([-INF], [1.0]),
};

crate::oracle_tests! {
    model: AllFunctions,
    sample: sample,
    hand: HAND,
    integrator: Method::Rk4, 1,
    seed: 200,
}

#[test]
fn constraint_kinds_follow_the_rules() {
    use ConstraintKind::*;
    crate::oracle::check_kinds::<AllFunctions, 3, 2, 1, 3, 1>(
        "AllFunctions",
        [Mixed, State, Mixed],
        [SimpleBound::No; 3],
        [SimpleBound::No],
    );
}

#[test]
fn a_cost_with_transcendental_terms_has_a_varying_hessian() {
    const { assert!(!<AllFunctions as Problem<3, 2, 1, 3, 1>>::CONSTANT_COST_HESSIAN) };
}
