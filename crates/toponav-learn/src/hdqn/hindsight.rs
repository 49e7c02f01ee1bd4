//! Learning bookkeeping of [`HdqnAgent`] at the end of an option:
//! hindsight relabelling of a failed option for the sub-controller, and
//! the meta-controller's updates at a stated replay ratio.
//!
//! Hindsight (Andrychowicz et al. 2017, "Hindsight Experience Replay"):
//! an option that failed still drove somewhere. Its decisions are stored a
//! second time with the point actually reached as their subgoal, the
//! intrinsic reward recomputed for that subgoal (per-decision cost,
//! progress, the reach bonus on the last decision, which is terminal).
//! Contacts are not replayed into the relabelled rewards (the original
//! transitions carry their penalty). An option that ended within two
//! subgoal radii of where it started taught nothing and is not relabelled.

use super::agent::HdqnAgent;
use super::episode::ActiveOption;
use super::features::sub_features;
use crate::rl::Transition;
use toponav_core::{Pose2, Twist};

impl HdqnAgent {
    /// Stores the failed option `opt`'s decisions again with the point
    /// reached at `end` as their subgoal (training with `hindsight` only).
    /// `end_sectors`, `end_twist`, `end_mask`: the sub-controller's view at
    /// `end`.
    pub(super) fn relabel_failed(
        &mut self,
        opt: &ActiveOption,
        end: Pose2,
        end_sectors: &[f32],
        end_twist: Twist,
        end_mask: &[bool],
    ) {
        let trace = &opt.trace;
        let Some(first) = trace.first() else {
            return;
        };
        let goal = end.position();
        if !goal.is_finite() || first.pose.position().dist(goal) < 2.0 * self.nav.subgoal_radius {
            return;
        }
        let ic = self.cfg.intrinsic.clone();
        let (v_max, w_max) = (self.dwa.v_max, self.dwa.w_max);
        let mut state = Vec::new();
        let mut next = Vec::new();
        for (i, st) in trace.iter().enumerate() {
            let rel = st.pose.inverse_transform(goal);
            sub_features(&st.sectors, rel, st.twist, v_max, w_max, &mut state);
            let last = i + 1 == trace.len();
            let (np, ns, nt, nm) = match trace.get(i + 1) {
                Some(n) => (n.pose, n.sectors.as_slice(), n.twist, n.mask.as_slice()),
                None => (end, end_sectors, end_twist, end_mask),
            };
            let rel_next = np.inverse_transform(goal);
            sub_features(ns, rel_next, nt, v_max, w_max, &mut next);
            let (d0, d1) = (rel.norm(), if last { 0.0 } else { rel_next.norm() });
            let mut r = -ic.step_cost + ic.progress_weight * (d0 - d1);
            if last {
                r += ic.reach_bonus;
            }
            if !r.is_finite() {
                return;
            }
            self.sub.observe(&Transition {
                state: state.clone(),
                action: st.action,
                reward: r as f32,
                next_state: next.clone(),
                steps: 1,
                done: last,
                next_mask: Some(nm.to_vec()),
            });
        }
        self.counters.hindsight_transitions += trace.len() as u64;
    }

    /// Stores a finished option's SMDP transition and makes the
    /// meta-controller's updates for it: `meta_replay_ratio` per new
    /// option (counted on the learner's own option count, so a resumed run
    /// makes the same updates).
    pub(super) fn meta_observe(&mut self, tr: &Transition) {
        self.meta.observe(tr);
        let ratio = self.cfg.meta_replay_ratio;
        if ratio <= 0.0 {
            return;
        }
        let n = self.meta.learner.env_steps as f64;
        let due = ((n * ratio).floor() - ((n - 1.0) * ratio).floor()).max(0.0) as u32;
        for _ in 0..due {
            if let Some(s) = self.meta.update(&mut self.learn_rng) {
                self.counters.meta_loss.push(s.loss);
            }
        }
    }
}
