//! Graph building and localisation with a [`TemporalDistance`] model (the
//! learned network or the per-tour [`ReachabilityHead`]), shared by `ving`
//! and `ltvn`.

use super::config::ExperienceConfig;
use super::descriptor::PlaceDescriptor;
use super::graph::{PlaceGraph, PlaceNode};
use super::reachability::ReachabilityHead;
use super::temporal_distance::TemporalDistance;
use toponav_core::Pose2;

/// Fits the head on `places` (recording order).
pub fn fit_head(places: &[PlaceNode], cfg: &ExperienceConfig, speed_mps: f64) -> ReachabilityHead {
    let triples: Vec<_> = places
        .iter()
        .map(|p| (p.pose, p.descriptor.clone(), p.time_s))
        .collect();
    ReachabilityHead::fit(&triples, cfg.horizon_s, cfg.negative_radius_m, speed_mps)
}

/// The model's temporal distance between two places, seconds, taken as the
/// larger of the two directions (edges are undirected).
pub fn edge_time(head: &dyn TemporalDistance, a: &PlaceNode, b: &PlaceNode) -> f64 {
    head.predict(&a.pose, &a.descriptor, &b.pose, &b.descriptor)
        .max(head.predict(&b.pose, &b.descriptor, &a.pose, &a.descriptor))
}

/// Joins place `i` to every other place within `edge_candidate_m` whose
/// predicted temporal distance is at most the model's edge threshold
/// ([`ExperienceConfig::edge_max_for`]; weight: that time); returns the
/// edges added.
pub fn connect_place(
    graph: &mut PlaceGraph,
    head: &dyn TemporalDistance,
    cfg: &ExperienceConfig,
    i: usize,
) -> usize {
    let mut added = 0;
    let a = graph.nodes()[i].clone();
    for j in 0..graph.len() {
        if j == i {
            continue;
        }
        let b = &graph.nodes()[j];
        if a.pose.position().dist(b.pose.position()) > cfg.edge_candidate_m {
            continue;
        }
        let t = edge_time(head, &a, b);
        if t <= cfg.edge_max_for(head.kind()) && graph.edge(i, j).is_none() {
            graph.set_edge(i, j, t);
            added += 1;
        }
    }
    added
}

/// Where the robot is on the graph: the place with the smallest predicted
/// temporal distance from the current observation (pose in the map frame
/// and descriptor). Places within twice `edge_candidate_m` of the pose are
/// judged with the pose; when the model can judge from appearance alone
/// (the learned network), every other place is judged from appearance, so
/// that a robot whose odometry has drifted can still be recognised far from
/// where it believes it is (a far place must be predicted
/// `relocalise_margin_s` closer than the best near one). With a model that needs poses (the ridge head)
/// only the near places count, and the nearest place when none is that
/// close. Returns the place and the predicted time, seconds.
pub fn localise(
    graph: &PlaceGraph,
    head: &dyn TemporalDistance,
    cfg: &ExperienceConfig,
    pose: Pose2,
    desc: &PlaceDescriptor,
) -> Option<(usize, f64)> {
    let radius = 2.0 * cfg.edge_candidate_m;
    let nodes = graph.nodes();
    let is_near: Vec<bool> = nodes
        .iter()
        .map(|n| pose.position().dist(n.pose.position()) <= radius)
        .collect();
    let pick = |want: bool| -> Vec<&PlaceNode> {
        nodes
            .iter()
            .zip(&is_near)
            .filter(|(_, &k)| k == want)
            .map(|(n, _)| n)
            .collect()
    };
    let near_t = head.predict_to(&pose, desc, &pick(true));
    let near_best = near_t.iter().copied().fold(f64::INFINITY, f64::min);
    // A far place is compared at its time plus the margin, so it cannot win
    // once a near place is predicted below the margin: its appearance is
    // not judged at all then.
    let margin = cfg.relocalise_margin_s;
    let far = pick(false);
    let far_t = if far.is_empty() || near_best < margin {
        None
    } else {
        head.predict_appearance_to(desc, &far)
    };
    let (mut near_t, mut far_t) = (near_t.into_iter(), far_t.map(Vec::into_iter));
    let mut best: Option<(usize, f64, f64)> = None;
    for (i, &k) in is_near.iter().enumerate() {
        let scored = if k {
            near_t.next().map(|t| (t, t))
        } else {
            far_t
                .as_mut()
                .and_then(Iterator::next)
                .map(|t| (t + margin, t))
        };
        if let Some((c, t)) = scored {
            if best.is_none_or(|(_, bc, _)| c < bc) {
                best = Some((i, c, t));
            }
        }
    }
    let best = best.map(|(i, _, t)| (i, t));
    best.or_else(|| {
        graph
            .nearest(pose.position())
            .map(|i| (i, head.horizon_s()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model that reads place identity from the first ring bin: with
    /// poses it predicts distance at 1 m/s; from appearance alone, 0.5 s for
    /// the same bin and the horizon otherwise.
    #[derive(Debug)]
    struct ByRing;

    impl TemporalDistance for ByRing {
        fn predict(&self, a: &Pose2, _: &PlaceDescriptor, b: &Pose2, _: &PlaceDescriptor) -> f64 {
            a.position().dist(b.position()).min(10.0)
        }
        fn predict_appearance_to(
            &self,
            da: &PlaceDescriptor,
            to: &[&PlaceNode],
        ) -> Option<Vec<f64>> {
            Some(
                to.iter()
                    .map(|n| {
                        if n.descriptor.ring == da.ring {
                            0.5
                        } else {
                            10.0
                        }
                    })
                    .collect(),
            )
        }
        fn horizon_s(&self) -> f64 {
            10.0
        }
        fn rmse_s(&self) -> f64 {
            f64::NAN
        }
        fn kind(&self) -> crate::experience::DistanceModel {
            crate::experience::DistanceModel::Learned
        }
    }

    fn place(x: f64, id: f32) -> PlaceNode {
        PlaceNode {
            pose: Pose2::new(x, 0.0, 0.0),
            descriptor: PlaceDescriptor {
                ring: vec![id],
                feature: Vec::new(),
                code: Vec::new(),
            },
            time_s: x,
        }
    }

    #[test]
    fn localisation_searches_the_whole_graph_when_the_model_can() {
        let mut g = PlaceGraph::new();
        for (x, id) in [(0.0, 0.0), (3.0, 1.0), (40.0, 2.0)] {
            g.add_node(place(x, id));
        }
        let cfg = ExperienceConfig {
            relocalise_margin_s: 0.0,
            ..ExperienceConfig::default()
        };
        // Odometry says 2 m; the robot sees place 2, 38 m away.
        let seen = PlaceDescriptor {
            ring: vec![2.0],
            feature: Vec::new(),
            code: Vec::new(),
        };
        let pose = Pose2::new(2.0, 0.0, 0.0);
        assert_eq!(localise(&g, &ByRing, &cfg, pose, &seen), Some((2, 0.5)));
        // What it sees matches nothing: the nearest place by pose.
        let unknown = PlaceDescriptor {
            ring: vec![7.0],
            feature: Vec::new(),
            code: Vec::new(),
        };
        assert_eq!(localise(&g, &ByRing, &cfg, pose, &unknown), Some((1, 1.0)));
        // With a margin the far place must be predicted that much closer.
        let strict = ExperienceConfig {
            relocalise_margin_s: 1.0,
            ..cfg.clone()
        };
        assert_eq!(localise(&g, &ByRing, &strict, pose, &seen), Some((1, 1.0)));
        // The ridge head needs poses: only places near the odometry pose.
        let head = ReachabilityHead::distance_only(1.0, 10.0);
        assert_eq!(localise(&g, &head, &cfg, pose, &seen).map(|b| b.0), Some(1));
    }
}
