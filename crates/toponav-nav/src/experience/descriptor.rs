//! Place descriptors: what the experience-based baselines (`placenav`,
//! `ving`, `ltvn`) compare to recognise a place.
//!
//! A descriptor has two parts, both from sensors every method here has:
//! - a **range ring key** of the LiDAR scan: the fraction of valid beams
//!   whose return falls in each of [`RINGS`] rings of [`RING_M`] metres,
//!   plus one bin for beams with no return (`+inf`). It does not depend on
//!   the heading, so a place passed in the other direction still matches
//!   (as the ring key of Scan Context, Kim and Kim 2018);
//! - the mean of the L2-normalised `f_ROI` features of the landmark
//!   detections (the detector TopoNav uses), itself normalised: a
//!   bag-of-landmarks appearance vector, empty when nothing is detected.

use toponav_core::{Detection, LaserScan};

/// Number of range rings.
pub const RINGS: usize = 8;
/// Width of one ring, metres (rings cover `0 .. RINGS * RING_M`).
pub const RING_M: f32 = 1.0;

/// Appearance of one place.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlaceDescriptor {
    /// Fraction of valid beams per range ring, then the no-return fraction
    /// (`RINGS + 1` values summing to 1, or all 0 for a scan without a
    /// single valid beam).
    pub ring: Vec<f32>,
    /// Unit-norm mean of the detections' `f_ROI` features (empty: no
    /// detections).
    pub feature: Vec<f32>,
}

impl PlaceDescriptor {
    /// The descriptor of a scan and the detections seen with it.
    pub fn new(scan: &LaserScan, detections: &[Detection]) -> Self {
        let mut ring = vec![0f32; RINGS + 1];
        let mut n = 0usize;
        for &r in &scan.ranges {
            if r == f32::INFINITY {
                ring[RINGS] += 1.0;
                n += 1;
            } else if scan.is_return(r) {
                let k = ((r / RING_M) as usize).min(RINGS);
                ring[k] += 1.0;
                n += 1;
            }
        }
        if n > 0 {
            ring.iter_mut().for_each(|v| *v /= n as f32);
        }
        let dim = detections.first().map_or(0, |d| d.feature.len());
        let mut feature = vec![0f32; dim];
        for d in detections.iter().filter(|d| d.feature.len() == dim) {
            let norm = d.feature.iter().map(|v| v * v).sum::<f32>().sqrt();
            if norm.is_finite() && norm > 0.0 {
                feature
                    .iter_mut()
                    .zip(&d.feature)
                    .for_each(|(f, v)| *f += v / norm);
            }
        }
        let norm = feature.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm.is_finite() && norm > 0.0 {
            feature.iter_mut().for_each(|v| *v /= norm);
        } else {
            feature.clear();
        }
        Self { ring, feature }
    }

    /// Half the L1 distance between the ring keys, in `[0, 1]`.
    pub fn ring_distance(&self, o: &PlaceDescriptor) -> f64 {
        if self.ring.len() != o.ring.len() {
            return 1.0;
        }
        0.5 * self
            .ring
            .iter()
            .zip(&o.ring)
            .map(|(a, b)| (a - b).abs() as f64)
            .sum::<f64>()
    }

    /// Cosine distance `(1 - cos) / 2` of the landmark features, in `[0, 1]`:
    /// 0.5 when either place has no detections (no evidence either way).
    pub fn feature_distance(&self, o: &PlaceDescriptor) -> f64 {
        if self.feature.is_empty() || o.feature.is_empty() || self.feature.len() != o.feature.len()
        {
            return 0.5;
        }
        let c: f64 = self
            .feature
            .iter()
            .zip(&o.feature)
            .map(|(a, b)| (*a as f64) * (*b as f64))
            .sum();
        ((1.0 - c.clamp(-1.0, 1.0)) * 0.5).clamp(0.0, 1.0)
    }

    /// Appearance distance in `[0, 1]`: the mean of the ring and feature
    /// distances.
    pub fn distance(&self, o: &PlaceDescriptor) -> f64 {
        0.5 * (self.ring_distance(o) + self.feature_distance(o))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(ranges: Vec<f32>) -> LaserScan {
        LaserScan {
            range_min: 0.1,
            range_max: 20.0,
            angle_increment: std::f64::consts::TAU / ranges.len() as f64,
            ranges,
            ..LaserScan::default()
        }
    }

    fn det(f: Vec<f32>) -> Detection {
        Detection {
            feature: f,
            ..Detection::default()
        }
    }

    #[test]
    fn ring_key_ignores_heading_and_separates_places() {
        let a = PlaceDescriptor::new(&scan(vec![1.5, 2.5, f32::INFINITY, 6.5]), &[]);
        let rotated = PlaceDescriptor::new(&scan(vec![6.5, 1.5, 2.5, f32::INFINITY]), &[]);
        let other = PlaceDescriptor::new(&scan(vec![0.5, 0.5, 0.5, 0.5]), &[]);
        assert_eq!(a.ring_distance(&rotated), 0.0);
        assert!((a.ring_distance(&other) - 1.0).abs() < 1e-6);
        assert!((a.ring.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        // NaN and -inf beams are not counted.
        let noisy = PlaceDescriptor::new(&scan(vec![1.5, f32::NAN, 2.5, f32::NEG_INFINITY]), &[]);
        assert!((noisy.ring[1] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn features_are_a_normalised_bag_of_landmarks() {
        let s = scan(vec![1.0; 4]);
        let a = PlaceDescriptor::new(&s, &[det(vec![2.0, 0.0]), det(vec![0.0, 1.0])]);
        let b = PlaceDescriptor::new(&s, &[det(vec![0.0, 3.0]), det(vec![1.0, 0.0])]);
        let c = PlaceDescriptor::new(&s, &[det(vec![-1.0, -1.0])]);
        let none = PlaceDescriptor::new(&s, &[]);
        assert!(a.feature_distance(&b) < 1e-6);
        assert!((a.feature_distance(&c) - 1.0).abs() < 1e-6);
        assert_eq!(a.feature_distance(&none), 0.5);
        assert!(none.feature.is_empty());
        assert!(a.distance(&c) > a.distance(&b));
    }
}
