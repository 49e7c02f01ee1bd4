//! The methods: the built-in table ([`table`]: contract names, detectors,
//! h-DQN variants, builders), [`make_agent`] over it, and the registry a
//! user's own methods join ([`MethodRegistry`]).

mod build;
mod renamed;
pub mod table;

pub use renamed::Renamed;
pub use table::{spec, MethodSpec, METHODS};

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::models::Models;
use crate::perception::{DetectorChoice, PerceptionConfig};
use toponav_core::Agent;
use toponav_sim::Env;

/// Which detector each built-in method uses
/// ([`crate::methods::MethodSpec::detector`]); the oracle for any other
/// name.
pub fn detector_for(method: &str) -> DetectorChoice {
    spec(method).map_or(DetectorChoice::Oracle, |m| m.detector)
}

impl PerceptionConfig {
    /// Plugs the detector `method` uses into `env` (nothing for the oracle).
    pub fn plug(&self, env: &mut Env, method: &str, models: &Models) -> Result<(), EvalError> {
        self.plug_choice(env, detector_for(method), models)
    }
}

/// Whether `name` is a built-in method's.
pub fn is_contract_method(name: &str) -> bool {
    spec(name).is_some()
}

/// Implemented methods that a plain `toponav eval` leaves out (they run
/// when named with `--methods`; [`MethodSpec::default_plan`]):
/// `frontier-nearest`, Yamauchi's own rule beside the goal-directed
/// `frontier`, is not a Table I row; nor is `toponav-alg2`, the earlier
/// reading of Algorithm 2 with its own candidates; nor are `toponav-grid`
/// and `toponav-grid-heuristic`, the occupancy-grid variant (a deviation
/// from the paper) and its Algorithm 1 twin, which would push the default
/// run past 15 minutes on 2 cores (run them with `--methods`; REPORT.md's
/// grid section says how); nor are `ving-ridge` and `ltvn-ridge`, `ving`
/// and `ltvn` with the ridge head fitted on each world's tour in place of
/// the learned temporal-distance network (the component ablation); nor is
/// `placenav-features`, `placenav` recognising places by the LiDAR ring key
/// and the detector's features instead of its learned place descriptor
/// (that component's ablation).
pub fn opt_in_methods() -> Vec<&'static str> {
    METHODS
        .iter()
        .filter(|m| !m.default_plan)
        .map(|m| m.name)
        .collect()
}

/// Every built-in method: the contract's names (what `--methods`,
/// `results.json` and REPORT.md use), all implemented, in report order;
/// the names of [`METHODS`].
pub fn available_methods() -> Vec<&'static str> {
    METHODS.iter().map(|m| m.name).collect()
}

/// The methods a run evaluates when none are named: the implemented ones
/// but the opt-in ones ([`opt_in_methods`]), in report order.
pub fn default_methods() -> Vec<&'static str> {
    METHODS
        .iter()
        .filter(|m| m.default_plan)
        .map(|m| m.name)
        .collect()
}

/// Builds the agent for a method name, with the weights and models it
/// needs from `models` (loaded there once; plug its detector into the env
/// with [`crate::perception::PerceptionConfig::plug`]).
pub fn make_agent(
    name: &str,
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    match spec(name) {
        Some(m) => (m.build)(name, cfg, models),
        None => Err(EvalError::UnknownMethod {
            name: name.to_string(),
            known: available_methods().join(", "),
        }),
    }
}

/// Builds one method's agent from the resolved configuration.
pub type AgentFactory = dyn Fn(&TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> + Send + Sync;

/// The methods a run can evaluate: the built-in ones ([`make_agent`]) plus
/// any a user registers, so that a method of your own runs through the same
/// harness ([`crate::evaluate::run_plan_with`]), the same episodes, seeds
/// and metrics, and lands in the same `results.json` / `REPORT.md`
/// ([`crate::aggregate_all`], [`crate::report::render_report`]) beside the
/// built-in rows.
///
/// ```no_run
/// use toponav_eval::evaluate::{run_plan_with, EvalPlan, RunOptions, ScenarioSource};
/// use toponav_eval::{MethodRegistry, TopoNavConfig};
/// # fn my_agent() -> Box<dyn toponav_core::Agent> { unimplemented!() }
/// # fn main() -> Result<(), toponav_eval::EvalError> {
/// let mut methods = MethodRegistry::new();
/// // The agent's `Agent::name` returns "mine".
/// methods.register("mine", |_cfg| Ok(my_agent()))?;
/// let plan = EvalPlan {
///     scenarios: vec![ScenarioSource::Builtin(toponav_sim::Scenario::Open)],
///     methods: vec!["mine".into(), "dwa".into()],
///     episodes: 10,
///     seed: 2_000_000,
/// };
/// let opts = RunOptions { methods: Some(&methods), ..RunOptions::default() };
/// let records = run_plan_with(&plan, &TopoNavConfig::default(), 2, &|_, _| {}, opts)?;
/// # Ok(()) }
/// ```
///
/// A complete example: `cargo run --release -p toponav-eval --example
/// custom_method`. Registered methods get the simulator's oracle landmark
/// detector in `Observation::detections` unless registered with another
/// ([`MethodRegistry::register_with_detector`]; built-in methods use the
/// one [`detector_for`] names), and a
/// teach traversal and lifelong episodes if their agent asks for them
/// ([`Agent::needs_experience`], [`Agent::lifelong`]).
#[derive(Default)]
pub struct MethodRegistry {
    custom: Vec<(String, DetectorChoice, Box<AgentFactory>)>,
}

impl std::fmt::Debug for MethodRegistry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MethodRegistry")
            .field("custom", &self.custom_names())
            .finish()
    }
}

impl MethodRegistry {
    /// The built-in methods only.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds method `name`, built by `factory` for each task of a run (one
    /// agent per episode, or per world for a lifelong agent). The name is
    /// the method's row in the results and must be what the agent's
    /// [`Agent::name`] returns; it may not be a contract name
    /// ([`available_methods`]) or one registered already, and is made of
    /// ASCII letters, digits, `-`, `_` and `.` (it goes into CSV lines and
    /// file names).
    pub fn register<F>(&mut self, name: impl Into<String>, factory: F) -> Result<(), EvalError>
    where
        F: Fn(&TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> + Send + Sync + 'static,
    {
        self.register_with_detector(name, DetectorChoice::Oracle, factory)
    }

    /// [`MethodRegistry::register`] with the landmark detector plugged into
    /// the method's environment (for example [`DetectorChoice::Cnn`] for a
    /// policy that replaces one level of `toponav`, so it sees the same
    /// detections as `toponav`).
    pub fn register_with_detector<F>(
        &mut self,
        name: impl Into<String>,
        detector: DetectorChoice,
        factory: F,
    ) -> Result<(), EvalError>
    where
        F: Fn(&TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> + Send + Sync + 'static,
    {
        let name = name.into();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(EvalError::Registration {
                message: format!(
                    "method name `{name}`: use ASCII letters, digits, `-`, `_` and `.`"
                ),
            });
        }
        if is_contract_method(&name) || self.is_custom(&name) {
            return Err(EvalError::Registration {
                message: format!("method name `{name}` is taken; pick another"),
            });
        }
        self.custom.push((name, detector, Box::new(factory)));
        Ok(())
    }

    /// Whether `name` was registered here.
    pub fn is_custom(&self, name: &str) -> bool {
        self.custom.iter().any(|(n, _, _)| n == name)
    }

    /// The registered names, in registration order.
    pub fn custom_names(&self) -> Vec<&str> {
        self.custom.iter().map(|(n, _, _)| n.as_str()).collect()
    }

    /// The detector plugged for `name`: a registered method's own, else
    /// the built-in choice ([`detector_for`]).
    pub fn detector(&self, name: &str) -> DetectorChoice {
        self.custom
            .iter()
            .find(|(n, _, _)| n == name)
            .map_or_else(|| detector_for(name), |(_, d, _)| *d)
    }

    /// Builds the agent for `name`: a registered method, else a built-in
    /// one ([`make_agent`]).
    pub fn make(
        &self,
        name: &str,
        cfg: &TopoNavConfig,
        models: &Models,
    ) -> Result<Box<dyn Agent>, EvalError> {
        let Some((_, _, factory)) = self.custom.iter().find(|(n, _, _)| n == name) else {
            return make_agent(name, cfg, models);
        };
        let agent = factory(cfg)?;
        if agent.name() != name {
            return Err(EvalError::Registration {
                message: format!(
                    "method `{name}`: its agent calls itself `{}`; `Agent::name` must return \
                     the registered name",
                    agent.name()
                ),
            });
        }
        Ok(agent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_plan_is_every_available_method_but_the_opt_in_ones() {
        // The plain `toponav eval` plan as it was before `frontier-nearest`.
        let before = [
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
        ];
        assert_eq!(default_methods(), before);
        for m in opt_in_methods() {
            assert!(available_methods().contains(&m), "{m}");
        }
        let mut names = available_methods();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), METHODS.len(), "a name twice in the table");
    }

    #[test]
    fn every_entry_builds_an_agent_under_its_name() {
        let cfg = TopoNavConfig::default();
        for m in METHODS {
            let a = make_agent(m.name, &cfg, &crate::Models::new())
                .unwrap_or_else(|e| panic!("{}: {e}", m.name));
            assert_eq!(a.name(), m.name);
            assert!(
                !m.learned || m.hdqn.is_some(),
                "{}: learned needs an h-DQN",
                m.name
            );
        }
        assert_eq!(detector_for("my-own"), DetectorChoice::Oracle);
        assert!(make_agent("my-own", &cfg, &crate::Models::new()).is_err());
    }

    #[test]
    fn the_table_keeps_each_methods_detector_and_training() {
        // Written out independently of the table: which methods see the
        // CNN (with or without CBAM) and which are trained.
        let cnn = [
            "toponav",
            "toponav-no-map",
            "toponav-no-hierarchy",
            "toponav-heuristic",
            "toponav-grid",
            "toponav-grid-heuristic",
            "placenav",
            "placenav-features",
            "ving",
            "ltvn",
            "ving-ridge",
            "ltvn-ridge",
        ];
        for m in METHODS {
            let want = match m.name {
                "toponav-no-attention" => DetectorChoice::CnnNoAttention,
                n if cnn.contains(&n) => DetectorChoice::Cnn,
                _ => DetectorChoice::Oracle,
            };
            assert_eq!(detector_for(m.name), want, "{}", m.name);
        }
        let mut learned = crate::learned::learned_methods();
        learned.sort_unstable();
        assert_eq!(
            learned,
            [
                "dqn",
                "toponav",
                "toponav-grid",
                "toponav-no-attention",
                "toponav-no-hierarchy",
                "toponav-no-map"
            ]
        );
    }

    #[test]
    fn frontier_nearest_is_built_under_its_name() {
        let cfg = TopoNavConfig::default();
        for m in ["frontier", "frontier-nearest"] {
            let a = make_agent(m, &cfg, &crate::Models::new()).unwrap();
            assert_eq!(a.name(), m);
            assert_eq!(detector_for(m), DetectorChoice::Oracle);
        }
        assert!(make_agent("frontier-farthest", &cfg, &crate::Models::new()).is_err());
    }
}
