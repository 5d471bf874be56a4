//! What the disturbances explain of a run's realised constraint violations.
//!
//! A controller keeps its constraints on its predicted path, which starts from the pose it
//! measured; the robot then moves from its true pose with the speeds its wheels deliver. At
//! the next node it stands at some distance from where its controller expected it: its
//! *surprise*, `|p_i(j+1) - plant(m_i(j), u_i(j))|` with `m` the measured pose and `u` the
//! commanded control (the exact plant without mismatch, i.e. the controller's model up to its
//! RK4 error). The distance to a constraint's boundary changes by at most the distance moved,
//! so a robot whose predicted stage 1 met the constraint violates it at the node by at most its
//! surprise: an obstacle by at most `s_i`, the distance limit by at most `s_i + s_k`. For the
//! distributed scheme a robot keeps its distance from the others' *predicted* positions (from
//! their measured poses and last commanded controls, [`predict`]), so the pair's allowance is
//! `min(s_i + n_k, s_k + n_i)` with `n_k` the distance of robot `k` from that prediction.
//! Whatever a realised violation exceeds its allowance by is not explained by the
//! disturbances (nor, for the distributed scheme, by its predictions): the controller chose it
//! (a soft constraint's slack) or applied a fallback plan.

use crate::config::ControllerKind;
use crate::scenario::{DT, Ellipse, OBSTACLES, RC};
use crate::sim::{History, plant, predict};
use serde::{Deserialize, Serialize};

/// What the disturbances explain of a run's realised violations at the nodes, and what the
/// controllers saw (present in the metrics of a disturbed run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseCheck {
    /// Smallest distance between two robots in the measured poses fed to the controllers, m.
    pub measured_min_distance: f64,
    /// Smallest obstacle level of the measured poses.
    pub measured_min_obstacle_level: f64,
    /// Largest surprise of a robot at a node, m: its distance from where its controller expected
    /// it.
    pub max_surprise: f64,
    /// Deepest realised violation of the distance limit at a node, `2 Rc - d` in m (0: none).
    pub distance_depth: f64,
    /// Deepest realised violation of an obstacle at a node: the robot's distance inside the
    /// ellipse, m (0: none).
    pub obstacle_depth: f64,
    /// The largest amount by which a realised violation at a node exceeds what the surprises of
    /// the robots involved explain, m (0: every violation is explained).
    pub unexplained: f64,
}

/// How far `(x, y)` lies inside the ellipse `o`: its distance to the boundary, 0 outside.
pub(super) fn depth_inside(o: &Ellipse, x: f64, y: f64) -> f64 {
    if o.level(x, y) >= 1.0 {
        return 0.0;
    }
    let d2 = |t: f64| (o.x + o.a * t.cos() - x).powi(2) + (o.y + o.b * t.sin() - y).powi(2);
    // The nearest of 720 boundary points, then golden-section search in its neighbourhood.
    let step = std::f64::consts::TAU / 720.0;
    let best = (0..720)
        .map(|q| q as f64 * step)
        .min_by(|s, t| d2(*s).total_cmp(&d2(*t)))
        .unwrap_or(0.0);
    let (mut lo, mut hi) = (best - step, best + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (s, t) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if d2(s) < d2(t) {
            hi = t;
        } else {
            lo = s;
        }
    }
    d2(0.5 * (lo + hi)).min(d2(best)).sqrt()
}

/// The check of a run (of any run: for an undisturbed one the surprises are the controller's
/// model error and, if distributed, its predictions' error).
pub(super) fn noise_check(h: &History) -> NoiseCheck {
    let k = h.robots();
    let distributed = h.controller == ControllerKind::Distributed;
    let mut c = NoiseCheck {
        measured_min_distance: f64::INFINITY,
        measured_min_obstacle_level: f64::INFINITY,
        max_surprise: 0.0,
        distance_depth: 0.0,
        obstacle_depth: 0.0,
        unexplained: 0.0,
    };
    for m in &h.measured {
        for (i, a) in m.iter().enumerate() {
            for b in &m[i + 1..] {
                c.measured_min_distance = c
                    .measured_min_distance
                    .min((a[0] - b[0]).hypot(a[1] - b[1]));
            }
            for o in &OBSTACLES {
                c.measured_min_obstacle_level =
                    c.measured_min_obstacle_level.min(o.level(a[0], a[1]));
            }
        }
    }
    let zero = vec![[0.0; 2]; k];
    for (j, (m, u)) in h.measured.iter().zip(&h.controls).enumerate() {
        let Some(p) = h.states.get(j + 1) else { break };
        let last = if j == 0 { &zero } else { &h.controls[j - 1] };
        let dist = |a: [f64; 2], b: &[f64; 3]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let surprise: Vec<f64> = (0..k)
            .map(|i| {
                let e = plant(&m[i], &u[i], DT);
                dist([e[0], e[1]], &p[i])
            })
            .collect();
        let seen: Vec<f64> = (0..k)
            .map(|i| dist(predict(&m[i], &last[i], 1), &p[i]))
            .collect();
        for i in 0..k {
            c.max_surprise = c.max_surprise.max(surprise[i]);
            for o in &OBSTACLES {
                let depth = depth_inside(o, p[i][0], p[i][1]);
                c.obstacle_depth = c.obstacle_depth.max(depth);
                c.unexplained = c.unexplained.max(depth - surprise[i]);
            }
            for l in i + 1..k {
                let depth = 2.0 * RC - (p[i][0] - p[l][0]).hypot(p[i][1] - p[l][1]);
                let allowed = if distributed {
                    (surprise[i] + seen[l]).min(surprise[l] + seen[i])
                } else {
                    surprise[i] + surprise[l]
                };
                c.distance_depth = c.distance_depth.max(depth);
                c.unexplained = c.unexplained.max(depth - allowed);
            }
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_inside_an_ellipse_is_the_distance_to_its_boundary() {
        let o = OBSTACLES[0];
        assert_eq!(depth_inside(&o, 0.0, 0.0), 0.0, "outside");
        // Below the top vertex and left of the right one: the nearest boundary points.
        assert!((depth_inside(&o, o.x, o.y + 0.45) - 0.05).abs() < 1e-9);
        assert!((depth_inside(&o, o.x + 1.4, o.y) - 0.1).abs() < 1e-9);
        // The centre: the minor semi-axis.
        assert!((depth_inside(&o, o.x, o.y) - o.b).abs() < 1e-9);
        // A generic point: against a fine sampling of the boundary.
        let (x, y) = (o.x + 0.9, o.y + 0.2);
        let fine = (0..200_000)
            .map(|q| q as f64 * std::f64::consts::TAU / 200_000.0)
            .map(|t| (o.x + o.a * t.cos() - x).hypot(o.y + o.b * t.sin() - y))
            .fold(f64::INFINITY, f64::min);
        assert!((depth_inside(&o, x, y) - fine).abs() < 1e-8);
    }
}
