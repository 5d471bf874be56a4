//! The closed loop under disturbances: seeded measurement noise, wheels that deliver a fraction
//! of the commanded speeds, and what the summary reports of them. Short runs (a few updates of
//! full SQP), deterministic.

use formation::config::{ControllerKind, Disturbance, Guess, Mode, RunConfig};
use formation::metrics::Summary;
use formation::problems::Robots;
use formation::scenario::DT;
use formation::sim::{History, controller, plant, simulate};

const UPDATES: usize = 4;

fn run(controller: ControllerKind, disturbance: Disturbance) -> History {
    let config = RunConfig {
        updates: UPDATES,
        noise: disturbance.noise,
        mismatch: disturbance.mismatch,
        seed: disturbance.seed,
        ..Default::default()
    };
    simulate(&config, controller, |_| {}).unwrap()
}

const BOTH: [ControllerKind; 2] = [ControllerKind::Centralized, ControllerKind::Distributed];

/// Noise of 0.02 and wheels at 0.9, the runs of both controllers (made once, shared by the
/// tests).
const NOISY: Disturbance = Disturbance {
    noise: 0.02,
    mismatch: 0.9,
    seed: 11,
};

fn noisy() -> &'static [History; 2] {
    static RUNS: std::sync::OnceLock<[History; 2]> = std::sync::OnceLock::new();
    RUNS.get_or_init(|| BOTH.map(|k| run(k, NOISY)))
}

#[test]
fn noise_with_a_seed_is_reproducible() {
    let d = NOISY;
    for (kind, a) in BOTH.into_iter().zip(noisy()) {
        let b = run(kind, d);
        assert_eq!(
            (&a.states, &a.controls, &a.measured),
            (&b.states, &b.controls, &b.measured),
            "{kind}"
        );
        // The noise is there, of the stated size.
        let err: Vec<f64> = (a.measured.iter().zip(&a.states))
            .flat_map(|(m, x)| {
                m.iter()
                    .zip(x)
                    .flat_map(|(m, x)| (0..3).map(|c| m[c] - x[c]))
            })
            .collect();
        assert!(err.iter().all(|e| e.abs() < 5.0 * d.noise) && err.iter().all(|e| *e != 0.0));
        let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
        assert!(
            (0.5 * d.noise..2.0 * d.noise).contains(&rms),
            "{kind}: rms {rms}"
        );
    }
    // The same seed, update and robot measure alike; another seed measures otherwise.
    let x = [1.0, 2.0, 0.5];
    let other = Disturbance { seed: 12, ..d };
    assert_eq!(d.measure(&x, 3, 1), d.measure(&x, 3, 1));
    assert_ne!(d.measure(&x, 3, 1), other.measure(&x, 3, 1));
    assert_ne!(d.measure(&x, 3, 1), d.measure(&x, 4, 1));
    assert_ne!(d.measure(&x, 3, 1), d.measure(&x, 3, 2));
}

#[test]
fn no_noise_and_full_speed_is_the_undisturbed_loop() {
    // Whatever the seed, sigma = 0 and mismatch = 1 give the loop as it is written without
    // disturbances: the controller on the true poses, the plant on the commanded controls.
    let d = Disturbance {
        noise: 0.0,
        mismatch: 1.0,
        seed: 99,
    };
    for kind in BOTH {
        let h = run(kind, d);
        let mut c = controller(kind, Robots::Three, Mode::Sqp, Guess::Line).unwrap();
        let mut poses = Robots::Three.scenario().starts;
        for j in 0..UPDATES {
            let (u, _) = c.update(&poses).unwrap();
            assert_eq!(h.states[j], poses, "{kind}, update {j}");
            assert_eq!(h.measured[j], poses);
            assert_eq!(h.controls[j], u);
            poses = poses.iter().zip(&u).map(|(x, u)| plant(x, u, DT)).collect();
        }
        assert_eq!(h.states[UPDATES], poses);
        assert!(
            Summary::of([&h])
                .centralized
                .iter()
                .chain(&Summary::of([&h]).distributed)
                .all(|m| m.disturbed.is_none())
        );
    }
}

#[test]
fn mismatch_delivers_the_stated_fraction_of_the_speeds() {
    // With noise too: the plant moves the true pose, whatever the controller measured.
    for (kind, h) in BOTH.into_iter().zip(noisy()) {
        let mut moved = false;
        for j in 0..UPDATES {
            for (i, u) in h.controls[j].iter().enumerate() {
                let (x, next) = (h.states[j][i], h.states[j + 1][i]);
                assert_eq!(next, plant(&x, &[0.9 * u[0], 0.9 * u[1]], DT), "{kind}");
                // The heading turns by 0.9 omega dt, and the robot covers 0.9 of the commanded
                // arc: its chord is the commanded arc's, scaled, for the same turn.
                assert!((next[2] - x[2] - 0.9 * u[1] * DT).abs() < 1e-15);
                let chord = (next[0] - x[0]).hypot(next[1] - x[1]);
                let full = plant(&x, &[u[0], 0.9 * u[1]], DT);
                let full_chord = (full[0] - x[0]).hypot(full[1] - x[1]);
                assert!((chord - 0.9 * full_chord).abs() < 1e-14, "{kind}");
                moved |= chord > 1e-3;
            }
        }
        assert!(moved, "{kind}: the robots move");
    }
}

#[test]
fn the_summary_reports_the_disturbed_run() {
    let s = Summary::of(noisy());
    let v: serde_json::Value = serde_json::from_str(&s.to_json()).unwrap();
    assert_eq!(v["disturbance"]["noise"], 0.02);
    assert_eq!(v["disturbance"]["mismatch"], 0.9);
    for name in ["centralized", "distributed"] {
        let m = &v[name];
        for key in ["solver_failures", "infeasible_updates"] {
            assert_eq!(m[key].as_u64(), Some(0), "{name}.{key}");
        }
        for key in ["max_violation", "max_violation_between_samples"] {
            assert!(m[key].as_f64().is_some_and(|x| x >= 0.0), "{name}.{key}");
        }
        let c = &m["disturbed"];
        for key in [
            "measured_min_distance",
            "measured_min_obstacle_level",
            "max_surprise",
            "distance_depth",
            "obstacle_depth",
            "unexplained",
        ] {
            assert!(c[key].is_f64(), "{name}.disturbed.{key}");
        }
        // The robots start 1 m apart and far from the obstacles: nothing is violated, and a
        // surprise of the noise's size is seen.
        assert_eq!(c["unexplained"], 0.0);
        assert!((0.005..0.1).contains(&c["max_surprise"].as_f64().unwrap()));
    }
    let table = s.table();
    for text in [
        "disturbances: measurement noise sigma 0.02",
        "infeasible updates 0",
        "unexplained",
    ] {
        assert!(table.contains(text), "{text}:\n{table}");
    }
}

fn soft_run(
    controller: ControllerKind,
    updates: usize,
    disturbance: Disturbance,
    soft: bool,
) -> History {
    let config = RunConfig {
        updates,
        noise: disturbance.noise,
        mismatch: disturbance.mismatch,
        seed: disturbance.seed,
        soft,
        ..Default::default()
    };
    simulate(&config, controller, |_| {}).unwrap()
}

#[test]
fn soft_constraints_plan_no_violation_where_the_hard_ones_hold() {
    // The exact l1 penalty: where the hard problem is feasible the soft one's solution has zero
    // slacks. (From the straight-line guess the soft first problem converges to another local
    // minimum than the hard one, robot 1 passing below the first ellipse; both keep every
    // constraint.)
    let h = soft_run(ControllerKind::Centralized, 2, Disturbance::default(), true);
    assert!(h.soft);
    let m = &Summary::of([&h]).centralized.unwrap();
    assert!(m.max_slack <= 1e-8, "slack {}", m.max_slack);
    assert!(m.max_violation <= 1e-8, "violation {}", m.max_violation);
    assert_eq!((m.solver_failures, m.infeasible_updates), (0, 0));
}

#[test]
fn soft_constraints_remove_an_infeasible_update() {
    // With seed 0, sigma = 0.02 and the wheels at 0.9, the noise makes robot 2's hard problem
    // infeasible at update 7 (t = 2.1 s); the soft problem has a solution there.
    let d = Disturbance {
        noise: 0.02,
        mismatch: 0.9,
        seed: 0,
    };
    let kind = ControllerKind::Distributed;
    let hard = soft_run(kind, 9, d, false);
    let soft = soft_run(kind, 9, d, true);
    let infeasible = |h: &History| h.updates.iter().map(|u| u.infeasible).collect::<Vec<_>>();
    assert_eq!(infeasible(&hard)[7], 1, "{:?}", infeasible(&hard));
    assert!(
        infeasible(&soft).iter().all(|&n| n == 0),
        "{:?}",
        infeasible(&soft)
    );
    let m = &Summary::of([&soft]).distributed.unwrap();
    assert_eq!((m.solver_failures, m.infeasible_updates), (0, 0));
    assert!(
        Summary::of([&soft])
            .table()
            .contains("soft distance and obstacle constraints")
    );
}
