//! Graph search over traversable edges: A* with a Euclidean heuristic, and
//! Dijkstra for distances to everything reachable.
//!
//! Search state lives in flat arrays indexed by dense node slot and is
//! reused across calls: a generation stamp marks which entries belong to the
//! current search, so nothing is cleared between plans. The heuristic is
//! admissible (and consistent) because every edge cost is at least the
//! straight-line distance between its endpoints (see [`Edge::cost`]).
//!
//! [`Edge::cost`]: crate::Edge::cost

use crate::error::TopoMapError;
use crate::map::TopoMap;
use crate::search_state::{Cell, Item, PlanScratch};

/// Scale on the Euclidean heuristic: a hair below one, so rounding in the
/// distance computations can never make it overestimate.
const H_SCALE: f64 = 1.0 - 1e-9;

impl TopoMap {
    /// Cheapest path from node `from` to node `to` over traversable edges,
    /// by A* with the straight-line distance as heuristic: the node ids from
    /// `from` to `to` inclusive and the total cost (sum of [`Edge::cost`],
    /// metres-equivalent). `None` when either id is unknown or `to` is
    /// unreachable.
    ///
    /// [`Edge::cost`]: crate::Edge::cost
    pub fn shortest_path(&self, from: u32, to: u32) -> Option<(Vec<u32>, f64)> {
        let s = self.slot(from).ok()?;
        let t = self.slot(to).ok()?;
        self.scratch.with(|sc| self.astar(sc, s, t))
    }

    fn astar(&self, sc: &mut PlanScratch, s: u32, t: u32) -> Option<(Vec<u32>, f64)> {
        sc.begin(self.nodes.len());
        let gen = sc.generation;
        let goal = self.pos[t as usize];
        let h = |v: usize| (self.pos[v] - goal).norm_sq().sqrt() * H_SCALE;
        let closed = gen + 1;
        sc.cells[s as usize] = Cell {
            g: 0.0,
            parent: u32::MAX,
            stamp: gen,
        };
        sc.heap.push(Item {
            f_bits: h(s as usize).to_bits(),
            slot: s,
        });
        while let Some(it) = sc.heap.pop() {
            let u = it.slot as usize;
            let cu = &mut sc.cells[u];
            if cu.stamp == closed {
                continue;
            }
            cu.stamp = closed;
            let gu = cu.g;
            if it.slot == t {
                return Some((self.trace(sc, t), gu));
            }
            for a in &self.adj[u] {
                let ng = gu + a.cost;
                let v = a.to as usize;
                let cv = &mut sc.cells[v];
                if cv.stamp != gen && cv.stamp != closed {
                    if a.cost == f64::INFINITY {
                        continue;
                    }
                    *cv = Cell {
                        g: ng,
                        parent: u as u32,
                        stamp: gen,
                    };
                } else if cv.stamp == gen && ng < cv.g {
                    cv.g = ng;
                    cv.parent = u as u32;
                } else {
                    continue;
                }
                sc.heap.push(Item {
                    f_bits: (ng + h(v)).to_bits(),
                    slot: a.to,
                });
            }
        }
        None
    }

    /// Node ids from the search source to slot `t`.
    fn trace(&self, sc: &PlanScratch, t: u32) -> Vec<u32> {
        let mut path = Vec::new();
        let mut cur = t;
        while cur != u32::MAX {
            path.push(self.nodes[cur as usize].id);
            cur = sc.cells[cur as usize].parent;
        }
        path.reverse();
        path
    }

    /// Dijkstra from node `from` over traversable edges: every reachable
    /// node with its cheapest cost (metres-equivalent), in order of
    /// increasing cost (`from` first, at 0).
    pub fn distances_from(&self, from: u32) -> Result<Vec<(u32, f64)>, TopoMapError> {
        let s = self.slot(from)?;
        Ok(self.scratch.with(|sc| self.dijkstra(sc, s)))
    }

    fn dijkstra(&self, sc: &mut PlanScratch, s: u32) -> Vec<(u32, f64)> {
        sc.begin(self.nodes.len());
        let gen = sc.generation;
        let mut out = Vec::new();
        let closed = gen + 1;
        sc.cells[s as usize] = Cell {
            g: 0.0,
            parent: u32::MAX,
            stamp: gen,
        };
        sc.heap.push(Item {
            f_bits: 0f64.to_bits(),
            slot: s,
        });
        while let Some(it) = sc.heap.pop() {
            let u = it.slot as usize;
            let cu = &mut sc.cells[u];
            if cu.stamp == closed {
                continue;
            }
            cu.stamp = closed;
            let gu = cu.g;
            out.push((u as u32, gu));
            for a in &self.adj[u] {
                if a.cost == f64::INFINITY {
                    continue;
                }
                let ng = gu + a.cost;
                let cv = &mut sc.cells[a.to as usize];
                let unseen = cv.stamp != gen && cv.stamp != closed;
                if unseen || (cv.stamp == gen && ng < cv.g) {
                    *cv = Cell {
                        g: ng,
                        parent: u as u32,
                        stamp: gen,
                    };
                    sc.heap.push(Item {
                        f_bits: ng.to_bits(),
                        slot: a.to,
                    });
                }
            }
        }
        for e in &mut out {
            e.0 = self.nodes[e.0 as usize].id;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    #[test]
    fn heap_pops_smallest_f_then_smallest_slot() {
        let mut h = BinaryHeap::new();
        for (f, slot) in [(3.0f64, 0), (1.0, 2), (1.0, 1), (2.0, 3), (0.0, 4)] {
            h.push(Item {
                f_bits: f.to_bits(),
                slot,
            });
        }
        let order: Vec<u32> = std::iter::from_fn(|| h.pop().map(|i| i.slot)).collect();
        assert_eq!(order, vec![4, 1, 2, 3, 0]);
    }

    #[test]
    fn generation_wrap_clears_stamps() {
        let mut sc = PlanScratch {
            generation: u32::MAX,
            ..Default::default()
        };
        sc.begin(3);
        assert_eq!(sc.generation, 2);
        sc.cells[1].stamp = 3;
        sc.generation = u32::MAX - 3;
        sc.begin(3);
        assert_eq!(sc.generation, 2);
        assert!(sc.cells.iter().all(|c| c.stamp == 0));
    }
}
