//! The figures of one run: Table I's per robot, the constraint margins, timings and solver
//! statistics.

use super::noise::{NoiseCheck, noise_check};
use super::paths::{PathMargins, path_margins};
use crate::config::ControllerKind;
use crate::scenario::DT;
use crate::sim::History;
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
