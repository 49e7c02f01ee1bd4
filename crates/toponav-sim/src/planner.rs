//! Grid planner: inflated occupancy grid, connected components, A* with
//! octile moves, then line-of-sight shortcutting ("string pulling") so the
//! length is close to the true Euclidean shortest path. Its length is the
//! `l_i` of SPL; it also proves that a sampled start/goal pair is solvable.

use crate::world::World;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use toponav_core::Vec2;

/// A planning grid over a world, obstacles inflated by the robot radius.
#[derive(Debug, Clone)]
pub struct GridPlanner {
    /// Lower-left corner, metres, world frame.
    pub origin: Vec2,
    /// Cell edge, metres.
    pub resolution: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// true = the robot's centre may be in this cell.
    pub free: Vec<bool>,
    /// Connected-component label per cell (`u32::MAX` for blocked cells).
    pub component: Vec<u32>,
}

#[derive(Copy, Clone, PartialEq)]
struct Entry {
    f: f64,
    k: u32,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.partial_cmp(&self.f)
            .unwrap_or(Ordering::Equal)
            .then_with(|| o.k.cmp(&self.k))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

const NEIGH: [(isize, isize, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

impl GridPlanner {
    /// The planner the simulator uses for `world`: the configured resolution
    /// (coarsened so the grid stays under about 4 M cells in very large
    /// arenas) and the robot's radius. Its paths define SPL's `l`.
    pub fn for_world(world: &World, cfg: &crate::config::SimConfig) -> Self {
        let ext = world.extent();
        let res = cfg
            .scenario
            .planner_resolution
            .max(ext.x.max(ext.y) / 2000.0);
        Self::new(world, res, cfg.robot.limits.radius)
    }

    /// Rasterises `world` for a robot of radius `radius` (metres).
    pub fn new(world: &World, resolution: f64, radius: f64) -> Self {
        let ext = world.extent();
        let nx = ((ext.x / resolution).ceil() as usize).max(1);
        let ny = ((ext.y / resolution).ceil() as usize).max(1);
        let mut free = vec![false; nx * ny];
        for iy in 0..ny {
            for ix in 0..nx {
                let p = Vec2::new(
                    world.min.x + (ix as f64 + 0.5) * resolution,
                    world.min.y + (iy as f64 + 0.5) * resolution,
                );
                free[iy * nx + ix] = world.is_free(p, radius);
            }
        }
        let mut g = Self {
            origin: world.min,
            resolution,
            nx,
            ny,
            free,
            component: Vec::new(),
        };
        g.label_components();
        g
    }

    fn label_components(&mut self) {
        let mut comp = vec![u32::MAX; self.nx * self.ny];
        let mut label = 0u32;
        let mut stack = Vec::new();
        for s in 0..comp.len() {
            if !self.free[s] || comp[s] != u32::MAX {
                continue;
            }
            comp[s] = label;
            stack.push(s);
            while let Some(k) = stack.pop() {
                let (x, y) = ((k % self.nx) as isize, (k / self.nx) as isize);
                for &(dx, dy, _) in &NEIGH[..4] {
                    if let Some(n) = self.idx(x + dx, y + dy) {
                        if self.free[n] && comp[n] == u32::MAX {
                            comp[n] = label;
                            stack.push(n);
                        }
                    }
                }
            }
            label += 1;
        }
        self.component = comp;
    }

    #[inline]
    fn idx(&self, x: isize, y: isize) -> Option<usize> {
        (x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny)
            .then(|| y as usize * self.nx + x as usize)
    }

    /// Cell index of a world point, if inside.
    pub fn cell_of(&self, p: Vec2) -> Option<usize> {
        let fx = ((p.x - self.origin.x) / self.resolution).floor();
        let fy = ((p.y - self.origin.y) / self.resolution).floor();
        self.idx(fx as isize, fy as isize)
    }

    /// World centre of cell `k`.
    pub fn center(&self, k: usize) -> Vec2 {
        Vec2::new(
            self.origin.x + ((k % self.nx) as f64 + 0.5) * self.resolution,
            self.origin.y + ((k / self.nx) as f64 + 0.5) * self.resolution,
        )
    }

    /// Whether the robot centre may be at `p`.
    pub fn is_free(&self, p: Vec2) -> bool {
        self.cell_of(p).is_some_and(|k| self.free[k])
    }

    /// Label of the largest connected free component, if any.
    pub fn largest_component(&self) -> Option<u32> {
        let mut counts = std::collections::HashMap::<u32, usize>::new();
        for &c in &self.component {
            if c != u32::MAX {
                *counts.entry(c).or_default() += 1;
            }
        }
        counts
            .into_iter()
            .max_by_key(|&(c, n)| (n, std::cmp::Reverse(c)))
            .map(|(c, _)| c)
    }

    /// Whether the straight segment `a`-`b` stays in free cells.
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let d = b - a;
        let n = ((d.norm() / (self.resolution * 0.25)).ceil() as usize).max(1);
        (0..=n).all(|i| self.is_free(a + d * (i as f64 / n as f64)))
    }

    /// Shortest path from `a` to `b` (world points), as a polyline after
    /// string pulling, or `None` when no collision-free path exists.
    pub fn shortest_path(&self, a: Vec2, b: Vec2) -> Option<Vec<Vec2>> {
        let s = self.cell_of(a).filter(|&k| self.free[k])?;
        let g = self.cell_of(b).filter(|&k| self.free[k])?;
        if self.component[s] != self.component[g] {
            return None;
        }
        let n = self.nx * self.ny;
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        let (gx, gy) = ((g % self.nx) as f64, (g / self.nx) as f64);
        let h = |k: usize| {
            let dx = ((k % self.nx) as f64 - gx).abs();
            let dy = ((k / self.nx) as f64 - gy).abs();
            dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        dist[s] = 0.0;
        heap.push(Entry {
            f: h(s),
            k: s as u32,
        });
        while let Some(Entry { f, k }) = heap.pop() {
            let k = k as usize;
            if k == g {
                break;
            }
            if f - h(k) > dist[k] + 1e-9 {
                continue;
            }
            let (x, y) = ((k % self.nx) as isize, (k / self.nx) as isize);
            for &(dx, dy, c) in &NEIGH {
                let Some(m) = self.idx(x + dx, y + dy) else {
                    continue;
                };
                if !self.free[m] {
                    continue;
                }
                if dx != 0 && dy != 0 {
                    // No corner cutting.
                    let (Some(m1), Some(m2)) = (self.idx(x + dx, y), self.idx(x, y + dy)) else {
                        continue;
                    };
                    if !self.free[m1] || !self.free[m2] {
                        continue;
                    }
                }
                let nd = dist[k] + c;
                if nd < dist[m] {
                    dist[m] = nd;
                    prev[m] = k as u32;
                    heap.push(Entry {
                        f: nd + h(m),
                        k: m as u32,
                    });
                }
            }
        }
        if !dist[g].is_finite() {
            return None;
        }
        let mut cells = vec![g];
        let mut k = g;
        while k != s {
            k = prev[k] as usize;
            cells.push(k);
        }
        cells.reverse();
        let mut raw: Vec<Vec2> = cells.iter().map(|&k| self.center(k)).collect();
        raw[0] = a;
        let last = raw.len() - 1;
        raw[last] = b;
        // String pulling: greedily keep the farthest visible point.
        let mut out = vec![a];
        let mut i = 0;
        while i < last {
            let mut j = last;
            while j > i + 1 && !self.line_of_sight(raw[i], raw[j]) {
                j -= 1;
            }
            out.push(raw[j]);
            i = j;
        }
        Some(out)
    }
}

/// Length of a polyline, metres.
pub fn polyline_length(p: &[Vec2]) -> f64 {
    p.windows(2).map(|w| w[0].dist(w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Polygon;

    #[test]
    fn open_arena_path_is_straight_line() {
        let w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(10.0, 10.0), vec![], vec![]);
        let g = GridPlanner::new(&w, 0.1, 0.3);
        let p = g
            .shortest_path(Vec2::new(1.0, 1.0), Vec2::new(8.0, 6.0))
            .unwrap();
        let l = polyline_length(&p);
        assert!((l - Vec2::new(7.0, 5.0).norm()).abs() < 1e-9, "{l}");
    }

    #[test]
    fn wall_forces_detour_and_blocked_gives_none() {
        // Wall across x = 5 from y = 0 to y = 8, gap at the top.
        let wall = Polygon::wall(Vec2::new(5.0, 0.0), Vec2::new(5.0, 8.0), 0.2);
        let w = World::with_shapes(
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 10.0),
            vec![],
            vec![wall],
        );
        let g = GridPlanner::new(&w, 0.1, 0.3);
        let p = g
            .shortest_path(Vec2::new(2.0, 2.0), Vec2::new(8.0, 2.0))
            .unwrap();
        let l = polyline_length(&p);
        // Must go around (5, 8.4): at least the two straight legs.
        let lower = Vec2::new(3.0, 6.4).norm() * 2.0;
        assert!(l >= lower - 0.05 && l < lower + 0.6, "{l} vs {lower}");
        let full = Polygon::wall(Vec2::new(5.0, 0.0), Vec2::new(5.0, 10.0), 0.2);
        let w = World::with_shapes(
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 10.0),
            vec![],
            vec![full],
        );
        let g = GridPlanner::new(&w, 0.1, 0.3);
        assert!(g
            .shortest_path(Vec2::new(2.0, 2.0), Vec2::new(8.0, 2.0))
            .is_none());
    }
}
