//! The oracle landmark detector: reads the simulator's landmarks inside the
//! camera's field of view and range (with line of sight), and corrupts them
//! with configurable false negatives, false positives, bearing/range noise and
//! feature noise. It stands in for the CNN detector in tests and fast runs,
//! and produces features of the same fixed length.
//!
//! A landmark's feature is a deterministic function of its *appearance*
//! (class, colour, height, texture), so two landmarks that look alike have
//! nearly the same feature: re-identification is as ambiguous as it is for a
//! camera, which is why `IsNewNode` needs a spatial gate.

pub use crate::config::OracleConfig;
use crate::world::{Appearance, ObjectClass, World};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use toponav_core::{Detection, Detections, Header, Pose2, Vec2};

fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The noise-free appearance feature of a landmark (length `len`), components
/// roughly in [-1, 1]: class one-hot, colour, height, texture, then a
/// pseudo-random projection of those quantities (so nearby appearances give
/// nearby features).
pub fn appearance_feature(a: &Appearance, len: usize) -> Vec<f32> {
    let class = match a.class {
        ObjectClass::Tree => 0,
        ObjectClass::Rock => 1,
        ObjectClass::Structure => 2,
        ObjectClass::Object => 3,
        ObjectClass::Wall => 4,
    };
    let mut base = [0f32; 12];
    base[class] = 1.0;
    base[5] = a.color[0] * 2.0 - 1.0;
    base[6] = a.color[1] * 2.0 - 1.0;
    base[7] = a.color[2] * 2.0 - 1.0;
    base[8] = (a.height / 4.0).min(2.0) - 0.5;
    base[9] = a.texture as f32 / 4.0 - 0.5;
    base[10] = a.texture_scale - 0.5;
    base[11] = 0.5;
    let mut f = vec![0f32; len];
    for (i, v) in f.iter_mut().enumerate() {
        if i < base.len() {
            *v = base[i];
            continue;
        }
        let mut s = 0.0f32;
        for (j, b) in base.iter().enumerate() {
            let h = splitmix((i as u64) << 8 | j as u64);
            let w = (h >> 11) as f32 / (1u64 << 53) as f32 * 2.0 - 1.0;
            s += w * b;
        }
        *v = (s / 2.0).clamp(-1.0, 1.0);
    }
    f
}

/// The oracle detector for one world.
#[derive(Debug, Clone)]
pub struct OracleDetector {
    cfg: OracleConfig,
    features: Vec<Vec<f32>>,
    /// Landmark indices bucketed on a grid of `max_range` cells, so a frame
    /// looks only at landmarks near the robot (row-major, `nx` columns).
    buckets: Vec<Vec<u32>>,
    origin: Vec2,
    nx: usize,
    ny: usize,
}

impl OracleDetector {
    /// Precomputes every landmark's feature.
    pub fn new(world: &World, cfg: &OracleConfig) -> Self {
        let features = world
            .landmarks
            .iter()
            .map(|l| appearance_feature(&l.appearance, cfg.feature_len))
            .collect();
        let cell = cfg.max_range.max(1.0);
        let ext = world.extent();
        let nx = ((ext.x / cell).ceil() as usize).clamp(1, 4096);
        let ny = ((ext.y / cell).ceil() as usize).clamp(1, 4096);
        let mut buckets = vec![Vec::new(); nx * ny];
        for (i, l) in world.landmarks.iter().enumerate() {
            let cx = (((l.position.x - world.min.x) / cell).floor().max(0.0) as usize).min(nx - 1);
            let cy = (((l.position.y - world.min.y) / cell).floor().max(0.0) as usize).min(ny - 1);
            buckets[cy * nx + cx].push(i as u32);
        }
        Self {
            cfg: cfg.clone(),
            features,
            buckets,
            origin: world.min,
            nx,
            ny,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &OracleConfig {
        &self.cfg
    }

    /// Detects from the true pose (world frame) into `out`.
    pub fn detect_into<R: Rng>(
        &self,
        world: &World,
        pose: Pose2,
        header: Header,
        rng: &mut R,
        out: &mut Detections,
    ) {
        out.header = header;
        out.items.clear();
        let half_fov = self.cfg.fov_deg.to_radians() / 2.0;
        let o = pose.position();
        let cell = self.cfg.max_range.max(1.0);
        let cx = ((o.x - self.origin.x) / cell).floor() as isize;
        let cy = ((o.y - self.origin.y) / cell).floor() as isize;
        let mut near: Vec<u32> = Vec::new();
        for y in cy - 1..=cy + 1 {
            for x in cx - 1..=cx + 1 {
                if x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny {
                    near.extend_from_slice(&self.buckets[y as usize * self.nx + x as usize]);
                }
            }
        }
        // Landmark order, as a full scan would visit them (same RNG stream).
        near.sort_unstable();
        for &i in &near {
            let (l, feat) = (&world.landmarks[i as usize], &self.features[i as usize]);
            let rel = pose.inverse_transform(l.position);
            let dist = rel.norm();
            let bearing = rel.angle();
            if dist > self.cfg.max_range || dist < 1e-6 || bearing.abs() > half_fov {
                continue;
            }
            // Line of sight to the landmark's near side.
            let d = (l.position - o) * (1.0 / dist);
            let hit = world.raycast(o, d, dist + 1.0);
            if hit < dist - l.radius - 0.15 {
                continue;
            }
            if rng.random::<f64>() < self.cfg.false_negative {
                continue;
            }
            let range = (hit.min(dist)).max(0.0);
            let nb: f64 = StandardNormal.sample(rng);
            let nr: f64 = StandardNormal.sample(rng);
            let feature = feat
                .iter()
                .map(|&v| {
                    let n: f64 = StandardNormal.sample(rng);
                    v + (n * self.cfg.feature_noise_sd) as f32
                })
                .collect();
            out.items.push(Detection {
                bearing: bearing + nb * self.cfg.bearing_noise_sd,
                range: (range * (1.0 + nr * self.cfg.range_noise_frac)).max(0.05),
                score: (0.6 + 0.4 * rng.random::<f64>()) as f32,
                feature,
            });
        }
        // Spurious detections (Poisson-like: one draw per 0.1 of the rate).
        let mut budget = self.cfg.false_positive_rate;
        while budget > 0.0 {
            let p = budget.min(1.0);
            budget -= 1.0;
            if rng.random::<f64>() >= p {
                continue;
            }
            let bearing = rng.random_range(-half_fov..=half_fov);
            let range = rng.random_range(1.0..self.cfg.max_range.max(1.5));
            let feature = (0..self.cfg.feature_len)
                .map(|_| rng.random_range(-1.0f32..1.0))
                .collect();
            out.items.push(Detection {
                bearing,
                range,
                score: (0.3 + 0.4 * rng.random::<f64>()) as f32,
                feature,
            });
        }
    }
}

/// Where a detection puts its landmark, given the robot pose (any frame).
pub fn detection_position(pose: Pose2, d: &Detection) -> Vec2 {
    pose.transform(Vec2::from_angle(d.bearing) * d.range)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::WorldBuilder;
    use rand::SeedableRng;

    #[test]
    fn sees_in_fov_not_behind_not_occluded() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut b = WorldBuilder::square(20.0);
        b.circle_of(&mut rng, Vec2::new(8.0, 5.0), 0.3, ObjectClass::Tree); // ahead
        b.circle_of(&mut rng, Vec2::new(2.0, 5.0), 0.3, ObjectClass::Tree); // behind
        b.circle_of(&mut rng, Vec2::new(14.0, 5.0), 0.3, ObjectClass::Rock); // occluded by the first
        let w = b.build("t", 0.25, 0.5);
        let cfg = OracleConfig {
            false_negative: 0.0,
            false_positive_rate: 0.0,
            ..Default::default()
        };
        let det = OracleDetector::new(&w, &cfg);
        let mut out = Detections::default();
        det.detect_into(
            &w,
            Pose2::new(5.0, 5.0, 0.0),
            Header::default(),
            &mut rng,
            &mut out,
        );
        assert_eq!(
            out.items.len(),
            1,
            "{:?}",
            out.items
                .iter()
                .map(|d| (d.bearing, d.range))
                .collect::<Vec<_>>()
        );
        let d = &out.items[0];
        assert!(
            d.bearing.abs() < 0.1 && (d.range - 2.7).abs() < 0.4,
            "{} {}",
            d.bearing,
            d.range
        );
        assert_eq!(d.feature.len(), 64);
        let p = detection_position(Pose2::new(5.0, 5.0, 0.0), d);
        assert!(p.dist(Vec2::new(8.0, 5.0)) < 0.6);
    }

    #[test]
    fn alike_landmarks_have_close_features_different_ones_far() {
        let a = Appearance {
            class: ObjectClass::Tree,
            color: [0.2, 0.5, 0.2],
            height: 5.0,
            texture: 1,
            texture_scale: 0.5,
        };
        let b = Appearance {
            color: [0.21, 0.5, 0.2],
            ..a
        };
        let c = Appearance {
            class: ObjectClass::Structure,
            color: [0.8, 0.2, 0.1],
            height: 3.0,
            texture: 3,
            texture_scale: 0.9,
        };
        let d = |x: &[f32], y: &[f32]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q) * (p - q))
                .sum::<f32>()
                .sqrt()
        };
        let (fa, fb, fc) = (
            appearance_feature(&a, 64),
            appearance_feature(&b, 64),
            appearance_feature(&c, 64),
        );
        assert!(
            d(&fa, &fb) < 0.2 * d(&fa, &fc),
            "{} vs {}",
            d(&fa, &fb),
            d(&fa, &fc)
        );
    }
}
