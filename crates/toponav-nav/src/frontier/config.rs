//! Configuration of the frontier-exploration agent.
//!
//! Values are ours unless a field says otherwise: Yamauchi (1997) gives the
//! method, not parameters for a Jackal-sized robot with a 2D LiDAR. The grid
//! and sensor-model defaults follow common evidence-grid practice
//! (log-odds 0.85 / 0.4 per hit / miss, as in ROS `gmapping` and OctoMap).

use crate::error::{non_negative, positive, NavError};
use serde::{Deserialize, Serialize};

/// Settings of [`FrontierAgent`](super::FrontierAgent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrontierConfig {
    /// Occupancy-grid cell edge, metres.
    pub resolution_m: f64,
    /// Largest side of the grid, metres. The grid starts empty and grows in
    /// chunks (`grow_margin_m`) to cover what the robot has sensed; it never
    /// exceeds `max_extent_m` per side (past that it slides with the robot,
    /// forgetting the far end), so memory stays below about
    /// `40 bytes * (max_extent_m / resolution_m)^2` (48 MB at the defaults;
    /// grid, planner and frontier buffers together).
    pub max_extent_m: f64,
    /// When the grid grows it reaches this far beyond what is needed, metres
    /// (fewer reallocations).
    pub grow_margin_m: f64,
    /// Beams are integrated up to this range, metres: free along the beam,
    /// occupied at a return within it, free up to it for longer beams and
    /// `+inf` (no return). 10 m keeps a 1-degree beam fan denser than
    /// 0.2 m cells, so the free area has no holes (holes would be false
    /// frontiers).
    pub max_range_m: f64,
    /// Log-odds added to a cell holding a return.
    pub log_odds_hit: f64,
    /// Log-odds subtracted from a cell a beam passes through (positive).
    pub log_odds_miss: f64,
    /// Log-odds are clamped to `[-log_odds_clamp, log_odds_clamp]` so the map
    /// can still change its mind.
    pub log_odds_clamp: f64,
    /// A cell is occupied above this log-odds.
    pub occupied_threshold: f64,
    /// A cell is free below this log-odds (between the thresholds: unknown).
    pub free_threshold: f64,
    /// Added to the DWA's `robot_radius` to inflate obstacles for planning,
    /// metres: a cell whose centre is within `robot_radius +
    /// inflation_margin_m` of an occupied cell's centre is not traversable.
    pub inflation_margin_m: f64,
    /// Clearance (metres, from an occupied cell's centre) below which a step
    /// costs extra, like Nav2's inflation layer: paths keep off walls.
    pub soft_clearance_m: f64,
    /// Extra step cost at the inflation edge (multiplier `1 +
    /// obstacle_cost_weight`, falling linearly to 1 at `soft_clearance_m`).
    pub obstacle_cost_weight: f64,
    /// Frontier regions shorter than this (cells times resolution) are
    /// ignored, metres. Yamauchi uses "roughly the size of the robot".
    pub min_frontier_size_m: f64,
    /// Enclosed unknown pockets up to this area (obstacle interiors the
    /// LiDAR outlines with gaps) make no frontiers, m^2 (0: off). A pocket
    /// holding the goal always does.
    pub max_pocket_m2: f64,
    /// Weight of the straight-line distance from a frontier to the goal in
    /// the frontier score `path_cost + w_goal * |frontier - goal|`
    /// (dimensionless). 0: Yamauchi's nearest frontier; 1: the frontier on
    /// the shortest route to the goal if unknown space were free. The
    /// `frontier-nearest` method ignores it (always 0). Ours: 2, tuned on
    /// validation seeds (`configs/tuning/frontier.toml`; 1 before).
    pub w_goal: f64,
    /// Replanning period, seconds (plus replans when the path is blocked,
    /// the target is reached or abandoned).
    pub replan_period_s: f64,
    /// The DWA drives towards the farthest path point up to this far along
    /// the path that is in line of sight, metres.
    pub lookahead_m: f64,
    /// Path cells up to this far ahead are checked for new obstacles at
    /// every scan; a blocked one triggers a replan, metres.
    pub block_check_m: f64,
    /// A target is making progress when the remaining path length shrinks
    /// by this much, metres.
    pub progress_m: f64,
    /// A frontier target without progress for this long is blacklisted (the
    /// goal, when it is the target, is put aside for as long), seconds.
    pub progress_timeout_s: f64,
    /// Frontier cells within this distance of a blacklisted point are
    /// ignored, metres.
    pub blacklist_radius_m: f64,
    /// A frontier target counts as visited when the robot comes this close;
    /// it is then blacklisted (Yamauchi's list of visited frontiers: one that
    /// is still there after a visit cannot be resolved), metres.
    pub reach_radius_m: f64,
    /// The current frontier target is kept unless another scores better by
    /// more than this, metres (against flip-flopping between frontiers).
    pub switch_hysteresis_m: f64,
    /// A waypoint at a bearing beyond this is faced by turning in place
    /// before the DWA drives, radians (as the TopoNav agent's rotation shim).
    pub rotate_in_place_rad: f64,
}

impl Default for FrontierConfig {
    fn default() -> Self {
        Self {
            resolution_m: 0.2,
            max_extent_m: 220.0,
            grow_margin_m: 10.0,
            max_range_m: 10.0,
            log_odds_hit: 0.85,
            log_odds_miss: 0.4,
            log_odds_clamp: 3.5,
            occupied_threshold: 0.2,
            free_threshold: -0.2,
            inflation_margin_m: 0.0,
            soft_clearance_m: 0.8,
            obstacle_cost_weight: 2.0,
            min_frontier_size_m: 0.6,
            max_pocket_m2: 5.0,
            w_goal: 2.0,
            replan_period_s: 0.5,
            lookahead_m: 2.0,
            block_check_m: 3.0,
            progress_m: 0.5,
            progress_timeout_s: 10.0,
            blacklist_radius_m: 1.0,
            reach_radius_m: 0.6,
            switch_hysteresis_m: 1.0,
            rotate_in_place_rad: 1.6,
        }
    }
}

/// Most cells per grid side (memory guard).
pub(crate) const MAX_SIDE_CELLS: f64 = 8192.0;

impl FrontierConfig {
    /// Checks every field against its documented range; the error names the
    /// field.
    pub fn validate(&self) -> Result<(), NavError> {
        positive("resolution_m", self.resolution_m)?;
        positive("max_extent_m", self.max_extent_m)?;
        non_negative("grow_margin_m", self.grow_margin_m)?;
        positive("max_range_m", self.max_range_m)?;
        if self.max_extent_m / self.resolution_m > MAX_SIDE_CELLS {
            return Err(NavError::config(
                "max_extent_m",
                format!(
                    "more than {MAX_SIDE_CELLS} cells per side at resolution_m = {}",
                    self.resolution_m
                ),
            ));
        }
        let needed = 2.0 * (self.max_range_m + self.grow_margin_m) + 4.0 * self.resolution_m;
        if self.max_extent_m < needed {
            return Err(NavError::config(
                "max_extent_m",
                format!("must cover 2 (max_range_m + grow_margin_m) = {needed} m"),
            ));
        }
        positive("log_odds_hit", self.log_odds_hit)?;
        positive("log_odds_miss", self.log_odds_miss)?;
        positive("log_odds_clamp", self.log_odds_clamp)?;
        let c = self.log_odds_clamp;
        let (lo, hi) = (self.free_threshold, self.occupied_threshold);
        if !(lo.is_finite() && hi.is_finite() && -c < lo && lo < 0.0 && 0.0 < hi && hi < c) {
            return Err(NavError::config(
                "free_threshold",
                format!(
                    "need -log_odds_clamp < free_threshold < 0 < occupied_threshold < \
                     log_odds_clamp, got {lo} and {hi} (clamp {c})"
                ),
            ));
        }
        non_negative("inflation_margin_m", self.inflation_margin_m)?;
        non_negative("soft_clearance_m", self.soft_clearance_m)?;
        non_negative("obstacle_cost_weight", self.obstacle_cost_weight)?;
        non_negative("min_frontier_size_m", self.min_frontier_size_m)?;
        non_negative("max_pocket_m2", self.max_pocket_m2)?;
        non_negative("w_goal", self.w_goal)?;
        positive("replan_period_s", self.replan_period_s)?;
        positive("lookahead_m", self.lookahead_m)?;
        non_negative("block_check_m", self.block_check_m)?;
        positive("progress_m", self.progress_m)?;
        positive("progress_timeout_s", self.progress_timeout_s)?;
        non_negative("blacklist_radius_m", self.blacklist_radius_m)?;
        positive("reach_radius_m", self.reach_radius_m)?;
        non_negative("switch_hysteresis_m", self.switch_hysteresis_m)?;
        positive("rotate_in_place_rad", self.rotate_in_place_rad)?;
        Ok(())
    }

    /// Largest ignored unknown pocket, cells.
    pub fn max_pocket_cells(&self) -> usize {
        (self.max_pocket_m2 / (self.resolution_m * self.resolution_m)).floor() as usize
    }

    /// Minimum frontier region size in cells (at least 1).
    pub fn min_frontier_cells(&self) -> usize {
        ((self.min_frontier_size_m / self.resolution_m).ceil() as usize).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::testing::{assert_serde_round_trip, bad_field};

    #[test]
    fn defaults_are_valid() {
        let c = FrontierConfig::default();
        c.validate().unwrap();
        assert_eq!(c.min_frontier_cells(), 3);
    }

    #[test]
    fn validate_names_the_bad_field() {
        let field = |c: FrontierConfig| bad_field(c.validate());
        let d = FrontierConfig::default;
        assert_eq!(
            field(FrontierConfig {
                resolution_m: 0.0,
                ..d()
            }),
            "resolution_m"
        );
        assert_eq!(
            field(FrontierConfig {
                resolution_m: 0.001,
                ..d()
            }),
            "max_extent_m"
        );
        assert_eq!(
            field(FrontierConfig {
                max_extent_m: 20.0,
                ..d()
            }),
            "max_extent_m"
        );
        assert_eq!(
            field(FrontierConfig {
                free_threshold: 0.5,
                ..d()
            }),
            "free_threshold"
        );
        assert_eq!(
            field(FrontierConfig {
                w_goal: f64::NAN,
                ..d()
            }),
            "w_goal"
        );
    }

    #[test]
    fn serde_fills_defaults_and_rejects_unknown_fields() {
        let c: FrontierConfig = serde_json::from_str(r#"{"w_goal": 0.0}"#).unwrap();
        assert_eq!(c.w_goal, 0.0);
        assert_eq!(c.resolution_m, 0.2);
        assert_serde_round_trip::<FrontierConfig>(r#"{"wgoal": 1.0}"#);
    }
}
