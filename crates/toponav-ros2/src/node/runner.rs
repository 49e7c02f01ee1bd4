//! The node's loop: poll the subscriptions, convert, feed the
//! [`Navigator`], publish what it decides, and now and then the graph,
//! the subgoal and a map save.

use super::io::NodeIo;
use super::mapfile;
use super::markers;
use super::navigator::{Command, GoalUpdate, Navigator, StopReason};
use crate::convert::{self, GoalFrame};
use crate::endpoints::{drain, publish};
use crate::msgs::geometry_msgs::{Point, PointStamped};
use crate::msgs::std_msgs::Header;
use crate::params::RosParams;
use crate::warn::Warnings;
use std::time::{Duration, Instant};
use toponav_core::Twist;

/// Zero commands repeated after a goal is reached or a bad command, so a
/// subscriber that missed one still stops.
const ZERO_BURST: Duration = Duration::from_millis(500);

/// State of the running node.
pub struct NodeLoop<'a> {
    p: &'a RosParams,
    nav: Navigator,
    io: NodeIo,
    warn: Warnings,
    map_as_odom: bool,
    seqs: [u64; 3],
    stop_reason: Option<StopReason>,
    last_zero: Option<Instant>,
    burst_until: Option<Instant>,
    stop_period: Duration,
    /// The last drive command and when it was published: held (published
    /// again) while the navigator waits for a fresh scan, so `/cmd_vel`
    /// never falls silent mid-drive (a base's watchdog would stop the
    /// robot) until the data go stale and zero follows.
    last_drive: Option<(Twist, Instant)>,
    next_graph: Instant,
    next_save: Instant,
    /// The Rerun recording, when asked for.
    #[cfg(feature = "rerun")]
    recorder: Option<super::record::NodeRecorder>,
}

impl<'a> NodeLoop<'a> {
    /// A loop over `nav` and `io` configured by `p`.
    pub fn new(p: &'a RosParams, nav: Navigator, io: NodeIo, warn: Warnings) -> Self {
        let now = Instant::now();
        Self {
            p,
            nav,
            io,
            warn,
            map_as_odom: p.node.map_frame_goals == "odom",
            seqs: [0; 3],
            stop_reason: None,
            last_zero: None,
            burst_until: None,
            stop_period: Duration::from_secs_f64(1.0 / p.node.stop_rate_hz),
            last_drive: None,
            next_graph: now,
            next_save: now + Duration::from_secs_f64(p.node.map_save_period_s),
            #[cfg(feature = "rerun")]
            recorder: None,
        }
    }

    /// Records the run into `r` (the agent's tracing turned on).
    #[cfg(feature = "rerun")]
    pub fn set_recorder(&mut self, r: super::record::NodeRecorder) {
        self.nav.set_tracing(true);
        self.recorder = Some(r);
    }

    /// One iteration at `now`.
    pub fn step(&mut self, now: Instant) {
        self.poll(now);
        let cmd = self.nav.tick(now);
        #[cfg(feature = "rerun")]
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.on_command(&self.nav, &cmd) {
                self.warn
                    .warn("rerun", || format!("recording stopped: {e:#}"));
                self.recorder = None;
            }
        }
        self.command(cmd, now);
        if now >= self.next_graph {
            self.next_graph = now + Duration::from_secs_f64(1.0 / self.p.node.graph_rate_hz);
            if self.nav.goal().is_some() {
                self.publish_graph();
            }
        }
        if now >= self.next_save {
            self.next_save = now + Duration::from_secs_f64(self.p.node.map_save_period_s);
            self.save_map();
        }
    }

    /// Stops the robot (zero several times: a best-effort subscriber may
    /// miss one) and saves the map.
    pub fn shutdown(mut self) {
        for _ in 0..5 {
            self.zero();
            std::thread::sleep(Duration::from_millis(20));
        }
        self.save_map();
        #[cfg(feature = "rerun")]
        if let Some(r) = self.recorder.take() {
            if let Err(e) = r.finish(&self.nav) {
                self.warn.warn("rerun", || format!("recording: {e:#}"));
            }
        }
        self.warn.info("stopped: published zero velocity");
    }

    /// Takes what arrived: scans, odometry, goals, the newest image.
    fn poll(&mut self, now: Instant) {
        let (p, nav, warn) = (self.p, &mut self.nav, &mut self.warn);
        let seqs = &mut self.seqs;
        drain(&self.io.scan, |r| {
            match r.map(|m| convert::scan_to_core(&m, &p.frames, seqs[0] + 1)) {
                Ok(Ok(s)) => {
                    seqs[0] += 1;
                    nav.on_scan(s, now);
                }
                Ok(Err(e)) => dropped(warn, "scan", &p.topics.scan, "a malformed LaserScan", &e),
                Err(e) => dropped(
                    warn,
                    "scan_read",
                    &p.topics.scan,
                    "an undecodable sample",
                    &e,
                ),
            }
        });
        drain(&self.io.odom, |r| {
            match r.map(|m| convert::odom_to_core(&m, &p.frames, seqs[1] + 1)) {
                Ok(Ok(o)) => {
                    seqs[1] += 1;
                    nav.on_odom(o, now);
                }
                Ok(Err(e)) => dropped(warn, "odom", &p.topics.odom, "a malformed Odometry", &e),
                Err(e) => dropped(
                    warn,
                    "odom_read",
                    &p.topics.odom,
                    "an undecodable sample",
                    &e,
                ),
            }
        });
        let map_as_odom = self.map_as_odom;
        let mut new_goal = false;
        drain(&self.io.goal, |r| {
            match r.map(|m| convert::goal_to_core(&m, &p.frames, map_as_odom)) {
                Ok(Ok((g, how))) => {
                    if how == GoalFrame::MapAsOdom {
                        warn.warn("goal_map", || {
                            format!(
                                "goal in `{}` taken as an `{}`-frame goal (no localisation)",
                                p.frames.map, p.frames.odom
                            )
                        });
                    }
                    if nav.on_goal(g) == GoalUpdate::New {
                        warn.info(&format!(
                            "new goal ({:.2}, {:.2}) in {}",
                            g.x, g.y, p.frames.odom
                        ));
                        new_goal = true;
                    }
                }
                Ok(Err(e)) => dropped(warn, "goal", &p.topics.goal, "a goal", &e),
                Err(e) => dropped(
                    warn,
                    "goal_read",
                    &p.topics.goal,
                    "an undecodable sample",
                    &e,
                ),
            }
        });
        if new_goal {
            self.next_graph = now;
        }
        if let Some(sub) = &self.io.image {
            // Only the newest frame: detection is the slow part.
            let mut last = None;
            drain(sub, |r| match r {
                Ok(m) => last = Some(m),
                Err(e) => dropped(
                    warn,
                    "image_read",
                    &p.topics.image,
                    "an undecodable sample",
                    &e,
                ),
            });
            if let Some(m) = last {
                match convert::image_to_core(&m, seqs[2] + 1) {
                    Ok(img) => {
                        seqs[2] += 1;
                        nav.on_image(img);
                    }
                    Err(e) => dropped(warn, "image", &p.topics.image, "a malformed Image", &e),
                }
            }
        }
    }

    /// Publishes what the navigator decided.
    fn command(&mut self, cmd: Command, now: Instant) {
        match cmd {
            Command::Drive(t) => {
                self.send(t);
                self.last_drive = Some((t, now));
                if self.stop_reason.take().is_some() {
                    self.warn.info("driving");
                }
            }
            Command::Stop(reason) => {
                self.last_drive = None;
                if self.stop_reason != Some(reason) {
                    self.announce(reason);
                    self.stop_reason = Some(reason);
                    self.last_zero = None;
                }
                if matches!(reason, StopReason::GoalReached | StopReason::BadCommand) {
                    self.burst_until = Some(now + ZERO_BURST);
                    if reason == StopReason::GoalReached {
                        self.save_map();
                        self.next_graph = now;
                    }
                }
                self.zero_if_due(now);
            }
            Command::Wait => {
                if self.burst_until.is_some_and(|t| now < t) {
                    self.zero_if_due(now);
                } else if let Some((t, at)) = self.last_drive {
                    // Held at 1.5 periods of the stop rate: scans at the
                    // nominal rate (jittering) are not doubled.
                    if now.duration_since(at) >= self.stop_period.mul_f64(1.5) {
                        self.send(t);
                        self.last_drive = Some((t, now));
                    }
                }
            }
        }
    }

    fn zero_if_due(&mut self, now: Instant) {
        if self
            .last_zero
            .is_none_or(|t| now.duration_since(t) >= self.stop_period)
        {
            self.zero();
            self.last_zero = Some(now);
        }
    }

    fn zero(&mut self) {
        self.send(Twist::ZERO);
    }

    fn send(&mut self, t: Twist) {
        let (warn, topic) = (&mut self.warn, &self.p.topics.cmd_vel);
        publish(&self.io.cmd_vel, convert::twist_to_ros(t), |e| {
            warn.warn("publish", || format!("{topic}: publish failed: {e}"))
        });
    }

    fn announce(&mut self, reason: StopReason) {
        let (p, t) = (self.p, self.p.node.stale_timeout_s);
        match reason {
            StopReason::StaleScan => self.warn.warn("stale_scan", || {
                format!("no {} for {t} s: publishing zero velocity", p.topics.scan)
            }),
            StopReason::StaleOdom => self.warn.warn("stale_odom", || {
                format!("no {} for {t} s: publishing zero velocity", p.topics.odom)
            }),
            StopReason::GoalReached => {
                self.warn.info("goal reached: stopped");
                true
            }
            StopReason::BadCommand => self.warn.warn("bad_command", || {
                "the agent returned a non-finite command: publishing zero velocity".into()
            }),
        };
    }

    fn publish_graph(&mut self) {
        let p = self.p;
        let summary = self.nav.summary();
        let stamp = self.nav.stamp();
        let m = super::io::graph_message(markers::graph_markers(
            &summary,
            self.nav.goal(),
            &p.frames.odom,
            stamp,
        ));
        let warn = &mut self.warn;
        publish(&self.io.graph, m, |e| {
            warn.warn("publish_graph", || {
                format!("{}: publish failed: {e}", p.topics.graph)
            })
        });
        if let Some(s) = summary.subgoals.last() {
            let m = PointStamped {
                header: Header::new(stamp, &p.frames.odom),
                point: Point::xy(s.x, s.y),
            };
            publish(&self.io.subgoal, m, |e| {
                warn.warn("publish_subgoal", || {
                    format!("{}: publish failed: {e}", p.topics.subgoal)
                })
            });
        }
    }

    fn save_map(&mut self) {
        let Some(path) = &self.p.node.map_out else {
            return;
        };
        let Some(json) = self.nav.summary().topomap_json else {
            return;
        };
        if let Err(e) = mapfile::save(path, &json) {
            self.warn.warn("map_save", || format!("{e:#}"));
        }
    }
}

fn dropped(
    warn: &mut Warnings,
    key: &'static str,
    topic: &str,
    what: &str,
    e: &dyn std::fmt::Display,
) {
    warn.warn(key, || format!("{topic}: dropped {what}: {e}"));
}
