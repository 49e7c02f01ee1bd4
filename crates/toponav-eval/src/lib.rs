//! Evaluation of navigation methods: episode runner, metrics (the paper's
//! four plus SPL/SoftSPL), confidence intervals, `results.json`,
//! `episodes.csv`, `REPORT.md` and pictures.
#![warn(missing_docs)]

pub mod arm;
pub mod barn;
pub mod config;
pub mod contract;
pub mod distance;
pub mod error;
pub mod evaluate;
pub mod exit;
pub mod experiments;
pub mod io;
pub mod journal;
pub mod learned;
pub mod learners;
pub mod methods;
pub mod metrics;
pub mod models;
pub mod offline;
pub mod paths;
pub mod perception;
pub mod place;
pub mod plan;
pub mod renamed;
pub mod report;
pub mod results;
pub mod runner;
pub mod significance;
pub mod stats;
pub mod teach;
pub mod train;
pub mod user_run;
pub mod viz;

pub use config::TopoNavConfig;
pub use error::EvalError;
pub use evaluate::{run_plan, run_plan_with, EvalPlan, RunOptions, ScenarioSource};
pub use journal::Journal;
pub use methods::MethodRegistry;
pub use metrics::EpisodeRecord;
pub use models::Models;
pub use results::{aggregate_all, ResultRow, ResultsFile};
/// The sub-controller's probe targets, scored at every validation round
/// (`toponav train --probe-episodes`).
pub use train::probes;
