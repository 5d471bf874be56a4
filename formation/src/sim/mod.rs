//! The closed loop: the exact unicycle plant, the centralized and the distributed controllers,
//! and the recorded history.
//!
//! Each update measures the poses, computes every robot's control, and applies it for one `DT`
//! on the exact plant (docs/scenario.md "Closed loop", "Plant and metrics"). A failed or
//! infeasible solve never stops the run: the controller applies its previous plan shifted by one
//! stage (zero controls if it has no plan yet) and the failure is counted. A
//! [`Disturbance`](crate::config::Disturbance) adds noise to the measured poses and scales the
//! delivered speeds.
//!
//! The controllers hold their solvers as `Box<dyn Mpc>`; [`controller_for`] picks the
//! problems of a configuration (fleet size, soft or safe) and the scenario of that size.

mod agent;
mod build;
mod centralized;
mod controller;
mod distributed;
mod disturbance;
mod guess;
mod history;
mod plant;
pub mod safety;

pub use build::{controller, controller_for};
pub use controller::Controller;
pub use guess::straight_line;
pub use history::{History, UpdateRecord};
pub use plant::{Input, Pose, arc, plant, predict};

pub(crate) use agent::is_infeasible;
pub(crate) use build::robot_controller;
pub(crate) use distributed::{OneRobot, RobotStep};

use crate::config::{ControllerKind, RunConfig};
use crate::error::Error;
use crate::scenario::DT;

/// Runs the closed loop of controller `kind` with the settings of `config` (its fleet size and
/// scenario, mode, guess, Hessian, disturbances, soft or safe problems, what the distributed
/// robots share; `config.controller` and `config.transport` aside); `progress` is called after
/// each update with the number done. The controllers see the poses as the disturbance
/// measures them, and the plant applies what it delivers. Fails only if the configuration
/// does not validate for `kind` or a controller cannot be set up; solver failures during the
/// run are recorded in the history.
///
/// ```no_run
/// use formation::config::{ControllerKind, RunConfig};
/// use formation::sim::simulate;
/// let h = simulate(&RunConfig::default(), ControllerKind::Distributed, |_| {})?;
/// assert_eq!(h.states.len(), 201);
/// # Ok::<(), formation::Error>(())
/// ```
pub fn simulate(
    config: &RunConfig,
    kind: ControllerKind,
    mut progress: impl FnMut(usize),
) -> Result<History, Error> {
    let config = RunConfig {
        transport: crate::config::Transport::InProcess,
        ..config.for_controller(kind)
    };
    let mut c = controller_for(&config, kind)?;
    let mut h = History::new(&config, kind);
    let disturbance = h.disturbance;
    let mut poses = h.scenario.starts.clone();
    for j in 0..config.updates {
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
