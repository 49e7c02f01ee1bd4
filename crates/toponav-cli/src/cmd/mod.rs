//! Subcommands.

pub mod bench;
pub mod bench_decision;
pub mod check;
pub mod common;
pub mod dataset;
pub mod eval;
pub mod eval_barn;
pub mod eval_detector;
pub mod eval_shared;
pub mod map;
pub mod run;
pub mod train;
pub mod train_detector;
pub mod train_distance;
pub mod train_place;
