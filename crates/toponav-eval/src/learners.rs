//! Learned methods and how to build them for training (`toponav train`):
//! each is a [`Learner`] — an agent that learns inside `act` while in
//! training mode and can save and load its state. The h-DQN agent is one
//! itself.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::train::Learner;
use std::path::Path;
use toponav_core::Observation;
use toponav_learn::hdqn::HdqnAgent;
use toponav_learn::LearnError;

/// Methods `toponav train` can train ([`crate::learned::learned_methods`]).
pub fn learnable_methods() -> Vec<&'static str> {
    crate::learned::learned_methods()
}

/// The h-DQN agent is the learner of every learned method.
impl Learner for HdqnAgent {
    fn set_training(&mut self, on: bool) {
        HdqnAgent::set_training(self, on)
    }
    fn stats(&self) -> serde_json::Value {
        serde_json::to_value(HdqnAgent::stats(self)).unwrap_or_default()
    }
    fn save(&self, dir: &Path, with_replay: bool) -> Result<(), LearnError> {
        HdqnAgent::save(self, dir, with_replay)
    }
    fn load(&mut self, dir: &Path) -> Result<(), LearnError> {
        HdqnAgent::load(self, dir)
    }
    fn init_weights(&mut self, dir: &Path) -> Result<(), LearnError> {
        self.load_weights_only(dir)
    }
    fn set_probe(&mut self, on: bool) -> bool {
        HdqnAgent::set_probe(self, on);
        true
    }
    fn end_episode(&mut self, final_obs: Option<&Observation>, reached_goal: bool) {
        HdqnAgent::end_episode(self, final_obs, Some(reached_goal))
    }
}

/// Builds the learner for `method` with fresh networks from `seed`.
pub fn make_learner(
    method: &str,
    cfg: &TopoNavConfig,
    seed: u64,
) -> Result<Box<dyn Learner>, EvalError> {
    let a: HdqnAgent = crate::learned::fresh_agent(method, cfg, seed)?;
    Ok(Box::new(a))
}
