//! Learning bookkeeping of [`HdqnAgent`] at the end of an option:
//! hindsight relabelling of a failed option for the sub-controller, and
//! the meta-controller's updates at a stated replay ratio.
//!
//! Hindsight (Andrychowicz et al. 2017, "Hindsight Experience Replay"):
//! an option that failed still drove somewhere. Its decisions are stored a
//! second time with the point actually reached as their subgoal, the
//! intrinsic reward recomputed for that subgoal (per-decision cost,
//! progress, the reach bonus on the decision that reaches it, which is
//! terminal). "Reaches" is the live rule: the first decision after which
//! the robot is within `subgoal_radius` of the point. The relabelled
//! option ends there, so a robot that passed through the point earlier
//! (an option that circled and stalled) is never taught that being at a
//! subgoal is not reaching it.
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
        let (v_max, w_max) = (self.dwa.limits.v_max, self.dwa.limits.w_max);
        let reach = self.nav.subgoal_radius;
        let mut state = Vec::new();
        let mut next = Vec::new();
        let mut stored = 0u64;
        for (i, st) in trace.iter().enumerate() {
            let rel = st.pose.inverse_transform(goal);
            sub_features(&st.sectors, rel, st.twist, v_max, w_max, &mut state);
            let (np, ns, nt, nm) = match trace.get(i + 1) {
                Some(n) => (n.pose, n.sectors.as_slice(), n.twist, n.mask.as_slice()),
                None => (end, end_sectors, end_twist, end_mask),
            };
            let rel_next = np.inverse_transform(goal);
            sub_features(ns, rel_next, nt, v_max, w_max, &mut next);
            let last = i + 1 == trace.len() || rel_next.norm() <= reach;
            let (d0, d1) = (
                rel.norm(),
                if i + 1 == trace.len() {
                    0.0
                } else {
                    rel_next.norm()
                },
            );
            let mut r = -ic.step_cost + ic.progress_weight * (d0 - d1);
            if last {
                r += ic.reach_bonus;
            }
            if !r.is_finite() {
                break;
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
            stored += 1;
            if last {
                break;
            }
        }
        self.counters.hindsight_transitions += stored;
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

#[cfg(test)]
mod tests {
    use super::super::candidates::Candidate;
    use super::super::episode::TraceStep;
    use super::super::HdqnConfig;
    use super::*;
    use toponav_core::Vec2;
    use toponav_nav::{DwaConfig, TopoNavAgentConfig};

    fn step(x: f64, y: f64) -> TraceStep {
        TraceStep {
            sectors: vec![1.0; 24],
            pose: Pose2::new(x, y, 0.0),
            twist: Twist::ZERO,
            action: 0,
            mask: vec![true; 7],
        }
    }

    /// An option that drove to (3, 0), then circled back and stalled at
    /// (3, 0.2): relabelled, it reaches (3, 0.2) at its fourth decision
    /// and ends there; the circle after it is not stored.
    #[test]
    fn a_relabelled_option_ends_where_it_first_reaches_the_point() {
        let mut a = HdqnAgent::new(
            "t",
            HdqnConfig::default(),
            TopoNavAgentConfig::default(),
            DwaConfig::default(),
            1,
        )
        .unwrap();
        a.set_training(true);
        let trace: Vec<TraceStep> = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (3.5, 1.5),
        ]
        .iter()
        .map(|&(x, y)| step(x, y))
        .collect();
        let opt = ActiveOption {
            run: None,
            target: Candidate::goal(Vec2::new(9.0, 0.0)),
            started_s: 0.0,
            best_d: 0.0,
            best_since_s: 0.0,
            decisions: 6,
            timeout_s: 10.0,
            trace,
        };
        let end = Pose2::new(3.0, 0.2, 0.0);
        a.relabel_failed(&opt, end, &[1.0; 24], Twist::ZERO, &[true; 7]);
        // Decisions 0..=2 lead to (3, 0), within 0.6 m of the point.
        assert_eq!(a.counters.hindsight_transitions, 3);
        // Too short to teach anything: not relabelled at all.
        let mut short = opt.clone();
        short.trace.truncate(1);
        short.trace[0] = step(2.9, 0.2);
        a.relabel_failed(&short, end, &[1.0; 24], Twist::ZERO, &[true; 7]);
        assert_eq!(a.counters.hindsight_transitions, 3);
    }
}
