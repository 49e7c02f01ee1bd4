//! Following a planned grid path: progress along it, remaining length, and
//! the look-ahead waypoint handed to the DWA.

use toponav_core::Vec2;

/// Path points searched ahead of the current one when the robot moves on.
const WINDOW: usize = 64;

/// A planned path (odom frame) and the robot's place along it.
#[derive(Debug, Clone, Default)]
pub struct PathFollower {
    points: Vec<Vec2>,
    /// Length of the path from its first point to each point, metres.
    cum: Vec<f64>,
    index: usize,
}

impl PathFollower {
    /// An empty follower.
    pub fn new() -> Self {
        Self::default()
    }

    /// Follows `points` from their start.
    pub fn set(&mut self, points: Vec<Vec2>) {
        self.cum.clear();
        let mut s = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                s += p.dist(points[i - 1]);
            }
            self.cum.push(s);
        }
        self.points = points;
        self.index = 0;
    }

    /// Drops the path.
    pub fn clear(&mut self) {
        self.points.clear();
        self.cum.clear();
        self.index = 0;
    }

    /// Whether there is no path.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The path's points, odom frame.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Index of the path point nearest the robot (never moves back).
    pub fn index(&self) -> usize {
        self.index
    }

    /// Moves the current point to the nearest of the next 64 points
    /// to `p` (the first of equals).
    pub fn update(&mut self, p: Vec2) {
        let end = self.points.len().min(self.index + WINDOW);
        let mut best = (f64::INFINITY, self.index);
        for j in self.index..end {
            let d = self.points[j].dist(p);
            if d < best.0 {
                best = (d, j);
            }
        }
        self.index = best.1;
    }

    /// Remaining length from `p` via the current point to the end, metres
    /// (`+inf` without a path).
    pub fn remaining(&self, p: Vec2) -> f64 {
        match (self.points.get(self.index), self.cum.last()) {
            (Some(&q), Some(&total)) => p.dist(q) + total - self.cum[self.index],
            _ => f64::INFINITY,
        }
    }

    /// Points from the current one up to `dist` metres further along.
    pub fn ahead(&self, dist: f64) -> impl Iterator<Item = Vec2> + '_ {
        let base = self.cum.get(self.index).copied().unwrap_or(0.0);
        self.points
            .iter()
            .zip(&self.cum)
            .skip(self.index)
            .take_while(move |(_, &c)| c - base <= dist)
            .map(|(&q, _)| q)
    }

    /// The waypoint for the DWA: the farthest path point at most
    /// `lookahead` metres along the path past the current point that `los`
    /// says is in line of sight from `p`; the next point if none is (or the
    /// last point when the path ends sooner). `None` without a path.
    pub fn waypoint(
        &self,
        p: Vec2,
        lookahead: f64,
        los: impl Fn(Vec2, Vec2) -> bool,
    ) -> Option<Vec2> {
        let last = self.points.len().checked_sub(1)?;
        let base = self.cum[self.index];
        let mut far = self.index;
        while far < last && self.cum[far + 1] - base <= lookahead {
            far += 1;
        }
        for j in (self.index + 1..=far).rev() {
            if los(p, self.points[j]) {
                return Some(self.points[j]);
            }
        }
        Some(self.points[(self.index + 1).min(last)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> PathFollower {
        let mut f = PathFollower::new();
        f.set((0..=10).map(|i| Vec2::new(i as f64 * 0.5, 0.0)).collect());
        f
    }

    #[test]
    fn progress_and_remaining_length() {
        let mut f = line();
        assert!((f.remaining(Vec2::new(0.0, 0.0)) - 5.0).abs() < 1e-12);
        f.update(Vec2::new(1.1, 0.3));
        assert_eq!(f.index(), 2);
        assert!((f.remaining(Vec2::new(1.0, 0.0)) - 4.0).abs() < 1e-12);
        // Never moves back.
        f.update(Vec2::new(0.0, 0.0));
        assert_eq!(f.index(), 2);
        assert_eq!(f.ahead(1.0).count(), 3);
        f.clear();
        assert!(f.remaining(Vec2::default()).is_infinite());
        assert!(f.waypoint(Vec2::default(), 2.0, |_, _| true).is_none());
    }

    #[test]
    fn waypoint_is_the_farthest_visible_point_within_lookahead() {
        let f = line();
        let p = Vec2::new(0.0, 0.0);
        assert_eq!(f.waypoint(p, 2.0, |_, _| true), Some(Vec2::new(2.0, 0.0)));
        // Points beyond x = 1.2 hidden: the farthest visible one.
        assert_eq!(
            f.waypoint(p, 2.0, |_, q| q.x < 1.2),
            Some(Vec2::new(1.0, 0.0))
        );
        // Nothing visible: the next point.
        assert_eq!(f.waypoint(p, 2.0, |_, _| false), Some(Vec2::new(0.5, 0.0)));
        // Look-ahead past the end: the end.
        assert_eq!(f.waypoint(p, 50.0, |_, _| true), Some(Vec2::new(5.0, 0.0)));
    }
}
