//! Subcommands.

pub mod bench;
pub mod common;
pub mod dataset;
pub mod eval;
pub mod map;
pub mod run;
pub mod train_detector;
