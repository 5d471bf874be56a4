//! Every example, from FATROP's first guess, reaches FATROP's published optimum or a local
//! minimum accounted for.
//!
//! Per problem: the objective of the first guess equals the value of FATROP's formulas there,
//! computed independently; then the example's solver converges (`SolveStatus::Converged`), with
//! the dynamics and every constraint met to 1e-8, to an objective that is one of ([`Objective`]):
//!
//! * (a) the published exact-Hessian objective, to 1e-6 relative;
//! * (b) a lower one that IPOPT, started from our solution, confirms as a local minimum
//!   (`tools/fatrop_suite/confirm.py`, its table in `confirmed.json`): ours equals IPOPT's
//!   objective from there to 1e-6 relative and is below the published one;
//! * (c) otherwise, FATROP 1.1.8's objective (CasADi 3.8.2, `tools/fatrop_suite/reference.json`),
//!   to 1e-6 relative, where we end at the same local minimum as FATROP 1.1.8 from the same
//!   guess. The published values come from an unreleased FATROP build that we cannot run;
//! * (d) otherwise, a local minimum that IPOPT, started from our solution, confirms
//!   (`confirmed.json`), where the three solvers from the same guess end at three different
//!   local minima: ours equals IPOPT's objective from there to 1e-6 relative, and is reported
//!   as above FATROP 1.1.8's in the example's doc.
//!
//! A problem that fits none of these keeps asserting the published value, and fails.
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

/// Relative tolerance on the objective (the published one is printed with 9 decimals).
const OBJECTIVE_RTOL: f64 = 1e-6;
/// Largest violation of the dynamics and constraints at the solution.
const VIOLATION_TOL: f64 = 1e-8;
/// Tolerance on the first guess's objective, relative to max(1, |value|): the same sums in
/// another order.
const FIRST_GUESS_RTOL: f64 = 1e-12;

/// The objective a problem must reach, to [`OBJECTIVE_RTOL`] relative.
#[derive(Clone, Copy, Debug)]
enum Objective {
    /// (a) FATROP's published exact-Hessian objective.
    Published(f64),
    /// (b) A local minimum below the published objective, confirmed by IPOPT started from our
    /// solution (`tools/fatrop_suite/confirm.py`): `confirmed` is IPOPT's objective from there;
    /// ours must equal it and be below `published`.
    Confirmed { confirmed: f64, published: f64 },
    /// (c) FATROP 1.1.8's objective from the same first guess (`reference.json`), where we end
    /// at its local minimum and not at the published one.
    Fatrop118 { fatrop: f64, published: f64 },
    /// (d) Another local minimum, confirmed by IPOPT started from our solution, where FATROP
    /// 1.1.8 (`fatrop`) and IPOPT from the same guess end at others.
    LocalMinimum { confirmed: f64, fatrop: f64 },
}

use Objective::{Confirmed, Fatrop118, LocalMinimum, Published};

impl Objective {
    /// Checks `objective` against the expectation.
    fn assert(self, objective: f64) {
        let near = |want: f64| (objective - want).abs() <= OBJECTIVE_RTOL * want.abs();
        match self {
            Published(published) => assert!(
                near(published),
                "objective {objective:.12e}, published {published:.9}"
            ),
            Confirmed {
                confirmed,
                published,
            } => {
                assert!(
                    near(confirmed),
                    "objective {objective:.12e}, IPOPT-confirmed local minimum {confirmed:.12e} \
                     (published {published:.9})"
                );
                assert!(
                    objective < published,
                    "objective {objective:.12e} not below the published {published:.9}"
                );
            }
            Fatrop118 { fatrop, published } => assert!(
                near(fatrop),
                "objective {objective:.12e}, FATROP 1.1.8 {fatrop:.12e} (published {published:.9})"
            ),
            LocalMinimum { confirmed, fatrop } => assert!(
                near(confirmed),
                "objective {objective:.12e}, IPOPT-confirmed local minimum {confirmed:.12e} \
                 (FATROP 1.1.8 {fatrop:.12e})"
            ),
        }
    }
}

/// The checks of one problem: `make` is its example's `solver()`.
fn check<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>(
    make: fn() -> Solver<P, NX, NU, NP, NC, NT>,
    first_guess: f64,
    expected: Objective,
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
    expected.assert(r.objective);
    assert!(
        r.violation <= VIOLATION_TOL,
        "violation {:.3e}",
        r.violation
    );
}

// Each test: `check(solver, first-guess objective, expected objective)`.
// * The first-guess objective is from `tools/fatrop_suite/problems.py` (the CasADi
//   transcription of the same headers, written separately): the sum over k = 0..N of its
//   `cost(x_k, u_k, k)` at FATROP's first guess, x_0 included. The examples call
//   `set_state_guess(0, ..)` with FATROP's guess of x_0, which differs from the initial state
//   in the six quadrotor and the two moon-lander-obstacle problems; the solver starts from that
//   guess and its steps close the gap, as FATROP's equality x_0 = initial does. Of these, only
//   the three quadrotor problems with a quadratic cost (quadrotor-transfer, -obstacle,
//   -hourglass) have a cost term in x_0, so only their sums depend on the guess of x_0.
// * The published objective is FATROP's exact-Hessian row of meco-group/fatrop
//   `benchmarks/ocp_bfgs_report.md` (commit 32a009ed). Cases (b) and (c) are the minimum-time
//   problems that end at another local minimum (each example's doc has the numbers):
//   (b) IPOPT-confirmed values from `tools/fatrop_suite/confirmed.json`, (c) FATROP 1.1.8's
//   from `tools/fatrop_suite/reference.json`.

#[test]
fn pendulum() {
    check(pendulum::solver, 94.88183804865854, Published(14.067379884));
}

#[test]
fn coupled_chain() {
    check(coupled_chain::solver, 213.75, Published(193.235108790));
}

#[test]
fn saturating_actuator() {
    check(
        saturating_actuator::solver,
        109.44000000000007,
        Published(4.491738098),
    );
}

// (c): published value not reached by FATROP 1.1.8 or IPOPT from this guess either (1.937939701
// and 1.937808274); ours is FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_transfer() {
    check(
        minimum_time_transfer::solver,
        3.0000000000000013,
        Fatrop118 {
            fatrop: 1.9379397006666168,
            published: 1.937388422,
        },
    );
}

// (c): published value not reached by FATROP 1.1.8 or IPOPT from this guess either (2.074115258
// and 2.074586881); ours is FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_unicycle() {
    check(
        minimum_time_unicycle::solver,
        3.15,
        Fatrop118 {
            fatrop: 2.0741152579015596,
            published: 2.067734414,
        },
    );
}

#[test]
fn van_der_pol() {
    check(van_der_pol::solver, 75.375, Published(20.527667945));
}

#[test]
fn nonlinear_path_limit() {
    check(
        nonlinear_path_limit::solver,
        33.05999999999997,
        Published(6.871959878),
    );
}

#[test]
fn predator_prey_harvest() {
    check(
        predator_prey_harvest::solver,
        7.699999999999991,
        Published(0.778658206),
    );
}

// (c): published value not reached by FATROP 1.1.8 from this guess (3.619665738, 4.7 % above
// it); IPOPT from the same guess ends at 3.457869766, 7.2e-6 below it, at another minimum. Ours is
// FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_powered_ascent() {
    check(
        minimum_time_powered_ascent::solver,
        4.000000000000002,
        Fatrop118 {
            fatrop: 3.619665738278344,
            published: 3.457894721,
        },
    );
}

#[test]
fn duffing_well_transfer() {
    check(
        duffing_well_transfer::solver,
        35.99999999999995,
        Published(8.603645950),
    );
}

#[test]
fn lorenz_stabilization() {
    check(
        lorenz_stabilization::solver,
        4.080000000000003,
        Published(16.710067192),
    );
}

#[test]
fn exothermic_reactor() {
    check(
        exothermic_reactor::solver,
        37.40000000000002,
        Published(9.086529004),
    );
}

#[test]
fn moon_lander() {
    check(moon_lander::solver, -0.2, Published(-0.058215619));
}

// (a): the published value, also FATROP 1.1.8's (2.007676910); IPOPT from ours confirms it.
#[test]
fn minimum_time_moon_lander() {
    check(
        minimum_time_moon_lander::solver,
        4.000000000000002,
        Published(2.007676910),
    );
}

#[test]
fn moon_lander_obstacle() {
    check(moon_lander_obstacle::solver, -0.2, Published(-0.045674933));
}

#[test]
fn cart_pole_swing_up() {
    check(cart_pole_swing_up::solver, 136.0, Published(113.624036098));
}

// (c): published value not reached by FATROP 1.1.8 or IPOPT from this guess either (2.073113080
// and 2.076224810); ours is FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_moon_lander_obstacle() {
    check(
        minimum_time_moon_lander_obstacle::solver,
        4.000000000000002,
        Fatrop118 {
            fatrop: 2.073113079932937,
            published: 2.058927126,
        },
    );
}

#[test]
fn quadrotor_transfer() {
    check(
        quadrotor_transfer::solver,
        76.49904277316021,
        Published(81.025230435),
    );
}

#[test]
fn quadrotor_obstacle() {
    check(
        quadrotor_obstacle::solver,
        93.00014442356876,
        Published(83.843049108),
    );
}

// (c): below the published value (by 3.1e-6), at FATROP 1.1.8's point, but not confirmed by IPOPT
// under confirm.py's thresholds: from ours it ends 9.8e-8 lower, having moved a step length by
// 1.6e-3 (a flat direction; with its barrier held at 1e-9 it stays within 4e-5). IPOPT from this
// guess ends at the published value (5.078520358).
#[test]
fn minimum_time_quadrotor() {
    check(
        minimum_time_quadrotor::solver,
        8.049999999999999,
        Fatrop118 {
            fatrop: 5.078504123607646,
            published: 5.078520055,
        },
    );
}

// (c): published value not reached by FATROP 1.1.8 or IPOPT from this guess either (5.154098712
// and 5.152669363); ours is FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_quadrotor_obstacle() {
    check(
        minimum_time_quadrotor_obstacle::solver,
        8.049999999999999,
        Fatrop118 {
            fatrop: 5.154098711772964,
            published: 5.152004885,
        },
    );
}

#[test]
fn quadrotor_hourglass() {
    check(
        quadrotor_hourglass::solver,
        76.49904277316021,
        Published(82.819969270),
    );
}

#[test]
fn tethered_payload() {
    check(tethered_payload::solver, 55.0, Published(20.093477131));
}

// (d): ours, 4.296154893, is a local minimum that IPOPT from ours confirms (4.296154693 after 4
// iterations, no variable moved more than 1.3e-5), 5.2e-4 relative above FATROP 1.1.8's
// 4.293914250 and 4.8e-3 above the published value; IPOPT from this guess ends higher still
// (4.301331076). The problem has dozens of local minima within 2 % (IPOPT from 60 guesses,
// `tools/fatrop_suite/multistart.py`: 39 distinct, 20 below the published value, none equal).
#[test]
fn minimum_time_tethered_payload() {
    check(
        minimum_time_tethered_payload::solver,
        7.999999999999988,
        LocalMinimum {
            confirmed: 4.296154693296215,
            fatrop: 4.2939142504601495,
        },
    );
}

#[test]
fn goddard_rocket() {
    check(
        goddard_rocket::solver,
        0.028799999999999954,
        Published(-7.135605085),
    );
}

#[test]
fn goddard_max_q() {
    check(
        goddard_max_q::solver,
        0.028799999999999954,
        Published(-6.359206911),
    );
}

// (b): below the published value (3.1 % lower), confirmed by IPOPT from ours; not FATROP 1.1.8's
// minimum (3.684320351, lower still; IPOPT from this guess: 3.720927719).
#[test]
fn minimum_time_bicycle_obstacle() {
    check(
        minimum_time_bicycle_obstacle::solver,
        5.999999999999995,
        Confirmed {
            confirmed: 3.6875790047414787,
            published: 3.804213012,
        },
    );
}

// (c): published value not reached by FATROP 1.1.8 or IPOPT from this guess either (5.250433773
// and 5.249118309); ours is FATROP 1.1.8's local minimum, which IPOPT from ours confirms.
#[test]
fn minimum_time_quadrotor_hourglass() {
    check(
        minimum_time_quadrotor_hourglass::solver,
        8.049999999999999,
        Fatrop118 {
            fatrop: 5.250433773007415,
            published: 5.248729087,
        },
    );
}

#[test]
fn race_car_speed_limit() {
    check(
        race_car_speed_limit::solver,
        0.20000000000000012,
        Published(0.078563504),
    );
}

// (b): below the published value (by 7.9e-4), confirmed by IPOPT from ours; also FATROP 1.1.8's
// minimum (2.145128241) and IPOPT's from this guess (2.145128351).
#[test]
fn minimum_time_race_car() {
    check(
        minimum_time_race_car::solver,
        6.075000000000004,
        Confirmed {
            confirmed: 2.145128243639536,
            published: 2.146834312,
        },
    );
}

/// With the default options (Gauss-Newton SQP, `Algorithm::Auto`) no problem ends in an error:
/// a QP the SQP cannot solve hands the problem to the interior point, and every solve ends with
/// a status whose claim holds (a `Converged` point meets the dynamics and constraints and the
/// stationarity conditions to the tolerance).
#[test]
fn the_default_options_end_every_problem_with_a_status() {
    use ocp_runtime::SqpOptions;
    macro_rules! each {
        ($($m:ident),* $(,)?) => {{
            let mut converged = 0;
            $(
                let options = SqpOptions::default();
                let tol = options.tol;
                let mut s = $m::solver_with(options);
                let r = s.solve().unwrap_or_else(|e| panic!("{}: {e}", stringify!($m)));
                eprintln!("{}: {r}", stringify!($m));
                if r.status == SolveStatus::Converged {
                    converged += 1;
                    assert!(
                        r.violation <= tol && r.kkt.stationarity <= tol,
                        "{}: {r}",
                        stringify!($m)
                    );
                }
            )*
            converged
        }};
    }
    let converged = each!(
        cart_pole_swing_up,
        coupled_chain,
        duffing_well_transfer,
        exothermic_reactor,
        goddard_max_q,
        goddard_rocket,
        lorenz_stabilization,
        minimum_time_bicycle_obstacle,
        minimum_time_moon_lander,
        minimum_time_moon_lander_obstacle,
        minimum_time_powered_ascent,
        minimum_time_quadrotor,
        minimum_time_quadrotor_hourglass,
        minimum_time_quadrotor_obstacle,
        minimum_time_race_car,
        minimum_time_tethered_payload,
        minimum_time_transfer,
        minimum_time_unicycle,
        moon_lander,
        moon_lander_obstacle,
        nonlinear_path_limit,
        pendulum,
        predator_prey_harvest,
        quadrotor_hourglass,
        quadrotor_obstacle,
        quadrotor_transfer,
        race_car_speed_limit,
        saturating_actuator,
        tethered_payload,
        van_der_pol,
    );
    eprintln!("converged with the default options: {converged} of 30");
}
