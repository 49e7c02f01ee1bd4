//! The method registry: contract names and how to build each agent.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::perception::{detector_for, DetectorChoice};
use toponav_core::Agent;
use toponav_nav::{
    DwaAgent, FrontierAgent, FrontierRule, LtvnAgent, PlaceNavAgent, TopoNavAgent, TopomapAgent,
    VingAgent,
};

/// Every method name of the project's contract (the names `--methods`,
/// `results.json` and REPORT.md use), implemented or not.
pub const CONTRACT_METHODS: [&str; 19] = [
    "toponav",
    "toponav-heuristic",
    "toponav-grid",
    "toponav-grid-heuristic",
    "toponav-alg2",
    "toponav-no-map",
    "toponav-no-hierarchy",
    "toponav-no-attention",
    "placenav",
    "placenav-features",
    "topomap",
    "ving",
    "ltvn",
    "ving-ridge",
    "ltvn-ridge",
    "dwa",
    "frontier",
    "frontier-nearest",
    "dqn",
];

/// Implemented methods that a plain `toponav eval` leaves out (they run
/// when named with `--methods`): `frontier-nearest`, Yamauchi's own rule
/// beside the goal-directed `frontier`, is not a Table I row; nor is
/// `toponav-alg2`, the earlier reading of Algorithm 2 with its own
/// candidates; nor are `toponav-grid` and `toponav-grid-heuristic`, the
/// occupancy-grid variant (a deviation from the paper) and its Algorithm 1
/// twin, which would push the default run past 15 minutes on 2 cores (run
/// them with `--methods`; REPORT.md's grid section says how); nor are
/// `ving-ridge` and `ltvn-ridge`, `ving` and `ltvn` with the ridge head
/// fitted on each world's tour in place of the learned temporal-distance
/// network (the component ablation); nor is `placenav-features`,
/// `placenav` recognising places by the LiDAR ring key and the detector's
/// features instead of its learned place descriptor (that component's
/// ablation).
pub const OPT_IN_METHODS: [&str; 7] = [
    "frontier-nearest",
    "placenav-features",
    "ving-ridge",
    "ltvn-ridge",
    "toponav-alg2",
    "toponav-grid",
    "toponav-grid-heuristic",
];

/// Methods implemented in this build, in report order.
pub fn available_methods() -> Vec<&'static str> {
    vec![
        "toponav",
        "toponav-no-map",
        "toponav-no-hierarchy",
        "toponav-no-attention",
        "toponav-heuristic",
        "toponav-grid",
        "toponav-grid-heuristic",
        "toponav-alg2",
        "placenav",
        "placenav-features",
        "topomap",
        "ving",
        "ltvn",
        "ving-ridge",
        "ltvn-ridge",
        "dwa",
        "frontier",
        "frontier-nearest",
        "dqn",
    ]
}

/// The methods a run evaluates when none are named: the implemented ones
/// ([`available_methods`]) but the opt-in ones ([`OPT_IN_METHODS`]), in
/// report order.
pub fn default_methods() -> Vec<&'static str> {
    available_methods()
        .into_iter()
        .filter(|m| !OPT_IN_METHODS.contains(m))
        .collect()
}

/// `ving` or `ltvn`: with the learned temporal-distance network
/// (`[experience] distance_model = "learned"`, the default), or with a
/// ridge head fitted on each world's tour (`distance_model = "ridge"`, and
/// always for `ving-ridge` / `ltvn-ridge`, the component ablation reported
/// under its own name).
fn experience_agent(name: &str, cfg: &TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> {
    use toponav_nav::experience::{DistanceModel, TemporalDistance};
    let base = name.strip_suffix("-ridge");
    let model: Option<std::sync::Arc<dyn TemporalDistance>> =
        match (base, cfg.experience.distance_model) {
            (None, DistanceModel::Learned) => Some(crate::distance::shared_distance_model(
                &cfg.experience.distance_weights,
            )?),
            _ => None,
        };
    let (exp, dwa) = (cfg.experience.clone(), cfg.dwa_for_robot());
    let bad = |e: toponav_nav::NavError| EvalError::Invalid(format!("{name}: {e}"));
    let agent: Box<dyn Agent> = if base.unwrap_or(name) == "ving" {
        Box::new(VingAgent::with_model(exp, dwa, model).map_err(bad)?)
    } else {
        Box::new(LtvnAgent::with_model(exp, dwa, model).map_err(bad)?)
    };
    Ok(match base {
        None => agent,
        Some(_) => Box::new(crate::renamed::Renamed {
            name: name.to_string(),
            inner: agent,
        }),
    })
}

/// `placenav` with its learned place descriptor (`[experience]
/// place_descriptor = "learned"`, the default), or with the LiDAR ring key
/// and detector features alone (`place_descriptor = "features"`, and always
/// for `placenav-features`, the component ablation under its own name).
fn placenav_agent(name: &str, cfg: &TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> {
    use toponav_nav::experience::{PlaceAppearance, PlaceEncoder};
    let learned = name == "placenav" && cfg.experience.place_descriptor == PlaceAppearance::Learned;
    let encoder: Option<std::sync::Arc<dyn PlaceEncoder>> = if learned {
        Some(crate::place::shared_place_model(
            &cfg.experience.place_weights,
        )?)
    } else {
        None
    };
    let agent = PlaceNavAgent::with_encoder(cfg.experience.clone(), cfg.dwa_for_robot(), encoder)
        .map_err(|e| EvalError::Invalid(format!("{name}: {e}")))?;
    Ok(if name == "placenav" {
        Box::new(agent)
    } else {
        Box::new(crate::renamed::Renamed {
            name: name.to_string(),
            inner: Box::new(agent),
        })
    })
}

/// Builds the agent for a method name (plug its detector into the env
/// with [`crate::perception::PerceptionConfig::plug`]).
pub fn make_agent(name: &str, cfg: &TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> {
    match name {
        "dwa" => Ok(Box::new(
            DwaAgent::new(cfg.dwa_method_for_robot())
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
        "frontier-nearest" => Ok(Box::new(
            FrontierAgent::with_rule(
                cfg.frontier.clone(),
                cfg.dwa_for_robot(),
                FrontierRule::Nearest,
            )
            .map_err(|e| EvalError::Invalid(format!("frontier-nearest: {e}")))?,
        )),
        "placenav" | "placenav-features" => placenav_agent(name, cfg),
        "ving" | "ltvn" | "ving-ridge" | "ltvn-ridge" => experience_agent(name, cfg),
        "toponav-heuristic" => Ok(Box::new(crate::learned::heuristic_agent(cfg)?)),
        // Its twin over `toponav-grid`'s candidates (the grid variant).
        "toponav-grid-heuristic" => Ok(Box::new(crate::learned::fresh_agent(name, cfg, 0)?)),
        // Algorithm 2 read literally, with its own candidates (the
        // `toponav-heuristic` of earlier reports); selectable, not in the
        // default plan.
        "toponav-alg2" => Ok(Box::new(
            TopoNavAgent::new(name, cfg.toponav_for_sim(), cfg.dwa_for_robot())
                .map_err(|e| EvalError::Invalid(format!("toponav-alg2: {e}")))?,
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
/// one [`crate::perception::detector_for`] names), and a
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
    /// ([`CONTRACT_METHODS`]) or one registered already, and is made of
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
            return Err(EvalError::Invalid(format!(
                "method name `{name}`: use ASCII letters, digits, `-`, `_` and `.`"
            )));
        }
        if CONTRACT_METHODS.contains(&name.as_str()) || self.is_custom(&name) {
            return Err(EvalError::Invalid(format!(
                "method name `{name}` is taken; pick another"
            )));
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
    /// the built-in choice ([`crate::perception::detector_for`]).
    pub fn detector(&self, name: &str) -> DetectorChoice {
        self.custom
            .iter()
            .find(|(n, _, _)| n == name)
            .map_or_else(|| detector_for(name), |(_, d, _)| *d)
    }

    /// Builds the agent for `name`: a registered method, else a built-in
    /// one ([`make_agent`]).
    pub fn make(&self, name: &str, cfg: &TopoNavConfig) -> Result<Box<dyn Agent>, EvalError> {
        let Some((_, _, factory)) = self.custom.iter().find(|(n, _, _)| n == name) else {
            return make_agent(name, cfg);
        };
        let agent = factory(cfg)?;
        if agent.name() != name {
            return Err(EvalError::Invalid(format!(
                "method `{name}`: its agent calls itself `{}`; `Agent::name` must return the \
                 registered name",
                agent.name()
            )));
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
        for m in OPT_IN_METHODS {
            assert!(available_methods().contains(&m), "{m}");
        }
        for m in available_methods() {
            assert!(CONTRACT_METHODS.contains(&m), "{m}");
        }
    }

    #[test]
    fn frontier_nearest_is_built_under_its_name() {
        let cfg = TopoNavConfig::default();
        for m in ["frontier", "frontier-nearest"] {
            let a = make_agent(m, &cfg).unwrap();
            assert_eq!(a.name(), m);
            assert_eq!(detector_for(m), DetectorChoice::Oracle);
        }
        assert!(make_agent("frontier-farthest", &cfg).is_err());
    }
}
