//! Evaluation of navigation methods: episode runner, metrics (the paper's
//! four plus SPL/SoftSPL), confidence intervals, `results.json`,
//! `episodes.csv`, `REPORT.md` and pictures.
#![warn(missing_docs)]

pub mod animate;
pub mod arm;
pub mod barn;
pub mod config;
pub mod detection_picture;
pub mod distance;
pub mod error;
pub mod evaluate;
pub mod exit;
pub mod io;
pub mod journal;
pub mod learned;
pub mod learners;
pub mod methods;
pub mod metrics;
pub mod offline;
pub mod perception;
pub mod picture;
pub mod place;
pub mod plot;
pub mod probes;
pub mod renamed;
pub mod render;
pub mod report;
pub mod report_agreement;
pub mod report_arms;
pub mod report_barn;
pub mod report_claims;
pub mod report_faults;
pub mod report_learning;
pub mod report_lifelong;
pub mod report_perception;
pub mod report_seeds;
pub mod report_teach;
pub mod results;
pub mod runner;
pub mod significance;
pub mod stats;
pub mod teach;
pub mod train;
pub mod user_run;

pub use config::TopoNavConfig;
pub use error::EvalError;
pub use evaluate::{run_plan, run_plan_with, EvalPlan, RunOptions, ScenarioSource};
pub use journal::Journal;
pub use methods::MethodRegistry;
pub use metrics::EpisodeRecord;
pub use results::{aggregate_all, ResultRow, ResultsFile};
