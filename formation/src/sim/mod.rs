//! The closed loop: the exact unicycle plant, the centralized and the distributed controllers,
//! and the recorded history.
//!
//! Each update measures the poses, computes every robot's control, and applies it for one `DT`
//! on the exact plant (docs/scenario.md "Closed loop", "Plant and metrics"). A failed or
//! infeasible solve never stops the run: the controller applies its previous plan shifted by one
//! stage (zero controls if it has no plan yet) and the failure is counted. A [`Disturbance`]
//! adds noise to the measured poses and scales the delivered speeds.
//!
//! The controllers are generic over the generated problem; [`controller`] picks the problems of
//! a fleet size ([`Robots`]) and the scenario of that size.

mod agent;
mod centralized;
mod distributed;
mod disturbance;
mod history;
mod plant;
pub mod safety;

pub use disturbance::Disturbance;
pub use history::{History, UpdateRecord};
pub use plant::{Input, Pose, arc, plant, predict};

use crate::net::Share;
use crate::problems::{
    Centralized3, Centralized3Safe, Centralized3Soft, Centralized6, Centralized10, Robot, Robot6,
    Robot10, RobotSafe, RobotSoft, Robots,
};
use crate::scenario::{DT, KKT_TOL, MAX_ITER, N, UPDATES};
pub(crate) use agent::is_infeasible;
use centralized::Centralized;
pub(crate) use distributed::RobotController;
use distributed::{Distributed, Neighbours, OneRobot};
use ocp_runtime::{Error, HessianApprox, SqpOptions};
use std::fmt;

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
    make_controller(
        kind,
        robots,
        mode,
        guess,
        hessian,
        Variant::Paper,
        Share::Pose,
    )
}

/// The controller of a simulation's settings: [`controller_with`] of `opts`, with the problems
/// of soft distance and obstacle constraints if `opts.soft` ([`Centralized3Soft`],
/// [`RobotSoft`]), or those that hold them between the samples too if `opts.safe`
/// ([`Centralized3Safe`], [`RobotSafe`], the distributed one with `opts.share` =
/// [`Share::Plan`]); both for the paper's three robots only, else an [`Error::InvalidOption`].
pub fn controller_for(opts: &SimOptions) -> Result<Box<dyn Controller>, Error> {
    let o = opts;
    let variant = Variant::of(o.soft, o.safe)?;
    if variant == Variant::Safe && o.controller == ControllerKind::Distributed {
        check_safe_share(o.share)?;
    }
    make_controller(
        o.controller,
        o.robots,
        o.mode,
        o.guess,
        o.hessian,
        variant,
        o.share,
    )
}

/// `--safe` for the distributed controller needs the plans shared.
pub(crate) fn check_safe_share(share: Share) -> Result<(), Error> {
    if share == Share::Plan {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            field: "safe",
            reason: "the distributed robots are kept apart by lines computed from their shared \
                     plans: add --share plan",
        })
    }
}

/// Which problems a controller solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Variant {
    /// The paper's.
    Paper,
    /// Soft distance and obstacle constraints.
    Soft,
    /// Distance and obstacle constraints between the samples too ([`safety`]).
    Safe,
}

impl Variant {
    /// The variant of the `soft` and `safe` settings (not both).
    pub(crate) fn of(soft: bool, safe: bool) -> Result<Self, Error> {
        match (soft, safe) {
            (false, false) => Ok(Self::Paper),
            (true, false) => Ok(Self::Soft),
            (false, true) => Ok(Self::Safe),
            (true, true) => Err(Error::InvalidOption {
                field: "safe",
                reason: "no problem is declared both soft and safe: choose --soft or --safe",
            }),
        }
    }

    /// The soft and safe problems are declared for the paper's three robots only, the safe
    /// ones with the Gauss-Newton Hessian.
    fn check(self, robots: Robots, hessian: Hessian) -> Result<(), Error> {
        if self == Self::Soft && robots != Robots::Three {
            return Err(Error::InvalidOption {
                field: "soft",
                reason: "soft constraints are declared for the paper's three robots only",
            });
        }
        if self == Self::Safe && robots != Robots::Three {
            return Err(Error::InvalidOption {
                field: "safe",
                reason: "the safe problems are declared for the paper's three robots only",
            });
        }
        if self == Self::Safe && hessian == Hessian::Exact {
            return Err(Error::InvalidOption {
                field: "safe",
                reason: "the safe problems declare no exact Hessian: use --hessian gauss-newton",
            });
        }
        Ok(())
    }
}

fn make_controller(
    kind: ControllerKind,
    robots: Robots,
    mode: Mode,
    guess: Guess,
    hessian: Hessian,
    variant: Variant,
    share: Share,
) -> Result<Box<dyn Controller>, Error> {
    variant.check(robots, hessian)?;
    let soft = variant == Variant::Soft;
    let s = robots.scenario();
    let o = SqpOptions {
        hessian: hessian.approx(),
        ..sqp_options()
    };
    Ok(match (kind, robots) {
        (ControllerKind::Centralized, Robots::Three) if variant == Variant::Safe => Box::new(
            Centralized::new(Centralized3Safe::solver_with(o), &s, mode, guess)?.retrying_at_rest(),
        ),
        (ControllerKind::Centralized, Robots::Three) if soft => Box::new(Centralized::new(
            Centralized3Soft::solver_with(o),
            &s,
            mode,
            guess,
        )?),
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
        (ControllerKind::Distributed, _) => {
            let robots = (0..s.robots())
                .map(|i| robot_controller_with(robots, i, mode, guess, hessian, variant))
                .collect::<Result<_, _>>()?;
            Box::new(Distributed::new(robots, share))
        }
    })
}

/// Robot `index`'s controller of the distributed scheme for a fleet of `robots`, with the
/// paper's solver options and the QP Hessian `hessian`; the problem of `variant` ([`RobotSoft`],
/// [`RobotSafe`]: three robots only).
pub(crate) fn robot_controller_with(
    robots: Robots,
    index: usize,
    mode: Mode,
    guess: Guess,
    hessian: Hessian,
    variant: Variant,
) -> Result<Box<dyn RobotController>, Error> {
    variant.check(robots, hessian)?;
    let soft = variant == Variant::Soft;
    let s = robots.scenario();
    let points = Neighbours::Points;
    let o = SqpOptions {
        hessian: hessian.approx(),
        ..sqp_options()
    };
    // One arm per problem type: each is its own solver type behind the same trait object.
    macro_rules! robot {
        ($problem:ty, $neighbours:expr) => {
            Box::new(OneRobot::new(
                <$problem>::solver_with(o),
                &s,
                index,
                mode,
                guess,
                $neighbours,
            )?)
        };
    }
    Ok(match robots {
        Robots::Three if variant == Variant::Safe => robot!(RobotSafe, Neighbours::Lines),
        Robots::Three if soft => robot!(RobotSoft, points),
        Robots::Three => robot!(Robot, points),
        Robots::Six => robot!(Robot6, points),
        Robots::Ten => robot!(Robot10, points),
    })
}

/// What to simulate.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// Measurement noise and actuator mismatch (none: the paper's run).
    pub disturbance: Disturbance,
    /// Soft distance and obstacle constraints ([`Centralized3Soft`], [`RobotSoft`]; the
    /// paper's three robots only) instead of the paper's hard ones.
    pub soft: bool,
    /// Distance and obstacle constraints held between the samples too ([`Centralized3Safe`],
    /// [`RobotSafe`]; the paper's three robots only; the distributed one needs
    /// [`Share::Plan`]): no collision along the realised path ([`safety`]).
    pub safe: bool,
    /// What the distributed robots share: pose and last control (the paper's) or the plans
    /// of their last update.
    pub share: Share,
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
            disturbance: Disturbance::default(),
            soft: false,
            safe: false,
            share: Share::Pose,
        }
    }
}

/// Runs the closed loop of the scenario of `opts.robots` (the paper's by default); `progress` is
/// called after each update with the number done. The controllers see the poses as
/// `opts.disturbance` measures them, and the plant applies what it delivers. Fails only if the
/// disturbance is out of range or a controller cannot be set up; solver failures during the run
/// are recorded in the history.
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
        disturbance,
        soft,
        safe,
        ..
    } = *opts;
    disturbance.check()?;
    let mut c = controller_for(opts)?;
    let scenario = robots.scenario();
    let mut h = History {
        controller: kind,
        mode,
        guess,
        hessian,
        states: Vec::with_capacity(updates + 1),
        controls: Vec::with_capacity(updates),
        updates: Vec::with_capacity(updates),
        measured: Vec::with_capacity(updates),
        disturbance,
        soft,
        safe,
        scenario,
    };
    let mut poses = h.scenario.starts.clone();
    for j in 0..updates {
        let measured: Vec<Pose> = (poses.iter().enumerate())
            .map(|(i, x)| disturbance.measure(x, j, i))
            .collect();
        let (u, rec) = c.update(&measured)?;
        let next = (poses.iter().zip(&u))
            .map(|(x, u)| plant(x, &disturbance.deliver(u), DT))
            .collect();
        h.measured.push(measured);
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
}
