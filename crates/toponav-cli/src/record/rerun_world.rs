//! The static part of a Rerun recording: the world (obstacle outlines,
//! landmarks, hills as a shaded grid image, ROS-map cells) and the goal,
//! all in the world frame (`world`, metres, z up).

use toponav_core::Vec2;
use toponav_rerun::geom::{circle, gray_grid, p3};
use toponav_rerun::rerun::{self, Color, RecordingStream};
use toponav_sim::world::World;

/// Logs the world (static): `world` axes (z up), `world/obstacles`
/// (outlines), `world/landmarks` (labelled by class), `world/hills`
/// (terrain heights, shaded), `world/cells` (a ROS map's blocked cells),
/// `world/arena` (its bounds) and `world/goal` (`goal`, radius `goal_radius`).
pub fn log_world(
    rec: &RecordingStream,
    w: &World,
    goal: Vec2,
    goal_radius: f64,
) -> rerun::RecordingStreamResult<()> {
    rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    log_outlines(rec, w)?;
    if !w.landmarks.is_empty() {
        rec.log_static(
            "world/landmarks",
            &rerun::Points3D::new(w.landmarks.iter().map(|l| p3(l.position, 0.05)))
                .with_radii([0.12])
                .with_colors([Color::from_rgb(255, 170, 0)])
                .with_show_labels(false)
                .with_labels(
                    w.landmarks
                        .iter()
                        .map(|l| format!("{} #{}", l.appearance.class.name(), l.id)),
                ),
        )?;
    }
    log_grids(rec, w)?;
    rec.log_static(
        "world/goal",
        &rerun::Points3D::new([p3(goal, 0.05)])
            .with_radii([goal_radius as f32])
            .with_colors([Color::from_rgb(230, 30, 30)])
            .with_labels(["goal"]),
    )?;
    Ok(())
}

/// `world/obstacles` (outlines) and `world/arena` (its bounds).
fn log_outlines(rec: &RecordingStream, w: &World) -> rerun::RecordingStreamResult<()> {
    let mut strips: Vec<Vec<[f32; 3]>> = w
        .circles
        .iter()
        .map(|c| circle(c.center, c.radius, 0.0))
        .collect();
    for poly in &w.polygons {
        let mut s: Vec<[f32; 3]> = poly.vertices.iter().map(|v| p3(*v, 0.0)).collect();
        if let Some(first) = s.first().copied() {
            s.push(first);
        }
        strips.push(s);
    }
    rec.log_static(
        "world/obstacles",
        &rerun::LineStrips3D::new(strips)
            .with_colors([Color::from_rgb(200, 200, 200)])
            .with_radii([0.03]),
    )?;
    let (lo, hi) = (w.min, w.max);
    let bounds = [
        p3(lo, 0.0),
        p3(Vec2::new(hi.x, lo.y), 0.0),
        p3(hi, 0.0),
        p3(Vec2::new(lo.x, hi.y), 0.0),
        p3(lo, 0.0),
    ];
    rec.log_static(
        "world/arena",
        &rerun::LineStrips3D::new([bounds])
            .with_colors([Color::from_rgb(90, 90, 90)])
            .with_radii([0.02]),
    )?;
    Ok(())
}

/// `world/hills` (terrain heights, shaded) and `world/cells` (a ROS map's
/// blocked cells).
fn log_grids(rec: &RecordingStream, w: &World) -> rerun::RecordingStreamResult<()> {
    if let Some(t) = &w.terrain {
        // Heights as a shaded grey image: 0 at the lowest cell, 255 at the highest.
        let (min, max) = t
            .heights
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &h| {
                (a.min(h), b.max(h))
            });
        let span = (max - min).max(1e-6);
        let data: Vec<u8> = t
            .heights
            .iter()
            .map(|&h| (((h - min) / span) * 255.0).round() as u8)
            .collect();
        rec.log_static(
            "world/hills",
            &gray_grid(data, [t.nx, t.ny], t.resolution, t.origin, -0.01)
                .with_colormap(rerun::components::Colormap::Grayscale)
                .with_opacity(0.6),
        )?;
    }
    if let Some(c) = &w.cells {
        let data: Vec<u8> = c.blocked.iter().map(|&b| if b { 100 } else { 0 }).collect();
        rec.log_static(
            "world/cells",
            &gray_grid(
                data,
                [c.width, c.height],
                c.resolution,
                c.origin.position(),
                -0.02,
            )
            .with_colormap(rerun::components::Colormap::RvizMap),
        )?;
    }
    Ok(())
}
