//! The `ltvn` baseline, inspired by R. Wiyatno, A. Xu and L. Paull, "Lifelong
//! Topological Visual Navigation" (RA-L 2022), driving with our DWA.
//!
//! Before its episodes the agent is given one teach traversal of the world
//! (the harness's `teach` budget, the same as `placenav` and `ving`); the
//! harness then runs the episodes of a world **in order with one agent**
//! ([`Agent::lifelong`](toponav_core::Agent::lifelong)), so what it learns
//! in one episode helps the next.
//!
//! Building the graph ([`LtvnAgent::set_experience`]): the traversal's
//! keyframes become candidate places; `ving`'s temporal-distance model
//! (the network trained offline on training worlds, or the ridge head
//! fitted on the traversal) judges them; candidates are taken in a fixed shuffled
//! order and join the graph only when no place already in it is predicted
//! within `sparsify_s` (sampling-based sparsification, a sparse graph);
//! places predicted within the edge threshold of each other are joined
//! (`learned_edge_max_s` for the learned model, `edge_max_s` for the ridge
//! head).
//!
//! Per control step: localisation by the model, Dijkstra to the place
//! nearest the goal, the DWA to the next place, then straight at the goal.
//!
//! Lifelong refinement (kept across episodes):
//! - an edge the robot fails to traverse (no progress for
//!   `progress_timeout_s`) loses confidence: it costs `horizon_s` more, and
//!   a second failure without a success in between removes it;
//! - an edge it traverses gets the time it really took as its weight;
//! - when localisation puts the robot, confidently (within `sparsify_s`),
//!   at a place the graph does not join to the place it came from, that
//!   traversal becomes an edge weighted by the time it took (an edge the
//!   model had pruned, or never predicted);
//! - where the robot is farther than `add_place_s` (predicted) from every
//!   place, its current place joins the graph, linked to the last place by
//!   the driving time and to its neighbours by the model.
//!
//! # Faithful to Wiyatno et al. (2022)
//! - A sparse graph sampled from prior trajectories, with a learned
//!   reachability estimator deciding which nodes are redundant and which
//!   edges exist.
//! - Lifelong refinement from the robot's own navigation: failed edges are
//!   pruned, successful traversals strengthen or add edges, new places are
//!   added where the graph has none.
//!
//! # Adapted or simplified, and why
//! - **The reachability estimator** is `ving`'s temporal-distance network
//!   (an MLP on range ring keys, TopoNav's `f_ROI` features and the
//!   relative pose, trained offline on teach tours of training worlds; see
//!   [`crate::ving`]), not a CNN on images; `distance_model = "ridge"`
//!   fits [`crate::experience::ReachabilityHead`] on the one traversal
//!   given instead (the ablation). LTVN's edge confidences are reduced to a
//!   failure count (a penalty on the first failure, removal on the second)
//!   and the measured driving time replacing the prediction on success.
//! - **Waypoints from poses** through the initial pose the harness gives
//!   each episode (as `placenav` and `ving`); **goals are positions**.
//! - Sampling takes the traversal's places in a fixed hashed order rather
//!   than at random, so results do not depend on an RNG; at most
//!   `max_samples` places are sampled.

mod agent;

pub use agent::{LtvnAgent, LTVN_AGENT_NAME};
