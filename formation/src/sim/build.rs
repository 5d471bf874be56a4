//! The controllers of a configuration: which problem each solves (one table per controller,
//! one line per problem), the solver options, and the controllers built around them. Every
//! solver is held as a `Box<dyn Mpc>`, so the controllers are written once for every problem.

use super::centralized::Centralized;
use super::controller::Controller;
use super::distributed::{Distributed, Neighbours, OneRobot};
use crate::config::{ControllerKind, Guess, Mode, RunConfig};
use crate::error::Error;
use crate::problems::{
    Centralized3, Centralized3Safe, Centralized3Soft, Centralized6, Centralized10, Robot, Robot6,
    Robot10, RobotSafe, RobotSoft, Robots,
};
use crate::scenario::sqp_options;
use ocp_runtime::{Mpc, SqpOptions};

/// Which problems a controller solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Variant {
    /// The paper's.
    Paper,
    /// Soft distance and obstacle constraints.
    Soft,
    /// Distance and obstacle constraints between the samples too ([`super::safety`]).
    Safe,
}

impl Variant {
    /// The variant of a validated configuration (not both soft and safe).
    fn of(config: &RunConfig) -> Self {
        match (config.soft, config.safe) {
            (true, _) => Self::Soft,
            (false, true) => Self::Safe,
            (false, false) => Self::Paper,
        }
    }
}

/// The solver options of a configuration: the paper's, with its QP Hessian.
fn options(config: &RunConfig) -> SqpOptions {
    SqpOptions {
        hessian: config.hessian.approx(),
        ..sqp_options()
    }
}

/// The centralized problem of a fleet size and variant (soft and safe: three robots only, as
/// [`RunConfig::validate`] checks).
fn centralized_solver(
    robots: Robots,
    variant: Variant,
    o: SqpOptions,
) -> Result<Box<dyn Mpc>, Error> {
    Ok(match (robots, variant) {
        (Robots::Three, Variant::Paper) => Box::new(Centralized3::try_solver_with(o)?),
        (Robots::Three, Variant::Soft) => Box::new(Centralized3Soft::try_solver_with(o)?),
        (Robots::Three, Variant::Safe) => Box::new(Centralized3Safe::try_solver_with(o)?),
        (Robots::Six, _) => Box::new(Centralized6::try_solver_with(o)?),
        (Robots::Ten, _) => Box::new(Centralized10::try_solver_with(o)?),
    })
}

/// One robot's problem of the distributed scheme for a fleet size and variant, and how it
/// takes its neighbours.
fn robot_solver(
    robots: Robots,
    variant: Variant,
    o: SqpOptions,
) -> Result<(Box<dyn Mpc>, Neighbours), Error> {
    let points = Neighbours::Points;
    Ok(match (robots, variant) {
        (Robots::Three, Variant::Paper) => (Box::new(Robot::try_solver_with(o)?), points),
        (Robots::Three, Variant::Soft) => (Box::new(RobotSoft::try_solver_with(o)?), points),
        (Robots::Three, Variant::Safe) => {
            (Box::new(RobotSafe::try_solver_with(o)?), Neighbours::Lines)
        }
        (Robots::Six, _) => (Box::new(Robot6::try_solver_with(o)?), points),
        (Robots::Ten, _) => (Box::new(Robot10::try_solver_with(o)?), points),
    })
}

/// The controller `kind` of a configuration: its fleet size and scenario
/// ([`Robots::scenario`]), its problems (the soft ones, [`Centralized3Soft`] and [`RobotSoft`],
/// with `soft`; those that hold the constraints between the samples too,
/// [`Centralized3Safe`] and [`RobotSafe`], with `safe`), the paper's solver options with its
/// Hessian, its mode and guess, and for the distributed one what the robots share. Fails if
/// the configuration does not validate for `kind` ([`RunConfig::validate`]).
pub fn controller_for(
    config: &RunConfig,
    kind: ControllerKind,
) -> Result<Box<dyn Controller>, Error> {
    let config = config.for_controller(kind);
    config.validate()?;
    let s = config.robots.scenario();
    let variant = Variant::of(&config);
    Ok(match kind {
        ControllerKind::Centralized => {
            let solver = centralized_solver(config.robots, variant, options(&config))?;
            let c = Centralized::new(solver, &s, config.mode, config.guess)?;
            if variant == Variant::Safe {
                Box::new(c.retrying_at_rest())
            } else {
                Box::new(c)
            }
        }
        ControllerKind::Distributed => {
            let robots = (0..s.robots())
                .map(|i| robot_controller(&config, i))
                .collect::<Result<_, _>>()?;
            Box::new(Distributed::new(robots, config.share))
        }
    })
}

/// The controller `kind` for a fleet of `robots` in its scenario, with the paper's solver
/// options: [`controller_for`] of the paper's configuration with these settings.
///
/// ```
/// use formation::config::{ControllerKind, Guess, Mode};
/// use formation::problems::Robots;
/// use formation::sim::controller;
/// let mut c = controller(ControllerKind::Distributed, Robots::Six, Mode::Rti, Guess::Line)?;
/// let (u, rec) = c.update(&Robots::Six.scenario().starts)?;
/// assert_eq!((u.len(), rec.failures), (6, 0));
/// # Ok::<(), formation::Error>(())
/// ```
pub fn controller(
    kind: ControllerKind,
    robots: Robots,
    mode: Mode,
    guess: Guess,
) -> Result<Box<dyn Controller>, Error> {
    let config = RunConfig {
        robots,
        mode,
        guess,
        ..Default::default()
    };
    controller_for(&config, kind)
}

/// Robot `index`'s controller of the distributed scheme of a configuration (validated by the
/// caller for the distributed controller).
pub(crate) fn robot_controller(config: &RunConfig, index: usize) -> Result<OneRobot, Error> {
    let s = config.robots.scenario();
    let (solver, neighbours) = robot_solver(config.robots, Variant::of(config), options(config))?;
    Ok(OneRobot::new(
        solver,
        &s,
        index,
        config.mode,
        config.guess,
        neighbours,
    )?)
}
