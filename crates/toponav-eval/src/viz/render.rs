//! Top-down pictures of an episode, drawn like a paper figure.
//!
//! Layers, bottom to top: ground, hill shading (steep cells hatched red), the
//! seen area (blue tint), occupancy-map cells, obstacles, the arena outline,
//! the topological graph overlay (paper Fig. 2: green dots are nodes, red lines
//! are edges), the shortest path (dashed grey), the trajectory (orange on
//! black), subgoals (magenta crosses), the start (green disc with a heading
//! tick), the goal (red diamond and goal circle) and a scale bar. The world's
//! y axis points up in the image. Raster layers are written pixel by pixel;
//! non-finite points are skipped, so bad data never panics.

use std::path::Path;
use tiny_skia::{PathBuilder, Pixmap, Rect, StrokeDash};
use toponav_core::{Pose2, Vec2};
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::{ObjectClass, World};

mod layers;
mod view;

use layers::*;
pub use view::View;

/// Largest image side drawn, pixels, whatever `max_pixels` asks for.
pub const MAX_SIDE: u32 = 8192;
/// Ground colour inside the arena (sRGB).
pub const GROUND_RGB: [u8; 3] = [244, 241, 232];
/// Walls, obstacles without a landmark and blocked map cells (sRGB).
pub const WALL_RGB: [u8; 3] = [70, 70, 74];
/// Goal marker (sRGB).
pub const GOAL_RGB: [u8; 3] = [220, 30, 30];
/// Trajectory line (sRGB).
pub const TRAJECTORY_RGB: [u8; 3] = [240, 125, 20];
/// Start marker and graph nodes (sRGB).
pub const NODE_RGB: [u8; 3] = [30, 160, 60];
const PAPER: [u8; 3] = [255, 255, 255];
const BLACK: [u8; 3] = [0, 0, 0];
const HILL: [u8; 3] = [150, 112, 70];
const STEEP: [u8; 3] = [200, 60, 40];
const SEEN: [u8; 3] = [70, 130, 230];
const MAGENTA: [u8; 3] = [200, 0, 200];

/// How a graph node is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeStyle {
    /// A landmark node: green dot.
    Landmark,
    /// A subgoal node: larger green dot, black rim.
    Subgoal,
    /// A frontier node: hollow teal ring.
    Frontier,
    /// The start node: green square.
    Start,
    /// The goal node: red square.
    Goal,
}

/// The agent's topological graph and plan, world frame, metres.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overlay<'a> {
    /// Node positions and styles, world frame, metres.
    pub nodes: &'a [(Vec2, NodeStyle)],
    /// Edges as (from, to), world frame, metres.
    pub edges: &'a [(Vec2, Vec2)],
    /// Subgoal sequence, world frame, metres.
    pub subgoals: &'a [Vec2],
}

/// Everything one picture shows.
#[derive(Debug, Clone, Copy)]
pub struct EpisodePicture<'a> {
    /// The world.
    pub world: &'a World,
    /// Coverage grid, giving the geometry of `seen`.
    pub mask: Option<&'a FreeMask>,
    /// Seen flags on the `mask` grid (row-major), drawn as a blue tint; may
    /// be empty.
    pub seen: &'a [bool],
    /// Robot poses, world frame (metres, radians).
    pub trajectory: &'a [Pose2],
    /// Start pose, world frame.
    pub start: Pose2,
    /// Goal position, world frame, metres.
    pub goal: Vec2,
    /// Goal radius, metres.
    pub goal_radius: f64,
    /// Shortest path, world frame, metres.
    pub shortest_path: Option<&'a [Vec2]>,
    /// Graph overlay.
    pub overlay: Option<Overlay<'a>>,
    /// Robot radius, metres (start disc and final footprint).
    pub robot_radius: f64,
}

/// Fill colour of an obstacle: its landmark's appearance colour (used as
/// sRGB), [`WALL_RGB`] for walls and obstacles without a landmark.
pub fn obstacle_rgb(world: &World, landmark: Option<u32>) -> [u8; 3] {
    match landmark.and_then(|i| world.landmarks.get(i as usize)) {
        Some(l) if l.appearance.class != ObjectClass::Wall => l
            .appearance
            .color
            .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8),
        _ => WALL_RGB,
    }
}

/// Draws the picture; the longer side is `max_pixels` (see [`View::fit`]).
pub fn render(p: &EpisodePicture, max_pixels: u32) -> Pixmap {
    let view = View::fit(p, max_pixels);
    let mut pm = Pixmap::new(view.width, view.height).expect("sides are in 1..=MAX_SIDE");
    raster(&mut pm, &view, p);
    let u = (view.width.max(view.height) as f32 / 800.0).clamp(0.4, 3.0);
    let mut d = Draw { pm, view, u };
    d.obstacles(p.world);
    let (a, b) = (d.view.to_px(d.view.min), d.view.to_px(d.view.max));
    if let Some(r) = Rect::from_ltrb(a.0, b.1, b.0, a.1) {
        d.stroke(PathBuilder::from_rect(r), BLACK, 255, 1.5 * u, None);
    }
    if let Some(o) = &p.overlay {
        for &(s, e) in o.edges {
            d.polyline([s, e].into_iter(), GOAL_RGB, 220, 1.2 * u, None);
        }
        for &(q, style) in o.nodes {
            d.node(q, style);
        }
    }
    if let Some(path) = p.shortest_path {
        let dash = StrokeDash::new(vec![6.0 * u, 4.0 * u], 0.0);
        d.polyline(path.iter().copied(), [110, 110, 110], 255, 1.5 * u, dash);
    }
    let traj = p.trajectory.iter().map(Pose2::position);
    d.polyline(traj.clone(), BLACK, 255, 3.5 * u, None);
    d.polyline(traj, TRAJECTORY_RGB, 255, 2.0 * u, None);
    if let Some(last) = p.trajectory.iter().rev().find(|q| q.is_finite()) {
        d.robot(*last, p.robot_radius, None);
    }
    for &s in p.overlay.iter().flat_map(|o| o.subgoals) {
        d.cross(s);
    }
    d.robot(p.start, p.robot_radius, Some(NODE_RGB));
    d.goal(p.goal, p.goal_radius);
    d.scale_bar();
    d.pm
}

/// Writes `pixmap` as a PNG to `path` atomically
/// ([`toponav_core::fsutil::write_atomic`]: temporary file, fsync, rename,
/// fsync of the folder).
pub fn save_png(pixmap: &Pixmap, path: &Path) -> std::io::Result<()> {
    let bytes = pixmap.encode_png().map_err(std::io::Error::other)?;
    toponav_core::fsutil::write_atomic(path, &bytes)
}
