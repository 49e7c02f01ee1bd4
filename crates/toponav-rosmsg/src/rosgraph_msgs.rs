//! `rosgraph_msgs`: `Clock` (the `/clock` topic for `use_sim_time`).

use super::builtin_interfaces::Time;
use super::ros_type;
use serde::{Deserialize, Serialize};

/// `rosgraph_msgs/Clock`: the current simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Simulation time (seconds since the simulation started).
    pub clock: Time,
}
ros_type!(
    Clock,
    "rosgraph_msgs",
    "Clock",
    [Time],
    "builtin_interfaces/Time clock"
);
