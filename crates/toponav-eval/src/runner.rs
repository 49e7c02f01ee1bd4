//! Runs one episode: the agent sees only observations; ground truth feeds
//! the metrics.

use crate::metrics::EpisodeRecord;
use toponav_core::{Agent, EpisodeStart, SensorEvent, StaleGuard, Twist};
use toponav_sim::{Env, SimError};

/// Identifies an episode for the record.
#[derive(Debug, Clone)]
pub struct EpisodeId {
    /// Scenario label.
    pub scenario: String,
    /// World seed.
    pub world_seed: u64,
    /// Pair index in the world.
    pub pair: usize,
    /// Sensor-noise / agent seed.
    pub episode_seed: u64,
}

impl EpisodeId {
    /// Pair `pair` of world `world_seed` under `scenario`, with the
    /// [`episode_seed`] every method shares for it.
    pub fn new(scenario: impl Into<String>, world_seed: u64, pair: usize) -> Self {
        Self {
            scenario: scenario.into(),
            world_seed,
            pair,
            episode_seed: episode_seed(world_seed, pair),
        }
    }
}

/// Derives the episode seed from the world seed and pair, so every method
/// sees the same sensor noise on the same episode (paired comparisons).
pub fn episode_seed(world_seed: u64, pair: usize) -> u64 {
    world_seed.wrapping_mul(1_000).wrapping_add(pair as u64)
}

/// Runs pair `id.pair` of the env's world to the end with `agent`.
pub fn run_episode(
    env: &mut Env,
    agent: &mut dyn Agent,
    id: &EpisodeId,
) -> Result<EpisodeRecord, SimError> {
    run_episode_observed(env, agent, id, &mut |_, _, _, _| {})
}

/// [`run_episode`] with `on_step(env, agent, cmd, done)` called once per
/// control step after the agent has acted (first right after its first
/// action, `done` true on the step that ends the episode). `cmd` is the
/// command just issued (m/s, rad/s, robot frame; zero while the harness
/// holds the robot on stale data, and on the final call), which the next
/// step applies. The observer only reads,
/// so the record is the same as [`run_episode`]'s.
pub fn run_episode_observed(
    env: &mut Env,
    agent: &mut dyn Agent,
    id: &EpisodeId,
    on_step: &mut dyn FnMut(&Env, &dyn Agent, Twist, bool),
) -> Result<EpisodeRecord, SimError> {
    run_episode_logged(env, agent, id, on_step).map(|(r, _)| r)
}

/// [`run_episode_observed`] that also returns the sensor events of the
/// episode: every time the harness's [`StaleGuard`] stopped the robot on
/// stale or frozen LiDAR/odometry data (zero velocity, the agent not
/// called) and every time fresh data let it act again.
pub fn run_episode_logged(
    env: &mut Env,
    agent: &mut dyn Agent,
    id: &EpisodeId,
    on_step: &mut dyn FnMut(&Env, &dyn Agent, Twist, bool),
) -> Result<(EpisodeRecord, Vec<SensorEvent>), SimError> {
    let cfg = env.config().clone();
    let mut guard = StaleGuard::new(cfg.episode.sensor_timeout_s);
    let obs = env.reset(id.pair, id.episode_seed)?.clone();
    agent.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: cfg.episode.goal_radius,
        dt: cfg.robot.limits.dt,
        seed: id.episode_seed,
    });
    let mut act = |agent: &mut dyn Agent, obs: &toponav_core::Observation| {
        if guard.check(obs) {
            agent.act(obs)
        } else {
            Twist::ZERO
        }
    };
    let mut cmd = act(agent, &obs);
    on_step(env, agent, cmd, false);
    loop {
        let out = env.step(cmd);
        if out.terminated || out.truncated {
            on_step(env, agent, Twist::ZERO, true);
            break;
        }
        let obs = env.observation().expect("episode running");
        cmd = act(agent, obs);
        on_step(env, agent, cmd, false);
    }
    let s = env.stats();
    let summary = agent.summary();
    let map_nodes = (summary.topomap_json.is_some() || !summary.nodes.is_empty())
        .then_some(summary.nodes.len() as u32);
    let pair = env.pair().expect("episode ran");
    let rec = EpisodeRecord {
        scenario: id.scenario.clone(),
        method: agent.name().to_string(),
        world_seed: id.world_seed,
        pair: id.pair,
        episode_seed: id.episode_seed,
        success: s.success,
        time_s: s.time_s,
        path_length_m: s.path_length_m,
        coverage: s.coverage,
        collisions: s.collisions,
        timed_out: s.timed_out,
        shortest_path_m: s.shortest_path_m,
        start_goal_distance_m: pair.start.position().dist(pair.goal),
        final_goal_distance_m: s.final_goal_distance_m,
        time_limit_s: s.time_limit_s,
        map_nodes,
        stale_stops: guard.stops(),
    };
    Ok((rec, guard.events().to_vec()))
}
