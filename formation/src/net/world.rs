//! The world process: starts the robots, runs the exact plant, publishes the samples, applies
//! the controls, records the run.

use super::wire::{self, RobotMsg, SolveSummary, StepMsg, WorldMsg};
use super::{MessageStats, NetError, NetOptions, PATIENCE, REPEAT, Timing, open, zerr};
use crate::scenario::{DT, N};
use crate::sim::{ControllerKind, Disturbance, History, Input, Pose, UpdateRecord, plant};
use std::net::TcpListener;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// A free TCP port on loopback (the OS picks it; it is free again when the probe closes).
fn free_port() -> Result<u16, NetError> {
    let probe = TcpListener::bind("127.0.0.1:0").map_err(zerr)?;
    probe.local_addr().map(|a| a.port()).map_err(zerr)
}

/// A run id that differs between runs and between processes.
fn run_id() -> u64 {
    let t = wire::now_ns();
    t ^ (u64::from(std::process::id()) << 40) ^ (t >> 17).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

struct World<'a> {
    o: &'a NetOptions,
    k: usize,
    run: u64,
    prefix: String,
    connect: String,
    children: Vec<Child>,
    stats: MessageStats,
    /// The latest statistics of each robot process, and those of processes gone.
    robot_stats: Vec<MessageStats>,
    gone_stats: MessageStats,
    hello: Vec<bool>,
    down: Vec<bool>,
    steps: Vec<Option<StepMsg>>,
    plans: Vec<Vec<Input>>,
    byes: Vec<bool>,
}

impl World<'_> {
    /// The arguments of robot `i`'s process.
    fn robot_args(&self, i: usize, fresh: bool) -> Vec<String> {
        let o = self.o;
        let mut args: Vec<String> = [
            ("--robot-process", i.to_string()),
            ("--robots", o.robots.count().to_string()),
            ("--connect", self.connect.clone()),
            ("--prefix", self.prefix.clone()),
            ("--run-id", self.run.to_string()),
            ("--share", o.share.name().to_string()),
            ("--mode", o.mode.name().to_string()),
            ("--guess", o.guess.name().to_string()),
            ("--hessian", o.hessian.name().to_string()),
            ("--drop", o.drop.to_string()),
            ("--seed", o.seed.to_string()),
            ("--delay", o.delay.as_millis().to_string()),
        ]
        .into_iter()
        .flat_map(|(k, v)| [k.to_string(), v])
        .collect();
        args.push(format!("--{}", o.timing.name()));
        if o.soft {
            args.push("--soft".into());
        }
        if o.safe {
            args.push("--safe".into());
        }
        if fresh {
            args.push("--fresh".into());
        }
        args
    }

    fn spawn(&self, i: usize, fresh: bool) -> Result<Child, NetError> {
        Command::new(&self.o.exe)
            .args(self.robot_args(i, fresh))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|source| NetError::Spawn {
                exe: self.o.exe.clone(),
                source,
            })
    }

    /// Takes in one received sample: a robot's hello, update or goodbye.
    fn take(&mut self, bytes: &[u8], seq: usize) {
        let Some(m) = wire::decode_robot(bytes, self.run, self.k) else {
            self.stats.rejected += 1;
            return;
        };
        let sent = match &m {
            RobotMsg::Hello { sent_ns, .. } | RobotMsg::Bye { sent_ns, .. } => *sent_ns,
            RobotMsg::Step(s) => s.sent_ns,
        };
        let latency = wire::now_ns().saturating_sub(sent) as f64 * 1e-6;
        self.stats
            .received(latency + self.o.delay.as_secs_f64() * 1e3);
        match m {
            RobotMsg::Hello { robot, .. } => self.hello[robot] = true,
            RobotMsg::Bye { robot, stats, .. } => {
                self.robot_stats[robot] = stats;
                self.byes[robot] = true;
            }
            RobotMsg::Step(s) => {
                let i = s.robot;
                self.hello[i] = true;
                self.robot_stats[i] = s.stats.clone();
                if self.down[i] && s.fresh {
                    self.down[i] = false;
                }
                if s.seq == seq && !self.down[i] {
                    self.steps[i] = Some(*s);
                }
            }
        }
    }
}

/// The world of a distributed run over zenoh: starts the robot processes, runs the closed loop,
/// and returns its history and message statistics. `progress` is called after each update with
/// the number done.
pub fn run(
    o: &NetOptions,
    mut progress: impl FnMut(usize),
) -> Result<(History, MessageStats), NetError> {
    if !(0.0..=1.0).contains(&o.drop) {
        return Err(NetError::Options(format!(
            "--drop {}: a probability in [0, 1]",
            o.drop
        )));
    }
    let disturbance = Disturbance {
        noise: o.noise,
        mismatch: o.mismatch,
        seed: o.seed,
    };
    disturbance
        .check()
        .map_err(|e| NetError::Options(e.to_string()))?;
    if o.safe {
        crate::sim::check_safe_share(o.share).map_err(|e| NetError::Options(e.to_string()))?;
    }
    let k = o.robots.count();
    if o.external && o.kill.is_some() {
        return Err(NetError::Options(
            "--kill needs robot processes started by the world".into(),
        ));
    }
    if let Some(kill) = o.kill
        && kill.robot > k
    {
        return Err(NetError::Options(format!(
            "--kill {kill}: there are {k} robots"
        )));
    }
    let run = run_id();
    let listen = match &o.listen {
        Some(l) => l.clone(),
        None => format!("tcp/127.0.0.1:{}", free_port()?),
    };
    let session = open(&listen, None)?;
    let prefix = format!("formation/{run:016x}");
    let sub = session
        .declare_subscriber(format!("{prefix}/robot/*"))
        .wait()
        .map_err(zerr)?;
    let publisher = session
        .declare_publisher(format!("{prefix}/world"))
        .wait()
        .map_err(zerr)?;
    let mut w = World {
        o,
        k,
        run,
        connect: listen.replace("0.0.0.0", "127.0.0.1"),
        prefix: prefix.clone(),
        children: Vec::new(),
        stats: MessageStats::default(),
        robot_stats: vec![MessageStats::default(); k],
        gone_stats: MessageStats::default(),
        hello: vec![false; k],
        down: vec![false; k],
        steps: vec![None; k],
        plans: vec![vec![[0.0; 2]; N]; k],
        byes: vec![false; k],
    };
    let result = closed_loop(&mut w, &session, &sub, &publisher, &mut progress);
    // Whatever happened, no robot process outlives the world.
    for c in &mut w.children {
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline && c.try_wait().ok().flatten().is_none() {
            std::thread::sleep(Duration::from_millis(10));
        }
        if c.try_wait().ok().flatten().is_none() {
            let _ = c.kill();
        }
        let _ = c.wait();
    }
    let h = result?;
    let mut stats = w.stats.clone();
    stats.merge(&w.gone_stats);
    for s in &w.robot_stats {
        stats.merge(s);
    }
    Ok((h, stats))
}

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

fn closed_loop(
    w: &mut World,
    session: &zenoh::Session,
    sub: &Sub,
    publisher: &zenoh::pubsub::Publisher<'_>,
    progress: &mut impl FnMut(usize),
) -> Result<History, NetError> {
    let (o, k) = (w.o, w.k);
    let scenario = o.robots.scenario();
    for i in 0..k {
        if o.external {
            // Started by hand, on this machine or another (then with the world's host in
            // `--connect` and `--robot-listen tcp/0.0.0.0:0`).
            eprintln!(
                "robot {}: formation {}",
                i + 1,
                w.robot_args(i, false).join(" ")
            );
        } else {
            let c = w.spawn(i, false)?;
            w.children.push(c);
        }
    }
    let recv = |w: &mut World, until: Instant, seq: usize| -> Result<(), NetError> {
        let wait = until.saturating_duration_since(Instant::now());
        if let Some(s) = sub.recv_timeout(wait).map_err(zerr)? {
            w.take(&s.payload().to_bytes(), seq);
        }
        Ok(())
    };
    // Every robot up and subscribed.
    let start = Instant::now();
    while w.hello.iter().any(|h| !h) {
        if start.elapsed() > PATIENCE {
            return Err(NetError::Timeout("robot processes never said hello".into()));
        }
        if let Some((i, status)) = w
            .children
            .iter_mut()
            .enumerate()
            .find_map(|(i, c)| c.try_wait().ok().flatten().map(|s| (i, s)))
        {
            return Err(NetError::Timeout(format!(
                "robot process {i} exited before the run: {status}"
            )));
        }
        recv(w, Instant::now() + Duration::from_millis(50), usize::MAX)?;
    }
    let put = |w: &mut World, msg: &WorldMsg| -> Result<(), NetError> {
        let mut msg = msg.clone();
        msg.sent_ns = wire::now_ns();
        w.stats.sent += 1;
        publisher
            .put(serde_json::to_vec(&msg).map_err(zerr)?)
            .wait()
            .map_err(zerr)
    };
    let kill_at = o
        .kill
        .map(|kl| ((kl.seconds / DT).round() as usize, kl.robot - 1));
    let mut h = History {
        controller: ControllerKind::Distributed,
        mode: o.mode,
        guess: o.guess,
        hessian: o.hessian,
        states: Vec::with_capacity(o.updates + 1),
        controls: Vec::with_capacity(o.updates),
        updates: Vec::with_capacity(o.updates),
        measured: Vec::with_capacity(o.updates),
        disturbance: Disturbance {
            noise: o.noise,
            mismatch: o.mismatch,
            seed: o.seed,
        },
        soft: o.soft,
        safe: o.safe,
        scenario,
    };
    let mut poses = h.scenario.starts.clone();
    let mut last = vec![[0.0; 2]; k];
    let clock = Instant::now();
    let mut rejoin: Option<usize> = None;
    for j in 0..o.updates {
        if let Some(r) = rejoin.take()
            && o.timing == Timing::Lockstep
        {
            // Lockstep waits for the restarted robot, so that it rejoins at this update.
            let start = Instant::now();
            while !w.hello[r] {
                if start.elapsed() > PATIENCE {
                    return Err(NetError::Timeout(format!("robot {r} never came back")));
                }
                recv(w, Instant::now() + Duration::from_millis(20), usize::MAX)?;
            }
            w.down[r] = false;
        }
        if kill_at.is_some_and(|(jk, _)| jk == j) {
            let r = kill_at.map_or(0, |(_, r)| r);
            let _ = w.children[r].kill();
            let _ = w.children[r].wait();
            let gone = std::mem::take(&mut w.robot_stats[r]);
            w.gone_stats.merge(&gone);
            w.stats.restarts += 1;
            w.down[r] = true;
            w.hello[r] = false;
            w.children[r] = w.spawn(r, true)?;
            rejoin = Some(r);
        }
        w.steps.iter_mut().for_each(|s| *s = None);
        let d = h.disturbance;
        let measured: Vec<Pose> = (poses.iter().enumerate())
            .map(|(i, x)| d.measure(x, j, i))
            .collect();
        let msg = WorldMsg {
            run: w.run,
            seq: j,
            poses: measured.clone(),
            last: last.clone(),
            down: w.down.clone(),
            done: false,
            sent_ns: 0,
        };
        if o.foreign && j % 10 == 1 {
            foreign(w, session, &msg)?;
        }
        put(w, &msg)?;
        let mut published = Instant::now();
        let start = Instant::now();
        match o.timing {
            Timing::Lockstep => {
                while (0..k).any(|i| !w.down[i] && w.steps[i].is_none()) {
                    if start.elapsed() > PATIENCE {
                        return Err(NetError::Timeout(format!("controls of update {j}")));
                    }
                    if published.elapsed() >= REPEAT {
                        put(w, &msg)?;
                        published = Instant::now();
                    }
                    recv(w, Instant::now() + Duration::from_millis(5), j)?;
                }
            }
            Timing::Realtime => {
                let deadline = clock + Duration::from_secs_f64((j + 1) as f64 * DT);
                while Instant::now() < deadline {
                    recv(w, deadline, j)?;
                }
            }
        }
        let mut rec = UpdateRecord::default();
        let mut u = vec![[0.0; 2]; k];
        for i in 0..k {
            match w.steps[i].take() {
                Some(s) => {
                    note(&mut rec, &s.solve);
                    u[i] = s.u;
                    w.plans[i] = s.plan_u;
                }
                None => {
                    // No control in time: the robot's actuator runs on its last plan.
                    w.plans[i].copy_within(1..N, 0);
                    u[i] = w.plans[i][0];
                    w.stats.late += 1;
                    rec.errors.push(format!(
                        "robot {}: no control for this update, its last plan applied",
                        i + 1
                    ));
                }
            }
        }
        let next = (poses.iter().zip(&u))
            .map(|(x, u)| plant(x, &d.deliver(u), DT))
            .collect();
        h.states.push(std::mem::replace(&mut poses, next));
        h.measured.push(measured);
        last.clone_from(&u);
        h.controls.push(u);
        h.updates.push(rec);
        progress(j + 1);
    }
    h.states.push(poses.clone());
    let done = WorldMsg {
        run: w.run,
        seq: o.updates,
        poses,
        last,
        down: w.down.clone(),
        done: true,
        sent_ns: 0,
    };
    let start = Instant::now();
    while w.byes.iter().any(|b| !b) && start.elapsed() < Duration::from_secs(10) {
        put(w, &done)?;
        let until = Instant::now() + REPEAT;
        while Instant::now() < until {
            recv(w, until, usize::MAX)?;
        }
    }
    Ok(h)
}

/// Adds one robot's solve to the update's record, as the in-process controller does.
fn note(rec: &mut UpdateRecord, s: &SolveSummary) {
    let time = Duration::from_nanos(s.time_ns);
    rec.time = rec.time.max(time);
    rec.time_sum += time;
    rec.objective += s.objective;
    rec.infeasible += usize::from(s.infeasible);
    match &s.failed {
        Some(e) => {
            rec.failures += 1;
            rec.errors.push(e.clone());
        }
        None => {
            rec.iterations = rec.iterations.max(s.iterations);
            rec.iterations_sum += s.iterations;
            rec.kkt = rec.kkt.max(s.kkt);
            rec.max_slack = rec.max_slack.max(s.max_slack);
            if let Some(e) = &s.unconverged {
                rec.unconverged += 1;
                rec.errors.push(e.clone());
            }
        }
    }
}

/// Publishes messages that every process must reject: not JSON, another run's, a robot that
/// does not exist, a plan of the wrong length.
fn foreign(w: &mut World, session: &zenoh::Session, msg: &WorldMsg) -> Result<(), NetError> {
    let mut other = msg.clone();
    other.run ^= 1;
    let world_key = format!("{}/world", w.prefix);
    let robot_key = format!("{}/robot/0", w.prefix);
    let stranger = RobotMsg::Hello {
        run: w.run,
        robot: w.k + 5,
        sent_ns: wire::now_ns(),
    };
    let junk: [(&str, Vec<u8>); 4] = [
        (&world_key, b"\x00\xffnot a message".to_vec()),
        (&world_key, serde_json::to_vec(&other).map_err(zerr)?),
        (&robot_key, serde_json::to_vec(&stranger).map_err(zerr)?),
        (&robot_key, b"{\"Step\": {\"run\": 1}}".to_vec()),
    ];
    for (key, bytes) in junk {
        w.stats.sent += 1;
        session.put(key, bytes).wait().map_err(zerr)?;
    }
    Ok(())
}
