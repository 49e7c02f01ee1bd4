//! Global localisation on a prior traversal: where the robot is on the map
//! when nobody tells it (the evaluation's `no-ground-truth` arm, or a robot
//! switched on without an initial pose).
//!
//! Two stages, as place recognition followed by metric registration:
//! 1. **Recognition.** The current scan and detections give a
//!    [`PlaceDescriptor`]; the traversal's keyframes are ranked by
//!    appearance distance and the [`CANDIDATES`] closest are kept.
//! 2. **Registration.** The current scan's returns are aligned with each
//!    candidate keyframe's returns by an exhaustive search over a relative
//!    pose (a coarse grid of headings and offsets, then a fine one around
//!    the best): the score of a pose counts the current returns that land
//!    on a cell of one of the keyframe's (2) or next to one (1), a
//!    two-level likelihood field of [`CELL_M`] cells. The best pose over
//!    all candidates wins.
//!
//! The answer is a pose in the map frame; the caller derives the goal's
//! map-frame position from it, so a wrong answer costs the episode exactly
//! as a wrong initial pose would on a robot.

use super::descriptor::PlaceDescriptor;
use toponav_core::{Detection, Experience, LaserScan, Pose2, Vec2};

/// Keyframes that go on to registration.
const CANDIDATES: usize = 40;
/// Cell of the likelihood field, metres.
const CELL_M: f64 = 0.15;
/// Returns farther than this from the robot are not used, metres (nearby
/// structure registers; far returns mostly add ambiguity and cost).
const USE_RANGE_M: f64 = 12.0;
/// Returns used per scan (evenly subsampled) in the fine search, and in
/// the coarse one.
const POINTS: usize = 120;
const COARSE_POINTS: usize = 48;
/// Coarse search: headings (full turn), offsets (+-`COARSE_M`, `STEP_M`).
const HEADINGS: usize = 72;
const COARSE_M: f64 = 2.0;
const STEP_M: f64 = 0.25;

/// One keyframe prepared for registration.
#[derive(Debug, Clone)]
struct Reference {
    pose: Pose2,
    descriptor: PlaceDescriptor,
    /// Occupied cells of the keyframe's returns, keyframe frame.
    cells: Field,
}

/// A two-level likelihood field on dense bitmaps around the keyframe: the
/// cells of its returns (`core`) and their neighbours (`halo`).
#[derive(Debug, Clone)]
struct Field {
    /// Cells per side; the keyframe is at the centre.
    side: i32,
    core: Vec<u64>,
    halo: Vec<u64>,
}

impl Field {
    fn new(points: &[Vec2]) -> Self {
        let side = 2 * ((USE_RANGE_M + 2.0 * COARSE_M) / CELL_M).ceil() as i32 + 3;
        let words = (side * side) as usize / 64 + 1;
        let mut f = Field {
            side,
            core: vec![0; words],
            halo: vec![0; words],
        };
        for p in points {
            let (cx, cy) = cell(*p);
            if let Some(k) = f.index(cx, cy) {
                f.core[k / 64] |= 1 << (k % 64);
            }
            for dx in -1..=1 {
                for dy in -1..=1 {
                    if let Some(k) = f.index(cx + dx, cy + dy) {
                        f.halo[k / 64] |= 1 << (k % 64);
                    }
                }
            }
        }
        f
    }

    fn index(&self, cx: i32, cy: i32) -> Option<usize> {
        let h = self.side / 2;
        let (x, y) = (cx + h, cy + h);
        (x >= 0 && y >= 0 && x < self.side && y < self.side).then(|| (y * self.side + x) as usize)
    }

    /// 2 on a return's cell, 1 next to one, else 0.
    fn weight(&self, p: Vec2) -> usize {
        let (cx, cy) = cell(p);
        self.index(cx, cy).map_or(0, |k| {
            let bit = |v: &[u64]| (v[k / 64] >> (k % 64) & 1) as usize;
            bit(&self.core) + bit(&self.halo)
        })
    }
}

/// The keyframes of a traversal, ready to localise against.
#[derive(Debug, Clone, Default)]
pub struct GlobalLocaliser {
    refs: Vec<Reference>,
}

fn cell(p: Vec2) -> (i32, i32) {
    ((p.x / CELL_M).floor() as i32, (p.y / CELL_M).floor() as i32)
}

/// The scan's returns within [`USE_RANGE_M`].
fn near_points(scan: &LaserScan) -> Vec<Vec2> {
    let mut all = Vec::new();
    scan.points_into(&mut all);
    all.retain(|p| p.x.hypot(p.y) <= USE_RANGE_M);
    all
}

/// At most `n` of the scan's near returns, evenly spread over its beams.
fn sample_points(scan: &LaserScan, n: usize) -> Vec<Vec2> {
    let all = near_points(scan);
    if all.len() <= n {
        return all;
    }
    (0..n).map(|i| all[i * all.len() / n]).collect()
}

impl GlobalLocaliser {
    /// Prepares every keyframe of `experience` with a finite pose.
    pub fn new(experience: &Experience) -> Self {
        let refs = experience
            .keyframes
            .iter()
            .filter(|k| k.pose.is_finite())
            .map(|k| Reference {
                pose: k.pose,
                descriptor: PlaceDescriptor::new(&k.scan, &k.detections),
                cells: Field::new(&near_points(&k.scan)),
            })
            .collect();
        Self { refs }
    }

    /// Whether there is nothing to localise against.
    pub fn is_empty(&self) -> bool {
        self.refs.is_empty()
    }

    /// The robot's pose in the map frame from what it sees now, or `None`
    /// without keyframes. Deterministic (ties go to the earlier keyframe).
    pub fn locate(&self, scan: &LaserScan, detections: &[Detection]) -> Option<Pose2> {
        let desc = PlaceDescriptor::new(scan, detections);
        let mut ranked: Vec<(f64, usize)> = self
            .refs
            .iter()
            .enumerate()
            .map(|(i, r)| (desc.distance(&r.descriptor), i))
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let pts = sample_points(scan, POINTS);
        let coarse = sample_points(scan, COARSE_POINTS);
        let mut best: Option<(usize, usize, Pose2)> = None;
        for &(_, i) in ranked.iter().take(CANDIDATES) {
            let r = &self.refs[i];
            let (score, rel) = register(&coarse, &pts, &r.cells);
            if best.is_none_or(|(s, _, _)| score > s) {
                best = Some((score, i, rel));
            }
        }
        best.map(|(_, i, rel)| self.refs[i].pose.compose(&rel))
    }
}

/// How well `pts` (robot frame) land on `cells` with the robot at `rel` in
/// the keyframe's frame: the sum of their [`Field::weight`]s.
fn score(pts: &[Vec2], cells: &Field, rel: Pose2) -> usize {
    pts.iter().map(|p| cells.weight(rel.transform(*p))).sum()
}

/// The relative pose (robot in the keyframe's frame) that puts the
/// returns best on the keyframe's, and its score (of `pts`): a coarse search
/// with the returns `coarse`, then a fine one around its best with `pts`.
fn register(coarse: &[Vec2], pts: &[Vec2], cells: &Field) -> (usize, Pose2) {
    let mut best = (0usize, Pose2::default());
    let n = (COARSE_M / STEP_M).round() as i32;
    let dtheta = std::f64::consts::TAU / HEADINGS as f64;
    let mut rotated = Vec::with_capacity(coarse.len());
    for h in 0..HEADINGS {
        let theta = h as f64 * dtheta;
        let (sn, cs) = theta.sin_cos();
        rotated.clear();
        rotated.extend(
            coarse
                .iter()
                .map(|p| Vec2::new(cs * p.x - sn * p.y, sn * p.x + cs * p.y)),
        );
        for ix in -n..=n {
            for iy in -n..=n {
                let t = Vec2::new(ix as f64 * STEP_M, iy as f64 * STEP_M);
                let s: usize = rotated.iter().map(|p| cells.weight(*p + t)).sum();
                if s > best.0 {
                    best = (s, Pose2::new(t.x, t.y, theta));
                }
            }
        }
    }
    let c = best.1;
    best.0 = score(pts, cells, c);
    for h in -5..=5 {
        for ix in -5..=5 {
            for iy in -5..=5 {
                let rel = Pose2::new(
                    c.x + ix as f64 * STEP_M / 5.0,
                    c.y + iy as f64 * STEP_M / 5.0,
                    toponav_core::normalize_angle(c.theta + h as f64 * dtheta / 5.0),
                );
                let s = score(pts, cells, rel);
                if s > best.0 {
                    best = (s, rel);
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::Keyframe;

    /// A scan of a room with walls at x = +-4, y = +-3 and a pillar, seen
    /// from `pose` (360 beams).
    fn room_scan(pose: Pose2) -> LaserScan {
        let n = 360;
        let inc = std::f64::consts::TAU / n as f64;
        let ranges = (0..n)
            .map(|i| {
                let a = pose.theta + i as f64 * inc;
                let (dx, dy) = (a.cos(), a.sin());
                let mut t = f64::INFINITY;
                for (wall, d, o) in [(4.0, dx, pose.x), (-4.0, dx, pose.x)] {
                    if d.abs() > 1e-9 {
                        let s = (wall - o) / d;
                        if s > 0.0 {
                            t = t.min(s);
                        }
                    }
                }
                for (wall, d, o) in [(3.0, dy, pose.y), (-3.0, dy, pose.y)] {
                    if d.abs() > 1e-9 {
                        let s = (wall - o) / d;
                        if s > 0.0 {
                            t = t.min(s);
                        }
                    }
                }
                // Pillar: a disk of radius 0.4 at (2, 1) breaks the symmetry.
                let (px, py) = (2.0 - pose.x, 1.0 - pose.y);
                let b = px * dx + py * dy;
                let c = px * px + py * py - 0.16;
                let disc = b * b - c;
                if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                    t = t.min(b - disc.sqrt());
                }
                t as f32
            })
            .collect();
        LaserScan {
            angle_min: 0.0,
            angle_increment: inc,
            range_min: 0.1,
            range_max: 30.0,
            ranges,
            ..LaserScan::default()
        }
    }

    fn traversal(poses: &[Pose2]) -> Experience {
        Experience {
            keyframes: poses
                .iter()
                .enumerate()
                .map(|(i, &p)| Keyframe {
                    time_s: i as f64,
                    pose: p,
                    scan: room_scan(p),
                    detections: Vec::new(),
                    image: None,
                })
                .collect(),
            duration_s: poses.len() as f64,
            length_m: 0.0,
        }
    }

    #[test]
    fn finds_a_pose_between_keyframes_with_another_heading() {
        let exp = traversal(&[
            Pose2::new(-2.0, -1.0, 0.0),
            Pose2::new(0.0, 0.0, 0.0),
            Pose2::new(2.0, -1.5, 1.0),
        ]);
        let loc = GlobalLocaliser::new(&exp);
        let truth = Pose2::new(0.6, -0.4, 2.0);
        let got = loc.locate(&room_scan(truth), &[]).unwrap();
        assert!(got.position().dist(truth.position()) < 0.15, "{got:?}");
        let dth = toponav_core::normalize_angle(got.theta - truth.theta);
        assert!(dth.abs() < 0.06, "heading error {dth}");
    }

    #[test]
    fn nothing_to_localise_against_gives_none() {
        let loc = GlobalLocaliser::new(&Experience::default());
        assert!(loc.is_empty());
        assert!(loc.locate(&room_scan(Pose2::default()), &[]).is_none());
    }
}
