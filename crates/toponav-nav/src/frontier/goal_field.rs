//! The optimistic distance to a goal over an [`OccupancyGrid`]
//! ([`GoalField`]): Dijkstra from the goal on a coarser copy of the grid
//! where cells holding an occupied (or untraversable-terrain) cell are
//! blocked and unknown space is free, the "unknown space optimistic"
//! estimate of the distance still to go that the grid-based methods use
//! (`topomap`'s free space, `toponav-grid`'s goal-directedness).
//!
//! One exception to "unknown is free": unknown cells within
//! `UNKNOWN_NEAR_WALL_M` of a blocked one are blocked too. A LiDAR sees a
//! wall along which it looks at a grazing angle as returns a metre apart,
//! and the unknown cells between them would let the path through the
//! wall; a real passage is seen *free* (beams run through it), and free
//! cells are never blocked by this rule.
//!
//! A coarse cell is `cell_m` wide (a whole number of grid cells); its
//! distance is the 8-connected path length in metres from the goal's cell,
//! with no corner cutting (a diagonal step needs both of its orthogonal
//! neighbours free), so a wall seen as a chain of returns is not crossed
//! where two returns touch only at a corner. Entering a cell next to a
//! blocked one costs `1 + WALL_COST` times its length, so the descent
//! keeps a cell off the walls where it can and runs mid-passage. The field covers the grid and
//! the goal's cell (the goal may lie in space the grid has not reached yet).

use super::grid::{CellState, OccupancyGrid};
use super::planner::Entry;
use std::collections::BinaryHeap;
use toponav_core::Vec2;

/// Unknown cells this close to a blocked cell are blocked, metres. Ours:
/// 0.6 m, about the spacing of returns on a wall seen at a grazing angle
/// a few metres along it.
pub const UNKNOWN_NEAR_WALL_M: f64 = 0.6;

/// Extra cost factor of entering a cell with a blocked neighbour. Ours.
pub const WALL_COST: f32 = 1.0;

/// The 8 neighbour offsets, orthogonal first.
const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// Distance to a goal through the known obstacles of a grid (see the
/// module documentation). Recompute it with [`GoalField::compute`] as the
/// grid grows; it is a snapshot.
#[derive(Debug, Clone, Default)]
pub struct GoalField {
    cell_m: f64,
    /// Coarse cell edge actually used (a multiple of the grid's), metres.
    res: f64,
    /// Global coarse index of local column / row 0.
    x0: i64,
    y0: i64,
    nx: usize,
    ny: usize,
    blocked: Vec<bool>,
    /// A blocked cell among the 8 neighbours.
    near_wall: Vec<bool>,
    /// Holds a cell seen free (scratch of [`Self::compute`]).
    seen_free: Vec<bool>,
    dist: Vec<f32>,
    heap: BinaryHeap<Entry>,
}

impl GoalField {
    /// An empty field of coarse cells about `cell_m` metres wide (rounded
    /// to a whole number of grid cells, at least one).
    pub fn new(cell_m: f64) -> Self {
        Self {
            cell_m: if cell_m.is_finite() && cell_m > 0.0 {
                cell_m
            } else {
                0.4
            },
            ..Self::default()
        }
    }

    /// Whether the field holds nothing (never computed, or an empty grid).
    pub fn is_empty(&self) -> bool {
        self.dist.is_empty()
    }

    /// Recomputes the field for `goal` (odom frame) over `grid`. A
    /// non-finite goal leaves the field empty.
    pub fn compute(&mut self, grid: &OccupancyGrid, goal: Vec2) {
        self.dist.clear();
        let g = grid.geom();
        if !goal.is_finite()
            || goal.x.abs() > super::MAX_COORD_M
            || goal.y.abs() > super::MAX_COORD_M
        {
            return;
        }
        let fine = g.res();
        let f = ((self.cell_m / fine).round() as i64).max(1);
        self.res = fine * f as f64;
        let gc = (
            (goal.x / self.res).floor() as i64,
            (goal.y / self.res).floor() as i64,
        );
        let (mut x0, mut y0) = (gc.0, gc.1);
        let (mut x1, mut y1) = (gc.0 + 1, gc.1 + 1);
        if !g.is_empty() {
            x0 = x0.min(g.x0.div_euclid(f));
            y0 = y0.min(g.y0.div_euclid(f));
            x1 = x1.max((g.x0 + g.nx as i64 - 1).div_euclid(f) + 1);
            y1 = y1.max((g.y0 + g.ny as i64 - 1).div_euclid(f) + 1);
        }
        (self.x0, self.y0) = (x0, y0);
        self.nx = (x1 - x0) as usize;
        self.ny = (y1 - y0) as usize;
        let n = self.nx * self.ny;
        self.blocked.clear();
        self.blocked.resize(n, false);
        let mut seen_free = std::mem::take(&mut self.seen_free);
        seen_free.clear();
        seen_free.resize(n, false);
        for k in 0..g.len() {
            let state = grid.state(k);
            if state == CellState::Unknown {
                continue;
            }
            let (ix, iy) = g.xy(k);
            let cx = (g.x0 + ix as i64).div_euclid(f) - x0;
            let cy = (g.y0 + iy as i64).div_euclid(f) - y0;
            let c = cy as usize * self.nx + cx as usize;
            match state {
                CellState::Occupied => self.blocked[c] = true,
                _ => seen_free[c] = true,
            }
        }
        self.block_unknown_near_walls(&seen_free);
        self.seen_free = seen_free;
        self.near_wall.clear();
        self.near_wall.resize(n, false);
        for k in (0..n).filter(|&k| self.blocked[k]) {
            let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
            for (dx, dy) in NEIGHBOURS {
                if let Some(j) = self.local(x + dx, y + dy) {
                    self.near_wall[j] = true;
                }
            }
        }
        self.dist.resize(n, f32::INFINITY);
        let start = ((gc.1 - y0) as usize) * self.nx + (gc.0 - x0) as usize;
        self.dijkstra(start);
    }

    /// Blocks the unknown cells within [`UNKNOWN_NEAR_WALL_M`] of a
    /// blocked one (see the module documentation).
    fn block_unknown_near_walls(&mut self, seen_free: &[bool]) {
        let r = (UNKNOWN_NEAR_WALL_M / self.res).round() as i64;
        let walls: Vec<usize> = (0..self.blocked.len())
            .filter(|&k| self.blocked[k])
            .collect();
        for k in walls {
            let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx * dx + dy * dy > r * r {
                        continue;
                    }
                    if let Some(j) = self.local(x + dx, y + dy) {
                        if !seen_free[j] {
                            self.blocked[j] = true;
                        }
                    }
                }
            }
        }
    }

    fn dijkstra(&mut self, start: usize) {
        let res = self.res as f32;
        let diag = res * std::f32::consts::SQRT_2;
        self.heap.clear();
        self.dist[start] = 0.0;
        self.heap.push(Entry {
            f: 0.0,
            k: start as u32,
        });
        while let Some(Entry { f: d, k }) = self.heap.pop() {
            let k = k as usize;
            if d > self.dist[k] {
                continue;
            }
            let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
            for (dx, dy) in NEIGHBOURS {
                let Some(j) = self.local(x + dx, y + dy) else {
                    continue;
                };
                if self.blocked[j] {
                    continue;
                }
                let step = if dx != 0 && dy != 0 {
                    let a = self.local(x + dx, y).is_some_and(|i| !self.blocked[i]);
                    let b = self.local(x, y + dy).is_some_and(|i| !self.blocked[i]);
                    if !(a && b) {
                        continue;
                    }
                    diag
                } else {
                    res
                };
                let nd = d + if self.near_wall[j] {
                    step * (1.0 + WALL_COST)
                } else {
                    step
                };
                if nd < self.dist[j] {
                    self.dist[j] = nd;
                    self.heap.push(Entry { f: nd, k: j as u32 });
                }
            }
        }
    }

    /// Local index of local column `x`, row `y`, if inside.
    #[inline]
    fn local(&self, x: i64, y: i64) -> Option<usize> {
        (x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    /// Local index of the coarse cell holding `p`, if inside.
    fn index_of(&self, p: Vec2) -> Option<usize> {
        if self.is_empty() || !p.is_finite() {
            return None;
        }
        let gx = (p.x / self.res).floor() as i64 - self.x0;
        let gy = (p.y / self.res).floor() as i64 - self.y0;
        self.local(gx, gy)
    }

    /// The distance to go from `p`, metres: the field at its cell, or (a
    /// point on a blocked cell, next to a wall) the best neighbour's plus
    /// the step. `None` outside the field or where the goal cannot be
    /// reached through the known obstacles.
    pub fn distance(&self, p: Vec2) -> Option<f64> {
        let k = self.index_of(p)?;
        let d = self.dist[k];
        if d.is_finite() {
            return Some(d as f64);
        }
        let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
        NEIGHBOURS
            .iter()
            .filter_map(|&(dx, dy)| self.local(x + dx, y + dy))
            .map(|j| self.dist[j] as f64 + self.res * 1.5)
            .filter(|d| d.is_finite())
            .min_by(f64::total_cmp)
    }

    /// Whether the straight segment `a`-`b` crosses no blocked cell of the
    /// field (sampled every quarter cell; cells outside the field are free:
    /// unknown). Non-finite ends: `false`.
    pub fn segment_clear(&self, a: Vec2, b: Vec2) -> bool {
        if !(a.is_finite() && b.is_finite()) {
            return false;
        }
        if self.is_empty() {
            return true;
        }
        let n = ((a.dist(b) / (0.25 * self.res)).ceil() as usize).max(1);
        (0..=n).all(|i| {
            let q = a + (b - a) * (i as f64 / n as f64);
            self.index_of(q).is_none_or(|k| !self.blocked[k])
        })
    }

    /// The path of steepest descent from `from` toward the goal: coarse
    /// cell centres (odom frame), at most `max_len_m` metres of path, the
    /// goal's cell last when it is within that. Empty where
    /// [`Self::distance`] is `None`.
    pub fn descent(&self, from: Vec2, max_len_m: f64) -> Vec<Vec2> {
        let mut out = Vec::new();
        let Some(mut k) = self.index_of(from) else {
            return out;
        };
        let mut len = 0.0;
        while len < max_len_m {
            let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
            let here = self.dist[k];
            if here == 0.0 {
                break;
            }
            let best = NEIGHBOURS
                .iter()
                .filter_map(|&(dx, dy)| self.local(x + dx, y + dy).map(|j| (j, dx != 0 && dy != 0)))
                .filter(|&(j, _)| self.dist[j] < here)
                .min_by(|a, b| {
                    self.dist[a.0]
                        .total_cmp(&self.dist[b.0])
                        .then(a.0.cmp(&b.0))
                });
            let Some((j, diagonal)) = best else {
                break;
            };
            len += if diagonal {
                self.res * std::f64::consts::SQRT_2
            } else {
                self.res
            };
            k = j;
            out.push(self.center(k));
        }
        out
    }

    /// Centre of local cell `k`, odom frame.
    fn center(&self, k: usize) -> Vec2 {
        let (x, y) = ((k % self.nx) as i64, (k / self.nx) as i64);
        Vec2::new(
            ((self.x0 + x) as f64 + 0.5) * self.res,
            ((self.y0 + y) as f64 + 0.5) * self.res,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frontier::FrontierConfig;

    /// A grid over [-2, 12] x [-2, 12] with a wall at y = 5 from x = -2 to
    /// x = 9 (a gap from 9 to 12), cells known free elsewhere in the box
    /// below y = 5 only.
    fn walled() -> OccupancyGrid {
        let mut g = OccupancyGrid::new(&FrontierConfig::default());
        g.reserve(Vec2::new(-2.0, -2.0), Vec2::new(12.0, 12.0));
        let geom = g.geom();
        for k in 0..geom.len() {
            let c = geom.center(k);
            if (c.y - 5.0).abs() < 0.15 && c.x < 9.0 {
                g.set_state(k, CellState::Occupied);
            } else if c.y < 5.0 {
                g.set_state(k, CellState::Free);
            }
        }
        g
    }

    #[test]
    fn open_grid_gives_about_the_straight_line() {
        let g = OccupancyGrid::new(&FrontierConfig::default());
        let mut f = GoalField::new(0.4);
        f.compute(&g, Vec2::new(3.0, 4.0));
        // The goal's cell only: the grid is empty.
        assert_eq!(f.distance(Vec2::new(3.1, 4.1)), Some(0.0));
        assert_eq!(f.distance(Vec2::new(30.0, 4.0)), None);
        let mut g = OccupancyGrid::new(&FrontierConfig::default());
        g.reserve(Vec2::new(-5.0, -5.0), Vec2::new(5.0, 5.0));
        f.compute(&g, Vec2::new(3.0, 4.0));
        let d = f.distance(Vec2::new(0.0, 0.0)).unwrap();
        assert!((d - 5.0).abs() < 0.8, "{d}");
    }

    #[test]
    fn the_way_round_a_wall_and_the_descent_through_its_gap() {
        let g = walled();
        let mut f = GoalField::new(0.4);
        let goal = Vec2::new(0.0, 8.0);
        f.compute(&g, goal);
        let below = Vec2::new(0.0, 3.0);
        let d = f.distance(below).unwrap();
        // Around the wall's end at x = 9: about 9.5 + 9.5 metres, more
        // along the wall.
        assert!(d > 17.0 && d < 26.0, "{d}");
        let path = f.descent(below, 100.0);
        assert!(path.iter().any(|q| q.x > 9.0 && (q.y - 5.0).abs() < 0.5));
        assert!(path.last().unwrap().dist(goal) < 0.5);
        assert!(!f.segment_clear(below, goal));
        assert!(f.segment_clear(below, Vec2::new(5.0, 3.0)));
        let short = f.descent(below, 3.0);
        let len: f64 = short.windows(2).map(|w| w[0].dist(w[1])).sum();
        assert!(len <= 3.0 + 1e-9 && !short.is_empty());
        // An enclosed goal: nothing reaches it through the known wall.
        let mut closed = walled();
        let geom = closed.geom();
        for k in 0..geom.len() {
            if (geom.center(k).y - 5.0).abs() < 0.15 {
                closed.set_state(k, CellState::Occupied);
            }
        }
        f.compute(&closed, goal);
        assert_eq!(f.distance(below), None);
        assert!(f.descent(below, 10.0).is_empty());
        f.compute(&closed, Vec2::new(f64::NAN, 0.0));
        assert!(f.is_empty() && f.distance(below).is_none());
    }
}
