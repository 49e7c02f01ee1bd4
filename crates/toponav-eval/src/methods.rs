//! The method registry: contract names and how to build each agent.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use toponav_core::Agent;
use toponav_nav::{
    DwaAgent, FrontierAgent, LtvnAgent, PlaceNavAgent, TopoNavAgent, TopomapAgent, VingAgent,
};

/// Every method name of the contract (DESIGN.md), implemented or not.
pub const CONTRACT_METHODS: [&str; 12] = [
    "toponav",
    "toponav-heuristic",
    "toponav-no-map",
    "toponav-no-hierarchy",
    "toponav-no-attention",
    "placenav",
    "topomap",
    "ving",
    "ltvn",
    "dwa",
    "frontier",
    "dqn",
];

/// Methods implemented in this build, in report order.
pub fn available_methods() -> Vec<&'static str> {
    vec![
        "toponav",
        "toponav-no-map",
        "toponav-no-hierarchy",
        "toponav-no-attention",
        "toponav-heuristic",
        "placenav",
        "topomap",
        "ving",
        "ltvn",
        "dwa",
        "frontier",
        "dqn",
    ]
}

/// Builds the agent for a method name (plug its detector into the env
/// with [`crate::perception::PerceptionConfig::plug`]).
pub fn make_agent(name: &str, cfg: &TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> {
    match name {
        "dwa" => Ok(Box::new(
            DwaAgent::new(cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("dwa: {e}")))?,
        )),
        "topomap" => Ok(Box::new(
            TopomapAgent::new(cfg.topomap.clone(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("topomap: {e}")))?,
        )),
        "frontier" => Ok(Box::new(
            FrontierAgent::new(cfg.frontier.clone(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("frontier: {e}")))?,
        )),
        "placenav" => Ok(Box::new(
            PlaceNavAgent::new(cfg.experience.clone(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("placenav: {e}")))?,
        )),
        "ving" => Ok(Box::new(
            VingAgent::new(cfg.experience.clone(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("ving: {e}")))?,
        )),
        "ltvn" => Ok(Box::new(
            LtvnAgent::new(cfg.experience.clone(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("ltvn: {e}")))?,
        )),
        "toponav-heuristic" => Ok(Box::new(
            TopoNavAgent::new(name, cfg.toponav_for_sim(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("toponav: {e}")))?,
        )),
        // The learned h-DQN methods, with their shipped (or configured)
        // weights; see `crate::learned`.
        n if crate::learned::is_learned(n) => Ok(Box::new(crate::learned::trained_agent(n, cfg)?)),
        n if CONTRACT_METHODS.contains(&n) => Err(EvalError::Invalid(format!(
            "method `{n}` is part of the plan but not implemented in this build yet; available: {}",
            available_methods().join(", ")
        ))),
        n => Err(EvalError::Invalid(format!(
            "unknown method `{n}`; known methods: {}",
            CONTRACT_METHODS.join(", ")
        ))),
    }
}
