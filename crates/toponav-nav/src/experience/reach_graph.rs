//! Graph building and localisation with a [`ReachabilityHead`], shared by
//! `ving` and `ltvn`.

use super::config::ExperienceConfig;
use super::descriptor::PlaceDescriptor;
use super::graph::{PlaceGraph, PlaceNode};
use super::reachability::ReachabilityHead;
use toponav_core::Pose2;

/// Fits the head on `places` (recording order).
pub fn fit_head(places: &[PlaceNode], cfg: &ExperienceConfig, speed_mps: f64) -> ReachabilityHead {
    let triples: Vec<_> = places
        .iter()
        .map(|p| (p.pose, p.descriptor.clone(), p.time_s))
        .collect();
    ReachabilityHead::fit(&triples, cfg.horizon_s, cfg.negative_radius_m, speed_mps)
}

/// The head's temporal distance between two places, seconds, taken as the
/// larger of the two directions (edges are undirected).
pub fn edge_time(head: &ReachabilityHead, a: &PlaceNode, b: &PlaceNode) -> f64 {
    head.predict(&a.pose, &a.descriptor, &b.pose, &b.descriptor)
        .max(head.predict(&b.pose, &b.descriptor, &a.pose, &a.descriptor))
}

/// Joins place `i` to every other place within `edge_candidate_m` whose
/// predicted temporal distance is at most `edge_max_s` (weight: that
/// time); returns the edges added.
pub fn connect_place(
    graph: &mut PlaceGraph,
    head: &ReachabilityHead,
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
        if t <= cfg.edge_max_s && graph.edge(i, j).is_none() {
            graph.set_edge(i, j, t);
            added += 1;
        }
    }
    added
}

/// Where the robot is on the graph: the place with the smallest predicted
/// temporal distance from the current observation (pose in the map frame
/// and descriptor), among places within twice `edge_candidate_m`; the
/// nearest place when none is that close. Returns the place and the
/// predicted time, seconds.
pub fn localise(
    graph: &PlaceGraph,
    head: &ReachabilityHead,
    cfg: &ExperienceConfig,
    pose: Pose2,
    desc: &PlaceDescriptor,
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, n) in graph.nodes().iter().enumerate() {
        if pose.position().dist(n.pose.position()) > 2.0 * cfg.edge_candidate_m {
            continue;
        }
        let t = head.predict(&pose, desc, &n.pose, &n.descriptor);
        if best.is_none_or(|(_, bt)| t < bt) {
            best = Some((i, t));
        }
    }
    best.or_else(|| {
        graph
            .nearest(pose.position())
            .map(|i| (i, head.horizon_s()))
    })
}
