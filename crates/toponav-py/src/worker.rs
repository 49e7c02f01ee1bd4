//! One environment's episode thread: the simulator and the h-DQN agent run
//! here, exactly as in the evaluation harness (`toponav_eval`'s runner),
//! with one level of the hierarchy handed to the caller. When the agent
//! needs a decision of that level, the thread sends the state to the
//! caller and waits for the answer; everything between two decisions
//! (control steps, the other level, the map, the rewards) runs here.
//!
//! The handoff is synchronous, so the episode is the same whatever the
//! caller's timing: same seeds and actions give the same observations.
//! Replies carry the worker's index and go to a channel the workers of a
//! [`crate::pool::Pool`] share, so the caller can wait for whichever
//! environment answers first.

use crate::frame::{Frame, FrameState};
use crate::spec::EnvSpec;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;
use toponav_core::{Agent, EpisodeStart};
use toponav_learn::hdqn::{ExternalPolicy, HdqnAgent, Level, MetaQuery, SubQuery};
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::World;
use toponav_sim::{Env, EpisodeStats};

/// What the caller sends.
pub enum Command {
    /// Start pair `pair` of the world of `world_seed` with `seed` (sensor
    /// noise, agent seed).
    Reset {
        world_seed: u64,
        pair: usize,
        seed: u64,
    },
    /// The answer to the pending decision.
    Act(usize),
}

/// A decision the caller is asked for, or the end of the episode.
#[derive(Debug, Clone, Default)]
pub struct Reply {
    /// State vector of the level (what the agent's own network sees).
    pub state: Vec<f32>,
    /// Allowed actions (primitives the shield allows, or filled slots).
    pub mask: Vec<bool>,
    /// The level's own reward since the previous decision.
    pub reward: f64,
    /// The simulator's sparse reward since the previous decision (1 at
    /// the goal).
    pub extrinsic: f64,
    /// The episode ended by reaching the goal (or a collision that ends it).
    pub terminated: bool,
    /// The episode hit its time limit.
    pub truncated: bool,
    /// Sub level: the previous decision reached its subgoal. Meta level:
    /// the option that just ended reached its subgoal.
    pub subgoal_reached: bool,
    /// Sub level: the active subgoal, robot frame (x forward, y left), metres.
    pub subgoal_robot: [f64; 2],
    /// Sub level: the active subgoal's category (`goal`, `landmark`, ...).
    pub category: &'static str,
    /// Meta level: sub-controller decisions the option spanned.
    pub decisions: u32,
    /// Meta level: each slot's candidate, robot frame `[x, y]` metres and
    /// its category index (goal 0, landmark 1, frontier 2, generated 3).
    pub candidates: Vec<[f64; 3]>,
    /// Robot pose by odometry, odom frame `[x, y, theta]`.
    pub pose: [f64; 3],
    /// Simulated time, seconds.
    pub time_s: f64,
    /// Ground truth of the episode so far (metrics only).
    pub stats: EpisodeStats,
    /// Set when the episode could not run (bad world, ...).
    pub error: Option<String>,
    /// A picture of the episode now, when the env renders.
    pub frame: Option<Frame>,
}

/// The [`ExternalPolicy`] that forwards decisions over channels.
struct ChannelPolicy {
    level: Level,
    commands: Receiver<Command>,
    /// This worker's index in its pool.
    id: usize,
    replies: Sender<(usize, Reply)>,
    /// A command that arrived instead of an answer: the episode is
    /// abandoned and the command handled next.
    interrupted: Option<Command>,
    /// The caller went away.
    closed: bool,
    /// Simulator reward since the last decision.
    extrinsic: f64,
    /// Ground truth at the current step.
    stats: EpisodeStats,
    /// What pictures are drawn from (rendering envs only).
    frame: Option<FrameState>,
    /// When the command being worked on arrived.
    since: Option<Instant>,
    /// Nanoseconds spent between a command's arrival and its reply.
    busy_ns: Arc<AtomicU64>,
}

impl ChannelPolicy {
    /// Adds the time since the command arrived to the busy counter.
    fn account(&mut self) {
        if let Some(t) = self.since.take() {
            let ns = u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX);
            self.busy_ns.fetch_add(ns, Ordering::Relaxed);
        }
    }

    /// Sends a reply (the busy time of the command accounted first).
    fn reply(&mut self, reply: Reply) -> bool {
        self.account();
        self.replies.send((self.id, reply)).is_ok()
    }

    fn ask(&mut self, reply: Reply) -> usize {
        if self.interrupted.is_some() || self.closed {
            return 0;
        }
        if !self.reply(reply) {
            self.closed = true;
            return 0;
        }
        let got = spin_recv(&self.commands);
        self.since = Some(Instant::now());
        match got {
            Ok(Command::Act(a)) => a,
            Ok(c) => {
                self.interrupted = Some(c);
                0
            }
            Err(_) => {
                self.closed = true;
                0
            }
        }
    }

    fn base(
        &mut self,
        state: &[f32],
        mask: &[bool],
        reward: f64,
        pose: toponav_core::Pose2,
        time_s: f64,
    ) -> Reply {
        Reply {
            state: state.to_vec(),
            mask: mask.to_vec(),
            reward,
            extrinsic: std::mem::take(&mut self.extrinsic),
            pose: [pose.x, pose.y, pose.theta],
            time_s,
            stats: self.stats,
            ..Reply::default()
        }
    }
}

impl ExternalPolicy for ChannelPolicy {
    fn level(&self) -> Level {
        self.level
    }

    fn sub(&mut self, q: &SubQuery<'_>) -> usize {
        let mut r = self.base(q.state, q.mask, q.reward, q.pose, q.time_s);
        r.subgoal_reached = q.subgoal_reached;
        r.subgoal_robot = [q.subgoal_robot.x, q.subgoal_robot.y];
        r.category = q.category.as_str();
        if let Some(f) = &self.frame {
            r.frame = Some(f.draw(&[q.pose.transform(q.subgoal_robot)]));
        }
        self.ask(r)
    }

    fn meta(&mut self, q: &MetaQuery<'_>) -> usize {
        let mut r = self.base(q.state, q.mask, q.reward, q.pose, q.time_s);
        r.subgoal_reached = q.option_succeeded;
        r.decisions = q.decisions;
        r.candidates = q.candidates_robot();
        if let Some(f) = &self.frame {
            let anchors: Vec<_> = q.candidates.iter().map(|c| c.anchor).collect();
            r.frame = Some(f.draw(&anchors));
        }
        self.ask(r)
    }
}

/// How long a waiting side polls its channel before it blocks: a blocked
/// thread takes tens of microseconds to wake, as much as a decision's
/// work with the oracle detector; polling (yielding the core to any
/// other runnable thread meanwhile) catches an answer that comes quickly.
const SPIN: std::time::Duration = std::time::Duration::from_micros(50);

/// Receives from `rx`, polling for up to [`SPIN`] before blocking.
pub fn spin_recv<T>(rx: &Receiver<T>) -> Result<T, std::sync::mpsc::RecvError> {
    let t = Instant::now();
    loop {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                return Err(std::sync::mpsc::RecvError)
            }
            Err(std::sync::mpsc::TryRecvError::Empty) if t.elapsed() < SPIN => {
                std::thread::yield_now()
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => return rx.recv(),
        }
    }
}

/// The caller's end of one episode thread (its replies go to the pool's
/// shared channel).
pub struct Worker {
    commands: Sender<Command>,
    thread: Option<JoinHandle<()>>,
    busy_ns: Arc<AtomicU64>,
}

impl Worker {
    /// Starts the thread for `spec` with `agent` (trained weights loaded);
    /// its replies go to `replies`, tagged with `id`.
    pub fn start(
        spec: Arc<EnvSpec>,
        agent: HdqnAgent,
        id: usize,
        replies: Sender<(usize, Reply)>,
    ) -> Worker {
        let (cmd_tx, cmd_rx) = channel();
        let busy_ns = Arc::new(AtomicU64::new(0));
        let busy = busy_ns.clone();
        let thread = std::thread::Builder::new()
            .name(format!("toponav-env-{id}"))
            .spawn(move || serve(spec, agent, (id, busy), cmd_rx, replies))
            .ok();
        Worker {
            commands: cmd_tx,
            thread,
            busy_ns,
        }
    }

    /// Seconds the thread has spent working on commands (from a command's
    /// arrival to its reply: the simulator, the agent, the detector; not
    /// the waits for the caller).
    pub fn busy_s(&self) -> f64 {
        self.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }

    /// Sends `cmd` without waiting.
    pub fn send(&self, cmd: Command) -> Result<(), String> {
        self.commands
            .send(cmd)
            .map_err(|_| "the environment thread has stopped".to_string())
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the command channel ends the thread at its next wait.
        let (dead, _) = channel();
        self.commands = dead;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The thread body: episodes until the caller goes away.
fn serve(
    spec: Arc<EnvSpec>,
    mut agent: HdqnAgent,
    (id, busy_ns): (usize, Arc<AtomicU64>),
    commands: Receiver<Command>,
    replies: Sender<(usize, Reply)>,
) {
    let policy = Arc::new(Mutex::new(ChannelPolicy {
        level: spec.level,
        commands,
        id,
        replies,
        interrupted: None,
        closed: false,
        extrinsic: 0.0,
        stats: EpisodeStats::default(),
        frame: None,
        since: None,
        busy_ns,
    }));
    agent.set_external(Some(policy.clone()));
    let mut env: Option<Env> = None;
    let mut next: Option<Command> = None;
    loop {
        let cmd = match next.take() {
            Some(c) => c,
            None => {
                let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
                let got = p.commands.recv();
                p.since = Some(Instant::now());
                match got {
                    Ok(c) => c,
                    Err(_) => return,
                }
            }
        };
        let Command::Reset {
            world_seed,
            pair,
            seed,
        } = cmd
        else {
            // An answer with no decision pending: nothing to do.
            continue;
        };
        let fail = |e: String| {
            let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
            let _ = p.reply(Reply {
                error: Some(e),
                ..Reply::default()
            });
        };
        let (world, mask) = match crate::worlds::world(&spec, world_seed) {
            Ok(w) => w,
            Err(e) => {
                fail(e);
                continue;
            }
        };
        if pair >= world.pairs.len() {
            fail(format!(
                "pair {pair}: world `{}` (seed {world_seed}) has {} start/goal pairs",
                world.name,
                world.pairs.len()
            ));
            continue;
        }
        let reuse = env.as_ref().is_some_and(|e| Arc::ptr_eq(e.world(), &world));
        if !reuse {
            match make_env(&spec, world, mask) {
                Ok(e) => env = Some(e),
                Err(e) => {
                    fail(e);
                    continue;
                }
            }
        }
        let Some(e) = env.as_mut() else { continue };
        if let Err(e) = run_episode(&spec, e, &mut agent, &policy, pair, seed) {
            fail(e);
        }
        let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
        if p.closed {
            return;
        }
        next = p.interrupted.take();
    }
}

fn make_env(spec: &EnvSpec, world: Arc<World>, mask: Arc<FreeMask>) -> Result<Env, String> {
    let cfg = &spec.config;
    let mut env = Env::with_free_mask(world, cfg.sim.clone(), mask).map_err(|e| e.to_string())?;
    // Coverage is a ground-truth statistic the Python side never reports
    // (no observation, reward or info field reads it); its bookkeeping was
    // 4 % of a step's samples with the CNN and 23 % with the oracle
    // (`perf record` of one env stepping, BENCHMARKS.md).
    env.set_coverage_enabled(false);
    cfg.perception
        .plug_choice(&mut env, spec.detector, &spec.models)
        .map_err(|e| e.to_string())?;
    Ok(env)
}

/// One episode; the decisions go to the caller through `policy`, the end
/// is sent here. Returns early (nothing sent) when the caller interrupts.
fn run_episode(
    spec: &EnvSpec,
    env: &mut Env,
    agent: &mut HdqnAgent,
    policy: &Arc<Mutex<ChannelPolicy>>,
    pair: usize,
    seed: u64,
) -> Result<(), String> {
    let cfg = env.config().clone();
    let obs = env.reset(pair, seed).map_err(|e| e.to_string())?;
    agent.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: cfg.episode.goal_radius,
        dt: cfg.robot.limits.dt,
        seed,
    });
    {
        let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
        p.extrinsic = 0.0;
        p.stats = env.stats();
        p.frame = spec.render_px.and_then(|px| FrameState::start(env, px));
    }
    let stop = |p: &Arc<Mutex<ChannelPolicy>>| {
        let p = p.lock().unwrap_or_else(|e| e.into_inner());
        p.interrupted.is_some() || p.closed
    };
    let mut cmd = agent.act(env.observation().ok_or("no observation after reset")?);
    loop {
        if stop(policy) {
            return Ok(());
        }
        let out = env.step(cmd);
        let stats = env.stats();
        {
            let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
            p.extrinsic += out.reward;
            p.stats = stats;
            if let Some(f) = p.frame.as_mut() {
                f.push(env);
            }
        }
        let obs = env.observation().ok_or("no observation")?;
        if out.terminated || out.truncated {
            let (state, mask) = agent.state_for(spec.level, obs);
            let pose = obs.odom.pose;
            let time_s = obs.time;
            agent.end_episode(Some(obs), Some(out.reached_goal));
            let pend = agent.take_pending_rewards();
            let reward = match spec.level {
                Level::Sub => pend.sub,
                Level::Meta => pend.meta,
            };
            let mut p = policy.lock().unwrap_or_else(|e| e.into_inner());
            let reply = Reply {
                state,
                mask,
                reward,
                extrinsic: std::mem::take(&mut p.extrinsic),
                terminated: out.terminated,
                truncated: out.truncated,
                subgoal_reached: pend.subgoal_reached,
                decisions: pend.decisions,
                pose: [pose.x, pose.y, pose.theta],
                time_s,
                stats,
                frame: p.frame.as_ref().map(|f| f.draw(&[])),
                ..Reply::default()
            };
            let _ = p.reply(reply);
            return Ok(());
        }
        cmd = agent.act(obs);
    }
}
