//! The `Detector` seam: whatever turns a camera frame into landmark
//! [`Detections`] (the paper's CNN, Sec. III-B, or a test double). The
//! simulator's oracle reads ground truth instead and does not implement it.

use crate::detection::Detections;
use crate::geometry::normalize_angle;
use crate::image::{CameraIntrinsics, Image};
use crate::msgs::LaserScan;

/// A landmark detector: turns a camera frame (and the LiDAR scan of the same
/// instant, for ranges) into detections with features `f`.
///
/// Bearings are radians in the robot frame (counter-clockwise positive,
/// 0 = straight ahead; convert image columns with
/// [`CameraIntrinsics::column_bearing`]); ranges are metres, usually from
/// [`range_at_bearing`] on `scan`.
pub trait Detector: Send {
    /// A short name for logs and reports (for example `"cnn"`).
    fn name(&self) -> &str;
    /// Length of every detection's feature vector.
    fn feature_len(&self) -> usize;
    /// Detects landmarks in `image`; writes into `out.items` (cleared first);
    /// `out.header` is set by the caller.
    fn detect(
        &mut self,
        image: &Image,
        camera: &CameraIntrinsics,
        scan: &LaserScan,
        out: &mut Detections,
    );
}

/// The smallest valid return (REP-117, [`LaserScan::is_return`]), metres,
/// among the beams whose angle lies within `half_width_rad` (radians) of
/// `bearing` (radians, laser frame), angles compared modulo a full turn.
///
/// `None` when no beam in the window has a valid return, including when the
/// window falls between beams: use at least half the beam spacing
/// (`scan.angle_increment / 2`) to always include the nearest beam.
pub fn range_at_bearing(scan: &LaserScan, bearing: f64, half_width_rad: f64) -> Option<f64> {
    let mut best: Option<f32> = None;
    for (i, &r) in scan.ranges.iter().enumerate() {
        if !scan.is_return(r) {
            continue;
        }
        // A NaN difference (NaN bearing or angles) never matches.
        let d = normalize_angle(scan.beam_angle(i) - bearing).abs();
        if d <= half_width_rad && best.is_none_or(|b| r < b) {
            best = Some(r);
        }
    }
    best.map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detection::Detection;
    use std::f64::consts::PI;

    /// A full-turn scan of `n` beams starting at `angle_min`, all `+inf`.
    fn scan(n: usize, angle_min: f64) -> LaserScan {
        LaserScan {
            angle_min,
            angle_increment: 2.0 * PI / n as f64,
            range_min: 0.1,
            range_max: 30.0,
            ranges: vec![f32::INFINITY; n],
            ..Default::default()
        }
    }

    #[test]
    fn smallest_valid_return_in_the_window() {
        let mut s = scan(360, -PI);
        let deg = PI / 180.0;
        // Beam i is at -180 + i degrees: 10 degrees is beam 190.
        s.ranges[189] = 5.0;
        s.ranges[190] = 4.0;
        s.ranges[191] = 3.0;
        s.ranges[193] = 1.0;
        assert_eq!(range_at_bearing(&s, 10.0 * deg, 0.5 * deg), Some(4.0));
        assert_eq!(range_at_bearing(&s, 10.0 * deg, 1.01 * deg), Some(3.0));
        assert_eq!(range_at_bearing(&s, 10.0 * deg, 3.01 * deg), Some(1.0));
        assert_eq!(range_at_bearing(&s, 10.0 * deg, 1e-9), Some(4.0));
        assert_eq!(
            range_at_bearing(&s, 10.5 * deg, 0.1 * deg),
            None,
            "between beams"
        );
        assert_eq!(
            range_at_bearing(&s, -90.0 * deg, 5.0 * deg),
            None,
            "all +inf"
        );
    }

    #[test]
    fn invalid_readings_are_skipped() {
        let mut s = scan(8, 0.0);
        s.ranges[0] = f32::NAN;
        s.ranges[1] = f32::NEG_INFINITY;
        s.ranges[2] = 0.05; // below range_min
        s.ranges[3] = 31.0; // above range_max
        s.ranges[4] = 2.5;
        for b in [0.0, PI / 4.0, PI / 2.0, 3.0 * PI / 4.0] {
            assert_eq!(range_at_bearing(&s, b, 0.1), None, "bearing {b}");
        }
        assert_eq!(range_at_bearing(&s, PI, 0.1), Some(2.5));
        assert_eq!(range_at_bearing(&s, 0.0, 2.0 * PI), Some(2.5));
        assert_eq!(range_at_bearing(&s, f64::NAN, 1.0), None);
        assert_eq!(range_at_bearing(&s, PI, -1.0), None);
        assert_eq!(range_at_bearing(&LaserScan::default(), 0.0, 1.0), None);
    }

    #[test]
    fn the_window_wraps_around() {
        // Scan 0..2pi: a bearing just below 0 must see the last beams.
        let mut s = scan(360, 0.0);
        let deg = PI / 180.0;
        s.ranges[359] = 7.0; // 359 degrees = -1 degree
        s.ranges[1] = 6.0;
        assert_eq!(range_at_bearing(&s, -deg, 0.5 * deg), Some(7.0));
        assert_eq!(range_at_bearing(&s, 0.0, 1.01 * deg), Some(6.0));
        assert_eq!(range_at_bearing(&s, 2.0 * PI, 1.01 * deg), Some(6.0));
        // Scan -pi..pi: bearing pi sees beam 0 (-pi) and beam 359 (+179 deg).
        let mut s = scan(360, -PI);
        s.ranges[0] = 3.0;
        s.ranges[359] = 2.0;
        assert_eq!(range_at_bearing(&s, PI, 0.5 * deg), Some(3.0));
        assert_eq!(range_at_bearing(&s, PI, 1.01 * deg), Some(2.0));
        assert_eq!(range_at_bearing(&s, -PI - 0.5 * deg, 0.6 * deg), Some(2.0));
    }

    /// Reports one detection at the image centre with the LiDAR range.
    struct Centre;

    impl Detector for Centre {
        fn name(&self) -> &str {
            "centre"
        }
        fn feature_len(&self) -> usize {
            2
        }
        fn detect(
            &mut self,
            image: &Image,
            k: &CameraIntrinsics,
            s: &LaserScan,
            out: &mut Detections,
        ) {
            out.items.clear();
            let bearing = k.column_bearing(image.width as f64 / 2.0);
            if let Some(range) = range_at_bearing(s, bearing, s.angle_increment / 2.0) {
                out.items.push(Detection {
                    bearing,
                    range,
                    score: 1.0,
                    feature: vec![0.0; self.feature_len()],
                });
            }
        }
    }

    #[test]
    fn a_detector_works_as_a_trait_object() {
        let mut d: Box<dyn Detector> = Box::new(Centre);
        let mut s = scan(4, -PI);
        s.ranges[2] = 1.5; // beam at 0 rad
        let k = CameraIntrinsics::from_hfov(8, 4, PI / 2.0);
        let mut out = Detections {
            items: vec![Detection::default(); 3],
            ..Default::default()
        };
        d.detect(&Image::new(8, 4), &k, &s, &mut out);
        assert_eq!(d.name(), "centre");
        assert_eq!(out.items.len(), 1);
        assert_eq!(out.items[0].range, 1.5);
        assert_eq!(out.items[0].feature.len(), d.feature_len());
    }
}
