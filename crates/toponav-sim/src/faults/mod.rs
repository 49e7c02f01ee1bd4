//! Sensor faults (issue 9's `--faults`): what to inject ([`FaultConfig`])
//! and the per-episode injector ([`FaultState`]) the [`crate::Env`] runs on
//! its readings. Agents are protected by `toponav_core::StaleGuard` in the
//! harness, which stops the robot on stale or frozen data.

mod config;
mod inject;

pub use config::{FaultConfig, FAULT_KINDS};
pub use inject::FaultState;
