//! The teach tour: its waypoints (the start/goal sampler with a seed of
//! its own, or in the `no-ground-truth` arm drawn uniformly from the
//! reachable free space on another stream), their nearest-first order, and
//! the drive through them with the `frontier` agent, recording keyframes.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::models::Models;
use crate::perception::DetectorChoice;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use toponav_core::{
    normalize_angle, Agent, EpisodeStart, Experience, Image, Keyframe, Pose2, Vec2,
};
use toponav_learn::place::downsample_rgb;
use toponav_nav::FrontierAgent;
use toponav_sim::coverage::FreeMask;
use toponav_sim::planner::GridPlanner;
use toponav_sim::scenario::sample_pairs;
use toponav_sim::world::{StartGoal, World};
use toponav_sim::Env;

/// Keyframes keep camera frames at 1/this of the camera's width and height.
pub const KEYFRAME_IMAGE_SCALE: usize = 2;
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

/// Where the tour's waypoints come from, batch after batch.
struct TourPlan<'a> {
    world: &'a World,
    cfg: &'a TopoNavConfig,
    rng: ChaCha8Rng,
    /// The reachability grid of uniform waypoints (`no-ground-truth` arm);
    /// `None`: the start/goal sampler.
    grid: Option<GridPlanner>,
}

impl<'a> TourPlan<'a> {
    fn new(world: &'a World, cfg: &'a TopoNavConfig, seed: u64) -> Self {
        let ground_truth = cfg.teach.arm.tour_uses_ground_truth();
        let stream = if ground_truth {
            0
        } else {
            INDEPENDENT_SEED_XOR
        };
        Self {
            world,
            cfg,
            rng: ChaCha8Rng::seed_from_u64(seed ^ TEACH_SEED_XOR ^ stream),
            grid: (!ground_truth).then(|| GridPlanner::for_world(world, &cfg.sim)),
        }
    }

    /// The next batch of waypoints in visiting order (after `from`, where
    /// the robot is, when given) and the heading to start the tour with.
    fn batch(&mut self, from: Option<Vec2>) -> Result<(Vec<Vec2>, f64), EvalError> {
        let t = &self.cfg.teach;
        let mut pts: Vec<Vec2> = from.into_iter().collect();
        let theta = match &self.grid {
            Some(g) => {
                pts.extend(uniform_waypoints(
                    self.world,
                    g,
                    self.cfg,
                    &mut self.rng,
                    t.waypoints,
                ));
                self.rng
                    .random_range(-std::f64::consts::PI..std::f64::consts::PI)
            }
            None => {
                let pairs = sample_pairs(
                    self.world,
                    &self.cfg.sim,
                    &mut self.rng,
                    t.waypoints.div_ceil(2),
                )?;
                pts.extend(pairs.iter().flat_map(|p| [p.start.position(), p.goal]));
                pairs.first().map_or(0.0, |p| p.start.theta)
            }
        };
        pts.truncate(t.waypoints + usize::from(from.is_some()));
        Ok((tour_order(pts), theta))
    }
}

/// Records the teach traversal of `world` (seeded by `seed`, the world's
/// seed) with `detector`, the one the method that will use it sees
/// ([`crate::methods::detector_for`]), so that its keyframes' `f_ROI`
/// match what the method observes in its episodes.
pub fn teach_traversal(
    world: &Arc<World>,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    seed: u64,
    detector: DetectorChoice,
    models: &Models,
) -> Result<Experience, EvalError> {
    let t = &cfg.teach;
    let ground_truth = t.arm.tour_uses_ground_truth();
    let mut plan = TourPlan::new(world, cfg, seed);
    let (mut tour, theta0) = plan.batch(None)?;
    if tour.len() < 2 {
        return Ok(Experience::default());
    }
    let mut pose = Pose2::new(tour[0].x, tour[0].y, theta0);
    // Where the teach robot believes it is (map frame): the true pose at
    // every leg's start with ground truth, else its dead reckoning.
    let mut belief = pose;
    let mut env = Env::with_free_mask(world.clone(), cfg.sim.clone(), mask.clone())?;
    env.set_coverage_enabled(false);
    cfg.perception.plug_choice(&mut env, detector, models)?;
    let mut rec = Recorder::default();
    let mut next = 1;
    let mut leg = 0usize;
    // Batches of waypoints until the budget is spent (a batch that ends
    // early is followed by a new one from where the robot is); 1000 legs
    // at most, so a world where no leg makes progress still ends.
    while rec.exp.duration_s < t.duration_s && leg < 1000 {
        if next >= tour.len() {
            tour = plan.batch(Some(pose.position()))?.0;
            next = 1;
            if tour.len() < 2 {
                break;
            }
        }
        let goal = tour[next];
        next += 1;
        leg += 1;
        let leg_seed = seed.wrapping_add(leg as u64);
        let end_belief = drive_leg(&mut env, cfg, &mut rec, (pose, belief), goal, leg_seed)?;
        pose = env.true_pose().unwrap_or(pose);
        belief = if ground_truth { pose } else { end_belief };
    }
    Ok(rec.exp)
}

/// The traversal being recorded, and its last keyframe (map-frame pose).
#[derive(Default)]
struct Recorder {
    exp: Experience,
    last_kf: Option<Pose2>,
}

/// Drives one leg from `start` (true pose, believed pose) to `goal` with
/// the frontier agent, recording keyframes at the believed pose, until the
/// leg ends or the budget is spent; returns the believed pose at its end.
fn drive_leg(
    env: &mut Env,
    cfg: &TopoNavConfig,
    rec: &mut Recorder,
    (start, belief): (Pose2, Pose2),
    goal: Vec2,
    seed: u64,
) -> Result<Pose2, EvalError> {
    let t = &cfg.teach;
    let sg = StartGoal {
        start,
        goal,
        shortest_path_m: start.position().dist(goal),
    };
    let obs = env.reset_with(sg, seed)?.clone();
    let mut agent = FrontierAgent::new(tour_frontier(cfg), cfg.dwa_for_robot()).map_err(|e| {
        EvalError::Method {
            method: "frontier".into(),
            message: e.to_string(),
        }
    })?;
    agent.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: cfg.sim.episode.goal_radius,
        dt: cfg.sim.robot.limits.dt,
        seed,
    });
    let leg_start_s = rec.exp.duration_s;
    let mut cmd = agent.act(&obs);
    loop {
        let obs = env.observation().expect("episode running");
        let map_pose = belief.compose(&obs.odom.pose);
        let due = rec.last_kf.is_none_or(|p| {
            p.position().dist(map_pose.position()) >= t.keyframe_spacing_m
                || normalize_angle(p.theta - map_pose.theta).abs() >= t.keyframe_turn_rad
        });
        if due && map_pose.is_finite() {
            rec.exp.keyframes.push(Keyframe {
                time_s: leg_start_s + obs.time,
                pose: map_pose,
                scan: obs.scan.clone(),
                detections: obs.detections.items.clone(),
                image: obs.image.as_ref().map(keyframe_image),
            });
            rec.last_kf = Some(map_pose);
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
    rec.exp.duration_s = leg_start_s + s.time_s;
    rec.exp.length_m += s.path_length_m;
    Ok(env
        .observation()
        .map_or(belief, |o| belief.compose(&o.odom.pose)))
}

/// A camera frame as a keyframe keeps it: area-averaged to
/// 1/[`KEYFRAME_IMAGE_SCALE`] of its width and height (a 300 s tour keeps a
/// few hundred frames; at full size they would be most of its memory).
pub fn keyframe_image(im: &Image) -> Image {
    let w = (im.width as usize / KEYFRAME_IMAGE_SCALE).max(1);
    let h = (im.height as usize / KEYFRAME_IMAGE_SCALE).max(1);
    Image {
        header: im.header,
        width: w as u32,
        height: h as u32,
        data: downsample_rgb(im.width as usize, im.height as usize, &im.data, w, h),
    }
}

/// The tour driver's settings: the `frontier` method's, with the goal
/// weight held at [`TOUR_W_GOAL`], so that tuning the `frontier` method
/// (`frontier.w_goal`, configs/tuning/) does not change what the
/// experience baselines are given.
pub(super) fn tour_frontier(cfg: &TopoNavConfig) -> toponav_nav::FrontierConfig {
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
    let clearance = cfg.sim.robot.limits.radius + WAYPOINT_CLEARANCE_M;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::teach::TeachConfig;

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
