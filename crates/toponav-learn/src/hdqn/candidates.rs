//! One subgoal candidate of the meta-controller ([`Candidate`]): what it
//! is, its Algorithm 1 score, where the robot drives for it and when it is
//! reached. The candidates of a decision, in slot order, come from
//! [`build`] (see [`super::candidate_pool`]).

use super::features::Category;
use toponav_core::Vec2;
use toponav_nav::toponav::{goal_directedness, novelty, SelectionConfig};
use toponav_nav::TopoNavAgentConfig;

pub use super::candidate_pool::{build, CandidateContext};

/// Traversal statistics of the map edge from the last reached node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeInfo {
    /// Traversals tried.
    pub attempts: u32,
    /// Traversals that arrived.
    pub successes: u32,
    /// Whether planning may still use the edge.
    pub traversable: bool,
}

/// One subgoal candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// What it is.
    pub category: Category,
    /// Position, odom frame, metres (a landmark's own position).
    pub anchor: Vec2,
    /// The map node, when it is one (a generated point gets one when chosen).
    pub node: Option<u32>,
    /// A physical object: the robot drives to a point `landmark_standoff`
    /// in front of it.
    pub landmark: bool,
    /// `visits(l)` (0 without the map).
    pub visits: u32,
    /// `N(l) = exp(-lambda visits(l))`.
    pub novelty: f64,
    /// `GD(l)`.
    pub goal_directedness: f64,
    /// Algorithm 1's score.
    pub score: f64,
    /// Frontier node.
    pub frontier: bool,
    /// The node's feature `f` (empty when it has none yet).
    pub feature: Vec<f32>,
    /// The edge from the last reached node (with the map).
    pub edge: Option<EdgeInfo>,
    /// Already a subgoal this episode (with the map).
    pub tried: bool,
    /// The current scan sees it (nothing in between).
    pub line_of_sight: bool,
    /// Visits around it: the reward shaper's count of its state cell plus
    /// the visits of map nodes within `visit_radius` (0 without the map).
    pub area_visits: u32,
    /// Where it came from (for the slot allocation).
    pub source: Source,
}

/// Where a candidate came from: [`super::candidate_pool`] gives each
/// source a slot before filling the rest by score.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The final goal.
    Goal,
    /// Algorithm 2's subgoal toward the goal.
    TowardGoal,
    /// A map node (or, without the map, a current detection).
    Node,
    /// An opening in the scan (the LiDAR's frontier).
    Opening,
    /// A free direction at a fixed angle.
    Escape,
    /// The occupancy grid's path toward the goal (`toponav-grid` only).
    GridPath,
}

impl Candidate {
    /// The final goal as a candidate (`N = 1`, `GD = 1`).
    pub fn goal(goal: Vec2) -> Self {
        Candidate {
            category: Category::Goal,
            anchor: goal,
            node: None,
            landmark: false,
            visits: 0,
            novelty: 1.0,
            goal_directedness: 1.0,
            score: 0.0,
            frontier: false,
            feature: Vec::new(),
            edge: None,
            tried: false,
            line_of_sight: false,
            area_visits: 0,
            source: Source::Goal,
        }
    }

    pub(super) fn point(
        category: Category,
        anchor: Vec2,
        visits: u32,
        p: Vec2,
        goal: Vec2,
        sel: &SelectionConfig,
    ) -> Self {
        let mut c = Candidate {
            category,
            anchor,
            node: None,
            landmark: false,
            visits,
            novelty: 0.0,
            goal_directedness: 0.0,
            score: 0.0,
            frontier: false,
            feature: Vec::new(),
            edge: None,
            tried: false,
            line_of_sight: false,
            area_visits: visits,
            source: Source::Escape,
        };
        c.rescore(p, goal, sel);
        c
    }

    pub(super) fn rescore(&mut self, p: Vec2, goal: Vec2, sel: &SelectionConfig) {
        self.novelty = novelty(self.visits, sel.novelty_decay);
        let gd = if self.category == Category::Goal {
            1.0
        } else {
            goal_directedness(p, self.anchor, goal)
        };
        self.set_goal_directedness(gd, sel);
    }

    /// Sets `GD(l)` (another estimate than the straight line's, as the
    /// grid variant's) and Algorithm 1's score with it.
    pub(super) fn set_goal_directedness(&mut self, gd: f64, sel: &SelectionConfig) {
        self.goal_directedness = gd;
        self.score = sel.w_novelty * self.novelty + sel.w_goal_directedness * gd;
    }

    /// Where the robot drives for this subgoal from `p`: the anchor, or for
    /// a landmark the point `standoff` in front of it on the robot's side.
    pub fn target_point(&self, p: Vec2, standoff: f64) -> Vec2 {
        if !self.landmark {
            return self.anchor;
        }
        let away = p - self.anchor;
        let l = away.norm();
        if l < 1e-6 || !l.is_finite() {
            self.anchor
        } else {
            self.anchor + away * (standoff / l)
        }
    }

    /// Whether a robot at `p` has reached it (the heuristic agent's test:
    /// within `subgoal_radius` of the point, or of the stand-off circle of
    /// a landmark; the goal within `goal_radius`).
    pub fn reached(&self, p: Vec2, nav: &TopoNavAgentConfig, goal_radius: f64) -> bool {
        let d = p.dist(self.anchor);
        match (self.category, self.landmark) {
            (Category::Goal, _) => d <= goal_radius,
            (_, true) => d <= nav.landmark_standoff + nav.subgoal_radius,
            _ => d <= nav.subgoal_radius,
        }
    }
}
