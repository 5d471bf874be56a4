//! The configuration of a run, in one place: every option of the command line is a field of
//! [`RunConfig`], which is clap's arguments (`formation --help`), serde's data (the robot
//! processes of a run over zenoh get it as JSON) and the library's options
//! ([`crate::sim::simulate`], [`crate::net::run`]), with one check, [`RunConfig::validate`].
//! A new option is one field here.
//!
//! The small types the options are made of live here too, so that every module can use them
//! without importing another: which controller, how each update is solved, the first guess, the
//! QP Hessian, what the distributed robots share and when they update, the disturbances.

mod choices;

pub use choices::{
    ControllerKind, Controllers, Guess, Hessian, Kill, Mode, Share, Timing, Transport,
};

use crate::error::Error;
use crate::problems::Robots;
use crate::scenario::UPDATES;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Duration;

/// What disturbs the closed loop (its effect: `Disturbance::measure` and
/// `Disturbance::deliver` in [`crate::sim`]). The default disturbs nothing: the paper's run.
///
/// ```
/// use formation::config::Disturbance;
/// let d = Disturbance { noise: 0.02, mismatch: 0.9, seed: 3 };
/// assert_eq!(d.deliver(&[0.5, 0.0]), [0.45, 0.0]);
/// let m = d.measure(&[1.0, 2.0, 0.0], 0, 1);
/// assert_eq!(m, d.measure(&[1.0, 2.0, 0.0], 0, 1), "the same seed, the same noise");
/// assert!(Disturbance::default().is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// Standard deviation of the Gaussian noise added to each component of every measured pose
    /// fed to the controllers, in m for `x`, `y` and in rad for `theta`; 0 measures exactly.
    pub noise: f64,
    /// The fraction of the commanded `(v, omega)` the plant's wheels deliver (scaling both wheel
    /// speeds scales both); 1 delivers exactly.
    pub mismatch: f64,
    /// Seed of the noise (shared with the message losses of a run over zenoh, on a separate
    /// stream).
    pub seed: u64,
}

impl Default for Disturbance {
    /// No noise, no mismatch, seed 0.
    fn default() -> Self {
        Self {
            noise: 0.0,
            mismatch: 1.0,
            seed: 0,
        }
    }
}

impl Disturbance {
    /// Whether nothing is disturbed (the seed aside).
    pub fn is_none(&self) -> bool {
        self.noise == 0.0 && self.mismatch == 1.0
    }

    /// An [`Error::Config`] unless the noise is finite and non-negative and the mismatch lies
    /// in `(0, 2]`.
    pub fn check(&self) -> Result<(), Error> {
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return Err(Error::config(
                "noise",
                "a standard deviation must be finite and non-negative",
            ));
        }
        if !(self.mismatch > 0.0 && self.mismatch <= 2.0) {
            return Err(Error::config(
                "mismatch",
                "the fraction of the commanded speed delivered must lie in (0, 2]",
            ));
        }
        Ok(())
    }
}

/// Every option of a run. [`Default`] is the command line without options: the paper's run of
/// both controllers, full SQP, 200 updates, written to `out/`.
///
/// ```
/// use formation::config::{ControllerKind, RunConfig};
/// use formation::sim::simulate;
///
/// // Three updates of the distributed controller (the paper runs 200).
/// let config = RunConfig { updates: 3, ..Default::default() };
/// let run = simulate(&config, ControllerKind::Distributed, |_| {})?;
/// assert_eq!(run.states.len(), 4);
/// # Ok::<(), formation::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, clap::Args, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Controller(s) to run.
    #[arg(long, value_enum, default_value_t = Controllers::Both)]
    pub controller: Controllers,
    /// Full SQP at every update, or real-time iteration after the first.
    #[arg(long, value_enum, default_value_t = Mode::Sqp)]
    pub mode: Mode,
    /// Number of robots: the paper's 3, or 6 or 10 of the scenario family (starts on a column
    /// at x = 1, references on a two-column formation at x = 6 and 7, map enlarged as needed).
    #[arg(long, value_enum, default_value_t = Robots::Three)]
    pub robots: Robots,
    /// The scaling study: runs 3, 6 and 10 robots with the chosen controllers, full SQP and
    /// RTI, and writes `scaling.csv`, `scaling.svg`/`.png` and every run's outputs in
    /// `<out>/k<K>-<mode>/` (`--robots` and `--mode` are ignored).
    #[arg(long)]
    pub scaling: bool,
    /// Output folder for the CSV histories, figures and summary.json.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Closed-loop updates of 0.3 s (the paper: 200, i.e. 60 s).
    #[arg(long, default_value_t = UPDATES)]
    pub updates: usize,
    /// State guess of the first update: docs/scenario.md's straight line (`line`), or the same
    /// with each robot's heading along its line (`heading`, our extension).
    #[arg(long, value_enum, default_value_t = Guess::Line)]
    pub guess: Guess,
    /// QP Hessian of full SQP: `gauss-newton`, or the exact Lagrangian Hessian once the active
    /// set has settled (`exact`: superlinear convergence; the paper's three robots only).
    #[arg(long, value_enum, default_value_t = Hessian::GaussNewton)]
    pub hessian: Hessian,
    /// No progress bar and no table.
    #[arg(long)]
    pub quiet: bool,
    /// How the distributed robots talk: in one process, or one process per robot and a world
    /// process over zenoh.
    #[arg(long, value_enum, default_value_t = Transport::InProcess)]
    pub transport: Transport,
    /// What the distributed robots share: pose and last control (the paper's), or the
    /// predicted trajectory of their last solve.
    #[arg(long, value_enum, default_value_t = Share::Pose)]
    pub share: Share,
    /// Over zenoh, when the robots update: `lockstep` waits at every update for every message
    /// due (deterministic), `realtime` updates every 0.3 s of wall-clock time with the messages
    /// that have arrived.
    #[arg(long, value_enum, default_value_t = Timing::Lockstep)]
    pub timing: Timing,
    /// Over zenoh, the probability that a message between robots is lost.
    #[arg(long = "drop", value_name = "P", default_value_t = 0.0)]
    pub drop: f64,
    /// Seed of the message losses and of the measurement noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Standard deviation of the Gaussian noise on every component of the poses the
    /// controllers measure (m for x, y; rad for theta), seeded by --seed.
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0)]
    pub noise: f64,
    /// The fraction of the commanded speeds (v, omega) the plant's wheels deliver, e.g. 0.9.
    #[arg(long, value_name = "F", default_value_t = 1.0)]
    pub mismatch: f64,
    /// Soft distance and obstacle constraints (exact l1 penalty 1000, quadratic 100): the
    /// controllers keep solving when noise or mismatch make the hard ones infeasible (the
    /// paper's three robots).
    #[arg(long)]
    pub soft: bool,
    /// No collision, ever: the distance and obstacle constraints also hold at 3 points inside
    /// every interval, with margins for the path between them; the distributed robots keep to
    /// their side of separating lines computed from the shared plans (needs --share plan; the
    /// paper's three robots, Gauss-Newton Hessian).
    #[arg(long)]
    pub safe: bool,
    /// Over zenoh, latency added to every message, in milliseconds.
    #[arg(long = "delay", value_name = "MS", default_value_t = 0)]
    pub delay_ms: u64,
    /// Over zenoh, kill robot ROBOT's process at SECONDS and start it again (e.g. 2@5).
    #[arg(long, value_name = "ROBOT@SECONDS")]
    pub kill: Option<Kill>,
    /// Over zenoh, publish malformed and foreign messages on the run's keys (a test of their
    /// rejection).
    #[arg(long)]
    pub foreign: bool,
    /// Over zenoh, the endpoint the world listens on (default: a free port on loopback); robots
    /// on other machines connect to it.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
    /// Over zenoh, do not start the robot processes: print their command lines, to be run by
    /// hand on this machine or others.
    #[arg(long)]
    pub external_robots: bool,
}

impl Default for RunConfig {
    /// The command line without options (the defaults are clap's, written once above).
    fn default() -> Self {
        #[derive(clap::Parser)]
        struct Defaults {
            #[command(flatten)]
            config: RunConfig,
        }
        <Defaults as clap::Parser>::try_parse_from(["formation"])
            .map(|d| d.config)
            .expect("every option has a default")
    }
}

impl RunConfig {
    /// The disturbances of the run.
    pub fn disturbance(&self) -> Disturbance {
        Disturbance {
            noise: self.noise,
            mismatch: self.mismatch,
            seed: self.seed,
        }
    }

    /// The latency added to every message received over zenoh.
    pub fn delay(&self) -> Duration {
        Duration::from_millis(self.delay_ms)
    }

    /// The configuration of one controller's run: `controller` is `kind` alone.
    pub fn for_controller(&self, kind: ControllerKind) -> Self {
        Self {
            controller: kind.into(),
            ..self.clone()
        }
    }

    /// Checks that the options are in range and fit together; the error names the option and
    /// says what to do instead. Every part of the crate that runs a configuration calls this
    /// first ([`crate::sim::simulate`] for the one controller it runs, [`crate::net::run`] as
    /// a run over zenoh).
    pub fn validate(&self) -> Result<(), Error> {
        self.disturbance().check()?;
        let three = self.robots == Robots::Three && !self.scaling;
        if self.soft && self.safe {
            return Err(Error::config(
                "safe",
                "no problem is declared both soft and safe: choose --soft or --safe",
            ));
        }
        if self.soft && !three {
            return Err(Error::config(
                "soft",
                "the soft problems are declared for the paper's three robots only",
            ));
        }
        if self.hessian == Hessian::Exact && !three {
            return Err(Error::config(
                "hessian",
                "only the paper's three-robot problems declare the exact Hessian: use \
                 --hessian gauss-newton",
            ));
        }
        if self.safe {
            self.validate_safe(three)?;
        }
        if self.transport == Transport::Zenoh {
            self.validate_zenoh()?;
        }
        Ok(())
    }

    fn validate_safe(&self, three: bool) -> Result<(), Error> {
        if !three {
            return Err(Error::config(
                "safe",
                "the safe problems are declared for the paper's three robots only",
            ));
        }
        if self.hessian == Hessian::Exact {
            return Err(Error::config(
                "safe",
                "the safe problems declare no exact Hessian: use --hessian gauss-newton",
            ));
        }
        if self.controller != Controllers::Centralized && self.share != Share::Plan {
            return Err(Error::config(
                "safe",
                "the distributed robots are kept apart by lines computed from their shared \
                 plans: add --share plan (or run --controller centralized)",
            ));
        }
        Ok(())
    }

    fn validate_zenoh(&self) -> Result<(), Error> {
        if self.controller != Controllers::Distributed || self.scaling {
            return Err(Error::config(
                "transport",
                "zenoh runs the distributed controller only: add --controller distributed",
            ));
        }
        if !(0.0..=1.0).contains(&self.drop) {
            return Err(Error::config(
                "drop",
                format!("{} is not a probability in [0, 1]", self.drop),
            ));
        }
        if let Some(kill) = self.kill {
            if self.external_robots {
                return Err(Error::config(
                    "kill",
                    "needs robot processes started by the world",
                ));
            }
            let k = self.robots.count();
            if kill.robot > k {
                return Err(Error::config(
                    "kill",
                    format!("{kill}: there are {k} robots"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_paper_s_run() {
        let c = RunConfig::default();
        assert_eq!(c.controller, Controllers::Both);
        assert_eq!(
            (c.mode, c.robots, c.updates),
            (Mode::Sqp, Robots::Three, UPDATES)
        );
        assert_eq!(
            (c.guess, c.hessian, c.share),
            (Guess::Line, Hessian::GaussNewton, Share::Pose)
        );
        assert!(c.disturbance().is_none() && !c.soft && !c.safe && !c.scaling);
        assert_eq!(c.out, PathBuf::from("out"));
        assert!(c.validate().is_ok());
    }

    #[test]
    fn json_round_trips_and_missing_fields_take_the_defaults() {
        let c = RunConfig {
            controller: Controllers::Distributed,
            transport: Transport::Zenoh,
            share: Share::Plan,
            timing: Timing::Realtime,
            kill: Some(Kill {
                robot: 2,
                seconds: 1.5,
            }),
            delay_ms: 30,
            listen: Some("tcp/127.0.0.1:7447".into()),
            ..Default::default()
        };
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<RunConfig>(&json).unwrap(), c);
        let partial: RunConfig = serde_json::from_str(r#"{"updates": 7}"#).unwrap();
        assert_eq!(
            partial,
            RunConfig {
                updates: 7,
                ..Default::default()
            }
        );
        assert!(serde_json::from_str::<RunConfig>(r#"{"update": 7}"#).is_err());
    }

    #[test]
    fn options_that_do_not_fit_are_refused_by_name() {
        let d = RunConfig::default();
        let refused = |c: RunConfig, says: &str| {
            let e = c.validate().expect_err(says).to_string();
            assert!(e.contains(says), "{e}");
        };
        refused(
            RunConfig {
                noise: -0.1,
                ..d.clone()
            },
            "--noise",
        );
        refused(
            RunConfig {
                mismatch: 0.0,
                ..d.clone()
            },
            "--mismatch",
        );
        refused(
            RunConfig {
                soft: true,
                safe: true,
                ..d.clone()
            },
            "--soft or --safe",
        );
        refused(
            RunConfig {
                soft: true,
                robots: Robots::Six,
                ..d.clone()
            },
            "three robots",
        );
        refused(
            RunConfig {
                safe: true,
                ..d.clone()
            },
            "--share plan",
        );
        refused(
            RunConfig {
                hessian: Hessian::Exact,
                robots: Robots::Ten,
                ..d.clone()
            },
            "gauss-newton",
        );
        let zenoh = RunConfig {
            transport: Transport::Zenoh,
            controller: Controllers::Distributed,
            ..d.clone()
        };
        assert!(zenoh.validate().is_ok());
        refused(
            RunConfig {
                controller: Controllers::Both,
                ..zenoh.clone()
            },
            "--controller distributed",
        );
        refused(
            RunConfig {
                drop: 1.5,
                ..zenoh.clone()
            },
            "--drop",
        );
        let kill = Some(Kill {
            robot: 4,
            seconds: 1.0,
        });
        refused(
            RunConfig {
                kill,
                ..zenoh.clone()
            },
            "there are 3 robots",
        );
        let kill = Some(Kill {
            robot: 1,
            seconds: 1.0,
        });
        refused(
            RunConfig {
                kill,
                external_robots: true,
                ..zenoh
            },
            "started by the world",
        );
        // The centralized controller shares nothing: --safe alone is enough.
        let c = RunConfig {
            safe: true,
            controller: Controllers::Centralized,
            ..d
        };
        assert!(c.validate().is_ok());
    }
}
