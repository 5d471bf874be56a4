//! Constraint margins and violations of a realised path, at the nodes and along the exact plant
//! arcs between them.

use crate::scenario::{ARC_SAMPLES, DT, OBSTACLES, OMEGA_BOUNDS, RC, Scenario, V_BOUNDS};
use crate::sim::{History, Input, arc};

/// The map of a scenario, `((x_min, x_max), (y_min, y_max))`.
pub(super) type Map = ((f64, f64), (f64, f64));

pub(super) fn map_of(s: &Scenario) -> Map {
    (s.map_x, s.map_y)
}

/// Smallest pairwise distance, obstacle level and map margin of one configuration.
pub(super) fn margins(p: &[[f64; 2]], map: Map) -> (f64, f64, f64) {
    let mut d = f64::INFINITY;
    let mut level = f64::INFINITY;
    let mut margin = f64::INFINITY;
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            d = d.min((a[0] - b[0]).hypot(a[1] - b[1]));
        }
        for o in &OBSTACLES {
            level = level.min(o.level(a[0], a[1]));
        }
        margin = margin
            .min(a[0] - map.0.0)
            .min(map.0.1 - a[0])
            .min(a[1] - map.1.0)
            .min(map.1.1 - a[1]);
    }
    (d, level, margin)
}

/// Largest violation of the path constraints by one configuration, in the units of the
/// `ocp!` rows (squared distance, obstacle level, position).
pub(super) fn violation(p: &[[f64; 2]], map: Map) -> f64 {
    let mut v: f64 = 0.0;
    for (i, a) in p.iter().enumerate() {
        for b in &p[i + 1..] {
            let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
            v = v.max((2.0 * RC).powi(2) - d2);
        }
        for o in &OBSTACLES {
            v = v.max(1.0 - o.level(a[0], a[1]));
        }
        v = v
            .max(map.0.0 - a[0])
            .max(a[0] - map.0.1)
            .max(map.1.0 - a[1])
            .max(a[1] - map.1.1);
    }
    v
}

pub(super) fn input_violation(u: &Input) -> f64 {
    (V_BOUNDS.0 - u[0])
        .max(u[0] - V_BOUNDS.1)
        .max(OMEGA_BOUNDS.0 - u[1])
        .max(u[1] - OMEGA_BOUNDS.1)
        .max(0.0)
}

/// The margins of a realised path: `(distance, obstacle level, map margin)`, smallest at the
/// nodes and along the plant arcs between them; the largest violation at the nodes (path
/// constraints and the commanded controls' bounds) and along the arcs (path constraints).
pub(super) struct PathMargins {
    pub(super) node: (f64, f64, f64),
    pub(super) between: (f64, f64, f64),
    pub(super) max_violation: f64,
    pub(super) max_violation_between: f64,
}

/// The margins of a run's path; the plant arcs, of the delivered controls, are sampled at
/// [`ARC_SAMPLES`] points each.
pub(super) fn path_margins(h: &History) -> PathMargins {
    let map = map_of(&h.scenario);
    let mut node = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut max_violation: f64 = 0.0;
    let mut p = vec![[0.0; 2]; h.robots()];
    for poses in &h.states {
        for (q, x) in p.iter_mut().zip(poses) {
            *q = [x[0], x[1]];
        }
        let (d, l, m) = margins(&p, map);
        node = (node.0.min(d), node.1.min(l), node.2.min(m));
        max_violation = max_violation.max(violation(&p, map));
    }
    for u in h.controls.iter().flatten() {
        max_violation = max_violation.max(input_violation(u));
    }

    let mut between = node;
    let mut max_violation_between = max_violation_of_states(h, map);
    for (poses, u) in h.states.iter().zip(&h.controls) {
        let mut arcs: Vec<_> = poses
            .iter()
            .zip(u)
            .map(|(x, u)| arc(x, &h.disturbance.deliver(u), DT, ARC_SAMPLES))
            .collect();
        for _ in 0..=ARC_SAMPLES {
            for (q, a) in p.iter_mut().zip(&mut arcs) {
                if let Some(x) = a.next() {
                    *q = [x[0], x[1]];
                }
            }
            let (d, l, m) = margins(&p, map);
            between = (between.0.min(d), between.1.min(l), between.2.min(m));
            max_violation_between = max_violation_between.max(violation(&p, map));
        }
    }

    PathMargins {
        node,
        between,
        max_violation,
        max_violation_between,
    }
}

/// The largest path-constraint violation at the nodes.
fn max_violation_of_states(h: &History, map: Map) -> f64 {
    let p = |poses: &Vec<crate::sim::Pose>| poses.iter().map(|x| [x[0], x[1]]).collect::<Vec<_>>();
    h.states
        .iter()
        .map(|poses| violation(&p(poses), map))
        .fold(0.0, f64::max)
}
