//! The TopoNav agent without learning (`toponav-heuristic`): Algorithm 2
//! (map generation and navigation) with Algorithm 1 as its meta-policy and
//! the DWA as its local controller.
//!
//! Per control step, as in Algorithm 2:
//! 1. `L <- DetectLandmarks(s_t)` (a new detector frame);
//! 2. if `|L| > 0`: every detection updates the map through `IsNewNode`
//!    (new node or merge), `l_best <- Algorithm 1(L, s_t, G_g)`, and if
//!    `l_best` is a new node it becomes the subgoal `g_t`;
//! 3. else if `dist(s_t, g_t) > d_thresh`: generate a subgoal toward the
//!    current target at the maximum detection range (pulled back to the free
//!    space the LiDAR sees), add it to the map, make it `g_t`;
//! 4. drive toward `g_t` with the DWA; when `g_t` is reached, `g_t <- G_g`.
//!
//! Three readings are ours and documented: a new `l_best` becomes the
//! subgoal only when it lies toward the goal (`min_goal_directedness`), since
//! read literally the algorithm tours every new landmark in sight; step 3 generates only while the
//! target is the final goal (with a subgoal active, "a subgoal along the
//! trajectory at the detection range" is the subgoal itself); and a subgoal
//! that makes no progress for `stuck_timeout_s` is abandoned (its edge
//! records a failure) and Algorithm 1 picks an escape subgoal among the
//! map's frontier nodes and free directions, scored by novelty (visits) and
//! goal-directedness: the map's memory is what gets the robot out of dead ends.

mod escape;

use super::bookkeeping::{Exploration, MapBookkeeping};
use super::config::TopoNavAgentConfig;
use super::scan_space::scan_descriptor;
use super::selection::{select_landmark, Candidate};
use crate::agent_parts::turn_in_place;
use crate::dwa::{obstacles_from_observation, DwaConfig, DwaPlanner};
use crate::error::NavError;
use crate::reward::{RewardShaper, StepEvents};
use std::collections::HashSet;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Observation, Twist, Vec2};
use toponav_map::{NodeKind, TopoMap};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    Goal,
    Node(u32),
}

/// The heuristic TopoNav agent.
pub struct TopoNavAgent {
    name: String,
    cfg: TopoNavAgentConfig,
    planner: DwaPlanner,
    robot_radius: f64,
    map: TopoMap,
    prior: Option<TopoMap>,
    shaper: RewardShaper,
    goal: Vec2,
    goal_radius: f64,
    start_node: Option<u32>,
    target: Target,
    prev_node: Option<u32>,
    stuck_since_s: f64,
    stuck_best_m: f64,
    /// Distance driven, explored area, visits, detector frames, contact.
    book: MapBookkeeping,
    /// Nodes that were subgoals this episode (escape candidates exclude them).
    abandoned: HashSet<u32>,
    obstacles: Vec<Vec2>,
    subgoals: Vec<Vec2>,
    stuck_recoveries: u32,
    generated: u32,
    landmark_subgoals: u32,
    /// Print a trace line per simulated second (`TOPONAV_DEBUG` set when built).
    debug: bool,
}

impl TopoNavAgent {
    /// A TopoNav agent reporting under `name` (for example `"toponav-heuristic"`).
    pub fn new(name: &str, cfg: TopoNavAgentConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        cfg.validate().map_err(|m| NavError::InvalidConfig {
            field: "toponav",
            message: m,
        })?;
        let robot_radius = dwa.limits.radius;
        let map = TopoMap::new(cfg.map.clone()).map_err(|e| NavError::InvalidConfig {
            field: "toponav.map",
            message: e.to_string(),
        })?;
        Ok(Self {
            name: name.to_string(),
            shaper: RewardShaper::new(cfg.reward.clone()),
            planner: DwaPlanner::new(dwa)?,
            robot_radius,
            map,
            prior: None,
            cfg,
            goal: Vec2::default(),
            goal_radius: 0.5,
            start_node: None,
            target: Target::Goal,
            prev_node: None,
            stuck_since_s: 0.0,
            stuck_best_m: f64::INFINITY,
            book: MapBookkeeping::default(),
            abandoned: HashSet::new(),
            obstacles: Vec::new(),
            subgoals: Vec::new(),
            stuck_recoveries: 0,
            generated: 0,
            landmark_subgoals: 0,
            debug: std::env::var_os("TOPONAV_DEBUG").is_some(),
        })
    }

    /// The topological map built so far (odom frame).
    pub fn map(&self) -> &TopoMap {
        &self.map
    }

    fn target_point(&self, p: Vec2) -> Vec2 {
        match self.target {
            Target::Goal => self.goal,
            Target::Node(id) => match self.map.node(id) {
                Some(n) if n.kind == NodeKind::Landmark => {
                    let away = p - n.position;
                    let l = away.norm();
                    if l < 1e-6 {
                        n.position
                    } else {
                        n.position + away * (self.cfg.landmark_standoff / l)
                    }
                }
                Some(n) => n.position,
                None => self.goal,
            },
        }
    }

    fn target_reached(&self, p: Vec2) -> bool {
        match self.target {
            Target::Goal => false,
            Target::Node(id) => match self.map.node(id) {
                Some(n) if n.kind == NodeKind::Landmark => {
                    p.dist(n.position) <= self.cfg.landmark_standoff + self.cfg.subgoal_radius
                }
                Some(n) => p.dist(n.position) <= self.cfg.subgoal_radius,
                None => true,
            },
        }
    }

    fn set_target(&mut self, t: Target, time_s: f64, p: Vec2) {
        if let Target::Node(id) = t {
            // Escapes never return to a subgoal already tried this episode.
            self.abandoned.insert(id);
        }
        self.target = t;
        self.stuck_since_s = time_s;
        self.stuck_best_m = f64::INFINITY;
        self.book.restart_leg();
        let tp = self.target_point(p);
        self.subgoals.push(tp);
    }
}

impl Agent for TopoNavAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, start: &EpisodeStart) {
        let _ = self.planner.set_control_period(start.dt);
        self.map = match &self.prior {
            Some(m) => m.clone_for_episode(),
            None => TopoMap::new(self.cfg.map.clone()).unwrap_or_default(),
        };
        self.shaper.reset();
        self.goal = start.goal;
        self.goal_radius = start.goal_radius;
        let f = vec![0.0; self.cfg.map.feature_len];
        self.start_node = self
            .map
            .add_node(NodeKind::Start, Vec2::default(), f.clone(), 0.0, None)
            .ok();
        let _ = self.map.add_node(NodeKind::Goal, start.goal, f, 0.0, None);
        self.prev_node = self.start_node;
        self.target = Target::Goal;
        self.stuck_since_s = 0.0;
        self.stuck_best_m = f64::INFINITY;
        self.book.reset();
        self.abandoned.clear();
        self.subgoals.clear();
        self.stuck_recoveries = 0;
        self.generated = 0;
        self.landmark_subgoals = 0;
    }

    fn act(&mut self, obs: &Observation) -> Twist {
        let pose = obs.odom.pose;
        if !pose.is_finite() || !obs.goal.is_finite() {
            return Twist::ZERO;
        }
        let t = obs.time;
        let p = pose.position();
        // Distance, U(s) before marking, frontiers reached, explored area,
        // visits (entering a node's visit radius counts one).
        let Exploration {
            uncertainty,
            frontiers_reached,
            explored_gain_m2: gain,
        } = self.book.step(
            &mut self.map,
            pose,
            self.cfg.sensing_radius,
            self.cfg.visit_radius,
        );

        let mut new_subgoals = 0u32;
        let mut selected: Option<Vec<f32>> = None;
        // Algorithm 2, lines 5-13.
        if self.book.new_detection_frame(obs) {
            let dets: Vec<_> = obs
                .detections
                .items
                .iter()
                .filter(|d| MapBookkeeping::usable(d, self.cfg.min_detection_score))
                .collect();
            if !dets.is_empty() {
                let mut cands = Vec::with_capacity(dets.len());
                let mut ids = Vec::with_capacity(dets.len());
                for d in &dets {
                    let pos = toponav_map::landmark_position(pose, d.bearing, d.range);
                    let Ok(o) = self.map.observe_landmark(pos, &d.feature, t, None) else {
                        continue;
                    };
                    if o.is_new() {
                        new_subgoals += 1;
                    }
                    if let Some(n) = self.map.node(o.id()) {
                        cands.push(Candidate {
                            position: n.position,
                            visits: n.visits,
                        });
                        ids.push((o.id(), o.is_new()));
                    }
                }
                if let Some((i, _)) = select_landmark(&cands, p, self.goal, &self.cfg.selection) {
                    let (id, is_new) = ids[i];
                    let lp = cands[i].position;
                    let ahead = super::selection::goal_directedness(p, lp, self.goal)
                        >= self.cfg.min_goal_directedness
                        && lp.dist(self.goal) < p.dist(self.goal);
                    if is_new && ahead {
                        selected = self.map.node(id).map(|n| n.feature.clone());
                        self.landmark_subgoals += 1;
                        self.set_target(Target::Node(id), t, p);
                    }
                }
            } else if self.target == Target::Goal && p.dist(self.goal) > self.cfg.d_thresh {
                let dir = (self.goal - p).angle();
                if let Some(q) = self.free_point(
                    obs,
                    pose,
                    dir,
                    self.cfg.detection_range.min(p.dist(self.goal)),
                ) {
                    let f = scan_descriptor(&obs.scan, self.cfg.map.feature_len);
                    if let Ok(id) = self.map.add_node(NodeKind::Subgoal, q, f.clone(), t, None) {
                        new_subgoals += 1;
                        self.generated += 1;
                        selected = Some(f);
                        self.set_target(Target::Node(id), t, p);
                    }
                }
            }
        }
        // Subgoal reached: back to the goal (Algorithm 2, lines 16-18).
        let mut milestone = false;
        if self.target_reached(p) {
            if let Target::Node(id) = self.target {
                let _ = self.map.record_visit(id);
                if let Some(prev) = self.prev_node.filter(|&q| q != id) {
                    let _ = self
                        .map
                        .record_traversal(prev, id, true, self.book.driven_m());
                }
                self.prev_node = Some(id);
                milestone = true;
            }
            self.set_target(Target::Goal, t, p);
        }
        // Stuck: abandon the target and escape by Algorithm 1.
        let d_target = p.dist(self.target_point(p));
        if d_target < self.stuck_best_m - self.cfg.stuck_progress_m {
            self.stuck_best_m = d_target;
            self.stuck_since_s = t;
        } else if t - self.stuck_since_s > self.cfg.stuck_timeout_s {
            if let Target::Node(id) = self.target {
                // An abandoned subgoal counts as visited: its novelty drops,
                // so Algorithm 1 does not pick the same spot again.
                let _ = self.map.record_visit(id);
                if let Some(prev) = self.prev_node.filter(|&q| q != id) {
                    let _ = self
                        .map
                        .record_traversal(prev, id, false, self.book.driven_m());
                }
            }
            self.stuck_recoveries += 1;
            match self.escape(obs, pose, t) {
                Some(id) => {
                    selected = self.map.node(id).map(|n| n.feature.clone());
                    self.set_target(Target::Node(id), t, p);
                }
                None => self.set_target(Target::Goal, t, p),
            }
        }
        // Reward bookkeeping (what the agent itself can know).
        let new_hit = self.book.new_contact(obs, self.robot_radius);
        let reached_goal = p.dist(self.goal) <= self.goal_radius;
        self.shaper.step(&StepEvents {
            time_s: t,
            pose,
            reached_goal,
            reached_milestone: milestone,
            new_subgoals,
            frontier_nodes_reached: frontiers_reached,
            total_nodes: self.map.len(),
            explored_area_gain_m2: gain,
            total_area_m2: self.cfg.area_total_m2,
            uncertainty,
            selected_subgoal: selected.as_deref(),
            hit_obstacle: new_hit,
        });
        if reached_goal {
            return Twist::ZERO;
        }
        // Drive (Algorithm 2, line 15) with the DWA.
        let target = pose.inverse_transform(self.target_point(p));
        // Rotation shim (as Nav2's RotationShimController): a disk robot can
        // always turn in place, so a target well behind is faced first; the
        // DWA's short rollouts rarely choose a half turn by themselves.
        let bearing = target.angle();
        if bearing.abs() > self.cfg.rotate_in_place_rad {
            return turn_in_place(bearing, self.planner.config().limits.w_max);
        }
        obstacles_from_observation(obs, &mut self.obstacles);
        let d = self
            .planner
            .compute(obs.odom.twist, target, &self.obstacles);
        if self.debug && (t * 10.0).round() as i64 % 10 == 0 {
            eprintln!("t {t:.1} pose ({:.2},{:.2},{:.2}) target {:?} robot-frame ({:.2},{:.2}) -> {:?} valid {}/{} rec {}", p.x, p.y, pose.theta, self.target, target.x, target.y, d.twist, d.n_valid, d.n_samples, d.recovery);
        }
        d.twist
    }

    fn accepts_prior_map(&self) -> bool {
        true
    }

    fn set_prior_map(&mut self, topomap_json: &str) -> Result<(), toponav_core::AgentError> {
        let m = TopoMap::from_json(topomap_json, "prior map").map_err(|e| {
            toponav_core::AgentError::BadPriorMap {
                message: e.to_string(),
            }
        })?;
        if m.config().feature_len != self.cfg.map.feature_len {
            return Err(toponav_core::AgentError::PriorMapFeatureLen {
                found: m.config().feature_len,
                expected: self.cfg.map.feature_len,
            });
        }
        self.prior = Some(m);
        Ok(())
    }

    fn summary(&self) -> AgentSummary {
        let s = self.shaper.sums();
        AgentSummary {
            reward_terms: s.named(),
            topomap_json: Some(self.map.to_json()),
            nodes: self
                .map
                .nodes()
                .map(|n| (n.position, n.kind.as_str().to_string()))
                .collect(),
            edges: self
                .map
                .edges()
                .filter_map(|e| Some((self.map.node(e.a)?.position, self.map.node(e.b)?.position)))
                .collect(),
            subgoals: self.subgoals.clone(),
            counters: vec![
                ("map_nodes".into(), self.map.len() as f64),
                ("stuck_recoveries".into(), self.stuck_recoveries as f64),
                ("generated_subgoals".into(), self.generated as f64),
                ("landmark_subgoals".into(), self.landmark_subgoals as f64),
            ],
        }
    }
}
