//! `geometry_msgs`: points, vectors, quaternions, poses, twists, transforms.

use super::ros_type;
use super::serde_helpers::Covariance;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// `geometry_msgs/Vector3`: a free vector (units depend on use: m/s for a
/// linear velocity, rad/s for an angular one, m for a translation).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x component (forward in base_link).
    pub x: f64,
    /// y component (left in base_link).
    pub y: f64,
    /// z component (up).
    pub z: f64,
}
ros_type!(
    Vector3,
    "geometry_msgs",
    "Vector3",
    [],
    "float64 x\nfloat64 y\nfloat64 z"
);

impl Vector3 {
    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

/// `geometry_msgs/Point`: a position, metres, in the frame of the enclosing
/// message.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
}
ros_type!(
    Point,
    "geometry_msgs",
    "Point",
    [],
    "float64 x\nfloat64 y\nfloat64 z"
);

impl Point {
    /// A point on the ground plane (z = 0), metres.
    pub const fn xy(x: f64, y: f64) -> Self {
        Self { x, y, z: 0.0 }
    }

    /// Whether every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

/// `geometry_msgs/Quaternion`: an orientation (x, y, z, w; unit length).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x (imaginary i).
    pub x: f64,
    /// y (imaginary j).
    pub y: f64,
    /// z (imaginary k).
    pub z: f64,
    /// w (real part).
    pub w: f64,
}
ros_type!(
    Quaternion,
    "geometry_msgs",
    "Quaternion",
    [],
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w"
);

impl Default for Quaternion {
    /// The identity rotation (the `.msg` default is `w = 1`).
    fn default() -> Self {
        Self::from_yaw(0.0)
    }
}

impl Quaternion {
    /// A rotation by `yaw` radians about +z (counter-clockwise seen from above).
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// Yaw about +z, radians in `(-pi, pi]` (roll and pitch ignored), or
    /// `None` when a component is not finite or the quaternion is (near) zero.
    pub fn yaw(&self) -> Option<f64> {
        let n2 = self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w;
        if !n2.is_finite() || n2 < 1e-12 {
            return None;
        }
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = self.w * self.w + self.x * self.x - self.y * self.y - self.z * self.z;
        Some(siny.atan2(cosy))
    }
}

/// `geometry_msgs/Pose`: position (metres) and orientation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
ros_type!(
    Pose,
    "geometry_msgs",
    "Pose",
    [Point, Quaternion],
    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation"
);

/// `geometry_msgs/PoseStamped`: a pose in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame of the pose.
    pub header: Header,
    /// The pose, metres, in `header.frame_id`.
    pub pose: Pose,
}
ros_type!(
    PoseStamped,
    "geometry_msgs",
    "PoseStamped",
    [Header, Pose],
    "std_msgs/Header header\ngeometry_msgs/Pose pose"
);

/// `geometry_msgs/PointStamped`: a point in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointStamped {
    /// Stamp and frame of the point.
    pub header: Header,
    /// The point, metres, in `header.frame_id`.
    pub point: Point,
}
ros_type!(
    PointStamped,
    "geometry_msgs",
    "PointStamped",
    [Header, Point],
    "std_msgs/Header header\ngeometry_msgs/Point point"
);

/// `geometry_msgs/Twist`: a velocity in the robot frame (base_link).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s (`x` forward).
    pub linear: Vector3,
    /// Angular velocity, rad/s (`z` counter-clockwise).
    pub angular: Vector3,
}
ros_type!(
    Twist,
    "geometry_msgs",
    "Twist",
    [Vector3],
    "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular"
);

/// `geometry_msgs/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose, metres.
    pub pose: Pose,
    /// Row-major 6x6 covariance over (x, y, z, roll, pitch, yaw).
    pub covariance: Covariance,
}
ros_type!(
    PoseWithCovariance,
    "geometry_msgs",
    "PoseWithCovariance",
    [Pose],
    "geometry_msgs/Pose pose\nfloat64[36] covariance"
);

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The velocity, m/s and rad/s.
    pub twist: Twist,
    /// Row-major 6x6 covariance over (vx, vy, vz, wx, wy, wz).
    pub covariance: Covariance,
}
ros_type!(
    TwistWithCovariance,
    "geometry_msgs",
    "TwistWithCovariance",
    [Twist],
    "geometry_msgs/Twist twist\nfloat64[36] covariance"
);

/// `geometry_msgs/Transform`: child frame pose in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Translation, metres, parent frame.
    pub translation: Vector3,
    /// Rotation from child to parent.
    pub rotation: Quaternion,
}
ros_type!(
    Transform,
    "geometry_msgs",
    "Transform",
    [Vector3, Quaternion],
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"
);

/// `geometry_msgs/TransformStamped`: `header.frame_id -> child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Child frame.
    pub child_frame_id: String,
    /// The child frame's pose in the parent frame.
    pub transform: Transform,
}
ros_type!(
    TransformStamped,
    "geometry_msgs",
    "TransformStamped",
    [Header, Transform],
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform"
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn yaw_round_trips_and_rejects_bad_quaternions() {
        for yaw in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let q = Quaternion::from_yaw(yaw);
            assert!((q.yaw().expect("finite") - yaw).abs() < 1e-12);
        }
        // Non-unit quaternions give the same yaw.
        let q = Quaternion::from_yaw(1.0);
        let q2 = Quaternion {
            x: q.x * 3.0,
            y: q.y * 3.0,
            z: q.z * 3.0,
            w: q.w * 3.0,
        };
        assert!((q2.yaw().expect("finite") - 1.0).abs() < 1e-12);
        let zero = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(zero.yaw(), None);
        assert_eq!(
            Quaternion {
                w: f64::NAN,
                ..zero
            }
            .yaw(),
            None
        );
    }

    #[test]
    fn twist_is_six_doubles() {
        let t = Twist {
            linear: Vector3 {
                x: 1.0,
                ..Default::default()
            },
            angular: Vector3 {
                z: -0.5,
                ..Default::default()
            },
        };
        let b = cdr::encode(&t);
        assert_eq!(b.len(), 48);
        assert_eq!(&b[0..8], &1.0f64.to_le_bytes());
        assert_eq!(&b[40..48], &(-0.5f64).to_le_bytes());
        assert_eq!(cdr::decode::<Twist>(&b), t);
    }

    #[test]
    fn pose_stamped_aligns_doubles_after_the_frame_string() {
        let p = PoseStamped {
            header: Header::new(0.0, "odom"),
            pose: Pose {
                position: Point::xy(1.0, 2.0),
                orientation: Quaternion::from_yaw(0.0),
            },
        };
        let b = cdr::encode(&p);
        // Header = 8 + 4 + 5 = 17 bytes, padded to 24 for the first double.
        assert_eq!(b.len(), 24 + 7 * 8);
        assert_eq!(&b[24..32], &1.0f64.to_le_bytes());
        assert_eq!(cdr::decode::<PoseStamped>(&b), p);
    }
}
