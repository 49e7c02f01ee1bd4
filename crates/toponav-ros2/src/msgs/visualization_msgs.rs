//! `visualization_msgs`: `Marker` and `MarkerArray` in their **Jazzy**
//! layout (Iron added `texture_resource`, `texture`, `uv_coordinates` and
//! `mesh_file`; a Humble peer would not decode these messages).

use super::builtin_interfaces::Duration;
use super::geometry_msgs::{Point, Pose, Vector3};
use super::ros_type;
use super::sensor_msgs::CompressedImage;
use super::serde_helpers::bytes;
use super::std_msgs::{ColorRGBA, Header};
use serde::{Deserialize, Serialize};

/// `visualization_msgs/UVCoordinate`: a texture coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u, 0..1.
    pub u: f32,
    /// v, 0..1.
    pub v: f32,
}
ros_type!(UVCoordinate, "visualization_msgs", "UVCoordinate");

/// `visualization_msgs/MeshFile`: an embedded mesh.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (its extension gives the format).
    pub filename: String,
    /// File contents.
    #[serde(with = "bytes")]
    pub data: Vec<u8>,
}
ros_type!(MeshFile, "visualization_msgs", "MeshFile");

/// `visualization_msgs/Marker` (Jazzy field order).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and the frame `pose` and `points` are in.
    pub header: Header,
    /// Namespace; with `id` names the object.
    pub ns: String,
    /// Object id within `ns`.
    pub id: i32,
    /// Shape: one of the `Marker::*` type constants.
    #[serde(rename = "type")]
    pub kind: i32,
    /// `ADD` (0), `DELETE` (2) or `DELETEALL` (3).
    pub action: i32,
    /// Pose of the object in `header.frame_id`, metres.
    pub pose: Pose,
    /// Size, metres (meaning depends on the type: line width in `x` for lines).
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
    /// Texture URI (Iron and later).
    pub texture_resource: String,
    /// Embedded texture (Iron and later).
    pub texture: CompressedImage,
    /// Per-vertex texture coordinates (Iron and later).
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of `TEXT_VIEW_FACING` markers.
    pub text: String,
    /// Mesh URI of `MESH_RESOURCE` markers.
    pub mesh_resource: String,
    /// Embedded mesh (Iron and later).
    pub mesh_file: MeshFile,
    /// Whether to use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_type!(Marker, "visualization_msgs", "Marker");

impl Marker {
    /// Arrow.
    pub const ARROW: i32 = 0;
    /// Cube.
    pub const CUBE: i32 = 1;
    /// Sphere.
    pub const SPHERE: i32 = 2;
    /// Cylinder.
    pub const CYLINDER: i32 = 3;
    /// Connected line through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Line segments between consecutive pairs of `points`.
    pub const LINE_LIST: i32 = 5;
    /// One sphere per point.
    pub const SPHERE_LIST: i32 = 7;
    /// Text facing the camera.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Add or modify.
    pub const ADD: i32 = 0;
    /// Delete the object `ns`/`id`.
    pub const DELETE: i32 = 2;
    /// Delete all objects.
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_type!(MarkerArray, "visualization_msgs", "MarkerArray");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::cdr;

    #[test]
    fn marker_round_trips_with_the_jazzy_fields() {
        let m = Marker {
            header: Header::new(2.0, "odom"),
            ns: "toponav".into(),
            id: 3,
            kind: Marker::SPHERE_LIST,
            pose: Pose::default(),
            scale: Vector3 {
                x: 0.3,
                y: 0.3,
                z: 0.3,
            },
            color: ColorRGBA::rgb(1.0, 0.0, 0.0),
            points: vec![Point::xy(1.0, 2.0)],
            text: "hi".into(),
            ..Default::default()
        };
        let a = MarkerArray {
            markers: vec![m.clone(), m],
        };
        let b = cdr::encode(&a);
        assert_eq!(cdr::decode::<MarkerArray>(&b), a);
        // The tail: mesh_file.data (empty: uint32 length 0), then the bool.
        let n = b.len();
        assert_eq!(&b[n - 5..], &[0, 0, 0, 0, 0]);
        let with_mat = Marker {
            mesh_use_embedded_materials: true,
            ..Default::default()
        };
        let b = cdr::encode(&with_mat);
        assert_eq!(b.last(), Some(&1));
    }
}
