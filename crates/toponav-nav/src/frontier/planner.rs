//! Path planning on the occupancy grid: obstacle inflation, A* (Dijkstra
//! when there is no single goal) with octile moves, and line of sight.

use super::geom::{line_cells, GridGeom};
use super::grid::{CellState, OccupancyGrid};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::SQRT_2;
use toponav_core::Vec2;

/// A heap entry of the grid searches (this planner and
/// [`super::GoalField`]): cost `f` of cell `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Entry {
    pub(super) f: f32,
    pub(super) k: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    /// Reversed (min-heap on `f`), lower index first on ties: deterministic.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f).then_with(|| o.k.cmp(&self.k))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Chamfer distance of a cell offset, cells (exact for the 8-neighbour
/// distance transform below).
#[inline]
fn chamfer(dx: i64, dy: i64) -> f64 {
    let (a, b) = (dx.abs().max(dy.abs()), dx.abs().min(dy.abs()));
    (a - b) as f64 + SQRT_2 * b as f64
}

/// A planner over a snapshot of an [`OccupancyGrid`].
///
/// Traversable cells are known free and farther than the inflation radius
/// (centre to centre, chamfer metric) from every occupied cell; unknown cells
/// are never entered, so every path runs through known free space. Entering a
/// cell costs its step length times `1 + w * s`, where `s` falls linearly from
/// 1 at the inflation radius to 0 at the soft clearance (Nav2-style inflation
/// cost: paths keep off walls).
#[derive(Debug, Clone, Default)]
pub struct GridPlanner {
    geom: GridGeom,
    generation: Option<u64>,
    inflation_m: f64,
    soft_m: f64,
    weight: f64,
    /// Distance to the nearest occupied cell, cells (capped).
    pub(crate) clearance: Vec<f32>,
    /// Step-cost multiplier of entering each cell; `+inf`: not traversable.
    mult: Vec<f32>,
    cost: Vec<f32>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    heap: BinaryHeap<Entry>,
    /// Offsets whose chamfer distance is within the inflation radius.
    kernel: Vec<(i64, i64)>,
}

impl GridPlanner {
    /// A planner inflating obstacles by `inflation_m` (the robot radius plus
    /// margin), with extra step cost up to `soft_m` of clearance, metres.
    pub fn new(inflation_m: f64, soft_m: f64, weight: f64) -> Self {
        Self {
            inflation_m,
            soft_m,
            weight,
            ..Self::default()
        }
    }

    /// Geometry of the snapshot the planner holds.
    pub fn geom(&self) -> GridGeom {
        self.geom
    }

    /// Grid generation of the snapshot (`None` before the first `prepare`).
    pub fn generation(&self) -> Option<u64> {
        self.generation
    }

    /// Takes a snapshot of `grid`: clearance (two-pass chamfer distance
    /// transform) and step costs.
    pub fn prepare(&mut self, grid: &OccupancyGrid) {
        let g = grid.geom();
        let (n, nx, ny, res) = (g.len(), g.nx, g.ny, g.res());
        self.geom = g;
        self.generation = Some(grid.generation());
        let cap = (self.soft_m.max(self.inflation_m) / res + 2.0) as f32;
        self.clearance.clear();
        self.clearance.extend((0..n).map(|k| {
            if grid.state(k) == CellState::Occupied {
                0.0
            } else {
                cap
            }
        }));
        let (d1, d2) = (1.0f32, SQRT_2 as f32);
        let c = &mut self.clearance;
        for iy in 0..ny {
            for ix in 0..nx {
                let k = iy * nx + ix;
                let mut d = c[k];
                if ix > 0 {
                    d = d.min(c[k - 1] + d1);
                }
                if iy > 0 {
                    d = d.min(c[k - nx] + d1);
                    if ix > 0 {
                        d = d.min(c[k - nx - 1] + d2);
                    }
                    if ix + 1 < nx {
                        d = d.min(c[k - nx + 1] + d2);
                    }
                }
                c[k] = d;
            }
        }
        for iy in (0..ny).rev() {
            for ix in (0..nx).rev() {
                let k = iy * nx + ix;
                let mut d = c[k];
                if ix + 1 < nx {
                    d = d.min(c[k + 1] + d1);
                }
                if iy + 1 < ny {
                    d = d.min(c[k + nx] + d1);
                    if ix + 1 < nx {
                        d = d.min(c[k + nx + 1] + d2);
                    }
                    if ix > 0 {
                        d = d.min(c[k + nx - 1] + d2);
                    }
                }
                c[k] = d;
            }
        }
        let (infl, soft, w) = (self.inflation_m, self.soft_m, self.weight);
        self.mult.clear();
        self.mult.extend((0..n).map(|k| {
            let m = self.clearance[k] as f64 * res;
            if grid.state(k) != CellState::Free || m <= infl + 1e-9 {
                f32::INFINITY
            } else if soft > infl {
                (1.0 + w * ((soft - m) / (soft - infl)).clamp(0.0, 1.0)) as f32
            } else {
                1.0
            }
        }));
        let r = (infl / res).ceil() as i64;
        self.kernel.clear();
        for dy in -r..=r {
            for dx in -r..=r {
                if chamfer(dx, dy) * res <= infl + 1e-9 {
                    self.kernel.push((dx, dy));
                }
            }
        }
    }

    /// Whether the robot's centre may be in cell `k` of the snapshot.
    #[inline]
    pub fn is_traversable(&self, k: usize) -> bool {
        self.mult.get(k).is_some_and(|m| m.is_finite())
    }

    /// The traversable cell nearest to `p` within `max_m` metres.
    pub fn nearest_traversable(&self, p: Vec2, max_m: f64) -> Option<usize> {
        self.geom.nearest_cell(p, max_m, |k| self.is_traversable(k))
    }

    /// Searches from `start` (which need not be traversable). With a `goal`:
    /// A* with the octile heuristic, returns whether the goal was reached.
    /// Without: Dijkstra over everything reachable (returns `true`); read
    /// the costs with [`Self::cost`].
    pub fn search(&mut self, start: usize, goal: Option<usize>) -> bool {
        let g = self.geom;
        let n = g.len();
        if start >= n || goal.is_some_and(|k| k >= n) {
            return false;
        }
        self.cost.clear();
        self.cost.resize(n, f32::INFINITY);
        self.parent.clear();
        self.parent.resize(n, u32::MAX);
        self.closed.clear();
        self.closed.resize(n, false);
        self.heap.clear();
        let res = g.res();
        let goal_xy = goal.map(|k| g.xy(k));
        let h = |k: usize| -> f32 {
            goal_xy.map_or(0.0, |(gx, gy)| {
                let (x, y) = g.xy(k);
                (chamfer(x as i64 - gx as i64, y as i64 - gy as i64) * res) as f32
            })
        };
        self.cost[start] = 0.0;
        self.heap.push(Entry {
            f: h(start),
            k: start as u32,
        });
        let (nx, ny) = (g.nx as i64, g.ny as i64);
        while let Some(Entry { k, .. }) = self.heap.pop() {
            let k = k as usize;
            if self.closed[k] {
                continue;
            }
            self.closed[k] = true;
            if goal == Some(k) {
                return true;
            }
            let (x, y) = g.xy(k);
            let (x, y) = (x as i64, y as i64);
            for (dx, dy) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (qx, qy) = (x + dx, y + dy);
                if qx < 0 || qy < 0 || qx >= nx || qy >= ny {
                    continue;
                }
                let j = (qy * nx + qx) as usize;
                let m = self.mult[j];
                if !m.is_finite() || self.closed[j] {
                    continue;
                }
                let diagonal = dx != 0 && dy != 0;
                if diagonal {
                    // No corner cutting past a non-traversable cell.
                    let a = (y * nx + qx) as usize;
                    let b = (qy * nx + x) as usize;
                    if !self.mult[a].is_finite() || !self.mult[b].is_finite() {
                        continue;
                    }
                }
                let len = if diagonal { SQRT_2 } else { 1.0 } * res;
                let c = self.cost[k] + len as f32 * m;
                if c < self.cost[j] {
                    self.cost[j] = c;
                    self.parent[j] = k as u32;
                    self.heap.push(Entry {
                        f: c + h(j),
                        k: j as u32,
                    });
                }
            }
        }
        goal.is_none()
    }

    /// Path cost to cell `k` from the last search's start, metres weighted
    /// by step costs (`+inf` if not reached).
    #[inline]
    pub fn cost(&self, k: usize) -> f32 {
        self.cost.get(k).copied().unwrap_or(f32::INFINITY)
    }

    /// Cell centres (odom frame) from the last search's start to `k`, empty
    /// if `k` was not reached.
    pub fn path_to(&self, k: usize) -> Vec<Vec2> {
        if !self.cost(k).is_finite() {
            return Vec::new();
        }
        let mut out = vec![self.geom.center(k)];
        let mut j = k;
        while self.parent[j] != u32::MAX && out.len() <= self.geom.len() {
            j = self.parent[j] as usize;
            out.push(self.geom.center(j));
        }
        out.reverse();
        out
    }

    /// Whether the straight segment `a`-`b` runs through traversable cells
    /// only (the cell of `a` excepted: the robot may sit in the inflation).
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let g = self.geom;
        if g.index_of(a).is_none() || g.index_of(b).is_none() {
            return false;
        }
        let (s, e) = (g.global(a), g.global(b));
        let mut ok = true;
        line_cells(s, e, |gx, gy| {
            if (gx, gy) != s {
                ok = g
                    .index_global(gx, gy)
                    .is_some_and(|k| self.is_traversable(k));
            }
            ok
        });
        ok
    }

    /// Whether `grid` (as it is now) has an occupied cell within the
    /// inflation radius (chamfer metric, as the snapshot) of `p`'s cell.
    pub fn blocked_now(&self, grid: &OccupancyGrid, p: Vec2) -> bool {
        let g = grid.geom();
        if g.index_of(p).is_none() {
            return false;
        }
        let (cx, cy) = g.global(p);
        self.kernel.iter().any(|&(dx, dy)| {
            g.index_global(cx + dx, cy + dy)
                .is_some_and(|k| grid.state(k) == CellState::Occupied)
        })
    }
}
