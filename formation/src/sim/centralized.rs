//! The centralized controller: one solver of the augmented problem of all robots.

use super::agent::{Agent, note};
use super::{Controller, Guess, Input, Mode, Pose, UpdateRecord, check_poses};
use crate::scenario::Scenario;
use ocp_runtime::{Error, Problem, Solver};
use std::time::Instant;

/// The centralized controller: one solver of the augmented problem of all robots
/// ([`Centralized3`], [`Centralized6`], [`Centralized10`]), states `(x, y, theta)` and controls
/// `(v, omega)` of robot `i` at `3 i..3 i + 3` and `2 i..2 i + 2`, the references as params.
pub(super) struct Centralized<
    P,
    const NX: usize,
    const NU: usize,
    const NP: usize,
    const NC: usize,
    const NT: usize,
> {
    mode: Mode,
    guess: Guess,
    refs: Vec<Pose>,
    agent: Agent<P, NX, NU, NP, NC, NT>,
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Centralized<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    /// A controller for `scenario` with `solver`, whose problem must be of its size.
    pub(super) fn new(
        mut solver: Solver<P, NX, NU, NP, NC, NT>,
        scenario: &Scenario,
        mode: Mode,
        guess: Guess,
    ) -> Result<Self, Error> {
        let k = scenario.robots();
        if NX != 3 * k || NU != 2 * k {
            return Err(Error::WrongLength {
                what: "scenario robots",
                expected: NX / 3,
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

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Controller for Centralized<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    fn robots(&self) -> usize {
        self.refs.len()
    }

    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error> {
        check_poses(poses, self.refs.len())?;
        let start = Instant::now();
        let x0: [f64; NX] = core::array::from_fn(|c| poses[c / 3][c % 3]);
        let (g, refs) = (self.guess, &self.refs);
        let guess = |k| core::array::from_fn(|c| g.pose(&poses[c / 3], &refs[c / 3], k)[c % 3]);
        let step = self.agent.step(self.mode, &x0, guess, start);
        let mut rec = UpdateRecord::default();
        let objective = self.agent.solver.objective();
        note(&mut rec, &step, || objective);
        let u = (0..poses.len())
            .map(|i| [step.u[2 * i], step.u[2 * i + 1]])
            .collect();
        Ok((u, rec))
    }
}
