//! Free space read straight from a LiDAR scan, shared by the heuristic and
//! the learned TopoNav agents: how far the robot can see along a bearing,
//! a point in that free space for generated or escape subgoals, and the
//! scan descriptor that generated subgoals get as their node feature.

use toponav_core::{normalize_angle, LaserScan, Pose2, Vec2};

/// Minimum range (metres) over the 7 beams around `bearing` (robot frame);
/// invalid readings count as 0, no return as `range_max` (REP-117); 0 for
/// an empty or malformed scan.
pub fn free_distance(scan: &LaserScan, bearing: f64) -> f64 {
    if scan.ranges.is_empty() || scan.angle_increment.is_nan() || scan.angle_increment <= 0.0 {
        return 0.0;
    }
    let n = scan.ranges.len() as i64;
    let c = (normalize_angle(bearing - scan.angle_min) / scan.angle_increment).round();
    if !c.is_finite() {
        return 0.0;
    }
    let c = c as i64;
    let mut d = f64::INFINITY;
    for k in -3..=3 {
        let i = (c + k).rem_euclid(n) as usize;
        let r = scan.ranges[i];
        let v = if r.is_nan() || r == f32::NEG_INFINITY {
            0.0
        } else if r.is_infinite() {
            scan.range_max as f64
        } else {
            r as f64
        };
        d = d.min(v);
    }
    d
}

/// A point toward `dir_angle` (odom frame) at up to `range` metres, pulled
/// back to the free space the scan shows (less the robot radius and 0.4 m);
/// `None` when it would be under 1 m away.
pub fn free_point(
    scan: &LaserScan,
    pose: Pose2,
    dir_angle: f64,
    range: f64,
    robot_radius: f64,
) -> Option<Vec2> {
    let bearing = normalize_angle(dir_angle - pose.theta);
    let free = free_distance(scan, bearing) - robot_radius - 0.4;
    let r = range.min(free);
    (r >= 1.0 && r.is_finite()).then(|| pose.position() + Vec2::from_angle(dir_angle) * r)
}

/// Minimum range per angular bin, normalised by `range_max`: a descriptor
/// of the local geometry for generated subgoals (`len` = the length of
/// `f_ROI`); bins without a return read 1.
pub fn scan_descriptor(scan: &LaserScan, len: usize) -> Vec<f32> {
    let mut f = vec![1.0f32; len];
    if len == 0 {
        return f;
    }
    let n = scan.ranges.len().max(1);
    let rmax = scan.range_max.max(1e-3);
    for (i, &r) in scan.ranges.iter().enumerate() {
        let b = (i * len / n).min(len - 1);
        let v = if scan.is_return(r) { r / rmax } else { 1.0 };
        if v.is_finite() && v < f[b] {
            f[b] = v;
        }
    }
    f
}
