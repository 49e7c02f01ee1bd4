//! The `ving` baseline, inspired by D. Shah, B. Eysenbach, G. Kahn, N. Rhinehart
//! and S. Levine, "ViNG: Learning Open-World Navigation with Visual Goals"
//! (ICRA 2021), driving with our DWA.
//!
//! Before its episodes the agent is given one teach traversal of the world
//! (the harness's `teach` budget, the same for every method that uses one).
//!
//! Building the graph ([`VingAgent::set_experience`]):
//! 1. the traversal's keyframes become places every `node_spacing_m`;
//! 2. a reachability head ([`ReachabilityHead`](crate::experience::ReachabilityHead))
//!    is trained on the traversal to predict the temporal distance between
//!    two places (positives: pairs within `horizon_s` of each other in time,
//!    target their time; negatives: pairs close in space but far in time);
//! 3. every pair of places within `edge_candidate_m` gets an edge weighted
//!    by the predicted time; edges predicted longer than `edge_max_s` are
//!    pruned as unreachable.
//!
//! Per control step ([`VingAgent`]): every `decision_period_s` the robot is
//! localised at the place with the smallest predicted time from the current
//! observation; Dijkstra gives the shortest route (in predicted seconds) to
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
//! - **The distance model** is a ridge regression on pose differences and
//!   descriptor distances (range ring key, mean `f_ROI` of TopoNav's
//!   detector), trained on the one traversal the method is given, instead
//!   of a CNN on image pairs trained on hours of offline data: our budget
//!   of prior experience is one traversal per world, the same for every
//!   method. Using the recorded relative poses is what makes the head
//!   useful with so little data; it still learns that places that look
//!   different at the same distance (a wall between them) are farther.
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
