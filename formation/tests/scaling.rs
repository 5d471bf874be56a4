//! The scaling study's scenario family and its larger problems: every member is consistent (the
//! 3-robot one is the paper's), and a short closed loop of 6 robots keeps every constraint at
//! every node with both controllers.

use formation::config::{ControllerKind, Mode, RunConfig};
use formation::problems::Robots;
use formation::scaling::Study;
use formation::scenario::{MAP, OBSTACLES, OMEGA_BOUNDS, RC, Scenario, V_BOUNDS};
use formation::sim::{History, Pose, controller, simulate};
use ocp_runtime::Error;

/// Updates of the closed-loop test: a few in a debug build, where an SQP iteration is some
/// hundred times slower; 20 (6 s) in an optimised build.
const UPDATES: usize = if cfg!(debug_assertions) { 3 } else { 20 };

/// Allowed violation of a constraint at a node (the solver's KKT tolerance).
const TOL: f64 = 1e-6;

/// Whether a pose is inside the map and outside both ellipses.
fn feasible(s: &Scenario, p: &Pose) -> bool {
    let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
    inside(p[0], s.map_x)
        && inside(p[1], s.map_y)
        && OBSTACLES.iter().all(|o| o.level(p[0], p[1]) >= 1.0)
}

fn min_distance(poses: &[Pose]) -> f64 {
    let mut d = f64::INFINITY;
    for (i, a) in poses.iter().enumerate() {
        for b in &poses[i + 1..] {
            d = d.min((a[0] - b[0]).hypot(a[1] - b[1]));
        }
    }
    d
}

#[test]
fn the_three_robot_member_is_the_papers_scenario() {
    let s = Robots::Three.scenario();
    assert_eq!(s, Scenario::paper());
    // docs/scenario.md's numbers, written out: the scenario module must agree with them.
    assert_eq!((s.map_x, s.map_y), ((0.0, 8.0), (0.0, 8.0)));
    assert_eq!(
        s.starts,
        vec![[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [1.0, 3.0, 0.0]]
    );
    assert_eq!(
        s.refs,
        vec![[6.5, 4.0, 0.0], [6.0, 6.0, 0.0], [6.0, 2.0, 0.0]]
    );
}

#[test]
fn six_and_ten_robot_scenarios_are_consistent() {
    for robots in [Robots::Six, Robots::Ten] {
        let k = robots.count();
        let s = robots.scenario();
        assert_eq!(s, Scenario::family(k));
        assert_eq!((s.robots(), s.starts.len(), s.refs.len()), (k, k, k));
        // The paper's map, enlarged upwards only as far as the starts need.
        assert_eq!(s.map_x, MAP);
        assert_eq!(s.map_y, (MAP.0, MAP.1.max(k as f64 + 1.0)));
        for (i, (x0, xr)) in s.starts.iter().zip(&s.refs).enumerate() {
            assert_eq!(*x0, [1.0, (i + 1) as f64, 0.0], "K = {k}: start {i}");
            assert!(feasible(&s, x0), "K = {k}: start {i} {x0:?}");
            assert!(feasible(&s, xr), "K = {k}: reference {i} {xr:?}");
            assert!(
                xr[0] >= 6.0 && xr[0] <= 7.0 && xr[2] == 0.0,
                "K = {k}: reference {i}"
            );
        }
        // Starts 1 m apart; references at least 2 Rc (the distance constraint), and in fact
        // 1 m (the formation's spacing).
        assert!((min_distance(&s.starts) - 1.0).abs() < 1e-15, "K = {k}");
        let d = min_distance(&s.refs);
        assert!(d >= 2.0 * RC, "K = {k}: references {d} m apart");
        assert!(d >= 1.0 - 1e-12, "K = {k}: references {d} m apart");
        // Ordered as the starts: robot i's reference is below robot i + 1's, so no two straight
        // paths from start to reference cross.
        for i in 1..k {
            assert!(
                s.refs[i - 1][1] < s.refs[i][1],
                "K = {k}: references {i}, {}",
                i + 1
            );
        }
        // Centred on the map's mid-height.
        let mid = s.refs.iter().map(|r| r[1]).sum::<f64>() / k as f64;
        assert!(
            (mid - 0.5 * (s.map_y.0 + s.map_y.1)).abs() < 1e-12,
            "K = {k}"
        );
    }
}

#[test]
fn every_controller_has_the_size_of_its_scenario() {
    for robots in Robots::ALL {
        for kind in [ControllerKind::Centralized, ControllerKind::Distributed] {
            let c = controller(kind, robots, Mode::Sqp, Default::default()).unwrap();
            assert_eq!(c.robots(), robots.count(), "{kind}, {robots:?}");
        }
    }
    let mut c = controller(
        ControllerKind::Centralized,
        Robots::Six,
        Mode::Sqp,
        Default::default(),
    )
    .unwrap();
    let three = Robots::Three.scenario().starts;
    assert!(matches!(
        c.update(&three),
        Err(Error::WrongLength {
            expected: 6,
            found: 3,
            ..
        })
    ));
}

fn run(controller: ControllerKind) -> History {
    let config = RunConfig {
        robots: Robots::Six,
        mode: Mode::Sqp,
        updates: UPDATES,
        ..Default::default()
    };
    simulate(&config, controller, |_| {}).expect("the controller is set up")
}

/// Every constraint of the problems at every node of a run, the inter-robot distances with
/// `distance_tol` (the distributed controller keeps them only against its predictions).
fn check_nodes(h: &History, distance_tol: f64) {
    let s = &h.scenario;
    for (j, poses) in h.states.iter().enumerate() {
        for (i, p) in poses.iter().enumerate() {
            let (x, y) = (p[0], p[1]);
            let name = format!("{}, node {j}, robot {i}", h.controller);
            assert!(
                x >= s.map_x.0 - TOL && x <= s.map_x.1 + TOL,
                "{name}: x = {x}"
            );
            assert!(
                y >= s.map_y.0 - TOL && y <= s.map_y.1 + TOL,
                "{name}: y = {y}"
            );
            for (o, e) in OBSTACLES.iter().enumerate() {
                let level = e.level(x, y);
                assert!(level >= 1.0 - TOL, "{name}, obstacle {o}: {level}");
            }
            for (k, q) in poses.iter().enumerate().skip(i + 1) {
                let d2 = (x - q[0]).powi(2) + (y - q[1]).powi(2);
                assert!(
                    d2 >= (2.0 * RC).powi(2) - distance_tol,
                    "{name}, robot {k}: {d2}"
                );
            }
        }
    }
    for (j, u) in h.controls.iter().enumerate() {
        for (i, [v, w]) in u.iter().enumerate() {
            let name = format!("{}, update {j}, robot {i}", h.controller);
            assert!(
                *v >= V_BOUNDS.0 - TOL && *v <= V_BOUNDS.1 + TOL,
                "{name}: v = {v}"
            );
            assert!(
                *w >= OMEGA_BOUNDS.0 - TOL && *w <= OMEGA_BOUNDS.1 + TOL,
                "{name}: omega = {w}"
            );
        }
    }
}

#[test]
fn six_robots_keep_every_constraint_in_a_short_closed_loop() {
    let central = run(ControllerKind::Centralized);
    assert_eq!(central.robots(), 6);
    assert_eq!(central.states.len(), UPDATES + 1);
    assert!(central.states.iter().all(|p| p.len() == 6));
    for (j, u) in central.updates.iter().enumerate() {
        assert_eq!(u.failures, 0, "update {j}: {:?}", u.errors);
        assert_eq!(u.unconverged, 0, "update {j}: {:?}", u.errors);
        assert!(u.kkt <= TOL, "update {j}: KKT residual {}", u.kkt);
    }
    check_nodes(&central, TOL);
    // Every robot makes progress towards its reference.
    let s = &central.scenario;
    let last = central.states.last().unwrap();
    for i in 0..6 {
        let to_go = |p: &Pose| (p[0] - s.refs[i][0]).hypot(p[1] - s.refs[i][1]);
        assert!(to_go(&last[i]) < to_go(&s.starts[i]) - 0.1, "robot {i}");
    }

    let dist = run(ControllerKind::Distributed);
    assert!(dist.updates.iter().all(|u| u.failures == 0));
    // Each robot keeps its distance from the others' predicted positions; the prediction holds
    // the last control, so the realised distances may differ slightly.
    check_nodes(&dist, 1e-2);

    // The study of the two runs: one line each, the distributed with both times.
    let study = Study::of([&central, &dist]);
    assert_eq!(study.rows.len(), 2);
    assert!(study.rows[1].time_ms_sum.unwrap().mean >= study.rows[1].time_ms.mean);
    assert!(
        study
            .rows
            .iter()
            .all(|r| r.robots == 6 && r.qp_failures == 0)
    );
    assert!(study.table().contains("centralized"));
}
