//! `toponav run --mcap FILE.mcap`: the episode as a rosbag2 file in MCAP
//! storage (profile `ros2`, schemas `ros2msg` with the full `.msg`
//! definitions embedded, messages in little-endian CDR).
//!
//! Topics (REP-105 frame names, as `toponav-ros2 sim` publishes them):
//! - `/scan` (`sensor_msgs/LaserScan`, `laser`), `/odom`
//!   (`nav_msgs/Odometry`, `odom` -> `base_link`): each new reading;
//! - `/tf` (`tf2_msgs/TFMessage`): `odom` -> `base_link` with each odometry
//!   reading, and `map` -> `odom` (the odom frame in the world, ground
//!   truth: `map` is the world frame); `/tf_static`: `base_link` ->
//!   `laser` and `base_link` -> `camera`, once at time 0;
//! - `/cmd_vel` (`geometry_msgs/Twist`): the command of every control
//!   step (zero while the harness stops the robot on stale data);
//! - `/toponav/graph` (`visualization_msgs/MarkerArray`, Jazzy layout, as
//!   the node's) and `/toponav/subgoal` (`geometry_msgs/PointStamped`):
//!   the agent's map, checked every [`GRAPH_EVERY_STEPS`] steps and at
//!   the end, written when it changed;
//! - `/camera/image_raw` (`sensor_msgs/Image`, `rgb8`): each new frame,
//!   for methods that use the camera.
//!
//! Log and publish times are simulated time (nanoseconds since the
//! episode started), so the same seed gives the same bytes. The file is
//! written next to its final name and renamed when complete: a crashed
//! run leaves no truncated bag under that name.

use anyhow::{anyhow, Context, Result};
use mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use toponav_core::{Agent, Twist, Vec2};
use toponav_rosmsg::geometry_msgs::{Point, PointStamped};
use toponav_rosmsg::std_msgs::Header;
use toponav_rosmsg::tf2_msgs::TFMessage;
use toponav_rosmsg::{cdr, geometry_msgs, markers, nav_msgs, outbound, sensor_msgs};
use toponav_rosmsg::{visualization_msgs, RosType};
use toponav_sim::Env;

/// The map is checked for changes every this many control steps.
pub const GRAPH_EVERY_STEPS: u64 = 5;
/// Frame names (REP-105; the defaults of `toponav-ros2`'s `frames.*`).
const MAP: &str = "map";
const ODOM: &str = "odom";
const BASE: &str = "base_link";
const LASER: &str = "laser";
const CAMERA: &str = "camera";

/// Channel ids of the bag's topics.
struct Channels {
    scan: u16,
    odom: u16,
    tf: u16,
    tf_static: u16,
    cmd_vel: u16,
    graph: u16,
    subgoal: u16,
    image: Option<u16>,
}

/// What was last written, so only news is written.
#[derive(Default)]
struct Seen {
    scan: Option<u64>,
    odom: Option<u64>,
    image: Option<u64>,
    graph: Option<(usize, usize, usize)>,
    subgoal: Option<(u64, u64)>,
}

/// Writes one episode into a rosbag2 MCAP file.
pub struct BagRecorder {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    tmp: PathBuf,
    ch: Channels,
    seen: Seen,
    /// Messages written per channel id (their MCAP sequence numbers).
    counts: BTreeMap<u16, u32>,
    steps: u64,
    camera_mount_m: f64,
    /// The first error; the episode goes on, `finish` reports it.
    error: Option<anyhow::Error>,
}

/// How many messages each topic got.
pub type BagSummary = BTreeMap<String, u32>;

impl BagRecorder {
    /// Opens `path` for writing (via a temporary name beside it); an
    /// unwritable path is bad input (exit status 2). `camera_mount_m`:
    /// the camera's height above `base_link`, metres (`/tf_static`).
    pub fn create(path: &Path, camera_mount_m: f64) -> Result<Self> {
        let tmp = path.with_extension("mcap.partial");
        let file = File::create(&tmp).map_err(|e| {
            crate::exit::bad(format!("--mcap {}: cannot write here: {e}", path.display()))
        })?;
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("toponav ", env!("CARGO_PKG_VERSION")));
        let mut writer = opts
            .create(BufWriter::new(file))
            .with_context(|| format!("{}: cannot start the MCAP file", path.display()))?;
        let ch = Channels {
            scan: channel::<sensor_msgs::LaserScan>(&mut writer, "/scan")?,
            odom: channel::<nav_msgs::Odometry>(&mut writer, "/odom")?,
            tf: channel::<TFMessage>(&mut writer, "/tf")?,
            tf_static: channel::<TFMessage>(&mut writer, "/tf_static")?,
            cmd_vel: channel::<geometry_msgs::Twist>(&mut writer, "/cmd_vel")?,
            graph: channel::<visualization_msgs::MarkerArray>(&mut writer, "/toponav/graph")?,
            subgoal: channel::<PointStamped>(&mut writer, "/toponav/subgoal")?,
            image: None,
        };
        Ok(Self {
            writer,
            path: path.to_path_buf(),
            tmp,
            ch,
            seen: Seen::default(),
            counts: BTreeMap::new(),
            steps: 0,
            camera_mount_m,
            error: None,
        })
    }

    /// Records one control step (the runner's observer).
    pub fn observe(&mut self, env: &Env, agent: &dyn Agent, cmd: Twist, done: bool) {
        if self.error.is_none() {
            if let Err(e) = self.step(env, agent, cmd, done) {
                self.error = Some(e);
            }
        }
    }

    fn step(&mut self, env: &Env, agent: &dyn Agent, cmd: Twist, done: bool) -> Result<()> {
        let Some(obs) = env.observation() else {
            return Ok(());
        };
        let t = obs.time;
        if self.steps == 0 {
            let mount = self.camera_mount_m;
            let statics = TFMessage {
                transforms: vec![
                    outbound::static_transform(BASE, LASER, [0.0, 0.0, 0.0], 0.0),
                    outbound::static_transform(BASE, CAMERA, [0.0, 0.0, mount], 0.0),
                ],
            };
            self.write(self.ch.tf_static, 0.0, &statics)?;
        }
        if self.seen.scan != Some(obs.scan.header.seq) {
            self.seen.scan = Some(obs.scan.header.seq);
            let dt = env.config().robot.limits.dt;
            let m = outbound::scan_to_ros(&obs.scan, LASER, dt);
            self.write(self.ch.scan, obs.scan.header.stamp, &m)?;
        }
        if self.seen.odom != Some(obs.odom.header.seq) {
            self.seen.odom = Some(obs.odom.header.seq);
            let stamp = obs.odom.header.stamp;
            self.write(
                self.ch.odom,
                stamp,
                &outbound::odom_to_ros(&obs.odom, ODOM, BASE),
            )?;
            let mut tf = vec![outbound::transform(ODOM, BASE, obs.odom.pose, stamp)];
            if let Some(m2o) = env.odom_frame() {
                tf.push(outbound::transform(MAP, ODOM, m2o, stamp));
            }
            self.write(self.ch.tf, stamp, &TFMessage { transforms: tf })?;
        }
        if let Some(img) = &obs.image {
            if self.seen.image != Some(img.header.seq) {
                self.seen.image = Some(img.header.seq);
                let id = match self.ch.image {
                    Some(id) => id,
                    None => {
                        let id =
                            channel::<sensor_msgs::Image>(&mut self.writer, "/camera/image_raw")?;
                        *self.ch.image.insert(id)
                    }
                };
                self.write(id, img.header.stamp, &outbound::image_to_ros(img, CAMERA))?;
            }
        }
        if !done {
            self.write(self.ch.cmd_vel, t, &outbound::twist_to_ros(cmd))?;
        }
        if done || self.steps.is_multiple_of(GRAPH_EVERY_STEPS) {
            self.graph(agent, obs.goal, t)?;
        }
        self.steps += 1;
        Ok(())
    }

    /// `/toponav/graph` and `/toponav/subgoal` when the map changed.
    fn graph(&mut self, agent: &dyn Agent, goal: Vec2, t: f64) -> Result<()> {
        let s = agent.summary();
        if s.nodes.is_empty() && s.subgoals.is_empty() {
            return Ok(());
        }
        let sig = (s.nodes.len(), s.edges.len(), s.subgoals.len());
        if self.seen.graph != Some(sig) {
            self.seen.graph = Some(sig);
            let m = markers::graph_markers(&s, Some(goal), ODOM, t);
            self.write(self.ch.graph, t, &m)?;
        }
        if let Some(p) = s.subgoals.last() {
            let key = (p.x.to_bits(), p.y.to_bits());
            if self.seen.subgoal != Some(key) {
                self.seen.subgoal = Some(key);
                let m = PointStamped {
                    header: Header::new(t, ODOM),
                    point: Point::xy(p.x, p.y),
                };
                self.write(self.ch.subgoal, t, &m)?;
            }
        }
        Ok(())
    }

    fn write<T: Serialize>(&mut self, channel_id: u16, stamp_s: f64, msg: &T) -> Result<()> {
        let data = cdr::to_message(msg).map_err(|e| anyhow!("CDR encoding: {e}"))?;
        let n = self.counts.entry(channel_id).or_insert(0);
        let time = (stamp_s.max(0.0) * 1e9).round() as u64;
        let header = MessageHeader {
            channel_id,
            sequence: *n,
            log_time: time,
            publish_time: time,
        };
        *n += 1;
        self.writer
            .write_to_known_channel(&header, &data)
            .with_context(|| format!("{}: writing a message", self.path.display()))
    }

    /// Ends the file (summary, indexes) and gives it its name; the message
    /// count per topic.
    pub fn finish(mut self) -> Result<BagSummary> {
        if let Some(e) = self.error.take() {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(e.context(format!("--mcap {}", self.path.display())));
        }
        let summary = self
            .writer
            .finish()
            .with_context(|| format!("{}: finishing the MCAP file", self.path.display()))?;
        drop(self.writer);
        std::fs::rename(&self.tmp, &self.path)
            .with_context(|| format!("{}: renaming the finished bag", self.path.display()))?;
        let mut out = BagSummary::new();
        for (id, ch) in &summary.channels {
            let n = self.counts.get(id).copied().unwrap_or(0);
            out.insert(ch.topic.clone(), n);
        }
        Ok(out)
    }
}

/// Adds the schema of `T` and a CDR channel on `topic`; its id.
fn channel<T: RosType>(w: &mut mcap::Writer<BufWriter<File>>, topic: &str) -> Result<u16> {
    let s = T::schema();
    let schema = w.add_schema(&s.full_name(), "ros2msg", s.definition().as_bytes())?;
    Ok(w.add_channel(schema, topic, "cdr", &BTreeMap::new())?)
}
