//! Planar geometry as Rerun's 3D values (z up, metres).

use crate::rerun;
use toponav_core::{Pose2, Vec2};

/// Vertices of a circle's outline.
const CIRCLE_SEGMENTS: usize = 24;

/// `[x, y, z]` of a planar point at height `z`.
pub fn p3(p: Vec2, z: f32) -> [f32; 3] {
    [p.x as f32, p.y as f32, z]
}

/// A closed outline of the circle (`c`, `r`) at height `z`.
pub fn circle(c: Vec2, r: f64, z: f32) -> Vec<[f32; 3]> {
    (0..=CIRCLE_SEGMENTS)
        .map(|i| {
            let a = i as f64 / CIRCLE_SEGMENTS as f64 * std::f64::consts::TAU;
            p3(c + Vec2::new(r * a.cos(), r * a.sin()), z)
        })
        .collect()
}

/// A grid of one byte per cell (`size` = [columns, rows], row-major from
/// `origin`, the lower-left corner, metres; `resolution` metres a cell) as
/// a Rerun grid map at height `z`; the caller picks the colormap.
pub fn gray_grid(
    data: Vec<u8>,
    size: [usize; 2],
    resolution: f64,
    origin: Vec2,
    z: f32,
) -> rerun::GridMap {
    let format = rerun::components::ImageFormat::from_color_model(
        [size[0] as u32, size[1] as u32],
        rerun::ColorModel::L,
        rerun::ChannelDatatype::U8,
    );
    rerun::GridMap::new(data, format, resolution as f32).with_translation(p3(origin, z))
}

/// A planar pose as a Rerun transform (rotation about z).
pub fn transform(p: Pose2) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(
        [p.x as f32, p.y as f32, 0.0],
        rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(p.theta as f32)),
    )
}

/// The returns of `scan` as points in the laser frame at height `z`
/// (finite ranges within `[range_min, range_max]` only).
pub fn scan_points(scan: &toponav_core::LaserScan, z: f32) -> Vec<[f32; 3]> {
    scan.ranges
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite() && **r >= scan.range_min && **r <= scan.range_max)
        .map(|(i, &r)| {
            let a = scan.angle_min + i as f64 * scan.angle_increment;
            p3(Vec2::from_angle(a) * r as f64, z)
        })
        .collect()
}
