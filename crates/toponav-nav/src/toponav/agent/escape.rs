//! Escapes and generated subgoals of the TopoNav agent: free space read
//! from the scan, and Algorithm 1 over frontier nodes and free directions.

use super::TopoNavAgent;
use crate::toponav::scan_space::{free_point, scan_descriptor};
use crate::toponav::selection::{select_landmark, Candidate};
use toponav_core::{Observation, Pose2, Vec2};
use toponav_map::NodeKind;

impl TopoNavAgent {
    /// A subgoal toward `dir_angle` (odom frame) at up to `range`, pulled back
    /// to the free space the scan shows; `None` when it would be under 1 m.
    pub(super) fn free_point(
        &self,
        obs: &Observation,
        pose: Pose2,
        dir_angle: f64,
        range: f64,
    ) -> Option<Vec2> {
        free_point(&obs.scan, pose, dir_angle, range, self.robot_radius)
    }

    pub(super) fn escape(&mut self, obs: &Observation, pose: Pose2, t: f64) -> Option<u32> {
        let p = pose.position();
        let mut cands: Vec<Candidate> = Vec::new();
        let mut ids: Vec<Option<u32>> = Vec::new();
        for id in self.map.frontiers() {
            if self.abandoned.contains(&id) {
                continue;
            }
            if let Some(n) = self
                .map
                .node(id)
                .filter(|n| matches!(n.kind, NodeKind::Landmark | NodeKind::Subgoal))
            {
                let d = n.position.dist(p);
                if d > self.cfg.subgoal_radius * 2.0 && d < 2.0 * self.cfg.detection_range {
                    cands.push(Candidate {
                        position: n.position,
                        visits: n.visits,
                    });
                    ids.push(Some(id));
                }
            }
        }
        let k = self.cfg.escape_directions;
        for i in 0..k {
            let a = i as f64 * std::f64::consts::TAU / k as f64;
            if let Some(q) = self.free_point(obs, pose, a, self.cfg.detection_range * 0.5) {
                // Novelty of a direction: how often the agent has been there.
                let visits = self.shaper.visits_at(q)
                    + self
                        .map
                        .within(q, self.cfg.visit_radius)
                        .iter()
                        .filter_map(|&id| self.map.node(id))
                        .map(|n| n.visits)
                        .sum::<u32>();
                cands.push(Candidate {
                    position: q,
                    visits,
                });
                ids.push(None);
            }
        }
        let (best, _) = select_landmark(&cands, p, self.goal, &self.cfg.selection)?;
        match ids[best] {
            Some(id) => Some(id),
            None => {
                let f = scan_descriptor(&obs.scan, self.cfg.map.feature_len);
                let id = self
                    .map
                    .add_node(NodeKind::Subgoal, cands[best].position, f, t, None)
                    .ok()?;
                self.generated += 1;
                Some(id)
            }
        }
    }
}
