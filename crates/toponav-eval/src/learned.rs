//! The learned methods (`toponav`, its h-DQN ablations and `dqn`): which
//! h-DQN variant each one is, where its trained weights live, and how an
//! evaluation agent is built from them.
//!
//! | method | h-DQN variant | detector |
//! |---|---|---|
//! | `toponav` | hierarchy + map | CNN with CBAM |
//! | `toponav-grid` | hierarchy + map + occupancy grid (not in the paper) | CNN with CBAM |
//! | `toponav-no-attention` | hierarchy + map | CNN without CBAM |
//! | `toponav-no-map` | hierarchy, subgoals from current detections only | CNN with CBAM |
//! | `toponav-no-hierarchy` | flat DQN over the primitives, the same rewards | CNN with CBAM |
//! | `dqn` | flat DQN, extrinsic reward only | oracle (it ignores detections) |
//!
//! Every learned method drives through the DWA safety shield
//! (`hdqn.shield`, on by default, as on the paper's robot).

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::models::Models;
use crate::paths::resolve;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use toponav_learn::hdqn::{HdqnAgent, HdqnConfig};
use toponav_nav::{DwaConfig, TopoNavAgentConfig};

/// The learned methods ([`crate::methods::MethodSpec::learned`]), in
/// report order.
pub fn learned_methods() -> Vec<&'static str> {
    crate::methods::METHODS
        .iter()
        .filter(|m| m.learned)
        .map(|m| m.name)
        .collect()
}

/// Whether `method` is one of [`learned_methods`].
pub fn is_learned(method: &str) -> bool {
    crate::methods::spec(method).is_some_and(|m| m.learned)
}

/// The `[learned]` section: where the trained weights are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnedConfig {
    /// Folder holding one weights folder per method (`<dir>/<method>/`,
    /// as written by `toponav train` in `<out>/weights/`). A relative path
    /// is looked up in the working folder, then in the repository.
    /// Default: `assets/hdqn` (the shipped weights).
    pub dir: String,
    /// Per-method weights folders that replace `<dir>/<method>`, for
    /// example `toponav = "runs/train/weights"`.
    pub weights: BTreeMap<String, String>,
    /// `toponav eval` also evaluates the extra training seeds shipped in
    /// `<dir>/seeds/<method>/seed<N>/` on the same episodes and reports
    /// the spread across seeds (REPORT.md, `seeds.json`; see
    /// [`crate::report::seeds`]). Default: true.
    pub seed_spread: bool,
    /// Only these methods get the spread across seeds (`None`: every
    /// evaluated learned method with extra seeds). `toponav eval` without
    /// `--methods` sets `["toponav"]` when the file leaves it unset, so
    /// that the default evaluation stays under 15 minutes on 2 cores (with
    /// `toponav-no-hierarchy`'s two extra seeds too it took 16 min 42 s);
    /// `--methods toponav-no-hierarchy` reports that method's spread.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed_spread_methods: Option<Vec<String>>,
}

impl Default for LearnedConfig {
    fn default() -> Self {
        Self {
            dir: "assets/hdqn".into(),
            weights: BTreeMap::new(),
            seed_spread: true,
            seed_spread_methods: None,
        }
    }
}

impl LearnedConfig {
    /// The weights folder of `method`.
    pub fn weights_dir(&self, method: &str) -> PathBuf {
        match self.weights.get(method) {
            Some(p) => resolve(p),
            None => resolve(&self.dir).join(method),
        }
    }

    /// Checks the method names of `weights`.
    pub fn validate(&self) -> Result<(), EvalError> {
        if let Some(m) = self.weights.keys().find(|m| !is_learned(m)) {
            return Err(EvalError::Config {
                message: format!(
                    "learned.weights.{m}: not a learned method; learned methods: {}",
                    learned_methods().join(", ")
                ),
            });
        }
        Ok(())
    }
}

/// The h-DQN settings of `method`: `cfg.hdqn` with the variant flags the
/// method fixes ([`crate::methods::MethodSpec::hdqn`]). Errors for a
/// method not built on the h-DQN agent.
pub fn hdqn_config_for(method: &str, cfg: &TopoNavConfig) -> Result<HdqnConfig, EvalError> {
    let Some(variant) = crate::methods::spec(method).and_then(|m| m.hdqn) else {
        return Err(EvalError::NotLearned {
            method: method.to_string(),
            known: learned_methods().join(", "),
        });
    };
    let mut h = cfg.hdqn.clone();
    variant(&mut h);
    Ok(h)
}

/// Everything `method`'s agent is built from: its h-DQN settings, the
/// TopoNav settings as the simulator fixes them (with the CNN's
/// `IsNewNode` threshold for a CNN method) and the robot's DWA limits.
fn agent_settings(
    method: &str,
    cfg: &TopoNavConfig,
) -> Result<(HdqnConfig, TopoNavAgentConfig, DwaConfig), EvalError> {
    let h = hdqn_config_for(method, cfg)?;
    let mut t = cfg.toponav_for_sim();
    if crate::methods::detector_for(method) != crate::perception::DetectorChoice::Oracle {
        t.map.feature_threshold = cfg.perception.feature_threshold;
    }
    Ok((h, t, cfg.dwa_for_robot()))
}

/// `toponav-heuristic`: the h-DQN agent's map, candidates and option
/// rules with Algorithm 1 as its meta-policy and the DWA as its driver, so
/// it chooses among exactly the learned `toponav`'s slots; no network is
/// used (the untrained ones it holds are never evaluated), no learning.
pub fn heuristic_agent(cfg: &TopoNavConfig) -> Result<HdqnAgent, EvalError> {
    fresh_agent("toponav-heuristic", cfg, 0)
}

/// A fresh (untrained) h-DQN agent for `method`, seeded with `seed`.
pub fn fresh_agent(method: &str, cfg: &TopoNavConfig, seed: u64) -> Result<HdqnAgent, EvalError> {
    let (h, t, dwa) = agent_settings(method, cfg)?;
    HdqnAgent::new(method, h, t, dwa, seed).map_err(|e| EvalError::Method {
        method: method.to_string(),
        message: e.to_string(),
    })
}

/// The evaluation agent of `method`: greedy, with the trained weights
/// from [`LearnedConfig::weights_dir`] (loaded once per [`Models`]). A
/// missing folder or weights that do not fit the model are an
/// [`EvalError::Input`] naming the folder and saying how to get them.
pub fn trained_agent(
    method: &str,
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<HdqnAgent, EvalError> {
    let dir = cfg.learned.weights_dir(method);
    // Everything the agent is built from is part of the key: another
    // config (sim limits included) must not reuse an agent built for a
    // different one.
    let key = (
        method.to_string(),
        dir.clone(),
        serde_json::to_string(&agent_settings(method, cfg)?).unwrap_or_default(),
    );
    models.learned_agent(key, || load_trained(method, cfg, dir))
}

/// Builds `method`'s agent and loads its weights from `dir`.
fn load_trained(method: &str, cfg: &TopoNavConfig, dir: PathBuf) -> Result<HdqnAgent, EvalError> {
    let how = format!(
        "train them with `toponav train --method {method} --out DIR` and point \
         `[learned] weights.{method}` (or `[learned] dir`) at DIR/weights"
    );
    if !dir.is_dir() {
        return Err(EvalError::Input {
            path: dir,
            message: format!("no trained weights for `{method}` here; {how}"),
        });
    }
    let mut agent = fresh_agent(method, cfg, 0)?;
    agent
        .load_weights_only(&dir)
        .map_err(|e| EvalError::Input {
            path: dir.clone(),
            message: format!("{e} (weights of `{method}` that do not fit this model; {how})"),
        })?;
    agent.set_training(false);
    Ok(agent)
}
