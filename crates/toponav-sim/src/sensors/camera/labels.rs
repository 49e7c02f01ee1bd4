//! What the camera saw: per-column labels from [`Camera::render`] and the
//! per-landmark 2D boxes [`Camera::labels`] builds from them.

use super::Camera;
use crate::world::{HitObject, ObjectClass, World};
use serde::{Deserialize, Serialize};

/// A tree crown's visible rows in one column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrownSpan {
    /// The tree's landmark (index into `World::landmarks`).
    pub landmark: u32,
    /// First (top) row drawn, pixels.
    pub top_row: u32,
    /// Last (bottom) row drawn, pixels, inclusive.
    pub bottom_row: u32,
    /// Distance from the camera to the crown's near side, metres.
    pub range: f64,
}

/// What one image column shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnLabel {
    /// The object drawn in the column (`None`: only sky and ground).
    pub object: Option<HitObject>,
    /// Its landmark (index into `World::landmarks`), if it is one.
    pub landmark: Option<u32>,
    /// Distance along the column's ray to the object, metres (`+inf` if none).
    pub range: f64,
    /// First (top) row of the object, pixels (meaningful when `object` is set).
    pub top_row: u32,
    /// Last (bottom) row of the object, pixels, inclusive.
    pub bottom_row: u32,
    /// A tree crown drawn over the column, if any.
    pub crown: Option<CrownSpan>,
}

/// One visible landmark's 2D box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxLabel {
    /// Index into `World::landmarks`.
    pub landmark: u32,
    /// The landmark's instance id (`Landmark::id`).
    pub instance_id: u32,
    /// Its class.
    pub class: ObjectClass,
    /// Box `[x0, y0, x1, y1]`, pixels, x1/y1 exclusive (x0 = first column).
    pub bbox: [u32; 4],
    /// Nearest distance over its columns, metres: the surface hit (what a
    /// LiDAR beam at that bearing returns) or, for a crown, its near side.
    pub range: f64,
    /// Bearing of the box's centre column, radians, robot frame
    /// (counter-clockwise, 0 = straight ahead).
    pub bearing: f64,
}

impl Camera {
    /// 2D boxes of the landmarks visible in `columns` (from
    /// [`Camera::render`] in `world`): per landmark the columns where it is
    /// drawn (trunk/body or crown), their top and bottom rows, nearest
    /// range; sorted by landmark index.
    pub fn labels(&self, world: &World, columns: &[ColumnLabel]) -> Vec<BoxLabel> {
        use std::collections::BTreeMap;
        // landmark -> (x0, y0, x1, y1 inclusive, range)
        let mut acc: BTreeMap<u32, (u32, u32, u32, u32, f64)> = BTreeMap::new();
        let mut add = |li: u32, x: u32, y0: u32, y1: u32, r: f64| {
            let e = acc.entry(li).or_insert((x, y0, x, y1, r));
            e.0 = e.0.min(x);
            e.1 = e.1.min(y0);
            e.2 = e.2.max(x);
            e.3 = e.3.max(y1);
            e.4 = e.4.min(r);
        };
        for (x, c) in columns.iter().enumerate() {
            if let (Some(li), Some(_)) = (c.landmark, c.object) {
                add(li, x as u32, c.top_row, c.bottom_row, c.range);
            }
            if let Some(cr) = c.crown {
                add(cr.landmark, x as u32, cr.top_row, cr.bottom_row, cr.range);
            }
        }
        let mut out = Vec::new();
        for (li, (x0, y0, x1, y1, r)) in acc {
            let Some(l) = world.landmarks.get(li as usize) else {
                continue;
            };
            let xc = (x0 + x1 + 1) as f64 / 2.0;
            let bearing = self.intrinsics.column_bearing(xc);
            out.push(BoxLabel {
                landmark: li,
                instance_id: l.id,
                class: l.appearance.class,
                bbox: [x0, y0, x1 + 1, y1 + 1],
                range: r,
                bearing,
            });
        }
        out
    }
}
