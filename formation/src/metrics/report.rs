//! `summary.json` and the printed table: Table I beside the paper's figures, the margins,
//! timings and solver statistics.

use super::run::{Metrics, RobotMetrics};
use crate::config::{ControllerKind, Disturbance};
use crate::net::MessageStats;
use crate::scenario::{self, K, PaperTable, RC, Scenario};
use crate::sim::History;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The content of `summary.json`: `{"centralized": C, "distributed": C}`, each present when
/// that controller ran, plus the solve mode, the first guess and the scenario.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The scenario of the runs (the paper's, or a member of [`Scenario::family`]).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub scenario: Option<Scenario>,
    /// The centralized controller's metrics.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub centralized: Option<Metrics>,
    /// The distributed controller's metrics.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub distributed: Option<Metrics>,
    /// `"sqp"` or `"rti"`.
    pub mode: String,
    /// The first update's state guess: `"line"` (docs/scenario.md) or `"heading"`.
    pub guess: String,
    /// The QP Hessian of full SQP: `"gauss-newton"` or `"exact"`.
    #[serde(default)]
    pub hessian: String,
    /// The measurement noise and actuator mismatch of the runs.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// Whether the distance and obstacle constraints were soft.
    #[serde(default)]
    pub soft: bool,
    /// Whether the distance and obstacle constraints held between the samples too (`--safe`).
    #[serde(default)]
    pub safe: bool,
    /// Message statistics of a distributed run over zenoh.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub messages: Option<MessageStats>,
}

/// `", exact Hessian"` when the run used it (the default, Gauss-Newton, goes unsaid).
fn hessian_note(hessian: &str) -> String {
    if hessian == "exact" {
        ", exact Hessian".to_string()
    } else {
        String::new()
    }
}

/// One row of Table I: label, our figure of a robot, the paper's figures.
type Row = (&'static str, fn(&RobotMetrics) -> f64, [f64; K]);

impl Summary {
    /// The summary of the given runs (at most one per controller; a later one replaces an
    /// earlier one of the same controller).
    pub fn of<'a>(histories: impl IntoIterator<Item = &'a History>) -> Self {
        let mut s = Self::default();
        for h in histories {
            s.mode = h.mode.name().to_string();
            s.guess = h.guess.name().to_string();
            s.hessian = h.hessian.name().to_string();
            s.scenario = Some(h.scenario.clone());
            s.disturbance = h.disturbance;
            s.soft = h.soft;
            s.safe = h.safe;
            let m = Some(Metrics::of(h));
            match h.controller {
                ControllerKind::Centralized => s.centralized = m,
                ControllerKind::Distributed => s.distributed = m,
            }
        }
        s
    }

    /// Pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers and strings cannot fail; a NaN becomes `null`.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Whether the runs are of the paper's scenario, so that Table I compares with the paper.
    pub fn is_paper(&self) -> bool {
        self.scenario
            .as_ref()
            .is_none_or(|s| *s == Scenario::paper())
    }

    /// Table I with our figures beside the paper's (for another scenario than the paper's, ours
    /// only), then the constraint margins, timings and solver statistics.
    pub fn table(&self) -> String {
        let runs: Vec<(&str, &Metrics, &PaperTable)> = [
            (
                "Centralized NMPC",
                self.centralized.as_ref(),
                &scenario::PAPER_CENTRALIZED,
            ),
            (
                "Distributed NMPC",
                self.distributed.as_ref(),
                &scenario::PAPER_DISTRIBUTED,
            ),
        ]
        .into_iter()
        .filter_map(|(n, m, p)| m.map(|m| (n, m, p)))
        .collect();
        let mut t = String::new();
        self.write_heading(&mut t);
        for (name, m, table) in &runs {
            let _ = writeln!(t, "\n{name} ({} updates)", m.updates);
            self.write_table_i(&mut t, m, table);
            self.write_margins_and_solves(&mut t, m, table);
        }
        if let Some(n) = &self.messages {
            let _ = writeln!(
                t,
                "\nmessages over zenoh: sent {}, received {}, dropped {}, rejected {}, late {}, \
                 restarts {}; latency mean {:.3} ms, max {:.3} ms",
                n.sent,
                n.received,
                n.dropped,
                n.rejected,
                n.late,
                n.restarts,
                n.latency_mean_ms,
                n.latency_max_ms
            );
        }
        t
    }

    /// The table's first lines: what ran, and how it was disturbed, softened or made safe.
    fn write_heading(&self, t: &mut String) {
        if self.is_paper() {
            let _ = writeln!(
                t,
                "Table I: formation stabilisation performance, ours (paper); mode {}, first guess {}{}",
                self.mode,
                self.guess,
                hessian_note(&self.hessian)
            );
        } else {
            let k = self.scenario.as_ref().map_or(0, Scenario::robots);
            let _ = writeln!(
                t,
                "Formation stabilisation performance, {k} robots (scenario family, no paper \
                 figures); mode {}, first guess {}{}",
                self.mode,
                self.guess,
                hessian_note(&self.hessian)
            );
        }
        let d = &self.disturbance;
        if !d.is_none() {
            let _ = writeln!(
                t,
                "disturbances: measurement noise sigma {} (m, rad; seed {}), wheels deliver {} of \
                 the commanded speeds",
                d.noise, d.seed, d.mismatch
            );
        }
        if self.soft {
            let _ = writeln!(
                t,
                "soft distance and obstacle constraints (exact l1 penalty 1000, quadratic 100)"
            );
        }
        if self.safe {
            let _ = writeln!(
                t,
                "safe: distance and obstacle constraints held between the samples too \
                 (between(4), margins for the path between the points)"
            );
        }
    }

    /// One controller's rows of Table I, ours beside the paper's for the paper's scenario.
    fn write_table_i(&self, t: &mut String, m: &Metrics, table: &PaperTable) {
        let paper = self.is_paper();
        let width = if paper { 18 } else { 9 };
        let _ = write!(t, "  {:<22}", "");
        for i in 1..=m.robots.len() {
            let _ = write!(t, "{:>width$}", format!("R{i}"));
        }
        let _ = writeln!(t);
        let rows: [Row; 5] = [
            (
                "x_e [m]",
                |r| r.final_error[0],
                table.final_error.map(|e| e[0]),
            ),
            (
                "y_e [m]",
                |r| r.final_error[1],
                table.final_error.map(|e| e[1]),
            ),
            (
                "theta_e [rad]",
                |r| r.final_error[2],
                table.final_error.map(|e| e[2]),
            ),
            ("gamma sum|u|^2 dt", |r| r.energy_sq, table.gamma),
            ("sum |u| dt", |r| r.energy, table.gamma),
        ];
        for (label, ours, theirs) in &rows {
            let _ = write!(t, "  {label:<22}");
            for (i, r) in m.robots.iter().enumerate() {
                let o = ours(r);
                let cell = match theirs.get(i) {
                    Some(p) if paper => format!("{o:.3} ({p})"),
                    _ => format!("{o:.3}"),
                };
                let _ = write!(t, "{cell:>width$}");
            }
            let _ = writeln!(t);
        }
    }

    /// One controller's margins, timings and solver statistics.
    fn write_margins_and_solves(&self, t: &mut String, m: &Metrics, table: &PaperTable) {
        let _ = writeln!(
            t,
            "  min distance {:.4} m (nodes) / {:.4} m (between samples), limit {:.2} m",
            m.min_distance,
            m.min_distance_between_samples,
            2.0 * RC
        );
        let _ = writeln!(
            t,
            "  min obstacle level {:.4} (nodes) / {:.4} (between samples), limit 1",
            m.min_obstacle_level, m.min_obstacle_level_between_samples
        );
        let _ = writeln!(
            t,
            "  min map margin {:.4} m (nodes) / {:.4} m (between samples)",
            m.min_map_margin, m.min_map_margin_between_samples
        );
        let _ = writeln!(
            t,
            "  time per update [ms]: mean {:.3}, median {:.3}, max {:.3}{}{}",
            m.time_ms.mean,
            m.time_ms.median,
            m.time_ms.max,
            if m.time_ms_sum.is_some() {
                " (slowest robot)"
            } else {
                ""
            },
            if self.is_paper() {
                format!(" (paper: mean {:.1})", table.time_per_update * 1e3)
            } else {
                String::new()
            }
        );
        let a = &m.time_ms_after_first;
        let _ = writeln!(
            t,
            "  after the first update [ms]: mean {:.3}, median {:.3}, max {:.3}",
            a.mean, a.median, a.max
        );
        if let Some(s) = &m.time_ms_sum {
            let _ = writeln!(
                t,
                "  time per update, summed over robots [ms]: mean {:.3}, median {:.3}, max {:.3}",
                s.mean, s.median, s.max
            );
        }
        let _ = writeln!(
            t,
            "  SQP iterations per update: mean {:.2}, max {}; first objective {:.4}",
            m.sqp_iterations.mean, m.sqp_iterations.max, m.first_objective
        );
        let _ = writeln!(
            t,
            "  QP failures {}, unconverged solves {}; solver failures {}, infeasible updates {}",
            m.qp_failures, m.unconverged, m.solver_failures, m.infeasible_updates
        );
        let _ = writeln!(
            t,
            "  largest constraint violation {:.2e} (nodes) / {:.2e} (between samples)",
            m.max_violation, m.max_violation_between_samples
        );
        if self.soft {
            let _ = writeln!(
                t,
                "  largest slack of a soft constraint in a solution {:.2e}",
                m.max_slack
            );
        }
        if let Some(c) = &m.disturbed {
            let _ = writeln!(
                t,
                "  measured poses: min distance {:.4} m, min obstacle level {:.4}; deepest \
                 realised violation {:.4} m (distance) / {:.4} m (obstacle), largest surprise \
                 {:.4} m, unexplained {:.2e} m",
                c.measured_min_distance,
                c.measured_min_obstacle_level,
                c.distance_depth,
                c.obstacle_depth,
                c.max_surprise,
                c.unexplained
            );
        }
    }
}
