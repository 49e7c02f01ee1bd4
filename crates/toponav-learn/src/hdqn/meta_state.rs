//! The meta-controller's state vector ([`meta_features`]): the global
//! block ([`MetaGlobal`]), one block per candidate slot, and the fixed
//! random [`Projection`] that compresses each node's feature into its slot.
//! The dimensions are in [`super::features`].

use super::candidates::Candidate;
use super::config::HdqnConfig;
use super::features::{
    fin, meta_slot_dim, squash, target_block, velocity_block, Category, META_DIST_SCALE,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use toponav_core::{Twist, Vec2};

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

/// Scale of the explored-area feature, m^2.
pub const EXPLORED_SCALE_M2: f64 = 200.0;

/// What the meta-controller's global block is made of.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MetaGlobal {
    /// Goal, robot frame, metres.
    pub goal_robot: Vec2,
    /// Measured velocity.
    pub twist: Twist,
    /// `meta_scan_sectors` values from [`sector_ranges`](super::features::sector_ranges).
    pub sectors: Vec<f32>,
    /// Map nodes (0 without the map).
    pub nodes: usize,
    /// Frontier nodes (0 without the map).
    pub frontiers: usize,
    /// Explored area, m^2 (0 without the map); the state holds
    /// `a / (a + 200 m^2)`, not a fraction of the arena, so that it does
    /// not depend on the arena's size.
    pub explored_m2: f64,
    /// Episode time, seconds.
    pub time_s: f64,
    /// Whether the previous option of this episode failed.
    pub last_option_failed: bool,
}

/// The meta-controller's state.
///
/// Global block ([`meta_global_dim`](super::features::meta_global_dim)): goal `d / (d + 10 m)`, `cos`, `sin`;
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
    out.push(squash(g.explored_m2, EXPLORED_SCALE_M2));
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
                out.push(c.line_of_sight as u8 as f32);
                out.push(c.area_visits as f32 / (c.area_visits as f32 + 5.0));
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
}
