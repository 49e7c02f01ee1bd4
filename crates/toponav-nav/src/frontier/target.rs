//! The agent's current target (the goal or a frontier) and its progress
//! watchdog: a target whose remaining path does not shrink for a timeout is
//! given up (Yamauchi: "if the robot is unable to make progress toward its
//! destination, then after a certain amount of time ... the destination is
//! inaccessible").

use toponav_core::Vec2;

/// Most subgoals kept for the summary.
const MAX_SUBGOALS: usize = 10_000;

/// What the robot is driving to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The episode goal, reachable through known free space.
    Goal,
    /// A frontier cell centre, odom frame, metres.
    Frontier(Vec2),
}

/// The current target, whether it makes progress, and the targets chosen
/// so far.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetTracker {
    target: Option<Target>,
    best_m: f64,
    since_s: f64,
    progress_m: f64,
    timeout_s: f64,
    new_radius_m: f64,
    subgoals: Vec<Vec2>,
    frontier_targets: u64,
}

impl TargetTracker {
    /// A tracker without a target. Progress means the remaining path length
    /// shrank by `progress_m` metres within `timeout_s` seconds; a frontier
    /// farther than `new_radius_m` metres from the previous one is a new
    /// target.
    pub fn new(progress_m: f64, timeout_s: f64, new_radius_m: f64) -> Self {
        Self {
            target: None,
            best_m: f64::INFINITY,
            since_s: 0.0,
            progress_m,
            timeout_s,
            new_radius_m,
            subgoals: Vec::new(),
            frontier_targets: 0,
        }
    }

    /// Forgets the target and the history (new episode).
    pub fn reset(&mut self) {
        self.target = None;
        self.best_m = f64::INFINITY;
        self.since_s = 0.0;
        self.subgoals.clear();
        self.frontier_targets = 0;
    }

    /// The current target.
    pub fn get(&self) -> Option<Target> {
        self.target
    }

    /// Drops the current target.
    pub fn clear(&mut self) {
        self.target = None;
    }

    /// Makes `t` the target (at time `now`, seconds). The watchdog restarts
    /// when the target kind changes or a frontier target moved by
    /// `progress_m` or more (a frontier that recedes as the robot sees more
    /// is progress); a new frontier (or the goal, `goal`) is recorded as a
    /// subgoal.
    pub fn set(&mut self, t: Target, goal: Vec2, now: f64) {
        let (moved, new) = match (self.target, t) {
            (Some(Target::Goal), Target::Goal) => (false, false),
            (Some(Target::Frontier(a)), Target::Frontier(b)) => {
                (a.dist(b) >= self.progress_m, a.dist(b) > self.new_radius_m)
            }
            _ => (true, true),
        };
        if moved {
            self.best_m = f64::INFINITY;
            self.since_s = now;
        }
        if new {
            let q = match t {
                Target::Goal => goal,
                Target::Frontier(q) => {
                    self.frontier_targets += 1;
                    q
                }
            };
            if self.subgoals.len() < MAX_SUBGOALS {
                self.subgoals.push(q);
            }
        }
        self.target = Some(t);
    }

    /// Feeds the remaining path length (metres) at time `now` (seconds);
    /// returns whether the target made no progress for the timeout.
    pub fn stalled(&mut self, remaining_m: f64, now: f64) -> bool {
        if self.target.is_none() {
            return false;
        }
        if remaining_m < self.best_m - self.progress_m {
            self.best_m = remaining_m;
            self.since_s = now;
            false
        } else {
            now - self.since_s > self.timeout_s
        }
    }

    /// Targets chosen so far, odom frame (the goal when it became the target).
    pub fn subgoals(&self) -> &[Vec2] {
        &self.subgoals
    }

    /// Distinct frontier targets chosen so far.
    pub fn frontier_targets(&self) -> u64 {
        self.frontier_targets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn watchdog_and_target_identity() {
        let mut t = TargetTracker::new(0.5, 10.0, 1.0);
        assert!(!t.stalled(5.0, 0.0), "no target, no stall");
        let goal = Vec2::new(9.0, 9.0);
        t.set(Target::Frontier(Vec2::new(1.0, 0.0)), goal, 0.0);
        assert!(!t.stalled(5.0, 1.0));
        assert!(!t.stalled(4.8, 8.0), "0.2 m is not progress");
        assert!(t.stalled(4.8, 11.5));
        // The frontier receded by 0.6 m: progress, same target.
        t.set(Target::Frontier(Vec2::new(1.6, 0.0)), goal, 12.0);
        assert!(!t.stalled(4.8, 20.0));
        assert_eq!(t.frontier_targets(), 1);
        // Another frontier, then the goal.
        t.set(Target::Frontier(Vec2::new(5.0, 0.0)), goal, 13.0);
        t.set(Target::Goal, goal, 14.0);
        assert_eq!(t.frontier_targets(), 2);
        assert_eq!(t.subgoals().len(), 3);
        assert_eq!(t.subgoals()[2], goal);
        t.reset();
        assert!(t.get().is_none() && t.subgoals().is_empty());
    }
}
