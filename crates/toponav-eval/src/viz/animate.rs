//! Animated GIF of one episode: the robot driving and, for map-based
//! methods, the topological map growing as it drives (`toponav run
//! --animate` writes it as `episode.gif`).
//!
//! [`EpisodeAnimator::observe`] is called once per control step (for
//! example from [`crate::runner::run_episode_observed`]). It keeps a light
//! snapshot every `k` steps: the step index (the trajectory so far is read
//! back from the env at the end), the agent's `summary()` nodes, edges and
//! subgoals moved into the world frame, and the step at which each coverage
//! cell was first seen. `k` starts at 1 and doubles (every other snapshot
//! dropped) whenever the snapshots would exceed `max_frames`, so any episode
//! length gives between `max_frames / 2` and `max_frames` evenly spaced
//! frames, the last step always included.
//!
//! [`EpisodeAnimator::save`] draws each frame like `episode.png` (see
//! [`crate::viz::render`]) with a thin elapsed-time bar on top, quantises all
//! frames to one global 255-colour palette (NeuQuant over the first and last
//! frames), and writes only the rectangle that changed since the previous
//! frame, unchanged pixels transparent. Nothing depends on the clock or on
//! hashing order, so the same seed gives the same bytes.

use crate::error::EvalError;
use crate::viz::picture::WorldOverlay;
use crate::viz::render::{render, EpisodePicture, Overlay, View, TRAJECTORY_RGB};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform,
};
use toponav_core::{Agent, Pose2, Vec2};
use toponav_sim::planner::GridPlanner;
use toponav_sim::Env;

/// Palette index left transparent (unchanged pixels of a frame).
const TRANSPARENT: u8 = 255;

/// How an episode is animated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationOptions {
    /// Most frames in the GIF (at least 2).
    pub max_frames: usize,
    /// Longer side of the image, pixels (16 to 4096).
    pub max_pixels: u32,
    /// Delay between frames, hundredths of a second.
    pub frame_delay_cs: u16,
    /// How long the last frame is shown, hundredths of a second.
    pub final_hold_cs: u16,
    /// Draw the shortest path (dashed grey), as `episode.png` does.
    pub with_shortest: bool,
}

impl Default for AnimationOptions {
    /// 150 frames at most, 400 px, 12.5 frames per second, the last frame
    /// held 2 s, with the shortest path.
    fn default() -> Self {
        Self {
            max_frames: 150,
            max_pixels: 400,
            frame_delay_cs: 8,
            final_hold_cs: 200,
            with_shortest: true,
        }
    }
}

/// What [`EpisodeAnimator::save`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GifInfo {
    /// Frames in the GIF.
    pub frames: usize,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Size of the file, bytes.
    pub bytes: usize,
    /// Control steps between two frames (the last frame may be closer).
    pub every_steps: usize,
}

/// The state of the episode at one captured step.
#[derive(Debug, Clone)]
struct Snapshot {
    /// Control step (index into the env's trajectory).
    step: usize,
    /// The agent's map at that step, world frame.
    overlay: WorldOverlay,
}

/// Collects frames of one episode and encodes them as an animated GIF.
#[derive(Debug, Clone)]
pub struct EpisodeAnimator {
    opts: AnimationOptions,
    every: usize,
    snapshots: Vec<Snapshot>,
    /// Step at which each coverage cell was first seen (`u32::MAX`: never).
    first_seen: Vec<u32>,
    done: bool,
}

impl EpisodeAnimator {
    /// A new animator (before the episode's first step).
    pub fn new(opts: AnimationOptions) -> Self {
        let opts = AnimationOptions {
            max_frames: opts.max_frames.max(2),
            max_pixels: opts.max_pixels.clamp(16, 4096),
            ..opts
        };
        Self {
            opts,
            every: 1,
            snapshots: Vec::new(),
            first_seen: Vec::new(),
            done: false,
        }
    }

    /// Records the episode at the current step if it is due; call it once
    /// per control step, after the agent has acted, with `done` true on
    /// the step that ends the episode (later calls are ignored).
    pub fn observe(&mut self, env: &Env, agent: &dyn Agent, done: bool) {
        if self.done {
            return;
        }
        let step = env.trajectory().len().saturating_sub(1);
        self.done = done;
        if !step.is_multiple_of(self.every) && !done {
            return;
        }
        if self.snapshots.last().is_some_and(|s| s.step == step) {
            self.snapshots.pop();
        }
        let seen = env.seen();
        if self.first_seen.len() != seen.len() {
            self.first_seen = vec![u32::MAX; seen.len()];
        }
        let mark = u32::try_from(step).unwrap_or(u32::MAX - 1);
        for (f, &s) in self.first_seen.iter_mut().zip(seen) {
            if s && *f == u32::MAX {
                *f = mark;
            }
        }
        let summary = agent.summary();
        let overlay = WorldOverlay::new(&summary, env.odom_frame().unwrap_or_default());
        self.snapshots.push(Snapshot { step, overlay });
        // One slot stays free for the final step.
        if !done && self.snapshots.len() >= self.opts.max_frames {
            let keep = 2 * self.every;
            self.snapshots.retain(|s| s.step.is_multiple_of(keep));
            self.every = keep;
        }
    }

    /// Frames collected so far.
    pub fn frame_count(&self) -> usize {
        self.snapshots.len()
    }

    /// Control steps between two captured frames at present.
    pub fn every_steps(&self) -> usize {
        self.every
    }

    /// Draws frame `i` (0-based) of the episode still held by `env`; `None`
    /// past the last frame or when `env` has no episode.
    pub fn render_frame(&self, env: &Env, i: usize) -> Option<Pixmap> {
        let shortest = self.shortest(env);
        let mut seen = Vec::new();
        self.draw(env, self.snapshots.get(i)?, shortest.as_deref(), &mut seen)
    }

    /// Encodes every frame as a looping GIF (bytes of the file).
    ///
    /// Errors: [`EvalError::Render`] when no frame was collected, `env`
    /// holds no episode, or the encoder refuses.
    pub fn encode(&self, env: &Env) -> Result<(Vec<u8>, GifInfo), EvalError> {
        let bad = |m: String| EvalError::Render {
            message: format!("animated GIF: {m}"),
        };
        let (Some(first), Some(last)) = (self.snapshots.first(), self.snapshots.last()) else {
            return Err(bad("no frame was collected".into()));
        };
        let shortest = self.shortest(env);
        let mut seen = Vec::new();
        let mut draw = |s: &Snapshot| {
            self.draw(env, s, shortest.as_deref(), &mut seen)
                .ok_or_else(|| bad("the env holds no episode".into()))
        };
        let (a, b) = (draw(first)?, draw(last)?);
        let (w, h) = (a.width(), a.height());
        let mut sample = a.data().to_vec();
        sample.extend_from_slice(b.data());
        let nq = color_quant::NeuQuant::new(10, 255, &sample);
        let mut palette = nq.color_map_rgb();
        palette.resize(3 * 256, 0);
        let mut cache: HashMap<[u8; 3], u8> = HashMap::new();
        let mut out = Vec::new();
        let enc_err = |e: gif::EncodingError| bad(e.to_string());
        let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &palette).map_err(enc_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(enc_err)?;
        let mut prev: Option<Vec<u8>> = None;
        let n = self.snapshots.len();
        for (i, s) in self.snapshots.iter().enumerate() {
            let pm = draw(s)?;
            let idx: Vec<u8> = pm
                .data()
                .chunks_exact(4)
                // Opaque pixels: the alpha byte is 255.
                .map(|p| {
                    *cache
                        .entry([p[0], p[1], p[2]])
                        .or_insert_with(|| nq.index_of(p) as u8)
                })
                .collect();
            let mut frame = delta_frame(prev.as_deref(), &idx, w as usize, h as usize);
            frame.delay = if i + 1 == n {
                self.opts.final_hold_cs
            } else {
                self.opts.frame_delay_cs
            };
            frame.dispose = gif::DisposalMethod::Keep;
            enc.write_frame(&frame).map_err(enc_err)?;
            prev = Some(idx);
        }
        drop(enc);
        let info = GifInfo {
            frames: n,
            width: w,
            height: h,
            bytes: out.len(),
            every_steps: self.every,
        };
        Ok((out, info))
    }

    /// Encodes the GIF and writes it to `path` atomically.
    ///
    /// Errors: those of [`EpisodeAnimator::encode`]; [`EvalError::Io`] if
    /// writing fails.
    pub fn save(&self, env: &Env, path: &Path) -> Result<GifInfo, EvalError> {
        let (bytes, info) = self.encode(env)?;
        crate::io::write_atomic(path, &bytes)?;
        Ok(info)
    }

    fn shortest(&self, env: &Env) -> Option<Vec<Vec2>> {
        let pair = env.pair()?;
        self.opts
            .with_shortest
            .then(|| {
                GridPlanner::for_world(env.world(), env.config())
                    .shortest_path(pair.start.position(), pair.goal)
            })
            .flatten()
    }

    /// One frame: the picture of `episode.png` at step `s.step`, plus the
    /// elapsed-time bar.
    fn draw(
        &self,
        env: &Env,
        s: &Snapshot,
        shortest: Option<&[Vec2]>,
        seen: &mut Vec<bool>,
    ) -> Option<Pixmap> {
        let pair = env.pair()?;
        let cfg = env.config();
        let traj = env.trajectory();
        let step_u32 = u32::try_from(s.step).unwrap_or(u32::MAX - 1);
        seen.clear();
        seen.extend(self.first_seen.iter().map(|&f| f <= step_u32));
        let ov = &s.overlay;
        let overlay = (!ov.nodes.is_empty() || !ov.subgoals.is_empty()).then_some(Overlay {
            nodes: &ov.nodes,
            edges: &ov.edges,
            subgoals: &ov.subgoals,
        });
        let pic = EpisodePicture {
            world: env.world(),
            mask: Some(env.free_mask()),
            seen,
            trajectory: &traj[..(s.step + 1).min(traj.len())],
            start: pair.start,
            goal: pair.goal,
            goal_radius: cfg.episode.goal_radius,
            shortest_path: shortest,
            overlay,
            robot_radius: cfg.robot.limits.radius,
        };
        let mut pm = render(&pic, self.opts.max_pixels);
        let view = View::fit(&pic, self.opts.max_pixels);
        robot_marker(&mut pm, &view, pic.trajectory, cfg.robot.limits.radius);
        let limit = env.stats().time_limit_s;
        let t = s.step as f64 * cfg.robot.limits.dt;
        let frac = if limit > 0.0 { t / limit } else { 1.0 };
        time_bar(&mut pm, frac.clamp(0.0, 1.0) as f32);
        Some(pm)
    }
}

/// The trajectory so far, thicker than a small `episode.png` draws it, and
/// the robot as an orange disc with a heading tick at its head: at a few
/// hundred pixels the picture's own final-pose outline is hard to see.
fn robot_marker(pm: &mut Pixmap, view: &View, traj: &[Pose2], radius: f64) {
    let stroke = |width: f32| Stroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    };
    let u = (view.width.max(view.height) as f32 / 400.0).max(0.25);
    let id = Transform::identity();
    let mut pb = PathBuilder::new();
    let pts = traj.iter().filter(|p| p.is_finite());
    for (i, q) in pts.map(|p| view.to_px(p.position())).enumerate() {
        if i == 0 {
            pb.move_to(q.0, q.1);
        } else {
            pb.line_to(q.0, q.1);
        }
    }
    if let Some(path) = pb.finish() {
        pm.stroke_path(&path, &paint([0, 0, 0]), &stroke(2.8 * u), id, None);
        pm.stroke_path(&path, &paint(TRAJECTORY_RGB), &stroke(1.6 * u), id, None);
    }
    let Some(pose) = traj.iter().rev().find(|q| q.is_finite()) else {
        return;
    };
    let q = view.to_px(pose.position());
    let r = ((radius * view.scale) as f32).clamp(4.5 * u, 1e6);
    if let Some(disc) = PathBuilder::from_circle(q.0, q.1, r) {
        pm.fill_path(&disc, &paint(TRAJECTORY_RGB), FillRule::Winding, id, None);
        pm.stroke_path(&disc, &paint([0, 0, 0]), &stroke(1.2 * u), id, None);
    }
    let (s, c) = pose.theta.sin_cos();
    let mut pb = PathBuilder::new();
    pb.move_to(q.0, q.1);
    pb.line_to(q.0 + 1.8 * r * c as f32, q.1 - 1.8 * r * s as f32);
    if let Some(tick) = pb.finish() {
        pm.stroke_path(&tick, &paint([0, 0, 0]), &stroke(1.5 * u), id, None);
    }
}

/// An opaque anti-aliased paint of colour `rgb`.
fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p
}

/// Elapsed time as a share of the time limit: an orange bar over a grey
/// track in the top margin.
fn time_bar(pm: &mut Pixmap, frac: f32) {
    let w = pm.width() as f32;
    let margin = (pm.width().max(pm.height()) / 40).min(16) as f32;
    let hgt = (margin * 0.4).max(1.0);
    let top = ((margin - hgt) * 0.5).max(0.0);
    let mut fill = |x1: f32, rgb: [u8; 3]| {
        if let Some(r) = Rect::from_xywh(margin, top, x1 - margin, hgt) {
            pm.fill_rect(r, &paint(rgb), Transform::identity(), None);
        }
    };
    fill(w - margin, [215, 215, 215]);
    fill(margin + (w - 2.0 * margin) * frac, TRAJECTORY_RGB);
}

/// The GIF frame that turns `prev` into `cur` (`w` x `h` palette indices):
/// the changed rectangle with unchanged pixels transparent; the whole image
/// when there is no previous frame; one transparent pixel when nothing
/// changed.
fn delta_frame(prev: Option<&[u8]>, cur: &[u8], w: usize, h: usize) -> gif::Frame<'static> {
    let full = |buf: Vec<u8>, left: usize, top: usize, fw: usize, fh: usize| gif::Frame {
        left: left as u16,
        top: top as u16,
        width: fw as u16,
        height: fh as u16,
        buffer: Cow::Owned(buf),
        transparent: Some(TRANSPARENT),
        ..gif::Frame::default()
    };
    let Some(prev) = prev else {
        return full(cur.to_vec(), 0, 0, w, h);
    };
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for (k, (a, b)) in prev.iter().zip(cur).enumerate() {
        if a != b {
            let (x, y) = (k % w, k / w);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x + 1), y0.min(y), y1.max(y + 1));
        }
    }
    if x0 >= x1 {
        return full(vec![TRANSPARENT], 0, 0, 1, 1);
    }
    let mut buf = Vec::with_capacity((x1 - x0) * (y1 - y0));
    for y in y0..y1 {
        let row = y * w + x0..y * w + x1;
        let pairs = prev[row.clone()].iter().zip(&cur[row]);
        buf.extend(pairs.map(|(a, &b)| if *a == b { TRANSPARENT } else { b }));
    }
    full(buf, x0, y0, x1 - x0, y1 - y0)
}
