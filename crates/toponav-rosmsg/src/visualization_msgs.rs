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
ros_type!(
    UVCoordinate,
    "visualization_msgs",
    "UVCoordinate",
    [],
    "float32 u\nfloat32 v"
);

/// `visualization_msgs/MeshFile`: an embedded mesh.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (its extension gives the format).
    pub filename: String,
    /// File contents.
    #[serde(with = "bytes")]
    pub data: Vec<u8>,
}
ros_type!(
    MeshFile,
    "visualization_msgs",
    "MeshFile",
    [],
    "string filename\nuint8[] data"
);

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
/// `visualization_msgs/Marker`'s constants, as its `.msg` file has them
/// (shared by the Jazzy and the Humble layout), as a literal for `concat!`.
macro_rules! marker_constants {
    () => {
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
    };
}
pub(crate) use marker_constants;
ros_type!(
    Marker,
    "visualization_msgs",
    "Marker",
    [Header, Pose, Vector3, ColorRGBA, Duration, Point, CompressedImage, UVCoordinate, MeshFile],
    concat!(
        marker_constants!(),
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials"
    )
);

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
ros_type!(
    MarkerArray,
    "visualization_msgs",
    "MarkerArray",
    [Marker],
    "visualization_msgs/Marker[] markers"
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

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
