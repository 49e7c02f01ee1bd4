//! [`MapBookkeeping`]: what every TopoNav agent keeps of its own motion
//! and map per control step, whatever chooses its subgoals (Algorithm 1 in
//! `toponav-heuristic`, the meta-controller in the learned h-DQN):
//! distance driven, explored area and the frontier nodes reached, visits
//! (entering a node's visit radius), which detector frame is new, and
//! contact. Its outputs are the inputs of the reward shaper's
//! [`StepEvents`](crate::reward::StepEvents) that the map gives.

use std::collections::HashSet;
use toponav_core::{Detection, Observation, Pose2};
use toponav_map::TopoMap;

/// What one step's motion did to the map: the inputs of `r_ep`, `r_fe`
/// and `r_u` that the map gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exploration {
    /// `U(s)`: the unexplored fraction around the robot before this step
    /// marked it explored.
    pub uncertainty: f64,
    /// Frontier nodes whose neighbourhood this step explored, count.
    pub frontiers_reached: u32,
    /// Explored area added by this step, m^2.
    pub explored_gain_m2: f64,
}

/// Per-episode bookkeeping of a TopoNav agent (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct MapBookkeeping {
    last_pose: Option<Pose2>,
    /// Driven since the last [`MapBookkeeping::restart_leg`], metres.
    driven_m: f64,
    last_explored_m2: f64,
    /// Nodes within the visit radius at the last step.
    near: HashSet<u32>,
    last_det_seq: Option<u64>,
    in_contact: bool,
}

impl MapBookkeeping {
    /// Forgets the previous episode.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Distance driven since the last [`MapBookkeeping::restart_leg`]
    /// (the current subgoal's leg), metres: what an edge's traversal
    /// records.
    pub fn driven_m(&self) -> f64 {
        self.driven_m
    }

    /// A new subgoal: the leg's distance starts again at zero.
    pub fn restart_leg(&mut self) {
        self.driven_m = 0.0;
    }

    /// One step at `pose` (odom frame): the distance driven, `U(s)` before
    /// marking the area within `sensing_radius` metres explored, the
    /// frontier nodes that reached, the explored area gained, and a visit
    /// to every node whose `visit_radius` (metres) the robot entered.
    pub fn step(
        &mut self,
        map: &mut TopoMap,
        pose: Pose2,
        sensing_radius: f64,
        visit_radius: f64,
    ) -> Exploration {
        let p = pose.position();
        if let Some(lp) = self.last_pose {
            self.driven_m += lp.position().dist(p);
        }
        self.last_pose = Some(pose);
        let uncertainty = map.unexplored_fraction(p, sensing_radius);
        let frontiers_reached = map
            .mark_explored(p, sensing_radius)
            .map(|v| v.len() as u32)
            .unwrap_or(0);
        let explored = map.explored_area_m2();
        let explored_gain_m2 = explored - self.last_explored_m2;
        self.last_explored_m2 = explored;
        let now: HashSet<u32> = map.within(p, visit_radius).into_iter().collect();
        for &id in now.difference(&self.near) {
            let _ = map.record_visit(id);
        }
        self.near = now;
        Exploration {
            uncertainty,
            frontiers_reached,
            explored_gain_m2,
        }
    }

    /// Whether `obs` carries a detector frame not seen before (Algorithm
    /// 2's `L <- DetectLandmarks(s_t)` runs once per frame).
    pub fn new_detection_frame(&mut self, obs: &Observation) -> bool {
        let seq = Some(obs.detections.header.seq);
        let new = self.last_det_seq != seq;
        self.last_det_seq = seq;
        new
    }

    /// Whether a detection may enter the map: a score of at least
    /// `min_score` and a finite range and bearing.
    pub fn usable(d: &Detection, min_score: f64) -> bool {
        d.score >= min_score as f32 && d.range.is_finite() && d.bearing.is_finite()
    }

    /// Whether this step starts a contact: the closest LiDAR return is
    /// within `robot_radius` + 3 cm (metres) and the last step's was not.
    pub fn new_contact(&mut self, obs: &Observation, robot_radius: f64) -> bool {
        let hit = obs.scan.min_range() < (robot_radius + 0.03) as f32;
        let new = hit && !self.in_contact;
        self.in_contact = hit;
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::{LaserScan, Vec2};
    use toponav_map::{NodeKind, TopoMapConfig};

    #[test]
    fn visits_count_entries_and_the_leg_distance_restarts() {
        let mut map = TopoMap::new(TopoMapConfig::default()).unwrap();
        let id = map
            .add_node(
                NodeKind::Subgoal,
                Vec2::new(2.0, 0.0),
                vec![0.0; 64],
                0.0,
                None,
            )
            .unwrap();
        let mut b = MapBookkeeping::default();
        let visits = |m: &TopoMap| m.node(id).unwrap().visits;
        let v0 = visits(&map);
        for x in [0.0, 1.0, 1.9, 2.0, 2.1] {
            b.step(&mut map, Pose2::new(x, 0.0, 0.0), 3.0, 0.5);
        }
        // Entered once, stayed: one visit.
        assert_eq!(visits(&map), v0 + 1);
        assert!((b.driven_m() - 2.1).abs() < 1e-12);
        b.restart_leg();
        b.step(&mut map, Pose2::new(5.0, 0.0, 0.0), 3.0, 0.5);
        b.step(&mut map, Pose2::new(2.0, 0.0, 0.0), 3.0, 0.5);
        assert_eq!(visits(&map), v0 + 2);
        assert!((b.driven_m() - 5.9).abs() < 1e-12);
        // The first step explores, a repeat adds nothing.
        let mut fresh = TopoMap::new(TopoMapConfig::default()).unwrap();
        let mut c = MapBookkeeping::default();
        let e = c.step(&mut fresh, Pose2::new(0.0, 0.0, 0.0), 3.0, 0.5);
        assert!(e.explored_gain_m2 > 0.0 && e.uncertainty > 0.0);
        let again = c.step(&mut fresh, Pose2::new(0.0, 0.0, 0.0), 3.0, 0.5);
        assert_eq!(again.explored_gain_m2, 0.0);
    }

    #[test]
    fn frames_and_contacts_count_once() {
        let mut b = MapBookkeeping::default();
        let mut obs = Observation::default();
        assert!(b.new_detection_frame(&obs));
        assert!(!b.new_detection_frame(&obs));
        obs.detections.header.seq += 1;
        assert!(b.new_detection_frame(&obs));
        obs.scan = LaserScan {
            ranges: vec![0.31, 5.0],
            range_min: 0.05,
            range_max: 30.0,
            ..LaserScan::default()
        };
        assert!(b.new_contact(&obs, 0.3));
        assert!(!b.new_contact(&obs, 0.3), "still in contact");
        obs.scan.ranges = vec![2.0, 5.0];
        assert!(!b.new_contact(&obs, 0.3));
        obs.scan.ranges = vec![0.2, 5.0];
        assert!(b.new_contact(&obs, 0.3));
    }
}
