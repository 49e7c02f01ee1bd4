//! The progress watchdog: a robot whose remaining route length does not
//! shrink for a while, or that stays in one small area for as long, is
//! stuck.

use toponav_core::Vec2;

/// Tracks progress along the current route.
///
/// Progress means the remaining length shrank by `progress_m` below the
/// best seen on the route, or a waypoint of the route was reached
/// ([`Watchdog::reached`]: the best and the clock restart); a new route
/// resets the best but not the clock (re-planning alone is no progress),
/// except the first route after none.
/// Since re-plans move the best, a second test does not depend on the
/// route: the robot is also stuck when it stays within `box_m` of one point
/// for the timeout (circling a waypoint, pushing against an obstacle).
#[derive(Debug, Clone, PartialEq)]
pub struct Watchdog {
    progress_m: f64,
    timeout_s: f64,
    box_m: f64,
    best_m: f64,
    since_s: f64,
    anchor: Option<Vec2>,
    anchor_s: f64,
}

impl Watchdog {
    /// A watchdog for `progress_m` metres of progress per `timeout_s`
    /// seconds, or leaving a `box_m`-metre radius in that time.
    pub fn new(progress_m: f64, timeout_s: f64, box_m: f64) -> Self {
        Self {
            progress_m,
            timeout_s,
            box_m,
            best_m: f64::INFINITY,
            since_s: 0.0,
            anchor: None,
            anchor_s: 0.0,
        }
    }

    /// A new route with `remaining_m` metres to go at time `now` (seconds);
    /// `fresh`: the robot had no route before (the clock restarts).
    pub fn new_route(&mut self, remaining_m: f64, now: f64, fresh: bool) {
        self.best_m = remaining_m;
        if fresh {
            self.since_s = now;
        }
    }

    /// A waypoint of the route was reached at time `now` (seconds) with
    /// `remaining_m` metres still to go: that is progress, so the best
    /// becomes `remaining_m` and the progress clock restarts (the box test
    /// runs on: waypoints reached while circling in one spot do not hide
    /// it).
    pub fn reached(&mut self, remaining_m: f64, now: f64) {
        self.best_m = remaining_m;
        self.since_s = now;
    }

    /// Restarts the clocks (after handling a stall).
    pub fn restart(&mut self, now: f64) {
        self.since_s = now;
        self.anchor_s = now;
    }

    /// Feeds the remaining length (metres) and the robot's position `p` at
    /// time `now` (seconds); returns whether there was no progress for the
    /// timeout.
    pub fn stalled(&mut self, remaining_m: f64, p: Vec2, now: f64) -> bool {
        if self.anchor.is_none_or(|a| a.dist(p) > self.box_m) {
            self.anchor = Some(p);
            self.anchor_s = now;
        }
        let boxed = now - self.anchor_s > self.timeout_s;
        if remaining_m < self.best_m - self.progress_m {
            self.best_m = remaining_m;
            self.since_s = now;
            boxed
        } else {
            boxed || now - self.since_s > self.timeout_s
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stalls_without_progress_and_replanning_is_not_progress() {
        let mut w = Watchdog::new(0.5, 8.0, 1.5);
        // Driving along x: never boxed in.
        let at = |t: f64| Vec2::new(t, 0.0);
        w.new_route(10.0, 0.0, true);
        assert!(
            !w.stalled(9.8, at(0.0), 5.0),
            "0.2 m is not progress, 5 s is not long"
        );
        assert!(!w.stalled(9.4, at(2.0), 7.0), "0.6 m is progress");
        assert!(!w.stalled(9.3, at(4.0), 14.0));
        assert!(w.stalled(9.3, at(6.0), 15.5));
        w.restart(15.5);
        assert!(!w.stalled(9.3, at(8.0), 16.0));
        // A longer route: progress is measured on it, the clock runs on.
        w.new_route(12.0, 20.0, false);
        assert!(w.stalled(11.8, at(10.0), 24.0));
        assert!(!w.stalled(11.0, at(12.0), 24.1));
        // The first route after none restarts the clock.
        w.new_route(5.0, 100.0, true);
        assert!(!w.stalled(5.0, at(14.0), 105.0));
    }

    #[test]
    fn circling_in_one_place_is_stuck_whatever_the_route_says() {
        let mut w = Watchdog::new(0.5, 8.0, 1.5);
        w.new_route(20.0, 0.0, true);
        let mut stalled_at = None;
        for i in 0..200 {
            let t = i as f64 * 0.1;
            let p = Vec2::from_angle(2.0 * t) * 0.5;
            // Each re-plan makes the remaining length look like progress.
            if i % 5 == 0 {
                w.new_route(21.0, t, false);
            }
            if w.stalled(20.0, p, t) {
                stalled_at = Some(t);
                break;
            }
        }
        let t = stalled_at.expect("stuck");
        assert!((8.0..8.5).contains(&t), "{t}");
    }

    #[test]
    fn reaching_a_waypoint_is_progress() {
        let mut w = Watchdog::new(0.5, 8.0, 1.5);
        let at = |t: f64| Vec2::new(t, 0.0);
        w.new_route(10.0, 0.0, true);
        assert!(!w.stalled(9.9, at(1.0), 7.0));
        // Reached at 7.5 s with a longer way to go from there (a waypoint
        // passed to the side): the clock restarts, the best is reset.
        w.reached(10.2, 7.5);
        assert!(!w.stalled(10.2, at(3.0), 15.0), "8 s after the start");
        assert!(!w.stalled(9.6, at(5.0), 15.4), "0.6 m below the new best");
        assert!(w.stalled(9.6, at(7.0), 23.5), "8.1 s without progress");
    }
}
