//! Probe mode: the sub-controller alone, driving each episode straight to
//! the episode's goal as one option, with no meta-controller and no
//! learning. The training loop scores it on fixed probe targets at every
//! validation round (`toponav_eval::probes`), so that the sub-controller's
//! quality is visible apart from the meta-controller's: a hierarchical run
//! whose validation falls while its probes hold has a meta-controller
//! problem, and the other way round.
//!
//! Probes leave no trace: entering probe mode saves what a greedy episode
//! changes (the counters, which also seed the next episode's exploration
//! RNG, the exploration RNG itself and the training flag) and leaving it
//! restores them, so a run trains to the same bytes with probes or
//! without.

use super::agent::HdqnAgent;
use super::stats::Counters;
use rand_chacha::ChaCha8Rng;

/// What probe mode restores when it ends.
#[derive(Debug, Clone)]
pub struct ProbeSaved {
    counters: Counters,
    explore_rng: ChaCha8Rng,
    training: bool,
}

impl HdqnAgent {
    /// Enters (`true`) or leaves (`false`) probe mode (see the module
    /// documentation). Entering ends the current episode and turns
    /// training off; leaving ends the last probe episode and restores the
    /// counters, the exploration RNG and the training flag as they were on
    /// entry. Repeating the current mode does nothing. For the flat
    /// variants probe mode is their usual driving (they have no
    /// meta-controller), greedy.
    pub fn set_probe(&mut self, on: bool) {
        if on == self.probe.is_some() {
            return;
        }
        self.end_episode(None, None);
        if on {
            self.probe = Some(Box::new(ProbeSaved {
                counters: self.counters.clone(),
                explore_rng: self.explore_rng.clone(),
                training: self.training,
            }));
            self.training = false;
        } else if let Some(saved) = self.probe.take() {
            self.counters = saved.counters;
            self.explore_rng = saved.explore_rng;
            self.training = saved.training;
        }
    }

    /// Whether probe mode is on.
    pub fn probing(&self) -> bool {
        self.probe.is_some()
    }
}
