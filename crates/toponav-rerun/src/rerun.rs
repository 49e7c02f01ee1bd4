//! The Rerun SDK this crate logs with, under the names of the `rerun`
//! umbrella crate (`rerun::Points3D`, `rerun::RecordingStream`, ...), so
//! callers read like Rerun's own examples. Built from `re_sdk` (streams,
//! sinks, `.rrd` encoding) and `re_sdk_types` (archetypes, components)
//! without the umbrella crate's data-platform client; see `Cargo.toml`.

pub use re_sdk::*;
pub use re_sdk_types::archetypes::*;
pub use re_sdk_types::components::{Color, ImageFormat};
pub use re_sdk_types::datatypes::{Angle, ChannelDatatype, ColorModel, RotationAxisAngle};
pub use re_sdk_types::{archetypes, components, datatypes};
