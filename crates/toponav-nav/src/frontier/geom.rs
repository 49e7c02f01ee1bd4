//! Where a grid lies in the odom frame, and integer lines across it.

use toponav_core::Vec2;

/// Positions farther than this from the odom origin are not mapped, metres
/// (keeps cell indices far from integer overflow whatever the odometry says).
pub const MAX_COORD_M: f64 = 1.0e6;

/// Whether `p` is finite and within [`MAX_COORD_M`] of the odom origin on
/// both axes (only such points are mapped).
#[inline]
pub(crate) fn mappable(p: Vec2) -> bool {
    p.x.abs() <= MAX_COORD_M && p.y.abs() <= MAX_COORD_M
}

/// Placement of a grid in the odom frame: cell `(ix, iy)` (local) covers
/// `[(x0 + ix) res, (x0 + ix + 1) res) x [(y0 + iy) res, ...)`; cells are
/// stored row-major, `k = iy * nx + ix`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GridGeom {
    /// Cell edge, metres, stored as `f64::to_bits` so the type is `Eq`.
    pub(crate) res_bits: u64,
    /// Global cell index of local column 0.
    pub x0: i64,
    /// Global cell index of local row 0.
    pub y0: i64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
}

impl GridGeom {
    /// An empty grid of `res`-metre cells.
    pub fn empty(res: f64) -> Self {
        Self {
            res_bits: res.to_bits(),
            ..Self::default()
        }
    }

    /// Cell edge, metres.
    #[inline]
    pub fn res(&self) -> f64 {
        f64::from_bits(self.res_bits)
    }

    /// Number of cells.
    #[inline]
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no cells.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Global cell of a point (the caller keeps `|p|` within [`MAX_COORD_M`]).
    #[inline]
    pub fn global(&self, p: Vec2) -> (i64, i64) {
        let r = self.res();
        ((p.x / r).floor() as i64, (p.y / r).floor() as i64)
    }

    /// Local index of a global cell, if inside.
    #[inline]
    pub fn index_global(&self, gx: i64, gy: i64) -> Option<usize> {
        let (ix, iy) = (gx - self.x0, gy - self.y0);
        (ix >= 0 && iy >= 0 && (ix as usize) < self.nx && (iy as usize) < self.ny)
            .then(|| iy as usize * self.nx + ix as usize)
    }

    /// Local index of the cell holding `p`, if inside (and `p` is finite and
    /// within [`MAX_COORD_M`]).
    #[inline]
    pub fn index_of(&self, p: Vec2) -> Option<usize> {
        if !mappable(p) {
            return None;
        }
        let (gx, gy) = self.global(p);
        self.index_global(gx, gy)
    }

    /// The cell nearest to `p` (centre to `p`) within `max_m` metres among
    /// those for which `ok` holds; the first in row-major order on ties.
    /// `None` for an empty grid, an unmappable `p` or a negative or
    /// non-finite `max_m`.
    pub(crate) fn nearest_cell(
        &self,
        p: Vec2,
        max_m: f64,
        ok: impl Fn(usize) -> bool,
    ) -> Option<usize> {
        if self.is_empty() || !mappable(p) || !(max_m.is_finite() && max_m >= 0.0) {
            return None;
        }
        let r = (max_m / self.res()).ceil() as i64;
        let (cx, cy) = self.global(p);
        let mut best: Option<(f64, usize)> = None;
        for gy in cy - r..=cy + r {
            for gx in cx - r..=cx + r {
                let Some(k) = self.index_global(gx, gy) else {
                    continue;
                };
                let d = self.center(k).dist(p);
                if d <= max_m && ok(k) && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, k));
                }
            }
        }
        best.map(|(_, k)| k)
    }

    /// Local column and row of index `k`.
    #[inline]
    pub fn xy(&self, k: usize) -> (usize, usize) {
        (k % self.nx, k / self.nx)
    }

    /// Centre of cell `k`, odom frame, metres.
    #[inline]
    pub fn center(&self, k: usize) -> Vec2 {
        let (ix, iy) = self.xy(k);
        let r = self.res();
        Vec2::new(
            (self.x0 + ix as i64) as f64 * r + 0.5 * r,
            (self.y0 + iy as i64) as f64 * r + 0.5 * r,
        )
    }
}

/// Visits the cells of the integer (Bresenham) line from `a` to `b`, both
/// included, until `f` returns `false`.
pub(crate) fn line_cells(a: (i64, i64), b: (i64, i64), mut f: impl FnMut(i64, i64) -> bool) {
    let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
    let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
    let (mut x, mut y, mut err) = (a.0, a.1, dx + dy);
    loop {
        if !f(x, y) || (x == b.0 && y == b.1) {
            return;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
    }
}
