//! Quality-of-service profiles, chosen so that our endpoints match the usual
//! ROS 2 peers (`rclcpp` defaults, the sensor-data profile, RViz).

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;

/// Subscriptions to sensors (`/scan`, `/odom`, images, `/cmd_vel` in the
/// sim): best effort, so both reliable and best-effort publishers match;
/// keep the last 5.
pub fn sensor_in() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 5 })
}

/// Sensor and command publishers: reliable (matches reliable and
/// best-effort subscribers), volatile, keep the last `depth`.
pub fn reliable_out(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Goal subscription: reliable (RViz's goal tool and `ros2 topic pub`
/// publish reliably, once), keep the last 5.
pub fn goal_in() -> QosProfile {
    reliable_out(5)
}

/// Latched publishers (`/tf_static`, the graph): reliable, transient local
/// (late subscribers get the last sample), keep the last one.
pub fn latched_out() -> QosProfile {
    reliable_out(1).durability(Durability::TransientLocal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_are_what_the_docs_say() {
        assert!(matches!(sensor_in().reliability, Reliability::BestEffort));
        assert!(matches!(
            reliable_out(10).reliability,
            Reliability::Reliable { .. }
        ));
        assert_eq!(latched_out().durability, Durability::TransientLocal);
        assert_eq!(reliable_out(3).history, History::KeepLast { depth: 3 });
    }
}
