//! One robot's process: subscribes to the world's samples (and the others' plans), solves its
//! own problem at every sample, publishes its control and plan.

use super::link::{PATIENCE, REPEAT, Sub, open};
use super::stats::MessageStats;
use super::wire::{self, RobotMsg, SolveSummary, StepMsg, WorldMsg};
use crate::config::{ControllerKind, RunConfig, Share, Timing};
use crate::error::Error;
use crate::scenario::N;
use crate::sim::{self, Input, OneRobot, Pose, RobotStep, is_infeasible, predict};
use ocp_runtime::SolveStatus;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// What a robot process is told by the world that starts it (`formation robot --config
/// <JSON>`): the run's configuration and its own place in the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// The run's configuration, as the world has it.
    pub run: RunConfig,
    /// The robot's index, 0-based.
    pub index: usize,
    /// The world's endpoint.
    pub connect: String,
    /// The endpoint this robot listens on (for the other robots).
    pub listen: String,
    /// The run's key prefix.
    pub prefix: String,
    /// The run's id.
    pub run_id: u64,
    /// Whether the process replaces a killed one.
    pub fresh: bool,
}

/// What this robot knows of another.
#[derive(Clone, Debug, Default)]
struct Neighbour {
    /// The sample of the last pose information, the pose and the control applied before it.
    pose: (usize, Pose, Input),
    /// The last plans received (a few), with the update that made each.
    plans: VecDeque<(usize, Vec<Pose>)>,
    /// The newest update whose plan arrived (lost or not).
    seen: Option<usize>,
}

/// A received message, held until its added delay has passed.
enum Held {
    World(WorldMsg),
    Plan(usize, usize, Vec<Pose>),
}

/// The robot process's state between samples.
struct Robot<'a> {
    c: &'a RobotConfig,
    k: usize,
    sub: &'a Sub,
    publisher: &'a zenoh::pubsub::Publisher<'a>,
    stats: MessageStats,
    queue: VecDeque<(Instant, Held)>,
    worlds: VecDeque<WorldMsg>,
    neighbours: Vec<Neighbour>,
    /// The message this robot answers with until the next sample: its hello, then its update.
    answer: RobotMsg,
    /// When `answer` was last published.
    repeated: Instant,
    /// The last sample answered.
    handled: Option<usize>,
    /// Which robots were down at the last sample answered.
    prev_down: Option<Vec<bool>>,
    /// Whether the next update is this process's first after a restart.
    fresh: bool,
}

impl Robot<'_> {
    fn hello(&self) -> RobotMsg {
        RobotMsg::Hello {
            run: self.c.run_id,
            robot: self.c.index,
            sent_ns: wire::now_ns(),
        }
    }

    /// Publishes `msg`.
    fn put(&mut self, msg: &RobotMsg) -> Result<(), Error> {
        let bytes = serde_json::to_vec(msg).map_err(Error::zenoh)?;
        self.stats.sent += 1;
        self.publisher.put(bytes).wait().map_err(Error::zenoh)
    }

    /// Waits up to 5 ms for one sample from the subscriber and takes it in.
    fn receive(&mut self) -> Result<(), Error> {
        let wait = Duration::from_millis(5);
        if let Some(s) = self.sub.recv_timeout(wait).map_err(Error::zenoh)? {
            let bytes = s.payload().to_bytes();
            self.take(s.key_expr().as_str(), &bytes);
        }
        Ok(())
    }

    /// Takes in one sample from the subscriber: decodes it, counts it, and queues it until
    /// its delay has passed.
    fn take(&mut self, key: &str, bytes: &[u8]) {
        let c = self.c;
        let held = if key == format!("{}/world", c.prefix) {
            wire::decode_world(bytes, c.run_id, self.k).map(|w| (w.sent_ns, Held::World(w)))
        } else {
            match wire::decode_robot(bytes, c.run_id, self.k) {
                Some(RobotMsg::Step(s)) if s.robot != c.index => {
                    Some((s.sent_ns, Held::Plan(s.robot, s.seq, s.plan_x)))
                }
                // Its own messages and the others' hellos and goodbyes: nothing to use.
                Some(_) => return,
                None => None,
            }
        };
        match held {
            Some((sent, h)) => {
                let latency_ns = wire::now_ns().saturating_sub(sent) as f64;
                let delay = c.run.delay();
                self.stats
                    .received(latency_ns * 1e-6 + delay.as_secs_f64() * 1e3);
                self.queue.push_back((Instant::now() + delay, h));
            }
            None => self.stats.rejected += 1,
        }
    }

    /// Moves the messages whose delay has passed to where they are used.
    fn deliver(&mut self) {
        let now = Instant::now();
        let (seed, drop) = (self.c.run.seed, self.c.run.drop);
        while self.queue.front().is_some_and(|(due, _)| *due <= now) {
            let Some((_, h)) = self.queue.pop_front() else {
                break;
            };
            match h {
                Held::World(w) => self.worlds.push_back(w),
                Held::Plan(m, seq, plan) => {
                    let n = &mut self.neighbours[m];
                    if n.seen.is_some_and(|s| s >= seq) {
                        continue;
                    }
                    n.seen = Some(seq);
                    if wire::lost(seed, drop, m, self.c.index, seq) {
                        self.stats.dropped += 1;
                    } else {
                        n.plans.push_back((seq, plan));
                        if n.plans.len() > 3 {
                            n.plans.pop_front();
                        }
                    }
                }
            }
        }
    }

    /// Robot `m`'s predicted position at stage `k` of update `j`.
    fn predicted(&self, j: usize, k: usize, m: usize) -> [f64; 2] {
        let n = &self.neighbours[m];
        // The newest plan made before this update (a neighbour may already have answered it:
        // all robots solve from the same information, as in the Jacobi scheme).
        let plan = n.plans.iter().rev().find(|(s, _)| *s < j);
        match (plan, self.c.run.share) {
            (Some((s, plan)), Share::Plan) => {
                let p = plan[(j - s + k).min(N)];
                [p[0], p[1]]
            }
            _ => {
                let (s, pose, last) = n.pose;
                predict(&pose, &last, j.saturating_sub(s) + k)
            }
        }
    }

    /// The next sample to answer: the oldest new one in lockstep, the newest in real time.
    /// Meanwhile the unanswered message is published again every [`REPEAT`].
    fn next_sample(&mut self) -> Result<WorldMsg, Error> {
        let timing = self.c.run.timing;
        loop {
            self.deliver();
            let handled = self.handled;
            while self
                .worlds
                .front()
                .is_some_and(|w| handled.is_some_and(|h| w.seq <= h) && !w.done)
            {
                self.worlds.pop_front();
            }
            if timing == Timing::Realtime && self.worlds.len() > 1 {
                self.stats.late += (self.worlds.len() - 1) as u64;
                self.worlds.drain(..self.worlds.len() - 1);
            }
            if let Some(w) = self.worlds.pop_front() {
                return Ok(w);
            }
            let repeat =
                matches!(self.answer, RobotMsg::Hello { .. }) || timing == Timing::Lockstep;
            if repeat && self.repeated.elapsed() >= REPEAT {
                // Republished while unanswered: the world may not have had it (a late
                // declaration, a restart); a world sample repeated is answered once.
                let hello = self.hello();
                self.answer = match std::mem::replace(&mut self.answer, hello.clone()) {
                    RobotMsg::Hello { .. } => hello,
                    RobotMsg::Step(mut s) => {
                        s.sent_ns = wire::now_ns();
                        s.stats = self.stats.clone();
                        RobotMsg::Step(s)
                    }
                    other => other,
                };
                let answer = self.answer.clone();
                self.put(&answer)?;
                self.repeated = Instant::now();
            }
            self.receive()?;
        }
    }

    /// Takes in the sample's neighbour part (pose and last control, lost like a message), and
    /// in lockstep with shared plans waits for every plan of the last update from the robots
    /// that were up then and are up now.
    fn take_sample(&mut self, w: &WorldMsg) -> Result<(), Error> {
        let (c, k, j) = (self.c, self.k, w.seq);
        for m in (0..k).filter(|&m| m != c.index) {
            if wire::lost(c.run.seed, c.run.drop, k + m, c.index, j) {
                self.stats.dropped += 1;
            } else {
                self.neighbours[m].pose = (j, w.poses[m], w.last[m]);
            }
        }
        let lockstep_plans = c.run.share == Share::Plan && c.run.timing == Timing::Lockstep;
        let Some(prev) = self.prev_down.clone().filter(|_| lockstep_plans && j > 0) else {
            return Ok(());
        };
        let start = Instant::now();
        let due = |r: &Self, m: usize| {
            m != c.index && !prev[m] && !w.down[m] && r.neighbours[m].seen.is_none_or(|s| s + 1 < j)
        };
        while (0..k).any(|m| due(self, m)) {
            if start.elapsed() > PATIENCE {
                self.stats.late += (0..k).filter(|&m| due(self, m)).count() as u64;
                break;
            }
            self.receive()?;
            self.deliver();
        }
        Ok(())
    }

    /// Solves this robot's update of sample `w` and publishes it.
    fn answer(&mut self, ctl: &mut OneRobot, w: &WorldMsg) -> Result<(), Error> {
        let (c, j) = (self.c, w.seq);
        // This robot's own position as the others predict it (a safe robot's lines): its plan
        // of the last update shifted by one, or its pose held before it has one.
        let own: Vec<[f64; 2]> = (0..=N)
            .map(|kk| match self.handled {
                Some(h) if c.run.share == Share::Plan && h + 1 == j => {
                    let x = ctl.planned_pose((kk + 1).min(N));
                    [x[0], x[1]]
                }
                _ => predict(&w.poses[c.index], &w.last[c.index], kk),
            })
            .collect();
        let step = ctl.step(&w.poses[c.index], &|kk, m| {
            if m == c.index {
                own[kk]
            } else {
                self.predicted(j, kk, m)
            }
        });
        let (plan_x, plan_u) = ctl.plan();
        self.answer = RobotMsg::Step(Box::new(StepMsg {
            run: c.run_id,
            robot: c.index,
            seq: j,
            fresh: self.fresh,
            u: step.u,
            plan_x,
            plan_u,
            solve: summary(&step),
            stats: self.stats.clone(),
            sent_ns: wire::now_ns(),
        }));
        let answer = self.answer.clone();
        self.put(&answer)?;
        self.repeated = Instant::now();
        self.fresh = false;
        self.handled = Some(j);
        self.prev_down = Some(w.down.clone());
        Ok(())
    }
}

/// What the world needs to know of one robot's solve.
fn summary(step: &RobotStep) -> SolveSummary {
    let infeasible = is_infeasible(&step.step.report);
    let time_ns = step.step.time.as_nanos() as u64;
    match &step.step.report {
        Ok(rep) => SolveSummary {
            time_ns,
            iterations: rep.iterations,
            kkt: rep.kkt.max(),
            max_slack: rep.max_slack,
            objective: rep.objective,
            failed: None,
            unconverged: matches!(
                rep.status,
                SolveStatus::IterationLimit | SolveStatus::Infeasible
            )
            .then(|| format!("{:?} after {} iterations", rep.status, rep.iterations)),
            infeasible,
        },
        Err(e) => SolveSummary {
            time_ns,
            objective: step.objective,
            failed: Some(e.to_string()),
            infeasible,
            ..Default::default()
        },
    }
}

/// Runs robot `c.index`'s process until the world says the run is over.
pub fn robot(c: &RobotConfig) -> Result<(), Error> {
    let k = c.run.robots.count();
    let run = c.run.for_controller(ControllerKind::Distributed);
    run.validate()?;
    let mut ctl = sim::robot_controller(&run, c.index)?;
    let session = open(&c.listen, Some(&c.connect))?;
    let sub = session
        .declare_subscriber(format!("{}/**", c.prefix))
        .wait()
        .map_err(Error::zenoh)?;
    // Its own messages stay out of its own subscriber: a put delivered locally waits for room
    // in the subscriber's queue, which only this thread drains, so a solve long enough to fill
    // it with the others' messages would leave the put waiting for ever.
    let publisher = session
        .declare_publisher(format!("{}/robot/{}", c.prefix, c.index))
        .allowed_destination(zenoh::sample::Locality::Remote)
        .wait()
        .map_err(Error::zenoh)?;
    let mut r = Robot {
        c,
        k,
        sub: &sub,
        publisher: &publisher,
        stats: MessageStats::default(),
        queue: VecDeque::new(),
        worlds: VecDeque::new(),
        neighbours: vec![Neighbour::default(); k],
        answer: RobotMsg::Bye {
            run: c.run_id,
            robot: c.index,
            stats: MessageStats::default(),
            sent_ns: 0,
        },
        repeated: Instant::now(),
        handled: None,
        prev_down: None,
        fresh: c.fresh,
    };
    r.answer = r.hello();
    let hello = r.answer.clone();
    r.put(&hello)?;
    loop {
        let w = r.next_sample()?;
        if w.done {
            break;
        }
        r.take_sample(&w)?;
        r.answer(&mut ctl, &w)?;
    }
    let bye = RobotMsg::Bye {
        run: c.run_id,
        robot: c.index,
        stats: r.stats.clone(),
        sent_ns: wire::now_ns(),
    };
    for _ in 0..3 {
        r.put(&bye)?;
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(r);
    drop(sub);
    session.close().wait().map_err(Error::zenoh)
}
