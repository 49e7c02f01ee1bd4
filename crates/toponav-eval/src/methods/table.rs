//! The one table of built-in methods: each method's contract name, the
//! landmark detector in its environment, its h-DQN variant (for the
//! methods built on the h-DQN agent), whether it is trained, whether a
//! plain `toponav eval` runs it, and its builder. Every list of method
//! names (the contract, the default plan, the learned methods, the
//! detector of each) is read from here; adding a method is one entry here
//! plus the module its builder lives in.
//!
//! # Adding a method
//!
//! Write the agent (an [`Agent`], in `toponav-nav` for a baseline), give it
//! a builder (a [`Builder`]; `build.rs` holds one per kind of agent), and
//! add its entry below, in the place its row should take in the report:
//!
//! ```text
//! MethodSpec {
//!     name: "my-method",      // what `--methods` and results.json say
//!     detector: Oracle,       // or Cnn / CnnNoAttention
//!     hdqn: None,             // Some(variant) if built on the h-DQN agent
//!     learned: false,         // true: trained by `toponav train`
//!     default_plan: false,    // true: a plain `toponav eval` runs it
//!     build: build::my_method,
//! },
//! ```
//!
//! `--methods my-method`, the detector plugged into its environment, the
//! contract check and the method lists of `--help` and the messages then
//! know it. A method of your own that stays outside this crate is
//! registered at run time instead ([`super::MethodRegistry::register`];
//! `cargo run --release -p toponav-eval --example custom_method`).

use super::build;
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::models::Models;
use crate::perception::DetectorChoice::{self, Cnn, CnnNoAttention, Oracle};
use toponav_core::Agent;
use toponav_learn::hdqn::{Driver, HdqnConfig, MetaRule};

/// Builds a method's agent from its name and the resolved configuration.
pub type Builder = fn(&str, &TopoNavConfig, &Models) -> Result<Box<dyn Agent>, EvalError>;

/// How a method built on the h-DQN agent changes `[hdqn]`.
pub type HdqnVariant = fn(&mut HdqnConfig);

/// One built-in method.
#[derive(Clone, Copy)]
pub struct MethodSpec {
    /// Contract name (`--methods`, `results.json`, REPORT.md).
    pub name: &'static str,
    /// The landmark detector plugged into its environment.
    pub detector: DetectorChoice,
    /// Its h-DQN variant, for the methods built on the h-DQN agent.
    pub hdqn: Option<HdqnVariant>,
    /// Trained with `toponav train`; evaluated with the weights of
    /// `[learned] dir` (`assets/hdqn/<name>/`).
    pub learned: bool,
    /// Run by a plain `toponav eval`; `false`: only when named.
    pub default_plan: bool,
    /// Builds its agent.
    pub build: Builder,
}

fn same(_: &mut HdqnConfig) {}

fn heuristic(h: &mut HdqnConfig) {
    h.meta_rule = MetaRule::Algorithm1;
    h.driver = Driver::Dwa;
}

/// The built-in methods, in report order.
pub const METHODS: [MethodSpec; 19] = [
    MethodSpec {
        name: "toponav",
        detector: Cnn,
        hdqn: Some(same),
        learned: true,
        default_plan: true,
        build: build::trained,
    },
    MethodSpec {
        name: "toponav-no-map",
        detector: Cnn,
        hdqn: Some(|h| h.use_map = false),
        learned: true,
        default_plan: true,
        build: build::trained,
    },
    // The flat ablation optimises the meta-controller's task reward
    // decision by decision, with its own discount (`hdqn.sub.gamma`, 0.99
    // per 0.3 s decision; the task reward's goal progress is
    // potential-based for it). With the meta-controller's 0.998 it
    // collapsed in every 1 M-step run (validation success 0.85 at
    // 300 000-400 000 steps, 0.2-0.5 from 600 000 on, in three runs and
    // both exploration rules); with 0.99 it did not (assets/hdqn/README.md).
    MethodSpec {
        name: "toponav-no-hierarchy",
        detector: Cnn,
        hdqn: Some(|h| h.hierarchy = false),
        learned: true,
        default_plan: true,
        build: build::trained,
    },
    MethodSpec {
        name: "toponav-no-attention",
        detector: CnnNoAttention,
        hdqn: Some(same),
        learned: true,
        default_plan: true,
        build: build::trained,
    },
    // Not learned: Algorithm 1 and the DWA over the learned agent's
    // candidates (`crate::learned::heuristic_agent`), with the same
    // detector, so the map and the slots are built from the same input.
    MethodSpec {
        name: "toponav-heuristic",
        detector: Cnn,
        hdqn: Some(heuristic),
        learned: false,
        default_plan: true,
        build: build::fresh,
    },
    // A deviation from the paper: the agent also keeps a metric occupancy
    // grid (see `toponav_learn::hdqn::grid_memory`).
    MethodSpec {
        name: "toponav-grid",
        detector: Cnn,
        hdqn: Some(|h| h.grid = true),
        learned: true,
        default_plan: false,
        build: build::trained,
    },
    // Its twin over `toponav-grid`'s candidates.
    MethodSpec {
        name: "toponav-grid-heuristic",
        detector: Cnn,
        hdqn: Some(|h| {
            heuristic(h);
            h.grid = true;
        }),
        learned: false,
        default_plan: false,
        build: build::fresh,
    },
    // Algorithm 2 read literally, with its own candidates (the
    // `toponav-heuristic` of earlier reports).
    MethodSpec {
        name: "toponav-alg2",
        detector: Oracle,
        hdqn: None,
        learned: false,
        default_plan: false,
        build: build::algorithm2,
    },
    // The experience-based baselines use TopoNav's detector features.
    MethodSpec {
        name: "placenav",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::placenav,
    },
    MethodSpec {
        name: "placenav-features",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: false,
        build: build::placenav,
    },
    MethodSpec {
        name: "topomap",
        detector: Oracle,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::topomap,
    },
    MethodSpec {
        name: "ving",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::experience,
    },
    MethodSpec {
        name: "ltvn",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::experience,
    },
    MethodSpec {
        name: "ving-ridge",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: false,
        build: build::experience,
    },
    MethodSpec {
        name: "ltvn-ridge",
        detector: Cnn,
        hdqn: None,
        learned: false,
        default_plan: false,
        build: build::experience,
    },
    MethodSpec {
        name: "dwa",
        detector: Oracle,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::dwa,
    },
    MethodSpec {
        name: "frontier",
        detector: Oracle,
        hdqn: None,
        learned: false,
        default_plan: true,
        build: build::frontier,
    },
    // Yamauchi's own rule beside the goal-directed `frontier`; not a
    // Table I row.
    MethodSpec {
        name: "frontier-nearest",
        detector: Oracle,
        hdqn: None,
        learned: false,
        default_plan: false,
        build: build::frontier,
    },
    // It ignores detections: the oracle, the cheapest.
    MethodSpec {
        name: "dqn",
        detector: Oracle,
        hdqn: Some(|h| {
            h.hierarchy = false;
            h.extrinsic_only = true;
        }),
        learned: true,
        default_plan: true,
        build: build::trained,
    },
];

/// The spec of built-in method `name`.
pub fn spec(name: &str) -> Option<&'static MethodSpec> {
    METHODS.iter().find(|m| m.name == name)
}
