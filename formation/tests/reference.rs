//! Agreement with an independent implementation of the paper's centralized problem: CasADi with
//! IPOPT (`tools/ipopt_reference.py`, whose output is `tests/data/ipopt_reference.json`).
//!
//! The first OCP has several local minima and the straight-line guess is infeasible, so which one
//! a solver reaches depends on its path: IPOPT with the exact Hessian reaches 1852.7298, IPOPT
//! with a limited-memory Hessian and our SQP reach 1858.8656 (robot 1's first manoeuvre differs).
//! The tests check the problem itself (IPOPT's solution is a KKT point of ours, with IPOPT's
//! objective), the minimum both reach from the straight-line guess, and the closed loop.

use formation::config::{ControllerKind, RunConfig};
use formation::metrics::Metrics;
use formation::problems::Centralized3;
use formation::scenario::{K, REFS, STARTS, sqp_options};
use formation::sim::{simulate, straight_line};
use ocp_runtime::SolveStatus;
use serde_json::Value;

fn reference() -> Value {
    let text = include_str!("data/ipopt_reference.json");
    serde_json::from_str(text).expect("the reference is JSON")
}

fn number(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    let rows = v.as_array().expect("an array of rows");
    rows.iter()
        .map(|r| r.as_array().expect("a row").iter().map(number).collect())
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn ipopt_solution_of_the_first_update_is_a_solution_of_ours() {
    let r = reference();
    let first = &r["first_update"];
    let (xs, us) = (rows(&first["states"]), rows(&first["controls"]));
    let mut s = Centralized3::solver_with(sqp_options());
    s.set_params(&REFS.concat()).unwrap();
    s.set_initial_state(&STARTS.concat()).unwrap();
    for (k, x) in xs.iter().enumerate() {
        s.set_state_guess(k, x).unwrap();
    }
    for (k, u) in us.iter().enumerate() {
        s.set_control_guess(k, u).unwrap();
    }
    let report = s.solve().unwrap();
    assert_eq!(report.status, SolveStatus::Converged);
    assert!(report.iterations <= 3, "{report:?}");
    let want = number(&first["objective"]);
    assert!(
        close(s.objective(), want, 1e-6),
        "objective {} vs IPOPT's {want}",
        s.objective()
    );
}

#[test]
fn first_update_from_the_straight_line_reaches_the_minimum_ipopt_reaches() {
    let r = reference();
    let mut s = Centralized3::solver_with(sqp_options());
    let (x0, xr) = (STARTS.concat(), REFS.concat());
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    let (a, b): ([f64; 9], [f64; 9]) = (x0.try_into().unwrap(), xr.try_into().unwrap());
    for k in 0..=Centralized3::N {
        s.set_state_guess(k, &straight_line(&a, &b, k)).unwrap();
    }
    assert_eq!(s.solve().unwrap().status, SolveStatus::Converged);
    let want = number(&r["first_update"]["objective_limited_memory"]);
    assert!(
        close(s.objective(), want, 1e-6),
        "objective {} vs IPOPT's (limited-memory Hessian) {want}",
        s.objective()
    );
    // A different local minimum from IPOPT's exact-Hessian one, not the same.
    let exact = number(&r["first_update"]["objective"]);
    assert!(!close(s.objective(), exact, 1e-4));
}

/// The 200-update closed loop ends where IPOPT's does: Table I within 5 mm and 5 mrad and the
/// energy within 0.5 %, although the first updates differ (IPOPT's first minimum is another: its
/// robot 1 turns harder while it backs up), which moves the squared energy by up to 3 %.
#[test]
fn closed_loop_table_matches_ipopt() {
    let r = reference();
    let h = simulate(&RunConfig::default(), ControllerKind::Centralized, |_| {})
        .expect("the controller is set up");
    let ours = Metrics::of(&h);
    let theirs = r["closed_loop"]["robots"].as_array().unwrap();
    assert_eq!(theirs.len(), K);
    for (i, (a, b)) in ours.robots.iter().zip(theirs).enumerate() {
        for c in 0..3 {
            let want = number(&b["final_error"][c]);
            assert!(
                (a.final_error[c] - want).abs() <= 5e-3,
                "robot {i}, error {c}: {} vs IPOPT's {want}",
                a.final_error[c]
            );
        }
        for (got, key, rel) in [(a.energy_sq, "energy_sq", 3e-2), (a.energy, "energy", 5e-3)] {
            let want = number(&b[key]);
            assert!(close(got, want, rel), "robot {i} {key}: {got} vs {want}");
        }
    }
}
