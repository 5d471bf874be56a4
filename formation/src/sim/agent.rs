//! One NMPC solver and the plan it falls back on, shared by both controllers. The solver is
//! held through [`Mpc`], so one agent serves every problem.

use super::history::UpdateRecord;
use crate::config::Mode;
use ocp_runtime::qp::QpError;
use ocp_runtime::{Error, Mpc, SolveReport, SolveStatus};
use std::time::{Duration, Instant};

/// What one solve of one agent gave (the control to apply is the plan's first,
/// [`Agent::plan_control`]`(0)`).
pub(crate) struct AgentStep {
    pub(crate) time: Duration,
    pub(crate) report: Result<SolveReport, Error>,
}

/// One NMPC solver with the last plan it produced, which is what it falls back on when a solve
/// fails or finds its problem infeasible.
pub(super) struct Agent {
    pub(super) solver: Box<dyn Mpc>,
    pub(super) started: bool,
    /// The horizon `N` and the solver's `NX`, `NU`.
    n: usize,
    nx: usize,
    nu: usize,
    /// The plan: states of stages `0..=N`, `nx` each.
    plan_x: Vec<f64>,
    /// The plan: controls of stages `0..N`, `nu` each.
    plan_u: Vec<f64>,
    /// Whether a first solve that finds its problem infeasible from the guess is tried again
    /// from rest (every state `x_0`, controls zero): the safe problems' standstill is feasible
    /// wherever the start is, and their rows between the samples can make the linearisation
    /// at a guess that crosses the robots' paths infeasible.
    pub(super) retry_at_rest: bool,
}

impl Agent {
    pub(super) fn new(solver: Box<dyn Mpc>) -> Self {
        let (nx, nu, n) = (solver.nx(), solver.nu(), solver.horizon());
        Self {
            solver,
            started: false,
            n,
            nx,
            nu,
            plan_x: vec![0.0; (n + 1) * nx],
            plan_u: vec![0.0; n * nu],
            retry_at_rest: false,
        }
    }

    /// The plan's state at stage `k` (`0..=N`).
    pub(super) fn plan_state(&self, k: usize) -> &[f64] {
        &self.plan_x[k * self.nx..(k + 1) * self.nx]
    }

    /// The plan's control at stage `k` (`0..N`).
    pub(super) fn plan_control(&self, k: usize) -> &[f64] {
        &self.plan_u[k * self.nu..(k + 1) * self.nu]
    }

    /// One update from the measured state `x0`; `guess(k, x)` writes the state guess of stage
    /// `k` for the first update into `x`. Params must be set before. `started` is when the
    /// caller began this agent's update (setting params), counted in the step's time.
    pub(super) fn step(
        &mut self,
        mode: Mode,
        x0: &[f64],
        guess: impl Fn(usize, &mut [f64]),
        started: Instant,
    ) -> AgentStep {
        let report = if !self.started {
            self.started = true;
            let r = self.cold_start(x0, &guess);
            if self.retry_at_rest && is_infeasible(&r) {
                self.cold_start(x0, |_, x: &mut [f64]| x.copy_from_slice(x0))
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
        AgentStep { time, report }
    }

    fn cold_start(
        &mut self,
        x0: &[f64],
        guess: impl Fn(usize, &mut [f64]),
    ) -> Result<SolveReport, Error> {
        let (n, nx) = (self.n, self.nx);
        self.solver.set_initial_state(x0)?;
        for k in 0..=n {
            let x = &mut self.plan_x[k * nx..(k + 1) * nx];
            guess(k, x);
            self.solver.set_state_guess(k, x)?;
        }
        let zero = vec![0.0; self.nu];
        for k in 0..n {
            self.solver.set_control_guess(k, &zero)?;
        }
        self.solver.solve()
    }

    /// Copies the solver's solution into the plan; false if it holds a non-finite value (the
    /// solver promises never to return one, but the plan is what gets applied).
    fn take_plan(&mut self) -> bool {
        let (n, s) = (self.n, &self.solver);
        let finite = (0..n).all(|k| s.control(k).iter().all(|v| v.is_finite()))
            && (0..=n).all(|k| s.state(k).iter().all(|v| v.is_finite()));
        if finite {
            for (k, x) in self.plan_x.chunks_exact_mut(self.nx).enumerate() {
                x.copy_from_slice(s.state(k));
            }
            for (k, u) in self.plan_u.chunks_exact_mut(self.nu).enumerate() {
                u.copy_from_slice(s.control(k));
            }
        }
        finite
    }

    /// After a failed solve: the previous plan shifted by one stage (the last stage repeated)
    /// becomes both the control to apply and the solver's next guess.
    pub(super) fn fall_back(&mut self, x0: &[f64]) {
        let (n, nx, nu) = (self.n, self.nx, self.nu);
        self.plan_x.copy_within(nx.., 0);
        self.plan_u.copy_within(nu.., 0);
        // The last stage keeps its values: it is repeated.
        self.plan_x[..nx].copy_from_slice(x0);
        // Reseeding can fail only on non-finite values, which the plan never holds.
        for k in 0..=n {
            let _ = self
                .solver
                .set_state_guess(k, &self.plan_x[k * nx..(k + 1) * nx]);
        }
        for k in 0..n {
            let _ = self
                .solver
                .set_control_guess(k, &self.plan_u[k * nu..(k + 1) * nu]);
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
pub(crate) fn note(rec: &mut UpdateRecord, step: &AgentStep, objective_of: impl FnOnce() -> f64) {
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
    use crate::config::Guess;
    use crate::problems::Robot;
    use crate::scenario::{N, sqp_options};
    use ocp_runtime::SqpOptions;

    /// An agent whose every solver call fails (invalid options), to exercise the fallback.
    fn failing_agent() -> Agent {
        Agent::new(Box::new(Robot::solver_with(SqpOptions {
            max_iter: 0,
            ..sqp_options()
        })))
    }

    fn plan_u(a: &Agent) -> Vec<[f64; 2]> {
        (0..N)
            .map(|k| [a.plan_control(k)[0], a.plan_control(k)[1]])
            .collect()
    }

    #[test]
    fn a_failed_solve_applies_the_shifted_previous_plan() {
        let mut a = failing_agent();
        for k in 0..N {
            a.plan_u[2 * k..2 * k + 2].copy_from_slice(&[0.01 * k as f64, -0.02 * k as f64]);
        }
        let x0 = [1.0, 2.0, 0.0];
        a.started = true;
        for mode in [Mode::Sqp, Mode::Rti] {
            let before = plan_u(&a);
            let step = a.step(mode, &x0, |_, x| x.copy_from_slice(&x0), Instant::now());
            assert!(matches!(step.report, Err(Error::InvalidOption { .. })));
            assert_eq!(
                a.plan_control(0),
                before[1],
                "{mode}: the plan's next control is applied"
            );
            assert_eq!(a.plan_control(N - 2), before[N - 1]);
            assert_eq!(
                a.plan_control(N - 1),
                before[N - 1],
                "the last stage is repeated"
            );
            assert_eq!(a.plan_state(0), x0);
        }
    }

    #[test]
    fn an_infeasible_solve_applies_the_previous_plan_and_is_counted() {
        // Measured at the centre of the first ellipse: 0.5 m deep, and the robot covers at most
        // 0.18 m per interval, so no plan leaves the obstacle by stage 1.
        let mut a = Agent::new(Box::new(Robot::solver_with(sqp_options())));
        let p = [6.5, 4.0, 0.0, 1.0, 7.0, 1.0, 7.5];
        for k in 0..=N {
            a.solver.set_stage_params(k, &p).unwrap();
        }
        let x0 = [3.0, 1.5, 0.0];
        let step = a.step(
            Mode::Sqp,
            &x0,
            |_, x| x.copy_from_slice(&x0),
            Instant::now(),
        );
        assert!(
            is_infeasible(&step.report),
            "{:?}",
            step.report.map(|r| r.status)
        );
        assert_eq!(a.plan_control(0), [0.0, 0.0], "no plan yet: zero controls");
        assert!(plan_u(&a).iter().all(|u| *u == [0.0, 0.0]));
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
            |k, x| x.copy_from_slice(&Guess::Line.pose(&x0, &xr, k)),
            Instant::now(),
        );
        assert_eq!(a.plan_control(0), [0.0, 0.0]);
        let mut rec = UpdateRecord::default();
        note(&mut rec, &step, || 0.0);
        assert_eq!((rec.failures, rec.unconverged, rec.errors.len()), (1, 0, 1));
        assert!(rec.errors[0].contains("max_iter"), "{}", rec.errors[0]);
    }
}
