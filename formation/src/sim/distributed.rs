//! The distributed controller: one solver per robot, Jacobi updates from the shared poses and
//! last applied controls, or from the plans of the last update.

use super::agent::{Agent, AgentStep, note};
use super::controller::{Controller, check_poses};
use super::history::UpdateRecord;
use super::plant::{Input, Pose, predict};
use super::safety::{Line, separating_line};
use crate::config::{Guess, Mode, Share};
use crate::scenario::{N, Scenario};
use ocp_runtime::{Error, Mpc};
use std::time::Instant;

/// What one robot's update gave: the control, the solve, and the objective of the solver's
/// iterate.
pub(crate) struct RobotStep {
    /// The control to apply (the plan's first).
    pub(crate) u: Input,
    /// The time and the solver's report.
    pub(crate) step: AgentStep,
    /// The objective of the solver's current iterate.
    pub(crate) objective: f64,
}

/// How a robot's problem takes its neighbours, in robot order after its own reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Neighbours {
    /// Their predicted positions, `(ox, oy)` per neighbour ([`Robot`](crate::problems::Robot)
    /// and the larger ones).
    Points,
    /// The separating lines of this stage and of the one before, `(nx, ny, c, pnx, pny, pc)`
    /// per neighbour ([`RobotSafe`](crate::problems::RobotSafe)).
    Lines,
}

impl Neighbours {
    /// Params per neighbour.
    fn width(self) -> usize {
        match self {
            Self::Points => 2,
            Self::Lines => 6,
        }
    }
}

/// Robot `index` of a fleet, as the in-process loop and a robot process both run it: its
/// solver (own reference in params `0..3`, the `K - 1` others after it as `neighbours` says)
/// and its reference.
pub(crate) struct OneRobot {
    neighbours: Neighbours,
    /// The separating lines of the update, per neighbour slot and stage `0..=N`.
    lines: Vec<Vec<Line>>,
    index: usize,
    robots: usize,
    mode: Mode,
    guess: Guess,
    reference: Pose,
    agent: Agent,
    /// The params of one stage, filled at every update.
    params: Vec<f64>,
}

impl OneRobot {
    /// Robot `index` of `scenario` with `solver`, whose problem must have params for `K - 1`
    /// neighbours as `neighbours` says.
    pub(crate) fn new(
        solver: Box<dyn Mpc>,
        scenario: &Scenario,
        index: usize,
        mode: Mode,
        guess: Guess,
        neighbours: Neighbours,
    ) -> Result<Self, Error> {
        let k = scenario.robots();
        let (w, np) = (neighbours.width(), solver.np());
        if np != 3 + w * k.saturating_sub(1) {
            return Err(Error::WrongLength {
                what: "scenario robots",
                expected: np.saturating_sub(3) / w + 1,
                found: k,
            });
        }
        let reference = *scenario.refs.get(index).ok_or(Error::WrongLength {
            what: "robot index",
            expected: k,
            found: index,
        })?;
        let mut agent = Agent::new(solver);
        // A safe robot's standstill is feasible (Agent::retry_at_rest).
        agent.retry_at_rest = neighbours == Neighbours::Lines;
        let line = Line {
            n: [1.0, 0.0],
            c: 0.0,
        };
        Ok(Self {
            neighbours,
            lines: vec![vec![line; N + 1]; k.saturating_sub(1)],
            index,
            robots: k,
            mode,
            guess,
            reference,
            agent,
            params: vec![0.0; np],
        })
    }

    /// One update from the robot's measured pose; `neighbour(k, j)` is robot `j`'s predicted
    /// position at stage `k` (asked for every `j` but the robot's own index, and for its own
    /// index too by a safe robot: its own shared position, as the others see it).
    pub(crate) fn step(
        &mut self,
        pose: &Pose,
        neighbour: &dyn Fn(usize, usize) -> [f64; 2],
    ) -> RobotStep {
        let start = Instant::now();
        let params_ok = self.set_params(neighbour);
        let agent = &mut self.agent;
        let step = match params_ok {
            Ok(()) => {
                let (g, r) = (self.guess, &self.reference);
                let guess = |k, x: &mut [f64]| x.copy_from_slice(&g.pose(pose, r, k));
                agent.step(self.mode, pose, guess, start)
            }
            Err(e) => {
                agent.fall_back(pose);
                AgentStep {
                    time: start.elapsed(),
                    report: Err(e),
                }
            }
        };
        let u = agent.plan_control(0);
        RobotStep {
            u: [u[0], u[1]],
            step,
            objective: agent.solver.objective(),
        }
    }

    /// Sets the params of every stage: the reference, then each neighbour's predicted position
    /// or separating lines; the first error, after trying every stage.
    fn set_params(&mut self, neighbour: &dyn Fn(usize, usize) -> [f64; 2]) -> Result<(), Error> {
        let (index, w) = (self.index, self.neighbours.width());
        let p = &mut self.params;
        p[..3].copy_from_slice(&self.reference);
        let others = (0..self.robots).filter(|&j| j != index);
        if self.neighbours == Neighbours::Lines {
            for (lines, j) in self.lines.iter_mut().zip(others.clone()) {
                for (k, line) in lines.iter_mut().enumerate() {
                    *line = separating_line(index, neighbour(k, index), j, neighbour(k, j));
                }
            }
        }
        let mut ok = Ok(());
        for k in 0..=N {
            for (slot, j) in others.clone().enumerate() {
                let at = 3 + slot * w;
                match self.neighbours {
                    Neighbours::Points => p[at..at + 2].copy_from_slice(&neighbour(k, j)),
                    Neighbours::Lines => {
                        let lines = &self.lines[slot];
                        p[at..at + 3].copy_from_slice(&lines[k].params());
                        p[at + 3..at + 6].copy_from_slice(&lines[k.saturating_sub(1)].params());
                    }
                }
            }
            ok = ok.and(self.agent.solver.set_stage_params(k, p));
        }
        ok
    }

    /// The pose the plan of the last update (or the fallback that replaced it) has at stage
    /// `k` (`0..=N`).
    pub(crate) fn planned_pose(&self, k: usize) -> Pose {
        let x = self.agent.plan_state(k);
        [x[0], x[1], x[2]]
    }

    /// The plan of the last update: poses at stages `0..=N`, controls at `0..N`.
    pub(crate) fn plan(&self) -> (Vec<Pose>, Vec<Input>) {
        let u = |k| {
            let u = self.agent.plan_control(k);
            [u[0], u[1]]
        };
        (
            (0..=N).map(|k| self.planned_pose(k)).collect(),
            (0..N).map(u).collect(),
        )
    }
}

/// The distributed controller: one [`OneRobot`] per robot, Jacobi updates from shared poses and
/// last applied controls ([`Share::Pose`]) or from the plans of the last update, shifted by
/// one stage ([`Share::Plan`]; the poses held at the first update), as over zenoh in lockstep.
pub(super) struct Distributed {
    robots: Vec<OneRobot>,
    share: Share,
    /// Whether an update has been made (and with it the plans).
    started: bool,
    /// The controls applied at the previous update (zero before the first).
    last: Vec<Input>,
    /// Predicted positions of every robot, stage `0..=N`, from the shared information.
    predicted: Vec<Vec<[f64; 2]>>,
}

impl Distributed {
    /// A controller of the given robots, robot `i` at index `i`, sharing `share`.
    pub(super) fn new(robots: Vec<OneRobot>, share: Share) -> Self {
        let k = robots.len();
        Self {
            robots,
            share,
            started: false,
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
                pred[j] = if self.share == Share::Plan && self.started {
                    let x = self.robots[j].planned_pose((k + 1).min(N));
                    [x[0], x[1]]
                } else {
                    predict(&poses[j], &self.last[j], k)
                };
            }
        }
        self.started = true;
        let mut rec = UpdateRecord::default();
        let mut u = vec![[0.0; 2]; robots];
        let predicted = &self.predicted;
        for (i, robot) in self.robots.iter_mut().enumerate() {
            let r = robot.step(&poses[i], &|k, j| predicted[k][j]);
            note(&mut rec, &r.step, || r.objective);
            u[i] = r.u;
        }
        self.last.copy_from_slice(&u);
        Ok((u, rec))
    }
}
