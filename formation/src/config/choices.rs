//! The choices a run's options are made of: which controllers, how each update is solved, the
//! first guess, the QP Hessian, how the distributed robots talk, what they share and when they
//! update, and a robot process to kill.

use ocp_runtime::HessianApprox;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which controller runs the loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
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

/// Which controllers a run compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Controllers {
    /// The centralized NMPC only.
    Centralized,
    /// The distributed NMPC only.
    Distributed,
    /// Both, one after the other.
    Both,
}

impl Controllers {
    /// The controllers, in the order they run.
    pub fn kinds(self) -> &'static [ControllerKind] {
        match self {
            Self::Centralized => &[ControllerKind::Centralized],
            Self::Distributed => &[ControllerKind::Distributed],
            Self::Both => &[ControllerKind::Centralized, ControllerKind::Distributed],
        }
    }
}

impl From<ControllerKind> for Controllers {
    fn from(kind: ControllerKind) -> Self {
        match kind {
            ControllerKind::Centralized => Self::Centralized,
            ControllerKind::Distributed => Self::Distributed,
        }
    }
}

/// How each update after the first is solved. The first update is always a full SQP from the
/// straight-line guess.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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

/// The state guess of the first update, for one robot ([`Guess::pose`] in [`crate::sim`]).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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
}

/// The QP Hessian of full SQP: [`HessianApprox`] for the command line.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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

/// How the distributed robots talk.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Transport {
    /// All robots in this process.
    #[default]
    InProcess,
    /// One process per robot and a world process, over zenoh.
    Zenoh,
}

/// What the robots share about themselves.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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

/// When the robots of a run over zenoh update.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
