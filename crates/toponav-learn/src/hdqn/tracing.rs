//! Decision tracing ([`toponav_core::AgentTrace`]): with tracing on, each
//! meta decision records its candidate slots, their Q-values (the online
//! network's, computed again from the same state: a pure read) or
//! Algorithm 1's scores, and the slot chosen; each sub-controller decision
//! its primitive and the shield's mask. Nothing here touches a random
//! stream, a counter or a network, so an episode is the same with
//! tracing on or off.

use super::agent::HdqnAgent;
use super::candidates::Candidate;
use super::rules::MetaRule;
use toponav_core::{AgentTrace, CandidateView, MetaDecision, SubDecision, Twist, Vec2};

impl HdqnAgent {
    /// Records a meta decision among `cands` (slot `chosen`, at `t_s`),
    /// which ended an option with `previous_outcome`. `rule`: chosen by
    /// Algorithm 1 or an external policy (no Q-values shown).
    pub(super) fn trace_meta(
        &mut self,
        cands: &[Candidate],
        chosen: usize,
        previous_outcome: Option<bool>,
        t_s: f64,
        external: bool,
    ) {
        if self.trace.is_none() {
            return;
        }
        let q = (!external && self.cfg.meta_rule == MetaRule::Learned)
            .then(|| self.meta.q_values(&self.scratch.meta_state));
        let Some(tr) = self.trace.as_mut() else {
            return;
        };
        let index = tr.meta.as_ref().map_or(0, |m| m.index) + 1;
        tr.meta = Some(MetaDecision {
            index,
            time_s: t_s,
            candidates: cands
                .iter()
                .enumerate()
                .map(|(k, c)| CandidateView {
                    position: c.anchor,
                    category: c.category.as_str().to_string(),
                    q: q.as_ref().and_then(|q| q.get(k)).map(|&v| v as f64),
                    score: c.score,
                    novelty: c.novelty,
                    goal_directedness: c.goal_directedness,
                })
                .collect(),
            chosen,
            previous_outcome,
        });
    }

    /// Records a sub-controller decision: primitive `action` (`command`),
    /// under the shield's `allowed` mask, toward `target` (odom frame).
    pub(super) fn trace_sub(
        &mut self,
        action: usize,
        command: Twist,
        allowed: &[bool],
        target: Vec2,
    ) {
        let Some(tr) = self.trace.as_mut() else {
            return;
        };
        let index = tr.sub.as_ref().map_or(0, |s| s.index) + 1;
        tr.sub = Some(SubDecision {
            index,
            action,
            command,
            allowed: allowed.to_vec(),
            target,
        });
    }

    /// The trace with the reward sums of now (`None` while tracing is off).
    pub(super) fn current_trace(&self) -> Option<AgentTrace> {
        let mut t = self.trace.as_deref()?.clone();
        t.reward_terms = self.ep.shaper.sums().named();
        Some(t)
    }
}
