//! The topological map `M = (V, E)` (Section "Topological Mapping"): node
//! and edge storage and the graph-editing API. Landmark observation,
//! frontiers, planning and files live in sibling modules as further `impl
//! TopoMap` blocks.

use crate::config::TopoMapConfig;
use crate::edge::Edge;
use crate::error::{check_position, check_time, TopoMapError};
use crate::explored::ExploredGrid;
use crate::node::{Node, NodeKind};
use crate::search_state::ScratchCell;
use crate::spatial::{FastMap, SpatialHash};
use toponav_core::Vec2;

/// One adjacency entry: neighbour's dense slot, edge index, planning cost
/// (infinite when the edge is not traversable), kept in step with the edge.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Adj {
    pub(crate) to: u32,
    pub(crate) edge: u32,
    pub(crate) cost: f64,
}

/// A topological map grown on the fly: landmark, subgoal, start and goal
/// nodes joined by undirected edges that record traversability.
///
/// Node ids are stable and never reused. Internally every node has a dense
/// slot (ids may have gaps after removals), which keeps planning on flat
/// arrays; a hash grid over positions keeps gating and radius queries local.
#[derive(Debug, Clone)]
pub struct TopoMap {
    pub(crate) config: TopoMapConfig,
    /// Nodes by dense slot.
    pub(crate) nodes: Vec<Node>,
    /// `nodes[slot].position`, contiguous for the planner and the grid.
    pub(crate) pos: Vec<Vec2>,
    /// Adjacency by dense slot.
    pub(crate) adj: Vec<Vec<Adj>>,
    pub(crate) slot_of: FastMap<u32, u32>,
    pub(crate) edges: Vec<Edge>,
    /// `(smaller id, larger id)` -> index into `edges`.
    pub(crate) edge_of: FastMap<(u32, u32), u32>,
    pub(crate) grid: SpatialHash,
    pub(crate) explored: ExploredGrid,
    pub(crate) next_id: u32,
    /// Nodes whose `frontier` flag is set (kept by every change of a
    /// flag, so counting frontiers costs nothing on a large map).
    pub(crate) frontier_nodes: usize,
    pub(crate) scratch: ScratchCell,
}

/// Nodes an episode may add to a prior map before any of its arrays is
/// reallocated ([`TopoMap::clone_for_episode`]).
pub const EPISODE_GROWTH_NODES: usize = 4096;

#[inline]
pub(crate) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

impl Default for TopoMap {
    fn default() -> Self {
        Self::with_config_unchecked(TopoMapConfig::default())
    }
}

impl TopoMap {
    /// An empty map; fails when the config is out of range.
    pub fn new(config: TopoMapConfig) -> Result<Self, TopoMapError> {
        config.validate()?;
        Ok(Self::with_config_unchecked(config))
    }

    pub(crate) fn with_config_unchecked(config: TopoMapConfig) -> Self {
        Self {
            grid: SpatialHash::new(config.spatial_gate_m),
            explored: ExploredGrid::new(config.explored_cell_m),
            config,
            nodes: Vec::new(),
            pos: Vec::new(),
            adj: Vec::new(),
            slot_of: FastMap::default(),
            edges: Vec::new(),
            edge_of: FastMap::default(),
            next_id: 0,
            frontier_nodes: 0,
            scratch: ScratchCell::default(),
        }
    }

    /// Reserves room for `nodes` more nodes and `edges` more edges, so that
    /// growing the map by that much never reallocates (a clone has no spare
    /// capacity: the first node or edge added to a cloned 100,000-node map
    /// would copy every array, milliseconds inside one control step).
    pub fn reserve(&mut self, nodes: usize, edges: usize) {
        self.nodes.reserve(nodes);
        self.pos.reserve(nodes);
        self.adj.reserve(nodes);
        self.slot_of.reserve(nodes);
        self.grid.reserve(nodes);
        self.edges.reserve(edges);
        self.edge_of.reserve(edges);
    }

    /// A copy of this map with room for one episode's growth
    /// ([`EPISODE_GROWTH_NODES`] nodes, twice as many edges; see
    /// [`TopoMap::reserve`]): what an agent starts an episode from when it
    /// has a prior map.
    pub fn clone_for_episode(&self) -> TopoMap {
        let mut m = self.clone();
        m.reserve(EPISODE_GROWTH_NODES, 2 * EPISODE_GROWTH_NODES);
        m
    }

    /// The configuration in force.
    pub fn config(&self) -> &TopoMapConfig {
        &self.config
    }
    /// Number of nodes (`N_tn` of `r_fe`).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// Whether the map has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }
    /// The id the next node will get.
    pub fn next_id(&self) -> u32 {
        self.next_id
    }
    /// The node with this id.
    pub fn node(&self, id: u32) -> Option<&Node> {
        self.slot_of.get(&id).map(|&s| &self.nodes[s as usize])
    }
    /// Whether a node has this id.
    pub fn contains(&self, id: u32) -> bool {
        self.slot_of.contains_key(&id)
    }
    /// All nodes, in internal (slot) order.
    pub fn nodes(&self) -> impl Iterator<Item = &Node> + '_ {
        self.nodes.iter()
    }
    /// All edges, in internal order.
    pub fn edges(&self) -> impl Iterator<Item = &Edge> + '_ {
        self.edges.iter()
    }
    /// The edge joining `a` and `b` (either order).
    pub fn edge(&self, a: u32, b: u32) -> Option<&Edge> {
        self.edge_of
            .get(&edge_key(a, b))
            .map(|&i| &self.edges[i as usize])
    }
    /// Neighbours of `id` with the joining edge (empty for unknown ids).
    pub fn neighbors(&self, id: u32) -> impl Iterator<Item = (u32, &Edge)> + '_ {
        let list: &[Adj] = match self.slot_of.get(&id) {
            Some(&s) => &self.adj[s as usize],
            None => &[],
        };
        list.iter()
            .map(move |a| (self.nodes[a.to as usize].id, &self.edges[a.edge as usize]))
    }

    pub(crate) fn slot(&self, id: u32) -> Result<u32, TopoMapError> {
        self.slot_of
            .get(&id)
            .copied()
            .ok_or(TopoMapError::UnknownNode(id))
    }

    pub(crate) fn check_feature(&self, feature: &[f32]) -> Result<(), TopoMapError> {
        if feature.len() != self.config.feature_len {
            return Err(TopoMapError::FeatureLength {
                expected: self.config.feature_len,
                got: feature.len(),
            });
        }
        if let Some(i) = feature.iter().position(|v| !v.is_finite()) {
            return Err(TopoMapError::arg(
                "feature",
                format!("component {i} is not finite"),
            ));
        }
        Ok(())
    }

    /// Adds a node and returns its new id. `feature` must have
    /// `feature_len` finite components; for kinds other than
    /// [`NodeKind::Landmark`] an empty vector stands for "no appearance" and
    /// is stored as zeros. The node starts with one observation, no visit,
    /// and its frontier flag from the explored grid.
    pub fn add_node(
        &mut self,
        kind: NodeKind,
        position: Vec2,
        mut feature: Vec<f32>,
        time_s: f64,
        landmark_class: Option<String>,
    ) -> Result<u32, TopoMapError> {
        check_position("position", position)?;
        check_time(time_s)?;
        if feature.is_empty() && kind != NodeKind::Landmark {
            feature = vec![0.0; self.config.feature_len];
        }
        self.check_feature(&feature)?;
        if self.next_id == u32::MAX {
            return Err(TopoMapError::IdsExhausted);
        }
        let id = self.next_id;
        self.next_id += 1;
        let frontier = self.is_frontier_at(position);
        self.insert_node(Node {
            id,
            kind,
            position,
            feature,
            visits: 0,
            observations: 1,
            first_seen_s: time_s,
            last_seen_s: time_s,
            frontier,
            landmark_class,
        });
        Ok(id)
    }

    /// Stores an already validated node (its id must be unused).
    pub(crate) fn insert_node(&mut self, node: Node) -> u32 {
        let slot = self.nodes.len() as u32;
        self.slot_of.insert(node.id, slot);
        self.grid.insert(slot, node.position);
        self.pos.push(node.position);
        self.adj.push(Vec::new());
        self.frontier_nodes += node.frontier as usize;
        self.nodes.push(node);
        slot
    }

    /// Removes a node and every edge touching it; returns the node. Its id
    /// is never handed out again.
    pub fn remove_node(&mut self, id: u32) -> Result<Node, TopoMapError> {
        let s = self.slot(id)?;
        let neighbours: Vec<u32> = self.adj[s as usize]
            .iter()
            .map(|a| self.nodes[a.to as usize].id)
            .collect();
        for n in neighbours {
            self.remove_edge_at(edge_key(id, n));
        }
        let su = s as usize;
        self.grid.remove(s, self.pos[su]);
        self.slot_of.remove(&id);
        let last = (self.nodes.len() - 1) as u32;
        let node = self.nodes.swap_remove(su);
        self.frontier_nodes -= node.frontier as usize;
        self.pos.swap_remove(su);
        self.adj.swap_remove(su);
        if s != last {
            self.slot_of.insert(self.nodes[su].id, s);
            self.grid.rename(last, s, self.pos[su]);
            for i in 0..self.adj[su].len() {
                let to = self.adj[su][i].to as usize;
                for e in self.adj[to].iter_mut().filter(|e| e.to == last) {
                    e.to = s;
                }
            }
        }
        Ok(node)
    }

    /// Moves node `slot` to `p`, keeping the grid and incident edge costs
    /// (which depend on the straight-line distance) in step.
    pub(crate) fn set_position(&mut self, slot: u32, p: Vec2) {
        let s = slot as usize;
        self.grid.relocate(slot, self.pos[s], p);
        self.pos[s] = p;
        self.nodes[s].position = p;
        for i in 0..self.adj[s].len() {
            let idx = self.adj[s][i].edge as usize;
            let straight = self.straight_m(idx);
            self.edges[idx].refresh_cost(straight, &self.config);
            self.sync_adj(idx);
        }
    }
}

/// Two maps are equal when they hold the same config, id counter, nodes
/// (by id), edges (by endpoints) and explored cells, whatever their
/// internal order.
impl PartialEq for TopoMap {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.next_id == other.next_id
            && self.nodes.len() == other.nodes.len()
            && self.edges.len() == other.edges.len()
            && self.explored == other.explored
            && self.nodes.iter().all(|n| other.node(n.id) == Some(n))
            && self.edges.iter().all(|e| other.edge(e.a, e.b) == Some(e))
    }
}
