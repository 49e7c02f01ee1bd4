//! `toponav run`: one episode, with its record, map and picture.

use super::common::{
    commit, load_config, note_run_seed, out_dir, prepare_out_dir, pt, sources, write_config,
    RUN_DEFAULT_SEED,
};
use crate::exit::bad;
use crate::record::bag::BagRecorder;
use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;
use toponav_eval::evaluate::ScenarioSource;
use toponav_eval::io::{write_atomic, write_json};
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{episode_seed, run_episode_logged, EpisodeId};
use toponav_eval::viz::animate::{AnimationOptions, EpisodeAnimator};
use toponav_eval::viz::picture::save_episode_png;
use toponav_sim::faults::FaultConfig;
use toponav_sim::Env;

/// Arguments of `toponav run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Built-in scenario: open, features or terrain.
    #[arg(long, default_value = "open")]
    scenario: String,
    /// Arena edge in metres (20 to 200 in the paper).
    #[arg(long)]
    size: Option<f64>,
    /// World seed (validation seeds: 1000000..1999999; evaluation seeds,
    /// 2000000..2999999, are for reported numbers).
    #[arg(long, default_value_t = RUN_DEFAULT_SEED)]
    seed: u64,
    /// Index of the start/goal pair in the world.
    #[arg(long, default_value_t = 0)]
    pair: usize,
    /// Method name (see `toponav eval --help`).
    #[arg(long, default_value = "dwa")]
    method: String,
    /// ROS map_server map (YAML) instead of a built-in scenario.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Start X,Y[,THETA] in map coordinates (metres, radians); with --map.
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
    /// Goal X,Y in map coordinates (metres); with --map.
    #[arg(long, allow_hyphen_values = true)]
    goal: Option<String>,
    /// A TOML world description instead of a built-in scenario.
    #[arg(long)]
    world: Option<PathBuf>,
    /// Configuration file (TOML); unknown keys are rejected.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Start with the topological map of an earlier run: its output folder
    /// (the map is moved into this episode's odom frame using the folder's
    /// episode.json) or a topomap.json (used as is: same start pose).
    #[arg(long)]
    prior_map: Option<PathBuf>,
    /// Output folder (default: runs/run-<scenario>-<method>-<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write <out>/episode.gif: an animated GIF of the episode (400 px,
    /// at most 150 frames): the robot driving and, for map-based methods,
    /// the topological map (nodes, edges, subgoals) growing as it drives.
    #[arg(long)]
    animate: bool,
    /// Sensor faults, e.g. `lidar-dropout=0.3,odom-drift=0.02` (see
    /// `toponav eval --help` for the list). episode.json then lists the
    /// faults and every time the robot was stopped on stale or frozen data.
    #[arg(long, value_name = "KIND=VALUE,...")]
    faults: Option<String>,
    /// `barn`: a BARN world (with --world-index) under the BARN Challenge's
    /// protocol and robot (see `toponav eval --help`). The world seed is
    /// --seed + the index and --pair is the run, so `--seed S --pair R`
    /// repeats run R of `toponav eval --benchmark barn --seed S`.
    #[arg(long, value_name = "NAME")]
    benchmark: Option<String>,
    /// With --benchmark barn: the BARN world, 0-299.
    #[arg(long)]
    world_index: Option<usize>,
    /// Also write the episode as a rosbag2 file in MCAP storage:
    /// /scan, /odom, /tf, /tf_static, /cmd_vel, /toponav/graph,
    /// /toponav/subgoal and (for camera methods) /camera/image_raw, in CDR
    /// with the ROS 2 (Jazzy) message definitions embedded, on simulated
    /// time. Open it with `ros2 bag play FILE.mcap`, Foxglove or the
    /// Python `mcap` package.
    #[arg(long, value_name = "FILE.mcap")]
    mcap: Option<PathBuf>,
    /// Also write a Rerun recording of the episode (open it with
    /// `rerun FILE.rrd`): the world, the robot's true and odometry poses,
    /// the LiDAR scan, the camera image with the detections, the
    /// topological map growing, each meta decision's candidates with their
    /// Q-values and the choice, the sub-controller's primitives under the
    /// shield's mask, each reward term as a series, stale-sensor stops and
    /// faults, on a `sim_time` timeline. Needs a build with `--features
    /// rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    rerun: Option<PathBuf>,
    /// Stream the recording to a running Rerun viewer instead (HOST:PORT,
    /// default 127.0.0.1:9876). Nobody listening there: a warning, and
    /// the episode runs unrecorded. Needs `--features rerun`.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:9876", conflicts_with = "rerun")]
    rerun_connect: Option<String>,
}

/// `--benchmark barn --world-index N`: the world (with `--pair + 1` runs'
/// pairs), its label and world seed (`--seed` + N); `cfg.sim` becomes the
/// challenge's. `None` without `--benchmark`.
fn barn_world(
    a: &RunArgs,
    cfg: &mut toponav_eval::TopoNavConfig,
) -> Result<Option<(String, Arc<toponav_sim::world::World>, u64)>> {
    let Some(b) = a.benchmark.as_deref() else {
        if a.world_index.is_some() {
            return Err(bad("--world-index goes with --benchmark barn"));
        }
        return Ok(None);
    };
    super::common::check_benchmark(b)?;
    if a.map.is_some() || a.world.is_some() || a.size.is_some() || a.start.is_some() {
        return Err(bad(
            "--map, --world, --size and --start/--goal do not go with --benchmark barn",
        ));
    }
    let n = toponav_sim::scenario::BARN_WORLDS;
    let index = a.world_index.ok_or_else(|| {
        bad(format!(
            "--benchmark barn needs --world-index (0-{})",
            n - 1
        ))
    })?;
    if index >= n {
        return Err(bad(format!(
            "--world-index: must be in 0-{}, got {index}",
            n - 1
        )));
    }
    if a.pair >= super::eval_barn::BARN_MAX_RUNS {
        return Err(bad(format!(
            "--pair: a BARN run index, 0-{}, got {}",
            super::eval_barn::BARN_MAX_RUNS - 1,
            a.pair
        )));
    }
    let seed = a.seed.checked_add(index as u64).ok_or_else(|| {
        bad(format!(
            "--seed: {} + the world index runs past the largest seed",
            a.seed
        ))
    })?;
    cfg.sim = toponav_sim::scenario::barn_sim_config(&cfg.sim);
    cfg.validate()?;
    let data = toponav_sim::scenario::BarnDataset::embedded();
    let w = data.world(index, &cfg.sim, a.pair + 1)?;
    Ok(Some((format!("barn:{index}"), Arc::new(w), seed)))
}

/// Runs the command.
pub fn run(a: RunArgs) -> Result<()> {
    let mut cfg = load_config(a.config.as_deref(), a.size)?;
    if let Some(f) = &a.faults {
        let list = FaultConfig::parse_list(f).map_err(|e| bad(e.to_string()))?;
        cfg.sim.faults = FaultConfig::from_list(&list).map_err(|e| bad(e.to_string()))?;
    }
    note_run_seed(a.seed);
    let (label, world, world_seed) = run_world(&a, &mut cfg)?;
    let safe = label.replace([':', '/', ' '], "_");
    let dir = out_dir(
        a.out.clone(),
        &format!("run-{safe}-{}-{}-{}", a.method, a.seed, a.pair),
    );
    prepare_out_dir(&dir)?;
    // The method's weights and models, and the world's teach traversal.
    let models = toponav_eval::Models::new();
    let (mut agent, mut env) = prepared_agent(&a, &cfg, &world, world_seed, &models)?;
    let id = EpisodeId {
        scenario: label.clone(),
        world_seed,
        pair: a.pair,
        episode_seed: episode_seed(world_seed, a.pair),
    };
    let recorded = record_episode(&a, &cfg, &mut env, agent.as_mut(), &id)?;
    let summary = agent.summary();
    let episode = episode_json(&cfg, &env, &world, a.pair, &recorded, &summary);
    write_json(&dir.join("episode.json"), &episode)?;
    write_topomap(&dir, &recorded.rec.method, &summary)?;
    write_config(&dir, &cfg)?;
    let png = dir.join("episode.png");
    save_episode_png(&env, &summary, &png, 800, true)
        .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
    let gif = recorded
        .animator
        .as_ref()
        .map(|anim| anim.save(&env, &dir.join("episode.gif")))
        .transpose()?;
    print_summary(&a, &label, world_seed, &recorded, gif.as_ref());
    println!("wrote {}", dir.display());
    Ok(())
}

/// The episode's world: a BARN world, else the built-in scenario, map or
/// world file, with its label and seed; refuses a pair the world lacks.
fn run_world(
    a: &RunArgs,
    cfg: &mut toponav_eval::TopoNavConfig,
) -> Result<(String, Arc<toponav_sim::world::World>, u64)> {
    let (label, world, world_seed) = match barn_world(a, cfg)? {
        Some(w) => w,
        None => {
            let srcs = sources(
                std::slice::from_ref(&a.scenario),
                a.map.as_deref(),
                a.world.as_deref(),
                a.start.as_deref(),
                a.goal.as_deref(),
                cfg,
                a.seed,
            )?;
            let src = srcs.into_iter().next().ok_or_else(|| bad("no scenario"))?;
            let (label, world) = match &src {
                ScenarioSource::Builtin(s) => (
                    s.name().to_string(),
                    Arc::new(s.generate(a.seed, &cfg.sim)?),
                ),
                ScenarioSource::Fixed { label, world, .. } => (label.clone(), world.clone()),
                ScenarioSource::Set { label, worlds } => match worlds.first() {
                    Some(w) => (label.clone(), w.1.clone()),
                    None => return Err(bad("no world")),
                },
            };
            (label, world, a.seed)
        }
    };
    if a.pair >= world.pairs.len() {
        return Err(bad(format!(
            "--pair: the world has {} start/goal pairs (0..{}), got {}",
            world.pairs.len(),
            world.pairs.len(),
            a.pair
        )));
    }
    Ok((label, world, world_seed))
}

/// The method's agent (with `--prior-map` and, for the experience
/// baselines, the world's teach traversal and initial pose) and the
/// simulator with the method's detector plugged in.
fn prepared_agent(
    a: &RunArgs,
    cfg: &toponav_eval::TopoNavConfig,
    world: &Arc<toponav_sim::world::World>,
    world_seed: u64,
    models: &toponav_eval::Models,
) -> Result<(Box<dyn toponav_core::Agent>, Env)> {
    let mut agent = make_agent(&a.method, cfg, models)?;
    if let Some(prior) = &a.prior_map {
        let text = prior_map_json(prior, world.pairs[a.pair].start)?;
        agent
            .set_prior_map(&text)
            .map_err(|e| bad(format!("--prior-map {}: {e}", prior.display())))?;
    }
    let mut env = Env::new(world.clone(), cfg.sim.clone())?;
    cfg.perception.plug(&mut env, &a.method, models)?;
    toponav_eval::teach::prepare_agent(
        agent.as_mut(),
        world,
        &Arc::new(env.free_mask().clone()),
        cfg,
        world_seed,
        world.pairs[a.pair].start,
        &mut false,
        models,
    )?;
    Ok((agent, env))
}

/// What [`record_episode`] ran and recorded.
struct Recorded {
    rec: toponav_eval::EpisodeRecord,
    sensor_events: Vec<toponav_core::SensorEvent>,
    animator: Option<EpisodeAnimator>,
    /// Messages per topic of the `--mcap` bag.
    bag: Option<std::collections::BTreeMap<String, u32>>,
}

/// Runs the episode with the recorders asked for (`--animate`, `--mcap`,
/// `--rerun`).
fn record_episode(
    a: &RunArgs,
    cfg: &toponav_eval::TopoNavConfig,
    env: &mut Env,
    agent: &mut dyn toponav_core::Agent,
    id: &EpisodeId,
) -> Result<Recorded> {
    let mut animator = a
        .animate
        .then(|| EpisodeAnimator::new(AnimationOptions::default()));
    let mut bag = a
        .mcap
        .as_deref()
        .map(|p| BagRecorder::create(p, cfg.perception.camera.mount_height_m))
        .transpose()?;
    #[cfg(not(feature = "rerun"))]
    crate::record::refuse_rerun(a.rerun.is_some(), a.rerun_connect.is_some())?;
    #[cfg(feature = "rerun")]
    let mut rr =
        crate::record::rerun_recorder(a.rerun.as_deref(), a.rerun_connect.as_deref(), cfg, agent)?;
    let (rec, sensor_events) = run_episode_logged(env, agent, id, &mut |env, agent, cmd, done| {
        if let Some(anim) = animator.as_mut() {
            anim.observe(env, agent, done);
        }
        if let Some(bag) = bag.as_mut() {
            bag.observe(env, agent, cmd, done);
        }
        #[cfg(feature = "rerun")]
        if let Some(r) = rr.as_mut() {
            r.observe(env, agent, cmd, done);
        }
    })?;
    let bag = bag.map(BagRecorder::finish).transpose()?;
    #[cfg(feature = "rerun")]
    if let Some(r) = rr {
        r.finish(&rec, &sensor_events)?;
    }
    Ok(Recorded {
        rec,
        sensor_events,
        animator,
        bag,
    })
}

/// `episode.json`: the record, its SPL inputs, the trajectory (world
/// frame), the agent's reward terms and counters, faults and stale stops.
fn episode_json(
    cfg: &toponav_eval::TopoNavConfig,
    env: &Env,
    world: &toponav_sim::world::World,
    pair_index: usize,
    recorded: &Recorded,
    summary: &toponav_core::AgentSummary,
) -> serde_json::Value {
    let (rec, sensor_events) = (&recorded.rec, &recorded.sensor_events);
    let pair = world.pairs[pair_index];
    let traj: Vec<[f64; 4]> = env
        .trajectory()
        .iter()
        .enumerate()
        .map(|(i, p)| [i as f64 * cfg.sim.robot.limits.dt, p.x, p.y, p.theta])
        .collect();
    json!({
        "schema": 1,
        "scenario": rec.scenario,
        "method": rec.method,
        "world": world.name,
        "world_seed": rec.world_seed,
        "pair": rec.pair,
        "episode_seed": rec.episode_seed,
        "success": rec.success,
        "time_s": rec.time_s,
        "time_limit_s": rec.time_limit_s,
        "timed_out": rec.timed_out,
        "path_length_m": rec.path_length_m,
        "coverage": rec.coverage,
        "collisions": rec.collisions,
        "contact_steps": env.stats().contact_steps,
        "collision_events": env.collision_points().iter().map(|(p, steep)| json!({"x": p.x, "y": p.y, "theta": p.theta, "kind": if *steep { "steep_terrain" } else { "obstacle" }})).collect::<Vec<_>>(),
        "spl": rec.spl(),
        "soft_spl": rec.soft_spl(),
        "faults": cfg.sim.faults,
        "sensor_events": sensor_events.iter().map(|e| json!({"t_s": e.time_s, "event": e.event, "sensors": e.sensors})).collect::<Vec<_>>(),
        "stale_stops": rec.stale_stops,
        "spl_inputs": {
            "shortest_path_m": rec.shortest_path_m,
            "path_length_m": rec.path_length_m,
            "start_goal_distance_m": rec.start_goal_distance_m,
            "final_goal_distance_m": rec.final_goal_distance_m,
        },
        "start": [pair.start.x, pair.start.y, pair.start.theta],
        "goal": pt(pair.goal),
        "goal_radius_m": cfg.sim.episode.goal_radius,
        "trajectory_columns": ["t_s", "x_m", "y_m", "theta_rad"],
        "trajectory_frame": "world (ground truth)",
        "trajectory": traj,
        "reward_terms": summary.reward_terms.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "agent_counters": summary.counters.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "topomap_frame": "odom (the start pose); odom_frame_in_world gives it",
        "odom_frame_in_world": env.odom_frame().map(|p| [p.x, p.y, p.theta]),
        "commit": commit(),
    })
}

/// `topomap.json` (and `topomap.graphml`) of the agent's map; methods
/// without one write an empty map (same contract).
fn write_topomap(
    dir: &std::path::Path,
    method: &str,
    summary: &toponav_core::AgentSummary,
) -> Result<()> {
    match &summary.topomap_json {
        Some(text) => {
            write_atomic(&dir.join("topomap.json"), text.as_bytes())?;
            if let Ok(m) = toponav_map::TopoMap::from_json(text, "topomap.json") {
                write_atomic(&dir.join("topomap.graphml"), m.to_graphml().as_bytes())?;
            }
        }
        None => {
            let topomap = json!({"schema": 1, "method": method, "nodes": [], "edges": [],
                "note": "this method keeps no topological map"});
            write_json(&dir.join("topomap.json"), &topomap)?;
        }
    }
    Ok(())
}

/// The episode's one-line outcome, and what the animation and the bag hold.
fn print_summary(
    a: &RunArgs,
    label: &str,
    world_seed: u64,
    recorded: &Recorded,
    gif: Option<&toponav_eval::viz::animate::GifInfo>,
) {
    let rec = &recorded.rec;
    println!(
        "{} on {} (seed {}, pair {}): {} in {:.1} s, {:.1} m driven (shortest {:.1} m), coverage {:.0} %, {} collisions",
        rec.method,
        label,
        world_seed,
        a.pair,
        if rec.success { "reached the goal" } else if rec.timed_out { "timed out" } else { "failed" },
        rec.time_s,
        rec.path_length_m,
        rec.shortest_path_m,
        rec.coverage * 100.0,
        rec.collisions
    );
    if let Some(g) = gif {
        println!(
            "animation: episode.gif, {} frames (one every {} steps), {}x{} px, {:.0} KiB",
            g.frames,
            g.every_steps,
            g.width,
            g.height,
            g.bytes as f64 / 1024.0
        );
    }
    if let (Some(counts), Some(p)) = (&recorded.bag, &a.mcap) {
        let total: u32 = counts.values().sum();
        println!(
            "rosbag2 (MCAP): {}, {total} messages on {} topics",
            p.display(),
            counts.len()
        );
    }
}

/// Reads a prior topological map and moves it into the odom frame of an
/// episode starting at `start` (world frame).
fn prior_map_json(path: &std::path::Path, start: toponav_core::Pose2) -> Result<String> {
    // Regular files only, capped as a topomap is (a FIFO would block, a
    // device be read for ever).
    let read = |p: &std::path::Path| {
        toponav_core::fsutil::read_regular_string(p, toponav_map::files::MAX_FILE_BYTES)
            .map_err(|e| bad(format!("{}: cannot read: {e}", p.display())))
    };
    if !path.is_dir() {
        return read(path);
    }
    let map_path = path.join("topomap.json");
    let text = read(&map_path)?;
    // Checked as written (the messages name this file, its field and the
    // position in it), before it is moved into the new frame.
    toponav_map::TopoMap::from_json(&text, &map_path.display().to_string())
        .map_err(|e| bad(format!("--prior-map {}: {e}", path.display())))?;
    let ep_path = path.join("episode.json");
    let ep: serde_json::Value = serde_json::from_str(&read(&ep_path)?)
        .map_err(|e| bad(format!("{}: {e}", ep_path.display())))?;
    let f = ep["odom_frame_in_world"].as_array().and_then(|v| {
        let g = |i: usize| v.get(i).and_then(|x| x.as_f64());
        Some(toponav_core::Pose2::new(g(0)?, g(1)?, g(2)?))
    });
    let Some(old) = f else {
        return Err(bad(format!(
            "{}: field `odom_frame_in_world`: expected [x, y, theta]",
            ep_path.display()
        )));
    };
    let mut map: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("{}: {e}", path.join("topomap.json").display())))?;
    let to_new = start.inverse().compose(&old);
    if let Some(nodes) = map.get_mut("nodes").and_then(|n| n.as_array_mut()) {
        for n in nodes {
            let (Some(x), Some(y)) = (n["x"].as_f64(), n["y"].as_f64()) else {
                continue;
            };
            let q = to_new.transform(toponav_core::Vec2::new(x, y));
            n["x"] = json!(q.x);
            n["y"] = json!(q.y);
        }
    }
    // The explored grid is axis-aligned in the old frame: dropped when moved.
    if to_new.position().norm() > 1e-9 || to_new.theta.abs() > 1e-9 {
        map["explored"] = json!([]);
    }
    Ok(map.to_string())
}
