//! The world process: starts the robots, runs the exact plant, publishes the samples, applies
//! the controls, records the run.

use super::link::{PATIENCE, REPEAT, Sub, open};
use super::robot::RobotConfig;
use super::stats::MessageStats;
use super::wire::{self, RobotMsg, SolveSummary, StepMsg, WorldMsg};
use crate::config::{ControllerKind, Controllers, RunConfig, Timing, Transport};
use crate::error::Error;
use crate::scenario::{DT, N};
use crate::sim::{History, Input, Pose, UpdateRecord, plant};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// A free TCP port on loopback (the OS picks it; it is free again when the probe closes).
fn free_port() -> Result<u16, Error> {
    let probe = TcpListener::bind("127.0.0.1:0").map_err(Error::zenoh)?;
    probe.local_addr().map(|a| a.port()).map_err(Error::zenoh)
}

/// A run id that differs between runs and between processes.
fn run_id() -> u64 {
    let t = wire::now_ns();
    t ^ (u64::from(std::process::id()) << 40) ^ (t >> 17).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The world's state: the run, its robot processes and what they said.
struct World<'a> {
    config: &'a RunConfig,
    exe: PathBuf,
    k: usize,
    run: u64,
    prefix: String,
    connect: String,
    session: &'a zenoh::Session,
    sub: &'a Sub,
    publisher: &'a zenoh::pubsub::Publisher<'a>,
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
    /// The configuration of robot `i`'s process.
    fn robot_config(&self, i: usize, fresh: bool) -> RobotConfig {
        RobotConfig {
            run: self.config.clone(),
            index: i,
            connect: self.connect.clone(),
            listen: "tcp/127.0.0.1:0".into(),
            prefix: self.prefix.clone(),
            run_id: self.run,
            fresh,
        }
    }

    /// The arguments of robot `i`'s process: `robot --config <JSON>`.
    fn robot_args(&self, i: usize, fresh: bool) -> Result<[String; 3], Error> {
        let json = serde_json::to_string(&self.robot_config(i, fresh)).map_err(Error::zenoh)?;
        Ok(["robot".into(), "--config".into(), json])
    }

    fn spawn(&self, i: usize, fresh: bool) -> Result<Child, Error> {
        Command::new(&self.exe)
            .args(self.robot_args(i, fresh)?)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|source| Error::Spawn {
                exe: self.exe.clone(),
                source,
            })
    }

    /// Starts the robot processes, or with external robots prints their command lines.
    fn start_robots(&mut self) -> Result<(), Error> {
        for i in 0..self.k {
            if self.config.external_robots {
                // Started by hand, on this machine or another (then with the world's host in
                // `--connect` and `--listen tcp/0.0.0.0:0`).
                let [cmd, flag, json] = self.robot_args(i, false)?;
                eprintln!("robot {}: formation {cmd} {flag} '{json}'", i + 1);
            } else {
                let c = self.spawn(i, false)?;
                self.children.push(c);
            }
        }
        Ok(())
    }

    /// Publishes `msg`, stamped now.
    fn put(&mut self, msg: &WorldMsg) -> Result<(), Error> {
        let mut msg = msg.clone();
        msg.sent_ns = wire::now_ns();
        self.stats.sent += 1;
        let bytes = serde_json::to_vec(&msg).map_err(Error::zenoh)?;
        self.publisher.put(bytes).wait().map_err(Error::zenoh)
    }

    /// Waits until `until` for one message and takes it in (as an answer to sample `seq`).
    fn recv(&mut self, until: Instant, seq: usize) -> Result<(), Error> {
        let wait = until.saturating_duration_since(Instant::now());
        if let Some(s) = self.sub.recv_timeout(wait).map_err(Error::zenoh)? {
            self.take(&s.payload().to_bytes(), seq);
        }
        Ok(())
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
            .received(latency + self.config.delay().as_secs_f64() * 1e3);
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

    /// Waits until every robot process is up and subscribed.
    fn await_hellos(&mut self) -> Result<(), Error> {
        let start = Instant::now();
        while self.hello.iter().any(|h| !h) {
            if start.elapsed() > PATIENCE {
                return Err(Error::Timeout("robot processes never said hello".into()));
            }
            if let Some((i, status)) = self
                .children
                .iter_mut()
                .enumerate()
                .find_map(|(i, c)| c.try_wait().ok().flatten().map(|s| (i, s)))
            {
                return Err(Error::Timeout(format!(
                    "robot process {i} exited before the run: {status}"
                )));
            }
            self.recv(Instant::now() + Duration::from_millis(50), usize::MAX)?;
        }
        Ok(())
    }

    /// Before update `j`: in lockstep, waits for the robot restarted at the last update, so
    /// that it rejoins at this one; kills and restarts the robot due to be killed now.
    fn restarts(&mut self, j: usize, rejoin: &mut Option<usize>) -> Result<(), Error> {
        if let Some(r) = rejoin.take()
            && self.config.timing == Timing::Lockstep
        {
            let start = Instant::now();
            while !self.hello[r] {
                if start.elapsed() > PATIENCE {
                    return Err(Error::Timeout(format!("robot {r} never came back")));
                }
                self.recv(Instant::now() + Duration::from_millis(20), usize::MAX)?;
            }
            self.down[r] = false;
        }
        let kill = self.config.kill;
        if let Some(kl) = kill.filter(|kl| (kl.seconds / DT).round() as usize == j) {
            let r = kl.robot - 1;
            let _ = self.children[r].kill();
            let _ = self.children[r].wait();
            let gone = std::mem::take(&mut self.robot_stats[r]);
            self.gone_stats.merge(&gone);
            self.stats.restarts += 1;
            self.down[r] = true;
            self.hello[r] = false;
            self.children[r] = self.spawn(r, true)?;
            *rejoin = Some(r);
        }
        Ok(())
    }

    /// Waits for the robots' answers to sample `msg`: in lockstep every answer due (the sample
    /// published again every [`REPEAT`]), in real time what arrives within the update's `DT`.
    fn collect(&mut self, msg: &WorldMsg, clock: Instant) -> Result<(), Error> {
        let (j, k) = (msg.seq, self.k);
        let mut published = Instant::now();
        let start = Instant::now();
        match self.config.timing {
            Timing::Lockstep => {
                while (0..k).any(|i| !self.down[i] && self.steps[i].is_none()) {
                    if start.elapsed() > PATIENCE {
                        return Err(Error::Timeout(format!("controls of update {j}")));
                    }
                    if published.elapsed() >= REPEAT {
                        self.put(msg)?;
                        published = Instant::now();
                    }
                    self.recv(Instant::now() + Duration::from_millis(5), j)?;
                }
            }
            Timing::Realtime => {
                let deadline = clock + Duration::from_secs_f64((j + 1) as f64 * DT);
                while Instant::now() < deadline {
                    self.recv(deadline, j)?;
                }
            }
        }
        Ok(())
    }

    /// The controls of the update and its record: each robot's answer, or (none in time) its
    /// last plan, shifted.
    fn controls(&mut self) -> (Vec<Input>, UpdateRecord) {
        let mut rec = UpdateRecord::default();
        let mut u = vec![[0.0; 2]; self.k];
        for i in 0..self.k {
            match self.steps[i].take() {
                Some(s) => {
                    note(&mut rec, &s.solve);
                    u[i] = s.u;
                    self.plans[i] = s.plan_u;
                }
                None => {
                    // No control in time: the robot's actuator runs on its last plan.
                    self.plans[i].copy_within(1..N, 0);
                    u[i] = self.plans[i][0];
                    self.stats.late += 1;
                    rec.errors.push(format!(
                        "robot {}: no control for this update, its last plan applied",
                        i + 1
                    ));
                }
            }
        }
        (u, rec)
    }

    /// The closed loop: every update's sample published, the answers collected, the controls
    /// applied on the plant.
    fn closed_loop(&mut self, progress: &mut impl FnMut(usize)) -> Result<History, Error> {
        let o = self.config;
        self.start_robots()?;
        self.await_hellos()?;
        let mut h = History::new(o, ControllerKind::Distributed);
        let d = h.disturbance;
        let mut poses = h.scenario.starts.clone();
        let mut last = vec![[0.0; 2]; self.k];
        let clock = Instant::now();
        let mut rejoin: Option<usize> = None;
        for j in 0..o.updates {
            self.restarts(j, &mut rejoin)?;
            self.steps.iter_mut().for_each(|s| *s = None);
            let measured: Vec<Pose> = (poses.iter().enumerate())
                .map(|(i, x)| d.measure(x, j, i))
                .collect();
            let msg = WorldMsg {
                run: self.run,
                seq: j,
                poses: measured.clone(),
                last: last.clone(),
                down: self.down.clone(),
                done: false,
                sent_ns: 0,
            };
            if o.foreign && j % 10 == 1 {
                self.foreign(&msg)?;
            }
            self.put(&msg)?;
            self.collect(&msg, clock)?;
            let (u, rec) = self.controls();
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
        self.finish(poses, last)?;
        Ok(h)
    }

    /// Tells the robots the run is over until each has said goodbye (at most 10 s).
    fn finish(&mut self, poses: Vec<Pose>, last: Vec<Input>) -> Result<(), Error> {
        let done = WorldMsg {
            run: self.run,
            seq: self.config.updates,
            poses,
            last,
            down: self.down.clone(),
            done: true,
            sent_ns: 0,
        };
        let start = Instant::now();
        while self.byes.iter().any(|b| !b) && start.elapsed() < Duration::from_secs(10) {
            self.put(&done)?;
            let until = Instant::now() + REPEAT;
            while Instant::now() < until {
                self.recv(until, usize::MAX)?;
            }
        }
        Ok(())
    }

    /// Publishes messages that every process must reject: not JSON, another run's, a robot
    /// that does not exist, a plan of the wrong length.
    fn foreign(&mut self, msg: &WorldMsg) -> Result<(), Error> {
        let mut other = msg.clone();
        other.run ^= 1;
        let world_key = format!("{}/world", self.prefix);
        let robot_key = format!("{}/robot/0", self.prefix);
        let stranger = RobotMsg::Hello {
            run: self.run,
            robot: self.k + 5,
            sent_ns: wire::now_ns(),
        };
        let junk: [(&str, Vec<u8>); 4] = [
            (&world_key, b"\x00\xffnot a message".to_vec()),
            (
                &world_key,
                serde_json::to_vec(&other).map_err(Error::zenoh)?,
            ),
            (
                &robot_key,
                serde_json::to_vec(&stranger).map_err(Error::zenoh)?,
            ),
            (&robot_key, b"{\"Step\": {\"run\": 1}}".to_vec()),
        ];
        for (key, bytes) in junk {
            self.stats.sent += 1;
            self.session.put(key, bytes).wait().map_err(Error::zenoh)?;
        }
        Ok(())
    }

    /// Waits for the robot processes to exit (5 s each, then kills them): whatever happened,
    /// none outlives the world.
    fn reap(&mut self) {
        for c in &mut self.children {
            let deadline = Instant::now() + Duration::from_secs(5);
            while Instant::now() < deadline && c.try_wait().ok().flatten().is_none() {
                std::thread::sleep(Duration::from_millis(10));
            }
            if c.try_wait().ok().flatten().is_none() {
                let _ = c.kill();
            }
            let _ = c.wait();
        }
    }
}

/// The world of a distributed run over zenoh with the settings of `config` (its `controller`
/// and `transport` aside: this is the distributed controller over zenoh): starts the robot
/// processes (`exe robot --config …`, `exe` the `formation` binary), runs the closed loop, and
/// returns its history and message statistics. `progress` is called after each update with the
/// number done. Fails if the configuration does not validate as a run over zenoh.
pub fn run(
    config: &RunConfig,
    exe: &Path,
    mut progress: impl FnMut(usize),
) -> Result<(History, MessageStats), Error> {
    let config = RunConfig {
        controller: Controllers::Distributed,
        transport: Transport::Zenoh,
        ..config.clone()
    };
    config.validate()?;
    let k = config.robots.count();
    let run = run_id();
    let listen = match &config.listen {
        Some(l) => l.clone(),
        None => format!("tcp/127.0.0.1:{}", free_port()?),
    };
    let session = open(&listen, None)?;
    let prefix = format!("formation/{run:016x}");
    let sub = session
        .declare_subscriber(format!("{prefix}/robot/*"))
        .wait()
        .map_err(Error::zenoh)?;
    let publisher = session
        .declare_publisher(format!("{prefix}/world"))
        .wait()
        .map_err(Error::zenoh)?;
    let mut w = World {
        config: &config,
        exe: exe.to_path_buf(),
        k,
        run,
        connect: listen.replace("0.0.0.0", "127.0.0.1"),
        prefix,
        session: &session,
        sub: &sub,
        publisher: &publisher,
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
    let result = w.closed_loop(&mut progress);
    w.reap();
    let h = result?;
    let mut stats = w.stats.clone();
    stats.merge(&w.gone_stats);
    for s in &w.robot_stats {
        stats.merge(s);
    }
    Ok((h, stats))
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
