//! The distributed controller: one solver per robot, Jacobi updates from the shared poses and
//! last applied controls.

use super::agent::{Agent, AgentStep, note};
use super::{Controller, Guess, Input, Mode, Pose, UpdateRecord, check_poses, predict};
use crate::scenario::{N, Scenario};
use ocp_runtime::{Error, Problem, Solver};
use std::time::Instant;

/// One robot's controller in the distributed scheme, as the in-process loop and a robot process
/// both run it.
pub(crate) trait RobotController {
    /// One update from the robot's measured pose; `neighbour(k, j)` is robot `j`'s predicted
    /// position at stage `k` (asked for every `j` but the robot's own index).
    fn step(&mut self, pose: &Pose, neighbour: &dyn Fn(usize, usize) -> [f64; 2]) -> RobotStep;

    /// The plan of the last update (or the fallback that replaced it): states at stages
    /// `0..=N`, controls at `0..N`.
    fn plan(&self) -> (&[Pose], &[Input]);
}

/// What one robot's update gave: the solve and the objective of the solver's iterate.
pub(crate) struct RobotStep {
    /// The control to apply, the time and the solver's report.
    pub(crate) step: AgentStep<2>,
    /// The objective of the solver's current iterate.
    pub(crate) objective: f64,
}

/// Robot `index` of a fleet: its solver ([`Robot`](crate::problems::Robot) and the larger
/// ones: own reference in params `0..3`, the `K - 1` others' predicted positions after it, in
/// robot order) and its reference.
pub(crate) struct OneRobot<P, const NP: usize, const NC: usize, const NT: usize> {
    index: usize,
    robots: usize,
    mode: Mode,
    guess: Guess,
    reference: Pose,
    agent: Agent<P, 3, 2, NP, NC, NT>,
}

impl<P, const NP: usize, const NC: usize, const NT: usize> OneRobot<P, NP, NC, NT>
where
    P: Problem<3, 2, NP, NC, NT>,
{
    /// Robot `index` of `scenario` with `solver`, whose problem must have params for `K - 1`
    /// neighbours.
    pub(crate) fn new(
        solver: Solver<P, 3, 2, NP, NC, NT>,
        scenario: &Scenario,
        index: usize,
        mode: Mode,
        guess: Guess,
    ) -> Result<Self, Error> {
        let k = scenario.robots();
        if NP != 3 + 2 * k.saturating_sub(1) {
            return Err(Error::WrongLength {
                what: "scenario robots",
                expected: NP.saturating_sub(1) / 2,
                found: k,
            });
        }
        let reference = *scenario.refs.get(index).ok_or(Error::WrongLength {
            what: "robot index",
            expected: k,
            found: index,
        })?;
        Ok(Self {
            index,
            robots: k,
            mode,
            guess,
            reference,
            agent: Agent::new(solver),
        })
    }
}

impl<P, const NP: usize, const NC: usize, const NT: usize> RobotController
    for OneRobot<P, NP, NC, NT>
where
    P: Problem<3, 2, NP, NC, NT>,
{
    fn step(&mut self, pose: &Pose, neighbour: &dyn Fn(usize, usize) -> [f64; 2]) -> RobotStep {
        let start = Instant::now();
        let agent = &mut self.agent;
        let mut p = [0.0; NP];
        p[..3].copy_from_slice(&self.reference);
        let mut params_ok = Ok(());
        for k in 0..=N {
            let mut slot = 3;
            for j in (0..self.robots).filter(|&j| j != self.index) {
                p[slot..slot + 2].copy_from_slice(&neighbour(k, j));
                slot += 2;
            }
            params_ok = params_ok.and(agent.solver.set_stage_params(k, &p));
        }
        let step = match params_ok {
            Ok(()) => {
                let (g, r) = (self.guess, &self.reference);
                agent.step(self.mode, pose, |k| g.pose(pose, r, k), start)
            }
            Err(e) => {
                agent.fall_back(pose);
                AgentStep {
                    u: agent.plan_u[0],
                    time: start.elapsed(),
                    report: Err(e),
                }
            }
        };
        let objective = agent.solver.objective();
        RobotStep { step, objective }
    }

    fn plan(&self) -> (&[Pose], &[Input]) {
        (&self.agent.plan_x, &self.agent.plan_u)
    }
}

/// The distributed controller: one [`OneRobot`] per robot, Jacobi updates from shared poses and
/// last applied controls.
pub(super) struct Distributed {
    robots: Vec<Box<dyn RobotController>>,
    /// The controls applied at the previous update (zero before the first).
    last: Vec<Input>,
    /// Predicted positions of every robot, stage `0..=N`, from the shared information.
    predicted: Vec<Vec<[f64; 2]>>,
}

impl Distributed {
    /// A controller of the given robots, robot `i` at index `i`.
    pub(super) fn new(robots: Vec<Box<dyn RobotController>>) -> Self {
        let k = robots.len();
        Self {
            robots,
            last: vec![[0.0; 2]; k],
            predicted: vec![vec![[0.0; 2]; k]; N + 1],
        }
    }
}

impl Controller for Distributed {
    fn robots(&self) -> usize {
        self.robots.len()
    }

    /// One Jacobi update: every robot solves from the same shared poses and last controls, then
    /// all controls are returned together.
    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error> {
        let robots = self.robots.len();
        check_poses(poses, robots)?;
        for (k, pred) in self.predicted.iter_mut().enumerate() {
            for j in 0..robots {
                pred[j] = predict(&poses[j], &self.last[j], k);
            }
        }
        let mut rec = UpdateRecord::default();
        let mut u = vec![[0.0; 2]; robots];
        let predicted = &self.predicted;
        for (i, robot) in self.robots.iter_mut().enumerate() {
            let r = robot.step(&poses[i], &|k, j| predicted[k][j]);
            note(&mut rec, &r.step, || r.objective);
            u[i] = r.step.u;
        }
        self.last.copy_from_slice(&u);
        Ok((u, rec))
    }
}
