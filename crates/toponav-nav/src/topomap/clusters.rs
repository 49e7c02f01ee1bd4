//! Free-space segmentation into convex clusters (axis-aligned rectangles of
//! passable cells) and the portals between touching clusters.

use super::space::FreeSpace;
use crate::frontier::GridGeom;
use toponav_core::Vec2;

/// Label of a cell in no cluster.
const NONE: u32 = u32::MAX;

/// One convex cluster: the passable cells `x0..x1` by `y0..y1` (local cell
/// indices of the map's [`GridGeom`], half-open).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cluster {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Cluster {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        (self.x1 - self.x0) as usize * (self.y1 - self.y0) as usize
    }

    /// Whether local cell `(ix, iy)` belongs to the cluster.
    pub fn contains(&self, ix: usize, iy: usize) -> bool {
        (self.x0 as usize..self.x1 as usize).contains(&ix)
            && (self.y0 as usize..self.y1 as usize).contains(&iy)
    }
}

/// The shared boundary of two touching clusters, as a segment on the line
/// between their cells, shortened by half a cell at each end (waypoints keep
/// off the corners).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Portal {
    /// The cluster on the left of (or below) the boundary.
    pub a: u32,
    /// The cluster on the right of (or above) it.
    pub b: u32,
    /// One end of the segment, odom frame, metres.
    pub lo: Vec2,
    /// The other end (`lo` plus a non-negative x or y offset), odom frame,
    /// metres.
    pub hi: Vec2,
    /// The part of the segment where the cells on both sides have at least
    /// the comfortable clearance (or, if none has, the point of greatest
    /// clearance): waypoints are placed here, odom frame, metres.
    pub safe_lo: Vec2,
    /// The other end of that part (`safe_lo` plus a non-negative offset).
    pub safe_hi: Vec2,
    /// Whether the segment is vertical (constant x), else horizontal.
    pub vertical: bool,
}

impl Portal {
    /// Midpoint of the safe part: the portal's point in A* costs, odom
    /// frame, metres.
    pub fn mid(&self) -> Vec2 {
        (self.safe_lo + self.safe_hi) * 0.5
    }

    /// Whether the portal joins cluster `c` to another.
    pub fn touches(&self, c: u32) -> bool {
        self.a == c || self.b == c
    }

    /// Distance from `p` to the segment, metres.
    pub fn dist(&self, p: Vec2) -> f64 {
        let d = self.hi - self.lo;
        let len2 = d.norm_sq();
        let t = if len2 > 0.0 {
            ((p - self.lo).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.dist(self.lo + d * t)
    }
}

/// The clusters of a grid's passable cells and their portals: Topomap's
/// region graph.
///
/// Segmentation: cells are visited row by row; the first passable cell in
/// no cluster seeds a square grown diagonally while it stays passable and
/// unclaimed, then widened column by column and heightened row by row, each
/// side capped at `max_side` cells. Every rectangle is convex, clusters are
/// disjoint and cover every passable cell, and the result depends only on
/// the mask (deterministic).
#[derive(Debug, Clone, Default)]
pub struct ClusterMap {
    geom: GridGeom,
    label: Vec<u32>,
    clusters: Vec<Cluster>,
    portals: Vec<Portal>,
    /// Portals of cluster `c`: `adj[adj_start[c]..adj_start[c + 1]]`.
    adj_start: Vec<u32>,
    adj: Vec<u32>,
}

impl ClusterMap {
    /// An empty map.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets every cluster.
    pub fn clear(&mut self) {
        *self = Self::default();
    }

    /// Segments the passable cells of `space` into rectangles of at most
    /// `max_side` cells per side, then finds their portals; `comfort_m`
    /// (metres) is the clearance that makes a portal point safe.
    pub fn build(&mut self, space: &FreeSpace, max_side: usize, comfort_m: f64) {
        let (geom, passable) = (space.geom(), space.passable());
        self.geom = geom;
        self.clusters.clear();
        self.portals.clear();
        self.label.clear();
        if passable.len() != geom.len() {
            self.geom = GridGeom::empty(geom.res());
            self.index_portals();
            return;
        }
        self.label.resize(geom.len(), NONE);
        let (nx, ny) = (geom.nx, geom.ny);
        let m = max_side.max(1);
        for iy in 0..ny {
            for ix in 0..nx {
                let k = iy * nx + ix;
                if !passable[k] || self.label[k] != NONE {
                    continue;
                }
                let label = &self.label;
                let open = |x: usize, y: usize| passable[y * nx + x] && label[y * nx + x] == NONE;
                let col = |x: usize, y0: usize, y1: usize| (y0..y1).all(|y| open(x, y));
                let row = |y: usize, x0: usize, x1: usize| (x0..x1).all(|x| open(x, y));
                let mut s = 1;
                while s < m
                    && ix + s < nx
                    && iy + s < ny
                    && col(ix + s, iy, iy + s + 1)
                    && row(iy + s, ix, ix + s)
                {
                    s += 1;
                }
                let (mut w, mut h) = (s, s);
                while w < m && ix + w < nx && col(ix + w, iy, iy + h) {
                    w += 1;
                }
                while h < m && iy + h < ny && row(iy + h, ix, ix + w) {
                    h += 1;
                }
                let id = self.clusters.len() as u32;
                for y in iy..iy + h {
                    self.label[y * nx + ix..y * nx + ix + w].fill(id);
                }
                self.clusters.push(Cluster {
                    x0: ix as u32,
                    y0: iy as u32,
                    x1: (ix + w) as u32,
                    y1: (iy + h) as u32,
                });
            }
        }
        self.find_portals(space, comfort_m);
    }

    /// Walks the right and top edge of every cluster; each run of one
    /// neighbouring cluster along it is a portal.
    fn find_portals(&mut self, space: &FreeSpace, comfort_m: f64) {
        let (nx, ny) = (self.geom.nx, self.geom.ny);
        for c in 0..self.clusters.len() {
            let cl = self.clusters[c];
            let (x0, y0, x1, y1) = (
                cl.x0 as usize,
                cl.y0 as usize,
                cl.x1 as usize,
                cl.y1 as usize,
            );
            // Right edge: the column x1, rows y0..y1.
            if x1 < nx {
                self.edge_portals(space, comfort_m, c as u32, Edge::Right(x1), y0..y1);
            }
            // Top edge: the row y1, columns x0..x1.
            if y1 < ny {
                self.edge_portals(space, comfort_m, c as u32, Edge::Top(y1), x0..x1);
            }
        }
        self.index_portals();
    }

    /// Appends the portals of cluster `c` across `edge`, whose cells beyond
    /// the cluster are at positions `span` along it (rows of a right edge,
    /// columns of a top edge).
    fn edge_portals(
        &mut self,
        space: &FreeSpace,
        comfort_m: f64,
        c: u32,
        edge: Edge,
        span: std::ops::Range<usize>,
    ) {
        let g = self.geom;
        let nx = g.nx;
        let r = g.res();
        let (ox, oy) = (g.x0 as f64 * r, g.y0 as f64 * r);
        // The cell beyond the edge at position `i`, how far back (in cell
        // indices) the cluster's cell next to it is, and the point at
        // position `i` (fractional) on the boundary line.
        let beyond = |i: usize| match edge {
            Edge::Right(x1) => i * nx + x1,
            Edge::Top(y1) => y1 * nx + i,
        };
        let back = match edge {
            Edge::Right(_) => 1,
            Edge::Top(_) => nx,
        };
        let at = |i: f64| match edge {
            Edge::Right(x1) => Vec2::new(ox + x1 as f64 * r, oy + (i + 0.5) * r),
            Edge::Top(y1) => Vec2::new(ox + (i + 0.5) * r, oy + y1 as f64 * r),
        };
        // Clearance across the boundary at position `i` (the cell beyond
        // and the cluster's cell before it).
        let across = |i: usize| {
            let k = beyond(i);
            space.clearance_m(k).min(space.clearance_m(k - back))
        };
        let mut runs = Runs::new(c);
        for i in span.start..=span.end {
            let l = if i < span.end {
                self.label[beyond(i)]
            } else {
                NONE
            };
            if let Some((b, s, e)) = runs.push(l, i) {
                let (u, v) = safe_part(s, e, across, comfort_m);
                self.portals.push(Portal {
                    a: c,
                    b,
                    lo: at(s as f64),
                    hi: at(e as f64 - 1.0),
                    safe_lo: at(u as f64),
                    safe_hi: at(v as f64),
                    vertical: matches!(edge, Edge::Right(_)),
                });
            }
        }
    }

    /// Builds the per-cluster portal lists (compressed rows).
    fn index_portals(&mut self) {
        let n = self.clusters.len();
        let mut count = vec![0u32; n + 1];
        for p in &self.portals {
            count[p.a as usize + 1] += 1;
            count[p.b as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        self.adj = vec![0; count[n] as usize];
        let mut fill = count.clone();
        for (i, p) in self.portals.iter().enumerate() {
            for c in [p.a, p.b] {
                self.adj[fill[c as usize] as usize] = i as u32;
                fill[c as usize] += 1;
            }
        }
        self.adj_start = count;
    }

    /// Geometry of the grid the clusters were built on.
    pub fn geom(&self) -> GridGeom {
        self.geom
    }

    /// The clusters, in the order they were seeded.
    pub fn clusters(&self) -> &[Cluster] {
        &self.clusters
    }

    /// The portals.
    pub fn portals(&self) -> &[Portal] {
        &self.portals
    }

    /// Indices of the portals of cluster `c` (empty for an unknown `c`).
    pub fn portals_of(&self, c: u32) -> &[u32] {
        let c = c as usize;
        match (self.adj_start.get(c), self.adj_start.get(c + 1)) {
            (Some(&s), Some(&e)) => &self.adj[s as usize..e as usize],
            _ => &[],
        }
    }

    /// Cluster of cell `k`, if it is in one.
    pub fn cluster_of_cell(&self, k: usize) -> Option<u32> {
        self.label.get(k).copied().filter(|&l| l != NONE)
    }

    /// Cluster holding point `p` (odom frame), if any.
    pub fn cluster_at(&self, p: Vec2) -> Option<u32> {
        self.cluster_of_cell(self.geom.index_of(p)?)
    }

    /// Centre of cluster `c`, odom frame, metres.
    pub fn center(&self, c: u32) -> Option<Vec2> {
        let cl = self.clusters.get(c as usize)?;
        let (g, r) = (self.geom, self.geom.res());
        Some(Vec2::new(
            (g.x0 as f64 + 0.5 * (cl.x0 + cl.x1) as f64) * r,
            (g.y0 as f64 + 0.5 * (cl.y0 + cl.y1) as f64) * r,
        ))
    }
}

/// The cells `u..=v` of the run `s..e` from the first to the last whose
/// clearance is at least `comfort_m`; the first cell of greatest clearance
/// when none is.
fn safe_part(
    s: usize,
    e: usize,
    clearance: impl Fn(usize) -> f64,
    comfort_m: f64,
) -> (usize, usize) {
    let ok: Vec<usize> = (s..e).filter(|&i| clearance(i) >= comfort_m).collect();
    match (ok.first(), ok.last()) {
        (Some(&u), Some(&v)) => (u, v),
        _ => {
            let mut best = (f64::NEG_INFINITY, s);
            for i in s..e {
                let c = clearance(i);
                if c > best.0 {
                    best = (c, i);
                }
            }
            (best.1, best.1)
        }
    }
}

/// An edge of a cluster that may hold portals, with the local index of the
/// column or row of cells just beyond it.
#[derive(Debug, Clone, Copy)]
enum Edge {
    /// The right edge: the column `x1`.
    Right(usize),
    /// The top edge: the row `y1`.
    Top(usize),
}

/// Runs of one neighbour label along a cluster edge.
struct Runs {
    own: u32,
    cur: u32,
    start: usize,
}

impl Runs {
    fn new(own: u32) -> Self {
        Self {
            own,
            cur: NONE,
            start: 0,
        }
    }

    /// Feeds the label at position `i`; returns a finished run `(label,
    /// start, end)` (half-open) of a cluster other than the own one.
    fn push(&mut self, l: u32, i: usize) -> Option<(u32, usize, usize)> {
        if l == self.cur {
            return None;
        }
        let done = (self.cur != NONE && self.cur != self.own).then_some((self.cur, self.start, i));
        self.cur = l;
        self.start = i;
        done
    }
}
