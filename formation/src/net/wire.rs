//! What the world and the robots say to each other over zenoh, as JSON, and the checks every
//! received message passes before it is used. A message that fails them (not JSON, another
//! run's, a robot index or a length that does not fit, a non-finite number) is counted as
//! rejected and otherwise ignored.

use crate::scenario::N;
use crate::sim::{Input, Pose};
use serde::{Deserialize, Serialize};
use std::time::{SystemTime, UNIX_EPOCH};

/// The world's message at every sample: every robot's measured pose and the controls applied
/// over the last interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WorldMsg {
    /// The run this message belongs to.
    pub(crate) run: u64,
    /// The sample `j`: the poses are those at `t = j DT`.
    pub(crate) seq: usize,
    /// Poses of robots `0..K`.
    pub(crate) poses: Vec<Pose>,
    /// Controls applied over `[(j - 1) DT, j DT)` (zero at `j = 0`).
    pub(crate) last: Vec<Input>,
    /// Robots whose process is down (killed, not yet back).
    pub(crate) down: Vec<bool>,
    /// The run is over: robots exit.
    pub(crate) done: bool,
    /// Wall-clock time of publication, ns since the Unix epoch.
    pub(crate) sent_ns: u64,
}

/// One robot's solve, as it reports it to the world (enough to rebuild the update's record).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolveSummary {
    /// Wall-clock time of the robot's update, ns.
    pub(crate) time_ns: u64,
    /// SQP iterations (0 if the solve failed).
    pub(crate) iterations: usize,
    /// KKT residual of the solution (0 if the solve failed).
    pub(crate) kkt: f64,
    /// The objective the record sums (the report's, or the solver's iterate after a failure).
    pub(crate) objective: f64,
    /// The solver's error, when the solve failed and the shifted plan was applied.
    pub(crate) failed: Option<String>,
    /// The status, when the solve returned without converging.
    pub(crate) unconverged: Option<String>,
    /// The solve found its problem infeasible (and the shifted plan was applied).
    #[serde(default)]
    pub(crate) infeasible: bool,
    /// The largest slack of a soft constraint in the solution (0 if the solve failed).
    #[serde(default)]
    pub(crate) max_slack: f64,
}

/// What a robot publishes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) enum RobotMsg {
    /// The process is up and subscribed (sent until the first world message arrives).
    Hello {
        /// The run.
        run: u64,
        /// The robot's index.
        robot: usize,
        /// Publication time, ns since the Unix epoch.
        sent_ns: u64,
    },
    /// The result of one update.
    Step(Box<StepMsg>),
    /// The process leaves at the end of the run, with its final message statistics.
    Bye {
        /// The run.
        run: u64,
        /// The robot's index.
        robot: usize,
        /// What the robot sent and received.
        stats: super::stats::MessageStats,
        /// Publication time, ns since the Unix epoch.
        sent_ns: u64,
    },
}

/// One robot's update: its control, its plan (what `--share plan` shares), and its solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StepMsg {
    /// The run.
    pub(crate) run: u64,
    /// The robot's index.
    pub(crate) robot: usize,
    /// The world sample this update answers.
    pub(crate) seq: usize,
    /// Whether this is the first update of the process (a restarted robot rejoins).
    pub(crate) fresh: bool,
    /// The control to apply over `[seq DT, (seq + 1) DT)`.
    pub(crate) u: Input,
    /// The predicted poses at stages `0..=N` from `seq DT`.
    pub(crate) plan_x: Vec<Pose>,
    /// The planned controls at stages `0..N`.
    pub(crate) plan_u: Vec<Input>,
    /// The solve.
    pub(crate) solve: SolveSummary,
    /// The robot's message statistics so far.
    pub(crate) stats: super::stats::MessageStats,
    /// Publication time, ns since the Unix epoch.
    pub(crate) sent_ns: u64,
}

/// Nanoseconds since the Unix epoch (wall clock: comparable between processes of one machine,
/// and between machines whose clocks are synchronised).
pub(crate) fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

fn finite<'a>(mut values: impl Iterator<Item = &'a f64>) -> bool {
    values.all(|v| v.is_finite())
}

/// A world message of run `run` with `k` robots, or `None` if the bytes are not one.
pub(crate) fn decode_world(bytes: &[u8], run: u64, k: usize) -> Option<WorldMsg> {
    let m: WorldMsg = serde_json::from_slice(bytes).ok()?;
    let ok = m.run == run
        && m.poses.len() == k
        && m.last.len() == k
        && m.down.len() == k
        && finite(m.poses.iter().flatten())
        && finite(m.last.iter().flatten());
    ok.then_some(m)
}

/// A robot message of run `run` from one of `k` robots, or `None` if the bytes are not one.
pub(crate) fn decode_robot(bytes: &[u8], run: u64, k: usize) -> Option<RobotMsg> {
    let m: RobotMsg = serde_json::from_slice(bytes).ok()?;
    let ok = match &m {
        RobotMsg::Hello { run: r, robot, .. } | RobotMsg::Bye { run: r, robot, .. } => {
            *r == run && *robot < k
        }
        RobotMsg::Step(s) => {
            s.run == run
                && s.robot < k
                && s.plan_x.len() == N + 1
                && s.plan_u.len() == N
                && finite(s.u.iter())
                && finite(s.plan_x.iter().flatten())
                && finite(s.plan_u.iter().flatten())
        }
    };
    ok.then_some(m)
}

/// Whether the message of `from` at sample `seq` is lost on its way to `to`, with probability
/// `p`: a hash of the seed and the three numbers, so every process decides alike and a run is
/// reproducible.
pub(crate) fn lost(seed: u64, p: f64, from: usize, to: usize, seq: usize) -> bool {
    p > 0.0 && crate::random::unit(seed, from, to, seq) < p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> WorldMsg {
        WorldMsg {
            run: 7,
            seq: 3,
            poses: vec![[1.0, 2.0, 0.1]; 3],
            last: vec![[0.1, 0.0]; 3],
            down: vec![false; 3],
            done: false,
            sent_ns: 1,
        }
    }

    #[test]
    fn a_world_message_round_trips_exactly() {
        let mut w = world();
        w.poses[1] = [0.1 + 0.2, 1.0 / 3.0, -1e-300];
        let bytes = serde_json::to_vec(&w).unwrap();
        assert_eq!(decode_world(&bytes, 7, 3), Some(w));
    }

    #[test]
    fn malformed_and_foreign_messages_are_rejected() {
        let ok = serde_json::to_vec(&world()).unwrap();
        assert!(decode_world(&ok, 7, 3).is_some());
        assert!(decode_world(&ok, 8, 3).is_none(), "another run");
        assert!(decode_world(&ok, 7, 4).is_none(), "another fleet size");
        assert!(decode_world(b"not json", 7, 3).is_none());
        assert!(
            decode_world(&ok[..ok.len() - 3], 7, 3).is_none(),
            "truncated"
        );
        let hello = serde_json::to_vec(&RobotMsg::Hello {
            run: 7,
            robot: 3,
            sent_ns: 0,
        })
        .unwrap();
        assert!(
            decode_robot(&hello, 7, 3).is_none(),
            "robot index out of range"
        );
        assert!(decode_robot(&hello, 7, 4).is_some());
        assert!(
            decode_world(&hello, 7, 3).is_none(),
            "a robot's message on the world key"
        );
        let text = String::from_utf8(ok).unwrap().replace("0.1", "NaN");
        assert!(decode_world(text.as_bytes(), 7, 3).is_none(), "not finite");
    }

    #[test]
    fn losses_follow_the_probability_and_the_seed() {
        let n = 20_000;
        let count = |seed, p| (0..n).filter(|&j| lost(seed, p, 1, 2, j)).count();
        for p in [0.1, 0.5] {
            let c = count(3, p) as f64 / n as f64;
            assert!((c - p).abs() < 0.02, "p = {p}: {c}");
        }
        assert_eq!(count(3, 0.0), 0);
        assert_eq!(count(3, 1.0), n);
        let a: Vec<bool> = (0..64).map(|j| lost(1, 0.5, 0, 1, j)).collect();
        let b: Vec<bool> = (0..64).map(|j| lost(2, 0.5, 0, 1, j)).collect();
        assert_ne!(a, b, "another seed, other losses");
        assert_eq!(
            a,
            (0..64).map(|j| lost(1, 0.5, 0, 1, j)).collect::<Vec<_>>()
        );
    }
}
