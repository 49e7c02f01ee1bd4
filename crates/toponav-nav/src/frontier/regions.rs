//! Frontier detection (Yamauchi 1997): frontier edge cells are free cells
//! next to unknown ones; 8-connected groups of them are frontier regions,
//! and regions smaller than a minimum size are ignored.

use super::grid::{CellState, GridGeom, OccupancyGrid};
use toponav_core::Vec2;

/// A connected group of frontier cells.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierRegion {
    /// Cell indices (of the grid's geometry at detection time), ascending by
    /// the order the flood fill met them.
    pub cells: Vec<usize>,
    /// Mean of the cell centres, odom frame, metres.
    pub centroid: Vec2,
}

/// Finds frontier regions; keeps its buffers between calls.
#[derive(Debug, Clone, Default)]
pub struct FrontierFinder {
    /// 0: not a frontier cell; 1: frontier, unlabelled; 2: labelled.
    mark: Vec<u8>,
    stack: Vec<usize>,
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
        let g = grid.geom();
        if k >= g.len() || grid.state(k) != CellState::Free {
            return false;
        }
        let (x, y) = g.xy(k);
        let unknown = |j: usize| grid.state(j) == CellState::Unknown;
        x == 0
            || y == 0
            || x + 1 == g.nx
            || y + 1 == g.ny
            || unknown(k - 1)
            || unknown(k + 1)
            || unknown(k - g.nx)
            || unknown(k + g.nx)
    }

    /// Detects the frontier regions of `grid` with at least `min_cells`
    /// cells, in the order of their first cell (row-major): deterministic.
    pub fn find(&mut self, grid: &OccupancyGrid, min_cells: usize) -> &[FrontierRegion] {
        let g = grid.geom();
        self.geom = g;
        self.regions.clear();
        self.mark.clear();
        self.mark
            .extend((0..g.len()).map(|k| Self::is_frontier_cell(grid, k) as u8));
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
