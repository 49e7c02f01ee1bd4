//! Pictures for `render_mode="rgb_array"`: the world from above with the
//! robot's path so far, start, goal and the subgoals of the pending
//! decision, drawn by the same renderer as `episode.png`
//! (`toponav_eval::viz::render`). The episode thread keeps what a picture needs
//! (the path grows by one pose per control step), so a picture can be drawn
//! at a decision without the simulator.

use std::sync::Arc;
use toponav_core::{Pose2, Vec2};
use toponav_eval::viz::render::{render, EpisodePicture, Overlay};
use toponav_sim::world::World;
use toponav_sim::Env;

/// What a picture of the running episode is drawn from.
#[derive(Debug, Clone)]
pub struct FrameState {
    /// Longer side of a picture, pixels.
    pub max_px: u32,
    world: Arc<World>,
    start: Pose2,
    goal: Vec2,
    goal_radius: f64,
    robot_radius: f64,
    /// Odom frame in the world frame.
    odom_frame: Pose2,
    /// Ground-truth poses so far, world frame.
    trajectory: Vec<Pose2>,
}

/// A picture: width, height (pixels) and RGB bytes, row-major.
pub type Frame = (u32, u32, Vec<u8>);

impl FrameState {
    /// The state at the start of `env`'s episode.
    pub fn start(env: &Env, max_px: u32) -> Option<FrameState> {
        let pair = env.pair()?;
        let cfg = env.config();
        Some(FrameState {
            max_px,
            world: env.world().clone(),
            start: pair.start,
            goal: pair.goal,
            goal_radius: cfg.episode.goal_radius,
            robot_radius: cfg.robot.limits.radius,
            odom_frame: env.odom_frame().unwrap_or(pair.start),
            trajectory: env.trajectory().to_vec(),
        })
    }

    /// Adds the pose after one control step.
    pub fn push(&mut self, env: &Env) {
        if let Some(p) = env.true_pose() {
            self.trajectory.push(p);
        }
    }

    /// Draws the picture with `subgoals` (odom frame) marked.
    pub fn draw(&self, subgoals_odom: &[Vec2]) -> Frame {
        let subgoals: Vec<Vec2> = subgoals_odom
            .iter()
            .filter(|p| p.is_finite())
            .map(|p| self.odom_frame.transform(*p))
            .collect();
        let pic = EpisodePicture {
            world: &self.world,
            mask: None,
            seen: &[],
            trajectory: &self.trajectory,
            start: self.start,
            goal: self.goal,
            goal_radius: self.goal_radius,
            shortest_path: None,
            overlay: Some(Overlay {
                nodes: &[],
                edges: &[],
                subgoals: &subgoals,
            }),
            robot_radius: self.robot_radius,
        };
        let pm = render(&pic, self.max_px);
        // Opaque picture: premultiplied RGBA is plain RGBA.
        let rgb = pm
            .data()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        (pm.width(), pm.height(), rgb)
    }
}
