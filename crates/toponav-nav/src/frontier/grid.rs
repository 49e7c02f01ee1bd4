//! The occupancy (evidence) grid in the odom frame, built from the LiDAR and
//! the elevation patch.

use super::config::FrontierConfig;
use super::geom::{line_cells, mappable, GridGeom};
use toponav_core::{ElevationPatch, LaserScan, Observation, Pose2, Vec2};

/// What a cell is known to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// Never observed, or the evidence is balanced.
    Unknown,
    /// Seen free.
    Free,
    /// Holds a LiDAR return, or the elevation patch marks it not traversable.
    Occupied,
}

/// A log-odds occupancy grid that grows on demand up to a maximum side.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    geom: GridGeom,
    max_side: i64,
    grow: i64,
    range: f64,
    hit: f32,
    miss: f32,
    clamp: f32,
    occupied_above: f32,
    free_below: f32,
    log_odds: Vec<f32>,
    /// Cells the latest elevation patch covering them marked not traversable.
    terrain: Vec<bool>,
    /// Id of the last scan with a return in the cell (a return wins over the
    /// same scan's beams passing through).
    stamp: Vec<u32>,
    scan_id: u32,
    hits: Vec<usize>,
    generation: u64,
}

impl OccupancyGrid {
    /// An empty grid (a valid `cfg` is assumed; see [`FrontierConfig::validate`]).
    pub fn new(cfg: &FrontierConfig) -> Self {
        let res = cfg.resolution_m;
        Self {
            geom: GridGeom::empty(res),
            max_side: (cfg.max_extent_m / res).floor() as i64,
            grow: (cfg.grow_margin_m / res).ceil() as i64,
            range: cfg.max_range_m,
            hit: cfg.log_odds_hit as f32,
            miss: cfg.log_odds_miss as f32,
            clamp: cfg.log_odds_clamp as f32,
            occupied_above: cfg.occupied_threshold as f32,
            free_below: cfg.free_threshold as f32,
            log_odds: Vec::new(),
            terrain: Vec::new(),
            stamp: Vec::new(),
            scan_id: 0,
            hits: Vec::new(),
            generation: 0,
        }
    }

    /// Forgets everything (new episode).
    pub fn clear(&mut self) {
        self.geom.nx = 0;
        self.geom.ny = 0;
        self.log_odds.clear();
        self.terrain.clear();
        self.stamp.clear();
        self.generation += 1;
    }

    /// Where the grid lies.
    #[inline]
    pub fn geom(&self) -> GridGeom {
        self.geom
    }

    /// Incremented whenever the grid is reshaped (indices change meaning).
    #[inline]
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// State of cell `k` (an index of [`Self::geom`]).
    #[inline]
    pub fn state(&self, k: usize) -> CellState {
        let l = self.log_odds[k];
        if self.terrain[k] || l > self.occupied_above {
            CellState::Occupied
        } else if l < self.free_below {
            CellState::Free
        } else {
            CellState::Unknown
        }
    }

    /// Sets cell `k` to a definite state (for tests and priors).
    pub fn set_state(&mut self, k: usize, s: CellState) {
        self.terrain[k] = false;
        self.log_odds[k] = match s {
            CellState::Unknown => 0.0,
            CellState::Free => -self.clamp,
            CellState::Occupied => self.clamp,
        };
    }

    /// Number of cells known free or occupied.
    pub fn known_cells(&self) -> usize {
        (0..self.geom.len())
            .filter(|&k| self.state(k) != CellState::Unknown)
            .count()
    }

    /// Makes the grid cover the box `[lo, hi]` (odom frame, metres; plus the
    /// grow margin where it grows). Past the maximum side the grid slides
    /// towards the box and forgets the far end. Returns whether it reshaped.
    pub fn reserve(&mut self, lo: Vec2, hi: Vec2) -> bool {
        if !mappable(lo) || !mappable(hi) || lo.x > hi.x || lo.y > hi.y {
            return false;
        }
        let (a, b) = (self.geom.global(lo), self.geom.global(hi));
        let g = self.geom;
        let empty = g.is_empty();
        let axis = |start: i64, n: usize, need_lo: i64, need_hi: i64| -> (i64, i64) {
            let end = start + n as i64;
            if !empty && need_lo >= start && need_hi < end {
                return (start, end);
            }
            let grow_lo = empty || need_lo < start;
            let grow_hi = empty || need_hi >= end;
            let mut lo = if grow_lo { need_lo - self.grow } else { start };
            let mut hi = if grow_hi {
                need_hi + 1 + self.grow
            } else {
                end
            };
            if hi - lo > self.max_side {
                if grow_lo && !grow_hi {
                    hi = lo + self.max_side;
                } else if grow_hi && !grow_lo {
                    lo = hi - self.max_side;
                } else {
                    lo = need_lo - self.grow;
                    hi = (need_hi + 1 + self.grow).min(lo + self.max_side);
                }
            }
            (lo, hi)
        };
        let (x0, x1) = axis(g.x0, g.nx, a.0, b.0);
        let (y0, y1) = axis(g.y0, g.ny, a.1, b.1);
        if !empty && (x0, x1, y0, y1) == (g.x0, g.x0 + g.nx as i64, g.y0, g.y0 + g.ny as i64) {
            return false;
        }
        let new = GridGeom {
            x0,
            y0,
            nx: (x1 - x0) as usize,
            ny: (y1 - y0) as usize,
            ..g
        };
        let n = new.len();
        let mut log_odds = vec![0.0f32; n];
        let mut terrain = vec![false; n];
        // Copy the overlap row by row.
        let (cx0, cx1) = (x0.max(g.x0), x1.min(g.x0 + g.nx as i64));
        let (cy0, cy1) = (y0.max(g.y0), y1.min(g.y0 + g.ny as i64));
        if !empty && cx0 < cx1 {
            for gy in cy0..cy1 {
                let src = ((gy - g.y0) as usize) * g.nx + (cx0 - g.x0) as usize;
                let dst = ((gy - y0) as usize) * new.nx + (cx0 - x0) as usize;
                let w = (cx1 - cx0) as usize;
                log_odds[dst..dst + w].copy_from_slice(&self.log_odds[src..src + w]);
                terrain[dst..dst + w].copy_from_slice(&self.terrain[src..src + w]);
            }
        }
        self.geom = new;
        self.log_odds = log_odds;
        self.terrain = terrain;
        self.stamp = vec![0; n];
        self.scan_id = 0;
        self.generation += 1;
        true
    }

    /// Integrates one scan taken at `pose` (odom frame; laser frame = robot
    /// frame), REP-117: a return within `max_range_m` makes the cells before
    /// it freer and its cell more occupied; a longer return, or `+inf` (no
    /// return within `range_max`), frees the beam up to `min(range_max,
    /// max_range_m)`; `NaN`, `-inf` and out-of-limit finite values are
    /// ignored. Returns the number of beams used.
    pub fn integrate_scan(&mut self, pose: Pose2, scan: &LaserScan) -> usize {
        let o = pose.position();
        if !pose.is_finite() || !mappable(o) {
            return 0;
        }
        let range = self.range;
        let pad = Vec2::new(range + self.geom.res(), range + self.geom.res());
        self.reserve(o - pad, o + pad);
        self.scan_id = self.scan_id.wrapping_add(1);
        if self.scan_id == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.scan_id = 1;
        }
        let id = self.scan_id;
        let rmax = scan.range_max as f64;
        let no_return_len = (rmax.is_finite() && rmax > 0.0).then(|| rmax.min(range));
        // A beam's (length, ends in a return).
        let beam = |i: usize, r: f32| -> Option<(Vec2, f64, bool)> {
            let a = scan.beam_angle(i) + pose.theta;
            if !a.is_finite() {
                return None;
            }
            let (len, hit) = if scan.is_return(r) {
                let r = r as f64;
                (r.min(range), r <= range)
            } else if r == f32::INFINITY {
                (no_return_len?, false)
            } else {
                return None;
            };
            Some((Vec2::from_angle(a), len, hit))
        };
        let geom = self.geom;
        self.hits.clear();
        for (i, &r) in scan.ranges.iter().enumerate() {
            if let Some((d, len, true)) = beam(i, r) {
                if let Some(k) = geom.index_of(o + d * len) {
                    if self.stamp[k] != id {
                        self.stamp[k] = id;
                        self.hits.push(k);
                    }
                }
            }
        }
        let start = geom.global(o);
        let mut used = 0;
        for (i, &r) in scan.ranges.iter().enumerate() {
            let Some((d, len, _)) = beam(i, r) else {
                continue;
            };
            used += 1;
            let end = geom.global(o + d * len);
            let (log_odds, stamp) = (&mut self.log_odds, &self.stamp);
            let (miss, lo) = (self.miss, -self.clamp);
            line_cells(start, end, |gx, gy| match geom.index_global(gx, gy) {
                Some(k) => {
                    if stamp[k] != id {
                        log_odds[k] = (log_odds[k] - miss).max(lo);
                    }
                    true
                }
                None => false,
            });
        }
        for &k in &self.hits {
            self.log_odds[k] = (self.log_odds[k] + self.hit).min(self.clamp);
        }
        used
    }

    /// Copies the patch's traversability into the grid: each grid cell whose
    /// centre lies in a patch cell (within `max_range_m` of the robot) takes
    /// that cell's verdict (the latest patch wins). A malformed patch is
    /// ignored. Returns the number of grid cells written.
    pub fn integrate_elevation(&mut self, pose: Pose2, patch: &ElevationPatch) -> usize {
        let n = patch.cells;
        let res = patch.resolution;
        let o = pose.position();
        let well_formed = n > 0
            && res.is_finite()
            && res > 0.0
            && n.checked_mul(n) == Some(patch.traversable.len());
        if !well_formed || !pose.is_finite() || !mappable(o) {
            return 0;
        }
        let reach = (n as f64 * res * std::f64::consts::FRAC_1_SQRT_2).min(self.range);
        let pad = Vec2::new(reach, reach);
        self.reserve(o - pad, o + pad);
        let g = self.geom;
        let (a, b) = (g.global(o - pad), g.global(o + pad));
        let h = (n as f64 - 1.0) / 2.0;
        let mut written = 0;
        for gy in a.1..=b.1 {
            for gx in a.0..=b.0 {
                let Some(k) = g.index_global(gx, gy) else {
                    continue;
                };
                let q = pose.inverse_transform(g.center(k));
                let (col, row) = ((q.x / res + h).round(), (q.y / res + h).round());
                if col < 0.0 || row < 0.0 || col >= n as f64 || row >= n as f64 {
                    continue;
                }
                self.terrain[k] = !patch.traversable[row as usize * n + col as usize];
                written += 1;
            }
        }
        written
    }
}

/// Feeds each new sensor message of the observations to an
/// [`OccupancyGrid`] once: the agents act at the control rate, and a scan or
/// elevation patch whose header `seq` is the one integrated last is not
/// integrated again.
#[derive(Debug, Clone, Copy, Default)]
pub struct GridFeed {
    scan_seq: Option<u64>,
    elevation_seq: Option<u64>,
}

impl GridFeed {
    /// Integrates the scan and then the elevation patch of `obs`, taken at
    /// `pose`, into `grid`, each only when it is new.
    pub fn integrate(&mut self, grid: &mut OccupancyGrid, pose: Pose2, obs: &Observation) {
        if self.scan_seq != Some(obs.scan.header.seq) {
            self.scan_seq = Some(obs.scan.header.seq);
            grid.integrate_scan(pose, &obs.scan);
        }
        if self.elevation_seq != Some(obs.elevation.header.seq) {
            self.elevation_seq = Some(obs.elevation.header.seq);
            grid.integrate_elevation(pose, &obs.elevation);
        }
    }
}
