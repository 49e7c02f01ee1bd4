//! [`Header`]: the stamp and sequence number of every sensor reading (as
//! ROS's `std_msgs/Header`, without the frame id).

use serde::{Deserialize, Serialize};

/// Timestamp and sequence number carried by every sensor reading.
///
/// A reading is *fresh* when its `seq` advanced; a robot at rest legitimately
/// sees identical values, so freshness is never judged by content.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time the reading was taken, seconds of simulation (or ROS) time.
    pub stamp: f64,
    /// Sequence number, incremented by one per published reading of this sensor.
    pub seq: u64,
}
