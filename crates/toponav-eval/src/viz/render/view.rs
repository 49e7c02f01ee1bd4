//! World-to-pixel mapping of a picture.

use super::*;
use toponav_core::{Pose2, Vec2};

/// The map from world metres to image pixels of one picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Lower-left corner drawn, metres, world frame.
    pub min: Vec2,
    /// Upper-right corner drawn, metres, world frame.
    pub max: Vec2,
    /// Pixels per metre.
    pub scale: f64,
    /// Blank border around the arena, pixels.
    pub margin: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

impl View {
    /// Fits the arena (or, for a degenerate arena, the finite points of the
    /// episode) into an image whose longer side is `max_pixels` (at most
    /// [`MAX_SIDE`], at least 1).
    pub fn fit(p: &EpisodePicture, max_pixels: u32) -> Self {
        let (min, max) = bounds(p);
        let long = max_pixels.clamp(1, MAX_SIDE);
        let margin = (long / 40).min(16) as f64;
        let inner = (long as f64 - 2.0 * margin).max(1.0);
        let ext = max - min;
        let scale = inner / ext.x.max(ext.y);
        let side = |e: f64| ((e * scale).round() + 2.0 * margin).clamp(1.0, long as f64) as u32;
        Self {
            min,
            max,
            scale,
            margin,
            width: side(ext.x),
            height: side(ext.y),
        }
    }

    /// Pixel coordinates (x right, y down) of a world point, clamped to a
    /// range tiny-skia handles.
    #[inline]
    pub fn to_px(&self, p: Vec2) -> (f32, f32) {
        let x = self.margin + (p.x - self.min.x) * self.scale;
        let y = self.margin + (self.max.y - p.y) * self.scale;
        (x.clamp(-1e6, 1e6) as f32, y.clamp(-1e6, 1e6) as f32)
    }

    /// World point at the centre of pixel (`px`, `py`).
    #[inline]
    pub fn to_world(&self, px: u32, py: u32) -> Vec2 {
        Vec2::new(
            self.min.x + (px as f64 + 0.5 - self.margin) / self.scale,
            self.max.y - (py as f64 + 0.5 - self.margin) / self.scale,
        )
    }

    /// Length of the scale bar, metres (1, 2 or 5 times a power of ten, about
    /// a fifth of the arena width).
    pub fn scale_bar_m(&self) -> f64 {
        let target = 0.2 * (self.max.x - self.min.x);
        let k = 10f64.powf(target.log10().floor());
        [5.0, 2.0, 1.0]
            .into_iter()
            .map(|f| f * k)
            .find(|&m| m <= target)
            .unwrap_or(k)
    }
}

pub(super) fn bounds(p: &EpisodePicture) -> (Vec2, Vec2) {
    let (min, max) = (p.world.min, p.world.max);
    let ext = max - min;
    if ext.is_finite() && ext.x > 0.0 && ext.y > 0.0 {
        return (min, max);
    }
    let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    let pts = [min, max, p.start.position(), p.goal];
    for q in pts
        .into_iter()
        .chain(p.trajectory.iter().map(Pose2::position))
    {
        if q.is_finite() && q.x.abs() < 1e150 && q.y.abs() < 1e150 {
            lo = Vec2::new(lo.x.min(q.x), lo.y.min(q.y));
            hi = Vec2::new(hi.x.max(q.x), hi.y.max(q.y));
        }
    }
    if !lo.is_finite() {
        return (Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0));
    }
    let c = (lo + hi) * 0.5;
    let half = Vec2::new(
        ((hi.x - lo.x) * 0.5).max(0.5),
        ((hi.y - lo.y) * 0.5).max(0.5),
    );
    (c - half, c + half)
}
