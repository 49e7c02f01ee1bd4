//! The parameters of `toponav-ros2 node` and `toponav-ros2 sim`: a TOML file
//! (`--params FILE`, every key optional, unknown keys rejected) overridden by
//! command-line flags. `toponav-ros2 node --print-params` prints the resolved
//! file, a starting point for your own.

use crate::error::bad;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Everything both subcommands are configured by.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RosParams {
    /// DDS participant: domain and network interfaces.
    pub dds: DdsParams,
    /// Topic names.
    pub topics: TopicParams,
    /// Frame names (REP-105).
    pub frames: FrameParams,
    /// The navigation node.
    pub node: NodeParams,
    /// The simulator publisher.
    pub sim: SimParams,
}

/// The DDS participant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdsParams {
    /// ROS domain id (0..=232); unset: the `ROS_DOMAIN_ID` environment
    /// variable, else 0.
    pub domain_id: Option<u16>,
    /// Keep all DDS traffic on this machine: discovery and data by unicast
    /// to 127.0.0.1 only, no multicast (default true). Set false to talk to
    /// other machines, and list the interfaces in `interfaces`.
    pub loopback_only: bool,
    /// With `loopback_only = false`: IPv4 addresses of the local interfaces
    /// DDS may use (multicast joins and advertised locators), for example
    /// `["192.168.1.20"]`; empty = every interface.
    pub interfaces: Vec<String>,
}

impl Default for DdsParams {
    fn default() -> Self {
        Self {
            domain_id: None,
            loopback_only: true,
            interfaces: Vec::new(),
        }
    }
}

/// Topic names (absolute ROS names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TopicParams {
    /// sensor_msgs/LaserScan in.
    pub scan: String,
    /// nav_msgs/Odometry in.
    pub odom: String,
    /// geometry_msgs/PoseStamped in (RViz's "2D Goal Pose").
    pub goal: String,
    /// sensor_msgs/Image in (optional; the learned detector's input).
    pub image: String,
    /// geometry_msgs/Twist out.
    pub cmd_vel: String,
    /// visualization_msgs/MarkerArray out: the topological map.
    pub graph: String,
    /// geometry_msgs/PointStamped out: the current subgoal.
    pub subgoal: String,
    /// rosgraph_msgs/Clock (published by the sim).
    pub clock: String,
    /// tf2_msgs/TFMessage, dynamic transforms (published by the sim).
    pub tf: String,
    /// tf2_msgs/TFMessage, static transforms (published by the sim).
    pub tf_static: String,
}

impl Default for TopicParams {
    fn default() -> Self {
        Self {
            scan: "/scan".into(),
            odom: "/odom".into(),
            goal: "/goal_pose".into(),
            image: "/camera/image_raw".into(),
            cmd_vel: "/cmd_vel".into(),
            graph: "/toponav/graph".into(),
            subgoal: "/toponav/subgoal".into(),
            clock: "/clock".into(),
            tf: "/tf".into(),
            tf_static: "/tf_static".into(),
        }
    }
}

/// Coordinate frame names (REP-105).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameParams {
    /// The odometry frame: odometry poses, goals, the map and subgoals.
    pub odom: String,
    /// The robot frame: velocities.
    pub base_link: String,
    /// The laser frame. The agents take the scan as seen from base_link: the
    /// laser must sit at base_link's origin, facing forward (the sim's
    /// static transform is the identity).
    pub laser: String,
    /// A global frame; goals in it are taken as odom-frame goals with a
    /// warning (there is no localisation here).
    pub map: String,
    /// The camera frame of published images.
    pub camera: String,
}

impl Default for FrameParams {
    fn default() -> Self {
        Self {
            odom: "odom".into(),
            base_link: "base_link".into(),
            laser: "laser".into(),
            map: "map".into(),
            camera: "camera".into(),
        }
    }
}

/// `toponav-ros2 node`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeParams {
    /// Navigation method (`toponav`, `toponav-heuristic`, `dwa`, ...: the
    /// names of `toponav eval`).
    pub method: String,
    /// Seed of the agent's randomness (passed to `Agent::reset`).
    pub seed: u64,
    /// Zero velocity when the newest scan or odometry is older than this,
    /// seconds of wall-clock time since it arrived.
    pub stale_timeout_s: f64,
    /// While stopped for stale data, the rate zero commands are repeated at, Hz.
    pub stop_rate_hz: f64,
    /// Rate of `/toponav/graph` and `/toponav/subgoal`, Hz.
    pub graph_rate_hz: f64,
    /// Subscribe to images and run the learned detector (for methods that
    /// use it); false: observations carry no detections.
    pub use_camera: bool,
    /// Horizontal field of view of the camera, degrees (for detection
    /// bearings); unset: the simulator camera's (`perception.camera.hfov_deg`).
    pub camera_hfov_deg: Option<f64>,
    /// Goals in `frames.map`: "odom" takes them as odom-frame goals with a
    /// warning, "refuse" drops them with a warning.
    pub map_frame_goals: String,
    /// Topological map (topomap.json) to start from, in this odom frame.
    pub map_in: Option<PathBuf>,
    /// Where to save the topological map (atomically: periodically, when a
    /// goal is reached and on shutdown).
    pub map_out: Option<PathBuf>,
    /// Period of the map saves, seconds.
    pub map_save_period_s: f64,
}

impl Default for NodeParams {
    fn default() -> Self {
        Self {
            method: "toponav".into(),
            seed: 0,
            stale_timeout_s: 0.5,
            stop_rate_hz: 10.0,
            graph_rate_hz: 1.0,
            use_camera: true,
            camera_hfov_deg: None,
            map_frame_goals: "odom".into(),
            map_in: None,
            map_out: None,
            map_save_period_s: 10.0,
        }
    }
}

/// `toponav-ros2 sim`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Built-in scenario: open, features or terrain.
    pub scenario: String,
    /// World seed (the same world as `toponav run --seed`).
    pub seed: u64,
    /// Start/goal pair of the world.
    pub pair: usize,
    /// Simulated seconds per wall-clock second (1 = real time).
    pub speed: f64,
    /// Render and publish camera images.
    pub camera: bool,
    /// Publish the episode's goal (odom frame) on the goal topic.
    pub publish_goal: bool,
    /// Period of the goal republication, seconds of wall-clock time.
    pub goal_period_s: f64,
    /// Drive with zero velocity when the newest `/cmd_vel` is older than
    /// this, seconds of wall-clock time.
    pub cmd_timeout_s: f64,
    /// Exit when the episode ends (goal reached, collision or time limit);
    /// otherwise keep publishing the final state.
    pub exit_on_done: bool,
    /// Period of the one-line JSON status on stdout, simulated seconds.
    pub status_period_s: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            scenario: "open".into(),
            seed: 1_000_000,
            pair: 0,
            speed: 1.0,
            camera: false,
            publish_goal: true,
            goal_period_s: 1.0,
            cmd_timeout_s: 0.5,
            exit_on_done: false,
            status_period_s: 1.0,
        }
    }
}

impl RosParams {
    /// Reads a TOML parameter file (unknown keys rejected).
    pub fn load(path: &Path) -> Result<Self> {
        let text =
            toponav_core::fsutil::read_regular_string(path, toponav_core::fsutil::MAX_TEXT_BYTES)
                .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
        toponav_core::parse::from_toml(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
    }

    /// The file at `path`, or the defaults.
    pub fn load_or_default(path: Option<&Path>) -> Result<Self> {
        path.map_or_else(|| Ok(Self::default()), Self::load)
    }

    /// The domain id in force: `dds.domain_id`, else `ROS_DOMAIN_ID`, else 0.
    pub fn domain_id(&self) -> Result<u16> {
        if let Some(d) = self.dds.domain_id {
            return Ok(d);
        }
        match std::env::var("ROS_DOMAIN_ID") {
            Ok(s) if !s.trim().is_empty() => s.trim().parse::<u16>().map_err(|_| {
                bad(format!(
                    "ROS_DOMAIN_ID: expected a number 0..=232, got `{s}`"
                ))
            }),
            _ => Ok(0),
        }
    }

    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<()> {
        let d = self.domain_id()?;
        if d > 232 {
            return Err(bad(format!("dds.domain_id: must be 0..=232, got {d}")));
        }
        for a in &self.dds.interfaces {
            a.parse::<std::net::Ipv4Addr>().map_err(|_| {
                bad(format!(
                    "dds.interfaces: `{a}` is not an IPv4 address of this machine"
                ))
            })?;
        }
        let n = &self.node;
        positive("node.stale_timeout_s", n.stale_timeout_s)?;
        positive("node.stop_rate_hz", n.stop_rate_hz)?;
        positive("node.graph_rate_hz", n.graph_rate_hz)?;
        positive("node.map_save_period_s", n.map_save_period_s)?;
        if let Some(h) = n.camera_hfov_deg {
            if !(h > 0.0 && h < 180.0) {
                return Err(bad(format!(
                    "node.camera_hfov_deg: must be in (0, 180), got {h}"
                )));
            }
        }
        if !["odom", "refuse"].contains(&n.map_frame_goals.as_str()) {
            return Err(bad(format!(
                "node.map_frame_goals: expected \"odom\" or \"refuse\", got `{}`",
                n.map_frame_goals
            )));
        }
        let s = &self.sim;
        positive("sim.speed", s.speed)?;
        positive("sim.goal_period_s", s.goal_period_s)?;
        positive("sim.cmd_timeout_s", s.cmd_timeout_s)?;
        positive("sim.status_period_s", s.status_period_s)?;
        if s.speed > 100.0 {
            return Err(bad(format!("sim.speed: at most 100, got {}", s.speed)));
        }
        let f = &self.frames;
        for (name, v) in [
            ("frames.odom", &f.odom),
            ("frames.base_link", &f.base_link),
            ("frames.laser", &f.laser),
            ("frames.map", &f.map),
            ("frames.camera", &f.camera),
        ] {
            if v.trim().is_empty() {
                return Err(bad(format!("{name}: must not be empty")));
            }
        }
        self.topics.validate()
    }
}

impl TopicParams {
    /// Every topic is named and has its own name: each carries its own
    /// message type, so two of them remapped onto one topic (say the goal
    /// onto `/scan`) would cross-feed messages of different types.
    pub fn validate(&self) -> Result<()> {
        let t = self;
        let all = [
            ("topics.scan", &t.scan),
            ("topics.odom", &t.odom),
            ("topics.goal", &t.goal),
            ("topics.image", &t.image),
            ("topics.cmd_vel", &t.cmd_vel),
            ("topics.graph", &t.graph),
            ("topics.subgoal", &t.subgoal),
            ("topics.clock", &t.clock),
            ("topics.tf", &t.tf),
            ("topics.tf_static", &t.tf_static),
        ];
        for (i, (name, v)) in all.iter().enumerate() {
            if v.trim().is_empty() {
                return Err(bad(format!("{name}: must not be empty")));
            }
            if let Some((other, _)) = all[..i].iter().find(|(_, w)| w.trim() == v.trim()) {
                return Err(bad(format!(
                    "{name}: `{v}` is also {other}; every topic needs a name of its own"
                )));
            }
        }
        Ok(())
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(format!("{field}: must be a positive number, got {v}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::code_for;

    #[test]
    fn two_topics_on_one_name_are_refused() {
        let mut p = RosParams::default();
        p.validate().expect("defaults are valid");
        p.topics.goal = "/scan".into();
        let e = p.validate().expect_err("goal on /scan");
        let m = format!("{e:#}");
        assert!(
            m.contains("topics.goal") && m.contains("topics.scan"),
            "{m}"
        );
        let mut p = RosParams::default();
        p.topics.cmd_vel = " ".into();
        assert!(format!("{:#}", p.validate().unwrap_err()).contains("topics.cmd_vel"));
    }

    #[test]
    fn defaults_round_trip_through_toml() {
        let p = RosParams::default();
        let text = toml::to_string_pretty(&p).expect("serialises");
        let back: RosParams = toml::from_str(&text).expect("parses");
        assert_eq!(back, p);
        assert_eq!(p.topics.cmd_vel, "/cmd_vel");
        assert_eq!(p.node.stale_timeout_s, 0.5);
        assert!(p.dds.loopback_only);
    }

    #[test]
    fn partial_files_take_defaults_and_unknown_keys_are_bad_input() {
        let p: RosParams = toml::from_str("[node]\nmethod = \"dwa\"\n").expect("parses");
        assert_eq!(p.node.method, "dwa");
        assert_eq!(p.topics.scan, "/scan");
        let dir = std::env::temp_dir().join(format!("toponav-ros2-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let f = dir.join("bad.toml");
        std::fs::write(&f, "[node]\nmethd = \"dwa\"\n").expect("writes");
        let e = RosParams::load(&f).expect_err("unknown key");
        assert_eq!(code_for(&e), 2);
        assert!(e.to_string().contains("bad.toml"), "{e}");
        assert!(e.to_string().contains("methd"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = RosParams::default();
        p.dds.domain_id = Some(7);
        p.validate().expect("defaults are valid");
        p.node.stale_timeout_s = 0.0;
        let e = p.validate().expect_err("zero timeout");
        assert!(e.to_string().starts_with("node.stale_timeout_s"), "{e}");
        let mut p = RosParams::default();
        p.dds.domain_id = Some(300);
        assert!(p.validate().is_err());
        let mut p = RosParams::default();
        p.dds.domain_id = Some(0);
        p.dds.interfaces = vec!["eth0".into()];
        assert!(p
            .validate()
            .expect_err("not an address")
            .to_string()
            .contains("dds.interfaces"));
    }
}
