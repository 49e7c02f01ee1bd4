//! TopoNav's topological map `M = (V, E)` (Section "Topological Mapping" of
//! the paper): landmark, subgoal, start and goal nodes with feature vectors
//! `f_i`, undirected edges recording traversability, and what the agent
//! needs around them:
//!
//! - `IsNewNode` of Algorithm 2 ([`TopoMap::is_new_node`],
//!   [`TopoMap::observe_landmark`]): a detection is a new node when its
//!   feature distance `sim` (Eq. "similarity") to every landmark within a
//!   spatial gate exceeds a threshold; otherwise it refines that landmark;
//! - frontier bookkeeping for `r_fe` ([`TopoMap::mark_explored`]);
//! - a hash-grid spatial index ([`TopoMap::nearest`], [`TopoMap::within`]);
//! - planning over traversable edges ([`TopoMap::shortest_path`], A*;
//!   [`TopoMap::distances_from`], Dijkstra);
//! - `topomap.json` persistence ([`TopoMap::save`], [`TopoMap::load`]) and
//!   GraphML export ([`TopoMap::to_graphml`]).
//!
//! Positions are metres in the map frame (the odom frame the agent works
//! in); times are seconds on the caller's clock.
//!
//! ```
//! use toponav_map::prelude::*;
//! use toponav_core::Vec2;
//!
//! let mut map = TopoMap::new(TopoMapConfig { feature_len: 4, ..Default::default() })?;
//! let tree = [1.0, 0.0, 0.0, 0.0];
//! let rock = [0.0, 1.0, 0.0, 0.0];
//! let a = map.observe_landmark(Vec2::new(2.0, 0.0), &tree, 0.0, Some("tree"))?;
//! // The same tree seen again from elsewhere, 20 cm off: merged.
//! assert_eq!(map.observe_landmark(Vec2::new(2.2, 0.0), &tree, 1.0, None)?, Observation::Merged(a.id()));
//! // A rock next to it, and an identical-looking tree 30 m away: new nodes.
//! let b = map.observe_landmark(Vec2::new(3.0, 1.0), &rock, 2.0, Some("rock"))?;
//! let c = map.observe_landmark(Vec2::new(32.0, 0.0), &tree, 3.0, Some("tree"))?;
//! assert!(b.is_new() && c.is_new());
//! map.record_traversal(a.id(), b.id(), true, 1.6)?;
//! map.connect(b.id(), c.id(), 29.5)?;
//! let (path, cost) = map.shortest_path(a.id(), c.id()).expect("connected");
//! assert_eq!(path, vec![a.id(), b.id(), c.id()]);
//! assert!(cost >= 31.0);
//! // The agent explores around the first tree: it is no longer a frontier.
//! let reached = map.mark_explored(Vec2::new(2.0, 0.0), 4.0)?;
//! assert!(reached.contains(&a.id()));
//! # Ok::<(), toponav_map::TopoMapError>(())
//! ```
#![warn(missing_docs)]

pub mod bench;
pub mod config;
pub mod edge;
pub mod error;
mod explored;
pub mod files;
mod frontier;
pub mod graphml;
mod links;
mod map;
pub mod node;
mod observe;
mod persist;
mod planner;
mod search_state;
mod spatial;

pub use bench::{bench_graph, SplitMix64};
pub use config::TopoMapConfig;
pub use edge::Edge;
pub use error::TopoMapError;
pub use map::TopoMap;
pub use node::{landmark_position, sim, Node, NodeKind, Observation};
pub use persist::{MAX_EDGES, MAX_EXPLORED_CELLS, MAX_NODES, SCHEMA_VERSION};

/// Everything a user of the map usually needs.
pub mod prelude {
    pub use crate::config::TopoMapConfig;
    pub use crate::edge::Edge;
    pub use crate::error::TopoMapError;
    pub use crate::map::TopoMap;
    pub use crate::node::{landmark_position, sim, Node, NodeKind, Observation};
}
