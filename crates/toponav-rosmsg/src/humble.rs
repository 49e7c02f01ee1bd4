//! ROS 2 **Humble** layouts of the messages whose layout changed after
//! Humble: `visualization_msgs/Marker` (Iron added `texture_resource`,
//! `texture`, `uv_coordinates` and `mesh_file`). A Humble peer cannot
//! decode the Jazzy marker, so the node built with `--features humble`
//! publishes these. Convert with `From<&crate::visualization_msgs::Marker>`:
//! the Iron-only fields are dropped.

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::ros_type;
use crate::std_msgs::{ColorRGBA, Header};
use crate::visualization_msgs::{self as jazzy, marker_constants};
use serde::{Deserialize, Serialize};

/// `visualization_msgs/Marker`, Humble field order. Fields as in
/// [`jazzy::Marker`] (same units and frames).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and the frame `pose` and `points` are in.
    pub header: Header,
    /// Namespace; with `id` names the object.
    pub ns: String,
    /// Object id within `ns`.
    pub id: i32,
    /// Shape: one of the `jazzy::Marker::*` type constants.
    #[serde(rename = "type")]
    pub kind: i32,
    /// `ADD` (0), `DELETE` (2) or `DELETEALL` (3).
    pub action: i32,
    /// Pose of the object in `header.frame_id`, metres.
    pub pose: Pose,
    /// Size, metres.
    pub scale: Vector3,
    /// Colour of the whole object.
    pub color: ColorRGBA,
    /// How long the object stays; zero = forever.
    pub lifetime: Duration,
    /// Whether to re-transform into the frame every update.
    pub frame_locked: bool,
    /// Points, metres, in `header.frame_id` (relative to `pose`).
    pub points: Vec<Point>,
    /// Per-point colours (empty or one per point).
    pub colors: Vec<ColorRGBA>,
    /// Text of `TEXT_VIEW_FACING` markers.
    pub text: String,
    /// Mesh URI of `MESH_RESOURCE` markers.
    pub mesh_resource: String,
    /// Whether to use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_type!(
    Marker,
    "visualization_msgs",
    "Marker",
    [Header, Pose, Vector3, ColorRGBA, Duration, Point],
    concat!(
        marker_constants!(),
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\nbool mesh_use_embedded_materials"
    )
);

impl From<&jazzy::Marker> for Marker {
    fn from(m: &jazzy::Marker) -> Self {
        Self {
            header: m.header.clone(),
            ns: m.ns.clone(),
            id: m.id,
            kind: m.kind,
            action: m.action,
            pose: m.pose,
            scale: m.scale,
            color: m.color,
            lifetime: m.lifetime,
            frame_locked: m.frame_locked,
            points: m.points.clone(),
            colors: m.colors.clone(),
            text: m.text.clone(),
            mesh_resource: m.mesh_resource.clone(),
            mesh_use_embedded_materials: m.mesh_use_embedded_materials,
        }
    }
}

/// `visualization_msgs/MarkerArray` of Humble markers.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_type!(
    MarkerArray,
    "visualization_msgs",
    "MarkerArray",
    [Marker],
    "visualization_msgs/Marker[] markers"
);

impl From<&jazzy::MarkerArray> for MarkerArray {
    fn from(a: &jazzy::MarkerArray) -> Self {
        Self {
            markers: a.markers.iter().map(Marker::from).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn humble_marker_layout() {
        let j = jazzy::Marker {
            header: Header::new(0.0, "odom"),
            ns: "t".into(),
            id: 1,
            kind: jazzy::Marker::SPHERE,
            text: "ab".into(),
            mesh_use_embedded_materials: true,
            ..Default::default()
        };
        let h = Marker::from(&j);
        let b = cdr::encode(&h);
        // header: 8 + 4 + 5 = 17 -> pad 20; ns "t" 4 + 2 = 26 -> pad 28;
        // id, type, action 40; pose (7 f64, 8-aligned) 96; scale 120;
        // colour 136; lifetime 144; frame_locked 145 -> pad 148;
        // points 152; colours 156; text "ab" 4 + 3 = 163 -> pad 164;
        // mesh_resource "" 4 + 1 = 169; the bool = 170.
        assert_eq!(b.len(), 170);
        assert_eq!(&b[156..163], &[3, 0, 0, 0, b'a', b'b', 0]);
        assert_eq!(b[169], 1);
        assert_eq!(cdr::decode::<Marker>(&b), h);
        // The Jazzy layout puts texture_resource, texture and
        // uv_coordinates between colours and text.
        let jb = cdr::encode(&j);
        assert!(jb.len() > b.len() + 20);
        assert_ne!(&jb[156..163], &b[156..163]);
    }
}
