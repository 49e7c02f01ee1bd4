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
//! and one block per candidate slot (see [`meta_features`]).
//!
//! Every value is finite whatever the input: non-finite ranges, points,
//! poses, velocities or feature components read as "nothing" (0, or 1 for
//! a free sector).

use super::candidates::Candidate;
use super::config::HdqnConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use toponav_core::{Twist, Vec2};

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
/// map summary (3), time (1), last option failed (1).
pub const META_GLOBAL_FIXED: usize = 10;
/// Per-slot meta values besides the projected feature: valid (1),
/// position (3), `N(l)` (1), `GD(l)` (1), distance to the goal (1),
/// category one-hot (4), frontier (1), edge (3), tried (1).
pub const META_SLOT_FIXED: usize = 16;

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

fn fin(x: f64) -> f32 {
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

/// A fixed Gaussian random projection of node features (see
/// [`HdqnConfig::feature_dims`]): `y = P f / |f|`, `P` of `dims x input`
/// entries drawn from `N(0, 1/dims)`, so `|y| ~ 1` for any non-zero `f`.
/// Components are clamped to `[-4, 4]`; non-finite inputs count as 0; a
/// shorter feature is zero-padded, a longer one truncated.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// Input length (the map's `feature_len`).
    pub input: usize,
    /// Output length.
    pub dims: usize,
    /// Row-major `dims x input`.
    pub matrix: Vec<f32>,
}

impl Projection {
    /// The projection for `input`-long features to `dims`, from `seed`.
    pub fn new(input: usize, dims: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let s = 1.0 / (dims.max(1) as f64).sqrt();
        let matrix = (0..input * dims)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                (z * s) as f32
            })
            .collect();
        Self {
            input,
            dims,
            matrix,
        }
    }

    /// Appends the `dims` projected values of `f` to `out` (zeros for an
    /// empty or all-zero feature).
    pub fn project_into(&self, f: &[f32], out: &mut Vec<f32>) {
        let clean = |x: f32| if x.is_finite() { x as f64 } else { 0.0 };
        let n = f.len().min(self.input);
        let norm = f[..n].iter().map(|&x| clean(x).powi(2)).sum::<f64>().sqrt();
        if norm < 1e-9 {
            out.extend(std::iter::repeat_n(0.0, self.dims));
            return;
        }
        for r in 0..self.dims {
            let row = &self.matrix[r * self.input..r * self.input + n];
            let y: f64 = row
                .iter()
                .zip(&f[..n])
                .map(|(&p, &x)| p as f64 * clean(x))
                .sum::<f64>()
                / norm;
            out.push(fin(y.clamp(-4.0, 4.0)));
        }
    }
}

/// What the meta-controller's global block is made of.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MetaGlobal {
    /// Goal, robot frame, metres.
    pub goal_robot: Vec2,
    /// Measured velocity.
    pub twist: Twist,
    /// `meta_scan_sectors` values from [`sector_ranges`].
    pub sectors: Vec<f32>,
    /// Map nodes (0 without the map).
    pub nodes: usize,
    /// Frontier nodes (0 without the map).
    pub frontiers: usize,
    /// Explored area over the environment's area, `[0, 1]` (0 without the map).
    pub explored_fraction: f64,
    /// Episode time, seconds.
    pub time_s: f64,
    /// Whether the previous option of this episode failed.
    pub last_option_failed: bool,
}

/// The meta-controller's state.
///
/// Global block ([`meta_global_dim`]): goal `d / (d + 10 m)`, `cos`, `sin`;
/// velocity (as the sub-controller's); `meta_scan_sectors` sector ranges;
/// `nodes / (nodes + 20)`, `frontiers / (frontiers + 10)`, explored
/// fraction; `t / (t + 60 s)`; last option failed (0/1).
///
/// Slot block ([`meta_slot_dim`]) per candidate, zeros for an empty slot:
/// valid (1); position in the robot frame `d / (d + 10 m)`, `cos`, `sin`;
/// `N(l)`; `GD(l)`; the candidate's distance to the goal `/ (+ 10 m)`;
/// category one-hot (goal, landmark, frontier, generated); frontier flag;
/// edge from the last reached node: exists, `(successes + 1) / (attempts
/// + 2)`, blocked; tried this episode (for the goal: an option toward it
/// failed; its `N` counts those failures as visits); the projected feature.
#[allow(clippy::too_many_arguments)]
pub fn meta_features(
    g: &MetaGlobal,
    cands: &[Candidate],
    robot: toponav_core::Pose2,
    goal: Vec2,
    cfg: &HdqnConfig,
    v_max: f64,
    w_max: f64,
    proj: &Projection,
    out: &mut Vec<f32>,
) {
    out.clear();
    let tb = target_block(g.goal_robot, META_DIST_SCALE);
    out.extend_from_slice(&[tb[0], tb[2], tb[3]]);
    out.extend_from_slice(&velocity_block(g.twist, v_max, w_max));
    let ns = cfg.meta_scan_sectors;
    out.extend((0..ns).map(|i| {
        g.sectors
            .get(i)
            .copied()
            .filter(|x| x.is_finite())
            .unwrap_or(1.0)
    }));
    out.push(g.nodes as f32 / (g.nodes as f32 + 20.0));
    out.push(g.frontiers as f32 / (g.frontiers as f32 + 10.0));
    out.push(fin(g.explored_fraction.clamp(0.0, 1.0)));
    out.push(squash(g.time_s, 60.0));
    out.push(g.last_option_failed as u8 as f32);
    let slot = meta_slot_dim(cfg);
    for k in 0..cfg.max_candidates {
        let start = out.len();
        match cands.get(k) {
            None => out.extend(std::iter::repeat_n(0.0, slot)),
            Some(c) => {
                out.push(1.0);
                let rel = if robot.is_finite() {
                    robot.inverse_transform(c.anchor)
                } else {
                    Vec2::new(f64::NAN, 0.0)
                };
                let tb = target_block(rel, META_DIST_SCALE);
                out.extend_from_slice(&[tb[0], tb[2], tb[3]]);
                out.push(fin(c.novelty));
                out.push(fin(c.goal_directedness));
                out.push(squash(c.anchor.dist(goal), META_DIST_SCALE));
                for cat in Category::ALL {
                    out.push((c.category == cat) as u8 as f32);
                }
                out.push(c.frontier as u8 as f32);
                match c.edge {
                    Some(e) => {
                        out.push(1.0);
                        out.push((e.successes as f32 + 1.0) / (e.attempts as f32 + 2.0));
                        out.push(!e.traversable as u8 as f32);
                    }
                    None => out.extend_from_slice(&[0.0, 0.0, 0.0]),
                }
                out.push(c.tried as u8 as f32);
                proj.project_into(&c.feature, out);
            }
        }
        debug_assert_eq!(out.len() - start, slot);
    }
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
    fn projection_keeps_unit_scale_and_handles_odd_features() {
        let p = Projection::new(64, 8, 7);
        let mut out = Vec::new();
        let f: Vec<f32> = (0..64).map(|i| (i as f32 * 0.37).sin()).collect();
        p.project_into(&f, &mut out);
        let n: f32 = out.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!(n > 0.3 && n < 3.0, "{n}");
        // Scale invariance.
        let f2: Vec<f32> = f.iter().map(|x| 10.0 * x).collect();
        let mut out2 = Vec::new();
        p.project_into(&f2, &mut out2);
        for (a, b) in out.iter().zip(&out2) {
            assert!((a - b).abs() < 1e-5);
        }
        out.clear();
        p.project_into(&[], &mut out);
        p.project_into(&[f32::NAN; 3], &mut out);
        p.project_into(&vec![1.0; 100], &mut out);
        assert_eq!(out.len(), 24);
        assert!(out.iter().all(|x| x.is_finite()));
        assert_eq!(Projection::new(64, 8, 7), p, "deterministic");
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
