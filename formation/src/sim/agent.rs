//! One NMPC solver and the plan it falls back on, shared by both controllers.

use super::{Mode, UpdateRecord};
use crate::scenario::N;
use ocp_runtime::qp::QpError;
use ocp_runtime::{Error, Problem, SolveReport, SolveStatus, Solver};
use std::time::{Duration, Instant};

/// What one solve of one agent gave.
pub(crate) struct AgentStep<const NU: usize> {
    pub(crate) u: [f64; NU],
    pub(crate) time: Duration,
    pub(crate) report: Result<SolveReport, Error>,
}

/// One NMPC solver with the last plan it produced, which is what it falls back on when a solve
/// fails or finds its problem infeasible.
pub(super) struct Agent<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
> {
    pub(super) solver: Solver<P, NX, NU, NP, NC, NT>,
    pub(super) started: bool,
    pub(super) plan_x: Vec<[f64; NX]>,
    pub(super) plan_u: Vec<[f64; NU]>,
    /// Whether a first solve that finds its problem infeasible from the guess is tried again
    /// from rest (every state `x_0`, controls zero): the safe problems' standstill is feasible
    /// wherever the start is, and their rows between the samples can make the linearisation
    /// at a guess that crosses the robots' paths infeasible.
    pub(super) retry_at_rest: bool,
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Agent<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    pub(super) fn new(solver: Solver<P, NX, NU, NP, NC, NT>) -> Self {
        Self {
            solver,
            started: false,
            plan_x: vec![[0.0; NX]; N + 1],
            plan_u: vec![[0.0; NU]; N],
            retry_at_rest: false,
        }
    }

    /// One update from the measured state `x0`; `guess(k)` is the state guess of stage `k`
    /// for the first update. Params must be set before. `started` is when the caller began
    /// this agent's update (setting params), counted in the step's time.
    pub(super) fn step(
        &mut self,
        mode: Mode,
        x0: &[f64; NX],
        guess: impl Fn(usize) -> [f64; NX],
        started: Instant,
    ) -> AgentStep<NU> {
        let report = if !self.started {
            self.started = true;
            let r = self.cold_start(x0, &guess);
            if self.retry_at_rest && is_infeasible(&r) {
                self.cold_start(x0, |_| *x0)
            } else {
                r
            }
        } else {
            self.solver.shift();
            match mode {
                Mode::Sqp => self
                    .solver
                    .set_initial_state(x0)
                    .and_then(|()| self.solver.solve()),
                Mode::Rti => {
                    self.solver.rti_prepare();
                    self.solver.rti_feedback(x0)
                }
            }
        };
        let time = started.elapsed();
        let report = report.and_then(|r| {
            if r.status == SolveStatus::Infeasible || self.take_plan() {
                Ok(r)
            } else {
                Err(Error::ModelNonFinite {
                    what: "returned solution",
                    stage: 0,
                })
            }
        });
        if !matches!(&report, Ok(r) if r.status != SolveStatus::Infeasible) {
            // A failed solve, or an infeasible one whose iterate is not a plan to follow.
            self.fall_back(x0);
        }
        AgentStep {
            u: self.plan_u[0],
            time,
            report,
        }
    }

    fn cold_start(
        &mut self,
        x0: &[f64; NX],
        guess: impl Fn(usize) -> [f64; NX],
    ) -> Result<SolveReport, Error> {
        self.solver.set_initial_state(x0)?;
        for k in 0..=N {
            self.plan_x[k] = guess(k);
            self.solver.set_state_guess(k, &self.plan_x[k])?;
        }
        for k in 0..N {
            self.solver.set_control_guess(k, &[0.0; NU])?;
        }
        self.solver.solve()
    }

    /// Copies the solver's solution into the plan; false if it holds a non-finite value (the
    /// solver promises never to return one, but the plan is what gets applied).
    fn take_plan(&mut self) -> bool {
        let finite = (0..N).all(|k| self.solver.control(k).iter().all(|v| v.is_finite()))
            && (0..=N).all(|k| self.solver.state(k).iter().all(|v| v.is_finite()));
        if finite {
            for k in 0..=N {
                self.plan_x[k].copy_from_slice(self.solver.state(k));
            }
            for k in 0..N {
                self.plan_u[k].copy_from_slice(self.solver.control(k));
            }
        }
        finite
    }

    /// After a failed solve: the previous plan shifted by one stage (the last stage repeated)
    /// becomes both the control to apply and the solver's next guess.
    pub(super) fn fall_back(&mut self, x0: &[f64; NX]) {
        self.plan_x.copy_within(1..=N, 0);
        self.plan_u.copy_within(1..N, 0);
        self.plan_x[0] = *x0;
        // Reseeding can fail only on non-finite values, which the plan never holds.
        for k in 0..=N {
            let _ = self.solver.set_state_guess(k, &self.plan_x[k]);
        }
        for k in 0..N {
            let _ = self.solver.set_control_guess(k, &self.plan_u[k]);
        }
        let _ = self.solver.set_initial_state(x0);
        // The next update's `shift` moves this guess on by the one stage that passes.
    }
}

/// Whether a solve found its problem infeasible: the SQP's status, or an infeasible QP.
pub(crate) fn is_infeasible(report: &Result<SolveReport, Error>) -> bool {
    match report {
        Ok(r) => r.status == SolveStatus::Infeasible,
        Err(Error::Qp { source, .. }) => matches!(source, QpError::Infeasible),
        Err(_) => false,
    }
}

/// Adds one solve to the update's record.
pub(crate) fn note<const NU: usize>(
    rec: &mut UpdateRecord,
    step: &AgentStep<NU>,
    objective_of: impl FnOnce() -> f64,
) {
    rec.time = rec.time.max(step.time);
    rec.time_sum += step.time;
    if is_infeasible(&step.report) {
        rec.infeasible += 1;
    }
    match &step.report {
        Ok(r) => {
            rec.iterations = rec.iterations.max(r.iterations);
            rec.iterations_sum += r.iterations;
            rec.kkt = rec.kkt.max(r.kkt.max());
            rec.max_slack = rec.max_slack.max(r.max_slack);
            rec.objective += r.objective;
            if matches!(
                r.status,
                SolveStatus::IterationLimit | SolveStatus::Infeasible
            ) {
                rec.unconverged += 1;
                rec.errors
                    .push(format!("{:?} after {} iterations", r.status, r.iterations));
            }
        }
        Err(e) => {
            rec.failures += 1;
            rec.objective += objective_of();
            rec.errors.push(e.to_string());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::Robot;
    use crate::sim::{Guess, sqp_options};
    use ocp_runtime::SqpOptions;

    /// An agent whose every solver call fails (invalid options), to exercise the fallback.
    fn failing_agent() -> Agent<Robot, 3, 2, 7, { Robot::NC }, { Robot::NT }> {
        Agent::new(Robot::solver_with(SqpOptions {
            max_iter: 0,
            ..sqp_options()
        }))
    }

    #[test]
    fn a_failed_solve_applies_the_shifted_previous_plan() {
        let mut a = failing_agent();
        for k in 0..N {
            a.plan_u[k] = [0.01 * k as f64, -0.02 * k as f64];
        }
        let x0 = [1.0, 2.0, 0.0];
        a.started = true;
        for mode in [Mode::Sqp, Mode::Rti] {
            let before = a.plan_u.clone();
            let step = a.step(mode, &x0, |_| x0, Instant::now());
            assert!(matches!(step.report, Err(Error::InvalidOption { .. })));
            assert_eq!(
                step.u, before[1],
                "{mode}: the plan's next control is applied"
            );
            assert_eq!(a.plan_u[N - 2], before[N - 1]);
            assert_eq!(a.plan_u[N - 1], before[N - 1], "the last stage is repeated");
            assert_eq!(a.plan_x[0], x0);
        }
    }

    #[test]
    fn an_infeasible_solve_applies_the_previous_plan_and_is_counted() {
        // Measured at the centre of the first ellipse: 0.5 m deep, and the robot covers at most
        // 0.18 m per interval, so no plan leaves the obstacle by stage 1.
        let mut a = Agent::new(Robot::solver_with(sqp_options()));
        let p = [6.5, 4.0, 0.0, 1.0, 7.0, 1.0, 7.5];
        for k in 0..=N {
            a.solver.set_stage_params(k, &p).unwrap();
        }
        let x0 = [3.0, 1.5, 0.0];
        let step = a.step(Mode::Sqp, &x0, |_| x0, Instant::now());
        assert!(
            is_infeasible(&step.report),
            "{:?}",
            step.report.map(|r| r.status)
        );
        assert_eq!(step.u, [0.0, 0.0], "no plan yet: zero controls");
        assert!(a.plan_u.iter().all(|u| *u == [0.0, 0.0]));
        let mut rec = UpdateRecord::default();
        note(&mut rec, &step, || 0.0);
        assert_eq!(rec.infeasible, 1);
    }

    #[test]
    fn a_failed_first_solve_applies_zero_and_is_counted() {
        let mut a = failing_agent();
        let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
        let step = a.step(
            Mode::Sqp,
            &x0,
            |k| Guess::Line.pose(&x0, &xr, k),
            Instant::now(),
        );
        assert_eq!(step.u, [0.0, 0.0]);
        let mut rec = UpdateRecord::default();
        note(&mut rec, &step, || 0.0);
        assert_eq!((rec.failures, rec.unconverged, rec.errors.len()), (1, 0, 1));
        assert!(rec.errors[0].contains("max_iter"), "{}", rec.errors[0]);
    }
}
