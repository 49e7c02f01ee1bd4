//! `toponav bench`, part "one TopoNav decision": latency of the agent's
//! `act()` with a large prior topological map (1,000 and 100,000 nodes).
//!
//! Set-up (not timed): a prior map of N nodes on a jittered square lattice
//! ([`SPACING_M`] apart, +-0.5 m jitter, centred on the odom origin, i.e. the
//! robot's start; 100,000 nodes span about 950 m), three landmarks to one
//! generated subgoal, random features of the configured length in [-1, 1),
//! a third of the nodes with one or two visits, edges to the right and upper
//! neighbours (about 2 per node) 0-20 % longer than the straight line,
//! nothing explored (every node starts as a frontier), deterministic seed.
//! It reaches the agent through `Agent::set_prior_map` (its JSON), as a real
//! prior map does. The observations come from the simulator driving in a
//! generated `features` world (LiDAR scans, odometry, elevation patches and
//! the oracle's detections are real); episodes run pair after pair and
//! `reset` (which clones the prior map) is not timed.
//!
//! Timed region: each `Agent::act(&obs)` call, with `Instant`, nothing else
//! (not `Env::step`, not the detector: the oracle runs inside the env, and a
//! CNN detector would too). What `act` contains:
//! - learned `toponav` (h-DQN, shipped weights): map update every step
//!   (explored disc, frontier re-check, visits, every detection of a new
//!   frame through `IsNewNode`), reward terms; at a decision (every 0.3 s =
//!   3 control steps, so only those calls are the samples) the DWA shield
//!   over the 7 motion primitives (it replaces DWA sampling), and when the
//!   option ends the candidate pool (map nodes within `candidate_radius_m`,
//!   generated subgoal, free directions; scored by Algorithm 1 and cut to
//!   `max_candidates` slots), the meta-controller forward over the slots,
//!   then the sub-controller forward;
//! - `toponav-heuristic` (`TopoNavAgent`): the same map update, Algorithm 1
//!   over the detections, the subgoal logic and the DWA with Nav2 DWB's
//!   default 20 x 20 velocity samples, on every control step (steps where
//!   the rotation shim turns in place skip the DWA; their share is printed).
//!
//! Excluded: graph re-planning (neither agent calls `shortest_path` inside
//! `act`; `map.plan_ms.*` measures it on its own), the detector, the
//! simulator, episode resets. A warm-up of decisions is discarded first.
//! Figures are the median and p99 over the samples in ms.

use anyhow::{ensure, Result};
use std::sync::Arc;
use std::time::Instant;
use toponav_core::{Agent, EpisodeStart, Observation, Twist, Vec2};
use toponav_eval::TopoNavConfig;
use toponav_learn::hdqn::{Category, HdqnAgent};
use toponav_map::{NodeKind, SplitMix64, TopoMap, TopoMapConfig};
use toponav_nav::TopoNavAgent;
use toponav_sim::{Env, Scenario};

/// Lattice spacing of the prior map, metres.
const SPACING_M: f64 = 3.0;

/// A figure: name, value, unit, note.
pub type DecisionFig = (String, f64, &'static str, String);

/// The prior map described in the module documentation.
fn prior_map(n: usize, cfg: &TopoMapConfig, seed: u64) -> Result<TopoMap> {
    let mut rng = SplitMix64::new(seed);
    let mut map = TopoMap::new(cfg.clone())?;
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let half = (side - 1) as f64 * SPACING_M / 2.0;
    for k in 0..n {
        let (i, j) = ((k % side) as f64, (k / side) as f64);
        let p = Vec2::new(
            i * SPACING_M - half + rng.next_f64() - 0.5,
            j * SPACING_M - half + rng.next_f64() - 0.5,
        );
        let kind = if k % 4 == 3 {
            NodeKind::Subgoal
        } else {
            NodeKind::Landmark
        };
        let f: Vec<f32> = (0..cfg.feature_len)
            .map(|_| (rng.next_f64() * 2.0 - 1.0) as f32)
            .collect();
        let id = map.add_node(kind, p, f, 0.0, None)?;
        for _ in 0..rng.below(6).saturating_sub(3) {
            map.record_visit(id)?;
        }
    }
    for k in 0..n {
        for m in [k + 1, k + side] {
            if m < n && (m == k + side || (k % side) + 1 < side) {
                let (a, b) = (k as u32, m as u32);
                let d = map.node(a).map(|x| x.position).unwrap_or_default();
                let e = map.node(b).map(|x| x.position).unwrap_or_default();
                map.connect(a, b, d.dist(e) * (1.0 + 0.2 * rng.next_f64()))?;
            }
        }
    }
    Ok(map)
}

fn pct(sorted: &[f64], q: f64) -> f64 {
    let i = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[i]
}

/// Drives `agent` in `env` episode after episode and times `act`. `probe`
/// runs after each call (untimed) with the command and says whether it was
/// a decision (`None`: not a sample) and of which kind (`Some(true)`: one
/// that chose a subgoal). Returns the samples (ms, kind) after `warmup`.
fn drive<A: Agent>(
    agent: &mut A,
    env: &mut Env,
    warmup: usize,
    want: usize,
    mut probe: impl FnMut(&A, &Observation, Twist) -> Option<bool>,
) -> Result<Vec<(f64, bool)>> {
    let cfg = env.config().clone();
    let pairs = env.world().pairs.len();
    ensure!(pairs > 0, "bench world has no start/goal pairs");
    let (mut samples, mut seen, mut episode) = (Vec::with_capacity(want), 0usize, 0usize);
    while samples.len() < want {
        ensure!(episode < 10_000, "decision bench: too few decisions");
        let mut obs = env.reset(episode % pairs, 7_000 + episode as u64)?.clone();
        agent.reset(&EpisodeStart {
            goal: obs.goal,
            goal_radius: cfg.episode.goal_radius,
            dt: cfg.robot.limits.dt,
            seed: episode as u64,
        });
        episode += 1;
        loop {
            let t0 = Instant::now();
            let cmd = agent.act(&obs);
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            if let Some(kind) = probe(agent, &obs, cmd) {
                seen += 1;
                if seen > warmup {
                    samples.push((ms, kind));
                }
            }
            let out = env.step(cmd);
            if out.terminated || out.truncated || samples.len() >= want {
                break;
            }
            obs.clone_from(env.observation().expect("episode running"));
        }
    }
    Ok(samples)
}

/// Sorted latencies (ms) of the samples, of those of kind `true`.
fn split(s: &[(f64, bool)]) -> (Vec<f64>, Vec<f64>) {
    let mut all: Vec<f64> = s.iter().map(|x| x.0).collect();
    let mut kind: Vec<f64> = s.iter().filter(|x| x.1).map(|x| x.0).collect();
    all.sort_by(f64::total_cmp);
    kind.sort_by(f64::total_cmp);
    (all, kind)
}

/// Map nodes (landmarks and subgoals) within `r` of the odom position.
fn map_nodes_within(map: &TopoMap, obs: &Observation, r: f64) -> usize {
    map.within(obs.odom.pose.position(), r)
        .into_iter()
        .filter(|&id| {
            map.node(id)
                .is_some_and(|n| matches!(n.kind, NodeKind::Landmark | NodeKind::Subgoal))
        })
        .count()
}

/// The decision figures (see the module documentation).
pub fn figures(quick: bool) -> Result<Vec<DecisionFig>> {
    let budget = if quick { (20, 300) } else { (100, 3_000) };
    let cfg = TopoNavConfig::default();
    let world = Arc::new(Scenario::Features.generate(2_000_000, &cfg.sim)?);
    let mut env = Env::new(world, cfg.sim.clone())?;
    env.set_coverage_enabled(false);
    let learned =
        toponav_eval::learned::trained_agent("toponav", &cfg, &toponav_eval::Models::new())?;
    let mut figs = Vec::new();
    for n in [1_000usize, 100_000] {
        figs.extend(learned_figures(n, &learned, &cfg, &mut env, budget)?);
        let radius = learned.config().candidate_radius_m;
        figs.extend(heuristic_figures(n, radius, &cfg, &mut env, budget)?);
    }
    Ok(figs)
}

/// The learned `toponav`'s decision times with an `n`-node prior map;
/// `(warmup, want)` steps.
fn learned_figures(
    n: usize,
    learned: &HdqnAgent,
    cfg: &TopoNavConfig,
    env: &mut Env,
    (warmup, want): (usize, usize),
) -> Result<Vec<DecisionFig>> {
    let k = learned.config().max_candidates;
    let radius = learned.config().candidate_radius_m;
    let mut figs = Vec::new();
    let mut agent = with_prior_map(n, learned, cfg)?;
    let (mut last, mut metas, mut in_radius, mut map_subgoals) = ((0, 0), 0u64, 0usize, 0u64);
    let mut min_len = usize::MAX;
    let s = drive(&mut agent, env, warmup, want, |a, obs, _| {
        let st = a.stats();
        let now = (st.decisions, st.options);
        let decided = now.0 != last.0;
        let switched = now.1 != last.1;
        if switched {
            // An option switch: the candidate pool was built here.
            metas += 1;
            in_radius += map_nodes_within(a.map(), obs, radius);
            if let Some((c, _)) = a.current_subgoal() {
                map_subgoals += matches!(c, Category::Landmark | Category::Frontier) as u64;
            }
        }
        last = now;
        min_len = min_len.min(a.map().len());
        decided.then_some(switched)
    })?;
    let (s, meta) = split(&s);
    ensure!(
        min_len >= n,
        "the agent's map has {min_len} nodes, fewer than the {n} of the prior"
    );
    let mean_in = in_radius as f64 / metas.max(1) as f64;
    ensure!(
        mean_in >= 1.0,
        "no prior-map node within {radius} m of the robot"
    );
    eprintln!(
        "bench:   toponav, {n} nodes: agent map >= {min_len} nodes; {metas} subgoal choices \
         with {mean_in:.0} map nodes within {radius} m on average (cut to {k} slots), \
         {map_subgoals} of them map nodes; {} decisions timed, {} with a subgoal choice \
         (median {:.3} ms, max {:.3} ms), max of all {:.3} ms",
        s.len(),
        meta.len(),
        if meta.is_empty() {
            f64::NAN
        } else {
            pct(&meta, 0.5)
        },
        meta.last().copied().unwrap_or(f64::NAN),
        s[s.len() - 1],
    );
    let note = format!(
        "learned toponav act() at a decision (map update, shield over 7 primitives, \
         candidates ~{mean_in:.0} map nodes in {radius} m -> {k} slots + meta forward \
         when the option ends, sub forward); {n}-node prior map, features world, \
         {} samples",
        s.len()
    );
    figs.push((
        format!("decision.median_ms.nodes_{n}"),
        pct(&s, 0.5),
        "ms",
        note.clone(),
    ));
    figs.push((
        format!("decision.p99_ms.nodes_{n}"),
        pct(&s, 0.99),
        "ms",
        format!("{note}; target <= 1 ms at 100000 nodes"),
    ));

    Ok(figs)
}

/// `learned` with an `n`-node prior map of the learned agent's map
/// settings (its feature threshold is the CNN's; the heuristic one gets
/// its own).
fn with_prior_map(n: usize, learned: &HdqnAgent, cfg: &TopoNavConfig) -> Result<HdqnAgent> {
    let t0 = Instant::now();
    let mut mcfg = cfg.toponav_for_sim().map;
    mcfg.feature_threshold = cfg.perception.feature_threshold;
    let json = prior_map(n, &mcfg, 11)?.to_json();
    let mut agent: HdqnAgent = learned.clone();
    agent.set_prior_map(&json)?;
    eprintln!(
        "bench:   {n}-node prior map built and loaded in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(agent)
}

/// `toponav-heuristic`'s step times with an `n`-node prior map (map nodes
/// counted within `radius` metres); `(warmup, want)` steps.
fn heuristic_figures(
    n: usize,
    radius: f64,
    cfg: &TopoNavConfig,
    env: &mut Env,
    (warmup, want): (usize, usize),
) -> Result<Vec<DecisionFig>> {
    let mut figs = Vec::new();
    let t0 = Instant::now();
    let json = prior_map(n, &cfg.toponav_for_sim().map, 11)?.to_json();
    let mut agent = TopoNavAgent::new(
        "toponav-heuristic",
        cfg.toponav_for_sim(),
        cfg.dwa_for_robot(),
    )?;
    agent.set_prior_map(&json)?;
    drop(json);
    eprintln!(
        "bench:   {n}-node prior map (heuristic) in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    let (mut min_len, mut in_radius, mut steps) = (usize::MAX, 0usize, 0u64);
    let s = drive(&mut agent, env, warmup, want, |a, obs, cmd| {
        min_len = min_len.min(a.map().len());
        in_radius += map_nodes_within(a.map(), obs, radius);
        steps += 1;
        // v = 0: the rotation shim turned in place (the DWA did not run)
        // or the goal was reached.
        Some(cmd.v == 0.0)
    })?;
    let (s, turns) = split(&s);
    ensure!(
        min_len >= n,
        "the heuristic agent's map has {min_len} nodes, fewer than the {n} of the prior"
    );
    eprintln!(
        "bench:   toponav-heuristic, {n} nodes: agent map >= {min_len} nodes, {:.0} map \
         nodes within {radius} m on average; {} steps timed, {} of them without the DWA \
         (turn in place), max {:.3} ms",
        in_radius as f64 / steps.max(1) as f64,
        s.len(),
        turns.len(),
        s[s.len() - 1],
    );
    let note = format!(
        "toponav-heuristic act() (map update, Algorithm 1/2, DWA 20 x 20 samples); \
         {n}-node prior map, features world, {} samples",
        s.len()
    );
    figs.push((
        format!("decision.heuristic.median_ms.nodes_{n}"),
        pct(&s, 0.5),
        "ms",
        note.clone(),
    ));
    figs.push((
        format!("decision.heuristic.p99_ms.nodes_{n}"),
        pct(&s, 0.99),
        "ms",
        note,
    ));
    Ok(figs)
}
