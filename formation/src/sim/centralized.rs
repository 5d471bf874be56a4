//! The centralized controller: one solver of the augmented problem of all robots.

use super::agent::{Agent, note};
use super::controller::{Controller, check_poses};
use super::history::UpdateRecord;
use super::plant::{Input, Pose};
use crate::config::{Guess, Mode};
use crate::scenario::Scenario;
use ocp_runtime::{Error, Mpc};
use std::time::Instant;

/// The centralized controller: one solver of the augmented problem of all robots
/// ([`Centralized3`](crate::problems::Centralized3) and the larger ones), states
/// `(x, y, theta)` and controls `(v, omega)` of robot `i` at `3 i..3 i + 3` and `2 i..2 i + 2`,
/// the references as params.
pub(super) struct Centralized {
    mode: Mode,
    guess: Guess,
    refs: Vec<Pose>,
    agent: Agent,
}

impl Centralized {
    /// A controller for `scenario` with `solver`, whose problem must be of its size.
    pub(super) fn new(
        mut solver: Box<dyn Mpc>,
        scenario: &Scenario,
        mode: Mode,
        guess: Guess,
    ) -> Result<Self, Error> {
        let k = scenario.robots();
        if solver.nx() != 3 * k || solver.nu() != 2 * k {
            return Err(Error::WrongLength {
                what: "scenario robots",
                expected: solver.nx() / 3,
                found: k,
            });
        }
        solver.set_params(&scenario.refs.concat())?;
        Ok(Self {
            mode,
            guess,
            refs: scenario.refs.clone(),
            agent: Agent::new(solver),
        })
    }

    /// The controller of a safe problem: a first solve infeasible from the guess is tried again
    /// from rest.
    pub(super) fn retrying_at_rest(mut self) -> Self {
        self.agent.retry_at_rest = true;
        self
    }
}

impl Controller for Centralized {
    fn robots(&self) -> usize {
        self.refs.len()
    }

    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error> {
        check_poses(poses, self.refs.len())?;
        let start = Instant::now();
        let x0: Vec<f64> = (0..3 * poses.len()).map(|c| poses[c / 3][c % 3]).collect();
        let (g, refs) = (self.guess, &self.refs);
        let guess = |k, x: &mut [f64]| {
            for (c, xc) in x.iter_mut().enumerate() {
                *xc = g.pose(&poses[c / 3], &refs[c / 3], k)[c % 3];
            }
        };
        let step = self.agent.step(self.mode, &x0, guess, start);
        let mut rec = UpdateRecord::default();
        let objective = self.agent.solver.objective();
        note(&mut rec, &step, || objective);
        let u0 = self.agent.plan_control(0);
        let u = (0..poses.len())
            .map(|i| [u0[2 * i], u0[2 * i + 1]])
            .collect();
        Ok((u, rec))
    }
}
