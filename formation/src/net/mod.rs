//! The distributed controller with one process per robot, over zenoh.
//!
//! [`run`] is the world: it starts one robot process per robot (the `formation` binary again,
//! as `formation robot --config <JSON>`, the [`RobotConfig`] that [`robot`] runs), runs the
//! exact plant, publishes every robot's pose and the controls applied at each sample, applies
//! the controls the robots publish, and records the run as a [`History`](crate::sim::History)
//! like the in-process one, with message statistics ([`MessageStats`]). Every robot subscribes
//! to the world's samples (and, sharing plans, to the other robots' plans), solves its own
//! problem ([`crate::problems::Robot`] and the larger ones) and publishes its control, its plan
//! and its solve. Sharing plans ([`Share::Plan`]), a robot predicts each neighbour from the
//! newest plan made before the current update, shifted by its age (the last stage held beyond
//! its horizon).
//!
//! Key space, under a prefix unique to the run: `<prefix>/world` (the world's samples) and
//! `<prefix>/robot/<i>` (robot `i`'s hello, updates and goodbye). Sessions are zenoh peers; the
//! world listens on one TCP endpoint (loopback by default) and the robots connect to it and
//! find each other through zenoh's gossip. Multicast scouting is off, so runs side by side never
//! meet.
//!
//! Timing: [`Timing::Lockstep`] waits at every update for every message due, which makes the
//! run deterministic (with [`Share::Pose`] it is the in-process run, number for number);
//! [`Timing::Realtime`] updates every `DT` of wall-clock time, and a control or a plan that is
//! late is replaced by the last plan shifted.
//!
//! Faults: `drop` loses each neighbour message (a sample's neighbour part, or a plan) with that
//! probability, decided by a seeded hash so that every run with the same seed loses the same
//! messages; `delay` holds every received message that long before it is used; `kill` kills a
//! robot process at a given time and starts it again: meanwhile the world applies its last plan
//! and the others predict it from their last information; it rejoins from the world's state
//! with a cold start. The links between the world and a robot (its sensor and its actuator)
//! are not subject to `drop`.
//!
//! [`Share::Plan`]: crate::config::Share::Plan
//! [`Share::Pose`]: crate::config::Share::Pose
//! [`Timing::Lockstep`]: crate::config::Timing::Lockstep
//! [`Timing::Realtime`]: crate::config::Timing::Realtime

mod link;
mod robot;
mod stats;
mod wire;
mod world;

pub use robot::{RobotConfig, robot};
pub use stats::MessageStats;
pub use world::run;
