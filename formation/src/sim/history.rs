//! The recorded closed loop: what each update did, the poses and controls, and the CSV.

use super::plant::{Input, Pose};
use crate::config::{ControllerKind, Disturbance, Guess, Hessian, Mode, RunConfig};
use crate::scenario::{DT, Scenario};
use std::io::{self, Write};
use std::time::Duration;

/// What one update did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpdateRecord {
    /// Wall-clock time of the update; for the distributed controller the slowest robot's.
    pub time: Duration,
    /// Wall-clock time summed over the solves (equal to `time` for the centralized controller).
    pub time_sum: Duration,
    /// SQP iterations; for the distributed controller the largest over the robots.
    pub iterations: usize,
    /// SQP iterations summed over the solves.
    pub iterations_sum: usize,
    /// Solves of this update that returned an error (then the previous plan was applied).
    pub failures: usize,
    /// Solves of this update that returned without converging (iteration limit or locally
    /// infeasible); the iteration limit's control was applied, an infeasible one's replaced by
    /// the previous plan.
    pub unconverged: usize,
    /// Solves of this update that found their problem infeasible: the SQP's elastic step found
    /// the constraints locally inconsistent, or the QP was infeasible (counted among
    /// `unconverged` or `failures` too); the previous plan, shifted, was applied.
    pub infeasible: usize,
    /// Largest KKT residual reported by the solves of this update.
    pub kkt: f64,
    /// Largest slack of a soft constraint in the solutions of this update (0 with hard
    /// constraints): the violation a controller planned.
    pub max_slack: f64,
    /// Objective of the solution (summed over the robots for the distributed controller).
    pub objective: f64,
    /// The solver errors of this update, as text.
    pub errors: Vec<String>,
}

/// The closed-loop record of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// Which controller ran.
    pub controller: ControllerKind,
    /// How the updates after the first were solved.
    pub mode: Mode,
    /// The first update's state guess.
    pub guess: Guess,
    /// The QP Hessian of full SQP.
    pub hessian: Hessian,
    /// The scenario that ran: starts, references, map.
    pub scenario: Scenario,
    /// Poses of robots 1..K at `t = j DT`, `j = 0..=updates`: `states[j][i]`.
    pub states: Vec<Vec<Pose>>,
    /// Controls of robots 1..K commanded for `[j DT, (j + 1) DT)`, `j = 0..updates` (the
    /// plant applies [`Disturbance::deliver`] of them).
    pub controls: Vec<Vec<Input>>,
    /// The poses the controllers saw at `t = j DT`, `j = 0..updates`: `states[j]` as
    /// [`Disturbance::measure`] measured them.
    pub measured: Vec<Vec<Pose>>,
    /// The run's measurement noise and actuator mismatch.
    pub disturbance: Disturbance,
    /// Whether the distance and obstacle constraints were soft.
    pub soft: bool,
    /// Whether the controllers held the distance and obstacle constraints between the samples
    /// too (`--safe`, [`crate::sim::safety`]).
    pub safe: bool,
    /// One record per update.
    pub updates: Vec<UpdateRecord>,
}

impl History {
    /// The empty history of a run of controller `kind` with the settings of `config`, room made
    /// for its updates.
    pub fn new(config: &RunConfig, kind: ControllerKind) -> Self {
        let updates = config.updates;
        Self {
            controller: kind,
            mode: config.mode,
            guess: config.guess,
            hessian: config.hessian,
            states: Vec::with_capacity(updates + 1),
            controls: Vec::with_capacity(updates),
            updates: Vec::with_capacity(updates),
            measured: Vec::with_capacity(updates),
            disturbance: config.disturbance(),
            soft: config.soft,
            safe: config.safe,
            scenario: config.robots.scenario(),
        }
    }

    /// Number of robots `K`.
    pub fn robots(&self) -> usize {
        self.scenario.robots()
    }

    /// Number of updates run.
    pub fn len(&self) -> usize {
        self.controls.len()
    }

    /// Whether no update ran.
    pub fn is_empty(&self) -> bool {
        self.controls.is_empty()
    }

    /// Objective of the first update's solution (summed over robots if distributed).
    pub fn first_objective(&self) -> f64 {
        self.updates.first().map_or(f64::NAN, |u| u.objective)
    }

    /// Writes the history as CSV: `t`, every state, every control, the update's solve time in
    /// ms (slowest and summed), SQP iterations (largest and summed), failures. The last row
    /// (`t` of the final poses) has empty control and solver columns.
    pub fn write_csv(&self, mut w: impl Write) -> io::Result<()> {
        let k = self.robots();
        let mut head = vec!["t".to_string()];
        for i in 1..=k {
            head.extend([format!("x{i}"), format!("y{i}"), format!("theta{i}")]);
        }
        for i in 1..=k {
            head.extend([format!("v{i}"), format!("omega{i}")]);
        }
        head.extend(
            [
                "solve_ms",
                "solve_ms_sum",
                "iterations",
                "iterations_sum",
                "failures",
                "unconverged",
            ]
            .map(String::from),
        );
        writeln!(w, "{}", head.join(","))?;
        for (j, poses) in self.states.iter().enumerate() {
            let mut row = vec![format!("{:.1}", j as f64 * DT)];
            row.extend(poses.iter().flatten().map(|v| format!("{v:.9}")));
            match (self.controls.get(j), self.updates.get(j)) {
                (Some(u), Some(rec)) => {
                    row.extend(u.iter().flatten().map(|v| format!("{v:.9}")));
                    row.push(format!("{:.4}", rec.time.as_secs_f64() * 1e3));
                    row.push(format!("{:.4}", rec.time_sum.as_secs_f64() * 1e3));
                    row.push(rec.iterations.to_string());
                    row.push(rec.iterations_sum.to_string());
                    row.push(rec.failures.to_string());
                    row.push(rec.unconverged.to_string());
                }
                _ => row.extend(std::iter::repeat_n(String::new(), 2 * k + 6)),
            }
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::K;

    #[test]
    fn csv_has_a_header_and_one_row_per_node() {
        let scenario = Scenario::paper();
        let h = History {
            controller: ControllerKind::Centralized,
            mode: Mode::Sqp,
            guess: Guess::Line,
            hessian: Default::default(),
            states: vec![scenario.starts.clone(); 2],
            controls: vec![vec![[0.1, 0.2]; K]],
            updates: vec![UpdateRecord::default()],
            measured: vec![scenario.starts.clone()],
            disturbance: Disturbance::default(),
            soft: false,
            safe: false,
            scenario,
        };
        let mut out = Vec::new();
        h.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let cols = lines[0].split(',').count();
        assert_eq!(cols, 1 + 3 * K + 2 * K + 6);
        assert!(lines.iter().all(|l| l.split(',').count() == cols));
        assert!(lines[0].starts_with("t,x1,y1,theta1,x2"));
    }
}
