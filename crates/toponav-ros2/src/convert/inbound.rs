//! ROS 2 -> core: validated conversions of what the node subscribes to.

use super::Malformed;
use crate::msgs::{builtin_interfaces::Time, geometry_msgs, nav_msgs, sensor_msgs};
use crate::params::FrameParams;
use std::f64::consts::PI;
use toponav_core::{Header, Image, LaserScan, Odometry, Pose2, Twist, Vec2};

/// Most beams a scan may have.
pub const MAX_SCAN_BEAMS: usize = 1 << 16;
/// Largest image side, pixels.
pub const MAX_IMAGE_SIDE: u32 = 8192;

fn stamp(t: &Time, field: &str) -> Result<f64, Malformed> {
    if t.is_valid() {
        Ok(t.as_secs_f64())
    } else {
        Err(Malformed::new(
            field,
            format!("nanosec {} is not below 1e9", t.nanosec),
        ))
    }
}

fn finite(field: &str, v: f64) -> Result<f64, Malformed> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Malformed::new(field, format!("must be finite, got {v}")))
    }
}

/// A `sensor_msgs/LaserScan` as a core scan (REP-117 values kept), with
/// sequence number `seq`. The scan must be in `frames.laser` or
/// `frames.base_link` (the laser is taken to sit at base_link's origin).
pub fn scan_to_core(
    m: &sensor_msgs::LaserScan,
    frames: &FrameParams,
    seq: u64,
) -> Result<LaserScan, Malformed> {
    let t = stamp(&m.header.stamp, "header.stamp")?;
    let fr = &m.header.frame_id;
    if fr != &frames.laser && fr != &frames.base_link {
        return Err(Malformed::new(
            "header.frame_id",
            format!(
                "`{fr}`: expected `{}` or `{}` (set frames.laser)",
                frames.laser, frames.base_link
            ),
        ));
    }
    let n = m.ranges.len();
    if n == 0 || n > MAX_SCAN_BEAMS {
        return Err(Malformed::new(
            "ranges",
            format!("expected 1..={MAX_SCAN_BEAMS} ranges, got {n}"),
        ));
    }
    if !m.intensities.is_empty() && m.intensities.len() != n {
        return Err(Malformed::new(
            "intensities",
            format!(
                "expected none or one per range ({n}), got {}",
                m.intensities.len()
            ),
        ));
    }
    let a0 = finite("angle_min", m.angle_min as f64)?;
    let a1 = finite("angle_max", m.angle_max as f64)?;
    let inc = finite("angle_increment", m.angle_increment as f64)?;
    if inc == 0.0 && n > 1 {
        return Err(Malformed::new("angle_increment", "must not be 0"));
    }
    if (n as f64 - 1.0) * inc.abs() > 2.0 * PI + 1e-3 {
        return Err(Malformed::new(
            "angle_increment",
            format!("{n} beams of {inc} rad span more than a full turn"),
        ));
    }
    // Drivers differ by one beam in how angle_max is counted.
    let expected = a0 + (n as f64 - 1.0) * inc;
    if (expected - a1).abs() > 1.5 * inc.abs() + 1e-3 {
        return Err(Malformed::new(
            "ranges",
            format!(
                "{n} ranges from angle_min {a0:.4} by {inc:.5} rad end at {expected:.4}, \
                 but angle_max is {a1:.4}"
            ),
        ));
    }
    let (r0, r1) = (m.range_min, m.range_max);
    if !(r0.is_finite() && r1.is_finite() && r0 >= 0.0 && r1 > r0) {
        return Err(Malformed::new(
            "range_min/range_max",
            format!("need 0 <= range_min < range_max, finite; got {r0}, {r1}"),
        ));
    }
    Ok(LaserScan {
        header: Header { stamp: t, seq },
        angle_min: a0,
        angle_increment: inc,
        range_min: r0,
        range_max: r1,
        ranges: m.ranges.clone(),
    })
}

/// A `nav_msgs/Odometry` as core odometry (planar: x, y, yaw; forward and
/// angular velocity). The pose must be in `frames.odom` and the twist in
/// `frames.base_link` (an empty `child_frame_id` is taken as base_link).
pub fn odom_to_core(
    m: &nav_msgs::Odometry,
    frames: &FrameParams,
    seq: u64,
) -> Result<Odometry, Malformed> {
    let t = stamp(&m.header.stamp, "header.stamp")?;
    if m.header.frame_id != frames.odom {
        return Err(Malformed::new(
            "header.frame_id",
            format!(
                "`{}`: expected `{}` (set frames.odom)",
                m.header.frame_id, frames.odom
            ),
        ));
    }
    if !m.child_frame_id.is_empty() && m.child_frame_id != frames.base_link {
        return Err(Malformed::new(
            "child_frame_id",
            format!(
                "`{}`: expected `{}` (set frames.base_link)",
                m.child_frame_id, frames.base_link
            ),
        ));
    }
    let p = &m.pose.pose;
    if !p.position.is_finite() {
        return Err(Malformed::new(
            "pose.pose.position",
            format!("must be finite, got {:?}", p.position),
        ));
    }
    let yaw = p.orientation.yaw().ok_or_else(|| {
        Malformed::new(
            "pose.pose.orientation",
            format!("not a rotation: {:?}", p.orientation),
        )
    })?;
    let v = finite("twist.twist.linear.x", m.twist.twist.linear.x)?;
    let w = finite("twist.twist.angular.z", m.twist.twist.angular.z)?;
    Ok(Odometry {
        header: Header { stamp: t, seq },
        pose: Pose2::new(p.position.x, p.position.y, yaw),
        twist: Twist::new(v, w),
    })
}

/// How a goal's frame was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalFrame {
    /// It was in the odom frame.
    Odom,
    /// It was in the map frame and is taken as an odom-frame goal.
    MapAsOdom,
}

/// A `geometry_msgs/PoseStamped` goal as an odom-frame position (metres).
/// Goals in `frames.map` are accepted as odom-frame goals when
/// `map_as_odom` (the caller warns); any other frame is refused.
pub fn goal_to_core(
    m: &geometry_msgs::PoseStamped,
    frames: &FrameParams,
    map_as_odom: bool,
) -> Result<(Vec2, GoalFrame), Malformed> {
    stamp(&m.header.stamp, "header.stamp")?;
    let fr = &m.header.frame_id;
    let how = if fr == &frames.odom {
        GoalFrame::Odom
    } else if fr == &frames.map && map_as_odom {
        GoalFrame::MapAsOdom
    } else {
        return Err(Malformed::new(
            "header.frame_id",
            format!(
                "`{fr}`: goals must be in `{}`{} (no localisation: other frames cannot be \
                 transformed)",
                frames.odom,
                if map_as_odom {
                    format!(" or `{}`", frames.map)
                } else {
                    String::new()
                }
            ),
        ));
    };
    let p = &m.pose.position;
    let x = finite("pose.position.x", p.x)?;
    let y = finite("pose.position.y", p.y)?;
    if x.abs() > 1e6 || y.abs() > 1e6 {
        return Err(Malformed::new(
            "pose.position",
            format!("({x}, {y}) is more than 1000 km away"),
        ));
    }
    Ok((Vec2::new(x, y), how))
}

/// A `geometry_msgs/Twist` as a core twist (forward and angular velocity).
pub fn twist_to_core(m: &geometry_msgs::Twist) -> Result<Twist, Malformed> {
    Ok(Twist::new(
        finite("linear.x", m.linear.x)?,
        finite("angular.z", m.angular.z)?,
    ))
}

/// A `sensor_msgs/Image` as a core RGB8 image with sequence number `seq`.
/// Accepted encodings: `rgb8`, `bgr8`, `rgba8`, `bgra8`, `mono8`.
pub fn image_to_core(m: &sensor_msgs::Image, seq: u64) -> Result<Image, Malformed> {
    let t = stamp(&m.header.stamp, "header.stamp")?;
    let (w, h) = (m.width, m.height);
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(Malformed::new(
            "width/height",
            format!("expected 1..={MAX_IMAGE_SIDE} pixels per side, got {w}x{h}"),
        ));
    }
    // (channels, red index, green index, blue index)
    let (ch, ri, gi, bi) = match m.encoding.as_str() {
        "rgb8" => (3, 0, 1, 2),
        "bgr8" => (3, 2, 1, 0),
        "rgba8" => (4, 0, 1, 2),
        "bgra8" => (4, 2, 1, 0),
        "mono8" => (1, 0, 0, 0),
        e => {
            return Err(Malformed::new(
                "encoding",
                format!("`{e}`: expected rgb8, bgr8, rgba8, bgra8 or mono8"),
            ))
        }
    };
    let (w, h, step) = (w as usize, h as usize, m.step as usize);
    if step < w * ch {
        return Err(Malformed::new(
            "step",
            format!("{step} bytes is less than width * {ch} = {}", w * ch),
        ));
    }
    if m.data.len() != step * h {
        return Err(Malformed::new(
            "data",
            format!(
                "expected step * height = {} bytes, got {}",
                step * h,
                m.data.len()
            ),
        ));
    }
    let mut data = Vec::with_capacity(w * h * 3);
    for row in m.data.chunks_exact(step) {
        for px in row[..w * ch].chunks_exact(ch) {
            data.extend_from_slice(&[px[ri], px[gi], px[bi]]);
        }
    }
    Ok(Image {
        header: Header { stamp: t, seq },
        width: w as u32,
        height: h as u32,
        data,
    })
}

#[cfg(test)]
#[path = "inbound_tests.rs"]
mod tests;
