//! Configuration of the topological map.

use crate::error::TopoMapError;
use serde::{Deserialize, Serialize};

/// Largest feature length a map accepts (a sanity bound, not a paper value).
pub const MAX_FEATURE_LEN: usize = 65_536;

/// Tunables of [`TopoMap`](crate::TopoMap): node creation (`IsNewNode`),
/// frontier bookkeeping, edge costs.
///
/// All distances are metres in the map frame (the odom frame the agent works
/// in). Every field has a default; unknown fields are rejected when read from
/// a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TopoMapConfig {
    /// Length of every node feature vector `f` (the detector's `f_ROI`).
    /// The project contract fixes the default at 64; the paper
    /// ("Topological Mapping") only says each node carries a feature vector.
    pub feature_len: usize,
    /// `IsNewNode` threshold on `sim` (Eq. "similarity", Section "Reward
    /// Structure"), in feature units: a detection whose Euclidean feature
    /// distance to every landmark inside the spatial gate is *above* this
    /// value becomes a new node (Section "Subgoal Generation and
    /// Navigation", Algorithm 2). Default 0.5, chosen for features of about
    /// unit norm; the paper gives no number.
    pub feature_threshold: f64,
    /// Spatial gate of `IsNewNode`, metres: landmarks farther than this from
    /// the detection are never merged with it, however similar they look, so
    /// two identical-looking trees far apart stay two nodes. Also the cell
    /// size of the spatial hash. Our addition (the paper compares features
    /// only). Default 3 m.
    pub spatial_gate_m: f64,
    /// Side of one cell of the coarse explored grid, metres. Default 1 m.
    pub explored_cell_m: f64,
    /// Radius around a node inside which explored cells are counted for the
    /// frontier test, metres. A frontier node (the `N_fn` of `r_fe`, Section
    /// "Reward Structure") is one next to unexplored space. Default 2 m.
    pub frontier_radius_m: f64,
    /// A node stays a frontier while fewer than this fraction (0..=1) of the
    /// explored-grid cells within `frontier_radius_m` are explored.
    /// Default 0.6.
    pub frontier_explored_fraction: f64,
    /// Edge cost rule, dimensionless: `cost = max(length_m, straight-line
    /// distance) * (1 + failure_penalty * failures / (1 + successes))`.
    /// Failed traversals inflate the cost, successes damp the inflation, and
    /// the cost never drops below the straight line, so the Euclidean A*
    /// heuristic stays admissible. Default 1.0. The paper's edges "represent
    /// the traversability between nodes" (Section "Topological Mapping").
    pub failure_penalty: f64,
    /// An edge becomes non-traversable (skipped by planning) once its
    /// failures exceed its successes by at least this many. Later successes
    /// make it traversable again. Must be at least 1. Default 3.
    pub block_after_failures: u32,
}

impl Default for TopoMapConfig {
    fn default() -> Self {
        Self {
            feature_len: 64,
            feature_threshold: 0.5,
            spatial_gate_m: 3.0,
            explored_cell_m: 1.0,
            frontier_radius_m: 2.0,
            frontier_explored_fraction: 0.6,
            failure_penalty: 1.0,
            block_after_failures: 3,
        }
    }
}

impl TopoMapConfig {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), TopoMapError> {
        let bad = |field: &'static str, message: String| {
            Err(TopoMapError::InvalidConfig { field, message })
        };
        if self.feature_len == 0 || self.feature_len > MAX_FEATURE_LEN {
            return bad(
                "feature_len",
                format!("must be in 1..={MAX_FEATURE_LEN}, got {}", self.feature_len),
            );
        }
        if !(self.feature_threshold.is_finite() && self.feature_threshold >= 0.0) {
            return bad(
                "feature_threshold",
                format!("must be finite and >= 0, got {}", self.feature_threshold),
            );
        }
        for (field, v) in [
            ("spatial_gate_m", self.spatial_gate_m),
            ("explored_cell_m", self.explored_cell_m),
        ] {
            if !(1e-3..=1e6).contains(&v) {
                return bad(field, format!("must be in [0.001, 1e6] m, got {v}"));
            }
        }
        let fr = self.frontier_radius_m;
        if !(fr.is_finite() && fr >= 0.0 && fr <= 1000.0 * self.explored_cell_m) {
            return bad(
                "frontier_radius_m",
                format!("must be in [0, 1000 * explored_cell_m] m, got {fr}"),
            );
        }
        let ff = self.frontier_explored_fraction;
        if !(0.0..=1.0).contains(&ff) {
            return bad(
                "frontier_explored_fraction",
                format!("must be in [0, 1], got {ff}"),
            );
        }
        if !(self.failure_penalty.is_finite() && self.failure_penalty >= 0.0) {
            return bad(
                "failure_penalty",
                format!("must be finite and >= 0, got {}", self.failure_penalty),
            );
        }
        if self.block_after_failures == 0 {
            return bad("block_after_failures", "must be at least 1".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_has_contract_feature_len() {
        let c = TopoMapConfig::default();
        c.validate().unwrap();
        assert_eq!(c.feature_len, 64);
    }

    #[test]
    fn unknown_field_is_rejected_and_missing_fields_default() {
        let err = serde_json::from_str::<TopoMapConfig>(r#"{"feature_lenn": 3}"#).unwrap_err();
        assert!(err.to_string().contains("feature_lenn"), "{err}");
        let c: TopoMapConfig = serde_json::from_str(r#"{"feature_len": 8}"#).unwrap();
        assert_eq!(c.feature_len, 8);
        assert_eq!(c.spatial_gate_m, 3.0);
    }

    #[test]
    fn out_of_range_fields_are_named() {
        let c = TopoMapConfig {
            frontier_explored_fraction: 1.5,
            ..Default::default()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("frontier_explored_fraction"), "{e}");
        let c = TopoMapConfig {
            spatial_gate_m: f64::NAN,
            ..Default::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("spatial_gate_m"));
        let c = TopoMapConfig {
            block_after_failures: 0,
            ..Default::default()
        };
        assert!(c.validate().is_err());
    }
}
