//! Following a route of places: the waypoint controller the experience
//! baselines share. It drives (with the `topomap` baseline's [`Driver`]:
//! DWA, turn in place for waypoints behind) to the next place of the route,
//! then the next, and finally straight to the goal; it reports when a place
//! is reached and when an edge is given up.

use super::config::ExperienceConfig;
use super::global_localiser::GlobalLocaliser;
use super::graph::PlaceGraph;
use crate::dwa::DwaConfig;
use crate::error::NavError;
use crate::topomap::{Driver, Watchdog};
use toponav_core::{EpisodeStart, Experience, Observation, Pose2, Twist, Vec2};

/// The controller aims at the farthest of this many next places that is
/// within [`LOOKAHEAD_M`].
const LOOKAHEAD_PLACES: usize = 4;
/// Look-ahead radius, metres; a place within it that the robot has passed
/// (it is closer to the place after) counts as reached.
const LOOKAHEAD_M: f64 = 2.0;

/// Something the method may learn from (edges are `from - to`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RouteEvent {
    /// Place `to` was reached, `elapsed_s` seconds after leaving `from`
    /// (`None`: the first place of the episode).
    Reached {
        /// Place left.
        from: Option<usize>,
        /// Place reached.
        to: usize,
        /// Driving time, seconds.
        elapsed_s: f64,
    },
    /// The edge towards `to` made no progress for the timeout.
    Failed {
        /// Place left (`None`: the first place of the episode).
        from: Option<usize>,
        /// Place not reached.
        to: usize,
    },
}

/// Route state of one episode.
#[derive(Debug)]
pub struct RouteFollower {
    cfg: ExperienceConfig,
    driver: Driver,
    watchdog: Watchdog,
    start_in_map: Pose2,
    /// The initial pose given for the coming episode (taken at reset).
    pending_start: Option<Pose2>,
    /// Whether `start_in_map` holds for this episode; `false` until the
    /// global localiser has placed the robot when no pose was given.
    start_known: bool,
    /// The prior traversal, kept for global localisation (built on first
    /// use: most episodes are given their initial pose).
    prior: Option<Experience>,
    localiser: Option<GlobalLocaliser>,
    global_start: bool,
    goal_map: Vec2,
    goal_odom: Vec2,
    goal_radius: f64,
    /// Places still to visit, the next first.
    route: Vec<usize>,
    /// The robot's position at the last step, map frame, metres.
    here_map: Vec2,
    last_place: Option<usize>,
    left_at_s: f64,
    /// Subgoals chosen, odom frame (for the summary).
    pub subgoals: Vec<Vec2>,
    dt: f64,
    steps: u64,
    last_decision_s: f64,
}

impl RouteFollower {
    /// A follower driving with a DWA of `dwa`.
    pub fn new(cfg: &ExperienceConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        Ok(Self {
            driver: Driver::new(dwa.clone(), cfg.rotate_in_place_rad)?,
            watchdog: Watchdog::new(cfg.progress_m, cfg.progress_timeout_s, cfg.stuck_box_m),
            start_in_map: Pose2::default(),
            pending_start: None,
            start_known: true,
            prior: None,
            localiser: None,
            global_start: false,
            goal_map: Vec2::default(),
            goal_odom: Vec2::default(),
            goal_radius: 0.5,
            route: Vec::new(),
            here_map: Vec2::default(),
            last_place: None,
            left_at_s: 0.0,
            subgoals: Vec::new(),
            dt: dwa.limits.dt,
            steps: 0,
            last_decision_s: f64::NEG_INFINITY,
            cfg: cfg.clone(),
        })
    }

    /// Where the coming episode starts in the map frame (for the next
    /// [`RouteFollower::reset`] only).
    pub fn set_initial_pose(&mut self, pose: Pose2) {
        if pose.is_finite() {
            self.pending_start = Some(pose);
        }
    }

    /// Keeps the prior traversal for global localisation: an episode
    /// started without [`RouteFollower::set_initial_pose`] localises on it
    /// at its first step ([`GlobalLocaliser`]) instead of keeping the last
    /// episode's initial pose.
    pub fn set_prior(&mut self, experience: &Experience) {
        self.prior = (!experience.is_empty()).then(|| experience.clone());
        self.localiser = None;
    }

    /// The opening of every experience baseline's `set_experience`
    /// (`method` names it in the error): a traversal without keyframes is
    /// refused, else it becomes the follower's prior ([`Self::set_prior`]).
    pub fn take_experience(
        &mut self,
        method: &str,
        experience: &Experience,
    ) -> Result<(), toponav_core::AgentError> {
        if experience.is_empty() {
            return Err(toponav_core::AgentError::EmptyExperience {
                method: method.to_string(),
            });
        }
        self.set_prior(experience);
        Ok(())
    }

    /// Whether this episode's initial pose came from global localisation
    /// (no pose was given).
    pub fn localised_globally(&self) -> bool {
        self.global_start
    }

    /// Starts an episode.
    pub fn reset(&mut self, start: &EpisodeStart) -> Result<(), NavError> {
        self.driver.set_control_period(start.dt)?;
        self.dt = start.dt;
        self.steps = 0;
        self.last_decision_s = f64::NEG_INFINITY;
        self.goal_odom = start.goal;
        // The given initial pose; without one, global localisation at the
        // first step when there is a traversal to localise on (else the
        // last episode's pose stays).
        self.global_start = false;
        match self.pending_start.take() {
            Some(p) => {
                self.start_in_map = p;
                self.start_known = true;
            }
            None => self.start_known = self.prior.is_none(),
        }
        self.goal_map = self.start_in_map.transform(start.goal);
        self.goal_radius = crate::agent_parts::goal_radius(start.goal_radius);
        self.route.clear();
        self.here_map = self.start_in_map.position();
        self.last_place = None;
        self.left_at_s = 0.0;
        self.subgoals.clear();
        self.watchdog = Watchdog::new(
            self.cfg.progress_m,
            self.cfg.progress_timeout_s,
            self.cfg.stuck_box_m,
        );
        Ok(())
    }

    /// Starts a control step: `None` for an observation that cannot be
    /// acted on (a non-finite pose or goal: the agent stops); else the time
    /// (seconds) and whether localisation and re-planning are due (every
    /// `decision_period_s`).
    pub fn begin_step(&mut self, obs: &Observation) -> Option<(f64, bool)> {
        if !(obs.odom.pose.is_finite() && obs.goal.is_finite()) {
            return None;
        }
        if !self.start_known {
            self.locate_start(obs);
        }
        let now = crate::agent_parts::observation_time(obs, self.steps, self.dt);
        self.steps += 1;
        self.here_map = self.map_pose(obs).position();
        let due = now - self.last_decision_s >= self.cfg.decision_period_s;
        if due {
            self.last_decision_s = now;
        }
        Some((now, due))
    }

    /// Places the episode's start on the map from what the robot sees
    /// ([`GlobalLocaliser`]): the located pose composed with the inverse
    /// odometry pose, and the goal with it.
    fn locate_start(&mut self, obs: &Observation) {
        self.start_known = true;
        let Some(prior) = &self.prior else {
            return;
        };
        let loc = self
            .localiser
            .get_or_insert_with(|| GlobalLocaliser::new(prior));
        if let Some(here) = loc.locate(&obs.scan, &obs.detections.items) {
            let start = here.compose(&obs.odom.pose.inverse());
            if start.is_finite() {
                self.start_in_map = start;
                self.goal_map = start.transform(self.goal_odom);
                self.here_map = start.position();
                self.global_start = true;
            }
        }
    }

    /// The robot's pose in the map frame.
    pub fn map_pose(&self, obs: &Observation) -> Pose2 {
        self.start_in_map.compose(&obs.odom.pose)
    }

    /// The episode's initial pose in the map frame.
    pub fn start_in_map(&self) -> Pose2 {
        self.start_in_map
    }

    /// Places still to visit, the next first.
    pub fn route(&self) -> &[usize] {
        &self.route
    }

    /// The last place reached.
    pub fn last_place(&self) -> Option<usize> {
        self.last_place
    }

    /// The place nearest to the goal: where routes end.
    pub fn goal_place(&self, graph: &PlaceGraph) -> Option<usize> {
        graph.nearest(self.goal_map)
    }

    /// Plans from place `from` (where the robot is believed to be) to the
    /// goal's place; `from` itself is not visited again. Without a route
    /// the robot drives straight to the goal. Returns whether a route
    /// through the graph was found.
    pub fn plan(&mut self, graph: &PlaceGraph, from: usize, now_s: f64) -> bool {
        let Some(goal_place) = self.goal_place(graph) else {
            self.route.clear();
            return false;
        };
        let old_next = self.route.first().copied();
        match graph.shortest_path(from, goal_place) {
            Some((path, _)) => {
                self.route = path.into_iter().skip(1).collect();
                if self.route.first().copied() != old_next {
                    self.watchdog
                        .new_route(self.remaining_guess(graph), now_s, old_next.is_none());
                    self.push_subgoal(graph);
                }
                true
            }
            None => {
                self.route.clear();
                false
            }
        }
    }

    /// Records the route's next place as a subgoal (odom frame), if any.
    fn push_subgoal(&mut self, graph: &PlaceGraph) {
        if let Some(&n) = self.route.first() {
            let p = graph.nodes()[n].pose.position();
            self.subgoals.push(self.start_in_map.inverse_transform(p));
        }
    }

    /// What the watchdog measures, metres: from the robot (its position at
    /// the last step, map frame) to the next place, along the route's
    /// places, then to the goal. It shrinks as the robot approaches the next
    /// place (the length of the route's places alone did not: it only
    /// changed when a place was reached).
    fn remaining_guess(&self, graph: &PlaceGraph) -> f64 {
        let mut d = 0.0;
        let mut prev = self.here_map;
        for &n in &self.route {
            let p = graph.nodes()[n].pose.position();
            d += prev.dist(p);
            prev = p;
        }
        d + prev.dist(self.goal_map)
    }

    /// Marks place `n` as the last one reached at `now_s` (a place added
    /// where the robot stands).
    pub fn set_last_place(&mut self, n: usize, now_s: f64) {
        self.last_place = Some(n);
        self.left_at_s = now_s;
    }

    /// Seconds since the last place was reached (or the episode's first
    /// plan).
    pub fn since_last_place(&self, now_s: f64) -> f64 {
        now_s - self.left_at_s
    }

    /// Skips the route ahead to just after place `n` when `n` is on it
    /// beyond the next place (localisation says the robot is already
    /// there); returns whether `n` is on the route.
    pub fn skip_to(&mut self, n: usize, now_s: f64) -> bool {
        match self.route.iter().position(|&m| m == n) {
            // The next place itself is left to the reach test (which
            // reports the traversal); localisation only skips further.
            Some(0) => true,
            Some(k) => {
                self.route.drain(..=k);
                self.set_last_place(n, now_s);
                true
            }
            None => false,
        }
    }

    /// Acts on a localisation (`here`, the place the robot is believed to
    /// be at): skips ahead when `here` is on the route; re-plans from it
    /// when the robot has no place yet or `here` is off the route (neither
    /// the last place reached nor one of its neighbours, which is
    /// localisation noise). Returns whether it re-planned.
    pub fn localised(&mut self, graph: &PlaceGraph, here: usize, now_s: f64) -> bool {
        if self.skip_to(here, now_s) {
            return false;
        }
        let near_last = self
            .last_place
            .is_some_and(|l| l == here || graph.neighbours(l).iter().any(|e| e.0 == here));
        if self.last_place.is_some() && near_last {
            return false;
        }
        self.set_last_place(here, now_s);
        self.plan(graph, here, now_s);
        true
    }

    /// One control step: the command and what happened on the route.
    pub fn step(
        &mut self,
        graph: &PlaceGraph,
        obs: &Observation,
        now_s: f64,
    ) -> (Twist, Option<RouteEvent>) {
        let pose = obs.odom.pose;
        if pose.position().dist(self.goal_odom) <= self.goal_radius * self.cfg.goal_stop_fraction {
            return (Twist::ZERO, None);
        }
        let here = self.map_pose(obs).position();
        let mut event = None;
        if let Some(&next) = self.route.first() {
            let p = graph.nodes()[next].pose.position();
            // Passed: near the place and already closer to the one after
            // it than the place itself is (no circling back to touch it).
            let after = self
                .route
                .get(1)
                .map_or(self.goal_map, |&n| graph.nodes()[n].pose.position());
            let passed = here.dist(p) <= LOOKAHEAD_M && here.dist(after) < p.dist(after);
            if here.dist(p) <= self.cfg.reach_m || passed {
                event = Some(RouteEvent::Reached {
                    from: self.last_place,
                    to: next,
                    elapsed_s: now_s - self.left_at_s,
                });
                self.last_place = Some(next);
                self.left_at_s = now_s;
                self.route.remove(0);
                // Reaching a place is progress: the clock restarts.
                let remaining = self.remaining_guess(graph);
                self.watchdog.reached(remaining, now_s);
                self.push_subgoal(graph);
            } else if self
                .watchdog
                .stalled(self.remaining_guess(graph), here, now_s)
            {
                event = Some(RouteEvent::Failed {
                    from: self.last_place,
                    to: next,
                });
                self.watchdog.restart(now_s);
                self.route.clear();
            }
        }
        // Look ahead: the farthest of the next few places still within
        // `LOOKAHEAD_M` (1 m apart, they zigzag; aiming at each in turn
        // made the robot circle them).
        let mut target_map = match self.route.first() {
            Some(&n) => graph.nodes()[n].pose.position(),
            None => self.goal_map,
        };
        for &n in self.route.iter().take(LOOKAHEAD_PLACES).skip(1) {
            let p = graph.nodes()[n].pose.position();
            if here.dist(p) > LOOKAHEAD_M {
                break;
            }
            target_map = p;
        }
        if self.route.len() < LOOKAHEAD_PLACES && here.dist(self.goal_map) <= LOOKAHEAD_M {
            target_map = self.goal_map;
        }
        let target = self.start_in_map.inverse_transform(target_map);
        (self.driver.drive_to(obs, pose, target), event)
    }
}
