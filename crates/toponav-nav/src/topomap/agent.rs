//! The `topomap` agent: occupancy grid -> convex clusters and portals ->
//! A* over the cluster graph -> portal waypoints followed with the DWA.

use super::clusters::ClusterMap;
use super::config::TopomapConfig;
use super::driver::Driver;
use super::follow::RouteFollower;
use super::route::{Route, RoutePlanner};
use super::space::FreeSpace;
use super::watchdog::Watchdog;
use crate::agent_parts::{counters_summary, goal_radius, observation_time};
use crate::dwa::DwaConfig;
use crate::error::NavError;
use crate::frontier::{mappable, GridFeed, OccupancyGrid};
use std::sync::Arc;
use toponav_core::{
    Agent, AgentSummary, EpisodeStart, Experience, LaserScan, Observation, Pose2, Twist, Vec2,
};

/// Contract method name of this agent.
pub const TOPOMAP_AGENT_NAME: &str = "topomap";

/// A robot (or goal) outside every cluster is snapped to the nearest
/// passable cell within this distance, metres.
const SNAP_M: f64 = 1.0;
/// The grid always covers this much around the goal, metres.
const GOAL_PAD_M: f64 = 1.0;
/// Most points kept in the list of stuck places.
const MAX_POINTS: usize = 10_000;

/// Why a re-plan happened (counted in the summary).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reason {
    NoRoute,
    Changed,
    Blocked,
    Deviated,
    Stuck,
}

#[derive(Debug, Clone, Copy, Default)]
struct Counters {
    segmentations: u64,
    no_route_replans: u64,
    change_replans: u64,
    blocked_replans: u64,
    deviation_replans: u64,
    stuck_replans: u64,
    routes_kept: u64,
    no_route: u64,
    fallback_steps: u64,
}

/// Topomap (Bloechliger et al. 2018) on an occupancy grid built online (see
/// the [module docs](super)).
///
/// Deterministic: the same observations give the same commands. Never
/// panics on an observation: malformed scans and patches are ignored, and a
/// non-finite pose or goal stops the robot.
#[derive(Debug)]
pub struct TopomapAgent {
    cfg: TopomapConfig,
    driver: Driver,
    grid: OccupancyGrid,
    space: FreeSpace,
    clusters: ClusterMap,
    router: RoutePlanner,
    route: Option<Route>,
    follow: RouteFollower,
    stuck_at: Vec<Vec2>,
    watchdog: Watchdog,
    goal: Vec2,
    goal_radius: f64,
    dt: f64,
    steps: u64,
    feed: GridFeed,
    last_check_s: f64,
    changed_cells: usize,
    /// Value of `steps` when the free space was last updated.
    space_step: u64,
    n: Counters,
    /// Scans of a prior traversal (map-frame poses), the prior SLAM map of
    /// the evaluation's `same-prior` arm ([`Agent::set_experience`]).
    prior: Arc<Vec<(Pose2, LaserScan)>>,
    /// The coming episode's initial pose on that map.
    pending_start: Option<Pose2>,
}

impl TopomapAgent {
    /// An agent with the Topomap settings `cfg` driving with a DWA of `dwa`
    /// (whose `robot_radius` plus `cfg.inflation_margin_m` inflates
    /// obstacles for the clusters).
    pub fn new(cfg: TopomapConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        cfg.validate()?;
        let inflation_m = dwa.limits.radius + cfg.inflation_margin_m;
        Ok(Self {
            dt: dwa.limits.dt,
            driver: Driver::new(dwa, cfg.rotate_in_place_rad)?,
            grid: OccupancyGrid::new(&cfg.grid_config()),
            space: FreeSpace::new(
                inflation_m,
                cfg.comfort_clearance_m,
                cfg.plan_through_unknown,
            ),
            clusters: ClusterMap::new(),
            router: RoutePlanner::new(),
            route: None,
            follow: RouteFollower::new(),
            stuck_at: Vec::new(),
            watchdog: Watchdog::new(cfg.progress_m, cfg.progress_timeout_s, cfg.stuck_box_m),
            goal: Vec2::default(),
            goal_radius: 0.5,
            steps: 0,
            feed: GridFeed::default(),
            last_check_s: f64::NEG_INFINITY,
            changed_cells: 0,
            space_step: u64::MAX,
            n: Counters::default(),
            prior: Arc::new(Vec::new()),
            pending_start: None,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TopomapConfig {
        &self.cfg
    }

    /// The occupancy grid built so far (odom frame).
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The clusters and portals of the latest segmentation.
    pub fn cluster_map(&self) -> &ClusterMap {
        &self.clusters
    }

    /// The route being followed, if any.
    pub fn route(&self) -> Option<&Route> {
        self.route.as_ref()
    }

    /// The dense path being followed (odom frame; empty without a route).
    pub fn path(&self) -> &[Vec2] {
        self.follow.path().points()
    }

    /// Segments the free space and plans from `p`; adopts the new route
    /// unless the reason is a changed grid, the current route is still
    /// clear and the new one is not shorter by `switch_hysteresis_m`.
    fn replan(&mut self, p: Vec2, now: f64, why: Reason) {
        let c = &mut self.n;
        match why {
            Reason::NoRoute => c.no_route_replans += 1,
            Reason::Changed => c.change_replans += 1,
            Reason::Blocked => c.blocked_replans += 1,
            Reason::Deviated => c.deviation_replans += 1,
            Reason::Stuck => c.stuck_replans += 1,
        }
        self.last_check_s = now;
        if self.space_step != self.steps {
            self.space.update(&self.grid);
        }
        self.changed_cells = 0;
        self.clusters.build(
            &self.space,
            self.cfg.max_cluster_side_cells(),
            self.cfg.comfort_clearance_m,
        );
        self.n.segmentations += 1;
        let new = self.plan(p);
        if why == Reason::Changed {
            if let (Some(r), Some(_)) = (&new, &self.route) {
                let clear = !self.path_blocked(p, f64::INFINITY);
                let old_m = self.follow.path().remaining(p);
                if clear && r.length_m() >= old_m - self.cfg.switch_hysteresis_m {
                    self.n.routes_kept += 1;
                    return;
                }
            }
        }
        self.set_route(new, p, now);
    }

    /// A* from the cluster of `p` to the goal's.
    fn plan(&mut self, p: Vec2) -> Option<Route> {
        let g = self.space.geom();
        let snap = |q: Vec2| -> Option<(Vec2, u32)> {
            let k = g.index_of(q)?;
            if let Some(c) = self.clusters.cluster_of_cell(k) {
                return Some((q, c));
            }
            let k = self.space.nearest_passable(q, SNAP_M)?;
            Some((g.center(k), self.clusters.cluster_of_cell(k)?))
        };
        let (start, sc) = snap(p)?;
        let (goal, gc) = snap(self.goal)?;
        let (stuck, radius) = (&self.stuck_at, self.cfg.stuck_radius_m);
        let penalty_m = self.cfg.stuck_portal_penalty_m;
        self.router
            .plan(&self.clusters, start, sc, goal, gc, |portal| {
                if stuck.iter().any(|&s| portal.dist(s) <= radius) {
                    penalty_m
                } else {
                    0.0
                }
            })
    }

    /// Follows `route` (densified at the grid resolution) from `p`.
    fn set_route(&mut self, route: Option<Route>, p: Vec2, now: f64) {
        self.follow.clear();
        let Some(r) = route else {
            self.n.no_route += 1;
            self.route = None;
            return;
        };
        self.follow.set(&r, p, self.goal, self.cfg.resolution_m);
        let remaining = self.follow.path().remaining(p);
        self.watchdog
            .new_route(remaining, now, self.route.is_none());
        self.route = Some(r);
    }

    /// Whether a route point within `ahead_m` (beyond the robot's own
    /// neighbourhood and the goal's) now has an obstacle within the
    /// inflation radius.
    fn path_blocked(&self, p: Vec2, ahead_m: f64) -> bool {
        let near = self.space.geom().res() * 2.0 + self.cfg.inflation_margin_m;
        let near = near + self.driver.config().limits.radius;
        let (goal, gr) = (self.goal, self.goal_radius.max(SNAP_M));
        self.follow
            .path()
            .ahead(ahead_m)
            .filter(|q| q.dist(p) > near && q.dist(goal) > gr)
            .any(|q| self.space.blocked_now(&self.grid, q))
    }

    /// What to re-plan for at this step, if anything.
    fn replan_reason(&mut self, p: Vec2, now: f64) -> Option<Reason> {
        let since = now - self.last_check_s;
        let check_due = !(since >= 0.0 && since < self.cfg.check_period_s);
        if self.route.is_none() {
            return check_due.then_some(Reason::NoRoute);
        }
        if self.path_blocked(p, self.cfg.block_check_m) {
            return Some(Reason::Blocked);
        }
        if self
            .follow
            .deviation(p)
            .is_some_and(|d| d > self.cfg.max_deviation_m)
        {
            return Some(Reason::Deviated);
        }
        if self
            .watchdog
            .stalled(self.follow.path().remaining(p), p, now)
        {
            // Penalise the next portal ahead (or the place itself).
            let q = self.follow.next_portal().unwrap_or(p);
            if self.stuck_at.len() >= MAX_POINTS {
                self.stuck_at.remove(0);
            }
            self.stuck_at.push(q);
            self.watchdog.restart(now);
            return Some(Reason::Stuck);
        }
        if check_due {
            self.last_check_s = now;
            self.space_step = self.steps;
            match self.space.update(&self.grid) {
                Some(c) => self.changed_cells += c,
                None => return Some(Reason::Changed),
            }
            if self.changed_cells >= self.cfg.replan_changed_cells {
                return Some(Reason::Changed);
            }
        }
        None
    }
}

impl Agent for TopomapAgent {
    fn name(&self) -> &str {
        TOPOMAP_AGENT_NAME
    }

    /// Topomap's original works on a prior SLAM map: given a traversal, the
    /// agent integrates its scans into the episode's grid at reset, placed
    /// by the initial pose ([`Agent::set_initial_pose`]; without one the
    /// episode starts with an empty grid, as in the default arm).
    fn accepts_experience(&self) -> bool {
        true
    }

    fn set_experience(&mut self, experience: &Experience) -> Result<(), toponav_core::AgentError> {
        self.prior = Arc::new(
            experience
                .keyframes
                .iter()
                .filter(|k| k.pose.is_finite())
                .map(|k| (k.pose, k.scan.clone()))
                .collect(),
        );
        Ok(())
    }

    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        self.pending_start = pose_in_map.is_finite().then_some(pose_in_map);
    }

    /// Forgets everything of the previous episode (a fresh agent with the
    /// same settings) but the prior traversal, which it maps first when the
    /// episode's initial pose on it was given.
    fn reset(&mut self, start: &EpisodeStart) {
        let prior = self.prior.clone();
        let start_in_map = self.pending_start.take();
        if let Ok(fresh) = Self::new(self.cfg.clone(), self.driver.config().clone()) {
            *self = fresh;
        }
        if let Some(s) = start_in_map {
            let to_odom = s.inverse();
            for (pose, scan) in prior.iter() {
                self.grid.integrate_scan(to_odom.compose(pose), scan);
            }
        }
        self.prior = prior;
        if self.driver.set_control_period(start.dt).is_ok() {
            self.dt = start.dt;
        }
        self.goal = start.goal;
        self.goal_radius = goal_radius(start.goal_radius);
    }

    /// Maps the scan (and a new elevation patch), re-plans when needed (no
    /// route, grid changed, route blocked, robot off the route or stuck) and
    /// drives the DWA towards the look-ahead point of the route; without a
    /// route it drives the DWA straight at the goal, as the `dwa` method.
    /// `Twist::ZERO` within `goal_stop_fraction` of the goal radius (by
    /// odometry) or when the pose or goal is not finite.
    fn act(&mut self, obs: &Observation) -> Twist {
        let pose = obs.odom.pose;
        if !pose.is_finite() || !obs.goal.is_finite() {
            return Twist::ZERO;
        }
        let p = pose.position();
        self.goal = obs.goal;
        if p.dist(self.goal) <= self.cfg.goal_stop_fraction * self.goal_radius {
            return Twist::ZERO;
        }
        let now = observation_time(obs, self.steps, self.dt);
        self.steps += 1;
        if !mappable(p) || !mappable(self.goal) {
            self.n.fallback_steps += 1;
            return self.driver.drive_to(obs, pose, self.goal);
        }
        self.feed.integrate(&mut self.grid, pose, obs);
        let pad = Vec2::new(GOAL_PAD_M, GOAL_PAD_M);
        self.grid.reserve(self.goal - pad, self.goal + pad);
        self.follow.update(p);
        if let Some(why) = self.replan_reason(p, now) {
            self.replan(p, now, why);
        }
        let space = &self.space;
        let w = if self.route.is_some() && self.follow.path().remaining(p) <= self.cfg.lookahead_m {
            // Final approach: the goal itself, even inside the inflation.
            Some(self.goal)
        } else {
            self.follow
                .path()
                .waypoint(p, self.cfg.lookahead_m, |a, b| space.line_of_sight(a, b))
        };
        match w {
            Some(w) => self.driver.drive_to(obs, pose, w),
            None => {
                self.n.fallback_steps += 1;
                self.driver.drive_to(obs, pose, self.goal)
            }
        }
    }

    /// Counters: the cluster graph (`clusters`, `portals`), the current
    /// route (`route_portals`, `route_length_m`), re-plans by reason, and
    /// the grid. Subgoals: the portal waypoints the robot passed, in order.
    fn summary(&self) -> AgentSummary {
        let c = &self.n;
        let (rp, rl) = self
            .route
            .as_ref()
            .map_or((0.0, 0.0), |r| (r.portals.len() as f64, r.length_m()));
        let counters = [
            ("clusters", self.clusters.clusters().len() as f64),
            ("portals", self.clusters.portals().len() as f64),
            ("route_portals", rp),
            ("route_length_m", rl),
            ("portals_passed", self.follow.passed().len() as f64),
            ("segmentations", c.segmentations as f64),
            ("no_route_replans", c.no_route_replans as f64),
            ("change_replans", c.change_replans as f64),
            ("blocked_replans", c.blocked_replans as f64),
            ("deviation_replans", c.deviation_replans as f64),
            ("stuck_replans", c.stuck_replans as f64),
            ("routes_kept", c.routes_kept as f64),
            ("no_route", c.no_route as f64),
            ("fallback_steps", c.fallback_steps as f64),
            ("grid_cells", self.grid.geom().len() as f64),
            ("known_cells", self.grid.known_cells() as f64),
        ];
        counters_summary(self.follow.passed(), &counters)
    }
}
