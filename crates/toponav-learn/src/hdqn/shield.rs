//! The DWA as a safety shield over the motion primitives.
//!
//! Each primitive `(v, w)` is rolled out from the measured velocity: the
//! command is approached under the DWA's acceleration limits (`acc_v`,
//! `acc_w`) and the resulting unicycle arcs are integrated every
//! `sim_granularity` over the DWA's `sim_time` (1.5 s by default, at least
//! the braking time, so a collision-free rollout also proves the robot can
//! stop). The DWA's own obstacle check ([`ObstacleCritic`]: footprint plus
//! safety margin against every obstacle point, with its escape rule when
//! the robot is already inside the margin) accepts or masks it. When all
//! are masked, the primitive whose rollout keeps the largest clearance is
//! the one allowed.

use toponav_core::{Pose2, Twist, Vec2};
use toponav_nav::dwa::{arc_pose, Critic, DwaContext, ObstacleCritic, PointGrid, Trajectory};
use toponav_nav::DwaConfig;

/// Clearance beyond which the fallback ranking stops caring, metres.
const FALLBACK_REACH: f64 = 5.0;

/// What the shield decided for one set of obstacle points.
#[derive(Debug, Clone, PartialEq)]
pub struct ShieldVerdict {
    /// One flag per primitive: `true` = allowed. At least one is allowed.
    pub allowed: Vec<bool>,
    /// Whether the obstacle check rejected every primitive (then only the
    /// largest-clearance one is allowed).
    pub all_masked: bool,
    /// Primitives the obstacle check rejected.
    pub masked: usize,
}

/// Rollouts and obstacle check of the primitives.
#[derive(Debug, Clone)]
pub struct Shield {
    cfg: DwaConfig,
    critic: ObstacleCritic,
    grid: PointGrid,
    rollouts: Vec<Vec<Pose2>>,
    step: f64,
}

impl Shield {
    /// A shield with the DWA settings `cfg` (validated by the caller).
    pub fn new(cfg: DwaConfig) -> Self {
        let n = (cfg.sim_time / cfg.sim_granularity).ceil().max(1.0) as usize;
        let step = cfg.sim_time / n as f64;
        Self {
            critic: ObstacleCritic::new(1.0),
            grid: PointGrid::new(),
            rollouts: Vec::new(),
            step,
            cfg,
        }
    }

    /// The DWA settings.
    pub fn config(&self) -> &DwaConfig {
        &self.cfg
    }

    /// Poses (robot frame) of the primitive `target` rolled out from the
    /// velocity `current` (see the module documentation), into `out`.
    pub fn rollout(&self, current: Twist, target: Twist, out: &mut Vec<Pose2>) {
        out.clear();
        let n = (self.cfg.sim_time / self.step).round().max(1.0) as usize;
        let h = self.step;
        let (dv, dw) = (self.cfg.limits.acc_v * h, self.cfg.limits.acc_w * h);
        let clean = |x: f64| if x.is_finite() { x } else { 0.0 };
        let (mut v, mut w) = (clean(current.v), clean(current.w));
        let mut pose = Pose2::default();
        for _ in 0..n {
            v += (target.v - v).clamp(-dv, dv);
            w += (target.w - w).clamp(-dw, dw);
            pose = pose.compose(&arc_pose(v, w, h));
            out.push(pose);
        }
    }

    /// Checks every primitive against `obstacles` (robot frame).
    pub fn check(
        &mut self,
        current: Twist,
        primitives: &[[f64; 2]],
        obstacles: &[Vec2],
    ) -> ShieldVerdict {
        let mut rollouts = std::mem::take(&mut self.rollouts);
        rollouts.resize_with(primitives.len(), Vec::new);
        let (mut lo, mut hi) = (Vec2::default(), Vec2::default());
        for (r, p) in rollouts.iter_mut().zip(primitives) {
            self.rollout(current, Twist::new(p[0], p[1]), r);
            for q in r.iter() {
                lo = Vec2::new(lo.x.min(q.x), lo.y.min(q.y));
                hi = Vec2::new(hi.x.max(q.x), hi.y.max(q.y));
            }
        }
        let mut ctx = DwaContext::new(obstacles, Vec2::new(1.0, 0.0), current, &self.cfg);
        ctx.pose_bounds = (lo, hi);
        self.critic.prepare(&ctx);
        let allowed: Vec<bool> = rollouts
            .iter()
            .zip(primitives)
            .map(|(r, p)| {
                let t = Trajectory::new(Twist::new(p[0], p[1]), r, self.step);
                self.critic.score(&t, &ctx).is_some()
            })
            .collect();
        let masked = allowed.iter().filter(|&&a| !a).count();
        let verdict = if masked < primitives.len() {
            ShieldVerdict {
                allowed,
                all_masked: false,
                masked,
            }
        } else {
            let far = Vec2::new(lo.x.abs().max(hi.x.abs()), lo.y.abs().max(hi.y.abs())).norm();
            self.grid
                .rebuild(obstacles, Vec2::default(), far + FALLBACK_REACH, 0.25);
            // Safest: the rollout that stays clear of the reject distance
            // longest, then the one that touches latest, then the one of
            // largest clearance.
            let (reject, touch) = (self.cfg.reject_distance(), self.cfg.limits.radius);
            let rank = |r: &[Pose2]| {
                let (mut first_bad, mut first_touch) = (r.len(), r.len());
                let mut min_c = FALLBACK_REACH;
                for (k, q) in r.iter().enumerate() {
                    let c = self
                        .grid
                        .nearest_within(q.position(), FALLBACK_REACH)
                        .unwrap_or(FALLBACK_REACH);
                    if c < reject && first_bad == r.len() {
                        first_bad = k;
                    }
                    if c < touch && first_touch == r.len() {
                        first_touch = k;
                    }
                    min_c = min_c.min(c);
                }
                (first_bad, first_touch, min_c)
            };
            let mut best = 0;
            let mut best_rank = (0usize, 0usize, f64::NEG_INFINITY);
            for (i, r) in rollouts.iter().enumerate() {
                let k = rank(r);
                let better = (k.0, k.1) > (best_rank.0, best_rank.1)
                    || ((k.0, k.1) == (best_rank.0, best_rank.1) && k.2 > best_rank.2);
                if better {
                    best_rank = k;
                    best = i;
                }
            }
            let mut allowed = vec![false; primitives.len()];
            if !allowed.is_empty() {
                allowed[best] = true;
            }
            ShieldVerdict {
                allowed,
                all_masked: true,
                masked,
            }
        };
        self.rollouts = rollouts;
        verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdqn::config::default_primitives;

    #[test]
    fn rollout_ramps_under_the_acceleration_limits() {
        let s = Shield::new(DwaConfig::default());
        let mut poses = Vec::new();
        s.rollout(Twist::ZERO, Twist::new(0.8, 0.0), &mut poses);
        assert_eq!(poses.len(), 15);
        // 1 m/s^2 from rest: 0.1, 0.2, ... 0.8 then constant; x = sum v h.
        let x: f64 = (1..=15).map(|k| (0.1 * k as f64).min(0.8) * 0.1).sum();
        let end = poses.last().unwrap();
        assert!(
            (end.x - x).abs() < 1e-9 && end.y.abs() < 1e-12,
            "{end:?} vs {x}"
        );
        // Turning in place from 0.5 m/s forward still drifts forward while braking.
        s.rollout(Twist::new(0.5, 0.0), Twist::new(0.0, 1.2), &mut poses);
        assert!(poses.last().unwrap().position().norm() > 0.05);
    }

    #[test]
    fn masks_driving_into_a_wall_and_not_turning_away() {
        let mut s = Shield::new(DwaConfig::default());
        let prims = default_primitives();
        // Wall 0.8 m ahead, 3 m wide; robot moving forward at 0.6 m/s.
        let wall: Vec<Vec2> = (-75..=75)
            .map(|i| Vec2::new(0.8, i as f64 * 0.02))
            .collect();
        let v = s.check(Twist::new(0.6, 0.0), &prims, &wall);
        assert!(!v.allowed[0], "forward fast into the wall must be masked");
        assert!(!v.all_masked);
        // Turning in place from a crawl is fine.
        let v = s.check(Twist::new(0.1, 0.0), &prims, &wall);
        assert!(!v.allowed[0]);
        assert!(v.allowed[5] && v.allowed[6], "{:?}", v.allowed);
        // Nothing around: everything allowed.
        let v = s.check(Twist::ZERO, &prims, &[]);
        assert!(v.allowed.iter().all(|&a| a) && v.masked == 0);
        // An obstacle on the right: arcs right masked, arcs left not.
        let post: Vec<Vec2> = (0..40)
            .map(|i| Vec2::new(0.7, -0.45) + Vec2::from_angle(i as f64 * 0.157) * 0.1)
            .collect();
        let v = s.check(Twist::new(0.5, 0.0), &prims, &post);
        assert!(!v.allowed[2], "{:?}", v.allowed);
        assert!(v.allowed[1], "{:?}", v.allowed);
    }

    #[test]
    fn boxed_in_the_safest_primitive_is_allowed() {
        let mut s = Shield::new(DwaConfig::default());
        let prims = default_primitives();
        // Fast toward a wall right ahead: even braking at once (while
        // turning) ends inside the margin, so every rollout is masked; the
        // fallback keeps one allowed: a turn in place, the only ones that
        // never touch the wall.
        let wall: Vec<Vec2> = (-100..=100)
            .map(|i| Vec2::new(0.6, i as f64 * 0.02))
            .collect();
        let v = s.check(Twist::new(0.8, 0.0), &prims, &wall);
        assert!(v.all_masked);
        assert_eq!(v.allowed.iter().filter(|&&a| a).count(), 1);
        assert!(v.allowed[5] || v.allowed[6], "{:?}", v.allowed);
    }
}
