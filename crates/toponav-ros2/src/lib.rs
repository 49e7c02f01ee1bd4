//! TopoNav on ROS 2, with no ROS installation: a pure-Rust DDS stack
//! (ros2-client over RustDDS), message types written as serde structs
//! matching the ROS 2 Jazzy `.msg` layouts (Humble's with `--features
//! humble`; they live in `toponav-rosmsg`), and two programs:
//!
//! - `toponav-ros2 node`: subscribes `/scan`, `/odom`, `/goal_pose` (and
//!   optionally `/camera/image_raw`), runs the same agent `toponav run`
//!   builds, publishes `/cmd_vel`, `/toponav/graph` (MarkerArray) and
//!   `/toponav/subgoal` (PointStamped). Zero velocity on stale data and on
//!   shutdown; malformed messages are dropped with a warning.
//! - `toponav-ros2 sim`: the simulator as a ROS 2 robot (sensors, `/clock`,
//!   TF), driven by `/cmd_vel`, for closed-loop tests on one machine.
//!
//! By default all DDS traffic stays on 127.0.0.1 ([`participant`]).
#![warn(missing_docs)]

#[cfg(all(feature = "jazzy", feature = "humble"))]
compile_error!(
    "toponav-ros2: pick one ROS 2 release; for Humble build with \
     `--no-default-features --features humble`"
);
#[cfg(not(any(feature = "jazzy", feature = "humble")))]
compile_error!("toponav-ros2: enable the `jazzy` (default) or the `humble` feature");

pub mod convert;
pub mod endpoints;
pub mod error;
/// The message types (`toponav-rosmsg`, shared with the CLI's MCAP writer).
pub use toponav_rosmsg as msgs;
pub mod node;
pub mod params;
pub mod participant;
pub mod qos;
pub mod shutdown;
pub mod sim;
pub mod warn;
