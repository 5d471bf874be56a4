//! The distributed controller with one process per robot over zenoh, on loopback: lockstep
//! reproduces the in-process run, and the run survives lost, delayed and foreign messages and a
//! robot process killed mid-run. Every run has its own port and key prefix, so the tests run
//! side by side; each is bounded (a message that never comes is an error after a timeout).

use formation::config::{ControllerKind, Kill, RunConfig, Share, Timing};
use formation::net::{self, MessageStats};
use formation::problems::Robots;
use formation::sim::{History, simulate};
use std::path::Path;

/// Updates of the short runs: fewer in a debug build, where a solve is much slower.
const UPDATES: usize = if cfg!(debug_assertions) { 8 } else { 40 };

/// The `formation` binary, which the world starts for each robot.
fn exe() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_formation"))
}

fn options() -> RunConfig {
    RunConfig {
        updates: UPDATES,
        ..Default::default()
    }
}

fn zenoh(o: &RunConfig) -> (History, MessageStats) {
    net::run(o, exe(), |_| {}).expect("the run completes")
}

fn in_process(robots: Robots, updates: usize) -> History {
    let config = RunConfig {
        robots,
        updates,
        ..Default::default()
    };
    simulate(&config, ControllerKind::Distributed, |_| {}).expect("the controller is set up")
}

/// The largest difference between the poses and controls of two runs.
fn difference(a: &History, b: &History) -> f64 {
    assert_eq!(
        (a.states.len(), a.controls.len()),
        (b.states.len(), b.controls.len())
    );
    let poses = a.states.iter().zip(&b.states).flat_map(|(p, q)| {
        p.iter()
            .zip(q)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
    });
    let controls = a.controls.iter().zip(&b.controls).flat_map(|(p, q)| {
        p.iter()
            .zip(q)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
    });
    poses.chain(controls).fold(0.0, f64::max)
}

/// Same trajectories, and the same solver counts at every update.
fn assert_same_run(a: &History, b: &History, what: &str) {
    let d = difference(a, b);
    assert!(d <= 1e-9, "{what}: trajectories differ by {d}");
    for (j, (p, q)) in a.updates.iter().zip(&b.updates).enumerate() {
        assert_eq!(
            (p.iterations, p.iterations_sum, p.failures, p.unconverged),
            (q.iterations, q.iterations_sum, q.failures, q.unconverged),
            "{what}: update {j}"
        );
        assert!((p.objective - q.objective).abs() <= 1e-9 * p.objective.abs().max(1.0));
    }
}

#[test]
fn pose_sharing_in_lockstep_is_the_in_process_run() {
    let (h, stats) = zenoh(&options());
    assert_same_run(&h, &in_process(Robots::Three, UPDATES), "zenoh lockstep");
    // Every update: one sample from the world, one update from each robot.
    assert!(stats.sent >= 4 * UPDATES as u64, "{stats:?}");
    assert!(stats.received >= 6 * UPDATES as u64, "{stats:?}");
    assert_eq!((stats.dropped, stats.rejected, stats.late), (0, 0, 0));
    assert!(stats.latency_max_ms >= stats.latency_mean_ms && stats.latency_mean_ms > 0.0);
}

#[test]
fn six_robots_in_lockstep_are_the_in_process_run() {
    let updates = 3;
    let o = RunConfig {
        robots: Robots::Six,
        updates,
        ..options()
    };
    let (h, _) = zenoh(&o);
    assert_eq!(h.robots(), 6);
    assert_same_run(&h, &in_process(Robots::Six, updates), "six robots");
}

#[test]
fn a_delay_slows_the_messages_but_not_the_lockstep_run() {
    let o = RunConfig {
        updates: 4,
        delay_ms: 30,
        ..options()
    };
    let (h, stats) = zenoh(&o);
    assert_same_run(&h, &in_process(Robots::Three, 4), "delayed");
    assert!(stats.latency_mean_ms >= 30.0, "{stats:?}");
}

#[test]
fn foreign_and_malformed_messages_are_rejected_and_counted() {
    let o = RunConfig {
        foreign: true,
        ..options()
    };
    let (h, stats) = zenoh(&o);
    assert_same_run(
        &h,
        &in_process(Robots::Three, UPDATES),
        "with foreign messages",
    );
    // Four junk messages every ten updates from update 1, each seen by the world or the robots.
    assert!(stats.rejected >= 4, "{stats:?}");
}

#[test]
fn shared_plans_in_lockstep_are_deterministic_and_lost_plans_are_survived() {
    let plan = RunConfig {
        share: Share::Plan,
        ..options()
    };
    let (a, sa) = zenoh(&plan);
    let (b, _) = zenoh(&plan);
    assert_same_run(&a, &b, "plan sharing, twice");
    assert_eq!((sa.dropped, sa.late), (0, 0));
    assert!(difference(&a, &in_process(Robots::Three, UPDATES)) > 1e-6);

    let lossy = RunConfig {
        drop: 0.3,
        seed: 11,
        ..plan
    };
    let (c, sc) = zenoh(&lossy);
    let (d, _) = zenoh(&lossy);
    assert_same_run(&c, &d, "the same losses, twice");
    assert!(sc.dropped > 0, "{sc:?}");
    assert_eq!(c.states.len(), UPDATES + 1);
}

#[test]
fn a_killed_robot_process_rejoins_and_every_robot_reaches_its_reference() {
    let updates = if cfg!(debug_assertions) { 60 } else { 200 };
    let o = RunConfig {
        updates,
        share: Share::Plan,
        kill: Some(Kill {
            robot: 2,
            seconds: 1.5,
        }),
        ..options()
    };
    let (h, stats) = zenoh(&o);
    assert_eq!(stats.restarts, 1);
    assert_eq!(h.states.len(), updates + 1);
    // While it was down, the world applied its last plan.
    assert!(stats.late >= 1, "{stats:?}");
    assert!(
        h.updates
            .iter()
            .any(|u| u.errors.iter().any(|e| e.contains("robot 2: no control"))),
        "no update ran on robot 2's last plan"
    );
    // Towards the references: all the way in a full run, most of the way in a short one.
    let last = h.states.last().unwrap();
    for (i, (p, r)) in last.iter().zip(&h.scenario.refs).enumerate() {
        let s = h.scenario.starts[i];
        let to_go = (p[0] - r[0]).hypot(p[1] - r[1]);
        let from = (s[0] - r[0]).hypot(s[1] - r[1]);
        let limit = if updates >= 200 { 0.3 } else { 0.7 * from };
        assert!(to_go < limit, "robot {}: {to_go} m to go", i + 1);
    }
}

#[test]
fn a_realtime_run_keeps_the_clock() {
    let updates = 6;
    let o = RunConfig {
        updates,
        timing: Timing::Realtime,
        ..options()
    };
    let start = std::time::Instant::now();
    let (h, stats) = zenoh(&o);
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(h.states.len(), updates + 1);
    assert!(wall >= updates as f64 * 0.3, "{wall} s");
    assert!(stats.received > 0 && stats.rejected == 0, "{stats:?}");
}

#[test]
fn bad_options_are_errors() {
    let o = RunConfig {
        drop: 1.5,
        ..options()
    };
    assert!(net::run(&o, exe(), |_| {}).is_err());
    let o = RunConfig {
        kill: Some(Kill {
            robot: 4,
            seconds: 1.0,
        }),
        ..options()
    };
    assert!(net::run(&o, exe(), |_| {}).is_err());
    assert!("2@5".parse::<Kill>().is_ok());
    for bad in ["2", "0@1", "x@1", "2@-1", "2@y"] {
        assert!(bad.parse::<Kill>().is_err(), "{bad}");
    }
}

#[test]
fn a_disturbed_run_in_lockstep_is_the_in_process_run() {
    // The world measures with noise and its plant delivers 0.9 of the commanded speeds, as the
    // in-process loop does: the same seed, the same run.
    let o = RunConfig {
        noise: 0.02,
        mismatch: 0.9,
        seed: 5,
        ..options()
    };
    let (h, _) = zenoh(&o);
    let config = RunConfig {
        updates: UPDATES,
        noise: 0.02,
        mismatch: 0.9,
        seed: 5,
        ..Default::default()
    };
    let want = simulate(&config, ControllerKind::Distributed, |_| {}).unwrap();
    assert_same_run(&h, &want, "disturbed, zenoh lockstep");
    assert_eq!(h.measured, want.measured);
    assert_ne!(h.measured[1], h.states[1], "the robots saw noisy poses");
}
