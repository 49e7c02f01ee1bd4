//! Exploration: epsilon-greedy action choice over a masked action set, a
//! linear epsilon schedule (DQN; the h-DQN meta-controller), and h-DQN's
//! per-goal epsilon for the sub-controller.
//!
//! Kulkarni et al. (2016, Algorithm 1) anneal the controller's exploration
//! for each goal adaptively, by the success rate of reaching that goal.
//! What we implement ([`GoalEpsilon`]): for each goal `g` we keep the
//! outcomes (reached / not) of its last `window` attempts and its total
//! attempt count `n_g`, and set
//!
//! `eps_g = clamp(min(1 - successes_g / window, ramp(n_g)), eps_min, eps_max)`
//!
//! where `ramp` goes linearly from `eps_max` to `eps_min` over
//! `anneal_attempts` attempts (0 = no ramp: success rate only). Attempts
//! not made yet count as failures, so a goal starts at `eps_max`, its
//! epsilon falls as soon as reaching it becomes reliable, and one lucky
//! success cannot switch exploration off. The per-goal ramp bounds the
//! exploration of goals that even a perfect controller reaches only
//! sometimes (stochastic transitions), which the success rate alone would
//! keep exploring at random forever.

use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// `value(t)` goes linearly from `start` (at `t = 0`) to `end` (at
/// `t = steps`) and stays there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSchedule {
    /// Value at step 0.
    pub start: f32,
    /// Value from step `steps` on.
    pub end: f32,
    /// Length of the ramp, in steps (0: `end` throughout).
    pub steps: u64,
}

impl LinearSchedule {
    /// A schedule.
    pub fn new(start: f32, end: f32, steps: u64) -> Self {
        Self { start, end, steps }
    }

    /// A constant.
    pub fn constant(v: f32) -> Self {
        Self::new(v, v, 0)
    }

    /// The value at step `t`.
    pub fn value(&self, t: u64) -> f32 {
        if t >= self.steps {
            return self.end;
        }
        let f = t as f64 / self.steps as f64;
        (self.start as f64 + (self.end as f64 - self.start as f64) * f) as f32
    }
}

/// Whether action `i` is allowed by `mask` (`None` = all allowed).
fn valid(mask: Option<&[bool]>, i: usize) -> bool {
    mask.is_none_or(|m| m.get(i).copied().unwrap_or(false))
}

/// The valid action of highest Q (the lowest index among ties; NaN never
/// wins); `None` when `mask` allows no action. `mask`, when given, has one
/// flag per action (`true` = valid); a variable candidate set (subgoals) is
/// a mask over a fixed maximum count.
pub fn greedy(q: &[f32], mask: Option<&[bool]>) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in q.iter().enumerate() {
        if !valid(mask, i) {
            continue;
        }
        match best {
            None => best = Some(i),
            Some(b) if v > q[b] || (q[b].is_nan() && !v.is_nan()) => best = Some(i),
            _ => {}
        }
    }
    best
}

/// With probability `eps` a valid action uniformly at random, else
/// [`greedy`]. Draws one `f32` from `rng`, plus one index when exploring.
pub fn epsilon_greedy<R: Rng + ?Sized>(
    q: &[f32],
    mask: Option<&[bool]>,
    eps: f32,
    rng: &mut R,
) -> Option<usize> {
    let coin: f32 = rng.random();
    if coin >= eps {
        return greedy(q, mask);
    }
    let n_valid = (0..q.len()).filter(|&i| valid(mask, i)).count();
    if n_valid == 0 {
        return None;
    }
    let k = rng.random_range(0..n_valid);
    (0..q.len()).filter(|&i| valid(mask, i)).nth(k)
}

/// Per-goal epsilon from the success rate of the goal's last `window`
/// attempts and a per-goal ramp (see the module documentation).
/// Serialisable for checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalEpsilon {
    /// Attempts remembered per goal for the success rate.
    pub window: usize,
    /// Floor of epsilon.
    pub eps_min: f32,
    /// Ceiling of epsilon (the value of an untried goal).
    pub eps_max: f32,
    /// Attempts of a goal over which its ramp goes from `eps_max` to
    /// `eps_min` (0: no ramp).
    pub anneal_attempts: u64,
    /// After the ramp, epsilon still follows the failure rate up to this
    /// ceiling (0: the ramp caps it for good; older checkpoints read 0).
    #[serde(default)]
    pub adaptive_ceiling: f32,
    history: Vec<VecDeque<bool>>,
    totals: Vec<u64>,
}

impl GoalEpsilon {
    /// Tracking for `n_goals` goals (more are added on first use).
    pub fn new(
        n_goals: usize,
        window: usize,
        eps_min: f32,
        eps_max: f32,
        anneal_attempts: u64,
    ) -> Self {
        Self {
            window: window.max(1),
            eps_min,
            eps_max,
            anneal_attempts,
            adaptive_ceiling: 0.0,
            history: vec![VecDeque::new(); n_goals],
            totals: vec![0; n_goals],
        }
    }

    /// The same with an adaptive ceiling (see the field).
    pub fn with_adaptive_ceiling(mut self, c: f32) -> Self {
        self.adaptive_ceiling = if c.is_finite() {
            c.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self
    }

    /// Records one attempt at `goal`: whether it was reached.
    pub fn record(&mut self, goal: usize, success: bool) {
        if goal >= self.history.len() {
            self.history.resize(goal + 1, VecDeque::new());
            self.totals.resize(goal + 1, 0);
        }
        self.totals[goal] += 1;
        let h = &mut self.history[goal];
        h.push_back(success);
        while h.len() > self.window {
            h.pop_front();
        }
    }

    /// Attempts recorded for `goal` in all.
    pub fn attempts(&self, goal: usize) -> u64 {
        self.totals.get(goal).copied().unwrap_or(0)
    }

    /// Successes among the last `window` attempts over `window` (attempts
    /// not made yet count as failures), in [0, 1].
    pub fn success_rate(&self, goal: usize) -> f32 {
        let s = self
            .history
            .get(goal)
            .map_or(0, |h| h.iter().filter(|&&x| x).count());
        s as f32 / self.window as f32
    }

    /// `clamp(min(1 - success_rate, max(ramp(attempts), adaptive_ceiling)),
    /// eps_min, eps_max)`.
    pub fn epsilon(&self, goal: usize) -> f32 {
        let ramp = match self.anneal_attempts {
            0 => self.eps_max,
            n => LinearSchedule::new(self.eps_max, self.eps_min, n).value(self.attempts(goal)),
        };
        let e = (1.0 - self.success_rate(goal)).min(ramp.max(self.adaptive_ceiling));
        e.max(self.eps_min).min(self.eps_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn linear_schedule_ramps_then_holds() {
        let s = LinearSchedule::new(1.0, 0.1, 100);
        assert_eq!(s.value(0), 1.0);
        assert!((s.value(50) - 0.55).abs() < 1e-6);
        assert_eq!(s.value(100), 0.1);
        assert_eq!(s.value(10_000), 0.1);
        assert_eq!(LinearSchedule::constant(0.3).value(0), 0.3);
    }

    #[test]
    fn greedy_respects_masks_and_ties() {
        let q = [0.5, 2.0, 2.0, 9.0];
        assert_eq!(greedy(&q, None), Some(3));
        assert_eq!(greedy(&q, Some(&[true, true, true, false])), Some(1));
        assert_eq!(greedy(&q, Some(&[false; 4])), None);
        assert_eq!(greedy(&[f32::NAN, 1.0], None), Some(1));
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mask = [false, true, false, true];
        let mut seen = [0usize; 4];
        for _ in 0..400 {
            seen[epsilon_greedy(&q, Some(&mask), 1.0, &mut rng).unwrap()] += 1;
        }
        assert_eq!((seen[0], seen[2]), (0, 0));
        assert!(seen[1] > 150 && seen[3] > 150, "{seen:?}");
        assert_eq!(epsilon_greedy(&q, Some(&mask), 0.0, &mut rng), Some(3));
    }

    #[test]
    fn goal_epsilon_falls_with_success() {
        let mut g = GoalEpsilon::new(2, 4, 0.1, 1.0, 0);
        assert_eq!(g.epsilon(0), 1.0);
        g.record(0, true);
        assert_eq!(g.epsilon(0), 0.75);
        for _ in 0..10 {
            g.record(0, true);
        }
        assert_eq!(g.epsilon(0), 0.1);
        g.record(0, false);
        assert_eq!(g.epsilon(0), 0.25);
        g.record(5, true);
        assert_eq!(g.attempts(5), 1);
        assert_eq!(g.epsilon(1), 1.0);
        // The ramp bounds a goal that is never reached.
        let mut r = GoalEpsilon::new(1, 4, 0.1, 1.0, 10);
        for _ in 0..5 {
            r.record(0, false);
        }
        assert!((r.epsilon(0) - 0.55).abs() < 1e-6);
        for _ in 0..5 {
            r.record(0, false);
        }
        assert_eq!(r.epsilon(0), 0.1);
        // With an adaptive ceiling, failures bring exploration back.
        let mut a = GoalEpsilon::new(1, 4, 0.05, 1.0, 10).with_adaptive_ceiling(0.3);
        for _ in 0..20 {
            a.record(0, true);
        }
        assert_eq!(a.epsilon(0), 0.05);
        for _ in 0..4 {
            a.record(0, false);
        }
        assert!((a.epsilon(0) - 0.3).abs() < 1e-6, "{}", a.epsilon(0));
        let back: GoalEpsilon = serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap();
        assert_eq!(back, g);
    }
}
