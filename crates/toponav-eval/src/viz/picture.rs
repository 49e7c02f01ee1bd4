//! Turning an episode (env + agent summary) into a picture.

use crate::viz::render::{render, save_png, EpisodePicture, NodeStyle, Overlay};
use std::path::Path;
use toponav_core::{AgentSummary, Pose2, Vec2};
use toponav_sim::planner::GridPlanner;
use toponav_sim::Env;

/// The agent's map moved from the odom frame into the world frame.
#[derive(Debug, Clone, Default)]
pub struct WorldOverlay {
    /// Nodes and their styles, world frame.
    pub nodes: Vec<(Vec2, NodeStyle)>,
    /// Edges, world frame.
    pub edges: Vec<(Vec2, Vec2)>,
    /// Subgoal sequence, world frame.
    pub subgoals: Vec<Vec2>,
}

impl WorldOverlay {
    /// Transforms `s` by the odom frame's pose in the world.
    pub fn new(s: &AgentSummary, odom: Pose2) -> Self {
        let style = |k: &str| match k {
            "start" => NodeStyle::Start,
            "goal" => NodeStyle::Goal,
            "subgoal" => NodeStyle::Subgoal,
            "frontier" => NodeStyle::Frontier,
            _ => NodeStyle::Landmark,
        };
        Self {
            nodes: s
                .nodes
                .iter()
                .map(|(p, k)| (odom.transform(*p), style(k)))
                .collect(),
            edges: s
                .edges
                .iter()
                .map(|(a, b)| (odom.transform(*a), odom.transform(*b)))
                .collect(),
            subgoals: s.subgoals.iter().map(|p| odom.transform(*p)).collect(),
        }
    }
}

/// Draws the finished episode of `env` (with the agent's map, if any) to `path`.
pub fn save_episode_png(
    env: &Env,
    summary: &AgentSummary,
    path: &Path,
    max_pixels: u32,
    with_shortest: bool,
) -> std::io::Result<()> {
    let world = env.world();
    let cfg = env.config();
    let Some(pair) = env.pair() else {
        return Ok(());
    };
    let shortest = with_shortest
        .then(|| GridPlanner::for_world(world, cfg).shortest_path(pair.start.position(), pair.goal))
        .flatten();
    let ov = WorldOverlay::new(summary, env.odom_frame().unwrap_or_default());
    let overlay = (!ov.nodes.is_empty() || !ov.subgoals.is_empty()).then_some(Overlay {
        nodes: &ov.nodes,
        edges: &ov.edges,
        subgoals: &ov.subgoals,
    });
    let pic = EpisodePicture {
        world,
        mask: Some(env.free_mask()),
        seen: env.seen(),
        trajectory: env.trajectory(),
        start: pair.start,
        goal: pair.goal,
        goal_radius: cfg.episode.goal_radius,
        shortest_path: shortest.as_deref(),
        overlay,
        robot_radius: cfg.robot.limits.radius,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    save_png(&render(&pic, max_pixels), path)
}
