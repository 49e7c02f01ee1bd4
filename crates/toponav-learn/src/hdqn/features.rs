//! State vectors of both levels.
//!
//! Sub-controller `Q(s, a; g)`, [`sub_state_dim`] values:
//! - `scan_sectors` minimum obstacle ranges (scan returns and
//!   non-traversable elevation cells), sector `i` spanning robot-frame
//!   angles `[-pi + i * 2pi/n, -pi + (i + 1) * 2pi/n)`, clipped to
//!   `scan_clip_m` and divided by it (1 = free up to the clip; a sector no
//!   beam covers, or an empty scan, reads 1);
//! - the subgoal in the robot frame: `d / (d + 5 m)`, `min(d, 2 m) / 2 m`
//!   (resolution near the subgoal), `cos`, `sin` of its bearing;
//! - the measured velocity `v / v_max`, `w / w_max` (clamped to `[-2, 2]`).
//!
//! Meta-controller `Q^mu(s, g)`, [`meta_state_dim`] values: a global part
//! and one block per candidate slot (see [`meta_features`], in
//! [`super::meta_state`] with the node-feature [`Projection`]).
//!
//! This file also holds the subgoal [`Category`], the state dimensions and
//! the shared value blocks.
//!
//! Every value is finite whatever the input: non-finite ranges, points,
//! poses, velocities or feature components read as "nothing" (0, or 1 for
//! a free sector).

use super::config::HdqnConfig;
use serde::{Deserialize, Serialize};
use toponav_core::{Twist, Vec2};

pub use super::meta_state::{meta_features, MetaGlobal, Projection};

/// Subgoal categories: the sub-controller's exploration is annealed per
/// category ([`crate::rl::GoalEpsilon`]) and the statistics count options
/// per category.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// The final goal `G_g`.
    Goal,
    /// A landmark node that is not a frontier (or, without the map, a
    /// landmark in the current detections).
    Landmark,
    /// A map node (landmark or subgoal) next to unexplored space.
    Frontier,
    /// A generated subgoal: Algorithm 2's subgoal toward the goal at the
    /// detection range, a free direction, or an earlier generated node that
    /// is no longer a frontier.
    Generated,
}

/// Number of [`Category`] values.
pub const N_CATEGORIES: usize = 4;

impl Category {
    /// All categories, in index order.
    pub const ALL: [Category; N_CATEGORIES] = [
        Category::Goal,
        Category::Landmark,
        Category::Frontier,
        Category::Generated,
    ];

    /// Index `0..N_CATEGORIES`.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Name used in statistics.
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Goal => "goal",
            Category::Landmark => "landmark",
            Category::Frontier => "frontier",
            Category::Generated => "generated",
        }
    }
}

/// Distance squashing scale of the sub-controller's subgoal, metres.
pub const SUB_DIST_SCALE: f64 = 5.0;
/// Distance squashing scale of the meta-controller's positions, metres.
pub const META_DIST_SCALE: f64 = 10.0;
/// Values of the sub-controller's subgoal block.
pub const SUB_TARGET_LEN: usize = 4;
/// Global meta values besides the scan sectors: goal (3), velocity (2),
/// map summary (3: nodes, frontiers, explored area, each squashed so that
/// the state does not depend on the arena's size), time (1), last option
/// failed (1).
pub const META_GLOBAL_FIXED: usize = 10;
/// Per-slot meta values besides the projected feature: valid (1),
/// position (3), `N(l)` (1), `GD(l)` (1), distance to the goal (1),
/// category one-hot (4), frontier (1), edge (3), tried (1), line of
/// sight (1), visits around it (1).
pub const META_SLOT_FIXED: usize = 18;

/// Length of the sub-controller's state.
pub fn sub_state_dim(cfg: &HdqnConfig) -> usize {
    cfg.scan_sectors + SUB_TARGET_LEN + 2
}

/// Length of one meta-controller slot block.
pub fn meta_slot_dim(cfg: &HdqnConfig) -> usize {
    META_SLOT_FIXED + cfg.feature_dims
}

/// Length of the meta-controller's global block.
pub fn meta_global_dim(cfg: &HdqnConfig) -> usize {
    META_GLOBAL_FIXED + cfg.meta_scan_sectors
}

/// Length of the meta-controller's state.
pub fn meta_state_dim(cfg: &HdqnConfig) -> usize {
    meta_global_dim(cfg) + cfg.max_candidates * meta_slot_dim(cfg)
}

pub(super) fn fin(x: f64) -> f32 {
    if x.is_finite() {
        x as f32
    } else {
        0.0
    }
}

/// `d / (d + scale)` in `[0, 1)`, 0 for non-finite or negative `d`.
pub fn squash(d: f64, scale: f64) -> f32 {
    if d.is_finite() && d > 0.0 {
        (d / (d + scale)) as f32
    } else {
        0.0
    }
}

/// Minimum range per sector of robot-frame obstacle `points`, clipped to
/// `clip` and divided by it (see the module documentation).
pub fn sector_ranges(points: &[Vec2], n: usize, clip: f64, out: &mut Vec<f32>) {
    out.clear();
    out.resize(n, 1.0);
    if n == 0 || clip.is_nan() || clip <= 0.0 {
        return;
    }
    let width = std::f64::consts::TAU / n as f64;
    for p in points {
        if !p.is_finite() {
            continue;
        }
        let d = p.norm();
        if d >= clip {
            continue;
        }
        let a = p.y.atan2(p.x) + std::f64::consts::PI;
        let i = ((a / width) as usize).min(n - 1);
        let v = (d / clip) as f32;
        if v < out[i] {
            out[i] = v;
        }
    }
}

/// The robot-frame subgoal block: `d / (d + scale)`, `min(d, 2) / 2`,
/// `cos`, `sin` (bearing 0 at the robot itself; zeros if not finite).
pub fn target_block(t: Vec2, scale: f64) -> [f32; SUB_TARGET_LEN] {
    if !t.is_finite() {
        return [0.0; SUB_TARGET_LEN];
    }
    let d = t.norm();
    let (c, s) = if d > 1e-9 {
        (t.x / d, t.y / d)
    } else {
        (1.0, 0.0)
    };
    [squash(d, scale), (d.min(2.0) / 2.0) as f32, fin(c), fin(s)]
}

/// `v / v_max`, `w / w_max`, clamped to `[-2, 2]`, 0 when not finite.
pub fn velocity_block(t: Twist, v_max: f64, w_max: f64) -> [f32; 2] {
    let f = |x: f64, m: f64| fin((x / m.max(1e-9)).clamp(-2.0, 2.0));
    [f(t.v, v_max), f(t.w, w_max)]
}

/// The sub-controller's state: `sectors` (from [`sector_ranges`]), the
/// robot-frame subgoal and the measured velocity.
pub fn sub_features(
    sectors: &[f32],
    target_robot: Vec2,
    twist: Twist,
    v_max: f64,
    w_max: f64,
    out: &mut Vec<f32>,
) {
    out.clear();
    out.extend(sectors.iter().map(|&x| if x.is_finite() { x } else { 1.0 }));
    out.extend_from_slice(&target_block(target_robot, SUB_DIST_SCALE));
    out.extend_from_slice(&velocity_block(twist, v_max, w_max));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sectors_follow_angles_and_clip() {
        let pts = [
            Vec2::new(1.0, 0.0),
            Vec2::new(-2.5, 0.0),
            Vec2::new(0.0, 9.0),
            Vec2::new(f64::NAN, 1.0),
        ];
        let mut s = Vec::new();
        sector_ranges(&pts, 4, 5.0, &mut s);
        // Sectors: [-pi, -pi/2), [-pi/2, 0), [0, pi/2), [pi/2, pi).
        assert_eq!(s.len(), 4);
        assert!((s[2] - 0.2).abs() < 1e-6, "{s:?}");
        assert!(
            (s[3] - 0.5).abs() < 1e-6 || (s[0] - 0.5).abs() < 1e-6,
            "{s:?}"
        );
        assert_eq!(s[1], 1.0);
        sector_ranges(&[], 3, 5.0, &mut s);
        assert_eq!(s, vec![1.0; 3]);
    }

    #[test]
    fn blocks_are_finite_for_odd_inputs() {
        for t in [
            Vec2::new(0.0, 0.0),
            Vec2::new(f64::NAN, 1.0),
            Vec2::new(1e30, -1e30),
            Vec2::new(f64::INFINITY, 0.0),
        ] {
            assert!(target_block(t, 5.0).iter().all(|x| x.is_finite()));
        }
        let v = velocity_block(Twist::new(f64::NAN, 1e9), 1.0, 2.0);
        assert_eq!(v, [0.0, 2.0]);
    }
}
