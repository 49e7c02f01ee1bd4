//! The rules that replace a learned level of [`HdqnAgent`], for
//! `toponav-heuristic`: Algorithm 1 as the meta-policy and the DWA as the
//! driver. With both, the agent learns nothing and uses no network, but
//! chooses among exactly the learned agent's candidates (the same
//! [`super::candidate_pool`] slots, built by the same code from the same
//! map), so learned against heuristic is a comparison of the two
//! meta-policies on identical choices.
//!
//! Algorithm 1 (the paper) inside Algorithm 2: the target is the goal
//! (`g_t <- G_g` at the start and whenever a subgoal is reached); when an
//! option fails (stuck or timed out), the next subgoal is the non-goal
//! candidate of highest `w_N N(l) + w_GD GD(l)`, as Algorithm 1 scores the
//! landmarks `L` (the goal is not one of them).

use super::agent::HdqnAgent;
use super::candidates::Candidate;
use super::step::clean_twist;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;
use toponav_core::{Observation, Twist};
use toponav_nav::dwa::{obstacles_from_observation, DwaPlanner};
use toponav_nav::toponav::{novelty, SelectionConfig};
use toponav_nav::{turn_in_place, DwaConfig};

/// How the meta-controller's subgoal is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MetaRule {
    /// The learned `Q^mu(s, g)` (default).
    #[default]
    Learned,
    /// Algorithm 1's score over the same candidates (no learning).
    Algorithm1,
}

/// Who drives to the subgoal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Driver {
    /// The learned sub-controller over the motion primitives (default).
    #[default]
    Learned,
    /// The DWA toward the subgoal every control step, with the heuristic
    /// agent's rotation shim (no learning).
    Dwa,
}

/// A DWA planner that clones by building a fresh one from its config
/// (the planner holds only scratch buffers between calls). The mutex makes
/// the agent `Sync` (the critics are only `Send`); it is only ever taken
/// through `&mut`, without locking.
pub struct DwaDriver {
    planner: Mutex<DwaPlanner>,
    config: DwaConfig,
}

impl std::fmt::Debug for DwaDriver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DwaDriver")
            .field("config", &self.config)
            .finish()
    }
}

impl Clone for DwaDriver {
    fn clone(&self) -> Self {
        Self::new(&self.config).expect("a config that built a planner before")
    }
}

impl DwaDriver {
    /// A driver for the robot `dwa`.
    pub fn new(dwa: &DwaConfig) -> Option<Self> {
        DwaPlanner::new(dwa.clone()).ok().map(|p| DwaDriver {
            planner: Mutex::new(p),
            config: dwa.clone(),
        })
    }

    /// Sets the planner's control period for an episode, seconds.
    pub fn set_control_period(&mut self, dt: f64) {
        let _ = self.planner().set_control_period(dt);
    }

    /// The planner.
    fn planner(&mut self) -> &mut DwaPlanner {
        match self.planner.get_mut() {
            Ok(p) => p,
            Err(e) => e.into_inner(),
        }
    }
}

/// The goal's slot is taken after a success only while its
/// goal-directedness is at least this. The goal's is 1 but in
/// `toponav-grid`, where it is the straightness of the way to go through
/// the occupancy grid (see [`super::grid_memory`]): the rule does not
/// drive at a goal that a wall it has seen stands in front of. Ours: 0.9.
pub const GOAL_STRAIGHT_MIN: f64 = 0.9;

/// The rule's slot: the goal (slot 0) when `goal_next` (and its
/// goal-directedness is at least [`GOAL_STRAIGHT_MIN`]), else the non-goal
/// slot of highest Algorithm 1 score (ties: the lower slot); the goal when
/// there is no other.
pub fn algorithm1_slot(cands: &[Candidate], goal_next: bool) -> usize {
    if goal_next
        && cands
            .first()
            .is_some_and(|g| g.goal_directedness >= GOAL_STRAIGHT_MIN)
    {
        return 0;
    }
    let mut best: Option<usize> = None;
    for (i, c) in cands.iter().enumerate().skip(1) {
        if best.is_none_or(|b| c.score > cands[b].score) {
            best = Some(i);
        }
    }
    best.unwrap_or(0)
}

/// The candidates with Algorithm 1's score under the rule's own weights
/// `sel` (`hdqn.rule_selection`): `w_novelty N(l) + w_goal_directedness
/// GD(l)` from each slot's visits and goal-directedness; the slots
/// themselves are unchanged.
pub fn rescored(cands: &[Candidate], sel: &SelectionConfig) -> Vec<Candidate> {
    cands
        .iter()
        .map(|c| Candidate {
            score: sel.w_novelty * novelty(c.visits, sel.novelty_decay)
                + sel.w_goal_directedness * c.goal_directedness,
            ..c.clone()
        })
        .collect()
}

impl HdqnAgent {
    /// With the DWA driver, one control step's option bookkeeping: ends
    /// the option when reached, timed out or stuck, and picks the next.
    pub(super) fn rule_step(&mut self, obs: &Observation) {
        let p = obs.odom.pose.position();
        let t = if obs.time.is_finite() { obs.time } else { 0.0 };
        let end = self.option_end(p, t);
        if self.ep.option.is_none() || end.is_some() {
            let twist = clean_twist(obs.odom.twist);
            self.fill_obstacles(obs);
            self.switch_option(obs, end.unwrap_or(false), twist, None);
        }
    }

    /// The DWA's command toward the active option's subgoal (zero without one).
    pub(super) fn dwa_command(&mut self, obs: &Observation) -> Twist {
        let pose = obs.odom.pose;
        let p = pose.position();
        let Some(opt) = self.ep.option.as_ref() else {
            return Twist::ZERO;
        };
        let target = pose.inverse_transform(opt.target.target_point(p, self.nav.landmark_standoff));
        let Some(driver) = self.dwa_driver.as_mut() else {
            return Twist::ZERO;
        };
        let bearing = target.angle();
        if bearing.abs() > self.nav.rotate_in_place_rad {
            return turn_in_place(bearing, driver.config.limits.w_max);
        }
        obstacles_from_observation(obs, &mut self.scratch.obstacles);
        driver
            .planner()
            .compute(obs.odom.twist, target, &self.scratch.obstacles)
            .twist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::Vec2;

    #[test]
    fn algorithm1_drives_at_the_goal_until_an_option_fails() {
        let mut cands: Vec<Candidate> = (0..4)
            .map(|i| Candidate::goal(Vec2::new(i as f64, 0.0)))
            .collect();
        for (c, s) in cands.iter_mut().zip([2.0, 0.5, 0.9, 0.7]) {
            c.score = s;
        }
        assert_eq!(algorithm1_slot(&cands, true), 0);
        assert_eq!(algorithm1_slot(&cands, false), 2, "best non-goal slot");
        assert_eq!(algorithm1_slot(&cands[..1], false), 0, "only the goal");
    }

    #[test]
    fn the_rules_own_weights_can_prefer_the_goal_directed_slot() {
        // Slot 1: new but off course; slot 2: visited twice, straight ahead.
        let mut cands: Vec<Candidate> = (0..3)
            .map(|i| Candidate::goal(Vec2::new(i as f64, 0.0)))
            .collect();
        (cands[1].visits, cands[1].goal_directedness) = (0, -0.5);
        (cands[2].visits, cands[2].goal_directedness) = (2, 1.0);
        let novelty_first = SelectionConfig {
            w_novelty: 4.0,
            w_goal_directedness: 1.0,
            ..SelectionConfig::default()
        };
        let goal_first = SelectionConfig {
            w_goal_directedness: 4.0,
            ..SelectionConfig::default()
        };
        assert_eq!(algorithm1_slot(&rescored(&cands, &novelty_first), false), 1);
        assert_eq!(algorithm1_slot(&rescored(&cands, &goal_first), false), 2);
        assert_eq!(rescored(&cands, &goal_first)[2].anchor, cands[2].anchor);
    }
}
