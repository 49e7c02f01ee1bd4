//! The node's logic without DDS: latest sensor readings in core types, the
//! goal, the agent, and the safety rule (zero velocity on stale data). The
//! I/O loop ([`super::run`]) feeds it converted messages and publishes what
//! [`Navigator::tick`] says.

use super::perception::Perception;
use std::time::{Duration, Instant};
use toponav_core::{
    Agent, AgentSummary, Detections, ElevationPatch, EpisodeStart, Header, Image, LaserScan,
    Observation, Odometry, Twist, Vec2,
};

/// What the node should do after a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Publish this velocity (base_link: m/s, rad/s).
    Drive(Twist),
    /// Publish zero velocity.
    Stop(StopReason),
    /// Nothing new: publish nothing.
    Wait,
}

/// Why the robot is stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// No scan yet, or the newest is older than the timeout.
    StaleScan,
    /// No odometry yet, or the newest is older than the timeout.
    StaleOdom,
    /// The goal was reached (odometry within the goal radius).
    GoalReached,
    /// The agent returned a non-finite command.
    BadCommand,
}

/// Whether a goal message started a new episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalUpdate {
    /// A new goal: the agent was reset toward it.
    New,
    /// The goal being pursued (or reached) again: ignored.
    Same,
}

/// Fixed settings of a [`Navigator`].
#[derive(Debug, Clone)]
pub struct NavigatorConfig {
    /// Zero velocity when the newest scan or odometry arrived longer ago.
    pub stale_timeout: Duration,
    /// Goal radius, metres (`sim.episode.goal_radius`).
    pub goal_radius: f64,
    /// Control period the agent is told, seconds (`sim.robot.dt`).
    pub dt: f64,
    /// Seed of the first episode (later goals use `seed + n`).
    pub seed: u64,
    /// The stand-in elevation patch (there is no elevation source).
    pub elevation: ElevationPatch,
}

impl NavigatorConfig {
    /// A flat, all-traversable patch of `cells` x `cells` cells of
    /// `resolution` metres: without an elevation source the terrain is
    /// taken as flat and obstacles come from the scan only.
    pub fn flat_patch(cells: usize, resolution: f64) -> ElevationPatch {
        ElevationPatch {
            header: Header::default(),
            resolution,
            cells,
            heights: vec![0.0; cells * cells],
            traversable: vec![true; cells * cells],
        }
    }
}

/// Latest readings, goal and agent.
pub struct Navigator {
    agent: Box<dyn Agent>,
    perception: Perception,
    cfg: NavigatorConfig,
    scan: Option<(LaserScan, Instant)>,
    odom: Option<(Odometry, Instant)>,
    fresh_scan: bool,
    image: Option<Image>,
    detections: Detections,
    goal: Option<Vec2>,
    reached: bool,
    episodes: u64,
    /// Scan stamp (s) and wall time at the episode's first action.
    t0: Option<(f64, Instant)>,
    last_time: f64,
    /// Episode time (s, the scan stamps' clock) from which the next
    /// action is due: the agent acts at most once per `dt`, however fast
    /// scans arrive.
    next_act: Option<f64>,
}

/// How early (as a fraction of `dt`) a scan may come and still be acted
/// on at its control period: scans at the nominal rate jitter.
const ACT_SLACK: f64 = 0.25;

impl Navigator {
    /// A navigator driving `agent`.
    pub fn new(agent: Box<dyn Agent>, perception: Perception, cfg: NavigatorConfig) -> Self {
        Self {
            agent,
            perception,
            cfg,
            scan: None,
            odom: None,
            fresh_scan: false,
            image: None,
            detections: Detections::default(),
            goal: None,
            reached: false,
            episodes: 0,
            t0: None,
            last_time: 0.0,
            next_act: None,
        }
    }

    /// The agent (for its name and summary).
    pub fn agent(&self) -> &dyn Agent {
        self.agent.as_ref()
    }

    /// Turns the agent's decision tracing on or off (for a recording).
    pub fn set_tracing(&mut self, on: bool) {
        self.agent.set_tracing(on);
    }

    /// The newest scan and odometry, if any arrived (for a recording).
    pub fn latest(&self) -> (Option<&LaserScan>, Option<&Odometry>) {
        (
            self.scan.as_ref().map(|(s, _)| s),
            self.odom.as_ref().map(|(o, _)| o),
        )
    }

    /// The learned detector's name, if the method runs one on images.
    pub fn detector_name(&self) -> Option<&str> {
        self.perception.detector_name()
    }

    /// Gives the agent a prior topological map (odom frame).
    pub fn set_prior_map(&mut self, json: &str) -> Result<(), toponav_core::AgentError> {
        self.agent.set_prior_map(json)
    }

    /// The agent's summary (map, subgoals).
    pub fn summary(&self) -> AgentSummary {
        self.agent.summary()
    }

    /// The goal being pursued or reached, odom frame, metres.
    pub fn goal(&self) -> Option<Vec2> {
        self.goal
    }

    /// Whether the current goal has been reached.
    pub fn reached(&self) -> bool {
        self.reached
    }

    /// Stamp (s) of the newest scan, for the headers of what the node publishes.
    pub fn stamp(&self) -> f64 {
        self.scan.as_ref().map_or(0.0, |(s, _)| s.header.stamp)
    }

    /// Takes a new scan (already validated) that arrived at `now`.
    pub fn on_scan(&mut self, scan: LaserScan, now: Instant) {
        self.scan = Some((scan, now));
        self.fresh_scan = true;
    }

    /// Takes new odometry (already validated) that arrived at `now`.
    pub fn on_odom(&mut self, odom: Odometry, now: Instant) {
        self.odom = Some((odom, now));
    }

    /// Takes a camera frame: runs the detector (if the method has one) with
    /// the newest scan. Returns how many landmarks it detected (`None`
    /// without a detector).
    pub fn on_image(&mut self, image: Image) -> Option<usize> {
        let n = match &self.scan {
            Some((scan, _)) => self
                .perception
                .detect(&image, scan, &mut self.detections)
                .then_some(self.detections.items.len()),
            None => None,
        };
        self.image = Some(image);
        n
    }

    /// Takes a goal (odom frame). A goal within 1 mm of the current one is
    /// the same goal; a new one resets the agent, carrying its map over.
    pub fn on_goal(&mut self, goal: Vec2) -> GoalUpdate {
        if self.goal.is_some_and(|g| g.dist(goal) < 1e-3) {
            return GoalUpdate::Same;
        }
        if self.episodes > 0 {
            // Keep what was learned: the map of the last goal becomes the
            // prior map of the next (same odom frame).
            if let Some(json) = self.agent.summary().topomap_json {
                let _ = self.agent.set_prior_map(&json);
            }
        }
        self.agent.reset(&EpisodeStart {
            goal,
            goal_radius: self.cfg.goal_radius,
            dt: self.cfg.dt,
            seed: self.cfg.seed.wrapping_add(self.episodes),
        });
        self.episodes += 1;
        self.goal = Some(goal);
        self.reached = false;
        self.t0 = None;
        self.last_time = 0.0;
        self.next_act = None;
        GoalUpdate::New
    }

    /// Decides what to publish at `now`: nothing before any data arrived;
    /// zero when the scan or odometry is stale (checked first, on every
    /// tick); nothing without a goal or a new scan, or before the next
    /// control period is due (the agent acts at most once per `dt` of the
    /// scans' clock, at `dt`'s rate on average however fast scans come,
    /// with `ACT_SLACK` for jitter); else the agent's command for the
    /// newest scan.
    pub fn tick(&mut self, now: Instant) -> Command {
        let fresh = |t: Instant| now.saturating_duration_since(t) <= self.cfg.stale_timeout;
        if self.scan.is_none() && self.odom.is_none() {
            // Nothing ever arrived: nothing was commanded, nothing to stop.
            return Command::Wait;
        }
        let Some((scan, scan_t)) = &self.scan else {
            return Command::Stop(StopReason::StaleScan);
        };
        if !fresh(*scan_t) {
            return Command::Stop(StopReason::StaleScan);
        }
        let Some((odom, odom_t)) = &self.odom else {
            return Command::Stop(StopReason::StaleOdom);
        };
        if !fresh(*odom_t) {
            return Command::Stop(StopReason::StaleOdom);
        }
        let Some(goal) = self.goal else {
            return Command::Wait;
        };
        if self.reached || !self.fresh_scan {
            return Command::Wait;
        }
        if odom.pose.position().dist(goal) <= self.cfg.goal_radius {
            self.fresh_scan = false;
            self.reached = true;
            return Command::Stop(StopReason::GoalReached);
        }
        let stamp = scan.header.stamp;
        let (t0, w0) = *self.t0.get_or_insert((stamp, now));
        // Stamps: ROS (or simulated) time; without stamps, wall time.
        let t = if stamp > 0.0 {
            stamp - t0
        } else {
            now.duration_since(w0).as_secs_f64()
        };
        // One action per control period: a scan that comes early waits
        // (still fresh) for its period, and the newest scan is then used.
        let dt = if self.cfg.dt.is_finite() && self.cfg.dt > 0.0 {
            self.cfg.dt
        } else {
            0.1
        };
        if self.next_act.is_some_and(|next| t < next - ACT_SLACK * dt) {
            return Command::Wait;
        }
        self.next_act = Some(self.next_act.map_or(t + dt, |next| (next + dt).max(t - dt)));
        self.fresh_scan = false;
        self.last_time = t.max(self.last_time);
        let obs = Observation {
            time: self.last_time,
            scan: scan.clone(),
            odom: *odom,
            elevation: self.cfg.elevation.clone(),
            goal,
            detections: self.detections.clone(),
            image: self.image.clone(),
        };
        let cmd = self.agent.act(&obs);
        if cmd.v.is_finite() && cmd.w.is_finite() {
            Command::Drive(cmd)
        } else {
            Command::Stop(StopReason::BadCommand)
        }
    }
}

#[cfg(test)]
#[path = "navigator_tests.rs"]
mod tests;
