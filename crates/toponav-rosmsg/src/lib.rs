//! ROS 2 message types as serde structs whose field order matches the
//! `.msg` files of ROS 2 **Jazzy** (and, in [`humble`], Humble's layout of
//! the one message that changed), so the CDR encoding in [`cdr`] gives
//! exactly the bytes `rmw` implementations put on the wire (XCDR1, little
//! endian). No DDS: the ROS 2 node (`toponav-ros2`) sends these messages,
//! the CLI writes them into rosbag2 (MCAP) files.
//!
//! One module per message package. Each type implements [`RosType`]: its
//! package, name and `.msg` text, from which [`Schema::definition`] builds
//! the `ros2msg` schema a rosbag2 MCAP file embeds.
//!
//! [`markers`] and [`outbound`] turn TopoNav's core types into messages.
#![warn(missing_docs)]

pub mod builtin_interfaces;
pub mod cdr;
pub mod geometry_msgs;
pub mod humble;
pub mod markers;
pub mod nav_msgs;
pub mod outbound;
pub mod rosgraph_msgs;
mod schema;
pub mod sensor_msgs;
mod serde_helpers;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod visualization_msgs;

pub use schema::Schema;
pub use serde_helpers::Covariance;

/// A ROS 2 message type: its package, type name and `.msg` definition.
pub trait RosType {
    /// Package, for example `"sensor_msgs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, for example `"LaserScan"`.
    const NAME: &'static str;
    /// The `.msg` text: one `type name` per line (constants as
    /// `type NAME=value`), nested types as `package/Type`, no comments.
    const MSG: &'static str;

    /// The schemas of the message types this one's fields use directly.
    fn dependencies() -> Vec<Schema>;

    /// This type's schema (with its dependencies, recursively).
    fn schema() -> Schema {
        Schema {
            package: Self::PACKAGE,
            name: Self::NAME,
            msg: Self::MSG,
            dependencies: Self::dependencies,
        }
    }
}

/// Implements [`RosType`] for `$t` as `$pkg/$name` with the fields of
/// `$msg`, whose nested types are `[$dep, ...]`.
macro_rules! ros_type {
    ($t:ty, $pkg:literal, $name:literal, [$($dep:ty),* $(,)?], $msg:expr) => {
        impl $crate::RosType for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const MSG: &'static str = $msg;
            fn dependencies() -> Vec<$crate::Schema> {
                vec![$(<$dep as $crate::RosType>::schema()),*]
            }
        }
    };
}
pub(crate) use ros_type;
