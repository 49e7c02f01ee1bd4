//! Differential-drive kinematics with velocity and acceleration limits.

use crate::config::RobotConfig;
use toponav_core::{normalize_angle, Pose2, Twist};

/// Clamps a command to the robot's velocity limits and to what the
/// acceleration limits allow from `current` within one period `dt`.
pub fn limit_command(cfg: &RobotConfig, current: Twist, cmd: Twist) -> Twist {
    let v_cmd = if cmd.v.is_finite() { cmd.v } else { 0.0 };
    let w_cmd = if cmd.w.is_finite() { cmd.w } else { 0.0 };
    let v = v_cmd.clamp(-cfg.limits.v_reverse_max, cfg.limits.v_max);
    let w = w_cmd.clamp(-cfg.limits.w_max, cfg.limits.w_max);
    let dv = cfg.limits.acc_v * cfg.limits.dt;
    let dw = cfg.limits.acc_w * cfg.limits.dt;
    Twist::new(
        v.clamp(current.v - dv, current.v + dv),
        w.clamp(current.w - dw, current.w + dw),
    )
}

/// Exact unicycle integration of a constant twist over `dt` seconds.
#[inline]
pub fn integrate(pose: Pose2, t: Twist, dt: f64) -> Pose2 {
    if t.w.abs() < 1e-9 {
        let (s, c) = pose.theta.sin_cos();
        Pose2::new(pose.x + t.v * dt * c, pose.y + t.v * dt * s, pose.theta)
    } else {
        let th1 = pose.theta + t.w * dt;
        let r = t.v / t.w;
        Pose2::new(
            pose.x + r * (th1.sin() - pose.theta.sin()),
            pose.y - r * (th1.cos() - pose.theta.cos()),
            normalize_angle(th1),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_hold() {
        let cfg = RobotConfig::default();
        let t = limit_command(&cfg, Twist::ZERO, Twist::new(5.0, -9.0));
        assert!((t.v - cfg.limits.acc_v * cfg.limits.dt).abs() < 1e-12);
        assert!((t.w + cfg.limits.acc_w * cfg.limits.dt).abs() < 1e-12);
        let mut cur = Twist::ZERO;
        for _ in 0..100 {
            cur = limit_command(&cfg, cur, Twist::new(5.0, -9.0));
        }
        assert!(
            (cur.v - cfg.limits.v_max).abs() < 1e-12 && (cur.w + cfg.limits.w_max).abs() < 1e-12
        );
        let back = limit_command(&cfg, Twist::ZERO, Twist::new(-1.0, 0.0));
        assert_eq!(back.v, 0.0, "no reversing by default");
        let nan = limit_command(&cfg, Twist::ZERO, Twist::new(f64::NAN, f64::INFINITY));
        assert_eq!(nan, Twist::ZERO);
    }

    #[test]
    fn quarter_circle_arc() {
        let p = integrate(
            Pose2::default(),
            Twist::new(1.0, 1.0),
            std::f64::consts::FRAC_PI_2,
        );
        assert!((p.x - 1.0).abs() < 1e-9 && (p.y - 1.0).abs() < 1e-9);
        assert!((p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }
}
