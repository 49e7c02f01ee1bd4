//! The resolved TopoNav configuration: one typed section per component.

mod teach;

pub use teach::TeachConfig;

use crate::error::EvalError;
use serde::{Deserialize, Serialize};
use std::path::Path;
use toponav_nav::{DwaConfig, TopoNavAgentConfig};
use toponav_sim::SimConfig;

/// Everything a run or evaluation is configured by (`--config FILE.toml`).
/// Unknown keys are rejected; missing keys take their documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TopoNavConfig {
    /// Simulator: robot, sensors, episodes, scenarios.
    pub sim: SimConfig,
    /// Dynamic Window Approach (the `dwa` method and TopoNav's local controller).
    pub dwa: DwaConfig,
    /// Critic weights of the `dwa` method alone (`None`: `[dwa.weights]`);
    /// every other method's local controller keeps `[dwa.weights]`. Ours:
    /// `[dwa.weights]` with `obstacle = 0.2`, tuned on validation seeds
    /// (`configs/tuning/dwa_method.toml`, the same budget as every
    /// method's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dwa_method: Option<toponav_nav::dwa::CriticWeights>,
    /// TopoNav: Algorithms 1 and 2, the topological map, the reward structure.
    pub toponav: TopoNavAgentConfig,
    /// Landmark detection: the learned detector's weights and camera.
    pub perception: crate::perception::PerceptionConfig,
    /// The learned h-DQN (meta-controller, sub-controller, shield).
    pub hdqn: toponav_learn::hdqn::HdqnConfig,
    /// The `frontier` and `frontier-nearest` baselines (Yamauchi's frontier
    /// exploration with DWA; `frontier-nearest` ignores `w_goal`).
    pub frontier: toponav_nav::FrontierConfig,
    /// The `topomap` baseline (Bloechliger et al. 2018: free-space clusters
    /// with portals, A* over them).
    pub topomap: toponav_nav::TopomapConfig,
    /// Where the learned methods' trained weights are.
    pub learned: crate::learned::LearnedConfig,
    /// The experience-based baselines (`placenav`, `ving`, `ltvn`).
    pub experience: toponav_nav::ExperienceConfig,
    /// The prior-experience budget: one teach traversal per world.
    pub teach: TeachConfig,
}

/// `[dwa]` keys that were the robot's limits until they became one struct
/// (`[sim.robot]`), with the key that replaces each.
const MOVED_DWA_KEYS: [(&str, &str); 7] = [
    ("v_max", "v_max"),
    ("v_min", "v_reverse_max"),
    ("w_max", "w_max"),
    ("acc_v", "acc_v"),
    ("acc_w", "acc_w"),
    ("robot_radius", "radius"),
    ("dt", "dt"),
];

/// Adds where a robot limit is set to the error for a `[dwa]` key that
/// names one.
fn with_limits_hint(message: String) -> String {
    for (old, new) in MOVED_DWA_KEYS {
        if message.contains(&format!("field `dwa.{old}`")) {
            return format!(
                "{message}; the robot's limits are set once, for the simulator and every planner: \
                 `sim.robot.{new}`"
            );
        }
    }
    message
}

/// A configuration error whose message names the field.
fn config_error(message: impl ToString) -> EvalError {
    EvalError::Config {
        message: message.to_string(),
    }
}

/// The `dwa` method's obstacle weight (`configs/tuning/dwa_method.toml`).
pub const DWA_METHOD_OBSTACLE: f64 = 0.2;

impl Default for TopoNavConfig {
    fn default() -> Self {
        Self {
            sim: SimConfig::default(),
            dwa: DwaConfig::default(),
            dwa_method: Some(toponav_nav::dwa::CriticWeights {
                obstacle: DWA_METHOD_OBSTACLE,
                ..toponav_nav::dwa::CriticWeights::default()
            }),
            toponav: TopoNavAgentConfig::default(),
            perception: Default::default(),
            hdqn: Default::default(),
            frontier: Default::default(),
            topomap: Default::default(),
            learned: Default::default(),
            experience: Default::default(),
            teach: Default::default(),
        }
    }
}

impl TopoNavConfig {
    /// Reads and validates a TOML file; errors name the file and the field.
    pub fn load(path: &Path) -> Result<Self, EvalError> {
        let text =
            toponav_core::fsutil::read_regular_string(path, toponav_core::fsutil::MAX_TEXT_BYTES)
                .map_err(|e| EvalError::Input {
                path: path.to_path_buf(),
                message: format!("cannot read: {e}"),
            })?;
        let cfg: TopoNavConfig =
            toponav_core::parse::from_toml(&text).map_err(|message| EvalError::Input {
                path: path.to_path_buf(),
                message: with_limits_hint(message),
            })?;
        cfg.validate().map_err(|e| EvalError::Input {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(cfg)
    }

    /// Checks every section.
    pub fn validate(&self) -> Result<(), EvalError> {
        self.sim.validate().map_err(config_error)?;
        // With the robot's limits: the braking check of `dwa.sim_time` is
        // about this robot.
        self.dwa_for_robot()
            .validate()
            .map_err(|e| config_error(format!("dwa: {e}")))?;
        if let Some(w) = self.dwa_method {
            DwaConfig {
                weights: w,
                ..self.dwa_for_robot()
            }
            .validate()
            .map_err(|e| {
                let toponav_nav::NavError::InvalidConfig { field, message } = e;
                let field = field.trim_start_matches("weights.");
                config_error(format!("field `dwa_method.{field}`: {message}"))
            })?;
        }
        self.perception.validate()?;
        self.frontier
            .validate()
            .map_err(|e| config_error(format!("frontier: {e}")))?;
        self.hdqn.validate().map_err(config_error)?;
        self.learned.validate()?;
        self.topomap
            .validate()
            .map_err(|e| config_error(format!("topomap: {e}")))?;
        self.experience.validate().map_err(config_error)?;
        self.teach.validate()?;
        Ok(())
    }

    /// The TopoNav configuration with what the simulator config fixes: the
    /// detection range and the arena area (`A_total` of `r_ep`).
    pub fn toponav_for_sim(&self) -> TopoNavAgentConfig {
        let mut t = self.toponav.clone();
        t.detection_range = self.sim.oracle.max_range;
        t.map.feature_len = self.sim.oracle.feature_len;
        t.area_total_m2 = self.sim.scenario.size * self.sim.scenario.size;
        t
    }

    /// The `dwa` method's DWA: [`TopoNavConfig::dwa_for_robot`] with the
    /// method's own critic weights (`dwa_method`) when set.
    pub fn dwa_method_for_robot(&self) -> DwaConfig {
        let mut d = self.dwa_for_robot();
        if let Some(w) = self.dwa_method {
            d.weights = w;
        }
        d
    }

    /// The DWA configuration with the robot's limits from the simulator config
    /// (one robot, one set of limits).
    pub fn dwa_for_robot(&self) -> DwaConfig {
        DwaConfig {
            limits: self.sim.robot.limits,
            ..self.dwa.clone()
        }
    }
}
