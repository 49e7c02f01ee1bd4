//! `toponav-ros2 sim`: the simulator in the loop. Each control period it
//! drives [`toponav_sim::Env`] with the newest `/cmd_vel` (zero when that
//! is older than `sim.cmd_timeout_s`) and publishes what a robot would:
//! `/scan`, `/odom`, `/clock`, `/tf` (`odom -> base_link`, and the ground
//! truth `map -> odom`), `/tf_static` (`base_link -> laser`, `base_link ->
//! camera`), optionally `/camera/image_raw`, and the episode's goal on
//! `/goal_pose` (odom frame). Stamps are simulated time (`use_sim_time`).
//!
//! Standard output: one JSON object per line, `{"event": "start", ...}`,
//! `{"event": "status", ...}` every `sim.status_period_s` and
//! `{"event": "done", "success": ...}` when the episode ends.

mod io;
pub mod world;

pub use world::SimWorld;

use crate::convert;
use crate::endpoints::{drain, publish};
use crate::msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::params::RosParams;
use crate::participant::{self, Interfaces};
use crate::shutdown::Shutdown;
use crate::warn::Warnings;
use anyhow::Result;
use io::SimIo;
use serde_json::json;
use std::io::Write;
use std::time::{Duration, Instant};
use toponav_core::Twist;
use toponav_eval::TopoNavConfig;

fn emit(v: serde_json::Value) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{v}");
    let _ = out.flush();
}

/// Runs the simulator until SIGINT/SIGTERM (or the episode's end with
/// `sim.exit_on_done`).
pub fn run(p: &RosParams, cfg: &TopoNavConfig, shutdown: &Shutdown) -> Result<()> {
    let mut warn = Warnings::new("toponav-ros2 sim", Duration::from_secs(2));
    let mut w = SimWorld::new(&p.sim, cfg)?;
    let domain = p.domain_id()?;
    let interfaces = Interfaces::from_params(p)?;
    let ctx = participant::context(domain, &interfaces)?;
    let mut node = participant::node(&ctx, "toponav_sim")?;
    let io = SimIo::new(&mut node, p)?;
    let f = &p.frames;
    let dt = cfg.sim.robot.limits.dt;
    let period = Duration::from_secs_f64(dt / p.sim.speed);
    let every = |hz: f64| ((1.0 / (hz * dt)).round() as u64).max(1);
    let camera_every = w.camera_rate_hz().map(every);
    let status_every = every(1.0 / p.sim.status_period_s);
    let cmd_timeout = Duration::from_secs_f64(p.sim.cmd_timeout_s);
    let goal_period = Duration::from_secs_f64(p.sim.goal_period_s);
    let obs0 = w.env.observation().cloned().unwrap_or_default();
    let goal = obs0.goal;
    let mount = cfg.perception.camera.mount_height_m;
    let statics = TFMessage {
        transforms: vec![
            convert::static_transform(&f.base_link, &f.laser, [0.0, 0.0, 0.0], 0.0),
            convert::static_transform(&f.base_link, &f.camera, [0.0, 0.0, mount], 0.0),
        ],
    };
    publish(&io.tf_static, statics.clone(), |e| {
        warn.warn("tf_static", || format!("publish failed: {e}"));
    });
    let pair = w.env.pair();
    emit(json!({
        "event": "start", "world": w.label, "domain_id": domain,
        "network": interfaces.describe(), "dt_s": dt, "speed": p.sim.speed,
        "start_world": pair.map(|s| [s.start.x, s.start.y, s.start.theta]),
        "goal_world": pair.map(|s| [s.goal.x, s.goal.y]),
        "goal_odom": [goal.x, goal.y],
        "shortest_path_m": pair.map(|s| s.shortest_path_m),
        "time_limit_s": w.env.stats().time_limit_s,
    }));
    let (mut cmd, mut cmd_at) = (Twist::ZERO, None::<Instant>);
    let mut step: u64 = 0;
    let mut done = false;
    let mut next = Instant::now();
    let mut next_goal = Instant::now();
    let mut next_static = Instant::now() + Duration::from_secs(1);
    while !shutdown.requested() {
        let now = Instant::now();
        let mut newest = None;
        drain(&io.cmd_vel, |r| {
            match r.map(|m| convert::twist_to_core(&m)) {
                Ok(Ok(t)) => newest = Some(t),
                Ok(Err(e)) => {
                    warn.warn("cmd_vel", || {
                        format!("{}: dropped a malformed Twist: {e}", p.topics.cmd_vel)
                    });
                }
                Err(e) => {
                    warn.warn("cmd_vel_read", || {
                        format!("{}: undecodable sample dropped: {e}", p.topics.cmd_vel)
                    });
                }
            }
        });
        if let Some(t) = newest {
            cmd = t;
            cmd_at = Some(now);
        }
        let active = match cmd_at {
            Some(t) if now.duration_since(t) <= cmd_timeout => cmd,
            _ => Twist::ZERO,
        };
        if !done && step > 0 {
            let out = w.env.step(active);
            if out.terminated || out.truncated {
                done = true;
                let s = w.env.stats();
                emit(json!({
                    "event": "done", "success": s.success, "timed_out": s.timed_out,
                    "time_s": s.time_s, "path_length_m": s.path_length_m,
                    "collisions": s.collisions, "final_goal_distance_m": s.final_goal_distance_m,
                }));
                if p.sim.exit_on_done {
                    break;
                }
            }
        }
        let t = step as f64 * dt;
        publish_state(&io, &w, p, t, &mut warn);
        if let (Some(k), Some(img_pub)) = (camera_every, &io.image) {
            if step.is_multiple_of(k) {
                if let Some(img) = w.render(t, step / k) {
                    publish(img_pub, convert::image_to_ros(&img, &f.camera), |e| {
                        warn.warn("image", || format!("publish failed: {e}"));
                    });
                }
            }
        }
        if let Some(gp) = &io.goal {
            if now >= next_goal {
                next_goal = now + goal_period;
                let m = PoseStamped {
                    header: Header::new(t, &f.odom),
                    pose: Pose {
                        position: Point::xy(goal.x, goal.y),
                        orientation: Quaternion::from_yaw(0.0),
                    },
                };
                publish(gp, m, |e| {
                    warn.warn("goal", || format!("publish failed: {e}"))
                });
            }
        }
        if now >= next_static {
            // Re-sent now and then for peers whose durability is volatile.
            next_static = now + Duration::from_secs(5);
            publish(&io.tf_static, statics.clone(), |e| {
                warn.warn("tf_static", || format!("publish failed: {e}"));
            });
        }
        if step.is_multiple_of(status_every) {
            let pose = w.env.true_pose().unwrap_or_default();
            let s = w.env.stats();
            emit(json!({
                "event": "status", "t": t, "x": pose.x, "y": pose.y, "theta": pose.theta,
                "goal_dist": s.final_goal_distance_m, "cmd": [active.v, active.w],
                "collisions": s.collisions, "done": done,
            }));
        }
        step += 1;
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else if now - next > Duration::from_secs(1) {
            next = now; // far behind (suspended): do not race to catch up
        }
    }
    Ok(())
}

/// Publishes the sensors at simulated time `t` (s): scan, odometry, TF, clock.
fn publish_state(io: &SimIo, w: &SimWorld, p: &RosParams, t: f64, warn: &mut Warnings) {
    let Some(obs) = w.env.observation() else {
        return;
    };
    let f = &p.frames;
    let dt = w.env.config().robot.limits.dt;
    let mut scan = convert::scan_to_ros(&obs.scan, &f.laser, dt);
    scan.header = Header::new(t, &f.laser);
    let mut odom = convert::odom_to_ros(&obs.odom, &f.odom, &f.base_link);
    odom.header = Header::new(t, &f.odom);
    let mut tfs = vec![convert::transform(&f.odom, &f.base_link, obs.odom.pose, t)];
    if let Some(m2o) = w.map_to_odom() {
        tfs.push(convert::transform(&f.map, &f.odom, m2o, t));
    }
    let mut err = |key: &'static str, e: String| warn.warn(key, || format!("publish failed: {e}"));
    publish(&io.clock, convert::clock(t), |e| err("clock", e));
    publish(&io.scan, scan, |e| err("scan", e));
    publish(&io.odom, odom, |e| err("odom", e));
    publish(&io.tf, TFMessage { transforms: tfs }, |e| err("tf", e));
}
