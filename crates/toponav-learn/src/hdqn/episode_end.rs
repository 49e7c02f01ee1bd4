//! The end of an episode for [`HdqnAgent`]'s learners: closing the pending
//! decision and option when the environment reports the outcome
//! ([`HdqnAgent::end_episode`]), when the next `reset` comes, or when the
//! odometry says the goal is reached; and predicting the outcome when it
//! is not told.

use super::agent::HdqnAgent;
use super::features::Category;
use super::step::clean_twist;
use toponav_core::Observation;
use toponav_nav::dwa::arc_pose;

/// Slack on the goal radius when the end of an episode is judged from
/// the odometry alone (the environment checks the ground-truth pose),
/// metres.
pub const REACH_TOLERANCE_M: f64 = 0.1;

impl HdqnAgent {
    /// Ends the episode for the learner: closes the pending decision and
    /// option (terminal when `reached_goal`, else a bootstrapped time-out)
    /// with `final_obs` as the last observation, when given (its step's
    /// map and reward bookkeeping is done here), else with the last one
    /// seen. `reached_goal`: what the environment said; `None` = judge by
    /// the odometry (with `final_obs`), or predict it from the last pose
    /// and command over one control period (without). Idempotent; `reset`
    /// calls it too.
    pub fn end_episode(&mut self, final_obs: Option<&Observation>, reached_goal: Option<bool>) {
        if !self.ep.started || self.ep.finished {
            return;
        }
        match final_obs {
            Some(obs) if obs.odom.pose.is_finite() => {
                let reached = self.world_step(obs, reached_goal);
                self.store_last_obs(obs);
                self.close_episode(Some(obs), reached);
            }
            _ => {
                let reached = reached_goal.unwrap_or_else(|| self.predicted_reach());
                if reached {
                    let bonus = self.cfg.task_reward.goal_bonus;
                    self.ep.acc_meta += bonus;
                    self.ep.task.sums.goal += bonus;
                }
                self.close_episode(None, reached);
            }
        }
        self.ep.finished = true;
    }

    /// Whether the last pose, driven one control period with the last
    /// command under the acceleration limits, is within the goal radius
    /// (plus [`REACH_TOLERANCE_M`] for odometry drift).
    fn predicted_reach(&self) -> bool {
        let Some(o) = &self.ep.last_obs else {
            return false;
        };
        let dt = self.ep.dt;
        let cur = clean_twist(o.odom.twist);
        let cmd = self.ep.command;
        let (dv, dw) = (self.dwa.limits.acc_v * dt, self.dwa.limits.acc_w * dt);
        let v = cmd.v.clamp(cur.v - dv, cur.v + dv);
        let w = cmd.w.clamp(cur.w - dw, cur.w + dw);
        let next = o.odom.pose.compose(&arc_pose(v, w, dt));
        let r = self.ep.goal_radius + REACH_TOLERANCE_M;
        o.odom.pose.position().dist(self.ep.goal) <= r || next.position().dist(self.ep.goal) <= r
    }

    /// Closes the pending decision and the active option at the end of the
    /// episode (see [`HdqnAgent::end_episode`]).
    pub(super) fn close_episode(&mut self, obs: Option<&Observation>, reached_goal: bool) {
        if self.ep.pending.is_none() && self.ep.option.is_none() {
            return;
        }
        let owned;
        let obs = match obs {
            Some(o) => o,
            None => match self.ep.last_obs.take() {
                Some(o) => {
                    owned = o;
                    &owned
                }
                None => {
                    self.ep.pending = None;
                    self.ep.option = None;
                    return;
                }
            },
        };
        let pose = obs.odom.pose;
        let twist = clean_twist(obs.odom.twist);
        self.fill_obstacles(obs);
        let verdict = self.shield_mask(twist);
        self.close_decision(pose, twist, &verdict.allowed, reached_goal);
        if let Some(opt) = self.ep.option.take() {
            let own =
                self.ep.option_reached || (opt.target.category == Category::Goal && reached_goal);
            // A cut option (time limit, or the goal reached on the way to
            // another subgoal) is neither a success nor a failure of its own.
            self.end_option(&opt, own, own);
            if self.training && !self.cfg.hierarchy {
                // The flat learner's attempt is the whole episode: a time
                // limit is a failure here.
                self.goal_eps.record(Category::Goal.index(), reached_goal);
            }
            if let (true, true, Some(run)) = (self.training, self.cfg.hierarchy, opt.run) {
                let cands = self.candidates(obs, pose);
                let mask = self.meta_state(obs, twist, &cands);
                let next = self.scratch.meta_state.clone();
                self.meta_observe(&run.finish(next, reached_goal, Some(mask)));
            }
        }
        self.counters.last_task_reward = self.ep.task.sums;
    }
}
