//! `toponav run --rerun FILE.rrd` / `--rerun-connect [ADDR]`: a Rerun
//! recording of the episode on the `sim_time` timeline (seconds since the
//! episode started; also `step`, the control step).
//!
//! Entity paths (world frame `world`, metres, z up; the agent's own frame
//! `world/odom`, placed at the odom frame's true pose):
//! - `world/*`: the world ([`super::rerun_world`]);
//! - `world/robot` (true pose), `world/robot/body`, `world/robot/scan`
//!   (LiDAR returns, one frame per control step), `world/path` (driven so
//!   far), `world/robot/primitives` (the sub-controller's primitives:
//!   green allowed, red masked by the shield, the chosen one thicker);
//! - `world/odom/odometry` (the odometry pose: drift shows against
//!   `world/robot`), `world/odom/detections` (each detection, labelled
//!   with its score and the map node it falls on);
//! - `world/odom/map/nodes` (coloured by kind: landmark green, subgoal
//!   blue, frontier orange, start white, goal red; labels id, kind and
//!   visits), `world/odom/map/edges` (failed edges red),
//!   `world/odom/subgoal`;
//! - `world/odom/decision/candidates` (each meta decision's slots,
//!   labelled with kind, Q-value or Algorithm 1 score),
//!   `world/odom/decision/chosen`, `log/decisions` (text: the choice and
//!   the outcome of the option it ended);
//! - `world/odom/route`, `world/odom/grid`, `world/odom/frontiers` (what
//!   baselines keep: `frontier`'s occupancy grid and path);
//! - `camera/image` and `camera/image/detections` (boxes at each
//!   detection's bearing, sized by range);
//! - `reward/<term>`: each reward term's increment per step (they sum to
//!   `episode.json`'s `reward_terms`), `sub/action`, `decision/q_chosen`;
//! - `log/events`: stale-sensor stops, injected faults, the outcome.

use super::rerun_world::log_world;
use anyhow::{Context, Result};
use std::path::Path;
use toponav_core::{Agent, CameraIntrinsics, Observation, Pose2, SensorEvent, Twist, Vec2};
use toponav_eval::metrics::EpisodeRecord;
use toponav_rerun::geom::{circle, p3, scan_points, transform};
use toponav_rerun::rerun::{self, Color, RecordingStream};
use toponav_rerun::AgentLogger;
use toponav_sim::Env;

/// The path is redrawn every this many control steps.
const SLOW_EVERY_STEPS: u64 = 10;
/// A detection is matched to the nearest landmark node within this
/// distance of where it puts the landmark, metres (the map's spatial
/// gate is 3 m; detections are within about 0.5 m of their landmark).
const MATCH_RADIUS_M: f64 = 1.5;

/// What the recorder needs besides the environment.
pub struct RerunSetup {
    /// Robot radius, metres.
    pub robot_radius_m: f64,
    /// The camera's intrinsics (boxes on the image).
    pub camera: CameraIntrinsics,
    /// The sub-controller's primitives `[v m/s, w rad/s]` (empty: none).
    pub primitives: Vec<[f64; 2]>,
}

/// Records one episode into a Rerun stream.
pub struct RerunRecorder {
    rec: RecordingStream,
    setup: RerunSetup,
    agent: AgentLogger,
    steps: u64,
    path: Vec<[f32; 3]>,
    image_seq: Option<u64>,
    error: Option<anyhow::Error>,
}

impl RerunRecorder {
    /// A recording written to `path` (`.rrd`); an unwritable path is bad
    /// input (exit status 2).
    pub fn to_file(path: &Path, setup: RerunSetup) -> Result<Self> {
        std::fs::File::create(path).map_err(|e| {
            crate::exit::bad(format!(
                "--rerun {}: cannot write here: {e}",
                path.display()
            ))
        })?;
        let rec = rerun::RecordingStreamBuilder::new("toponav")
            .save(path)
            .with_context(|| format!("--rerun {}", path.display()))?;
        Ok(Self::new(rec, setup))
    }

    /// A recording streamed to the viewer at `addr` (`HOST:PORT`). When
    /// nobody listens there: a warning and `None` (the episode runs
    /// unrecorded).
    pub fn connect(addr: &str, setup: RerunSetup) -> Result<Option<Self>> {
        use std::net::ToSocketAddrs;
        let sock = addr
            .to_socket_addrs()
            .ok()
            .and_then(|mut a| a.next())
            .ok_or_else(|| {
                crate::exit::bad(format!("--rerun-connect: `{addr}` is not HOST:PORT"))
            })?;
        let Some(rec) = toponav_rerun::connect("toponav", sock)
            .with_context(|| format!("--rerun-connect {addr}"))?
        else {
            eprintln!(
                "warning: --rerun-connect: no Rerun viewer listens at {addr} (start one with `rerun`); the episode runs unrecorded"
            );
            return Ok(None);
        };
        Ok(Some(Self::new(rec, setup)))
    }

    fn new(rec: RecordingStream, setup: RerunSetup) -> Self {
        let agent = AgentLogger::new("world/odom", "world/robot", setup.primitives.clone());
        Self {
            rec,
            setup,
            agent,
            steps: 0,
            path: Vec::new(),
            image_seq: None,
            error: None,
        }
    }

    /// Records one control step (the runner's observer).
    pub fn observe(&mut self, env: &Env, agent: &dyn Agent, cmd: Twist, done: bool) {
        if self.error.is_none() {
            if let Err(e) = self.step(env, agent, cmd, done) {
                self.error = Some(e);
            }
        }
    }

    fn step(&mut self, env: &Env, agent: &dyn Agent, _cmd: Twist, done: bool) -> Result<()> {
        let (Some(obs), Some(pose)) = (env.observation(), env.true_pose()) else {
            return Ok(());
        };
        let rec = &self.rec;
        rec.set_duration_secs("sim_time", obs.time);
        rec.set_time_sequence("step", self.steps as i64);
        if self.steps == 0 {
            self.first_step(env, obs)?;
        }
        self.robot(pose, obs)?;
        self.camera(obs)?;
        self.agent.log_step(&self.rec, agent, self.steps, done)?;
        self.steps += 1;
        Ok(())
    }

    fn first_step(&mut self, env: &Env, obs: &Observation) -> Result<()> {
        let rec = &self.rec;
        let goal = env.pair().map(|p| p.goal).unwrap_or(obs.goal);
        log_world(rec, env.world(), goal, env.config().episode.goal_radius)?;
        if let Some(f) = env.odom_frame() {
            rec.log_static("world/odom", &transform(f))?;
        }
        let r = self.setup.robot_radius_m;
        rec.log_static(
            "world/robot/body",
            &rerun::LineStrips3D::new([
                circle(Vec2::new(0.0, 0.0), r, 0.02),
                vec![[0.0, 0.0, 0.02], [r as f32 * 1.5, 0.0, 0.02]],
            ])
            .with_colors([Color::from_rgb(60, 160, 255)])
            .with_radii([0.02]),
        )?;
        let faults = &env.config().faults;
        if *faults != Default::default() {
            rec.log(
                "log/events",
                &rerun::TextLog::new(format!("faults injected: {faults:?}")).with_level("WARN"),
            )?;
        }
        Ok(())
    }

    fn robot(&mut self, pose: Pose2, obs: &Observation) -> Result<()> {
        let rec = &self.rec;
        rec.log("world/robot", &transform(pose))?;
        let pts = scan_points(&obs.scan, 0.1);
        rec.log(
            "world/robot/scan",
            &rerun::Points3D::new(pts)
                .with_radii([0.03])
                .with_colors([Color::from_rgb(255, 60, 200)]),
        )?;
        let o = obs.odom.pose;
        rec.log(
            "world/odom/odometry",
            &rerun::Arrows3D::from_vectors([p3(Vec2::from_angle(o.theta) * 0.4, 0.0)])
                .with_origins([p3(o.position(), 0.03)])
                .with_colors([Color::from_rgb(255, 255, 0)]),
        )?;
        self.path.push(p3(pose.position(), 0.01));
        if self.steps.is_multiple_of(SLOW_EVERY_STEPS) {
            rec.log(
                "world/path",
                &rerun::LineStrips3D::new([self.path.clone()])
                    .with_colors([Color::from_rgb(60, 160, 255)])
                    .with_radii([0.02]),
            )?;
        }
        Ok(())
    }

    /// The camera frame (when new) with a box at each detection, and the
    /// detections in the odom frame (`world/odom/detections`), each
    /// labelled with its score, range and the landmark node within
    /// [`MATCH_RADIUS_M`] of it in the agent's map (the nearest).
    fn camera(&mut self, obs: &Observation) -> Result<()> {
        let rec = &self.rec;
        let Some(img) = &obs.image else {
            return Ok(());
        };
        if self.image_seq == Some(img.header.seq) {
            return Ok(());
        }
        self.image_seq = Some(img.header.seq);
        rec.log(
            "camera/image",
            &rerun::Image::from_rgb24(img.data.clone(), [img.width, img.height]),
        )?;
        let cam = &self.setup.camera;
        let o = obs.odom.pose;
        let (mut centers, mut sizes, mut labels, mut points) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for d in &obs.detections.items {
            if !(d.bearing.is_finite() && d.range.is_finite() && d.range > 0.0) {
                continue;
            }
            let u = cam.cx - cam.fx * d.bearing.tan();
            let w = (cam.fx * 0.5 / d.range).clamp(4.0, cam.width as f64);
            centers.push([u as f32, cam.height as f32 * 0.5]);
            sizes.push([w as f32, (w * 1.5).min(cam.height as f64) as f32]);
            let at = o.transform(Vec2::from_angle(d.bearing) * d.range);
            let node = match self.agent.nearest_landmark(at, MATCH_RADIUS_M) {
                Some((id, _)) => format!(" -> node #{id}"),
                None => " (no node)".into(),
            };
            labels.push(format!("{:.2} at {:.1} m{node}", d.score, d.range));
            points.push(p3(at, 0.3));
        }
        rec.log(
            "camera/image/detections",
            &rerun::Boxes2D::from_centers_and_sizes(centers, sizes).with_labels(labels.clone()),
        )?;
        rec.log(
            "world/odom/detections",
            &rerun::Points3D::new(points)
                .with_radii([0.1])
                .with_colors([Color::from_rgb(255, 255, 0)])
                .with_labels(labels)
                .with_show_labels(false),
        )?;
        Ok(())
    }

    /// Logs the episode's end (`rec`) and its sensor events (stale-sensor
    /// stops and resumptions), then closes the recording.
    pub fn finish(mut self, rec: &EpisodeRecord, events: &[SensorEvent]) -> Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e.context("Rerun recording"));
        }
        for e in events {
            self.rec.set_duration_secs("sim_time", e.time_s);
            let text = format!("{}: {}", e.event, e.sensors);
            self.rec
                .log("log/events", &rerun::TextLog::new(text).with_level("WARN"))?;
        }
        let outcome = if rec.success {
            "reached the goal"
        } else if rec.timed_out {
            "timed out"
        } else {
            "failed"
        };
        let text = format!(
            "{}: {outcome} in {:.1} s, {:.1} m driven, {} collisions",
            rec.method, rec.time_s, rec.path_length_m, rec.collisions
        );
        self.rec.set_duration_secs("sim_time", rec.time_s);
        self.rec.log("log/events", &rerun::TextLog::new(text))?;
        self.rec
            .flush_blocking()
            .context("Rerun recording: flushing")?;
        Ok(())
    }
}
