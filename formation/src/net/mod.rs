//! The distributed controller with one process per robot, over zenoh.
//!
//! [`run`] is the world: it starts one robot process per robot (the `formation` binary again,
//! with hidden arguments that [`robot`] reads), runs the exact plant, publishes every robot's
//! pose and the controls applied at each sample, applies the controls the robots publish, and
//! records the run as a [`History`](crate::sim::History) like the in-process one, with message
//! statistics ([`MessageStats`]). Every robot subscribes to the world's samples (and, with
//! [`Share::Plan`], to the other robots' plans), solves its own problem
//! ([`crate::problems::Robot`] and the larger ones) and publishes its control, its plan and its
//! solve. With [`Share::Plan`] a robot predicts each neighbour from the newest plan made before
//! the current update, shifted by its age (the last stage held beyond its horizon).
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

mod robot;
mod wire;
mod world;

pub use robot::{RobotArgs, robot};
pub use world::run;

use crate::problems::Robots;
use crate::scenario::UPDATES;
use crate::sim::{Guess, Hessian, Mode};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;
use zenoh::Wait;

/// What the robots share about themselves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Share {
    /// The paper's scheme: pose and last applied control, held constant over the horizon.
    #[default]
    Pose,
    /// The predicted trajectory of the last solve, shifted by the message's age.
    Plan,
}

impl Share {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pose => "pose",
            Self::Plan => "plan",
        }
    }
}

/// When the robots update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Timing {
    /// Every update waits for every message due: deterministic.
    #[default]
    Lockstep,
    /// Every `DT` of wall-clock time, with what has arrived.
    Realtime,
}

impl Timing {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Lockstep => "lockstep",
            Self::Realtime => "realtime",
        }
    }
}

/// A robot process to kill mid-run: robot `robot` (1-based, as in Table I) at `seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kill {
    /// The robot, 1-based.
    pub robot: usize,
    /// Simulated time of the kill, seconds.
    pub seconds: f64,
}

impl FromStr for Kill {
    type Err = String;

    /// `ROBOT@SECONDS`, e.g. `2@5.4`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (r, t) = s
            .split_once('@')
            .ok_or_else(|| format!("`{s}`: expected ROBOT@SECONDS, e.g. 2@5"))?;
        let robot = r
            .parse()
            .map_err(|_| format!("`{r}`: not a robot number"))?;
        let seconds: f64 = t.parse().map_err(|_| format!("`{t}`: not a time"))?;
        if robot == 0 || !seconds.is_finite() || seconds < 0.0 {
            return Err(format!("`{s}`: robots count from 1, times from 0"));
        }
        Ok(Self { robot, seconds })
    }
}

impl fmt::Display for Kill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}@{}", self.robot, self.seconds)
    }
}

/// A distributed run over zenoh.
#[derive(Clone, Debug, PartialEq)]
pub struct NetOptions {
    /// The fleet size.
    pub robots: Robots,
    /// Full SQP or RTI after the first update.
    pub mode: Mode,
    /// State guess of the first update (and of a restarted robot's).
    pub guess: Guess,
    /// QP Hessian of full SQP.
    pub hessian: Hessian,
    /// Closed-loop updates of `DT`.
    pub updates: usize,
    /// What the robots share.
    pub share: Share,
    /// Lockstep or real time.
    pub timing: Timing,
    /// Probability that a neighbour message is lost.
    pub drop: f64,
    /// Seed of the losses and of the measurement noise.
    pub seed: u64,
    /// Standard deviation of the noise on the poses the world publishes to the robots
    /// ([`Disturbance::measure`](crate::sim::Disturbance::measure)).
    pub noise: f64,
    /// The fraction of the commanded speeds the world's plant delivers
    /// ([`Disturbance::deliver`](crate::sim::Disturbance::deliver)).
    pub mismatch: f64,
    /// Soft distance and obstacle constraints (three robots only).
    pub soft: bool,
    /// No collision between the samples: separating lines from the shared plans (three robots
    /// only; needs [`Share::Plan`]; [`crate::sim::safety`]).
    pub safe: bool,
    /// Latency added to every received message.
    pub delay: Duration,
    /// A robot process to kill and restart.
    pub kill: Option<Kill>,
    /// Publish malformed and foreign messages on the run's key space during the run (they must
    /// be rejected and counted).
    pub foreign: bool,
    /// The endpoint the world listens on; `None`: a free port on loopback.
    pub listen: Option<String>,
    /// The robot processes are started by hand (the world prints their command lines) instead
    /// of by the world.
    pub external: bool,
    /// The `formation` binary started for each robot.
    pub exe: PathBuf,
}

impl Default for NetOptions {
    /// The paper's run, lockstep, no faults, robots started from the running executable.
    fn default() -> Self {
        Self {
            robots: Robots::Three,
            mode: Mode::Sqp,
            guess: Guess::Line,
            hessian: Hessian::GaussNewton,
            updates: UPDATES,
            share: Share::Pose,
            timing: Timing::Lockstep,
            drop: 0.0,
            seed: 0,
            noise: 0.0,
            mismatch: 1.0,
            soft: false,
            safe: false,
            delay: Duration::ZERO,
            kill: None,
            foreign: false,
            listen: None,
            external: false,
            exe: std::env::current_exe().unwrap_or_else(|_| PathBuf::from("formation")),
        }
    }
}

/// Message statistics of a run, over the world and every robot process.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MessageStats {
    /// Messages published.
    pub sent: u64,
    /// Valid messages received (repeats included).
    pub received: u64,
    /// Received messages discarded as lost (`drop`).
    pub dropped: u64,
    /// Received messages rejected as malformed or foreign.
    pub rejected: u64,
    /// Updates that went on without a message due (a plan or a control), using the last plan.
    pub late: u64,
    /// Robot processes killed and restarted.
    pub restarts: u64,
    /// Mean latency from publication to receipt (the added delay included), ms.
    pub latency_mean_ms: f64,
    /// Largest latency, ms.
    pub latency_max_ms: f64,
}

impl MessageStats {
    /// Counts one valid message received `latency_ms` after its publication.
    fn received(&mut self, latency_ms: f64) {
        self.received += 1;
        self.latency_mean_ms += (latency_ms - self.latency_mean_ms) / self.received as f64;
        self.latency_max_ms = self.latency_max_ms.max(latency_ms);
    }

    /// The statistics of two processes together.
    fn merge(&mut self, o: &Self) {
        let n = self.received + o.received;
        if n > 0 {
            self.latency_mean_ms = (self.latency_mean_ms * self.received as f64
                + o.latency_mean_ms * o.received as f64)
                / n as f64;
        }
        self.sent += o.sent;
        self.received = n;
        self.dropped += o.dropped;
        self.rejected += o.rejected;
        self.late += o.late;
        self.restarts += o.restarts;
        self.latency_max_ms = self.latency_max_ms.max(o.latency_max_ms);
    }
}

/// A distributed run over zenoh failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NetError {
    /// zenoh could not be configured, opened, or used.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// A robot process could not be started.
    #[error("cannot start robot process `{}`: {source}", exe.display())]
    Spawn {
        /// The executable.
        exe: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A controller could not be set up.
    #[error(transparent)]
    Setup(#[from] ocp_runtime::Error),
    /// A message due never came.
    #[error("timed out: {0}")]
    Timeout(String),
    /// The options do not fit together.
    #[error("{0}")]
    Options(String),
}

fn zerr(e: impl fmt::Display) -> NetError {
    NetError::Zenoh(e.to_string())
}

/// A zenoh peer listening on `listen` and connected to `connect`, without multicast scouting.
fn open(listen: &str, connect: Option<&str>) -> Result<zenoh::Session, NetError> {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").map_err(zerr)?;
    c.insert_json5("scouting/multicast/enabled", "false")
        .map_err(zerr)?;
    c.insert_json5("listen/endpoints", &format!("[\"{listen}\"]"))
        .map_err(zerr)?;
    if let Some(e) = connect {
        c.insert_json5("connect/endpoints", &format!("[\"{e}\"]"))
            .map_err(zerr)?;
    }
    zenoh::open(c).wait().map_err(zerr)
}

/// How often an unanswered message is published again (a late joiner, a lost declaration).
const REPEAT: Duration = Duration::from_millis(100);

/// How long a lockstep update waits for a message due before giving up.
const PATIENCE: Duration = Duration::from_secs(120);
