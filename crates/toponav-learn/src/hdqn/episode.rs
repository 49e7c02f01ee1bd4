//! The per-episode state of [`HdqnAgent`]: the active option, the open
//! sub-controller decision, everything else that lives for one episode,
//! and [`HdqnAgent::begin_episode`], which starts it.

use super::agent::{mix, HdqnAgent};
use super::candidates::Candidate;
use super::external::PendingRewards;
use super::grid_memory::GridMemory;
use super::task_reward::TaskReward;
use crate::rl::OptionRun;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;
use toponav_core::{EpisodeStart, Observation, Pose2, Twist, Vec2};
use toponav_map::{NodeKind, TopoMap};
use toponav_nav::reward::RewardShaper;
use toponav_nav::toponav::MapBookkeeping;

/// An option (subgoal) in progress.
#[derive(Debug, Clone)]
pub(super) struct ActiveOption {
    /// The SMDP transition being accumulated (training only).
    pub run: Option<OptionRun>,
    /// The subgoal.
    pub target: Candidate,
    /// When it started, seconds.
    pub started_s: f64,
    /// Closest distance to the subgoal so far (stuck test).
    pub best_d: f64,
    /// When `best_d` last improved by `stuck_progress_m`.
    pub best_since_s: f64,
    /// Decisions taken under it.
    pub decisions: u32,
    /// When it is abandoned, seconds after `started_s` (scaled by the
    /// subgoal's distance when chosen).
    pub timeout_s: f64,
    /// Its decisions (training with hindsight only).
    pub trace: Vec<TraceStep>,
}

/// One sub-controller decision of an option, kept for hindsight relabelling.
#[derive(Debug, Clone)]
pub(super) struct TraceStep {
    /// The sub-controller's scan sectors (normalised ranges).
    pub sectors: Vec<f32>,
    /// Robot pose, odom frame.
    pub pose: Pose2,
    /// Measured velocity, robot frame.
    pub twist: Twist,
    /// The primitive taken.
    pub action: usize,
    /// The shield's mask at the decision.
    pub mask: Vec<bool>,
}

/// A sub-controller decision whose transition is still open.
#[derive(Debug, Clone)]
pub(super) struct PendingDecision {
    pub state: Vec<f32>,
    pub action: usize,
    /// Distance to the subgoal's target point when decided, metres.
    pub d_start: f64,
    /// The task reward's potential `Phi` when the decision was taken.
    pub phi_start: f64,
}

/// Everything that lives for one episode.
#[derive(Debug, Clone)]
pub(super) struct Episode {
    pub map: TopoMap,
    pub shaper: RewardShaper,
    pub goal: Vec2,
    pub goal_radius: f64,
    pub dt: f64,
    pub hold_steps: u32,
    pub started: bool,
    pub finished: bool,
    /// Distance driven since the option started, explored area, visits,
    /// detector frames, contact (the heuristic agent's bookkeeping).
    pub book: MapBookkeeping,
    /// Landmarks of the latest detection frame (odom position, feature).
    pub detections: Vec<(Vec2, Vec<f32>)>,
    pub prev_node: Option<u32>,
    pub tried: HashSet<u32>,
    pub pending_selected: Option<Vec<f32>>,
    pub pending_new_subgoals: u32,
    pub option: Option<ActiveOption>,
    /// The active option's subgoal was reached (ends it at the next decision).
    pub option_reached: bool,
    pub last_option_failed: bool,
    /// Options toward the goal that failed this episode.
    pub goal_failures: u32,
    pub pending: Option<PendingDecision>,
    pub since_decision: u32,
    pub command: Twist,
    /// Shaped reward since the last decision.
    pub acc_meta: f64,
    /// New contacts since the last decision.
    pub acc_hits: u32,
    /// The extrinsic term `r_ex` since the last decision (unweighted).
    pub acc_extrinsic: f64,
    pub subgoals: Vec<Vec2>,
    /// The latest usable observation (without its image).
    pub last_obs: Option<Observation>,
    pub options: u32,
    pub options_reached: u32,
    pub decisions: u64,
    pub generated: u32,
    pub landmark_subgoals: u32,
    pub shield_masked: u64,
    /// Rewards for an external policy since its last decision.
    pub ext: PendingRewards,
    /// The task reward's bookkeeping (cap, per-part sums).
    pub task: TaskReward,
    /// Map nodes reached as subgoals this episode (milestones pay once).
    pub reached_nodes: HashSet<u32>,
    /// The occupancy grid and its goal field (`toponav-grid` only).
    pub grid: Option<GridMemory>,
}

impl Episode {
    pub(super) fn new(map: TopoMap, shaper: RewardShaper) -> Self {
        Self {
            map,
            shaper,
            goal: Vec2::default(),
            goal_radius: 0.5,
            dt: 0.1,
            hold_steps: 3,
            started: false,
            finished: false,
            book: MapBookkeeping::default(),
            detections: Vec::new(),
            prev_node: None,
            tried: HashSet::new(),
            pending_selected: None,
            pending_new_subgoals: 0,
            option: None,
            option_reached: false,
            last_option_failed: false,
            goal_failures: 0,
            pending: None,
            since_decision: 0,
            command: Twist::ZERO,
            acc_meta: 0.0,
            acc_hits: 0,
            acc_extrinsic: 0.0,
            subgoals: Vec::new(),
            last_obs: None,
            options: 0,
            options_reached: 0,
            decisions: 0,
            generated: 0,
            landmark_subgoals: 0,
            shield_masked: 0,
            ext: PendingRewards::default(),
            task: TaskReward::default(),
            reached_nodes: HashSet::new(),
            grid: None,
        }
    }

    /// The distance still to go from `p`, metres: through the grid
    /// (`toponav-grid`), else the straight line (the task reward's `Phi`).
    pub(super) fn distance_to_go(&self, p: Vec2) -> f64 {
        match &self.grid {
            Some(g) => g.distance_to_go(p),
            None => p.dist(self.goal),
        }
    }
}

impl HdqnAgent {
    /// Starts the episode state (used by `reset`, and by `act` when no
    /// reset came first).
    pub(super) fn begin_episode(&mut self, start: &EpisodeStart) {
        if let Some(t) = self.trace.as_mut() {
            **t = Default::default();
        }
        let map = match &self.prior {
            Some(m) => m.clone_for_episode(),
            None => TopoMap::new(self.nav.map.clone()).unwrap_or_default(),
        };
        let mut ep = Episode::new(map, RewardShaper::new(self.nav.reward.clone()));
        ep.goal = start.goal;
        ep.goal_radius = if start.goal_radius.is_finite() && start.goal_radius > 0.0 {
            start.goal_radius
        } else {
            0.5
        };
        ep.dt = if start.dt.is_finite() && start.dt > 0.0 {
            start.dt
        } else {
            0.1
        };
        ep.hold_steps = ((self.cfg.decision_period_s / ep.dt).round() as u32).max(1);
        if let Some(d) = self.dwa_driver.as_mut() {
            d.set_control_period(ep.dt);
        }
        let f = vec![0.0; self.nav.map.feature_len];
        ep.prev_node = ep
            .map
            .add_node(NodeKind::Start, Vec2::default(), f.clone(), 0.0, None)
            .ok();
        if start.goal.is_finite() {
            let _ = ep.map.add_node(NodeKind::Goal, start.goal, f, 0.0, None);
        }
        if self.cfg.grid {
            ep.grid = Some(GridMemory::new(start.goal));
        }
        ep.started = true;
        self.ep = ep;
        self.explore_rng = ChaCha8Rng::seed_from_u64(mix(self.seed
            ^ mix(start.seed)
            ^ mix(self.counters.episodes.wrapping_add(0x5EED))));
        self.counters.episodes += 1;
    }
}
