//! Every example reaches FATROP's published optimum from FATROP's first guess.
//!
//! Per problem: the objective of the first guess equals the value of FATROP's formulas there,
//! computed independently; then the example's solver converges (`SolveStatus::Converged`) to
//! the published exact-Hessian objective within 1e-6 relative, with the dynamics and every
//! constraint met to 1e-8.
#![allow(dead_code)]

use ocp_runtime::{Problem, SolveStatus, Solver};

#[path = "../examples/cart_pole_swing_up.rs"]
mod cart_pole_swing_up;
#[path = "../examples/coupled_chain.rs"]
mod coupled_chain;
#[path = "../examples/duffing_well_transfer.rs"]
mod duffing_well_transfer;
#[path = "../examples/exothermic_reactor.rs"]
mod exothermic_reactor;
#[path = "../examples/goddard_max_q.rs"]
mod goddard_max_q;
#[path = "../examples/goddard_rocket.rs"]
mod goddard_rocket;
#[path = "../examples/lorenz_stabilization.rs"]
mod lorenz_stabilization;
#[path = "../examples/minimum_time_bicycle_obstacle.rs"]
mod minimum_time_bicycle_obstacle;
#[path = "../examples/minimum_time_moon_lander.rs"]
mod minimum_time_moon_lander;
#[path = "../examples/minimum_time_moon_lander_obstacle.rs"]
mod minimum_time_moon_lander_obstacle;
#[path = "../examples/minimum_time_powered_ascent.rs"]
mod minimum_time_powered_ascent;
#[path = "../examples/minimum_time_quadrotor.rs"]
mod minimum_time_quadrotor;
#[path = "../examples/minimum_time_quadrotor_hourglass.rs"]
mod minimum_time_quadrotor_hourglass;
#[path = "../examples/minimum_time_quadrotor_obstacle.rs"]
mod minimum_time_quadrotor_obstacle;
#[path = "../examples/minimum_time_race_car.rs"]
mod minimum_time_race_car;
#[path = "../examples/minimum_time_tethered_payload.rs"]
mod minimum_time_tethered_payload;
#[path = "../examples/minimum_time_transfer.rs"]
mod minimum_time_transfer;
#[path = "../examples/minimum_time_unicycle.rs"]
mod minimum_time_unicycle;
#[path = "../examples/moon_lander.rs"]
mod moon_lander;
#[path = "../examples/moon_lander_obstacle.rs"]
mod moon_lander_obstacle;
#[path = "../examples/nonlinear_path_limit.rs"]
mod nonlinear_path_limit;
#[path = "../examples/pendulum.rs"]
mod pendulum;
#[path = "../examples/predator_prey_harvest.rs"]
mod predator_prey_harvest;
#[path = "../examples/quadrotor_hourglass.rs"]
mod quadrotor_hourglass;
#[path = "../examples/quadrotor_obstacle.rs"]
mod quadrotor_obstacle;
#[path = "../examples/quadrotor_transfer.rs"]
mod quadrotor_transfer;
#[path = "../examples/race_car_speed_limit.rs"]
mod race_car_speed_limit;
#[path = "../examples/saturating_actuator.rs"]
mod saturating_actuator;
#[path = "../examples/tethered_payload.rs"]
mod tethered_payload;
#[path = "../examples/van_der_pol.rs"]
mod van_der_pol;

/// Relative tolerance on the published objective (printed there with 9 decimals).
const OBJECTIVE_RTOL: f64 = 1e-6;
/// Largest violation of the dynamics and constraints at the solution.
const VIOLATION_TOL: f64 = 1e-8;
/// Tolerance on the first guess's objective, relative to max(1, |value|): the same sums in
/// another order.
const FIRST_GUESS_RTOL: f64 = 1e-12;

/// The checks of one problem: `make` is its example's `solver()`.
fn check<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    make: fn() -> Solver<P, NX, NU, NP, NC, NT>,
    first_guess: f64,
    published: f64,
) where
    P: Problem<NX, NU, NP, NC, NT>,
{
    let mut s = make();
    let f0 = s.objective();
    assert!(
        (f0 - first_guess).abs() <= FIRST_GUESS_RTOL * first_guess.abs().max(1.0),
        "first guess: objective {f0:.15e}, FATROP's formulas give {first_guess:.15e}"
    );
    let r = s.solve().expect("the solve returns a report");
    eprintln!("{r:?}");
    assert_eq!(r.status, SolveStatus::Converged, "{r:?}");
    assert!(
        (r.objective - published).abs() <= OBJECTIVE_RTOL * published.abs(),
        "objective {:.12e}, published {published:.9}",
        r.objective
    );
    assert!(
        r.violation <= VIOLATION_TOL,
        "violation {:.3e}",
        r.violation
    );
}

// Each test: `check(solver, first-guess objective, published objective)`.
// * The first-guess objective is from `tools/fatrop_suite/problems.py` (the CasADi
//   transcription of the same headers, written separately): the sum over k = 0..N of its
//   `cost(x_k, u_k, k)` at FATROP's first guess with x_0 the fixed initial state. (FATROP's guess
//   of x_0 is not its initial state in the six quadrotor and two moon-lander-obstacle problems;
//   FATROP keeps x_0 = initial as an equality, our solver holds x_0 fixed. Only the three
//   quadrotor problems with a quadratic cost have an x_0 term, so only their sums would differ.)
// * The published objective is FATROP's exact-Hessian row of meco-group/fatrop
//   `benchmarks/ocp_bfgs_report.md` (commit 32a009ed).

#[test]
fn pendulum() {
    check(pendulum::solver, 94.88183804865854, 14.067379884);
}

#[test]
fn coupled_chain() {
    check(coupled_chain::solver, 213.75, 193.235108790);
}

#[test]
fn saturating_actuator() {
    check(saturating_actuator::solver, 109.44000000000007, 4.491738098);
}

#[test]
fn minimum_time_transfer() {
    check(
        minimum_time_transfer::solver,
        3.0000000000000013,
        1.937388422,
    );
}

#[test]
fn minimum_time_unicycle() {
    check(minimum_time_unicycle::solver, 3.15, 2.067734414);
}

#[test]
fn van_der_pol() {
    check(van_der_pol::solver, 75.375, 20.527667945);
}

#[test]
fn nonlinear_path_limit() {
    check(nonlinear_path_limit::solver, 33.05999999999997, 6.871959878);
}

#[test]
fn predator_prey_harvest() {
    check(
        predator_prey_harvest::solver,
        7.699999999999991,
        0.778658206,
    );
}

#[test]
fn minimum_time_powered_ascent() {
    check(
        minimum_time_powered_ascent::solver,
        4.000000000000002,
        3.457894721,
    );
}

#[test]
fn duffing_well_transfer() {
    check(
        duffing_well_transfer::solver,
        35.99999999999995,
        8.603645950,
    );
}

#[test]
fn lorenz_stabilization() {
    check(
        lorenz_stabilization::solver,
        4.080000000000003,
        16.710067192,
    );
}

#[test]
fn exothermic_reactor() {
    check(exothermic_reactor::solver, 37.40000000000002, 9.086529004);
}

#[test]
fn moon_lander() {
    check(moon_lander::solver, -0.2, -0.058215619);
}

#[test]
fn minimum_time_moon_lander() {
    check(
        minimum_time_moon_lander::solver,
        4.000000000000002,
        2.007676910,
    );
}

#[test]
fn moon_lander_obstacle() {
    check(moon_lander_obstacle::solver, -0.2, -0.045674933);
}

#[test]
fn cart_pole_swing_up() {
    check(cart_pole_swing_up::solver, 136.0, 113.624036098);
}

#[test]
fn minimum_time_moon_lander_obstacle() {
    check(
        minimum_time_moon_lander_obstacle::solver,
        4.000000000000002,
        2.058927126,
    );
}

#[test]
fn quadrotor_transfer() {
    check(quadrotor_transfer::solver, 76.37856420381098, 81.025230435);
}

#[test]
fn quadrotor_obstacle() {
    check(quadrotor_obstacle::solver, 92.802559569836, 83.843049108);
}

#[test]
fn minimum_time_quadrotor() {
    check(
        minimum_time_quadrotor::solver,
        8.049999999999999,
        5.078520055,
    );
}

#[test]
fn minimum_time_quadrotor_obstacle() {
    check(
        minimum_time_quadrotor_obstacle::solver,
        8.049999999999999,
        5.152004885,
    );
}

#[test]
fn quadrotor_hourglass() {
    check(quadrotor_hourglass::solver, 76.37856420381098, 82.819969270);
}

#[test]
fn tethered_payload() {
    check(tethered_payload::solver, 55.0, 20.093477131);
}

#[test]
fn minimum_time_tethered_payload() {
    check(
        minimum_time_tethered_payload::solver,
        7.999999999999988,
        4.275589059,
    );
}

#[test]
fn goddard_rocket() {
    check(goddard_rocket::solver, 0.028799999999999954, -7.135605085);
}

#[test]
fn goddard_max_q() {
    check(goddard_max_q::solver, 0.028799999999999954, -6.359206911);
}

#[test]
fn minimum_time_bicycle_obstacle() {
    check(
        minimum_time_bicycle_obstacle::solver,
        5.999999999999995,
        3.804213012,
    );
}

#[test]
fn minimum_time_quadrotor_hourglass() {
    check(
        minimum_time_quadrotor_hourglass::solver,
        8.049999999999999,
        5.248729087,
    );
}

#[test]
fn race_car_speed_limit() {
    check(
        race_car_speed_limit::solver,
        0.20000000000000012,
        0.078563504,
    );
}

#[test]
fn minimum_time_race_car() {
    check(
        minimum_time_race_car::solver,
        6.075000000000004,
        2.146834312,
    );
}
