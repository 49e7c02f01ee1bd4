//! The `frontier` and `frontier-nearest` agents: occupancy grid + frontier
//! selection ([`FrontierRule`]) + A* path, followed with the DWA.

use super::config::FrontierConfig;
use super::geom::mappable;
use super::grid::{CellState, GridFeed, OccupancyGrid};
use super::path::PathFollower;
use super::planner::GridPlanner;
use super::regions::FrontierFinder;
use super::selection::{choose_frontier, Blacklist, FrontierRule, SelectionParams};
use super::target::{Target, TargetTracker};
use crate::agent_parts::{
    counters_summary, goal_radius, observation_time, turn_in_place, ROTATE_MAX_V,
};
use crate::dwa::{obstacles_from_observation, DwaConfig, DwaPlanner};
use crate::error::NavError;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Observation, Pose2, Twist, Vec2};

/// Contract method name of the goal-directed agent.
pub const FRONTIER_AGENT_NAME: &str = FrontierRule::GoalDirected.method_name();
/// Contract method name of the nearest-frontier agent.
pub const FRONTIER_NEAREST_AGENT_NAME: &str = FrontierRule::Nearest.method_name();

/// A robot inside the inflation starts its search from the nearest
/// traversable cell within this distance, metres.
const START_SNAP_M: f64 = 1.0;

#[derive(Debug, Clone, Copy, Default)]
struct Counters {
    replans: u64,
    blocked_replans: u64,
    goal_plans: u64,
    frontiers_visited: u64,
    frontiers_blacklisted: u64,
    goal_suspensions: u64,
    fallback_steps: u64,
}

/// Yamauchi's frontier-based exploration, adapted to reaching a known goal
/// in an unknown environment (see the [module docs](super)).
///
/// Deterministic: the same observations give the same commands. Never
/// panics on an observation: malformed scans and patches are ignored, and a
/// non-finite pose or goal stops the robot.
#[derive(Debug)]
pub struct FrontierAgent {
    cfg: FrontierConfig,
    rule: FrontierRule,
    dwa: DwaPlanner,
    grid: OccupancyGrid,
    planner: GridPlanner,
    finder: FrontierFinder,
    path: PathFollower,
    blacklist: Blacklist,
    target: TargetTracker,
    inflation_m: f64,
    goal: Vec2,
    goal_radius: f64,
    dt: f64,
    steps: u64,
    feed: GridFeed,
    last_replan_s: f64,
    goal_suspended_until_s: f64,
    obstacles: Vec<Vec2>,
    n: Counters,
}

impl FrontierAgent {
    /// The `frontier` agent ([`FrontierRule::GoalDirected`]) with the
    /// frontier settings `cfg` driving with a DWA of `dwa` (whose
    /// `robot_radius` plus `cfg.inflation_margin_m` inflates obstacles for
    /// planning).
    pub fn new(cfg: FrontierConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        Self::with_rule(cfg, dwa, FrontierRule::GoalDirected)
    }

    /// [`FrontierAgent::new`] choosing frontiers by `rule`
    /// ([`FrontierRule::Nearest`]: the `frontier-nearest` agent, which
    /// ignores `cfg.w_goal`).
    pub fn with_rule(
        cfg: FrontierConfig,
        dwa: DwaConfig,
        rule: FrontierRule,
    ) -> Result<Self, NavError> {
        cfg.validate()?;
        let inflation_m = dwa.limits.radius + cfg.inflation_margin_m;
        let planner = GridPlanner::new(
            inflation_m,
            cfg.soft_clearance_m.max(inflation_m),
            cfg.obstacle_cost_weight,
        );
        Ok(Self {
            dt: dwa.limits.dt,
            dwa: DwaPlanner::new(dwa)?,
            grid: OccupancyGrid::new(&cfg),
            planner,
            finder: FrontierFinder::new(),
            path: PathFollower::new(),
            blacklist: Blacklist::new(cfg.blacklist_radius_m),
            target: TargetTracker::new(
                cfg.progress_m,
                cfg.progress_timeout_s,
                cfg.blacklist_radius_m,
            ),
            inflation_m,
            goal: Vec2::default(),
            goal_radius: 0.5,
            steps: 0,
            feed: GridFeed::default(),
            last_replan_s: f64::NEG_INFINITY,
            goal_suspended_until_s: f64::NEG_INFINITY,
            obstacles: Vec::new(),
            n: Counters::default(),
            rule,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FrontierConfig {
        &self.cfg
    }

    /// How frontiers are chosen.
    pub fn rule(&self) -> FrontierRule {
        self.rule
    }

    /// The occupancy grid built so far (odom frame).
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The path being followed (odom frame; empty without a target).
    pub fn path(&self) -> &[Vec2] {
        self.path.points()
    }

    /// The current frontier target (odom frame), `None` when driving to the
    /// goal or without a target.
    pub fn frontier_target(&self) -> Option<Vec2> {
        match self.target.get() {
            Some(Target::Frontier(q)) => Some(q),
            _ => None,
        }
    }

    /// Whether the current target is the goal (reachable through known free
    /// space).
    pub fn targets_goal(&self) -> bool {
        self.target.get() == Some(Target::Goal)
    }

    fn drop_target(&mut self) {
        self.target.clear();
        self.path.clear();
    }

    /// Makes `t` the target with `points` as its path.
    fn set_target(&mut self, t: Target, points: Vec<Vec2>, now: f64) {
        self.target.set(t, self.goal, now);
        self.path.set(points);
    }

    /// Plans from `p`: to the goal if known free space reaches it, else to
    /// the best frontier.
    fn replan(&mut self, p: Vec2, now: f64) {
        self.n.replans += 1;
        self.last_replan_s = now;
        self.planner.prepare(&self.grid);
        let Some(robot_cell) = self.planner.geom().index_of(p) else {
            self.drop_target();
            return;
        };
        let start = if self.planner.is_traversable(robot_cell) {
            robot_cell
        } else {
            self.planner
                .nearest_traversable(p, START_SNAP_M)
                .unwrap_or(robot_cell)
        };
        if now >= self.goal_suspended_until_s {
            let snap = (0.8 * self.goal_radius).max(0.5 * self.cfg.resolution_m);
            if let Some(gc) = self.planner.nearest_traversable(self.goal, snap) {
                if self.planner.search(start, Some(gc)) {
                    let mut pts = self.planner.path_to(gc);
                    pts.push(self.goal);
                    self.n.goal_plans += 1;
                    self.set_target(Target::Goal, pts, now);
                    return;
                }
            }
        }
        self.planner.search(start, None);
        let current = self.frontier_target();
        let goal_cell = self.grid.geom().index_of(self.goal);
        let regions = self.finder.find(
            &self.grid,
            self.cfg.min_frontier_cells(),
            self.cfg.max_pocket_cells(),
            goal_cell,
        );
        let sel = SelectionParams {
            goal: self.goal,
            robot: p,
            w_goal: self.rule.goal_weight(self.cfg.w_goal),
            min_distance_m: self.cfg.reach_radius_m,
            current,
            current_radius_m: self.cfg.blacklist_radius_m,
            hysteresis_m: self.cfg.switch_hysteresis_m,
        };
        match choose_frontier(regions, &self.planner, &self.blacklist, &sel) {
            Some(c) => {
                let pts = self.planner.path_to(c.cell);
                self.set_target(Target::Frontier(c.point), pts, now);
            }
            None => self.drop_target(),
        }
    }

    /// Whether a path point ahead (beyond the robot's own neighbourhood)
    /// now has an obstacle within the inflation radius.
    fn path_blocked(&self, p: Vec2) -> bool {
        let near = self.inflation_m + 2.0 * self.cfg.resolution_m;
        self.path
            .ahead(self.cfg.block_check_m)
            .filter(|q| q.dist(p) > near)
            .any(|q| self.planner.blocked_now(&self.grid, q))
    }

    /// Target bookkeeping: visited, or no progress for the timeout.
    /// Returns whether a replan is needed now.
    fn check_target(&mut self, p: Vec2, now: f64) -> bool {
        let Some(t) = self.target.get() else {
            return false;
        };
        if let Target::Frontier(q) = t {
            if p.dist(q) <= self.cfg.reach_radius_m {
                self.blacklist.add(q);
                self.n.frontiers_visited += 1;
                self.drop_target();
                return true;
            }
        }
        if self.target.stalled(self.path.remaining(p), now) {
            match t {
                Target::Goal => {
                    self.goal_suspended_until_s = now + self.cfg.progress_timeout_s;
                    self.n.goal_suspensions += 1;
                }
                Target::Frontier(q) => {
                    self.blacklist.add(q);
                    self.n.frontiers_blacklisted += 1;
                }
            }
            self.drop_target();
            return true;
        }
        false
    }

    /// One DWA cycle towards `w` (odom frame), or a turn in place when `w`
    /// is far behind and the robot is slow enough to stop at once (the
    /// DWA's short rollouts rarely choose half turns; a fast robot is left
    /// to the DWA, which brakes without hitting anything).
    fn drive_to(&mut self, obs: &Observation, pose: Pose2, w: Vec2) -> Twist {
        let target = pose.inverse_transform(w);
        let bearing = target.angle();
        let slow = obs.odom.twist.v.abs() <= ROTATE_MAX_V;
        if bearing.abs() > self.cfg.rotate_in_place_rad && slow {
            return turn_in_place(bearing, self.dwa.config().limits.w_max);
        }
        obstacles_from_observation(obs, &mut self.obstacles);
        self.dwa
            .compute(obs.odom.twist, target, &self.obstacles)
            .twist
    }
}

impl Agent for FrontierAgent {
    fn name(&self) -> &str {
        self.rule.method_name()
    }

    /// Its occupancy grid, the path it follows and its frontier targets
    /// (computed when asked: the agent keeps them anyway).
    fn trace(&self) -> Option<toponav_core::AgentTrace> {
        let g = self.grid.geom();
        let res = g.res();
        let cells = (0..g.len())
            .map(|k| match self.grid.state(k) {
                CellState::Unknown => -1,
                CellState::Free => 0,
                CellState::Occupied => 100,
            })
            .collect();
        let mut frontiers = self.target.subgoals().to_vec();
        if let Some(Target::Frontier(f)) = self.target.get() {
            frontiers.push(f);
        }
        Some(toponav_core::AgentTrace {
            route: self.path.points().to_vec(),
            grid: Some(toponav_core::GridView {
                origin: Vec2::new(g.x0 as f64 * res, g.y0 as f64 * res),
                resolution_m: res,
                width: g.nx,
                height: g.ny,
                cells,
            }),
            frontiers,
            ..Default::default()
        })
    }

    fn reset(&mut self, start: &EpisodeStart) {
        if self.dwa.set_control_period(start.dt).is_ok() {
            self.dt = start.dt;
        }
        self.goal = start.goal;
        self.goal_radius = goal_radius(start.goal_radius);
        self.grid.clear();
        self.planner = GridPlanner::new(
            self.inflation_m,
            self.cfg.soft_clearance_m.max(self.inflation_m),
            self.cfg.obstacle_cost_weight,
        );
        self.path.clear();
        self.blacklist.clear();
        self.target.reset();
        self.steps = 0;
        self.feed = GridFeed::default();
        self.last_replan_s = f64::NEG_INFINITY;
        self.goal_suspended_until_s = f64::NEG_INFINITY;
        self.n = Counters::default();
    }

    /// Maps the scan (and, when it is new, the elevation patch), replans
    /// every `replan_period_s` or when needed, and drives the DWA towards
    /// the look-ahead point of the path; without a plan (nothing known
    /// reaches the goal or a frontier) it drives the DWA straight at the
    /// goal, as the `dwa` method. `Twist::ZERO` inside the goal radius or
    /// when the pose or goal is not finite.
    fn act(&mut self, obs: &Observation) -> Twist {
        let pose = obs.odom.pose;
        if !pose.is_finite() || !obs.goal.is_finite() {
            return Twist::ZERO;
        }
        let p = pose.position();
        self.goal = obs.goal;
        if p.dist(self.goal) <= self.goal_radius {
            return Twist::ZERO;
        }
        let now = observation_time(obs, self.steps, self.dt);
        self.steps += 1;
        if !mappable(p) || !mappable(self.goal) {
            self.n.fallback_steps += 1;
            return self.drive_to(obs, pose, self.goal);
        }
        self.feed.integrate(&mut self.grid, pose, obs);
        self.path.update(p);
        let since = now - self.last_replan_s;
        let mut due = !(since >= 0.0 && since < self.cfg.replan_period_s)
            || self.planner.generation() != Some(self.grid.generation());
        if !due && !self.path.is_empty() && self.path_blocked(p) {
            self.n.blocked_replans += 1;
            due = true;
        }
        due |= self.check_target(p, now);
        if due {
            self.replan(p, now);
            self.path.update(p);
        }
        let planner = &self.planner;
        let w = if self.targets_goal() && self.path.remaining(p) <= self.cfg.lookahead_m {
            // Final approach: the goal itself, even where its cell is in the
            // inflation (the DWA keeps the robot off the obstacle).
            Some(self.goal)
        } else {
            self.path
                .waypoint(p, self.cfg.lookahead_m, |a, b| planner.line_of_sight(a, b))
        };
        match w {
            Some(w) => self.drive_to(obs, pose, w),
            None => {
                self.n.fallback_steps += 1;
                self.drive_to(obs, pose, self.goal)
            }
        }
    }

    fn summary(&self) -> AgentSummary {
        let g = self.grid.geom();
        let c = &self.n;
        let counters = [
            ("replans", c.replans as f64),
            ("blocked_replans", c.blocked_replans as f64),
            ("goal_plans", c.goal_plans as f64),
            ("frontier_targets", self.target.frontier_targets() as f64),
            ("frontiers_visited", c.frontiers_visited as f64),
            ("frontiers_blacklisted", c.frontiers_blacklisted as f64),
            ("goal_suspensions", c.goal_suspensions as f64),
            ("fallback_steps", c.fallback_steps as f64),
            ("grid_cells", g.len() as f64),
            ("known_cells", self.grid.known_cells() as f64),
        ];
        counters_summary(self.target.subgoals(), &counters)
    }
}
