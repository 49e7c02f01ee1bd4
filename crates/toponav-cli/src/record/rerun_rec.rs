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

use super::rerun_world::{circle, log_world, p3};
use anyhow::{Context, Result};
use rerun::{Color, RecordingStream};
use std::collections::BTreeMap;
use std::path::Path;
use toponav_core::{
    Agent, AgentTrace, CameraIntrinsics, Observation, Pose2, SensorEvent, Twist, Vec2,
};
use toponav_eval::metrics::EpisodeRecord;
use toponav_sim::Env;

/// The map is checked for changes every this many control steps, the
/// path and the baselines' grid redrawn every [`SLOW_EVERY_STEPS`].
const MAP_EVERY_STEPS: u64 = 5;
const SLOW_EVERY_STEPS: u64 = 10;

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
    steps: u64,
    path: Vec<[f32; 3]>,
    terms: BTreeMap<String, f64>,
    meta_index: u64,
    image_seq: Option<u64>,
    map_sig: Option<(usize, usize, u64)>,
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
        let timeout = std::time::Duration::from_secs(1);
        if std::net::TcpStream::connect_timeout(&sock, timeout).is_err() {
            eprintln!(
                "warning: --rerun-connect: no Rerun viewer listens at {addr} (start one with `rerun`); the episode runs unrecorded"
            );
            return Ok(None);
        }
        let rec = rerun::RecordingStreamBuilder::new("toponav")
            .connect_grpc_opts(format!("rerun+http://{addr}/proxy"))
            .with_context(|| format!("--rerun-connect {addr}"))?;
        Ok(Some(Self::new(rec, setup)))
    }

    fn new(rec: RecordingStream, setup: RerunSetup) -> Self {
        Self {
            rec,
            setup,
            steps: 0,
            path: Vec::new(),
            terms: BTreeMap::new(),
            meta_index: 0,
            image_seq: None,
            map_sig: None,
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
        self.camera(obs, agent)?;
        let trace = agent.trace();
        if let Some(t) = &trace {
            self.trace(t, obs)?;
        }
        if done || self.steps.is_multiple_of(MAP_EVERY_STEPS) {
            self.map(agent)?;
        }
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
        let s = &obs.scan;
        let pts: Vec<[f32; 3]> = s
            .ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite() && **r >= s.range_min && **r <= s.range_max)
            .map(|(i, &r)| {
                let a = s.angle_min + i as f64 * s.angle_increment;
                p3(Vec2::from_angle(a) * r as f64, 0.1)
            })
            .collect();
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

    /// The camera frame (when new) with a box at each detection.
    fn camera(&mut self, obs: &Observation, agent: &dyn Agent) -> Result<()> {
        let _ = agent;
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
        let (mut centers, mut sizes, mut labels) = (Vec::new(), Vec::new(), Vec::new());
        for d in &obs.detections.items {
            if !(d.bearing.is_finite() && d.range.is_finite() && d.range > 0.0) {
                continue;
            }
            let u = cam.cx - cam.fx * d.bearing.tan();
            let w = (cam.fx * 0.5 / d.range).clamp(4.0, cam.width as f64);
            centers.push([u as f32, cam.height as f32 * 0.5]);
            sizes.push([w as f32, (w * 1.5).min(cam.height as f64) as f32]);
            labels.push(format!("{:.2} at {:.1} m", d.score, d.range));
        }
        rec.log(
            "camera/image/detections",
            &rerun::Boxes2D::from_centers_and_sizes(centers, sizes).with_labels(labels),
        )?;
        Ok(())
    }

    /// Decisions, reward increments and the baselines' grids and routes.
    fn trace(&mut self, t: &AgentTrace, obs: &Observation) -> Result<()> {
        let rec = &self.rec;
        for (k, v) in &t.reward_terms {
            let before = self.terms.insert(k.clone(), *v).unwrap_or(0.0);
            let inc = v - before;
            if inc != 0.0 {
                rec.log(format!("reward/{k}"), &rerun::Scalars::single(inc))?;
            }
        }
        if let Some(m) = &t.meta {
            if m.index != self.meta_index {
                self.meta_index = m.index;
                super::rerun_trace::log_meta(rec, m)?;
            }
        }
        if let Some(s) = &t.sub {
            super::rerun_trace::log_sub(rec, s, &self.setup.primitives)?;
        }
        if !t.route.is_empty() {
            let route: Vec<[f32; 3]> = t.route.iter().map(|p| p3(*p, 0.04)).collect();
            rec.log(
                "world/odom/route",
                &rerun::LineStrips3D::new([route]).with_colors([Color::from_rgb(0, 220, 220)]),
            )?;
        }
        if !t.frontiers.is_empty() {
            rec.log(
                "world/odom/frontiers",
                &rerun::Points3D::new(t.frontiers.iter().map(|p| p3(*p, 0.05)))
                    .with_radii([0.15])
                    .with_colors([Color::from_rgb(255, 140, 0)]),
            )?;
        }
        if let Some(g) = &t.grid {
            if self.steps.is_multiple_of(SLOW_EVERY_STEPS) && g.width > 0 && g.height > 0 {
                super::rerun_trace::log_grid(rec, g)?;
            }
        }
        let _ = obs;
        Ok(())
    }

    /// The topological map when it changed.
    fn map(&mut self, agent: &dyn Agent) -> Result<()> {
        let s = agent.summary();
        let Some(json) = &s.topomap_json else {
            return Ok(());
        };
        let subgoal_bits = s
            .subgoals
            .last()
            .map_or(0, |p| p.x.to_bits() ^ p.y.to_bits().rotate_left(1));
        let sig = (s.nodes.len(), s.edges.len(), subgoal_bits);
        if self.map_sig == Some(sig) {
            return Ok(());
        }
        self.map_sig = Some(sig);
        super::rerun_trace::log_map(&self.rec, json, s.subgoals.last().copied())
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

/// A planar pose as a Rerun transform (rotation about z).
pub fn transform(p: Pose2) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(
        [p.x as f32, p.y as f32, 0.0],
        rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(p.theta as f32)),
    )
}
