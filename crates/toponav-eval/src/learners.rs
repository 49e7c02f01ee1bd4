//! Learned methods and how to build them for training (`toponav train`):
//! each is a [`Learner`] — an agent that learns inside `act` while in
//! training mode and can save and load its state.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::train::Learner;
use std::path::Path;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Observation, Twist};
use toponav_learn::hdqn::HdqnAgent;

/// Methods `toponav train` can train ([`crate::learned::LEARNED_METHODS`]).
pub fn learnable_methods() -> Vec<&'static str> {
    crate::learned::LEARNED_METHODS.to_vec()
}

/// The h-DQN agent behind the [`Learner`] seam.
pub struct HdqnLearner(pub HdqnAgent);

impl Agent for HdqnLearner {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn reset(&mut self, start: &EpisodeStart) {
        self.0.reset(start)
    }
    fn act(&mut self, obs: &Observation) -> Twist {
        self.0.act(obs)
    }
    fn accepts_prior_map(&self) -> bool {
        self.0.accepts_prior_map()
    }
    fn set_prior_map(&mut self, topomap_json: &str) -> Result<(), String> {
        self.0.set_prior_map(topomap_json)
    }
    fn summary(&self) -> AgentSummary {
        self.0.summary()
    }
    fn set_tracing(&mut self, on: bool) {
        self.0.set_tracing(on)
    }
    fn trace(&self) -> Option<toponav_core::AgentTrace> {
        self.0.trace()
    }
}

impl Learner for HdqnLearner {
    fn set_training(&mut self, on: bool) {
        self.0.set_training(on)
    }
    fn stats(&self) -> serde_json::Value {
        serde_json::to_value(self.0.stats()).unwrap_or_default()
    }
    fn save(&self, dir: &Path, with_replay: bool) -> Result<(), String> {
        self.0.save(dir, with_replay).map_err(|e| e.to_string())
    }
    fn load(&mut self, dir: &Path) -> Result<(), String> {
        self.0.load(dir).map_err(|e| e.to_string())
    }
    fn init_weights(&mut self, dir: &Path) -> Result<(), String> {
        self.0.load_weights_only(dir).map_err(|e| e.to_string())
    }
    fn set_probe(&mut self, on: bool) -> bool {
        self.0.set_probe(on);
        true
    }
    fn end_episode(&mut self, final_obs: Option<&Observation>, reached_goal: bool) {
        self.0.end_episode(final_obs, Some(reached_goal))
    }
}

/// Builds the learner for `method` with fresh networks from `seed`.
pub fn make_learner(
    method: &str,
    cfg: &TopoNavConfig,
    seed: u64,
) -> Result<Box<dyn Learner>, EvalError> {
    let a: HdqnAgent = crate::learned::fresh_agent(method, cfg, seed)?;
    Ok(Box::new(HdqnLearner(a)))
}
