//! Turning sensor messages into robot-frame obstacle points for the DWA.

use toponav_core::{ElevationPatch, LaserScan, Observation, Vec2};

/// Appends the scan's obstacle points, metres, laser frame (= robot frame
/// here), to `out`; returns how many were appended.
///
/// REP-117: a finite range inside `[range_min, range_max]` is a return;
/// `NaN`, `+inf` (nothing within `range_max`) and finite values outside the
/// limits are skipped. `-inf` ("an object closer than `range_min`") is kept,
/// conservatively, as a point at `range_min` along its beam.
pub fn obstacles_from_scan(scan: &LaserScan, out: &mut Vec<Vec2>) -> usize {
    let before = out.len();
    let near = scan.range_min as f64;
    for (i, &r) in scan.ranges.iter().enumerate() {
        let a = scan.beam_angle(i);
        if !a.is_finite() {
            continue;
        }
        let range = if scan.is_return(r) {
            r as f64
        } else if r == f32::NEG_INFINITY && near.is_finite() && near >= 0.0 {
            near
        } else {
            continue;
        };
        out.push(Vec2::from_angle(a) * range);
    }
    out.len() - before
}

/// Appends the robot-frame centres (metres) of the patch's non-traversable
/// cells to `out`; returns how many were appended.
///
/// A malformed patch (`traversable.len() != cells²` or a non-finite or
/// non-positive resolution) contributes nothing. Cell centres stand for the
/// whole cell: the error is at most `resolution / √2`, which the safety
/// margin should cover.
pub fn add_elevation_obstacles(patch: &ElevationPatch, out: &mut Vec<Vec2>) -> usize {
    let n = patch.cells;
    let ok_res = patch.resolution.is_finite() && patch.resolution > 0.0;
    if n == 0 || !ok_res || n.checked_mul(n) != Some(patch.traversable.len()) {
        return 0;
    }
    let before = out.len();
    for (k, &free) in patch.traversable.iter().enumerate() {
        if !free {
            out.push(patch.cell_center(k / n, k % n));
        }
    }
    out.len() - before
}

/// Replaces the contents of `out` with the robot-frame obstacle points of
/// `obs`: its scan's ([`obstacles_from_scan`]), then its elevation patch's
/// ([`add_elevation_obstacles`]). Returns how many there are.
pub fn obstacles_from_observation(obs: &Observation, out: &mut Vec<Vec2>) -> usize {
    out.clear();
    obstacles_from_scan(&obs.scan, out);
    add_elevation_obstacles(&obs.elevation, out);
    out.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn scan_points_follow_rep117() {
        let scan = LaserScan {
            angle_min: -FRAC_PI_2,
            angle_increment: FRAC_PI_2,
            range_min: 0.1,
            range_max: 10.0,
            ranges: vec![2.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 20.0, 0.05],
            ..LaserScan::default()
        };
        let mut out = vec![Vec2::new(9.0, 9.0)];
        assert_eq!(obstacles_from_scan(&scan, &mut out), 2);
        assert_eq!(out[0], Vec2::new(9.0, 9.0));
        // Beam 0 at -90°: (0, -2).
        assert!(out[1].dist(Vec2::new(0.0, -2.0)) < 1e-9);
        // Beam 3 at +180° is -inf: kept at range_min.
        assert!(out[2].dist(Vec2::new(-0.1, 0.0)) < 1e-6);
    }

    #[test]
    fn elevation_obstacles_are_blocked_cell_centres() {
        let mut patch = ElevationPatch {
            resolution: 0.5,
            cells: 3,
            heights: vec![0.0; 9],
            traversable: vec![true; 9],
            ..ElevationPatch::default()
        };
        // Row 1 (y = 0), column 2 (x = +0.5): straight ahead.
        patch.traversable[5] = false;
        // Row 0 (y = -0.5), column 0 (x = -0.5).
        patch.traversable[0] = false;
        let mut out = Vec::new();
        assert_eq!(add_elevation_obstacles(&patch, &mut out), 2);
        assert_eq!(out, vec![Vec2::new(-0.5, -0.5), Vec2::new(0.5, 0.0)]);
        // Malformed patch: nothing.
        patch.traversable.pop();
        assert_eq!(add_elevation_obstacles(&patch, &mut out), 0);
        assert_eq!(out.len(), 2);
    }
}
