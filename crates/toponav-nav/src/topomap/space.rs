//! The space the robot's centre may occupy: grid cells that are not
//! occupied (seen free, and unknown when planning optimistically) and are
//! farther than the inflation radius from every occupied cell. The clusters
//! partition exactly these cells.

use crate::frontier::{line_cells, CellState, GridGeom, GridPlanner, OccupancyGrid};
use toponav_core::Vec2;

/// A snapshot of the passable cells of an [`OccupancyGrid`].
///
/// The clearance (distance to the nearest occupied cell) is the `frontier`
/// planner's chamfer distance transform, so both baselines inflate
/// obstacles the same way.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    planner: GridPlanner,
    inflation_m: f64,
    comfort_m: f64,
    unknown_ok: bool,
    geom: GridGeom,
    generation: Option<u64>,
    passable: Vec<bool>,
}

impl FreeSpace {
    /// An empty snapshot. `inflation_m`: the robot radius plus margin,
    /// metres; clearances are resolved up to at least `comfort_m` metres;
    /// `unknown_ok`: whether unknown cells are passable.
    pub fn new(inflation_m: f64, comfort_m: f64, unknown_ok: bool) -> Self {
        Self {
            planner: GridPlanner::new(inflation_m, comfort_m.max(inflation_m), 0.0),
            inflation_m,
            comfort_m,
            unknown_ok,
            geom: GridGeom::default(),
            generation: None,
            passable: Vec::new(),
        }
    }

    /// Forgets the snapshot (new episode).
    pub fn clear(&mut self) {
        *self = Self::new(self.inflation_m, self.comfort_m, self.unknown_ok);
    }

    /// Takes a new snapshot of `grid`. Returns how many cells changed
    /// between passable and not since the previous snapshot, or `None` when
    /// the grid was reshaped (or this is the first snapshot): cell indices
    /// changed meaning.
    pub fn update(&mut self, grid: &OccupancyGrid) -> Option<usize> {
        self.planner.prepare(grid);
        let g = grid.geom();
        let same = self.generation == Some(grid.generation()) && self.geom == g;
        let (res, infl, unknown_ok) = (g.res(), self.inflation_m, self.unknown_ok);
        let clearance = &self.planner.clearance;
        let passable = |k: usize| {
            let open = match grid.state(k) {
                CellState::Free => true,
                CellState::Unknown => unknown_ok,
                CellState::Occupied => false,
            };
            open && clearance[k] as f64 * res > infl + 1e-9
        };
        let mut changed = 0;
        if same {
            for (k, p) in self.passable.iter_mut().enumerate() {
                let now = passable(k);
                changed += (now != *p) as usize;
                *p = now;
            }
        } else {
            self.passable.clear();
            self.passable.extend((0..g.len()).map(passable));
        }
        self.geom = g;
        self.generation = Some(grid.generation());
        same.then_some(changed)
    }

    /// Geometry of the snapshot.
    pub fn geom(&self) -> GridGeom {
        self.geom
    }

    /// Grid generation of the snapshot (`None` before the first update).
    pub fn generation(&self) -> Option<u64> {
        self.generation
    }

    /// One flag per cell (row-major, [`Self::geom`]): may the robot's centre
    /// be there.
    pub fn passable(&self) -> &[bool] {
        &self.passable
    }

    /// Distance from the centre of cell `k` to the nearest occupied cell's
    /// centre, metres (chamfer metric; capped a little above `comfort_m`;
    /// 0 outside the snapshot).
    #[inline]
    pub fn clearance_m(&self, k: usize) -> f64 {
        let c = self.planner.clearance.get(k).copied().unwrap_or(0.0);
        c as f64 * self.geom.res()
    }

    /// Whether cell `k` is passable (`false` outside the snapshot).
    #[inline]
    pub fn is_passable(&self, k: usize) -> bool {
        self.passable.get(k).copied().unwrap_or(false)
    }

    /// The passable cell nearest to `p` within `max_m` metres.
    pub fn nearest_passable(&self, p: Vec2, max_m: f64) -> Option<usize> {
        self.geom.nearest_cell(p, max_m, |k| self.passable[k])
    }

    /// Whether the segment `a`-`b` runs through passable cells only, except
    /// that within the inflation radius of `a` any cell that is not occupied
    /// will do (the robot may sit in the inflation; the DWA keeps it off the
    /// obstacle).
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let g = self.geom;
        if g.index_of(a).is_none() || g.index_of(b).is_none() {
            return false;
        }
        let (s, e) = (g.global(a), g.global(b));
        let near = self.inflation_m + 0.5 * g.res();
        let mut ok = true;
        line_cells(s, e, |gx, gy| {
            ok = g.index_global(gx, gy).is_some_and(|k| {
                self.passable[k] || (g.center(k).dist(a) <= near && self.planner.clearance[k] > 0.0)
            });
            ok
        });
        ok
    }

    /// Whether `grid` (as it is now) has an occupied cell within the
    /// inflation radius of `p`'s cell.
    pub fn blocked_now(&self, grid: &OccupancyGrid, p: Vec2) -> bool {
        self.planner.blocked_now(grid, p)
    }
}
