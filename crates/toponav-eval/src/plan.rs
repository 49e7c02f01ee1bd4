//! What an evaluation runs: the scenarios' sources of worlds, the methods,
//! the number of episodes and the first seed. The evaluator
//! ([`crate::evaluate`]) runs a plan; the journal ([`crate::journal`])
//! fingerprints it, so a resumed run is the same run.

use serde::Serialize;
use std::sync::Arc;
use toponav_sim::world::World;
use toponav_sim::Scenario;

/// Where the worlds of a scenario come from.
#[derive(Debug, Clone)]
pub enum ScenarioSource {
    /// A built-in generator; world `w` uses seed `base_seed + w`.
    Builtin(Scenario),
    /// One fixed world (a ROS map or a TOML world file); episodes cycle through its pairs.
    Fixed {
        /// Label in results (`map:NAME` or `world:NAME`).
        label: String,
        /// The world, with its pairs.
        world: Arc<World>,
        /// Seed the world was built from (landmark placement, pair sampling).
        seed: u64,
    },
    /// A fixed list of worlds (a benchmark's), each with the same number of
    /// pairs; episode `k` is pair `k % pairs` of world `k / pairs`.
    Set {
        /// Label in results (`barn`).
        label: String,
        /// (world seed, world) in plan order; the seed seeds the episodes'
        /// noise ([`crate::runner::episode_seed`]) and teach traversals.
        worlds: Vec<(u64, Arc<World>)>,
    },
}

impl ScenarioSource {
    /// Label used in results.
    pub fn label(&self) -> String {
        match self {
            ScenarioSource::Builtin(s) => s.name().to_string(),
            ScenarioSource::Fixed { label, .. } => label.clone(),
            ScenarioSource::Set { label, .. } => label.clone(),
        }
    }

    /// Start/goal pairs per world of a [`ScenarioSource::Set`] (that of its
    /// first world; 1 for an empty set), `None` for the other sources.
    pub fn set_pairs(&self) -> Option<usize> {
        match self {
            ScenarioSource::Set { worlds, .. } => {
                Some(worlds.first().map_or(1, |w| w.1.pairs.len().max(1)))
            }
            _ => None,
        }
    }
}

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalPlan {
    /// Scenarios, in report order.
    pub scenarios: Vec<ScenarioSource>,
    /// Method names, in report order.
    pub methods: Vec<String>,
    /// Episodes per (scenario, method).
    pub episodes: usize,
    /// First world seed.
    pub seed: u64,
}

/// The plan as recorded in `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PlanRecord {
    /// Scenario labels.
    pub scenarios: Vec<String>,
    /// Methods.
    pub methods: Vec<String>,
    /// Episodes per (scenario, method).
    pub episodes: usize,
    /// First world seed.
    pub seed: u64,
}

impl EvalPlan {
    /// The scenarios' labels, in report order (the `scenario` of records
    /// and rows).
    pub fn labels(&self) -> Vec<String> {
        self.scenarios.iter().map(|s| s.label()).collect()
    }

    /// The serialisable summary.
    pub fn record(&self) -> PlanRecord {
        PlanRecord {
            scenarios: self.labels(),
            methods: self.methods.clone(),
            episodes: self.episodes,
            seed: self.seed,
        }
    }
}
