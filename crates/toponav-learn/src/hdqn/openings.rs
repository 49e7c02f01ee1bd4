//! Openings in the LiDAR scan: the frontier of what the robot sees now.
//!
//! The paper's frontier nodes are "nodes with unexplored neighbourhood".
//! Judged from the LiDAR, the unexplored space next to the robot begins
//! where the scan jumps: where one beam stops at a wall and its neighbour
//! runs on through a passage. [`scan_openings`] finds runs of beams that
//! reach at least `jump_m` farther than the beam at the run's edge and are
//! wide enough for the robot, and returns a point in each, one metre past
//! the edge (pulled back to the free space the scan shows). These are the
//! candidates that find the narrow passage in a barrier wall; escape
//! directions at fixed angles miss a 1 m gap 5 m away most of the time.
//!
//! Also here: [`line_of_sight`], whether the scan sees a point.

use toponav_core::{normalize_angle, LaserScan, Pose2, Vec2};
use toponav_nav::toponav::scan_space::free_distance;

/// Range of beam `i`, metres: no return reads `clip`, an invalid reading 0.
fn range(scan: &LaserScan, i: usize, clip: f64) -> f64 {
    let r = scan.ranges[i];
    if r.is_nan() || r == f32::NEG_INFINITY {
        0.0
    } else if r.is_infinite() || r as f64 >= scan.range_max as f64 {
        clip
    } else {
        (r as f64).min(clip)
    }
}

/// Points (odom frame) in the openings of `scan` seen from `pose` (see the
/// module documentation); ranges beyond `clip` metres count as `clip`.
/// At most `max` openings, widest first; none for a malformed scan.
pub fn scan_openings(
    scan: &LaserScan,
    pose: Pose2,
    robot_radius: f64,
    clip: f64,
    jump_m: f64,
    max: usize,
) -> Vec<Vec2> {
    let n = scan.ranges.len();
    let inc = scan.angle_increment;
    if !(n >= 8 && inc.is_finite() && inc > 0.0 && pose.is_finite() && clip.is_finite()) {
        return Vec::new();
    }
    let r: Vec<f64> = (0..n).map(|i| range(scan, i, clip)).collect();
    let full = (inc * n as f64) >= std::f64::consts::TAU - 1.5 * inc;
    let at = |i: i64| -> Option<f64> {
        if full {
            Some(r[i.rem_euclid(n as i64) as usize])
        } else if (0..n as i64).contains(&i) {
            Some(r[i as usize])
        } else {
            None
        }
    };
    let mut found: Vec<(f64, Vec2)> = Vec::new();
    for i in 0..n as i64 {
        let Some(edge) = at(i) else { continue };
        if edge <= 0.0 {
            continue;
        }
        for dir in [1i64, -1] {
            let first = at(i + dir);
            if !first.is_some_and(|f| f > edge + jump_m) {
                continue;
            }
            // The run of beams reaching past the edge.
            let mut k = 1i64;
            let mut min_r = f64::INFINITY;
            while k < n as i64 {
                match at(i + dir * k) {
                    Some(x) if x > edge + 0.5 * jump_m => min_r = min_r.min(x),
                    _ => break,
                }
                k += 1;
            }
            let width = (k - 1) as f64 * inc * edge;
            if width < 2.0 * robot_radius + 0.2 {
                continue;
            }
            let mid = i + dir * (k / 2).max(1);
            let bearing = scan.angle_min + mid.rem_euclid(n as i64) as f64 * inc;
            let d = (edge + 1.0).min(min_r - robot_radius - 0.2);
            if d < 1.0 || !d.is_finite() {
                continue;
            }
            let a = pose.theta + normalize_angle(bearing);
            found.push((width, pose.position() + Vec2::from_angle(a) * d));
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out: Vec<Vec2> = Vec::new();
    for (_, q) in found {
        if out.len() >= max {
            break;
        }
        if out.iter().all(|o| o.dist(q) > 1.0) {
            out.push(q);
        }
    }
    out
}

/// Whether the scan from `pose` sees `q`: the free distance toward it
/// reaches it (less 0.3 m).
pub fn line_of_sight(scan: &LaserScan, pose: Pose2, q: Vec2) -> bool {
    let rel = pose.inverse_transform(q);
    if !rel.is_finite() {
        return false;
    }
    let d = rel.norm();
    d < 0.3 || free_distance(scan, rel.y.atan2(rel.x)) >= d - 0.3
}

/// A full scan of `n` beams from -pi, beam `i`'s range `range(angle)`
/// (robot frame; range limits 0.1 and 30 m), for tests.
#[cfg(test)]
pub(super) fn full_scan(n: usize, range: impl Fn(f64) -> f32) -> LaserScan {
    let inc = std::f64::consts::TAU / n as f64;
    LaserScan {
        angle_min: -std::f64::consts::PI,
        angle_increment: inc,
        range_min: 0.1,
        range_max: 30.0,
        ranges: (0..n)
            .map(|i| range(-std::f64::consts::PI + i as f64 * inc))
            .collect(),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 360-beam scan of a wall 3 m ahead (x = 3) with a gap at
    /// y in [-0.6, 0.6], open behind.
    fn wall_with_gap() -> LaserScan {
        full_scan(360, |a| {
            let (c, s) = (a.cos(), a.sin());
            if c <= 1e-6 {
                return f32::INFINITY;
            }
            let t = 3.0 / c;
            if (t * s).abs() < 0.6 {
                f32::INFINITY
            } else {
                t as f32
            }
        })
    }

    #[test]
    fn finds_the_gap_in_a_wall_and_nothing_in_a_closed_room() {
        let scan = wall_with_gap();
        let o = scan_openings(&scan, Pose2::default(), 0.3, 10.0, 1.5, 4);
        assert!(
            o.iter().any(|q| q.x > 3.0 && q.y.abs() < 0.6),
            "a point through the gap: {o:?}"
        );
        // A closed circular room: no jumps, no openings.
        let room = LaserScan {
            ranges: vec![4.0; 360],
            ..scan.clone()
        };
        assert!(scan_openings(&room, Pose2::default(), 0.3, 10.0, 1.5, 4).is_empty());
        // A gap narrower than the robot is not an opening.
        let narrow: Vec<f32> = scan
            .ranges
            .iter()
            .enumerate()
            .map(|(i, &r)| if (178..=182).contains(&i) { 3.0 } else { r })
            .collect();
        let n2 = LaserScan {
            ranges: narrow,
            ..scan.clone()
        };
        let o2 = scan_openings(&n2, Pose2::default(), 0.3, 10.0, 1.5, 4);
        assert!(o2.iter().all(|q| q.x < 3.0 || q.y.abs() > 0.6), "{o2:?}");
        assert!(line_of_sight(&scan, Pose2::default(), Vec2::new(2.0, 1.0)));
        assert!(!line_of_sight(&scan, Pose2::default(), Vec2::new(5.0, 2.0)));
        assert!(line_of_sight(&scan, Pose2::default(), Vec2::new(6.0, 0.0)));
    }
}
