//! What an environment is made of, checked once when it is created: the
//! level handed to Python, the learned method whose weights run the other
//! level, the configuration, and where worlds come from.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use toponav_core::{Pose2, Vec2};
use toponav_eval::learned::{hdqn_config_for, trained_agent};
use toponav_eval::methods::detector_for;
use toponav_eval::perception::DetectorChoice;
use toponav_eval::TopoNavConfig;
use toponav_learn::hdqn::features::{meta_global_dim, meta_slot_dim, sub_state_dim};
use toponav_learn::hdqn::{HdqnAgent, Level};
use toponav_sim::Scenario;

/// Where the worlds of an environment come from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A built-in generator; each world seed gives a world.
    Scenario(Scenario),
    /// A ROS map_server map (YAML + PGM); each world seed places landmarks
    /// and samples start/goal pairs, unless `pairs` fixes them.
    Map {
        /// The map's YAML file.
        yaml: PathBuf,
        /// Start/goal pairs, map frame (metres, radians); empty = sampled.
        pairs: Vec<(Pose2, Vec2)>,
    },
}

/// An environment's fixed settings.
#[derive(Debug, Clone)]
pub struct EnvSpec {
    /// The level the caller decides.
    pub level: Level,
    /// The learned method whose trained weights make the other level's
    /// decisions (and whose detector is plugged in).
    pub method: String,
    /// Everything else (simulator, robot, TopoNav, h-DQN, perception).
    pub config: TopoNavConfig,
    /// Where worlds come from.
    pub source: Source,
    /// Longer side of the pictures each decision carries, pixels (`None`:
    /// no pictures).
    pub render_px: Option<u32>,
    /// The landmark detector plugged into the simulator: the method's own
    /// (the CNN with CBAM for `toponav`), or the simulator's noisy
    /// ground-truth oracle when asked for (a prototyping fast path, not
    /// deployable: a robot has no oracle).
    pub detector: DetectorChoice,
    /// The detector model and trained weights, loaded once for every
    /// copy of this environment.
    pub models: Arc<toponav_eval::Models>,
}

/// The name of a detector choice, as `describe()` gives it.
pub fn detector_name(d: DetectorChoice) -> &'static str {
    match d {
        DetectorChoice::Oracle => "oracle",
        DetectorChoice::Cnn => "cnn",
        DetectorChoice::CnnNoAttention => "cnn-no-attention",
    }
}

/// Parses the level name.
pub fn parse_level(s: &str) -> Result<Level, String> {
    match s {
        "sub" | "low" => Ok(Level::Sub),
        "meta" | "high" => Ok(Level::Meta),
        _ => Err(format!(
            "level `{s}`: expected `low` (sub-controller, motion primitives) or `high` \
             (meta-controller, subgoal slots)"
        )),
    }
}

impl EnvSpec {
    /// Builds and checks a spec. `config`: a TOML file like `toponav
    /// eval --config`'s (defaults when `None`); `size`: world side, metres.
    pub fn new(
        level: Level,
        method: &str,
        config: Option<&Path>,
        size: Option<f64>,
        source: Source,
    ) -> Result<EnvSpec, String> {
        let mut cfg = match config {
            Some(p) => TopoNavConfig::load(p).map_err(|e| e.to_string())?,
            None => TopoNavConfig::default(),
        };
        if let Some(s) = size {
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("size: {s} is not a positive number of metres"));
            }
            cfg.sim.scenario.size = s;
        }
        cfg.validate().map_err(|e| e.to_string())?;
        let h = hdqn_config_for(method, &cfg).map_err(|e| e.to_string())?;
        if level == Level::Meta && !h.hierarchy {
            return Err(format!(
                "method `{method}` has no meta-controller (a flat DQN); the high-level \
                 environment needs toponav, toponav-no-map or toponav-no-attention"
            ));
        }
        if let Source::Map { yaml, .. } = &source {
            if !yaml.is_file() {
                return Err(format!("{}: no such map file", yaml.display()));
            }
        }
        Ok(EnvSpec {
            level,
            method: method.to_string(),
            config: cfg,
            source,
            render_px: None,
            detector: detector_for(method),
            models: Arc::default(),
        })
    }

    /// Sets the detector from the Python argument: `None` keeps the
    /// method's own, `"oracle"` plugs the simulator's oracle.
    pub fn with_detector(mut self, detector: Option<&str>) -> Result<EnvSpec, String> {
        match detector {
            None => {}
            Some("oracle") => self.detector = DetectorChoice::Oracle,
            Some(d) => {
                return Err(format!(
                    "detector `{d}`: expected None (the method's own, `{}`) or \
                     \"oracle\" (ground truth with noise; fast, not deployable)",
                    detector_name(detector_for(&self.method))
                ))
            }
        }
        Ok(self)
    }

    /// The agent with the method's trained weights (greedy), named after
    /// the method.
    pub fn agent(&self) -> Result<HdqnAgent, String> {
        trained_agent(&self.method, &self.config, &self.models).map_err(|e| e.to_string())
    }

    /// Dimensions of the level's state vector: `(total, parts)` where the
    /// parts are the sub state's scan sectors, subgoal block and velocity
    /// block, or the meta state's global block and per-slot block.
    pub fn dims(&self) -> (usize, Vec<usize>) {
        let h = &self.config.hdqn;
        match self.level {
            Level::Sub => (sub_state_dim(h), vec![h.scan_sectors, 4, 2]),
            Level::Meta => {
                let (g, s) = (meta_global_dim(h), meta_slot_dim(h));
                (g + h.max_candidates * s, vec![g, s])
            }
        }
    }

    /// Number of actions: primitives, or candidate slots.
    pub fn n_actions(&self) -> usize {
        match self.level {
            Level::Sub => self.config.hdqn.primitives.len(),
            Level::Meta => self.config.hdqn.max_candidates,
        }
    }

    /// Shared handle.
    pub fn shared(self) -> Arc<EnvSpec> {
        Arc::new(self)
    }
}
