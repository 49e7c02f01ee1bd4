//! Frontier detection (Yamauchi 1997): frontier edge cells are free cells
//! next to unknown ones; 8-connected groups of them are frontier regions,
//! and regions smaller than a minimum size are ignored.
//!
//! Our addition: unknown *pockets* (4-connected unknown components enclosed
//! by known cells, not touching the grid's edge, smaller than a maximum
//! area, and not holding the goal) do not make frontiers. They are obstacle
//! interiors whose outline the LiDAR never quite closes (cells the edge of
//! an obstacle only partly fills collect misses from grazing beams), and
//! a robot circling an obstacle to "see inside" it never gets anywhere.

use super::geom::GridGeom;
use super::grid::{CellState, OccupancyGrid};
use toponav_core::Vec2;

/// A connected group of frontier cells.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierRegion {
    /// Cell indices (of the grid's geometry at detection time), in flood-fill
    /// order.
    pub cells: Vec<usize>,
    /// Mean of the cell centres, odom frame, metres.
    pub centroid: Vec2,
}

/// Finds frontier regions; keeps its buffers between calls.
#[derive(Debug, Clone, Default)]
pub struct FrontierFinder {
    /// 0: not a frontier cell; 1: frontier, unlabelled; 2: labelled.
    mark: Vec<u8>,
    /// Unknown cells: 0 unvisited, 1 in an open component, 2 in a pocket.
    unknown: Vec<u8>,
    stack: Vec<usize>,
    component: Vec<usize>,
    regions: Vec<FrontierRegion>,
    geom: GridGeom,
}

impl FrontierFinder {
    /// A finder with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether cell `k` is a frontier edge cell: free, with an unknown cell
    /// (or the grid's edge) among its four side neighbours.
    pub fn is_frontier_cell(grid: &OccupancyGrid, k: usize) -> bool {
        Self::edge_cell(grid, k, |j| grid.state(j) == CellState::Unknown)
    }

    fn edge_cell(grid: &OccupancyGrid, k: usize, unknown: impl Fn(usize) -> bool) -> bool {
        let g = grid.geom();
        if k >= g.len() || grid.state(k) != CellState::Free {
            return false;
        }
        let (x, y) = g.xy(k);
        x == 0
            || y == 0
            || x + 1 == g.nx
            || y + 1 == g.ny
            || unknown(k - 1)
            || unknown(k + 1)
            || unknown(k - g.nx)
            || unknown(k + g.nx)
    }

    /// Labels the unknown cells: open, or in a pocket (enclosed, at most
    /// `max_pocket_cells`, not holding `keep`).
    fn label_pockets(
        &mut self,
        grid: &OccupancyGrid,
        max_pocket_cells: usize,
        keep: Option<usize>,
    ) {
        let g = grid.geom();
        let (nx, ny) = (g.nx, g.ny);
        self.unknown.clear();
        self.unknown.resize(g.len(), 0);
        for seed in 0..g.len() {
            if self.unknown[seed] != 0 || grid.state(seed) != CellState::Unknown {
                continue;
            }
            self.component.clear();
            self.stack.clear();
            self.stack.push(seed);
            self.unknown[seed] = 1;
            let mut touches_edge = false;
            let mut size = 0usize;
            while let Some(k) = self.stack.pop() {
                // Only pockets need their cells listed.
                size += 1;
                if size <= max_pocket_cells {
                    self.component.push(k);
                }
                let (x, y) = g.xy(k);
                touches_edge |= x == 0 || y == 0 || x + 1 == nx || y + 1 == ny;
                let visit = |j: usize, stack: &mut Vec<usize>, unknown: &mut Vec<u8>| {
                    if unknown[j] == 0 && grid.state(j) == CellState::Unknown {
                        unknown[j] = 1;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    visit(k - 1, &mut self.stack, &mut self.unknown);
                }
                if x + 1 < nx {
                    visit(k + 1, &mut self.stack, &mut self.unknown);
                }
                if y > 0 {
                    visit(k - nx, &mut self.stack, &mut self.unknown);
                }
                if y + 1 < ny {
                    visit(k + nx, &mut self.stack, &mut self.unknown);
                }
            }
            let pocket = !touches_edge
                && size <= max_pocket_cells
                && keep.is_none_or(|c| !self.component.contains(&c));
            if pocket {
                for &k in &self.component {
                    self.unknown[k] = 2;
                }
            }
        }
    }

    /// Detects the frontier regions of `grid` with at least `min_cells`
    /// cells, in the order of their first cell (row-major): deterministic.
    /// Unknown pockets of at most `max_pocket_cells` cells (0: none) make no
    /// frontier, unless they hold the cell `keep` (the goal's).
    pub fn find(
        &mut self,
        grid: &OccupancyGrid,
        min_cells: usize,
        max_pocket_cells: usize,
        keep: Option<usize>,
    ) -> &[FrontierRegion] {
        let g = grid.geom();
        self.geom = g;
        self.regions.clear();
        self.label_pockets(grid, max_pocket_cells, keep);
        self.mark.clear();
        let open = &self.unknown;
        self.mark
            .extend((0..g.len()).map(|k| Self::edge_cell(grid, k, |j| open[j] == 1) as u8));
        let (nx, ny) = (g.nx as i64, g.ny as i64);
        for seed in 0..g.len() {
            if self.mark[seed] != 1 {
                continue;
            }
            self.mark[seed] = 2;
            self.stack.clear();
            self.stack.push(seed);
            let mut cells = Vec::new();
            while let Some(k) = self.stack.pop() {
                cells.push(k);
                let (x, y) = g.xy(k);
                for dy in -1..=1i64 {
                    for dx in -1..=1i64 {
                        let (qx, qy) = (x as i64 + dx, y as i64 + dy);
                        if (dx, dy) == (0, 0) || qx < 0 || qy < 0 || qx >= nx || qy >= ny {
                            continue;
                        }
                        let j = (qy * nx + qx) as usize;
                        if self.mark[j] == 1 {
                            self.mark[j] = 2;
                            self.stack.push(j);
                        }
                    }
                }
            }
            if cells.len() >= min_cells {
                let s = cells
                    .iter()
                    .fold(Vec2::default(), |acc, &k| acc + g.center(k));
                let centroid = s * (1.0 / cells.len() as f64);
                self.regions.push(FrontierRegion { cells, centroid });
            }
        }
        &self.regions
    }

    /// The regions of the last [`Self::find`].
    pub fn regions(&self) -> &[FrontierRegion] {
        &self.regions
    }

    /// Geometry the last regions' cell indices refer to.
    pub fn geom(&self) -> GridGeom {
        self.geom
    }
}
