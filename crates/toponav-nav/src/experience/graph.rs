//! The graph that the experience-based baselines navigate: places (nodes
//! with a map-frame pose and a descriptor) joined by weighted, undirected
//! edges, with Dijkstra's shortest paths.

use super::descriptor::PlaceDescriptor;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use toponav_core::{Pose2, Vec2};

/// One place of the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceNode {
    /// Where the place was recorded, map frame (metres, radians).
    pub pose: Pose2,
    /// Its appearance.
    pub descriptor: PlaceDescriptor,
    /// Time of the recording in the traversal it came from, seconds
    /// (`f64::NAN` for places added while navigating).
    pub time_s: f64,
}

/// Places and weighted edges; edge weights are costs (seconds or metres,
/// as the method using the graph decides), finite and non-negative.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlaceGraph {
    nodes: Vec<PlaceNode>,
    adj: Vec<Vec<(usize, f64)>>,
}

#[derive(PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on cost, ties on the lower index (deterministic).
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

impl PlaceGraph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a place and returns its index.
    pub fn add_node(&mut self, node: PlaceNode) -> usize {
        self.nodes.push(node);
        self.adj.push(Vec::new());
        self.nodes.len() - 1
    }

    /// The places.
    pub fn nodes(&self) -> &[PlaceNode] {
        &self.nodes
    }

    /// Number of places.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no places.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Adds (or re-weights) the edge `a - b` with cost `w`; self-loops,
    /// unknown indices and non-finite or negative costs are ignored.
    pub fn set_edge(&mut self, a: usize, b: usize, w: f64) {
        if a == b || a >= self.len() || b >= self.len() || !(w.is_finite() && w >= 0.0) {
            return;
        }
        for (x, y) in [(a, b), (b, a)] {
            match self.adj[x].iter_mut().find(|e| e.0 == y) {
                Some(e) => e.1 = w,
                None => self.adj[x].push((y, w)),
            }
        }
    }

    /// Removes the edge `a - b`; returns whether it existed.
    pub fn remove_edge(&mut self, a: usize, b: usize) -> bool {
        if a >= self.len() || b >= self.len() {
            return false;
        }
        let before = self.adj[a].len();
        self.adj[a].retain(|e| e.0 != b);
        self.adj[b].retain(|e| e.0 != a);
        before != self.adj[a].len()
    }

    /// Cost of the edge `a - b`, if there is one.
    pub fn edge(&self, a: usize, b: usize) -> Option<f64> {
        self.adj.get(a)?.iter().find(|e| e.0 == b).map(|e| e.1)
    }

    /// Neighbours of `a` with the edge costs.
    pub fn neighbours(&self, a: usize) -> &[(usize, f64)] {
        self.adj.get(a).map_or(&[], |v| v.as_slice())
    }

    /// Number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.adj.iter().map(|v| v.len()).sum::<usize>() / 2
    }

    /// Every edge once (`a < b`), in index order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.adj.iter().enumerate().flat_map(|(a, v)| {
            v.iter()
                .filter(move |e| e.0 > a)
                .map(move |e| (a, e.0, e.1))
        })
    }

    /// The place nearest to `p` (map frame), the lowest index on ties.
    pub fn nearest(&self, p: Vec2) -> Option<usize> {
        self.nodes
            .iter()
            .enumerate()
            .min_by(|a, b| {
                a.1.pose
                    .position()
                    .dist(p)
                    .total_cmp(&b.1.pose.position().dist(p))
                    .then(a.0.cmp(&b.0))
            })
            .map(|(i, _)| i)
    }

    /// The cheapest path from `from` to `to` (both included) and its cost,
    /// or `None` when they are not connected.
    pub fn shortest_path(&self, from: usize, to: usize) -> Option<(Vec<usize>, f64)> {
        if from >= self.len() || to >= self.len() {
            return None;
        }
        let mut dist = vec![f64::INFINITY; self.len()];
        let mut prev = vec![usize::MAX; self.len()];
        let mut heap = BinaryHeap::new();
        dist[from] = 0.0;
        heap.push(Item(0.0, from));
        while let Some(Item(d, u)) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            if u == to {
                break;
            }
            for &(v, w) in &self.adj[u] {
                let nd = d + w;
                if nd < dist[v] {
                    dist[v] = nd;
                    prev[v] = u;
                    heap.push(Item(nd, v));
                }
            }
        }
        if !dist[to].is_finite() {
            return None;
        }
        let mut path = vec![to];
        while let Some(&last) = path.last() {
            if last == from {
                break;
            }
            path.push(prev[last]);
        }
        path.reverse();
        Some((path, dist[to]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(x: f64, y: f64) -> PlaceNode {
        PlaceNode {
            pose: Pose2::new(x, y, 0.0),
            descriptor: PlaceDescriptor::default(),
            time_s: 0.0,
        }
    }

    #[test]
    fn dijkstra_takes_the_cheapest_route_and_edges_can_be_pruned() {
        let mut g = PlaceGraph::new();
        for i in 0..4 {
            g.add_node(node(i as f64, 0.0));
        }
        g.set_edge(0, 1, 1.0);
        g.set_edge(1, 3, 1.0);
        g.set_edge(0, 2, 0.5);
        g.set_edge(2, 3, 0.5);
        g.set_edge(0, 0, 1.0); // ignored
        g.set_edge(0, 3, f64::NAN); // ignored
        assert_eq!(g.edge_count(), 4);
        assert_eq!(g.shortest_path(0, 3), Some((vec![0, 2, 3], 1.0)));
        assert!(g.remove_edge(2, 3));
        assert!(!g.remove_edge(2, 3));
        assert_eq!(g.shortest_path(3, 0), Some((vec![3, 1, 0], 2.0)));
        g.remove_edge(1, 3);
        assert_eq!(g.shortest_path(0, 3), None);
        assert_eq!(g.shortest_path(2, 2), Some((vec![2], 0.0)));
        assert_eq!(g.nearest(Vec2::new(2.2, 1.0)), Some(2));
        assert_eq!(g.edges().count(), g.edge_count());
    }
}
