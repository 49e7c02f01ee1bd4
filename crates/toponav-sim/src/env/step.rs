//! [`Env::step`], stage by stage: limit the command, move until contact,
//! record the motion and the contact, check termination, sense.

use super::{Env, StepOutcome};
use crate::robot::{integrate, limit_command};
use toponav_core::{Pose2, Twist};

impl Env {
    /// Applies a velocity command for one control period.
    ///
    /// # Panics
    /// Never for any command; calling `step` before `reset` or after the
    /// episode ended returns a terminated outcome without moving.
    pub fn step(&mut self, cmd: Twist) -> StepOutcome {
        let Some((pose0, twist0)) = self
            .ep
            .as_ref()
            .filter(|e| !e.done)
            .map(|e| (e.pose, e.twist))
        else {
            return StepOutcome {
                terminated: true,
                ..Default::default()
            };
        };
        let t = self.limit(pose0, twist0, cmd);
        let (pose1, collided) = self.move_until_contact(pose0, t);
        self.record_motion(pose0, pose1, t, collided);
        self.record_contact(pose0, pose1, t, collided);
        let out = self.check_termination(pose1, collided);
        self.sense(false);
        out
    }

    /// The command within the robot's velocity and acceleration limits,
    /// slowed down uphill.
    fn limit(&self, pose0: Pose2, twist0: Twist, cmd: Twist) -> Twist {
        let r = &self.cfg.robot;
        let mut t = limit_command(r, twist0, cmd);
        if let Some(terrain) = &self.world.terrain {
            let uphill = terrain
                .gradient(pose0.position())
                .dot(toponav_core::Vec2::from_angle(pose0.theta))
                * t.v.signum();
            let f = (1.0 - r.slope_slowdown * uphill.max(0.0) / r.max_slope).clamp(0.2, 1.0);
            t.v *= f;
        }
        t
    }

    /// The arc of `t` over one period from `pose0`, cut at the contact
    /// point (bisected along the arc) if the disk would touch an obstacle
    /// or steep terrain; whether it did.
    fn move_until_contact(&self, pose0: Pose2, t: Twist) -> (Pose2, bool) {
        let dt = self.cfg.robot.limits.dt;
        let pose1 = integrate(pose0, t, dt);
        if !self.blocked(pose1) {
            return (pose1, false);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..12 {
            let mid = 0.5 * (lo + hi);
            if self.blocked(integrate(pose0, t, dt * mid)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let contact = integrate(pose0, t, dt * lo);
        (
            if self.blocked(contact) {
                pose0
            } else {
                contact
            },
            true,
        )
    }

    /// The driven motion: path length, pose, velocity, and odometry
    /// integrating the twist actually driven (with its noise and faults).
    fn record_motion(&mut self, pose0: Pose2, pose1: Pose2, t: Twist, collided: bool) {
        let dt = self.cfg.robot.limits.dt;
        let Some(ep) = self.ep.as_mut() else {
            return;
        };
        let actual = if collided {
            let moved = pose1.position().dist(pose0.position());
            Twist::new(moved / dt * t.v.signum(), 0.0)
        } else {
            t
        };
        ep.stats.path_length_m += pose1.position().dist(pose0.position());
        ep.pose = pose1;
        ep.twist = if collided { Twist::ZERO } else { t };
        let odom_in = ep.faults.odometry_input(actual);
        ep.odom.update(odom_in, dt, pose1, &mut ep.rng);
    }

    /// Contact bookkeeping. One collision event per incident: a contact
    /// that begins within 1 s and 0.2 m of the previous contact's end (the
    /// robot pushing or creeping against the same obstacle) continues that
    /// incident; `contact_steps` still counts every step in contact.
    fn record_contact(&mut self, pose0: Pose2, pose1: Pose2, t: Twist, collided: bool) {
        let dt = self.cfg.robot.limits.dt;
        let world = &self.world;
        let Some(ep) = self.ep.as_mut() else {
            return;
        };
        if collided {
            ep.stats.contact_steps += 1;
            let same_incident = ep.last_contact.is_some_and(|(t_end, p_end)| {
                ep.stats.time_s - t_end <= 1.0 + 1e-9 && p_end.dist(pose1.position()) <= 0.2
            });
            if !ep.in_contact && !same_incident {
                ep.stats.collisions += 1;
                let steep = world.is_steep(pose1.position())
                    || world.is_steep(integrate(pose0, t, dt).position());
                ep.collision_points.push((pose1, steep));
            }
            ep.last_contact = Some((ep.stats.time_s + dt, pose1.position()));
        }
        ep.in_contact = collided;
    }

    /// The clock and the trajectory advance; the episode ends at the goal,
    /// at a collision when `end_on_collision`, or at the time limit.
    fn check_termination(&mut self, pose1: Pose2, collided: bool) -> StepOutcome {
        let dt = self.cfg.robot.limits.dt;
        let end_on_collision = self.cfg.robot.end_on_collision;
        let goal_radius = self.cfg.episode.goal_radius;
        let Some(ep) = self.ep.as_mut() else {
            return StepOutcome::default();
        };
        ep.stats.steps += 1;
        ep.stats.time_s = ep.stats.steps as f64 * dt;
        ep.trajectory.push(pose1);
        let dist = pose1.position().dist(ep.pair.goal);
        ep.stats.final_goal_distance_m = dist;
        let reached = dist <= goal_radius;
        let mut out = StepOutcome {
            collided,
            reached_goal: reached,
            ..Default::default()
        };
        if reached {
            ep.stats.success = true;
            out.reward = 1.0;
            out.terminated = true;
        } else if collided && end_on_collision {
            out.terminated = true;
        } else if ep.stats.time_s >= ep.stats.time_limit_s - 1e-9 {
            ep.stats.timed_out = true;
            out.truncated = true;
        }
        ep.done = out.terminated || out.truncated;
        out
    }
}
