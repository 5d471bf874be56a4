//! The closed loop: the exact unicycle plant, the centralized and the distributed controllers,
//! and the recorded history.
//!
//! Each update measures the poses, computes every robot's control, and applies it for one `DT`
//! on the exact plant (docs/scenario.md "Closed loop", "Plant and metrics"). A failed solve never
//! stops the run: the controller applies its previous plan shifted by one stage and the failure
//! is counted.
//!
//! The controllers are generic over the generated problem; [`controller`] picks the problems of
//! a fleet size ([`Robots`]) and the scenario of that size.

use crate::problems::{Centralized3, Centralized6, Centralized10, Robot, Robot6, Robot10, Robots};
use crate::scenario::{DT, KKT_TOL, MAX_ITER, N, Scenario, UPDATES};
use ocp_runtime::{Error, HessianApprox, Problem, SolveReport, SolveStatus, Solver, SqpOptions};
use std::fmt;
use std::io::{self, Write};
use std::time::{Duration, Instant};

/// A robot pose `(x, y, theta)`.
pub type Pose = [f64; 3];

/// A robot control `(v, omega)`.
pub type Input = [f64; 2];

/// `sin(a) / a`, exact to rounding also near `a = 0`.
fn sinc(a: f64) -> f64 {
    if a.abs() < 1e-4 {
        // The Taylor series; its next term, a^4 / 120, is below 1e-18 here.
        1.0 - a * a / 6.0
    } else {
        a.sin() / a
    }
}

/// The exact unicycle flow: the pose after `t` seconds at constant `(v, omega)` from `x`.
///
/// For `omega != 0` the robot drives along a circular arc, `x(t) = x + v/omega (sin(theta +
/// omega t) - sin(theta))` and likewise for `y`; written as the chord `v t sinc(omega t / 2)`
/// along the mean heading `theta + omega t / 2`, which is the same formula and has the straight
/// line as its smooth limit at `omega = 0`.
///
/// ```
/// use formation::sim::plant;
/// let x = plant(&[0.0, 0.0, 0.0], &[0.5, 0.0], 2.0);
/// assert!((x[0] - 1.0).abs() < 1e-15 && x[1] == 0.0);
/// ```
pub fn plant(x: &Pose, u: &Input, t: f64) -> Pose {
    let [v, omega] = *u;
    let half = 0.5 * omega * t;
    let chord = v * t * sinc(half);
    let heading = x[2] + half;
    [
        x[0] + chord * heading.cos(),
        x[1] + chord * heading.sin(),
        x[2] + omega * t,
    ]
}

/// `samples + 1` poses evenly spaced in time along the plant arc from `x` over `dt`, both ends
/// included.
pub fn arc(x: &Pose, u: &Input, dt: f64, samples: usize) -> impl Iterator<Item = Pose> + use<> {
    let samples = samples.max(1);
    let (x, u) = (*x, *u);
    (0..=samples).map(move |m| plant(&x, &u, dt * m as f64 / samples as f64))
}

/// Which controller runs the loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum ControllerKind {
    /// One NMPC over the augmented model of all robots (paper, Sec. III-A).
    Centralized,
    /// One NMPC per robot, the others predicted from their last applied controls (Sec. III-B).
    Distributed,
}

impl ControllerKind {
    /// Lower-case name, as used for files and JSON keys.
    pub fn name(self) -> &'static str {
        match self {
            Self::Centralized => "centralized",
            Self::Distributed => "distributed",
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How each update after the first is solved. The first update is always a full SQP from the
/// straight-line guess.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Mode {
    /// Full SQP to the KKT tolerance, warm-started by the shifted previous solution.
    #[default]
    Sqp,
    /// One real-time iteration: shift, `rti_prepare`, `rti_feedback` with the measured state.
    Rti,
}

impl Mode {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sqp => "sqp",
            Self::Rti => "rti",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The solver options of the paper: full SQP to KKT 1e-6, at most 1000 iterations.
pub fn sqp_options() -> SqpOptions {
    SqpOptions {
        tol: KKT_TOL,
        max_iter: MAX_ITER,
        ..Default::default()
    }
}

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
    /// infeasible); their control was applied.
    pub unconverged: usize,
    /// Largest KKT residual reported by the solves of this update.
    pub kkt: f64,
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
    /// Controls of robots 1..K applied over `[j DT, (j + 1) DT)`, `j = 0..updates`.
    pub controls: Vec<Vec<Input>>,
    /// One record per update.
    pub updates: Vec<UpdateRecord>,
}

impl History {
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

/// The straight-line state guess `x_k = x_0 + (k/N)(x_r - x_0)` (docs/scenario.md "Initial guess").
pub fn straight_line<const NX: usize>(x0: &[f64; NX], xr: &[f64; NX], k: usize) -> [f64; NX] {
    let s = k as f64 / N as f64;
    core::array::from_fn(|c| x0[c] + s * (xr[c] - x0[c]))
}

/// The state guess of the first update, for one robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Guess {
    /// docs/scenario.md's choice: the straight line `x_k = x_0 + (k/N)(x_r - x_0)` in all three
    /// states (so the heading guess stays 0 here), controls zero.
    #[default]
    Line,
    /// The same positions, with the heading guess set to the line's direction at stages
    /// `1..=N` (controls zero): a guess the linearised dynamics can follow (our extension).
    Heading,
}

impl Guess {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Line => "line",
            Self::Heading => "heading",
        }
    }

    /// The guess of a robot's pose at stage `k` on its way from `x0` to `xr`.
    pub fn pose(self, x0: &Pose, xr: &Pose, k: usize) -> Pose {
        let mut g = straight_line(x0, xr, k);
        if self == Self::Heading && k > 0 {
            g[2] = (xr[1] - x0[1]).atan2(xr[0] - x0[0]);
        }
        g
    }
}

/// The QP Hessian of full SQP: [`HessianApprox`] for the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Hessian {
    /// Exact cost Hessian, Gauss-Newton for dynamics and constraints (the default).
    #[default]
    GaussNewton,
    /// The exact Lagrangian Hessian once the active set has settled (the paper's three-robot
    /// problems declare it; the 6- and 10-robot ones do not).
    Exact,
}

impl Hessian {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::GaussNewton => "gauss-newton",
            Self::Exact => "exact",
        }
    }

    /// The solver option.
    pub fn approx(self) -> HessianApprox {
        match self {
            Self::GaussNewton => HessianApprox::GaussNewton,
            Self::Exact => HessianApprox::Exact,
        }
    }
}

/// What one solve of one agent gave.
struct AgentStep<const NU: usize> {
    u: [f64; NU],
    time: Duration,
    report: Result<SolveReport, Error>,
}

/// One NMPC solver with the last plan it produced, which is what it falls back on when a solve
/// fails.
struct Agent<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
{
    solver: Solver<P, NX, NU, NP, NC, NT>,
    started: bool,
    plan_x: Vec<[f64; NX]>,
    plan_u: Vec<[f64; NU]>,
}

impl<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize, const NT: usize>
    Agent<P, NX, NU, NP, NC, NT>
where
    P: Problem<NX, NU, NP, NC, NT>,
{
    fn new(solver: Solver<P, NX, NU, NP, NC, NT>) -> Self {
        Self {
            solver,
            started: false,
            plan_x: vec![[0.0; NX]; N + 1],
            plan_u: vec![[0.0; NU]; N],
        }
    }

    /// One update from the measured state `x0`; `guess(k)` is the state guess of stage `k`
    /// for the first update. Params must be set before. `started` is when the caller began
    /// this agent's update (setting params), counted in the step's time.
    fn step(
        &mut self,
        mode: Mode,
        x0: &[f64; NX],
        guess: impl Fn(usize) -> [f64; NX],
        started: Instant,
    ) -> AgentStep<NU> {
        let report = if !self.started {
            self.started = true;
            self.cold_start(x0, guess)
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
            if self.take_plan() {
                Ok(r)
            } else {
                Err(Error::ModelNonFinite {
                    what: "returned solution",
                    stage: 0,
                })
            }
        });
        if report.is_err() {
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
    fn fall_back(&mut self, x0: &[f64; NX]) {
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

/// Adds one solve to the update's record.
fn note<const NU: usize>(
    rec: &mut UpdateRecord,
    step: &AgentStep<NU>,
    objective_of: impl FnOnce() -> f64,
) {
    rec.time = rec.time.max(step.time);
    rec.time_sum += step.time;
    match &step.report {
        Ok(r) => {
            rec.iterations = rec.iterations.max(r.iterations);
            rec.iterations_sum += r.iterations;
            rec.kkt = rec.kkt.max(r.kkt.max());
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

/// A closed-loop controller of `K` robots: from the measured poses, the controls to apply.
pub trait Controller {
    /// Number of robots `K`.
    fn robots(&self) -> usize;

    /// One update from the measured poses of robots 1..K: their controls and what the update
    /// did. Solver failures are recorded in the [`UpdateRecord`] (the previous plan is applied);
    /// the only error is a wrong number of poses.
    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error>;
}

fn check_poses(poses: &[Pose], k: usize) -> Result<(), Error> {
    if poses.len() == k {
        Ok(())
    } else {
        Err(Error::WrongLength {
            what: "poses",
            expected: k,
            found: poses.len(),
        })
    }
}

/// The centralized controller: one solver of the augmented problem of all robots
/// ([`Centralized3`], [`Centralized6`], [`Centralized10`]), states `(x, y, theta)` and controls
/// `(v, omega)` of robot `i` at `3 i..3 i + 3` and `2 i..2 i + 2`, the references as params.
struct Centralized<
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
    fn new(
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

/// Robot `j`'s position at `k DT` as every robot predicts it: the exact plant from `j`'s
/// shared pose with its last applied control held constant (docs/scenario.md "Distributed NMPC").
///
/// ```
/// use formation::sim::predict;
/// assert_eq!(predict(&[1.0, 2.0, 0.0], &[0.0, 0.0], 30), [1.0, 2.0]);
/// ```
pub fn predict(pose: &Pose, last: &Input, k: usize) -> [f64; 2] {
    let p = plant(pose, last, k as f64 * DT);
    [p[0], p[1]]
}

/// The distributed controller: one solver per robot ([`Robot`], [`Robot6`], [`Robot10`]: own
/// reference in params `0..3`, the `K - 1` others' predicted positions after it, in robot
/// order), Jacobi updates from shared poses and last applied controls.
struct Distributed<P, const NP: usize, const NC: usize, const NT: usize> {
    mode: Mode,
    guess: Guess,
    refs: Vec<Pose>,
    agents: Vec<Agent<P, 3, 2, NP, NC, NT>>,
    /// The controls applied at the previous update (zero before the first).
    last: Vec<Input>,
    /// Predicted positions of every robot, stage `0..=N`, from the shared information.
    predicted: Vec<Vec<[f64; 2]>>,
}

impl<P, const NP: usize, const NC: usize, const NT: usize> Distributed<P, NP, NC, NT>
where
    P: Problem<3, 2, NP, NC, NT>,
{
    /// A controller for `scenario`, one solver per robot made by `solver`; the problem must
    /// have params for `K - 1` neighbours.
    fn new(
        solver: impl Fn() -> Solver<P, 3, 2, NP, NC, NT>,
        scenario: &Scenario,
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
        Ok(Self {
            mode,
            guess,
            refs: scenario.refs.clone(),
            agents: (0..k).map(|_| Agent::new(solver())).collect(),
            last: vec![[0.0; 2]; k],
            predicted: vec![vec![[0.0; 2]; k]; N + 1],
        })
    }
}

impl<P, const NP: usize, const NC: usize, const NT: usize> Controller for Distributed<P, NP, NC, NT>
where
    P: Problem<3, 2, NP, NC, NT>,
{
    fn robots(&self) -> usize {
        self.refs.len()
    }

    /// One Jacobi update: every robot solves from the same shared poses and last controls, then
    /// all controls are returned together.
    fn update(&mut self, poses: &[Pose]) -> Result<(Vec<Input>, UpdateRecord), Error> {
        let robots = self.refs.len();
        check_poses(poses, robots)?;
        for (k, pred) in self.predicted.iter_mut().enumerate() {
            for j in 0..robots {
                pred[j] = predict(&poses[j], &self.last[j], k);
            }
        }
        let mut rec = UpdateRecord::default();
        let mut u = vec![[0.0; 2]; robots];
        for (i, agent) in self.agents.iter_mut().enumerate() {
            let start = Instant::now();
            let mut p = [0.0; NP];
            p[..3].copy_from_slice(&self.refs[i]);
            let mut params_ok = Ok(());
            for k in 0..=N {
                let mut slot = 3;
                for j in (0..robots).filter(|&j| j != i) {
                    p[slot..slot + 2].copy_from_slice(&self.predicted[k][j]);
                    slot += 2;
                }
                params_ok = params_ok.and(agent.solver.set_stage_params(k, &p));
            }
            let step = match params_ok {
                Ok(()) => {
                    let guess = |k| self.guess.pose(&poses[i], &self.refs[i], k);
                    agent.step(self.mode, &poses[i], guess, start)
                }
                Err(e) => {
                    agent.fall_back(&poses[i]);
                    AgentStep {
                        u: agent.plan_u[0],
                        time: start.elapsed(),
                        report: Err(e),
                    }
                }
            };
            let objective = agent.solver.objective();
            note(&mut rec, &step, || objective);
            u[i] = step.u;
        }
        self.last.copy_from_slice(&u);
        Ok((u, rec))
    }
}

/// The controller `kind` for a fleet of `robots` in its scenario ([`Robots::scenario`]), with
/// the paper's solver options ([`sqp_options`]).
///
/// ```
/// use formation::problems::Robots;
/// use formation::sim::{controller, ControllerKind, Guess, Mode};
/// let mut c = controller(ControllerKind::Distributed, Robots::Six, Mode::Rti, Guess::Line)?;
/// let (u, rec) = c.update(&Robots::Six.scenario().starts)?;
/// assert_eq!((u.len(), rec.failures), (6, 0));
/// # Ok::<(), ocp_runtime::Error>(())
/// ```
pub fn controller(
    kind: ControllerKind,
    robots: Robots,
    mode: Mode,
    guess: Guess,
) -> Result<Box<dyn Controller>, Error> {
    controller_with(kind, robots, mode, guess, Hessian::GaussNewton)
}

/// [`controller`] with the QP Hessian `hessian` for full SQP; [`Hessian::Exact`] needs a problem
/// that declares it (the paper's three-robot ones), else the first update reports an
/// [`Error::InvalidOption`].
pub fn controller_with(
    kind: ControllerKind,
    robots: Robots,
    mode: Mode,
    guess: Guess,
    hessian: Hessian,
) -> Result<Box<dyn Controller>, Error> {
    let s = robots.scenario();
    let o = SqpOptions {
        hessian: hessian.approx(),
        ..sqp_options()
    };
    Ok(match (kind, robots) {
        (ControllerKind::Centralized, Robots::Three) => Box::new(Centralized::new(
            Centralized3::solver_with(o),
            &s,
            mode,
            guess,
        )?),
        (ControllerKind::Centralized, Robots::Six) => Box::new(Centralized::new(
            Centralized6::solver_with(o),
            &s,
            mode,
            guess,
        )?),
        (ControllerKind::Centralized, Robots::Ten) => Box::new(Centralized::new(
            Centralized10::solver_with(o),
            &s,
            mode,
            guess,
        )?),
        (ControllerKind::Distributed, Robots::Three) => {
            Box::new(Distributed::new(|| Robot::solver_with(o), &s, mode, guess)?)
        }
        (ControllerKind::Distributed, Robots::Six) => Box::new(Distributed::new(
            || Robot6::solver_with(o),
            &s,
            mode,
            guess,
        )?),
        (ControllerKind::Distributed, Robots::Ten) => Box::new(Distributed::new(
            || Robot10::solver_with(o),
            &s,
            mode,
            guess,
        )?),
    })
}

/// What to simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimOptions {
    /// Which controller.
    pub controller: ControllerKind,
    /// The fleet size, and with it the scenario (the paper: [`Robots::Three`]).
    pub robots: Robots,
    /// Full SQP or RTI after the first update.
    pub mode: Mode,
    /// Closed-loop updates of `DT` (the paper: [`UPDATES`]).
    pub updates: usize,
    /// State guess of the first update.
    pub guess: Guess,
    /// QP Hessian of full SQP.
    pub hessian: Hessian,
}

impl Default for SimOptions {
    /// The paper's run of the centralized controller: full SQP, 200 updates, docs/scenario.md's
    /// straight-line guess.
    fn default() -> Self {
        Self {
            controller: ControllerKind::Centralized,
            robots: Robots::Three,
            mode: Mode::Sqp,
            updates: UPDATES,
            guess: Guess::Line,
            hessian: Hessian::GaussNewton,
        }
    }
}

/// Runs the closed loop of the scenario of `opts.robots` (the paper's by default); `progress` is
/// called after each update with the number done. Fails only if a controller cannot be set up;
/// solver failures during the run are recorded in the history.
///
/// ```no_run
/// use formation::sim::{simulate, ControllerKind, SimOptions};
/// let opts = SimOptions { controller: ControllerKind::Distributed, ..Default::default() };
/// let h = simulate(&opts, |_| {})?;
/// assert_eq!(h.states.len(), 201);
/// # Ok::<(), ocp_runtime::Error>(())
/// ```
pub fn simulate(opts: &SimOptions, mut progress: impl FnMut(usize)) -> Result<History, Error> {
    let SimOptions {
        controller: kind,
        robots,
        mode,
        updates,
        guess,
        hessian,
    } = *opts;
    let mut c = controller_with(kind, robots, mode, guess, hessian)?;
    let scenario = robots.scenario();
    let mut h = History {
        controller: kind,
        mode,
        guess,
        hessian,
        states: Vec::with_capacity(updates + 1),
        controls: Vec::with_capacity(updates),
        updates: Vec::with_capacity(updates),
        scenario,
    };
    let mut poses = h.scenario.starts.clone();
    for j in 0..updates {
        let (u, rec) = c.update(&poses)?;
        let next = poses.iter().zip(&u).map(|(x, u)| plant(x, u, DT)).collect();
        h.states.push(std::mem::replace(&mut poses, next));
        h.controls.push(u);
        h.updates.push(rec);
        progress(j + 1);
    }
    h.states.push(poses);
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::K;

    fn rk4(x: &Pose, u: &Input, t: f64, steps: usize) -> Pose {
        let f = |x: &Pose| [u[0] * x[2].cos(), u[0] * x[2].sin(), u[1]];
        let h = t / steps as f64;
        let mut x = *x;
        for _ in 0..steps {
            let add =
                |x: &Pose, k: &Pose, s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, h / 2.0));
            let k3 = f(&add(&x, &k2, h / 2.0));
            let k4 = f(&add(&x, &k3, h));
            for c in 0..3 {
                x[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
        }
        x
    }

    #[test]
    fn plant_matches_fine_rk4() {
        let cases = [
            ([1.0, 1.0, 0.0], [0.6, 0.7]),
            ([2.0, -1.0, 2.5], [-0.25, -0.7]),
            ([0.0, 0.0, -1.0], [0.4, 1e-7]),
            ([3.0, 4.0, 0.3], [0.5, 0.0]),
            ([3.0, 4.0, 0.3], [0.0, 0.5]),
            ([3.0, 4.0, 0.3], [0.3, -2e-5]),
        ];
        for (x, u) in cases {
            for t in [DT, 1.0, 9.0] {
                let exact = plant(&x, &u, t);
                let fine = rk4(&x, &u, t, 2000);
                for c in 0..3 {
                    assert!(
                        (exact[c] - fine[c]).abs() <= 1e-12,
                        "x={x:?} u={u:?} t={t} component {c}: {} vs {}",
                        exact[c],
                        fine[c]
                    );
                }
            }
        }
    }

    #[test]
    fn plant_is_continuous_at_zero_turn_rate() {
        let x = [1.0, 2.0, 0.7];
        let a = plant(&x, &[0.5, 0.0], DT);
        for w in [1e-3, 1e-4, 1.0001e-4, 0.9999e-4, 1e-6, 1e-9, -1e-5] {
            let b = plant(&x, &[0.5, w], DT);
            assert!((a[0] - b[0]).abs() <= 0.2 * w.abs() && (a[1] - b[1]).abs() <= 0.2 * w.abs());
        }
    }

    #[test]
    fn arc_runs_from_start_to_plant_step() {
        let (x, u) = ([1.0, 1.0, 0.2], [0.6, -0.5]);
        let pts: Vec<Pose> = arc(&x, &u, DT, 50).collect();
        assert_eq!(pts.len(), 51);
        assert_eq!(pts[0], plant(&x, &u, 0.0));
        assert_eq!(pts[50], plant(&x, &u, DT));
        let mid = plant(&x, &u, DT / 2.0);
        assert!((pts[25][0] - mid[0]).abs() < 1e-15);
    }

    #[test]
    fn straight_line_guess_runs_from_start_to_reference() {
        let (x0, xr) = ([1.0, 1.0, 0.0], [6.5, 4.0, 0.0]);
        assert_eq!(straight_line(&x0, &xr, 0), x0);
        assert_eq!(straight_line(&x0, &xr, N), xr);
        assert_eq!(straight_line(&x0, &xr, N / 2), [3.75, 2.5, 0.0]);
        assert_eq!(Guess::Line.pose(&x0, &xr, 7), straight_line(&x0, &xr, 7));
        let h = Guess::Heading.pose(&x0, &xr, 7);
        assert_eq!(h[..2], straight_line(&x0, &xr, 7)[..2]);
        assert!((h[2] - (3.0f64 / 5.5).atan()).abs() < 1e-15);
        assert_eq!(Guess::Heading.pose(&x0, &xr, 0), x0);
    }

    #[test]
    fn prediction_holds_the_last_control() {
        let pose = [1.0, 2.0, 0.0];
        assert_eq!(predict(&pose, &[0.0, 0.0], 30), [1.0, 2.0]);
        let p = predict(&pose, &[0.5, 0.0], 10);
        assert!((p[0] - 2.5).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-15);
    }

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
