//! A prior topological map from a teach traversal: what TopoNav is given in
//! the evaluation's `same-prior` arm, so that it starts from the same
//! knowledge of the environment as the experience baselines.
//!
//! The map is built with the topological map's own operations, in the
//! coming episode's odom frame (the traversal's map-frame poses placed by
//! the episode's initial pose):
//! - every keyframe marks the space within `sensing_radius` as explored
//!   (so frontier flags and `U(s)` know what the tour saw);
//! - its detections (score at least `min_detection_score`) go through
//!   `IsNewNode` (`TopoMap::observe_landmark`), merging re-sightings;
//! - the tour's path becomes a chain of subgoal nodes every
//!   [`PRIOR_SUBGOAL_SPACING_M`] metres, joined by traversed edges (the
//!   places the robot drove through and how it got from one to the next).
//!
//! Every node is recorded at time 0 with no visits: the episode's novelty
//! counts its own visits only.

use super::config::TopoNavAgentConfig;
use toponav_core::{Experience, Pose2};
use toponav_map::{NodeKind, TopoMap, TopoMapError};

/// Spacing of the tour's subgoal nodes along its path, metres (the
/// paper's subgoals are generated at up to the detection range; 2 m keeps
/// the turns of a tour).
pub const PRIOR_SUBGOAL_SPACING_M: f64 = 2.0;

/// The topological map of `experience` in the odom frame of an episode
/// that starts at `start_in_map` (map frame), with `cfg`'s map settings.
pub fn prior_topomap(
    experience: &Experience,
    start_in_map: Pose2,
    cfg: &TopoNavAgentConfig,
) -> Result<TopoMap, TopoMapError> {
    let mut map = TopoMap::new(cfg.map.clone())?;
    let to_odom = start_in_map.inverse();
    let mut last_node: Option<(u32, Pose2)> = None;
    let mut driven = 0.0;
    let mut prev: Option<Pose2> = None;
    for k in &experience.keyframes {
        let pose = to_odom.compose(&k.pose);
        if !pose.is_finite() {
            continue;
        }
        let p = pose.position();
        if let Some(q) = prev {
            driven += q.position().dist(p);
        }
        prev = Some(pose);
        map.mark_explored(p, cfg.sensing_radius)?;
        for d in &k.detections {
            if f64::from(d.score) < cfg.min_detection_score
                || !(d.range.is_finite() && d.bearing.is_finite())
            {
                continue;
            }
            let at = toponav_map::landmark_position(pose, d.bearing, d.range);
            map.observe_landmark(at, &d.feature, 0.0, None)?;
        }
        let due = last_node.is_none_or(|(_, q)| q.position().dist(p) >= PRIOR_SUBGOAL_SPACING_M);
        if due {
            let id = map.add_node(NodeKind::Subgoal, p, Vec::new(), 0.0, None)?;
            if let Some((prev_id, _)) = last_node {
                map.record_traversal(prev_id, id, true, driven)?;
            }
            driven = 0.0;
            last_node = Some((id, pose));
        }
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::{Detection, Keyframe, LaserScan};

    fn keyframe(x: f64, det: Option<(f64, f64)>) -> Keyframe {
        Keyframe {
            time_s: x,
            pose: Pose2::new(x, 0.0, 0.0),
            scan: LaserScan::default(),
            detections: det
                .map(|(bearing, range)| Detection {
                    bearing,
                    range,
                    score: 0.9,
                    feature: vec![1.0; TopoNavAgentConfig::default().map.feature_len],
                })
                .into_iter()
                .collect(),
            image: None,
        }
    }

    #[test]
    fn a_straight_tour_gives_a_chain_and_one_merged_landmark_in_the_episode_frame() {
        let cfg = TopoNavAgentConfig::default();
        // A landmark 3 m left of x = 4, seen from x = 1 and from x = 7.
        let b1 = (3.0f64).atan2(3.0);
        let r = (18.0f64).sqrt();
        let exp = Experience {
            keyframes: (0..=8)
                .map(|i| {
                    let det = match i {
                        1 => Some((b1, r)),
                        7 => Some((std::f64::consts::PI - b1, r)),
                        _ => None,
                    };
                    keyframe(i as f64, det)
                })
                .collect(),
            duration_s: 8.0,
            length_m: 8.0,
        };
        // The episode starts at x = 4 facing +y: the landmark is at (3, 0)
        // in its odom frame.
        let start = Pose2::new(4.0, 0.0, std::f64::consts::FRAC_PI_2);
        let m = prior_topomap(&exp, start, &cfg).unwrap();
        let landmarks: Vec<_> = m.nodes().filter(|n| n.is_landmark()).collect();
        assert_eq!(landmarks.len(), 1);
        assert!(
            landmarks[0]
                .position
                .dist(toponav_core::Vec2::new(3.0, 0.0))
                < 1e-6
        );
        assert_eq!(landmarks[0].observations, 2);
        let subgoals = m.nodes().filter(|n| n.kind == NodeKind::Subgoal).count();
        assert_eq!(subgoals, 5); // x = 0, 2, 4, 6, 8
        assert_eq!(m.edge_count(), 4);
        assert!(m.explored_area_m2() > 0.0);
        assert!(m.nodes().all(|n| n.visits == 0));
    }
}
