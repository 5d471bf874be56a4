//! One robot's process: subscribes to the world's samples (and the others' plans), solves its
//! own problem at every sample, publishes its control and plan.

use super::wire::{self, RobotMsg, SolveSummary, StepMsg, WorldMsg};
use super::{MessageStats, NetError, PATIENCE, REPEAT, Share, Timing, open, zerr};
use crate::problems::Robots;
use crate::scenario::N;
use crate::sim::{self, Guess, Hessian, Input, Mode, Pose, is_infeasible, predict};
use ocp_runtime::SolveStatus;
use std::collections::VecDeque;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// What a robot process is told by the world that starts it.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotArgs {
    /// The robot's index, 0-based.
    pub index: usize,
    /// The fleet size.
    pub robots: Robots,
    /// The world's endpoint.
    pub connect: String,
    /// The endpoint this robot listens on (for the other robots).
    pub listen: String,
    /// The run's key prefix.
    pub prefix: String,
    /// The run's id.
    pub run: u64,
    /// What the robots share.
    pub share: Share,
    /// Lockstep or real time.
    pub timing: Timing,
    /// Full SQP or RTI after the first update.
    pub mode: Mode,
    /// State guess of the first update.
    pub guess: Guess,
    /// QP Hessian of full SQP.
    pub hessian: Hessian,
    /// Loss probability of neighbour messages.
    pub drop: f64,
    /// Seed of the losses.
    pub seed: u64,
    /// Latency added to every received message.
    pub delay: Duration,
    /// Soft distance and obstacle constraints.
    pub soft: bool,
    /// Separating lines from the shared plans and constraints between the samples
    /// ([`RobotSafe`](crate::problems::RobotSafe); needs [`Share::Plan`]).
    pub safe: bool,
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

struct Robot<'a> {
    a: &'a RobotArgs,
    k: usize,
    stats: MessageStats,
    queue: VecDeque<(Instant, Held)>,
    worlds: VecDeque<WorldMsg>,
    neighbours: Vec<Neighbour>,
}

impl Robot<'_> {
    /// Takes in one sample from the subscriber: decodes it, counts it, and queues it until
    /// its delay has passed.
    fn take(&mut self, key: &str, bytes: &[u8]) {
        let a = self.a;
        let world_key = format!("{}/world", a.prefix);
        let held = if key == world_key {
            match wire::decode_world(bytes, a.run, self.k) {
                Some(w) => {
                    let sent = w.sent_ns;
                    Some((sent, Held::World(w)))
                }
                None => None,
            }
        } else {
            match wire::decode_robot(bytes, a.run, self.k) {
                Some(RobotMsg::Step(s)) if s.robot != a.index => {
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
                self.stats
                    .received(latency_ns * 1e-6 + a.delay.as_secs_f64() * 1e3);
                self.queue.push_back((Instant::now() + a.delay, h));
            }
            None => self.stats.rejected += 1,
        }
    }

    /// Moves the messages whose delay has passed to where they are used.
    fn deliver(&mut self) {
        let now = Instant::now();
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
                    if wire::lost(self.a.seed, self.a.drop, m, self.a.index, seq) {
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
        match (plan, self.a.share) {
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
}

/// Runs robot `a.index`'s process until the world says the run is over.
pub fn robot(a: &RobotArgs) -> Result<(), NetError> {
    let k = a.robots.count();
    let variant = sim::Variant::of(a.soft, a.safe)?;
    if a.safe {
        sim::check_safe_share(a.share)?;
    }
    let mut ctl =
        sim::robot_controller_with(a.robots, a.index, a.mode, a.guess, a.hessian, variant)?;
    let session = open(&a.listen, Some(&a.connect))?;
    let sub = session
        .declare_subscriber(format!("{}/**", a.prefix))
        .wait()
        .map_err(zerr)?;
    let publisher = session
        .declare_publisher(format!("{}/robot/{}", a.prefix, a.index))
        .wait()
        .map_err(zerr)?;
    let mut r = Robot {
        a,
        k,
        stats: MessageStats::default(),
        queue: VecDeque::new(),
        worlds: VecDeque::new(),
        neighbours: vec![Neighbour::default(); k],
    };
    let put = |r: &mut Robot, msg: &RobotMsg| -> Result<(), NetError> {
        let bytes = serde_json::to_vec(msg).map_err(zerr)?;
        r.stats.sent += 1;
        publisher.put(bytes).wait().map_err(zerr)
    };
    let hello = || RobotMsg::Hello {
        run: a.run,
        robot: a.index,
        sent_ns: wire::now_ns(),
    };
    let mut answer: RobotMsg = hello();
    put(&mut r, &answer)?;
    let mut repeated = Instant::now();
    let mut handled: Option<usize> = None;
    let mut prev_down: Option<Vec<bool>> = None;
    let mut fresh = a.fresh;
    loop {
        // The next sample to answer: the oldest new one in lockstep, the newest in real time.
        let w = loop {
            r.deliver();
            while r
                .worlds
                .front()
                .is_some_and(|w| handled.is_some_and(|h| w.seq <= h) && !w.done)
            {
                r.worlds.pop_front();
            }
            if a.timing == Timing::Realtime && r.worlds.len() > 1 {
                r.stats.late += (r.worlds.len() - 1) as u64;
                r.worlds.drain(..r.worlds.len() - 1);
            }
            if let Some(w) = r.worlds.pop_front() {
                break w;
            }
            let repeat = matches!(answer, RobotMsg::Hello { .. }) || a.timing == Timing::Lockstep;
            if repeat && repeated.elapsed() >= REPEAT {
                // Republished while unanswered: the world may not have had it (a late
                // declaration, a restart); a world sample repeated is answered once.
                answer = match answer {
                    RobotMsg::Hello { .. } => hello(),
                    RobotMsg::Step(mut s) => {
                        s.sent_ns = wire::now_ns();
                        s.stats = r.stats.clone();
                        RobotMsg::Step(s)
                    }
                    other => other,
                };
                put(&mut r, &answer)?;
                repeated = Instant::now();
            }
            if let Some(s) = sub.recv_timeout(Duration::from_millis(5)).map_err(zerr)? {
                let bytes = s.payload().to_bytes();
                r.take(s.key_expr().as_str(), &bytes);
            }
        };
        if w.done {
            break;
        }
        let j = w.seq;
        for m in (0..k).filter(|&m| m != a.index) {
            // The sample's neighbour part: pose and last control (lost like a message).
            if wire::lost(a.seed, a.drop, k + m, a.index, j) {
                r.stats.dropped += 1;
            } else {
                r.neighbours[m].pose = (j, w.poses[m], w.last[m]);
            }
        }
        if a.share == Share::Plan && a.timing == Timing::Lockstep && j > 0 {
            // Every plan of the last update from robots that were up then and are up now.
            if let Some(prev) = &prev_down {
                let start = Instant::now();
                let due = |r: &Robot, m: usize| {
                    m != a.index
                        && !prev[m]
                        && !w.down[m]
                        && r.neighbours[m].seen.is_none_or(|s| s + 1 < j)
                };
                while (0..k).any(|m| due(&r, m)) {
                    if start.elapsed() > PATIENCE {
                        r.stats.late += (0..k).filter(|&m| due(&r, m)).count() as u64;
                        break;
                    }
                    if let Some(s) = sub.recv_timeout(Duration::from_millis(5)).map_err(zerr)? {
                        let bytes = s.payload().to_bytes();
                        r.take(s.key_expr().as_str(), &bytes);
                    }
                    r.deliver();
                }
            }
        }
        // This robot's own position as the others predict it (a safe robot's lines): its plan
        // of the last update shifted by one, or its pose held before it has one.
        let own: Vec<[f64; 2]> = (0..=N)
            .map(|kk| match handled {
                Some(h) if a.share == Share::Plan && h + 1 == j => {
                    let x = ctl.plan().0[(kk + 1).min(N)];
                    [x[0], x[1]]
                }
                _ => predict(&w.poses[a.index], &w.last[a.index], kk),
            })
            .collect();
        let step = ctl.step(&w.poses[a.index], &|kk, m| {
            if m == a.index {
                own[kk]
            } else {
                r.predicted(j, kk, m)
            }
        });
        let (plan_x, plan_u) = ctl.plan();
        let infeasible = is_infeasible(&step.step.report);
        let solve = match &step.step.report {
            Ok(rep) => SolveSummary {
                time_ns: step.step.time.as_nanos() as u64,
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
                time_ns: step.step.time.as_nanos() as u64,
                objective: step.objective,
                failed: Some(e.to_string()),
                infeasible,
                ..Default::default()
            },
        };
        answer = RobotMsg::Step(Box::new(StepMsg {
            run: a.run,
            robot: a.index,
            seq: j,
            fresh,
            u: step.step.u,
            plan_x: plan_x.to_vec(),
            plan_u: plan_u.to_vec(),
            solve,
            stats: r.stats.clone(),
            sent_ns: wire::now_ns(),
        }));
        put(&mut r, &answer)?;
        repeated = Instant::now();
        fresh = false;
        handled = Some(j);
        prev_down = Some(w.down.clone());
    }
    let bye = RobotMsg::Bye {
        run: a.run,
        robot: a.index,
        stats: r.stats.clone(),
        sent_ns: wire::now_ns(),
    };
    for _ in 0..3 {
        put(&mut r, &bye)?;
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(sub);
    session.close().wait().map_err(zerr)
}
