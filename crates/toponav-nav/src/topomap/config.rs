//! Configuration of the `topomap` baseline.
//!
//! Values are ours unless a field says otherwise: Bloechliger et al. (2018)
//! tune their clustering for voxel maps from visual SLAM, not for a
//! Jackal-sized robot with a 2D LiDAR. The occupancy grid shares the
//! `frontier` baseline's sensor model (log-odds 0.85 / 0.4, clamp 3.5).

use crate::error::{non_negative, positive, NavError};
use crate::frontier::FrontierConfig;
use serde::{Deserialize, Serialize};

/// Settings of [`TopomapAgent`](super::TopomapAgent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TopomapConfig {
    /// Occupancy-grid cell edge, metres (the grid is the `frontier`
    /// baseline's [`OccupancyGrid`](crate::frontier::OccupancyGrid)).
    pub resolution_m: f64,
    /// Largest side of the grid, metres (it grows on demand up to this and
    /// then slides with the robot; see `FrontierConfig::max_extent_m`).
    pub max_extent_m: f64,
    /// When the grid grows it reaches this far beyond what is needed, metres.
    pub grow_margin_m: f64,
    /// Beams are integrated up to this range, metres.
    pub max_range_m: f64,
    /// Added to the DWA's `robot_radius` to inflate obstacles, metres: a cell
    /// whose centre is within `robot_radius + inflation_margin_m` of an
    /// occupied cell's centre belongs to no cluster. Ours: 0.05 m, tuned
    /// on validation seeds (`configs/tuning/topomap.toml`; 0 before).
    pub inflation_margin_m: f64,
    /// Clearance that makes a portal point comfortable, metres (from an
    /// occupied cell's centre): waypoints are placed on the part of each
    /// portal with at least this clearance, or at its point of greatest
    /// clearance when it has none (as the `frontier` planner's soft
    /// clearance, it keeps routes off walls and centred in gaps).
    pub comfort_clearance_m: f64,
    /// Whether unknown cells are clustered too (optimistic planning through
    /// unexplored space, as the `frontier` baseline's goal-directed
    /// estimate). `false`: only cells seen free.
    pub plan_through_unknown: bool,
    /// Longest side of a cluster, metres. Rectangles stop growing at this
    /// size so that portal midpoints, whose distances are the A* edge costs,
    /// stay close to the straight route.
    pub max_cluster_side_m: f64,
    /// The grid is compared with the one the clusters were built from every
    /// this many seconds.
    pub check_period_s: f64,
    /// The free space is re-segmented and the route re-planned when at least
    /// this many cells changed between clustered and not (new obstacles and
    /// their inflation, or cleared ones) since the last segmentation, cells.
    pub replan_changed_cells: usize,
    /// The DWA drives towards the farthest route point up to this far along
    /// the route that is in line of sight, metres.
    pub lookahead_m: f64,
    /// Route points up to this far ahead are checked for new obstacles at
    /// every scan; a blocked one triggers a re-plan, metres.
    pub block_check_m: f64,
    /// A robot farther than this from its route re-plans from where it is,
    /// metres.
    pub max_deviation_m: f64,
    /// After a re-segmentation for a changed grid, the current route is
    /// kept while it is still clear unless the new one is shorter by more
    /// than this, metres (against flip-flopping between equal routes).
    pub switch_hysteresis_m: f64,
    /// The robot makes progress when the remaining route length shrinks by
    /// this much, metres.
    pub progress_m: f64,
    /// Without progress for this long, or staying within `stuck_box_m` of
    /// one point for as long, the robot is stuck: the next portal of its
    /// route is penalised and it re-plans, seconds.
    pub progress_timeout_s: f64,
    /// Radius of the area the robot must leave within `progress_timeout_s`,
    /// metres (a robot circling a waypoint makes "progress" on every new
    /// route, but stays in one place).
    pub stuck_box_m: f64,
    /// Extra A* cost of passing a penalised portal, metres (finite: a
    /// penalised portal is still used when it is the only way).
    pub stuck_portal_penalty_m: f64,
    /// A portal whose segment passes within this distance of a point where
    /// the robot got stuck is penalised, metres.
    pub stuck_radius_m: f64,
    /// The robot stops when odometry puts it within this fraction of the
    /// goal radius (dimensionless, in (0, 1]): odometry drifts, and the
    /// episode ends on the true position, so aiming deeper inside the
    /// radius keeps a drifted robot from stopping just outside it.
    pub goal_stop_fraction: f64,
    /// A waypoint at a bearing beyond this is faced by turning in place
    /// before the DWA drives, radians (as the `frontier` baseline).
    pub rotate_in_place_rad: f64,
}

impl Default for TopomapConfig {
    fn default() -> Self {
        Self {
            resolution_m: 0.2,
            max_extent_m: 220.0,
            grow_margin_m: 10.0,
            max_range_m: 10.0,
            inflation_margin_m: 0.05,
            comfort_clearance_m: 0.8,
            plan_through_unknown: true,
            max_cluster_side_m: 4.0,
            check_period_s: 0.5,
            replan_changed_cells: 4,
            lookahead_m: 2.0,
            block_check_m: 3.0,
            max_deviation_m: 1.0,
            switch_hysteresis_m: 1.0,
            progress_m: 0.5,
            progress_timeout_s: 8.0,
            stuck_box_m: 1.5,
            stuck_portal_penalty_m: 30.0,
            stuck_radius_m: 1.0,
            goal_stop_fraction: 0.5,
            rotate_in_place_rad: 1.6,
        }
    }
}

impl TopomapConfig {
    /// Checks every field against its documented range; the error names the
    /// field.
    pub fn validate(&self) -> Result<(), NavError> {
        self.grid_config().validate()?;
        non_negative("inflation_margin_m", self.inflation_margin_m)?;
        non_negative("comfort_clearance_m", self.comfort_clearance_m)?;
        positive("max_cluster_side_m", self.max_cluster_side_m)?;
        positive("check_period_s", self.check_period_s)?;
        positive("lookahead_m", self.lookahead_m)?;
        non_negative("block_check_m", self.block_check_m)?;
        positive("max_deviation_m", self.max_deviation_m)?;
        non_negative("switch_hysteresis_m", self.switch_hysteresis_m)?;
        positive("progress_m", self.progress_m)?;
        positive("progress_timeout_s", self.progress_timeout_s)?;
        positive("stuck_box_m", self.stuck_box_m)?;
        non_negative("stuck_portal_penalty_m", self.stuck_portal_penalty_m)?;
        non_negative("stuck_radius_m", self.stuck_radius_m)?;
        positive("goal_stop_fraction", self.goal_stop_fraction)?;
        if self.goal_stop_fraction > 1.0 {
            return Err(NavError::config(
                "goal_stop_fraction",
                format!("must be at most 1, got {}", self.goal_stop_fraction),
            ));
        }
        positive("rotate_in_place_rad", self.rotate_in_place_rad)?;
        Ok(())
    }

    /// The settings of the occupancy grid: ours for its size and range, the
    /// `frontier` baseline's defaults for the sensor model.
    pub fn grid_config(&self) -> FrontierConfig {
        FrontierConfig {
            resolution_m: self.resolution_m,
            max_extent_m: self.max_extent_m,
            grow_margin_m: self.grow_margin_m,
            max_range_m: self.max_range_m,
            ..FrontierConfig::default()
        }
    }

    /// Longest cluster side in cells (at least 1).
    pub fn max_cluster_side_cells(&self) -> usize {
        ((self.max_cluster_side_m / self.resolution_m).floor() as usize).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::testing::{assert_serde_round_trip, bad_field};

    #[test]
    fn defaults_are_valid() {
        let c = TopomapConfig::default();
        c.validate().unwrap();
        assert_eq!(c.max_cluster_side_cells(), 20);
    }

    #[test]
    fn validate_names_the_bad_field() {
        let field = |c: TopomapConfig| bad_field(c.validate());
        let d = TopomapConfig::default;
        let c = TopomapConfig {
            resolution_m: -0.2,
            ..d()
        };
        assert_eq!(field(c), "resolution_m");
        let c = TopomapConfig {
            max_extent_m: 20.0,
            ..d()
        };
        assert_eq!(field(c), "max_extent_m");
        let c = TopomapConfig {
            max_cluster_side_m: f64::NAN,
            ..d()
        };
        assert_eq!(field(c), "max_cluster_side_m");
        let c = TopomapConfig {
            goal_stop_fraction: 1.5,
            ..d()
        };
        assert_eq!(field(c), "goal_stop_fraction");
        let c = TopomapConfig {
            stuck_portal_penalty_m: -1.0,
            ..d()
        };
        assert_eq!(field(c), "stuck_portal_penalty_m");
    }

    #[test]
    fn serde_fills_defaults_and_rejects_unknown_fields() {
        let c: TopomapConfig = serde_json::from_str(r#"{"max_cluster_side_m": 2.0}"#).unwrap();
        assert_eq!(c.max_cluster_side_m, 2.0);
        assert_eq!(c.resolution_m, 0.2);
        assert_serde_round_trip::<TopomapConfig>(r#"{"cluster_side": 1.0}"#);
    }
}
