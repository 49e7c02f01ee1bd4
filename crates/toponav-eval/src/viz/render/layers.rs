//! The drawing layers of a picture: raster (ground, hills, seen area,
//! map cells) and vector (obstacles, graph, paths, markers).

use super::*;
use tiny_skia::{
    FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform,
};
use toponav_core::{Pose2, Vec2};
use toponav_sim::world::World;

#[inline]
pub(super) fn mix(a: [u8; 3], b: [u8; 3], t: f32) -> [u8; 3] {
    let f = |x: u8, y: u8| (x as f32 + (y as f32 - x as f32) * t).round() as u8;
    [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2])]
}

/// Index of the cell of a `nx` x `ny` grid at `origin` holding `p`.
#[inline]
pub(super) fn cell(origin: Vec2, res: f64, nx: usize, ny: usize, p: Vec2) -> Option<usize> {
    let fx = (p.x - origin.x) / res;
    let fy = (p.y - origin.y) / res;
    (fx >= 0.0 && fy >= 0.0 && fx < nx as f64 && fy < ny as f64)
        .then(|| fy as usize * nx + fx as usize)
}

/// Ground, hills, seen tint and map cells, one pass over the pixels.
pub(super) fn raster(pm: &mut Pixmap, v: &View, p: &EpisodePicture) {
    let w = p.world;
    let good = |r: f64| r.is_finite() && r > 0.0;
    let fits = |nx: usize, ny: usize, len: usize| nx.checked_mul(ny).is_some_and(|n| n <= len);
    let terrain = w
        .terrain
        .as_ref()
        .filter(|t| good(t.resolution) && fits(t.nx, t.ny, t.heights.len()));
    let hmax = terrain.map_or(0.0, |t| {
        t.heights
            .iter()
            .copied()
            .filter(|h| h.is_finite())
            .fold(0f32, f32::max)
    });
    let mask = p.mask.filter(|m| good(m.resolution) && !p.seen.is_empty());
    let cells = w
        .cells
        .as_ref()
        .filter(|c| good(c.resolution) && c.width > 0 && fits(c.width, c.height, c.blocked.len()));
    let (cs, cc) = cells.map_or((0.0, 1.0), |c| c.origin.theta.sin_cos());
    let (a, b) = (v.to_px(v.min), v.to_px(v.max));
    let (x0, x1, y0, y1) = (
        a.0.round() as i64,
        b.0.round() as i64,
        b.1.round() as i64,
        a.1.round() as i64,
    );
    let width = v.width as usize;
    for (k, px) in pm.data_mut().chunks_exact_mut(4).enumerate() {
        let (ix, iy) = ((k % width) as u32, (k / width) as u32);
        let inside = (x0..x1).contains(&(ix as i64)) && (y0..y1).contains(&(iy as i64));
        let mut c = if inside { GROUND_RGB } else { PAPER };
        if inside {
            let q = v.to_world(ix, iy);
            if let Some(t) = terrain {
                if let Some(i) = cell(t.origin, t.resolution, t.nx, t.ny, q) {
                    if hmax > 1e-6 {
                        c = mix(c, HILL, 0.75 * (t.heights[i] / hmax).clamp(0.0, 1.0));
                    }
                    if t.slopes.get(i).is_some_and(|&s| s as f64 > t.max_slope) {
                        c = if (ix + iy) % 6 < 2 {
                            mix(STEEP, BLACK, 0.15)
                        } else {
                            mix(c, STEEP, 0.35)
                        };
                    }
                }
            }
            if let Some(m) = mask {
                let i = cell(m.origin, m.resolution, m.nx, m.ny, q);
                if i.is_some_and(|i| p.seen.get(i) == Some(&true)) {
                    c = mix(c, SEEN, 0.3);
                }
            }
            if let Some(l) = cells {
                let d = q - l.origin.position();
                let g = Vec2::new(cc * d.x + cs * d.y, -cs * d.x + cc * d.y);
                let z = Vec2::default();
                if let Some(i) = cell(z, l.resolution, l.width, l.height, g) {
                    if l.blocked[i] {
                        c = WALL_RGB;
                    }
                }
            }
        }
        px.copy_from_slice(&[c[0], c[1], c[2], 255]);
    }
    // Cells smaller than a pixel: mark the pixel under each blocked cell centre.
    if let Some(l) = cells.filter(|l| l.resolution * v.scale < 2.0) {
        let data = pm.data_mut();
        for (i, _) in l.blocked[..l.width * l.height]
            .iter()
            .enumerate()
            .filter(|(_, &b)| b)
        {
            let (x, y) = v.to_px(l.cell_center(i % l.width, i / l.width));
            let (x, y) = (x.floor() as i64, y.floor() as i64);
            if (x0..x1).contains(&x) && (y0..y1).contains(&y) {
                let k = 4 * (y as usize * width + x as usize);
                data[k..k + 3].copy_from_slice(&WALL_RGB);
            }
        }
    }
}

/// Vector drawing on the pixmap, sizes in pixels times `u`.
pub(super) struct Draw {
    pub(super) pm: Pixmap,
    pub(super) view: View,
    pub(super) u: f32,
}

pub(super) fn paint(rgb: [u8; 3], a: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], a);
    p.anti_alias = true;
    p
}

impl Draw {
    pub(super) fn fill(&mut self, path: Option<tiny_skia::Path>, rgb: [u8; 3], a: u8) {
        if let Some(path) = path {
            let pt = paint(rgb, a);
            self.pm
                .fill_path(&path, &pt, FillRule::Winding, Transform::identity(), None);
        }
    }

    pub(super) fn stroke(
        &mut self,
        path: impl Into<Option<tiny_skia::Path>>,
        rgb: [u8; 3],
        a: u8,
        width: f32,
        dash: Option<StrokeDash>,
    ) {
        if let Some(path) = path.into() {
            let s = Stroke {
                width,
                line_cap: LineCap::Round,
                line_join: LineJoin::Round,
                dash,
                ..Stroke::default()
            };
            self.pm
                .stroke_path(&path, &paint(rgb, a), &s, Transform::identity(), None);
        }
    }

    /// Whether a disc of radius `r` px at (`x`, `y`) px touches the image.
    pub(super) fn visible(&self, (x, y): (f32, f32), r: f32) -> bool {
        x + r >= 0.0
            && y + r >= 0.0
            && x - r <= self.view.width as f32
            && y - r <= self.view.height as f32
    }

    pub(super) fn obstacles(&mut self, w: &World) {
        let s = self.view.scale as f32;
        for c in &w.circles {
            let r = (c.radius as f32 * s).clamp(0.8, 1e6);
            let q = self.view.to_px(c.center);
            let ok = c.center.is_finite() && c.radius > 0.0 && c.radius.is_finite();
            if !ok || !self.visible(q, r) {
                continue;
            }
            let rgb = obstacle_rgb(w, c.landmark);
            self.fill(PathBuilder::from_circle(q.0, q.1, r), rgb, 255);
            if r >= 4.0 {
                self.stroke(
                    PathBuilder::from_circle(q.0, q.1, r),
                    mix(rgb, BLACK, 0.4),
                    255,
                    1.0,
                    None,
                );
            }
        }
        for poly in &w.polygons {
            if poly.vertices.len() < 3 || !poly.vertices.iter().all(|v| v.is_finite()) {
                continue;
            }
            let rgb = obstacle_rgb(w, poly.landmark);
            let mut pb = PathBuilder::new();
            let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
            for (i, &v) in poly.vertices.iter().enumerate() {
                let q = self.view.to_px(v);
                (lo, hi) = (
                    (lo.0.min(q.0), lo.1.min(q.1)),
                    (hi.0.max(q.0), hi.1.max(q.1)),
                );
                if i == 0 {
                    pb.move_to(q.0, q.1)
                } else {
                    pb.line_to(q.0, q.1)
                }
            }
            pb.close();
            let c = ((lo.0 + hi.0) * 0.5, (lo.1 + hi.1) * 0.5);
            if !self.visible(c, (hi.0 - lo.0).max(hi.1 - lo.1)) {
                continue;
            }
            let path = pb.finish();
            self.fill(path.clone(), rgb, 255);
            self.stroke(path, mix(rgb, BLACK, 0.4), 255, 1.0, None);
            if (hi.0 - lo.0).max(hi.1 - lo.1) < 1.5 {
                self.fill(
                    Rect::from_xywh(c.0 - 0.75, c.1 - 0.75, 1.5, 1.5).map(PathBuilder::from_rect),
                    rgb,
                    255,
                );
            }
        }
    }

    /// A polyline through the finite points, broken at non-finite ones and
    /// thinned to about one vertex per pixel.
    pub(super) fn polyline(
        &mut self,
        pts: impl Iterator<Item = Vec2>,
        rgb: [u8; 3],
        a: u8,
        width: f32,
        dash: Option<StrokeDash>,
    ) {
        let mut pb = PathBuilder::new();
        // Last vertex written, and a skipped point that must end the run.
        let mut last: Option<(f32, f32)> = None;
        let mut pending: Option<(f32, f32)> = None;
        for p in pts {
            if !p.is_finite() {
                if let Some(q) = pending.take() {
                    pb.line_to(q.0, q.1);
                }
                last = None;
                continue;
            }
            let q = self.view.to_px(p);
            match last {
                None => pb.move_to(q.0, q.1),
                Some(l) if (q.0 - l.0).abs() + (q.1 - l.1).abs() < 0.5 => {
                    pending = Some(q);
                    continue;
                }
                Some(_) => pb.line_to(q.0, q.1),
            }
            last = Some(q);
            pending = None;
        }
        if let Some(q) = pending {
            pb.line_to(q.0, q.1);
        }
        self.stroke(pb.finish(), rgb, a, width, dash);
    }

    pub(super) fn node(&mut self, p: Vec2, style: NodeStyle) {
        if !p.is_finite() {
            return;
        }
        let (q, r) = (self.view.to_px(p), 3.5 * self.u);
        let square = |rgb| {
            Rect::from_xywh(q.0 - r, q.1 - r, 2.0 * r, 2.0 * r)
                .map(PathBuilder::from_rect)
                .map(|p| (p, rgb))
        };
        match style {
            NodeStyle::Landmark => self.fill(PathBuilder::from_circle(q.0, q.1, r), NODE_RGB, 255),
            NodeStyle::Subgoal => {
                let path = PathBuilder::from_circle(q.0, q.1, 1.3 * r);
                self.fill(path.clone(), NODE_RGB, 255);
                self.stroke(path, BLACK, 255, self.u, None);
            }
            NodeStyle::Frontier => self.stroke(
                PathBuilder::from_circle(q.0, q.1, r),
                [0, 150, 170],
                255,
                1.5 * self.u,
                None,
            ),
            NodeStyle::Start | NodeStyle::Goal => {
                let rgb = if style == NodeStyle::Start {
                    NODE_RGB
                } else {
                    GOAL_RGB
                };
                if let Some((path, rgb)) = square(rgb) {
                    self.fill(Some(path.clone()), rgb, 255);
                    self.stroke(path, BLACK, 255, 0.8 * self.u, None);
                }
            }
        }
    }

    pub(super) fn cross(&mut self, p: Vec2) {
        if !p.is_finite() {
            return;
        }
        let (q, r) = (self.view.to_px(p), 4.0 * self.u);
        let mut pb = PathBuilder::new();
        pb.move_to(q.0 - r, q.1 - r);
        pb.line_to(q.0 + r, q.1 + r);
        pb.move_to(q.0 - r, q.1 + r);
        pb.line_to(q.0 + r, q.1 - r);
        self.stroke(pb.finish(), MAGENTA, 255, 1.6 * self.u, None);
    }

    /// A robot disc with a heading tick: filled with `fill` (the start) or
    /// just outlined (the final pose).
    pub(super) fn robot(&mut self, pose: Pose2, radius: f64, fill: Option<[u8; 3]>) {
        if !pose.is_finite() {
            return;
        }
        let min_r = if fill.is_some() { 6.0 } else { 3.0 } * self.u;
        let r = ((radius * self.view.scale) as f32)
            .clamp(min_r, 1e6)
            .max(min_r);
        let q = self.view.to_px(pose.position());
        let circle = PathBuilder::from_circle(q.0, q.1, r);
        if let Some(rgb) = fill {
            self.fill(circle.clone(), rgb, 255);
        }
        self.stroke(circle, BLACK, 255, 1.2 * self.u, None);
        let (s, c) = pose.theta.sin_cos();
        let mut pb = PathBuilder::new();
        pb.move_to(q.0, q.1);
        pb.line_to(q.0 + 1.8 * r * c as f32, q.1 - 1.8 * r * s as f32);
        self.stroke(pb.finish(), BLACK, 255, 2.0 * self.u, None);
    }

    pub(super) fn goal(&mut self, g: Vec2, radius: f64) {
        if !g.is_finite() {
            return;
        }
        let q = self.view.to_px(g);
        let rr = (radius * self.view.scale) as f32;
        if rr.is_finite() && rr >= 1.0 {
            let circle = PathBuilder::from_circle(q.0, q.1, rr.min(1e6));
            self.fill(circle.clone(), GOAL_RGB, 40);
            self.stroke(circle, GOAL_RGB, 200, 1.2 * self.u, None);
        }
        let h = 7.0 * self.u;
        let mut pb = PathBuilder::new();
        pb.move_to(q.0, q.1 - h);
        pb.line_to(q.0 + h, q.1);
        pb.line_to(q.0, q.1 + h);
        pb.line_to(q.0 - h, q.1);
        pb.close();
        let path = pb.finish();
        self.fill(path.clone(), GOAL_RGB, 255);
        self.stroke(path, [120, 0, 0], 255, self.u, None);
    }

    /// A black bar of [`View::scale_bar_m`] metres in the lower-left corner.
    pub(super) fn scale_bar(&mut self) {
        let (m, u) = (self.view.scale_bar_m(), self.u);
        let len = (m * self.view.scale) as f32;
        let (x, y) = (
            self.view.margin as f32 + 8.0 * u,
            self.view.height as f32 - self.view.margin as f32 - 8.0 * u,
        );
        if !len.is_finite()
            || len < 4.0
            || x + len + 3.0 * u > self.view.width as f32
            || y < 8.0 * u
        {
            return;
        }
        let back = Rect::from_xywh(x - 3.0 * u, y - 8.0 * u, len + 6.0 * u, 11.0 * u);
        self.fill(back.map(PathBuilder::from_rect), PAPER, 200);
        self.fill(
            Rect::from_xywh(x, y - 3.0 * u, len, 3.0 * u).map(PathBuilder::from_rect),
            BLACK,
            255,
        );
        let mut pb = PathBuilder::new();
        for t in [x, x + len] {
            pb.move_to(t, y - 7.0 * u);
            pb.line_to(t, y);
        }
        self.stroke(pb.finish(), BLACK, 255, 1.2 * u, None);
    }
}
