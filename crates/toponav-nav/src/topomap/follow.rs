//! Following a route: its waypoints densified into a path for the
//! `frontier` baseline's [`PathFollower`], and the portals passed so far.

use super::route::Route;
use crate::frontier::PathFollower;
use toponav_core::Vec2;

/// Most passed portals remembered.
const MAX_PASSED: usize = 10_000;
/// Most path points per route segment (guards absurd coordinates).
const MAX_SEGMENT_POINTS: f64 = 1.0e6;

/// The dense path of the current route and the robot's progress along it.
#[derive(Debug, Clone, Default)]
pub struct RouteFollower {
    path: PathFollower,
    /// Path index and point of each portal not yet passed, in route order.
    ahead: Vec<(usize, Vec2)>,
    passed: Vec<Vec2>,
}

impl RouteFollower {
    /// A follower without a route.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the route and the portals passed (new episode).
    pub fn reset(&mut self) {
        self.clear();
        self.passed.clear();
    }

    /// Drops the route (the portals passed are kept).
    pub fn clear(&mut self) {
        self.path.clear();
        self.ahead.clear();
    }

    /// Follows `route` from the robot at `p`: the path runs from `p` through
    /// the waypoints, with points every `step_m` metres, to `goal` (the
    /// route may end at a cell snapped next to it).
    pub fn set(&mut self, route: &Route, p: Vec2, goal: Vec2, step_m: f64) {
        self.clear();
        let mut pts = vec![p];
        let n = route.waypoints.len();
        for (i, &w) in route.waypoints.iter().enumerate() {
            let a = *pts.last().unwrap_or(&p);
            let k = (a.dist(w) / step_m).ceil().min(MAX_SEGMENT_POINTS) as usize;
            pts.extend((1..k).map(|j| a + (w - a) * (j as f64 / k as f64)));
            if w.dist(a) > 1e-9 {
                pts.push(w);
            }
            if i > 0 && i + 1 < n {
                self.ahead.push((pts.len() - 1, w));
            }
        }
        if goal.dist(*pts.last().unwrap_or(&p)) > 1e-9 {
            pts.push(goal);
        }
        self.path.set(pts);
        self.update(p);
    }

    /// Moves the robot's place along the path to `p` and records the
    /// portals it passed.
    pub fn update(&mut self, p: Vec2) {
        self.path.update(p);
        let i = self.path.index();
        let n = self.ahead.iter().take_while(|&&(j, _)| j <= i).count();
        for (_, w) in self.ahead.drain(..n) {
            if self.passed.len() < MAX_PASSED {
                self.passed.push(w);
            }
        }
    }

    /// The dense path.
    pub fn path(&self) -> &PathFollower {
        &self.path
    }

    /// Whether there is no route.
    pub fn is_empty(&self) -> bool {
        self.path.is_empty()
    }

    /// Distance from `p` to the robot's current path point, metres (`None`
    /// without a route).
    pub fn deviation(&self, p: Vec2) -> Option<f64> {
        self.path.points().get(self.path.index()).map(|q| q.dist(p))
    }

    /// The next portal point of the route not yet passed.
    pub fn next_portal(&self) -> Option<Vec2> {
        self.ahead.first().map(|&(_, w)| w)
    }

    /// The portal points passed so far, in order (odom frame, metres).
    pub fn passed(&self) -> &[Vec2] {
        &self.passed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn densifies_the_route_and_records_the_portals_passed() {
        let route = Route {
            waypoints: vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(2.0, 1.0),
            ],
            ..Route::default()
        };
        let mut f = RouteFollower::new();
        f.set(&route, Vec2::new(0.0, 0.0), Vec2::new(2.0, 1.2), 0.25);
        // 4 + 4 + 4 segments of 0.25 m, plus the start and the goal.
        assert_eq!(f.path().points().len(), 14);
        assert_eq!(f.path().points().last(), Some(&Vec2::new(2.0, 1.2)));
        assert!((f.path().remaining(Vec2::new(0.0, 0.0)) - 3.2).abs() < 1e-9);
        assert_eq!(f.next_portal(), Some(Vec2::new(1.0, 0.0)));
        f.update(Vec2::new(1.05, 0.25));
        assert_eq!(f.passed(), &[Vec2::new(1.0, 0.0)]);
        assert_eq!(f.next_portal(), Some(Vec2::new(1.0, 1.0)));
        assert!((f.deviation(Vec2::new(1.05, 0.25)).unwrap() - 0.05).abs() < 1e-9);
        f.update(Vec2::new(1.9, 1.0));
        assert_eq!(f.passed().len(), 2);
        assert_eq!(f.next_portal(), None);
        f.clear();
        assert!(f.is_empty() && f.deviation(Vec2::default()).is_none());
        assert_eq!(f.passed().len(), 2, "kept until reset");
        f.reset();
        assert!(f.passed().is_empty());
    }
}
