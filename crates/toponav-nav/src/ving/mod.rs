//! The `ving` baseline, inspired by D. Shah, B. Eysenbach, G. Kahn, N. Rhinehart
//! and S. Levine, "ViNG: Learning Open-World Navigation with Visual Goals"
//! (ICRA 2021), driving with our DWA.
//!
//! Before its episodes the agent is given one teach traversal of the world
//! (the harness's `teach` budget, the same for every method that uses one).
//!
//! Building the graph ([`VingAgent::set_experience`]):
//! 1. the traversal's keyframes become places every `node_spacing_m`;
//! 2. a temporal-distance model ([`TemporalDistance`](crate::experience::TemporalDistance))
//!    predicts the driving time between two places: by default the
//!    network trained offline on teach tours of training worlds
//!    (`toponav_learn::distance`, `[experience] distance_model =
//!    "learned"`); with `"ridge"`, a ridge head
//!    ([`ReachabilityHead`](crate::experience::ReachabilityHead)) fitted on
//!    this world's traversal;
//! 3. every pair of places within `edge_candidate_m` gets an edge weighted
//!    by the predicted time; edges predicted longer than the threshold
//!    (`learned_edge_max_s`, or `edge_max_s` for the ridge head) are pruned
//!    as unreachable.
//!
//! Per control step ([`VingAgent`]): every `decision_period_s` the robot is
//! localised at the place with the smallest predicted time from the current
//! observation (places near the odometry pose with the relative pose, the
//! rest of the graph from appearance alone when the model can, by
//! `relocalise_margin_s`; [`localise`](crate::experience::localise));
//! Dijkstra gives the shortest route (in predicted seconds) to
//! the place nearest the goal; the DWA drives to the next place (waypoint
//! following), then straight at the goal. An edge that makes no progress
//! for `progress_timeout_s` is removed and the route re-planned.
//!
//! # Faithful to Shah et al. (2021)
//! - A graph over prior observations whose edge weights are a learned
//!   temporal distance, with edges beyond a reachability threshold pruned.
//! - Localisation by the same distance model; shortest-path planning on the
//!   predicted distances; waypoint following to the next node.
//! - Edges the robot fails to traverse are removed and it re-plans.
//!
//! # Adapted or simplified, and why
//! - **The distance model** is a small MLP over place descriptors (LiDAR
//!   range ring keys and the mean `f_ROI` of TopoNav's detector: their
//!   elementwise product and difference) and, when known, the relative
//!   pose, trained offline on teach tours of 20 training worlds per
//!   scenario (`toponav train-distance`; `assets/distance/`), not a CNN on
//!   image pairs trained on hours of robot data. Its targets are ViNG's
//!   temporal distances within a trajectory, plus revisits of the same
//!   area in line of sight, labelled with the straight-line drive
//!   (`toponav_learn::distance::pairs`). The relative pose is an input
//!   because our descriptors are far weaker than ViNG's image features;
//!   the network also judges a pair without it, which localisation uses
//!   away from the odometry pose. The ridge head of earlier versions
//!   (fitted on the one traversal of the world, with pose differences)
//!   stays as `distance_model = "ridge"`, the ablation.
//! - **Waypoints from poses.** ViNG's controller predicts waypoints from
//!   image pairs; ours drives to the next place's recorded pose in the odom
//!   frame, through the initial pose the harness gives.
//! - **Goals are positions**: routes end at the place nearest the goal,
//!   from which the robot drives straight at the goal.
//! - **Undirected edges**, weighted by the larger of the two predicted
//!   directions (our robot drives both ways alike).
//! - Removed edges come back at the next episode (`ving` does not learn
//!   across episodes; that is `ltvn`).

mod agent;

pub use agent::{VingAgent, VING_AGENT_NAME};
