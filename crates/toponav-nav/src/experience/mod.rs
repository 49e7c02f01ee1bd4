//! What the experience-based baselines share (`placenav`, `ving`, `ltvn`):
//! place descriptors, the place graph, the reachability head, the route
//! follower and their settings.
//!
//! These methods navigate on a graph built from a prior traversal of the
//! environment (a [`toponav_core::Experience`], given through
//! [`toponav_core::Agent::set_experience`]); every episode's initial pose on
//! that map is given through [`toponav_core::Agent::set_initial_pose`], as an
//! operator does on a robot. How the traversal is recorded (its budget) is
//! the harness's business (`toponav-eval`'s `teach` module) and the same for
//! every method that uses one.

mod config;
mod descriptor;
mod follower;
mod global_localiser;
mod graph;
mod place_encoder;
mod reach_graph;
mod reachability;
mod temporal_distance;

pub use config::{DistanceModel, ExperienceConfig, PlaceAppearance};
pub use descriptor::{PlaceDescriptor, RINGS, RING_M};
pub use follower::{RouteEvent, RouteFollower};
pub use global_localiser::GlobalLocaliser;
pub use graph::{PlaceGraph, PlaceNode};
pub use place_encoder::PlaceEncoder;
pub use reach_graph::{connect_place, edge_time, fit_head, localise};
pub use reachability::ReachabilityHead;
pub use temporal_distance::{
    pair_feature_len, pair_features, TemporalDistance, POSE_FEATURES, POSE_SCALE_M,
};

use toponav_core::{AgentSummary, Experience, Pose2};

/// The places of a traversal: its keyframes at least `spacing_m` apart
/// along the driven path (the first always), with their descriptors.
pub fn places_from(experience: &Experience, spacing_m: f64) -> Vec<PlaceNode> {
    places_with_keyframes(experience, spacing_m)
        .into_iter()
        .map(|(p, _)| p)
        .collect()
}

/// The places of a traversal ([`places_from`], `cfg.node_spacing_m`
/// apart) and the temporal-distance head that connects them: `model`, the
/// learned network, when given, else a ridge head fitted on these places
/// ([`fit_head`]); what `ving` and `ltvn` build their graphs from.
pub fn places_and_head(
    experience: &Experience,
    cfg: &ExperienceConfig,
    model: Option<&std::sync::Arc<dyn TemporalDistance>>,
    speed_mps: f64,
) -> (Vec<PlaceNode>, std::sync::Arc<dyn TemporalDistance>) {
    let places = places_from(experience, cfg.node_spacing_m);
    let head: std::sync::Arc<dyn TemporalDistance> = match model {
        Some(m) => m.clone(),
        None => std::sync::Arc::new(fit_head(&places, cfg, speed_mps)),
    };
    (places, head)
}

/// [`places_from`] with the index of each place's keyframe.
pub fn places_with_keyframes(experience: &Experience, spacing_m: f64) -> Vec<(PlaceNode, usize)> {
    let mut out: Vec<(PlaceNode, usize)> = Vec::new();
    let mut travelled = 0.0;
    let mut prev: Option<Pose2> = None;
    for (i, k) in experience.keyframes.iter().enumerate() {
        if !(k.pose.is_finite() && k.time_s.is_finite()) {
            continue;
        }
        if let Some(p) = prev {
            travelled += p.position().dist(k.pose.position());
        }
        prev = Some(k.pose);
        if out.is_empty() || travelled >= spacing_m {
            travelled = 0.0;
            let node = PlaceNode {
                pose: k.pose,
                descriptor: PlaceDescriptor::new(&k.scan, &k.detections),
                time_s: k.time_s,
            };
            out.push((node, i));
        }
    }
    out
}

/// The graph as an agent summary in the episode's odom frame (`start_in_map`
/// is the episode's initial pose on the map), with the chosen subgoals and
/// counters.
pub fn graph_summary(
    graph: &PlaceGraph,
    start_in_map: Pose2,
    subgoals: &[toponav_core::Vec2],
    counters: &[(&str, f64)],
) -> AgentSummary {
    let to_odom = |p: Pose2| start_in_map.inverse_transform(p.position());
    let nodes = graph.nodes();
    AgentSummary {
        nodes: nodes
            .iter()
            .map(|n| (to_odom(n.pose), "place".to_string()))
            .collect(),
        edges: graph
            .edges()
            .map(|(a, b, _)| (to_odom(nodes[a].pose), to_odom(nodes[b].pose)))
            .collect(),
        subgoals: subgoals.to_vec(),
        counters: counters.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        ..AgentSummary::default()
    }
}
