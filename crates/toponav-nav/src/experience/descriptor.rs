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
//!
//! `placenav` adds a third part, a **learned global descriptor** of the
//! camera frame ([`PlaceDescriptor::code`], from a
//! [`crate::experience::PlaceEncoder`]; PlaceNav's place-recognition
//! network): when both places carry one, it replaces the landmark features
//! in [`PlaceDescriptor::distance`]. `ving` and `ltvn` never set it.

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
    /// Unit-norm learned descriptor of the camera frame (empty: none; only
    /// `placenav` with `experience.place_descriptor = "learned"` sets it).
    pub code: Vec<f32>,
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
        Self {
            ring,
            feature,
            code: Vec::new(),
        }
    }

    /// This descriptor with the learned camera descriptor `code` (unit
    /// norm; empty leaves it without one).
    pub fn with_code(mut self, code: Vec<f32>) -> Self {
        self.code = code;
        self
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

    /// Cosine distance `(1 - cos) / 2` of the learned camera descriptors, in
    /// `[0, 1]`; `None` unless both places carry one of the same length.
    pub fn code_distance(&self, o: &PlaceDescriptor) -> Option<f64> {
        if self.code.is_empty() || self.code.len() != o.code.len() {
            return None;
        }
        let c: f64 = self
            .code
            .iter()
            .zip(&o.code)
            .map(|(a, b)| (*a as f64) * (*b as f64))
            .sum();
        c.is_finite()
            .then(|| ((1.0 - c.clamp(-1.0, 1.0)) * 0.5).clamp(0.0, 1.0))
    }

    /// Appearance distance in `[0, 1]`: the mean of the ring distance and
    /// the learned code distance when both places carry a code, else of the
    /// ring and landmark-feature distances.
    pub fn distance(&self, o: &PlaceDescriptor) -> f64 {
        let look = self
            .code_distance(o)
            .unwrap_or_else(|| self.feature_distance(o));
        0.5 * (self.ring_distance(o) + look)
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

    #[test]
    fn a_learned_code_replaces_the_landmark_features_when_both_have_one() {
        let s = scan(vec![1.0; 4]);
        let a = PlaceDescriptor::new(&s, &[det(vec![1.0, 0.0])]);
        let b = PlaceDescriptor::new(&s, &[det(vec![-1.0, 0.0])]);
        assert!((a.distance(&b) - 0.5).abs() < 1e-9);
        let (ca, cb) = (
            a.clone().with_code(vec![0.0, 1.0]),
            b.clone().with_code(vec![0.0, 1.0]),
        );
        assert_eq!(ca.code_distance(&cb), Some(0.0));
        assert_eq!(ca.distance(&cb), 0.0);
        // Only one side has a code: the features decide, as before.
        assert_eq!(ca.code_distance(&b), None);
        assert!((ca.distance(&b) - 0.5).abs() < 1e-9);
        let opposite = b.with_code(vec![0.0, -1.0]);
        assert!((ca.code_distance(&opposite).unwrap() - 1.0).abs() < 1e-9);
    }
}
