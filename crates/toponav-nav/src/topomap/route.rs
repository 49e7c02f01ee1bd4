//! A* over the cluster graph, and the route's waypoints on its portals.

use super::clusters::{ClusterMap, Portal};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use toponav_core::Vec2;

/// Passes of waypoint relaxation along the portals.
const PULL_PASSES: usize = 8;

/// A route through the cluster graph. Its indices refer to the
/// segmentation it was planned on (the agent keeps a clear route across
/// re-segmentations, so they may be stale; the waypoints are not).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Route {
    /// The portals crossed, in order (indices into [`ClusterMap::portals`]).
    pub portals: Vec<u32>,
    /// The clusters visited, from the start's to the goal's.
    pub clusters: Vec<u32>,
    /// Start, one point on each portal, goal (odom frame, metres). Two
    /// consecutive points lie on the boundary of one convex cluster, so the
    /// segment between them runs inside it.
    pub waypoints: Vec<Vec2>,
    /// A* cost: the length through the portal midpoints plus penalties,
    /// metres.
    pub cost_m: f64,
}

impl Route {
    /// Length of the polyline through the waypoints, metres.
    pub fn length_m(&self) -> f64 {
        self.waypoints.windows(2).map(|w| w[0].dist(w[1])).sum()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    node: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    /// Reversed (min-heap on `f`), lower node first on ties: deterministic.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f).then_with(|| o.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// A* over the portals of a [`ClusterMap`] (reused buffers).
///
/// The search nodes are the portals (their midpoints) plus the goal: from
/// the start, every portal of the start's cluster; from a portal, every
/// other portal of its two clusters, and the goal when it touches the
/// goal's cluster. Edge costs are midpoint-to-midpoint distances (plus
/// `penalty` of the portal entered), the heuristic is the straight distance
/// to the goal (admissible and consistent).
#[derive(Debug, Clone, Default)]
pub struct RoutePlanner {
    g: Vec<f64>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    heap: BinaryHeap<Entry>,
}

impl RoutePlanner {
    /// A planner with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// The cheapest route from `start` (in cluster `sc`) to `goal` (in
    /// cluster `gc`), `None` when the goal's cluster is not connected to the
    /// start's. `penalty(portal)` (metres, >= 0) is added when a portal is
    /// crossed.
    pub fn plan(
        &mut self,
        map: &ClusterMap,
        start: Vec2,
        sc: u32,
        goal: Vec2,
        gc: u32,
        penalty: impl Fn(&Portal) -> f64,
    ) -> Option<Route> {
        let n = map.clusters().len() as u32;
        if sc >= n || gc >= n || !start.is_finite() || !goal.is_finite() {
            return None;
        }
        if sc == gc {
            return Some(Route {
                portals: Vec::new(),
                clusters: vec![sc],
                waypoints: vec![start, goal],
                cost_m: start.dist(goal),
            });
        }
        let portals = map.portals();
        let np = portals.len();
        let goal_node = np as u32;
        self.g.clear();
        self.g.resize(np + 1, f64::INFINITY);
        self.parent.clear();
        self.parent.resize(np + 1, u32::MAX);
        self.closed.clear();
        self.closed.resize(np + 1, false);
        self.heap.clear();
        let pen = |p: &Portal| {
            let x = penalty(p);
            if x.is_finite() && x > 0.0 {
                x
            } else {
                0.0
            }
        };
        let h = |i: u32| portals[i as usize].mid().dist(goal);
        for &i in map.portals_of(sc) {
            let p = &portals[i as usize];
            let c = start.dist(p.mid()) + pen(p);
            if c < self.g[i as usize] {
                self.g[i as usize] = c;
                self.heap.push(Entry {
                    f: c + h(i),
                    node: i,
                });
            }
        }
        while let Some(Entry { node, .. }) = self.heap.pop() {
            let u = node as usize;
            if self.closed[u] {
                continue;
            }
            self.closed[u] = true;
            if node == goal_node {
                return Some(self.route(map, start, sc, goal));
            }
            let p = &portals[u];
            let m = p.mid();
            if p.touches(gc) {
                let c = self.g[u] + m.dist(goal);
                if c < self.g[np] {
                    self.g[np] = c;
                    self.parent[np] = node;
                    self.heap.push(Entry {
                        f: c,
                        node: goal_node,
                    });
                }
            }
            for c in [p.a, p.b] {
                for &j in map.portals_of(c) {
                    let q = &portals[j as usize];
                    if self.closed[j as usize] {
                        continue;
                    }
                    let cost = self.g[u] + m.dist(q.mid()) + pen(q);
                    if cost < self.g[j as usize] {
                        self.g[j as usize] = cost;
                        self.parent[j as usize] = node;
                        self.heap.push(Entry {
                            f: cost + h(j),
                            node: j,
                        });
                    }
                }
            }
        }
        None
    }

    /// Reads the route back from the parents and places its waypoints.
    fn route(&self, map: &ClusterMap, start: Vec2, sc: u32, goal: Vec2) -> Route {
        let portals = map.portals();
        let np = portals.len();
        let mut seq = Vec::new();
        let mut j = self.parent[np];
        while j != u32::MAX && seq.len() <= np {
            seq.push(j);
            j = self.parent[j as usize];
        }
        seq.reverse();
        let mut clusters = vec![sc];
        for &i in &seq {
            let p = &portals[i as usize];
            let here = *clusters.last().unwrap_or(&sc);
            clusters.push(if p.a == here { p.b } else { p.a });
        }
        let mut waypoints = Vec::with_capacity(seq.len() + 2);
        waypoints.push(start);
        waypoints.extend(seq.iter().map(|&i| portals[i as usize].mid()));
        waypoints.push(goal);
        let segs: Vec<Portal> = seq.iter().map(|&i| portals[i as usize]).collect();
        pull_waypoints(&mut waypoints, &segs);
        Route {
            portals: seq,
            clusters,
            waypoints,
            cost_m: self.g[np],
        }
    }
}

/// Moves each inner waypoint along the safe part of its portal to where the
/// path through its neighbours is shortest (Gauss-Seidel passes; a point
/// stays on its portal, so every segment stays inside its convex cluster).
/// `points = [start, one per portal..., goal]`.
pub fn pull_waypoints(points: &mut [Vec2], portals: &[Portal]) {
    if points.len() != portals.len() + 2 {
        return;
    }
    for _ in 0..PULL_PASSES {
        for (i, p) in portals.iter().enumerate() {
            let (a, b) = (points[i], points[i + 2]);
            points[i + 1] = best_on_portal(p, a, b);
        }
    }
}

/// The point `x` of the safe part of portal `p` minimising `|a - x| + |x -
/// b|`: the segment is axis-aligned, so with `da`, `db` the distances of
/// `a`, `b` from its line the optimum along it is `a + (b - a) da / (da +
/// db)` (reflection), clamped to the segment (the sum is convex along the
/// line).
fn best_on_portal(p: &Portal, a: Vec2, b: Vec2) -> Vec2 {
    // (coordinate across the line, coordinate along it)
    let split = |v: Vec2| if p.vertical { (v.x, v.y) } else { (v.y, v.x) };
    let (line, lo) = split(p.safe_lo);
    let (_, hi) = split(p.safe_hi);
    let (ax, ay) = split(a);
    let (bx, by) = split(b);
    let (da, db) = ((ax - line).abs(), (bx - line).abs());
    let t = if da + db > 1e-12 {
        ay + (by - ay) * da / (da + db)
    } else {
        0.5 * (ay + by)
    };
    let t = if t.is_finite() {
        t.clamp(lo, hi)
    } else {
        0.5 * (lo + hi)
    };
    if p.vertical {
        Vec2::new(line, t)
    } else {
        Vec2::new(t, line)
    }
}
