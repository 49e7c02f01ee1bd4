//! The `[teach]` section: the budget of prior experience and the
//! information arm ([`Arm`]).

use crate::arm::Arm;
use crate::error::EvalError;
use serde::{Deserialize, Serialize};

/// The `[teach]` section: the budget of prior experience.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeachConfig {
    /// Longest teach traversal per world, seconds of simulated driving.
    pub duration_s: f64,
    /// Tour waypoints sampled per batch (a new batch follows when one is
    /// done before `duration_s`).
    pub waypoints: usize,
    /// A keyframe is recorded after this much driving, metres.
    pub keyframe_spacing_m: f64,
    /// ... or this much turning since the last keyframe, radians.
    pub keyframe_turn_rad: f64,
    /// What each method is told ([`Arm`]; `toponav eval --arm`); left out
    /// of written configs when it is the default `reference`.
    #[serde(skip_serializing_if = "Arm::is_reference")]
    pub arm: Arm,
}

impl Default for TeachConfig {
    fn default() -> Self {
        Self {
            duration_s: 300.0,
            waypoints: 12,
            keyframe_spacing_m: 0.5,
            keyframe_turn_rad: 0.5,
            arm: Arm::Reference,
        }
    }
}

impl TeachConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |f: &str, m: &str| {
            Err(EvalError::Config {
                message: format!("teach.{f}: {m}"),
            })
        };
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 1e5) {
            return bad("duration_s", "must be in (0, 100000] seconds");
        }
        if self.waypoints < 2 || self.waypoints > 1000 {
            return bad("waypoints", "must be between 2 and 1000");
        }
        if !(self.keyframe_spacing_m.is_finite() && self.keyframe_spacing_m > 0.0) {
            return bad("keyframe_spacing_m", "must be finite and > 0");
        }
        if !(self.keyframe_turn_rad.is_finite() && self.keyframe_turn_rad > 0.0) {
            return bad("keyframe_turn_rad", "must be finite and > 0");
        }
        Ok(())
    }
}
