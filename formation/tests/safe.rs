//! `--safe`: no collision along the realised path, for both controllers, the distributed one
//! with shared plans (in process, and over zenoh in lockstep): the smallest distance at least
//! 0.5 m and the obstacle level at least 1 at the nodes and along the exact plant arcs between
//! them, with no failed solve. The default problems are untouched by it (the other test files
//! pin Table I).

use formation::config::{ControllerKind, RunConfig, Share};
use formation::metrics::{Metrics, Summary};
use formation::net;
use formation::sim::{History, controller_for, simulate};
use std::path::Path;

/// Updates of the runs: the paper's 200 in a release build, the robots' crossing (robots 2 and
/// 3 are closest near t = 4 s) in a debug one.
const UPDATES: usize = if cfg!(debug_assertions) { 20 } else { 200 };

fn safe() -> RunConfig {
    RunConfig {
        updates: UPDATES,
        safe: true,
        share: Share::Plan,
        ..Default::default()
    }
}

fn run(controller: ControllerKind) -> History {
    simulate(&safe(), controller, |_| {}).expect("the controller is set up")
}

/// The limits hold exactly (no tolerance: the safe problems' margins cover the solver's), every
/// solve succeeds, and after the paper's 200 updates every robot is at its reference.
fn assert_safe(m: &Metrics, what: &str) {
    assert!(m.min_distance >= 0.5, "{what}: {}", m.min_distance);
    assert!(
        m.min_distance_between_samples >= 0.5,
        "{what}: {}",
        m.min_distance_between_samples
    );
    assert!(
        m.min_obstacle_level >= 1.0,
        "{what}: {}",
        m.min_obstacle_level
    );
    assert!(
        m.min_obstacle_level_between_samples >= 1.0,
        "{what}: {}",
        m.min_obstacle_level_between_samples
    );
    assert_eq!((m.qp_failures, m.unconverged), (0, 0), "{what}");
    if UPDATES == 200 {
        for (i, r) in m.robots.iter().enumerate() {
            let e = r.final_error;
            assert!(
                e[0].hypot(e[1]) < 0.25,
                "{what}: robot {} ends {e:?} off",
                i + 1
            );
        }
    }
}

#[test]
fn safe_centralized_holds_distance_and_obstacles_between_the_samples() {
    let h = run(ControllerKind::Centralized);
    assert!(h.safe);
    let s = Summary::of([&h]);
    assert!(s.safe && s.table().contains("between the samples too"));
    assert_safe(s.centralized.as_ref().unwrap(), "centralized");
}

#[test]
fn safe_distributed_holds_distance_and_obstacles_between_the_samples() {
    let h = run(ControllerKind::Distributed);
    assert!(h.updates.iter().all(|u| u.infeasible == 0));
    assert_safe(
        Summary::of([&h]).distributed.as_ref().unwrap(),
        "distributed",
    );
}

#[test]
fn safe_distributed_needs_shared_plans_and_is_neither_soft_nor_for_other_fleets() {
    let refused = |o: RunConfig, says: &str| match controller_for(&o, ControllerKind::Distributed) {
        Ok(_) => panic!("{o:?} is accepted"),
        Err(e) => assert!(e.to_string().contains(says), "{e}"),
    };
    let d = safe();
    refused(
        RunConfig {
            share: Share::Pose,
            ..d.clone()
        },
        "--share plan",
    );
    refused(
        RunConfig {
            soft: true,
            ..d.clone()
        },
        "--soft or --safe",
    );
    refused(
        RunConfig {
            robots: formation::problems::Robots::Six,
            ..d
        },
        "three robots",
    );
    // The centralized controller shares nothing: --safe alone is enough.
    let c = RunConfig {
        share: Share::Pose,
        ..safe()
    };
    assert!(controller_for(&c, ControllerKind::Centralized).is_ok());
    let o = RunConfig {
        safe: true,
        ..Default::default()
    };
    let exe = Path::new(env!("CARGO_BIN_EXE_formation"));
    let Err(e) = net::run(&o, exe, |_| {}) else {
        panic!("--safe without --share plan is accepted")
    };
    assert!(e.to_string().contains("--share plan"), "{e}");
}

/// Over zenoh in lockstep the safe robots see exactly what they see in process: the same run.
#[test]
fn safe_distributed_over_zenoh_in_lockstep_is_the_in_process_run() {
    let updates = if cfg!(debug_assertions) { 8 } else { 60 };
    let o = RunConfig { updates, ..safe() };
    let exe = Path::new(env!("CARGO_BIN_EXE_formation"));
    let (z, stats) = net::run(&o, exe, |_| {}).expect("the run completes");
    assert_eq!((stats.dropped, stats.rejected), (0, 0));
    let p = simulate(&o, ControllerKind::Distributed, |_| {}).expect("the controller is set up");
    let d = z
        .states
        .iter()
        .zip(&p.states)
        .flat_map(|(a, b)| a.iter().zip(b))
        .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    assert!(d <= 1e-9, "the runs differ by {d}");
    let m = Summary::of([&z]).distributed.unwrap();
    assert!(m.min_distance_between_samples >= 0.5 && m.min_obstacle_level_between_samples >= 1.0);
    assert_eq!(m.qp_failures, 0);
}
