//! The prior-experience budget: one teach traversal per world, recorded
//! before the timed episodes and given to every method that needs one
//! (`placenav`, `ving`, `ltvn`; [`toponav_core::Agent::needs_experience`]).
//!
//! The traversal is a tour, as an operator would drive a robot through a
//! new building to teach it: `waypoints` points sampled in the world's free
//! space (the start/goal sampler with a seed of its own, so they are not
//! the evaluation pairs), visited in greedy nearest-first order by the
//! `frontier` agent (which knows nothing of the world), for at most
//! `duration_s` seconds in all. Each leg starts where the last one ended;
//! its odometry is registered at the leg's start, as a mapping run with
//! SLAM would give it. A keyframe (map-frame pose, scan, the CNN+CBAM
//! detector's detections with `f_ROI`) is recorded every
//! `keyframe_spacing_m` metres or `keyframe_turn_rad` of turning.
//!
//! In the `no-ground-truth` arm ([`crate::arm::Arm`]) the tour uses no
//! ground truth: its waypoints are drawn uniformly from the world's
//! reachable free space (not by the start/goal sampler), and the legs are
//! not re-registered: the keyframes carry the teach robot's dead-reckoned
//! pose, chained from the tour's start, drift included.

use crate::arm::Arm;
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::perception::{detector_for, DetectorChoice};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use toponav_core::{normalize_angle, Agent, EpisodeStart, Experience, Keyframe, Pose2, Vec2};
use toponav_nav::FrontierAgent;
use toponav_sim::coverage::FreeMask;
use toponav_sim::planner::GridPlanner;
use toponav_sim::scenario::sample_pairs;
use toponav_sim::world::{StartGoal, World};
use toponav_sim::Env;

/// Seed offset of the tour's waypoints (apart from the evaluation pairs').
const TEACH_SEED_XOR: u64 = 0x7EAC_4000_0000_0001;
/// Seed offset of the no-ground-truth tour's waypoints (another stream, so
/// that they are not the reference tour's, nor the evaluation pairs').
const INDEPENDENT_SEED_XOR: u64 = 0x1D3F_0000_0000_0000;
/// Goal weight of the tour's frontier driver (the `frontier` method's
/// default before it was tuned).
const TOUR_W_GOAL: f64 = 1.0;
/// Clearance of a uniformly drawn waypoint beyond the robot's radius, metres.
const WAYPOINT_CLEARANCE_M: f64 = 0.3;

/// The `[teach]` section: the budget of prior experience.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeachConfig {
    /// Longest teach traversal per world, seconds of simulated driving.
    pub duration_s: f64,
    /// Tour waypoints sampled per batch (a new batch follows when one is
    /// done before `duration_s`).
    pub waypoints: usize,
    /// A keyframe is recorded after this much driving, metres.
    pub keyframe_spacing_m: f64,
    /// ... or this much turning since the last keyframe, radians.
    pub keyframe_turn_rad: f64,
    /// What each method is told ([`Arm`]; `toponav eval --arm`); left out
    /// of written configs when it is the default `reference`.
    #[serde(skip_serializing_if = "Arm::is_reference")]
    pub arm: Arm,
}

impl Default for TeachConfig {
    fn default() -> Self {
        Self {
            duration_s: 300.0,
            waypoints: 12,
            keyframe_spacing_m: 0.5,
            keyframe_turn_rad: 0.5,
            arm: Arm::Reference,
        }
    }
}

impl TeachConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |f: &str, m: &str| Err(EvalError::Invalid(format!("teach.{f}: {m}")));
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 1e5) {
            return bad("duration_s", "must be in (0, 100000] seconds");
        }
        if self.waypoints < 2 || self.waypoints > 1000 {
            return bad("waypoints", "must be between 2 and 1000");
        }
        if !(self.keyframe_spacing_m.is_finite() && self.keyframe_spacing_m > 0.0) {
            return bad("keyframe_spacing_m", "must be finite and > 0");
        }
        if !(self.keyframe_turn_rad.is_finite() && self.keyframe_turn_rad > 0.0) {
            return bad("keyframe_turn_rad", "must be finite and > 0");
        }
        Ok(())
    }
}

/// Greedy nearest-first order of `pts` from the first.
fn tour_order(mut pts: Vec<Vec2>) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(pts.len());
    if pts.is_empty() {
        return out;
    }
    let mut cur = pts.remove(0);
    out.push(cur);
    while !pts.is_empty() {
        let (k, _) = pts
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.dist(cur).total_cmp(&b.1.dist(cur)).then(a.0.cmp(&b.0)))
            .expect("non-empty");
        cur = pts.remove(k);
        out.push(cur);
    }
    out
}

/// Records the teach traversal of `world` (seeded by `seed`, the world's
/// seed) with `detector`, the one the method that will use it sees
/// ([`crate::perception::detector_for`]), so that its keyframes' `f_ROI`
/// match what the method observes in its episodes.
pub fn teach_traversal(
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    detector: DetectorChoice,
) -> Result<Experience, EvalError> {
    let t = &cfg.teach;
    let ground_truth = t.arm.tour_uses_ground_truth();
    let stream = if ground_truth {
        0
    } else {
        INDEPENDENT_SEED_XOR
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ TEACH_SEED_XOR ^ stream);
    let grid = (!ground_truth).then(|| GridPlanner::for_world(world, &cfg.sim));
    let batch = |rng: &mut ChaCha8Rng, from: Option<Vec2>| -> Result<_, EvalError> {
        let mut pts: Vec<Vec2> = from.into_iter().collect();
        let theta = match &grid {
            Some(g) => {
                pts.extend(uniform_waypoints(world, g, cfg, rng, t.waypoints));
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
            }
            None => {
                let pairs = sample_pairs(world, &cfg.sim, rng, t.waypoints.div_ceil(2))?;
                pts.extend(pairs.iter().flat_map(|p| [p.start.position(), p.goal]));
                pairs.first().map_or(0.0, |p| p.start.theta)
            }
        };
        pts.truncate(t.waypoints + usize::from(from.is_some()));
        Ok((tour_order(pts), theta))
    };
    let (mut tour, theta0) = batch(&mut rng, None)?;
    if tour.len() < 2 {
        return Ok(Experience::default());
    }
    let mut pose = Pose2::new(tour[0].x, tour[0].y, theta0);
    // Where the teach robot believes it is (map frame): the true pose at
    // every leg's start with ground truth, else its dead reckoning.
    let mut belief = pose;
    let mut env = Env::with_free_mask(world.clone(), cfg.sim.clone(), mask.clone())?;
    env.set_coverage_enabled(false);
    cfg.perception.plug_choice(&mut env, detector)?;
    let mut exp = Experience::default();
    let mut last_kf: Option<(Pose2, f64)> = None;
    let mut next = 1;
    let mut leg = 0usize;
    // Batches of waypoints until the budget is spent (a batch that ends
    // early is followed by a new one from where the robot is); 1000 legs
    // at most, so a world where no leg makes progress still ends.
    while exp.duration_s < t.duration_s && leg < 1000 {
        if next >= tour.len() {
            tour = batch(&mut rng, Some(pose.position()))?.0;
            next = 1;
            if tour.len() < 2 {
                break;
            }
        }
        let goal = tour[next];
        next += 1;
        leg += 1;
        let sg = StartGoal {
            start: pose,
            goal,
            shortest_path_m: pose.position().dist(goal),
        };
        let obs = env.reset_with(sg, seed.wrapping_add(leg as u64))?.clone();
        let mut agent = FrontierAgent::new(tour_frontier(cfg), cfg.dwa_for_robot())
            .map_err(|e| EvalError::Invalid(format!("frontier: {e}")))?;
        agent.reset(&EpisodeStart {
            goal: obs.goal,
            goal_radius: cfg.sim.episode.goal_radius,
            dt: cfg.sim.robot.dt,
            seed: seed.wrapping_add(leg as u64),
        });
        let leg_start_s = exp.duration_s;
        let mut cmd = agent.act(&obs);
        loop {
            let obs = env.observation().expect("episode running");
            let map_pose = belief.compose(&obs.odom.pose);
            let due = last_kf.is_none_or(|(p, _)| {
                p.position().dist(map_pose.position()) >= t.keyframe_spacing_m
                    || normalize_angle(p.theta - map_pose.theta).abs() >= t.keyframe_turn_rad
            });
            if due && map_pose.is_finite() {
                exp.keyframes.push(Keyframe {
                    time_s: leg_start_s + obs.time,
                    pose: map_pose,
                    scan: obs.scan.clone(),
                    detections: obs.detections.items.clone(),
                });
                last_kf = Some((map_pose, leg_start_s + obs.time));
            }
            if leg_start_s + obs.time >= t.duration_s {
                break;
            }
            let out = env.step(cmd);
            if out.terminated || out.truncated {
                break;
            }
            cmd = agent.act(env.observation().expect("episode running"));
        }
        let s = env.stats();
        exp.duration_s = leg_start_s + s.time_s;
        exp.length_m += s.path_length_m;
        let end_belief = env
            .observation()
            .map_or(belief, |o| belief.compose(&o.odom.pose));
        pose = env.true_pose().unwrap_or(pose);
        belief = if ground_truth { pose } else { end_belief };
    }
    Ok(exp)
}

/// The tour driver's settings: the `frontier` method's, with the goal
/// weight held at [`TOUR_W_GOAL`], so that tuning the `frontier` method
/// (`frontier.w_goal`, configs/tuning/) does not change what the
/// experience baselines are given.
fn tour_frontier(cfg: &TopoNavConfig) -> toponav_nav::FrontierConfig {
    toponav_nav::FrontierConfig {
        w_goal: TOUR_W_GOAL,
        ..cfg.frontier.clone()
    }
}

/// `n` points drawn uniformly from the world's largest reachable free
/// region, each at least the robot's radius plus [`WAYPOINT_CLEARANCE_M`]
/// from obstacles (fewer if the world has hardly any such space).
fn uniform_waypoints(
    world: &World,
    grid: &GridPlanner,
    cfg: &TopoNavConfig,
    rng: &mut ChaCha8Rng,
    n: usize,
) -> Vec<Vec2> {
    let Some(comp) = grid.largest_component() else {
        return Vec::new();
    };
    let clearance = cfg.sim.robot.radius + WAYPOINT_CLEARANCE_M;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n * 1000 {
        if out.len() == n {
            break;
        }
        let p = Vec2::new(
            rng.random_range(world.min.x..world.max.x),
            rng.random_range(world.min.y..world.max.y),
        );
        if grid.cell_of(p).is_some_and(|k| grid.component[k] == comp) && world.is_free(p, clearance)
        {
            out.push(p);
        }
    }
    out
}

type Cached = (String, u64, Arc<Experience>);
static CACHE: Mutex<BTreeMap<String, Cached>> = Mutex::new(BTreeMap::new());

/// The traversals recorded in this process so far, in key order.
pub fn taught_worlds() -> Vec<crate::report_teach::TaughtWorld> {
    let Ok(c) = CACHE.lock() else {
        return Vec::new();
    };
    c.values()
        .map(|(world, seed, e)| crate::report_teach::TaughtWorld {
            world: world.clone(),
            seed: *seed,
            duration_s: e.duration_s,
            length_m: e.length_m,
            keyframes: e.keyframes.len(),
        })
        .collect()
}

/// The teach traversal of `world` (seed `seed`) with `detector`, recorded
/// once per process for a given world, seed, detector and configuration.
pub fn experience_for(
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    detector: DetectorChoice,
) -> Result<Arc<Experience>, EvalError> {
    // The same-prior arm records the reference arm's tour.
    let mut teach = cfg.teach.clone();
    if teach.arm.tour_uses_ground_truth() {
        teach.arm = Arm::Reference;
    }
    let key = format!(
        "{}|{seed}|{detector:?}|{}|{}|{}|{}",
        world.name,
        serde_json::to_string(&teach).unwrap_or_default(),
        serde_json::to_string(&cfg.sim).unwrap_or_default(),
        serde_json::to_string(&tour_frontier(cfg)).unwrap_or_default(),
        serde_json::to_string(&cfg.perception).unwrap_or_default(),
    );
    if let Some(e) = CACHE
        .lock()
        .ok()
        .and_then(|c| c.get(&key).map(|v| v.2.clone()))
    {
        return Ok(e);
    }
    // Recorded outside the lock (worlds are taught in parallel); the
    // traversal is deterministic, so a duplicate is identical.
    let e = Arc::new(teach_traversal(world, mask, cfg, seed, detector)?);
    if let Ok(mut c) = CACHE.lock() {
        c.insert(key, (world.name.clone(), seed, e.clone()));
    }
    Ok(e)
}

/// Prepares `agent` for an episode of `world` starting at `start` (world
/// frame = the map frame of the traversal): gives it the world's teach
/// traversal (recorded with the detector of its method) if it needs one
/// (once: `given` tracks it) and the initial pose.
pub fn prepare_agent(
    agent: &mut dyn Agent,
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    start: Pose2,
    given: &mut bool,
) -> Result<(), EvalError> {
    let detector = detector_for(agent.name());
    prepare_agent_with(agent, world, mask, cfg, seed, start, given, detector)
}

/// [`prepare_agent`] with the traversal recorded by `detector` (a
/// registered method's own, see `MethodRegistry::register_with_detector`).
#[allow(clippy::too_many_arguments)]
pub fn prepare_agent_with(
    agent: &mut dyn Agent,
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    start: Pose2,
    given: &mut bool,
    detector: DetectorChoice,
) -> Result<(), EvalError> {
    let arm = cfg.teach.arm;
    let needs = agent.needs_experience();
    // Same-prior arm: a method that keeps a map but needs no tour is given
    // the tour itself (topomap's prior SLAM map) or its topological map.
    let offer = arm.offers_prior() && !needs;
    let takes_tour = offer && agent.accepts_experience();
    let takes_map = offer && !takes_tour && agent.accepts_prior_map();
    if !(needs || takes_tour || takes_map) {
        return Ok(());
    }
    let exp = experience_for(world, mask, cfg, seed, detector)?;
    if (needs || takes_tour) && !*given {
        agent
            .set_experience(&exp)
            .map_err(|e| EvalError::Invalid(format!("{}: {e}", world.name)))?;
        *given = true;
    }
    if takes_map {
        let map = toponav_nav::toponav::prior_topomap(&exp, start, &cfg.toponav_for_sim())
            .map_err(|e| EvalError::Invalid(format!("{}: prior map: {e}", world.name)))?;
        agent
            .set_prior_map(&map.to_json())
            .map_err(|e| EvalError::Invalid(format!("{}: {e}", world.name)))?;
    }
    // No ground truth: the experience baselines localise on the tour.
    if takes_tour || arm.gives_initial_pose() {
        agent.set_initial_pose(start);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tour_goes_nearest_first_and_bad_budgets_are_refused() {
        let pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(5.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
        ];
        let xs: Vec<f64> = tour_order(pts).iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![0.0, 1.0, 2.0, 5.0]);
        TeachConfig::default().validate().unwrap();
        let c = TeachConfig {
            waypoints: 1,
            ..TeachConfig::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("teach.waypoints"));
    }
}
