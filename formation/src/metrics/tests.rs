//! The figures of runs whose outcome is known, and the summary's table.

use super::report::Summary;
use super::run::{Metrics, Stats};
use crate::config::{ControllerKind, Guess, Mode};
use crate::scenario::{DT, K, REFS, Scenario};
use crate::sim::{History, Input, Pose, UpdateRecord, plant};
use std::time::Duration;

/// A distributed run of `scenario` that applies `controls`.
fn history_of(scenario: Scenario, controls: Vec<Vec<Input>>) -> History {
    let mut states = vec![scenario.starts.clone()];
    for u in &controls {
        let last = states.last().unwrap();
        let next = last.iter().zip(u).map(|(x, u)| plant(x, u, DT)).collect();
        states.push(next);
    }
    let updates = (0..controls.len())
        .map(|j| UpdateRecord {
            time: Duration::from_millis(j as u64 + 1),
            time_sum: Duration::from_millis(3 * (j as u64 + 1)),
            iterations: j + 1,
            objective: 10.0 + j as f64,
            ..Default::default()
        })
        .collect();
    let measured = states[..controls.len()].to_vec();
    History {
        measured,
        disturbance: Default::default(),
        soft: false,
        safe: false,
        controller: ControllerKind::Distributed,
        mode: Mode::Sqp,
        guess: Guess::Line,
        hessian: Default::default(),
        scenario,
        states,
        controls,
        updates,
    }
}

/// A run of the paper's scenario.
fn history(controls: Vec<[Input; K]>) -> History {
    history_of(
        Scenario::paper(),
        controls.into_iter().map(|u| u.to_vec()).collect(),
    )
}

#[test]
fn stats_of_odd_and_even_samples() {
    let s = Stats::of([3.0, 1.0, 2.0]);
    assert_eq!((s.mean, s.median, s.max), (2.0, 2.0, 3.0));
    let s = Stats::of([4.0, 1.0, 2.0, 3.0]);
    assert_eq!((s.mean, s.median, s.max), (2.5, 2.5, 4.0));
    assert!(Stats::of([]).mean.is_nan());
}

#[test]
fn energies_errors_and_solver_figures() {
    let u = [[0.3, 0.4], [0.6, 0.0], [0.0, -0.5]];
    let h = history(vec![u; 4]);
    let m = Metrics::of(&h);
    let r = &m.robots;
    assert!((r[0].energy_sq - 4.0 * 0.25 * DT).abs() < 1e-12);
    assert!((r[0].energy - 4.0 * 0.5 * DT).abs() < 1e-12);
    assert!((r[1].energy_sq - 4.0 * 0.36 * DT).abs() < 1e-12);
    assert!((r[2].energy - 4.0 * 0.5 * DT).abs() < 1e-12);
    let last = h.states.last().unwrap();
    for i in 0..K {
        for c in 0..3 {
            assert_eq!(r[i].final_error[c], REFS[i][c] - last[i][c]);
        }
    }
    assert_eq!(m.time_ms.max, 4.0);
    assert_eq!(m.time_ms.median, 2.5);
    let a = m.time_ms_after_first;
    assert_eq!((a.mean, a.median, a.max), (3.0, 3.0, 4.0));
    assert_eq!(m.time_ms_sum.unwrap().mean, 7.5);
    assert_eq!(m.sqp_iterations.max, 4);
    assert_eq!(m.sqp_iterations.mean, 2.5);
    assert_eq!(m.first_objective, 10.0);
    assert_eq!(m.updates, 4);
    assert_eq!(m.max_violation, 0.0);
}

#[test]
fn node_margins_of_the_start() {
    let m = Metrics::of(&history(vec![]));
    // Robots 1 m apart at x = 1; robot 1 at (1, 1) is 1 m from the map's lower edge and
    // left of the first ellipse: ((1 - 3) / 1.5)^2 + ((1 - 1.5) / 0.5)^2 = 16/9 + 1.
    assert!((m.min_distance - 1.0).abs() < 1e-15);
    assert!((m.min_map_margin - 1.0).abs() < 1e-15);
    assert!((m.min_obstacle_level - (16.0 / 9.0 + 1.0)).abs() < 1e-12);
}

#[test]
fn margins_between_samples_see_what_the_nodes_miss() {
    // Robot 1 near the map's lower edge, heading slightly down and turning up: its arc dips
    // below both ends. Robots 2 and 3 stand still, far from everything.
    let mut h = history(vec![]);
    h.states = vec![vec![[4.0, 0.2, -0.1], [1.0, 4.0, 0.0], [1.0, 6.0, 0.0]]];
    let u = vec![[0.6, 0.7], [0.0, 0.0], [0.0, 0.0]];
    let next: Vec<Pose> = (0..K).map(|i| plant(&h.states[0][i], &u[i], DT)).collect();
    h.states.push(next.clone());
    h.controls.push(u.clone());
    h.updates.push(UpdateRecord::default());
    let m = Metrics::of(&h);
    let lowest = (0..=10_000)
        .map(|q| plant(&h.states[0][0], &u[0], DT * q as f64 / 10_000.0)[1])
        .fold(f64::INFINITY, f64::min);
    assert!((m.min_map_margin - 0.2).abs() < 1e-15);
    assert!(lowest < 0.2 - 1e-3 && next[0][1] > 0.2);
    assert!(
        (m.min_map_margin_between_samples - lowest).abs() < 1e-5,
        "{} vs {lowest}",
        m.min_map_margin_between_samples
    );
    assert!((m.min_distance_between_samples - 2.0).abs() < 1e-15);
}

#[test]
fn violations_are_reported() {
    let mut h = history(vec![[[0.7, 0.0], [0.0, 0.0], [0.0, -0.9]]]);
    h.states[1][1] = [1.0, 1.2, 0.0];
    let m = Metrics::of(&h);
    // Input bounds: v 0.7 > 0.6, omega -0.9 < -0.7; robots 1 and 2 at distance 0.2 at t = DT
    // (robot 1 drove to x = 1.21, robot 2 is put at (1, 1.2)): the distance row is
    // (0.5)^2 - d^2.
    let d2 = (h.states[1][0][0] - 1.0).powi(2) + (h.states[1][0][1] - 1.2).powi(2);
    let want = (0.25 - d2).max(0.2);
    assert!(
        (m.max_violation - want).abs() < 1e-12,
        "{} vs {want}",
        m.max_violation
    );
}

#[test]
fn summary_json_has_the_contract_shape() {
    let h = history(vec![[[0.1, 0.0]; K]; 2]);
    let s = Summary::of([&h]);
    let v: serde_json::Value = serde_json::from_str(&s.to_json()).unwrap();
    let d = &v["distributed"];
    assert!(v.get("centralized").is_none());
    assert_eq!(d["robots"].as_array().unwrap().len(), K);
    assert_eq!(d["robots"][0]["final_error"].as_array().unwrap().len(), 3);
    for key in ["mean", "median", "max"] {
        assert!(d["time_ms"][key].is_f64());
        assert!(d["time_ms_sum"][key].is_f64());
    }
    assert!(d["sqp_iterations"]["max"].is_u64());
    assert!(d["qp_failures"].is_u64());
    assert!(s.table().contains("Distributed NMPC"));
    assert!(
        s.table().contains("(8.557)"),
        "the paper's figures beside ours"
    );
    assert_eq!(v["scenario"]["refs"].as_array().unwrap().len(), K);
}

#[test]
fn another_scenario_uses_its_map_and_references() {
    // Ten robots at rest: the top one at (1, 10), 1 m below the enlarged map's edge; every
    // robot 5 or 6 m short of its reference in x.
    let s = Scenario::family(10);
    let h = history_of(s.clone(), vec![vec![[0.0, 0.0]; 10]]);
    let m = Metrics::of(&h);
    assert_eq!(m.robots.len(), 10);
    assert!((m.min_map_margin - 1.0).abs() < 1e-15);
    assert_eq!(m.max_violation, 0.0);
    for (r, (x0, xr)) in m.robots.iter().zip(s.starts.iter().zip(&s.refs)) {
        assert_eq!(r.final_error, [xr[0] - x0[0], xr[1] - x0[1], 0.0]);
    }
    let want = s
        .starts
        .iter()
        .zip(&s.refs)
        .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]))
        .fold(0.0, f64::max);
    assert_eq!(m.max_position_error(), want);
    // The paper's 8 m map would have the top robots outside.
    let mut small = h.clone();
    small.scenario.map_y = (0.0, 8.0);
    assert!((Metrics::of(&small).max_violation - 2.0).abs() < 1e-12);

    let table = Summary::of([&h]).table();
    assert!(
        table.contains("10 robots") && table.contains("R10"),
        "{table}"
    );
    assert!(
        !table.contains("(8.557)") && !table.contains("paper:"),
        "{table}"
    );
}
