//! Decisions made outside [`HdqnAgent`]: a policy of the caller's own (a
//! Python policy through the Gymnasium binding, an agent under test)
//! takes the place of one level of the hierarchy, while the other level,
//! the map, the candidates, the DWA shield and every reward term stay the
//! agent's own. The caller sees exactly the state vectors, masks and
//! rewards the agent's learners see (see [`super::features`]).
//!
//! - [`Level::Sub`]: the caller picks the motion primitive at every
//!   sub-controller decision (every `decision_period_s`); the
//!   meta-controller still picks the subgoals. The reward handed over is
//!   the sub-controller's intrinsic reward of the previous decision
//!   (progress toward the subgoal, reach bonus, step cost, `r_ob`; for the
//!   flat variants the flat reward), exactly what its transition stores.
//! - [`Level::Meta`]: the caller picks the subgoal slot whenever an option
//!   ends; the sub-controller drives. The reward handed over is the sum of
//!   the meta-controller's per-decision rewards since the previous choice
//!   (weighted shaped reward plus the goal bonus), undiscounted; with the
//!   number of sub-controller decisions it spanned, an SMDP learner
//!   applies its own discount.
//!
//! A masked or out-of-range answer is replaced as the agent itself does:
//! the first primitive the shield allows, slot 0 (the goal).

use super::agent::HdqnAgent;
use super::candidates::Candidate;
use super::features::{sub_features, Category};
use super::step::clean_twist;
use std::sync::{Arc, Mutex};
use toponav_core::{Observation, Pose2, Vec2};

/// Which level of the hierarchy the caller's policy replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Level {
    /// The sub-controller: motion primitives.
    Sub,
    /// The meta-controller: subgoal slots.
    Meta,
}

/// A sub-controller decision handed to the caller.
#[derive(Debug)]
pub struct SubQuery<'a> {
    /// The sub-controller's state ([`super::features::sub_state_dim`]
    /// values: scan sectors, subgoal block, velocity block).
    pub state: &'a [f32],
    /// Primitives the DWA shield allows (one per primitive).
    pub mask: &'a [bool],
    /// Reward of the previous decision (0 at the first of an episode).
    pub reward: f64,
    /// The previous decision's subgoal was reached with it.
    pub subgoal_reached: bool,
    /// Active subgoal's target point, robot frame, metres.
    pub subgoal_robot: Vec2,
    /// Active subgoal's category.
    pub category: Category,
    /// Robot pose by odometry, odom frame (metres, radians).
    pub pose: Pose2,
    /// Observation time, seconds.
    pub time_s: f64,
}

/// A meta-controller decision (the next subgoal) handed to the caller.
#[derive(Debug)]
pub struct MetaQuery<'a> {
    /// The meta-controller's state ([`super::features::meta_state_dim`]
    /// values: the global block, then one block per slot).
    pub state: &'a [f32],
    /// Slots holding a candidate (`max_candidates` values).
    pub mask: &'a [bool],
    /// The candidates, in slot order (odom frame).
    pub candidates: &'a [Candidate],
    /// Reward since the previous meta decision (0 at the first).
    pub reward: f64,
    /// Sub-controller decisions since the previous meta decision.
    pub decisions: u32,
    /// Whether the option that just ended reached its subgoal.
    pub option_succeeded: bool,
    /// Robot pose by odometry, odom frame (metres, radians).
    pub pose: Pose2,
    /// Observation time, seconds.
    pub time_s: f64,
}

impl MetaQuery<'_> {
    /// Each slot's candidate in the robot frame: `[x, y]` metres (x
    /// forward, y left) and its category index (goal 0, landmark 1,
    /// frontier 2, generated 3).
    pub fn candidates_robot(&self) -> Vec<[f64; 3]> {
        self.candidates
            .iter()
            .map(|c| {
                let r = self.pose.inverse_transform(c.anchor);
                [r.x, r.y, c.category.index() as f64]
            })
            .collect()
    }
}

/// A caller's policy for one level. Answers are indices: a primitive for
/// [`ExternalPolicy::sub`], a slot for [`ExternalPolicy::meta`]; only the
/// method of the policy's [`ExternalPolicy::level`] is called.
pub trait ExternalPolicy: Send {
    /// The level this policy replaces.
    fn level(&self) -> Level;
    /// Picks the primitive (called for [`Level::Sub`]).
    fn sub(&mut self, query: &SubQuery<'_>) -> usize {
        let _ = query;
        0
    }
    /// Picks the slot (called for [`Level::Meta`]).
    fn meta(&mut self, query: &MetaQuery<'_>) -> usize {
        let _ = query;
        0
    }
}

/// The shared handle the agent keeps (clones of the agent share it).
pub type SharedPolicy = Arc<Mutex<dyn ExternalPolicy>>;

/// Rewards collected for the caller since its last decision.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PendingRewards {
    /// Sub-controller reward since the last sub decision.
    pub sub: f64,
    /// Meta-controller reward since the last meta decision.
    pub meta: f64,
    /// Sub-controller decisions since the last meta decision.
    pub decisions: u32,
    /// The last closed sub decision reached its subgoal.
    pub subgoal_reached: bool,
}

/// Answer `a` if the mask allows it, else the first allowed index (0
/// when none is).
pub fn allowed_or_first(a: usize, mask: &[bool]) -> usize {
    if mask.get(a).copied().unwrap_or(false) {
        a
    } else {
        mask.iter().position(|&m| m).unwrap_or(0)
    }
}

impl HdqnAgent {
    /// Lets `policy` make the decisions of its level (`None`: the agent's
    /// own networks again). Clones of the agent share the policy.
    pub fn set_external(&mut self, policy: Option<SharedPolicy>) {
        self.external = policy.map(|p| {
            let level = p.lock().unwrap_or_else(|e| e.into_inner()).level();
            (level, p)
        });
    }

    /// Reports under `name` from now on (a method built on these weights
    /// with an external policy is a row of its own).
    pub fn rename(&mut self, name: &str) {
        self.name = name.to_string();
    }

    /// The level an external policy replaces, if any.
    pub fn external_level(&self) -> Option<Level> {
        self.external.as_ref().map(|(l, _)| *l)
    }

    /// Takes the rewards collected since the caller's last decisions (to
    /// hand over the last ones after [`HdqnAgent::end_episode`]).
    pub fn take_pending_rewards(&mut self) -> PendingRewards {
        std::mem::take(&mut self.ep.ext)
    }

    /// The state vector and mask `level` would see at `obs` (for the
    /// observation that ends an episode, when no decision is taken): the
    /// sub-controller's toward the active subgoal (the goal when none is
    /// active) with the shield's mask, or the meta-controller's with its
    /// slot mask. Learning state is untouched.
    pub fn state_for(&mut self, level: Level, obs: &Observation) -> (Vec<f32>, Vec<bool>) {
        let pose = obs.odom.pose;
        let twist = clean_twist(obs.odom.twist);
        self.fill_obstacles(obs);
        match level {
            Level::Sub => {
                let mask = self.shield_mask(twist).allowed;
                let p = pose.position();
                let target = match &self.ep.option {
                    Some(o) => o.target.target_point(p, self.nav.landmark_standoff),
                    None => self.ep.goal,
                };
                let mut state = Vec::new();
                sub_features(
                    &self.scratch.sectors,
                    pose.inverse_transform(target),
                    twist,
                    self.dwa.limits.v_max,
                    self.dwa.limits.w_max,
                    &mut state,
                );
                (state, mask)
            }
            Level::Meta => {
                let cands = self.candidates(obs, pose);
                let mask = self.meta_state(obs, twist, &cands);
                (self.scratch.meta_state.clone(), mask)
            }
        }
    }

    /// The external sub-controller's primitive, if one is set.
    pub(super) fn external_sub(
        &mut self,
        mask: &[bool],
        subgoal_robot: Vec2,
        category: Category,
        pose: Pose2,
        time_s: f64,
    ) -> Option<usize> {
        let (Level::Sub, policy) = self.external.as_ref()? else {
            return None;
        };
        let policy = policy.clone();
        let pend = &mut self.ep.ext;
        let q = SubQuery {
            state: &self.scratch.sub_state,
            mask,
            reward: std::mem::take(&mut pend.sub),
            subgoal_reached: std::mem::take(&mut pend.subgoal_reached),
            subgoal_robot,
            category,
            pose,
            time_s,
        };
        let a = policy.lock().unwrap_or_else(|e| e.into_inner()).sub(&q);
        Some(allowed_or_first(a, mask))
    }

    /// The external meta-controller's slot, if one is set.
    pub(super) fn external_meta(
        &mut self,
        mask: &[bool],
        candidates: &[Candidate],
        option_succeeded: bool,
        pose: Pose2,
        time_s: f64,
    ) -> Option<usize> {
        let (Level::Meta, policy) = self.external.as_ref()? else {
            return None;
        };
        let policy = policy.clone();
        let pend = &mut self.ep.ext;
        let q = MetaQuery {
            state: &self.scratch.meta_state,
            mask,
            candidates,
            reward: std::mem::take(&mut pend.meta),
            decisions: std::mem::take(&mut pend.decisions),
            option_succeeded,
            pose,
            time_s,
        };
        let a = policy.lock().unwrap_or_else(|e| e.into_inner()).meta(&q);
        Some(allowed_or_first(a, mask))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masked_answers_fall_back_to_the_first_allowed() {
        let m = [false, true, true];
        assert_eq!(allowed_or_first(2, &m), 2);
        assert_eq!(allowed_or_first(0, &m), 1);
        assert_eq!(allowed_or_first(9, &m), 1);
        assert_eq!(allowed_or_first(1, &[false, false]), 0);
    }
}
