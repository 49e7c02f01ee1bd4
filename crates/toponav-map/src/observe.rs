//! Landmark observation (`IsNewNode` of Algorithm 2) and spatial queries.
//!
//! The paper says a detected landmark "is added as a new subgoal or node
//! [...] if the similarity is below a threshold" (Section "Subgoal
//! Generation and Navigation"), but its `sim` (Eq. "similarity") is a
//! Euclidean *distance* between features, which is small for look-alikes.
//! Read literally, look-alikes would become new nodes and distinct landmarks
//! would be merged. We implement the intent: a detection is new when its
//! feature distance to every nearby landmark is *above* `feature_threshold`.

use crate::error::{check_position, check_time, TopoMapError};
use crate::map::TopoMap;
use crate::node::{sim_sq, NodeKind, Observation};
use toponav_core::Vec2;

impl TopoMap {
    /// The landmark slot a detection would merge into, with its `sim`:
    /// among landmarks within `spatial_gate_m` of `position` whose feature
    /// distance is at most `feature_threshold`, the one with the smallest
    /// distance (ties: smaller id).
    fn match_landmark(
        &self,
        position: Vec2,
        feature: &[f32],
    ) -> Result<Option<(u32, f64)>, TopoMapError> {
        check_position("position", position)?;
        self.check_feature(feature)?;
        let thr = self.config.feature_threshold;
        let best = self.best_in_feature(position, self.config.spatial_gate_m, feature, true);
        Ok(best
            .filter(|&(_, d2)| d2 <= thr * thr)
            .map(|(s, d2)| (s, d2.sqrt())))
    }

    /// Slot with the smallest feature distance (squared) among nodes within
    /// `radius` metres of `position`, optionally landmarks only.
    fn best_in_feature(
        &self,
        position: Vec2,
        radius: f64,
        feature: &[f32],
        landmarks_only: bool,
    ) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        self.grid
            .for_each_within(position, radius, &self.pos, |s, _| {
                let n = &self.nodes[s as usize];
                if landmarks_only && n.kind != NodeKind::Landmark {
                    return;
                }
                let d2 = sim_sq(&n.feature, feature);
                let better = match best {
                    None => true,
                    Some((bs, bd)) => d2 < bd || (d2 == bd && n.id < self.nodes[bs as usize].id),
                };
                if better {
                    best = Some((s, d2));
                }
            });
        best
    }

    /// `IsNewNode(l)` of Algorithm 2: true when no landmark within
    /// `spatial_gate_m` metres of `position` (map frame) has a feature
    /// distance `sim` of at most `feature_threshold` to `feature`. Nodes
    /// beyond the gate never count, however similar they look.
    pub fn is_new_node(&self, position: Vec2, feature: &[f32]) -> Result<bool, TopoMapError> {
        Ok(self.match_landmark(position, feature)?.is_none())
    }

    /// Books one landmark detection at `position` (metres, map frame; see
    /// [`landmark_position`](crate::landmark_position)) with appearance
    /// `feature`, seen at `time_s` seconds.
    ///
    /// When [`is_new_node`](Self::is_new_node) holds, a
    /// [`NodeKind::Landmark`] node is added ([`Observation::New`]).
    /// Otherwise the matching landmark is updated ([`Observation::Merged`]):
    /// its position and feature become the running means weighted by
    /// `observations`, `observations` grows by one, `last_seen_s` advances,
    /// and a missing `landmark_class` is filled in.
    pub fn observe_landmark(
        &mut self,
        position: Vec2,
        feature: &[f32],
        time_s: f64,
        landmark_class: Option<&str>,
    ) -> Result<Observation, TopoMapError> {
        check_time(time_s)?;
        let Some((slot, _)) = self.match_landmark(position, feature)? else {
            let id = self.add_node(
                NodeKind::Landmark,
                position,
                feature.to_vec(),
                time_s,
                landmark_class.map(str::to_string),
            )?;
            return Ok(Observation::New(id));
        };
        let s = slot as usize;
        let w = f64::from(self.nodes[s].observations);
        let mean = (self.pos[s] * w + position) * (1.0 / (w + 1.0));
        self.set_position(slot, mean);
        let n = &mut self.nodes[s];
        for (f, &x) in n.feature.iter_mut().zip(feature) {
            *f = ((f64::from(*f) * w + f64::from(x)) / (w + 1.0)) as f32;
        }
        n.observations = n.observations.saturating_add(1);
        n.first_seen_s = n.first_seen_s.min(time_s);
        n.last_seen_s = n.last_seen_s.max(time_s);
        if n.landmark_class.is_none() {
            n.landmark_class = landmark_class.map(str::to_string);
        }
        Ok(Observation::Merged(n.id))
    }

    /// Node nearest to `position` (map frame) and its distance, metres; ties
    /// go to the smaller slot. `None` for an empty map.
    pub fn nearest(&self, position: Vec2) -> Option<(u32, f64)> {
        if !position.is_finite() {
            return None;
        }
        self.grid
            .nearest(position, &self.pos, |_| true)
            .map(|(s, d2)| (self.nodes[s as usize].id, d2.sqrt()))
    }

    /// Ids of the nodes within `radius_m` metres (inclusive) of `position`,
    /// nearest first (ties by id).
    pub fn within(&self, position: Vec2, radius_m: f64) -> Vec<u32> {
        let mut hits: Vec<(f64, u32)> = Vec::new();
        if position.is_finite() {
            self.grid
                .for_each_within(position, radius_m, &self.pos, |s, d2| {
                    hits.push((d2, self.nodes[s as usize].id));
                });
        }
        hits.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        hits.into_iter().map(|(_, id)| id).collect()
    }

    /// The nodes within `radius_m` metres (inclusive) of `position`, in
    /// internal (slot) order, the order of [`TopoMap::nodes`]: a spatial-hash
    /// query instead of a pass over every node.
    pub fn nodes_within(&self, position: Vec2, radius_m: f64) -> Vec<&crate::Node> {
        let mut slots: Vec<u32> = Vec::new();
        if position.is_finite() && radius_m >= 0.0 {
            self.grid
                .for_each_within(position, radius_m, &self.pos, |s, _| slots.push(s));
        }
        slots.sort_unstable();
        slots.into_iter().map(|s| &self.nodes[s as usize]).collect()
    }

    /// Among all nodes (any kind) within `radius_m` metres of `position`,
    /// the one whose feature is nearest to `feature`, with that distance
    /// `sim` (feature units); ties by id. `None` when no node is in range.
    pub fn nearest_in_feature_within(
        &self,
        position: Vec2,
        radius_m: f64,
        feature: &[f32],
    ) -> Result<Option<(u32, f64)>, TopoMapError> {
        check_position("position", position)?;
        self.check_feature(feature)?;
        Ok(self
            .best_in_feature(position, radius_m, feature, false)
            .map(|(s, d2)| (self.nodes[s as usize].id, d2.sqrt())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TopoMapConfig;

    fn map4() -> TopoMap {
        TopoMap::new(TopoMapConfig {
            feature_len: 4,
            ..Default::default()
        })
        .unwrap()
    }

    #[test]
    fn wrong_feature_length_and_nan_position_are_errors() {
        let mut m = map4();
        assert!(matches!(
            m.observe_landmark(Vec2::default(), &[0.0; 3], 0.0, None),
            Err(TopoMapError::FeatureLength {
                expected: 4,
                got: 3
            })
        ));
        assert!(m
            .observe_landmark(Vec2::new(f64::NAN, 0.0), &[0.0; 4], 0.0, None)
            .is_err());
        assert!(m
            .observe_landmark(Vec2::default(), &[f32::NAN, 0.0, 0.0, 0.0], 0.0, None)
            .is_err());
        assert!(m.is_empty());
    }

    #[test]
    fn subgoals_are_not_merged_with_detections() {
        let mut m = map4();
        let sg = m
            .add_node(NodeKind::Subgoal, Vec2::new(1.0, 0.0), vec![], 0.0, None)
            .unwrap();
        let o = m
            .observe_landmark(Vec2::new(1.0, 0.0), &[0.0; 4], 1.0, None)
            .unwrap();
        assert!(o.is_new());
        let (id, d) = m
            .nearest_in_feature_within(Vec2::new(1.0, 0.0), 1.0, &[0.0; 4])
            .unwrap()
            .unwrap();
        assert_eq!((id, d), (sg, 0.0), "any kind counts here, ties by id");
    }

    #[test]
    fn within_and_nearest_sort_by_distance() {
        let mut m = map4();
        let a = m
            .add_node(NodeKind::Start, Vec2::new(0.0, 0.0), vec![], 0.0, None)
            .unwrap();
        let b = m
            .add_node(NodeKind::Goal, Vec2::new(5.0, 0.0), vec![], 0.0, None)
            .unwrap();
        let c = m
            .add_node(NodeKind::Subgoal, Vec2::new(2.0, 0.0), vec![], 0.0, None)
            .unwrap();
        assert_eq!(m.within(Vec2::new(0.5, 0.0), 10.0), vec![a, c, b]);
        assert_eq!(m.within(Vec2::new(0.5, 0.0), 1.5), vec![a, c]);
        assert_eq!(m.nearest(Vec2::new(4.0, 0.0)), Some((b, 1.0)));
        assert_eq!(m.nearest(Vec2::new(f64::NAN, 0.0)), None);
    }
}
