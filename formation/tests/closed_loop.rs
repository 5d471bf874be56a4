//! The centralized closed loop over its first updates: every solve converges, the robots make
//! progress towards their references, every constraint holds at every node, and the real-time
//! iteration stays close to the full SQP.

use formation::config::{ControllerKind, Hessian, Mode, RunConfig};
use formation::scenario::{K, MAP, OBSTACLES, OMEGA_BOUNDS, RC, REFS, V_BOUNDS};
use formation::sim::{History, simulate};
use std::sync::OnceLock;

/// Updates run by these tests: the paper runs 200; 40 (12 s, through the gap) in an optimised
/// build, 10 (3 s) in a debug build, where an SQP iteration is some hundred times slower.
const UPDATES: usize = if cfg!(debug_assertions) { 10 } else { 40 };

/// Allowed violation of a constraint at a node (the solver's KKT tolerance).
const TOL: f64 = 1e-6;

fn run(mode: Mode) -> History {
    run_with(mode, Hessian::GaussNewton)
}

fn run_with(mode: Mode, hessian: Hessian) -> History {
    let config = RunConfig {
        mode,
        updates: UPDATES,
        hessian,
        ..Default::default()
    };
    simulate(&config, ControllerKind::Centralized, |_| {}).expect("the controller is set up")
}

/// The full-SQP run, shared by the tests.
fn sqp() -> &'static History {
    static RUN: OnceLock<History> = OnceLock::new();
    RUN.get_or_init(|| run(Mode::Sqp))
}

fn distance_to_refs(h: &History, j: usize) -> f64 {
    (0..K)
        .map(|i| (h.states[j][i][0] - REFS[i][0]).hypot(h.states[j][i][1] - REFS[i][1]))
        .sum()
}

#[test]
fn centralized_sqp_converges_and_keeps_every_constraint() {
    let h = sqp();
    assert_eq!(h.states.len(), UPDATES + 1);
    assert_eq!(h.controls.len(), UPDATES);
    for (j, u) in h.updates.iter().enumerate() {
        assert_eq!(u.failures, 0, "update {j}: {:?}", u.errors);
        assert_eq!(u.unconverged, 0, "update {j}: {:?}", u.errors);
        assert!(u.kkt <= TOL, "update {j}: KKT residual {}", u.kkt);
        assert!(u.iterations >= 1 || j > 0, "the first solve iterates");
    }

    // Progress: the summed distance to the references shrinks at every update (the robots
    // drive at up to 0.6 m/s; 17.8 m in all at the start, 13.5 m after 3 s, 4.0 m after 12 s
    // on the route between the ellipses),
    // and so does the predicted cost-to-go.
    for j in 1..=UPDATES {
        let (before, after) = (distance_to_refs(h, j - 1), distance_to_refs(h, j));
        assert!(
            after < before,
            "update {j}: {after} m to go, {before} m before"
        );
    }
    let d0 = distance_to_refs(h, 0);
    let d = distance_to_refs(h, UPDATES);
    let want = if UPDATES >= 40 { 0.25 * d0 } else { 0.8 * d0 };
    assert!(
        d < want,
        "after {UPDATES} updates: {d} m to go, {d0} m at the start"
    );
    for j in 1..UPDATES {
        let (before, after) = (h.updates[j - 1].objective, h.updates[j].objective);
        assert!(
            after < before,
            "update {j}: objective {after}, {before} before"
        );
    }

    for (j, poses) in h.states.iter().enumerate() {
        for i in 0..K {
            let (x, y) = (poses[i][0], poses[i][1]);
            assert!(
                x >= MAP.0 - TOL && x <= MAP.1 + TOL,
                "node {j}, robot {i}: x = {x}"
            );
            assert!(
                y >= MAP.0 - TOL && y <= MAP.1 + TOL,
                "node {j}, robot {i}: y = {y}"
            );
            for (o, e) in OBSTACLES.iter().enumerate() {
                let level = e.level(x, y);
                assert!(
                    level >= 1.0 - TOL,
                    "node {j}, robot {i}, obstacle {o}: {level}"
                );
            }
            for (k, other) in poses.iter().enumerate().skip(i + 1) {
                let d2 = (x - other[0]).powi(2) + (y - other[1]).powi(2);
                assert!(
                    d2 >= (2.0 * RC).powi(2) - TOL,
                    "node {j}, robots {i},{k}: {d2}"
                );
            }
        }
    }
    for (j, u) in h.controls.iter().enumerate() {
        for (i, [v, w]) in u.iter().enumerate() {
            assert!(
                *v >= V_BOUNDS.0 - TOL && *v <= V_BOUNDS.1 + TOL,
                "update {j}, robot {i}: v = {v}"
            );
            assert!(
                *w >= OMEGA_BOUNDS.0 - TOL && *w <= OMEGA_BOUNDS.1 + TOL,
                "update {j}, robot {i}: omega = {w}"
            );
        }
    }
}

#[test]
fn centralized_rti_tracks_the_full_sqp() {
    let sqp = sqp();
    let rti = run(Mode::Rti);
    assert!(rti.updates.iter().all(|u| u.failures == 0));
    assert!(
        rti.updates[1..].iter().all(|u| u.iterations == 1),
        "one QP per RTI update"
    );
    // The first update is the same full solve.
    assert_eq!(rti.controls[0], sqp.controls[0]);
    let mut worst: f64 = 0.0;
    for (a, b) in sqp.states.iter().zip(&rti.states) {
        for i in 0..K {
            worst = worst.max((a[i][0] - b[i][0]).hypot(a[i][1] - b[i][1]));
        }
    }
    assert!(worst < 0.05, "RTI path departs {worst} m from the SQP path");
}

/// The exact Hessian changes how fast each update converges, not where: the same closed loop
/// in fewer SQP iterations.
#[test]
fn centralized_exact_hessian_gives_the_same_closed_loop_in_fewer_iterations() {
    let gn = sqp();
    let ex = run_with(Mode::Sqp, Hessian::Exact);
    assert!(
        ex.updates
            .iter()
            .all(|u| u.failures == 0 && u.unconverged == 0)
    );
    let mut worst: f64 = 0.0;
    for (a, b) in gn.states.iter().zip(&ex.states) {
        for i in 0..K {
            worst = worst.max((a[i][0] - b[i][0]).hypot(a[i][1] - b[i][1]));
        }
    }
    assert!(worst < 1e-4, "the paths differ by {worst} m");
    let total = |h: &History| h.updates.iter().map(|u| u.iterations).sum::<usize>();
    assert!(
        2 * total(&ex) <= total(gn),
        "exact {} iterations, Gauss-Newton {}",
        total(&ex),
        total(gn)
    );
}
