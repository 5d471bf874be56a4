//! The performance figures of Table I and the constraint margins, from a closed-loop history
//! (docs/scenario.md "Plant and metrics"), and the JSON summary: the figures of a run here,
//! the path's margins in `paths`, the summary and its table in `report`.

mod noise;
mod paths;
mod report;

pub use noise::NoiseCheck;
pub use report::Summary;

use crate::scenario::DT;
use crate::sim::{ControllerKind, History};
use noise::noise_check;
use paths::{PathMargins, path_margins};
use serde::{Deserialize, Serialize};

/// Per-robot figures of Table I.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotMetrics {
    /// Final pose error `[x_ir - x_i, y_ir - y_i, theta_ir - theta_i]` after the last update.
    pub final_error: [f64; 3],
    /// Control energy `sum_j ||u_ij||^2 DT` (the paper's formula for `gamma_i`).
    pub energy_sq: f64,
    /// `sum_j ||u_ij|| DT`, the unsquared sum the paper's printed centralized values match.
    pub energy: f64,
}

/// Mean, median and largest value of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Largest value.
    pub max: f64,
}

impl Stats {
    /// The statistics of `values`; all NaN if it is empty.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return Self {
                mean: f64::NAN,
                median: f64::NAN,
                max: f64::NAN,
            };
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Self {
            mean: v.iter().sum::<f64>() / n as f64,
            median,
            max: v[n - 1],
        }
    }
}

/// SQP iterations per update.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationStats {
    /// Mean over the updates.
    pub mean: f64,
    /// Largest.
    pub max: usize,
}

/// Everything reported about one controller's run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Table I's figures, robots 1..K.
    pub robots: Vec<RobotMetrics>,
    /// Smallest distance between two robot centres at the nodes `t = j DT`.
    pub min_distance: f64,
    /// Smallest obstacle level `(x - xo)^2 / a^2 + (y - yo)^2 / b^2` at the nodes (>= 1 outside).
    pub min_obstacle_level: f64,
    /// Smallest distance of a robot centre to the nearest map edge at the nodes.
    pub min_map_margin: f64,
    /// Smallest distance between two robots along the plant arcs between the nodes.
    pub min_distance_between_samples: f64,
    /// Smallest obstacle level along the plant arcs.
    pub min_obstacle_level_between_samples: f64,
    /// Smallest map margin along the plant arcs.
    pub min_map_margin_between_samples: f64,
    /// Largest violation of any constraint at the nodes: the distance, obstacle and map
    /// constraints in the units of their `ocp!` rows, and the input bounds of the commanded
    /// controls (0 when all hold).
    pub max_violation: f64,
    /// Largest violation of the distance, obstacle and map constraints along the plant arcs
    /// between the nodes, in the units of their `ocp!` rows (0 when all hold).
    #[serde(default)]
    pub max_violation_between_samples: f64,
    /// Objective of the first update's solution (summed over the robots if distributed).
    pub first_objective: f64,
    /// Solve time per update in ms; for the distributed controller the slowest robot's.
    pub time_ms: Stats,
    /// Solve time per update after the first (the first starts from the straight-line guess;
    /// in RTI mode it is the full solve that initialises the real-time iterations), in ms, as
    /// `time_ms`.
    pub time_ms_after_first: Stats,
    /// Distributed controller only: solve time per update summed over the robots, in ms.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub time_ms_sum: Option<Stats>,
    /// SQP iterations per update (the largest over the robots if distributed).
    pub sqp_iterations: IterationStats,
    /// Solves that returned an error, whose update applied the shifted previous plan.
    pub qp_failures: usize,
    /// Solves that returned without converging (iteration limit or locally infeasible).
    pub unconverged: usize,
    /// Solves that failed for another reason than infeasibility: an error (the shifted previous
    /// plan applied) or the iteration limit (its control applied).
    #[serde(default)]
    pub solver_failures: usize,
    /// Updates in which a solve found its problem (or its QP) infeasible; that solve's robots
    /// applied their previous plan, shifted by one stage (zero controls before any plan).
    #[serde(default)]
    pub infeasible_updates: usize,
    /// The largest slack of a soft constraint in any solution (0 with hard constraints): the
    /// largest violation a controller planned, in the units of the row.
    #[serde(default)]
    pub max_slack: f64,
    /// What the disturbances explain of the realised violations (a disturbed run only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub disturbed: Option<NoiseCheck>,
    /// Number of closed-loop updates.
    pub updates: usize,
}

impl Metrics {
    /// The metrics of a run; the plant arcs are sampled at [`ARC_SAMPLES`](crate::scenario::ARC_SAMPLES) points each.
    pub fn of(h: &History) -> Self {
        let s = &h.scenario;
        let last = h.states.last().unwrap_or(&s.starts);
        let robots = (0..h.robots())
            .map(|i| RobotMetrics {
                final_error: core::array::from_fn(|c| s.refs[i][c] - last[i][c]),
                energy_sq: h
                    .controls
                    .iter()
                    .map(|u| (u[i][0].powi(2) + u[i][1].powi(2)) * DT)
                    .sum(),
                energy: h.controls.iter().map(|u| u[i][0].hypot(u[i][1]) * DT).sum(),
            })
            .collect();

        let PathMargins {
            node,
            between,
            max_violation,
            max_violation_between,
        } = path_margins(h);

        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let distributed = h.controller == ControllerKind::Distributed;
        let iterations = &h.updates;
        Self {
            robots,
            min_distance: node.0,
            min_obstacle_level: node.1,
            min_map_margin: node.2,
            min_distance_between_samples: between.0,
            min_obstacle_level_between_samples: between.1,
            min_map_margin_between_samples: between.2,
            max_violation,
            max_violation_between_samples: max_violation_between,
            first_objective: h.first_objective(),
            time_ms: Stats::of(h.updates.iter().map(|u| ms(u.time))),
            time_ms_after_first: Stats::of(h.updates.iter().skip(1).map(|u| ms(u.time))),
            time_ms_sum: distributed.then(|| Stats::of(h.updates.iter().map(|u| ms(u.time_sum)))),
            sqp_iterations: IterationStats {
                mean: iterations.iter().map(|u| u.iterations as f64).sum::<f64>()
                    / iterations.len().max(1) as f64,
                max: iterations.iter().map(|u| u.iterations).max().unwrap_or(0),
            },
            qp_failures: h.updates.iter().map(|u| u.failures).sum(),
            unconverged: h.updates.iter().map(|u| u.unconverged).sum(),
            solver_failures: (h.updates.iter())
                .map(|u| (u.failures + u.unconverged).saturating_sub(u.infeasible))
                .sum(),
            infeasible_updates: h.updates.iter().filter(|u| u.infeasible > 0).count(),
            max_slack: h.updates.iter().map(|u| u.max_slack).fold(0.0, f64::max),
            disturbed: (!h.disturbance.is_none()).then(|| noise_check(h)),
            updates: h.len(),
        }
    }
}

impl Metrics {
    /// The largest final position error over the robots, `max_i |(x_e, y_e)|` in m.
    pub fn max_position_error(&self) -> f64 {
        self.robots
            .iter()
            .map(|r| r.final_error[0].hypot(r.final_error[1]))
            .fold(0.0, f64::max)
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{K, REFS, Scenario};
    use crate::sim::{Guess, Input, Mode, Pose, UpdateRecord, plant};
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
}
