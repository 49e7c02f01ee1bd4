//! Choosing the frontier to drive to: Yamauchi's "nearest accessible,
//! unvisited frontier" or its goal-directed variant ([`FrontierRule`]),
//! with his lists of visited and inaccessible frontiers as one blacklist.

use super::planner::GridPlanner;
use super::regions::FrontierRegion;
use toponav_core::Vec2;

/// Most blacklisted points kept; the oldest is forgotten past this.
const MAX_BLACKLIST: usize = 4096;

/// Points whose neighbourhood no longer counts as frontier: frontiers
/// visited (still there after the visit, so not resolvable) or abandoned
/// for lack of progress (inaccessible).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Blacklist {
    points: Vec<Vec2>,
    radius_m: f64,
}

impl Blacklist {
    /// An empty list blocking `radius_m` metres around each point.
    pub fn new(radius_m: f64) -> Self {
        Self {
            points: Vec::new(),
            radius_m,
        }
    }

    /// Adds a point (odom frame).
    pub fn add(&mut self, p: Vec2) {
        if self.points.len() >= MAX_BLACKLIST {
            self.points.remove(0);
        }
        self.points.push(p);
    }

    /// Forgets every point.
    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// Whether `p` is within the radius of a listed point.
    pub fn contains(&self, p: Vec2) -> bool {
        let r2 = self.radius_m * self.radius_m;
        self.points.iter().any(|q| (*q - p).norm_sq() <= r2)
    }

    /// The listed points, oldest first.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }
}

/// Which frontier the agent heads for while known free space does not reach
/// the goal (once it does, both rules plan straight to the goal).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum FrontierRule {
    /// The `frontier` method: the frontier minimising `path_cost + w_goal *
    /// |frontier - goal|` (`FrontierConfig::w_goal`).
    #[default]
    GoalDirected,
    /// The `frontier-nearest` method: Yamauchi's (1997) rule, the nearest
    /// frontier by path cost whatever the goal (`w_goal` taken as 0).
    Nearest,
}

impl FrontierRule {
    /// Contract name of the method the rule makes.
    pub const fn method_name(self) -> &'static str {
        match self {
            FrontierRule::GoalDirected => "frontier",
            FrontierRule::Nearest => "frontier-nearest",
        }
    }

    /// Weight of the frontier-to-goal distance in the score under this
    /// rule (dimensionless): the configured `w_goal`, or 0 for
    /// [`FrontierRule::Nearest`].
    pub fn goal_weight(self, w_goal: f64) -> f64 {
        match self {
            FrontierRule::GoalDirected => w_goal,
            FrontierRule::Nearest => 0.0,
        }
    }
}

/// A frontier cell chosen as the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontierChoice {
    /// Cell index (planner snapshot geometry).
    pub cell: usize,
    /// Cell centre, odom frame, metres.
    pub point: Vec2,
    /// `path_cost + w_goal * |point - goal|`, metres.
    pub score: f64,
    /// Index of its region in the slice given to [`choose_frontier`].
    pub region: usize,
}

/// What [`choose_frontier`] weighs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionParams {
    /// Goal, odom frame, metres.
    pub goal: Vec2,
    /// Robot position, odom frame, metres.
    pub robot: Vec2,
    /// Weight of the frontier-to-goal distance (0: nearest frontier).
    pub w_goal: f64,
    /// Frontier cells this close to the robot are skipped, metres (being
    /// there has not resolved them).
    pub min_distance_m: f64,
    /// The current target, if any, and how much better (metres of score)
    /// another frontier must be to replace it.
    pub current: Option<Vec2>,
    /// Frontier cells within this distance of `current` count as the
    /// current target, metres.
    pub current_radius_m: f64,
    /// Hysteresis, metres of score.
    pub hysteresis_m: f64,
}

/// Scores every reachable, non-blacklisted frontier cell of `regions` with
/// the path costs of the planner's last search (a Dijkstra from the robot)
/// and returns the best: `min path_cost + w_goal * |cell - goal|`, the first
/// on ties (region order, then cell order). With `w_goal = 0` this is
/// Yamauchi's nearest accessible frontier. The current target is kept
/// unless the best beats it by more than the hysteresis.
pub fn choose_frontier(
    regions: &[FrontierRegion],
    planner: &GridPlanner,
    blacklist: &Blacklist,
    sel: &SelectionParams,
) -> Option<FrontierChoice> {
    let g = planner.geom();
    let mut best: Option<FrontierChoice> = None;
    let mut current: Option<FrontierChoice> = None;
    for (r, region) in regions.iter().enumerate() {
        for &k in &region.cells {
            let c = planner.cost(k);
            if !c.is_finite() {
                continue;
            }
            let q = g.center(k);
            if q.dist(sel.robot) < sel.min_distance_m || blacklist.contains(q) {
                continue;
            }
            let choice = FrontierChoice {
                cell: k,
                point: q,
                score: c as f64 + sel.w_goal * q.dist(sel.goal),
                region: r,
            };
            if best.is_none_or(|b| choice.score < b.score) {
                best = Some(choice);
            }
            let near_current = sel
                .current
                .is_some_and(|t| t.dist(q) <= sel.current_radius_m);
            if near_current && current.is_none_or(|b| choice.score < b.score) {
                current = Some(choice);
            }
        }
    }
    match (best, current) {
        (Some(b), Some(c)) if b.score >= c.score - sel.hysteresis_m => Some(c),
        (b, _) => b,
    }
}
