//! Typed publishers and subscriptions from parameter-given topic names,
//! and draining a subscription without ever failing on a bad sample.

use crate::error::bad;
use crate::msgs::RosType;
use anyhow::Result;
use ros2_client::MessageTypeName;
use ros2_client::{Name, Node, Publisher, QosProfile, Subscription};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Most samples taken from one subscription per loop iteration.
pub const MAX_TAKE: usize = 64;

fn topic_name(field: &str, name: &str) -> Result<Name> {
    Name::parse(name).map_err(|e| {
        bad(format!(
            "{field}: `{name}` is not a valid ROS 2 topic name ({e:?})"
        ))
    })
}

/// A publisher of `T` on topic `name` (`field` names the parameter).
pub fn publisher<T: RosType + Serialize>(
    node: &mut Node,
    field: &str,
    name: &str,
    qos: QosProfile,
) -> Result<Publisher<T>> {
    let t = node
        .create_topic(&topic_name(field, name)?, type_name::<T>(), &qos)
        .map_err(|e| anyhow::anyhow!("{field}: creating topic `{name}`: {e:?}"))?;
    node.create_publisher(&t, Some(qos))
        .map_err(|e| anyhow::anyhow!("{field}: creating a publisher on `{name}`: {e:?}"))
}

/// A subscription to `T` on topic `name` (`field` names the parameter).
pub fn subscription<T: RosType + DeserializeOwned + 'static>(
    node: &mut Node,
    field: &str,
    name: &str,
    qos: QosProfile,
) -> Result<Subscription<T>> {
    let t = node
        .create_topic(&topic_name(field, name)?, type_name::<T>(), &qos)
        .map_err(|e| anyhow::anyhow!("{field}: creating topic `{name}`: {e:?}"))?;
    node.create_subscription(&t, Some(qos))
        .map_err(|e| anyhow::anyhow!("{field}: subscribing to `{name}`: {e:?}"))
}

/// Takes every waiting sample (at most [`MAX_TAKE`]) and hands each to
/// `f`: `Ok` when decoded, `Err` with the reason when it could not be read
/// (a peer with another layout, a truncated sample). Never fails.
pub fn drain<T: DeserializeOwned + 'static>(
    sub: &Subscription<T>,
    mut f: impl FnMut(Result<T, String>),
) {
    for _ in 0..MAX_TAKE {
        match sub.take() {
            Ok(Some((m, _info))) => f(Ok(m)),
            Ok(None) => break,
            Err(e) => f(Err(format!("{e:?}"))),
        }
    }
}

/// Publishes, reporting a failure through `on_err` instead of failing.
pub fn publish<T: Serialize, R>(p: &Publisher<T>, m: T, on_err: impl FnOnce(String) -> R) {
    if let Err(e) = p.publish(m) {
        on_err(e.to_string());
    }
}

/// The name ros2-client turns into the DDS type name (`sensor_msgs` +
/// `LaserScan` becomes `sensor_msgs::msg::dds_::LaserScan_`).
pub fn type_name<T: RosType>() -> MessageTypeName {
    MessageTypeName::new(T::PACKAGE, T::NAME)
}
