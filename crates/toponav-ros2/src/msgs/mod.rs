//! ROS 2 message types as serde structs whose field order matches the
//! `.msg` files of ROS 2 **Jazzy**, so RustDDS's CDR encoding gives exactly
//! the bytes `rmw` implementations put on the wire (XCDR1, little endian).
//!
//! One module per message package. ros2-client brings no message types;
//! each type here implements [`RosType`] with its package and name
//! (`sensor_msgs` + `LaserScan` becomes the DDS type
//! `sensor_msgs::msg::dds_::LaserScan_`).

pub mod builtin_interfaces;
pub mod geometry_msgs;
pub mod nav_msgs;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
mod serde_helpers;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod visualization_msgs;

pub use serde_helpers::Covariance;

use ros2_client::MessageTypeName;

/// A ROS 2 message type: its package and type name.
pub trait RosType {
    /// Package, for example `"sensor_msgs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, for example `"LaserScan"`.
    const NAME: &'static str;

    /// The name ros2-client turns into the DDS type name.
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

/// Implements [`RosType`] for `$t` as `$pkg/$name`.
macro_rules! ros_type {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl $crate::msgs::RosType for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_type;

#[cfg(test)]
pub(crate) mod cdr {
    //! CDR round trips with the encoder RustDDS uses, for the layout tests.
    use serde::{de::DeserializeOwned, Serialize};

    /// Little-endian CDR body (no encapsulation header).
    pub fn encode<T: Serialize>(v: &T) -> Vec<u8> {
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(v).expect("encodes")
    }

    /// Decodes a little-endian CDR body.
    pub fn decode<T: DeserializeOwned>(b: &[u8]) -> T {
        cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(b)
            .expect("decodes")
            .0
    }
}
