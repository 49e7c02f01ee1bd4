//! `builtin_interfaces`: `Time` and `Duration`.

use super::ros_type;
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`: a point in time (ROS time: wall clock, or the
/// simulator's `/clock`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds (since the epoch, or since the simulation started).
    pub sec: i32,
    /// Nanoseconds past `sec`, in `0..1_000_000_000`.
    pub nanosec: u32,
}
ros_type!(
    Time,
    "builtin_interfaces",
    "Time",
    [],
    "int32 sec\nuint32 nanosec"
);

impl Time {
    /// A time from seconds (saturating at the `i32` range; `NaN` gives zero).
    pub fn from_secs_f64(s: f64) -> Self {
        if !s.is_finite() {
            return Self::default();
        }
        let s = s.clamp(i32::MIN as f64, i32::MAX as f64);
        let sec = s.floor();
        let nanosec = (((s - sec) * 1e9).round() as u32).min(999_999_999);
        Self {
            sec: sec as i32,
            nanosec,
        }
    }

    /// Seconds as `f64`.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// Whether `nanosec` is in range (a well-formed stamp).
    pub fn is_valid(&self) -> bool {
        self.nanosec < 1_000_000_000
    }
}

/// `builtin_interfaces/Duration`: a span of time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`, in `0..1_000_000_000`.
    pub nanosec: u32,
}
ros_type!(
    Duration,
    "builtin_interfaces",
    "Duration",
    [],
    "int32 sec\nuint32 nanosec"
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;

    #[test]
    fn time_converts_and_encodes_as_int32_uint32() {
        let t = Time::from_secs_f64(12.25);
        assert_eq!((t.sec, t.nanosec), (12, 250_000_000));
        assert!((t.as_secs_f64() - 12.25).abs() < 1e-12);
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::default());
        assert_eq!(cdr::encode(&t), [12, 0, 0, 0, 0x80, 0xB2, 0xE6, 0x0E]);
        assert!(!Time {
            sec: 0,
            nanosec: 1_000_000_000
        }
        .is_valid());
    }
}
