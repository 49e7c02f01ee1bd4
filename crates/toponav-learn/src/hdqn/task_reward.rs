//! The task reward of the learned agent: what the meta-controller (and,
//! decision for decision, the flat `toponav-no-hierarchy` ablation)
//! maximises. The same function of the same trajectory for both, so that
//! Table II compares architectures, not reward functions.
//!
//! Per control step of `dt` seconds:
//! - a time cost `time_cost_per_s * dt` (arriving sooner is better);
//! - the paper's shaped terms (`RewardShaper`: `beta (r_in + r_sg + r_fe +
//!   r_ep + r_ue) + gamma (r_p + r_sd + r_te + r_ob)` and the milestone
//!   part of `alpha r_ex`), times `shaped_weight`, with two bounds: `r_in`
//!   and `R_milestone` pay only for a first visit (of a state cell, of a
//!   map node) and the positive part earns at most `intrinsic_cap` per
//!   episode, so no amount of wandering outweighs arriving;
//! - `goal_bonus` at the goal (the paper's `R_goal`, rescaled so that the
//!   goal transition stays within the Huber loss's quadratic zone).
//!
//! Per decision (`gamma` the discount per decision), potential-based
//! goal-progress shaping `gamma Phi(s') - Phi(s)` (Ng et al. 1999: it
//! leaves the optimal policy unchanged), with `Phi(s) = -progress_weight *
//! d(s)`, `d` the agent's own estimate of the distance still to go: the
//! straight-line distance from its odometry pose to the goal (the
//! topological map holds no metric free space, so every unknown stretch
//! is optimistic); in the `toponav-grid` variant, the distance through its
//! occupancy grid with unknown space free ([`super::grid_memory`]).
//! Summed with discounting over an option this is exactly `gamma^k
//! Phi(s_k) - Phi(s_0)`. At the goal `Phi = 0` (terminal).

use crate::error::LearnError;
use serde::{Deserialize, Serialize};
use toponav_nav::reward::{RewardConfig, RewardTerms};

/// Weights of the task reward (see the module documentation). The paper
/// gives no values; these are ours, chosen so that a success is worth more
/// than any failure whatever the intrinsic income.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskRewardConfig {
    /// Cost per second of episode time. Ours: 0.01 (a 120 s time-out
    /// costs 1.2, more than the goal bonus).
    pub time_cost_per_s: f64,
    /// Weight of the potential `Phi = -progress_weight * d`, per metre of
    /// distance to go. Ours: 0.1 (a 15 m approach earns 1.5).
    pub progress_weight: f64,
    /// Reward at the goal (terminal). Ours: 1.0.
    pub goal_bonus: f64,
    /// Weight of the paper's shaped terms. Ours: 0.1.
    pub shaped_weight: f64,
    /// Cap on the positive shaped income per episode (after
    /// `shaped_weight`). Ours: 0.5, half the goal bonus.
    pub intrinsic_cap: f64,
    /// Cap on the shaped penalties per episode (after `shaped_weight`),
    /// as a positive number: once an episode's penalties reach it, further
    /// ones are not charged. `None` (default): uncapped, the paper's
    /// terms as they are (the revisit penalty `r_p` grows with the time
    /// spent in a cell: -11.6 in one stuck 147 s episode against +1 for
    /// the goal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub penalty_cap: Option<f64>,
}

impl Default for TaskRewardConfig {
    fn default() -> Self {
        Self {
            time_cost_per_s: 0.01,
            progress_weight: 0.1,
            goal_bonus: 1.0,
            shaped_weight: 0.1,
            intrinsic_cap: 0.5,
            penalty_cap: None,
        }
    }
}

impl TaskRewardConfig {
    /// Checks ranges; the error names the field under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), LearnError> {
        for (k, v) in [
            ("time_cost_per_s", self.time_cost_per_s),
            ("progress_weight", self.progress_weight),
            ("goal_bonus", self.goal_bonus),
            ("shaped_weight", self.shaped_weight),
            ("intrinsic_cap", self.intrinsic_cap),
            ("penalty_cap", self.penalty_cap.unwrap_or(0.0)),
        ] {
            if !(v.is_finite() && (0.0..=1000.0).contains(&v)) {
                return Err(LearnError::Config {
                    field: format!("{prefix}.{k}"),
                    message: format!("must be a finite number in [0, 1000], got {v}"),
                });
            }
        }
        Ok(())
    }

    /// `Phi(d)` for a distance to go of `d` metres (0 when not finite).
    pub fn potential(&self, d: f64) -> f64 {
        if d.is_finite() {
            -self.progress_weight * d
        } else {
            0.0
        }
    }
}

/// Per-episode sums of the task reward's parts (for the training log).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TaskRewardSums {
    /// Time cost (negative).
    pub time: f64,
    /// Potential-based goal progress.
    pub progress: f64,
    /// Positive shaped income actually paid (after the cap).
    pub intrinsic: f64,
    /// Shaped penalties (negative).
    pub penalty: f64,
    /// Goal bonus.
    pub goal: f64,
}

impl TaskRewardSums {
    /// The parts' total.
    pub fn total(&self) -> f64 {
        self.time + self.progress + self.intrinsic + self.penalty + self.goal
    }
}

/// The per-step part of the task reward (everything but the potential),
/// bookkeeping the cap over one episode.
#[derive(Debug, Clone, Default)]
pub struct TaskReward {
    /// Sums over the episode so far.
    pub sums: TaskRewardSums,
}

/// What one control step contributes, besides the shaper's terms.
#[derive(Debug, Clone, Copy)]
pub struct TaskStep {
    /// Control period, seconds.
    pub dt: f64,
    /// The goal was reached this step.
    pub reached_goal: bool,
    /// A subgoal reached this step was reached for the first time.
    pub first_milestone: bool,
}

impl TaskReward {
    /// The step's reward from the shaper's `terms` (`rc` their weights).
    pub fn step(
        &mut self,
        cfg: &TaskRewardConfig,
        rc: &RewardConfig,
        terms: &RewardTerms,
        s: TaskStep,
    ) -> f64 {
        let f = |x: f64| if x.is_finite() { x } else { 0.0 };
        let time = -cfg.time_cost_per_s * f(s.dt);
        // r_in = 1/sqrt(N) is exactly 1 on a first visit.
        let r_in = if f(terms.r_in) >= 1.0 { 1.0 } else { 0.0 };
        let milestone = if s.first_milestone {
            rc.weight_extrinsic * rc.r_milestone
        } else {
            0.0
        };
        let income = milestone
            + rc.weight_intrinsic
                * (r_in + f(terms.r_sg) + f(terms.r_fe) + f(terms.r_ep) + f(terms.r_ue));
        let room = (cfg.intrinsic_cap - self.sums.intrinsic).max(0.0);
        let paid = (cfg.shaped_weight * income.max(0.0)).min(room);
        let mut penalty = cfg.shaped_weight
            * rc.weight_penalty
            * (f(terms.r_p) + f(terms.r_sd) + f(terms.r_te) + f(terms.r_ob)).min(0.0);
        if let Some(cap) = cfg.penalty_cap {
            penalty = penalty.max((-cap - self.sums.penalty).min(0.0));
        }
        let goal = if s.reached_goal { cfg.goal_bonus } else { 0.0 };
        self.sums.time += time;
        self.sums.intrinsic += paid;
        self.sums.penalty += penalty;
        self.sums.goal += goal;
        time + paid + penalty + goal
    }

    /// Books potential-based shaping paid at a decision.
    pub fn add_progress(&mut self, r: f64) {
        if r.is_finite() {
            self.sums.progress += r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wandering_cannot_outweigh_arriving() {
        let cfg = TaskRewardConfig::default();
        let rc = RewardConfig::default();
        let rich = RewardTerms {
            r_in: 1.0,
            r_sg: 5.0,
            r_fe: 1.0,
            r_ep: 1.0,
            r_ue: 1.0,
            ..Default::default()
        };
        let step = TaskStep {
            dt: 0.1,
            reached_goal: false,
            first_milestone: true,
        };
        // 120 s of the richest new ground: the cap holds, time costs.
        let mut w = TaskReward::default();
        let wander: f64 = (0..1200).map(|_| w.step(&cfg, &rc, &rich, step)).sum();
        assert!((w.sums.intrinsic - cfg.intrinsic_cap).abs() < 1e-9);
        // 10 s straight to the goal, nothing new on the way.
        let mut a = TaskReward::default();
        let plain = RewardTerms::default();
        let mut arrive: f64 = (0..99)
            .map(|_| {
                a.step(
                    &cfg,
                    &rc,
                    &plain,
                    TaskStep {
                        first_milestone: false,
                        ..step
                    },
                )
            })
            .sum();
        arrive += a.step(
            &cfg,
            &rc,
            &plain,
            TaskStep {
                reached_goal: true,
                first_milestone: false,
                ..step
            },
        );
        assert!(arrive > wander + 1.0, "arrive {arrive} vs wander {wander}");
        // Revisits earn nothing from r_in.
        let mut r = TaskReward::default();
        let revisit = RewardTerms {
            r_in: 0.5,
            ..Default::default()
        };
        let v = r.step(
            &cfg,
            &rc,
            &revisit,
            TaskStep {
                first_milestone: false,
                ..step
            },
        );
        assert!(v < 0.0 && r.sums.intrinsic == 0.0);
    }

    #[test]
    fn a_penalty_cap_bounds_an_episodes_penalties_and_none_leaves_them() {
        let rc = RewardConfig::default();
        let stuck = RewardTerms {
            r_p: -2.0,
            ..Default::default()
        };
        let step = TaskStep {
            dt: 0.1,
            reached_goal: false,
            first_milestone: false,
        };
        let run = |cap: Option<f64>| {
            let cfg = TaskRewardConfig {
                penalty_cap: cap,
                ..TaskRewardConfig::default()
            };
            let mut t = TaskReward::default();
            let total: f64 = (0..600).map(|_| t.step(&cfg, &rc, &stuck, step)).sum();
            (t.sums.penalty, total)
        };
        let (uncapped, _) = run(None);
        assert!(uncapped < -10.0, "{uncapped}");
        let (capped, total) = run(Some(0.5));
        assert!((capped + 0.5).abs() < 1e-9, "{capped}");
        // Time still costs once the cap is reached.
        assert!((total - (-0.5 - 0.01 * 60.0)).abs() < 1e-9, "{total}");
        let bad = TaskRewardConfig {
            penalty_cap: Some(-1.0),
            ..TaskRewardConfig::default()
        };
        assert!(bad.validate("hdqn.task_reward").is_err());
    }

    #[test]
    fn potential_is_minus_weighted_distance() {
        let cfg = TaskRewardConfig::default();
        assert_eq!(cfg.potential(10.0), -1.0);
        assert_eq!(cfg.potential(f64::NAN), 0.0);
        let bad = TaskRewardConfig {
            goal_bonus: -1.0,
            ..cfg
        };
        let e = bad.validate("hdqn.task_reward").unwrap_err();
        assert!(
            matches!(&e, LearnError::Config { field, .. } if field == "hdqn.task_reward.goal_bonus"),
            "{e}"
        );
    }
}
