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

mod tour;

pub use crate::config::TeachConfig;
pub use tour::{keyframe_image, teach_traversal, KEYFRAME_IMAGE_SCALE};

use crate::arm::{Arm, TourUse};
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::methods::detector_for;
use crate::models::Models;
use crate::perception::DetectorChoice;
use std::sync::Arc;
use toponav_core::{Agent, Experience, Pose2};
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::World;

/// What one recorded traversal amounted to.
#[derive(Debug, Clone, PartialEq)]
pub struct TaughtWorld {
    /// Name of the world (`"<scenario> seed <n>"` for the built-in ones).
    pub world: String,
    /// Seed it was taught with.
    pub seed: u64,
    /// Duration, seconds.
    pub duration_s: f64,
    /// Distance driven, metres.
    pub length_m: f64,
    /// Keyframes recorded.
    pub keyframes: usize,
}

/// The traversals recorded with `models` so far, in key order.
pub fn taught_worlds(models: &Models) -> Vec<TaughtWorld> {
    models
        .tours()
        .into_iter()
        .map(|(world, seed, e)| TaughtWorld {
            world,
            seed,
            duration_s: e.duration_s,
            length_m: e.length_m,
            keyframes: e.keyframes.len(),
        })
        .collect()
}

/// The teach traversal of `world` (seed `seed`) with `detector`, recorded
/// once per [`Models`] for a given world, seed, detector and configuration.
pub fn experience_for(
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    detector: DetectorChoice,
    models: &Models,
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
        serde_json::to_string(&tour::tour_frontier(cfg)).unwrap_or_default(),
        serde_json::to_string(&cfg.perception).unwrap_or_default(),
    );
    if let Some(e) = models.tour(&key) {
        return Ok(e);
    }
    let e = Arc::new(teach_traversal(world, mask, cfg, seed, detector, models)?);
    models.keep_tour(key, (world.name.clone(), seed, e.clone()));
    Ok(e)
}

/// Prepares `agent` for an episode of `world` starting at `start` (world
/// frame = the map frame of the traversal): gives it the world's teach
/// traversal (recorded with the detector of its method) if it needs one
/// (once: `given` tracks it) and the initial pose.
#[allow(clippy::too_many_arguments)]
pub fn prepare_agent(
    agent: &mut dyn Agent,
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    start: Pose2,
    given: &mut bool,
    models: &Models,
) -> Result<(), EvalError> {
    let detector = detector_for(agent.name());
    prepare_agent_with(
        agent, world, mask, cfg, seed, start, given, detector, models,
    )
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
    models: &Models,
) -> Result<(), EvalError> {
    let arm = cfg.teach.arm;
    let uses = arm.tour_use(agent);
    if uses == TourUse::None {
        return Ok(());
    }
    let exp = experience_for(world, mask, cfg, seed, detector, models)?;
    if uses == TourUse::Experience && !*given {
        agent
            .set_experience(&exp)
            .map_err(|source| EvalError::AgentRefused {
                world: world.name.clone(),
                source,
            })?;
        *given = true;
    }
    if uses == TourUse::PriorMap {
        let map = toponav_nav::toponav::prior_topomap(&exp, start, &cfg.toponav_for_sim())
            .map_err(|e| EvalError::PriorMap {
                world: world.name.clone(),
                message: e.to_string(),
            })?;
        agent
            .set_prior_map(&map.to_json())
            .map_err(|source| EvalError::AgentRefused {
                world: world.name.clone(),
                source,
            })?;
    }
    // No ground truth: the experience baselines localise on the tour (a
    // method offered the tour, topomap, is still placed on it).
    if arm.gives_initial_pose() || (uses == TourUse::Experience && !agent.needs_experience()) {
        agent.set_initial_pose(start);
    }
    Ok(())
}
