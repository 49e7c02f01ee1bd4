//! Typed configuration of the simulator. Every field has a default, a unit,
//! and where the paper gives a value, a citation.

use crate::error::SimError;
use serde::{Deserialize, Serialize};
use toponav_core::RobotLimits;

/// The whole simulator configuration (`[sim]` in a TopoNav config file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Robot body and kinematics.
    pub robot: RobotConfig,
    /// 2D LiDAR.
    pub lidar: LidarConfig,
    /// Odometry drift model.
    pub odometry: OdometryConfig,
    /// Local elevation / traversability patch.
    pub elevation: ElevationConfig,
    /// Exploration coverage measurement.
    pub coverage: CoverageConfig,
    /// Episode rules (goal radius, time limit).
    pub episode: EpisodeConfig,
    /// Scenario generation.
    pub scenario: ScenarioConfig,
    /// Oracle landmark detector (the simulator's stand-in for the CNN).
    pub oracle: OracleConfig,
    /// Injected sensor faults (all off by default; `--faults`).
    pub faults: crate::faults::FaultConfig,
}

/// Differential-drive robot like the paper's Clearpath Jackal: its
/// kinematic limits (shared with the DWA) and how terrain and contacts
/// treat it. In a config file every field is a key of `[sim.robot]`
/// (`radius`, `v_max`, ..., `max_slope`), as before the limits became one
/// struct.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "RobotKeys", into = "RobotKeys")]
pub struct RobotConfig {
    /// Body radius, speeds, accelerations and control period
    /// ([`RobotLimits`]): what every local planner plans with.
    pub limits: RobotLimits,
    /// Slope (rise over run) above which terrain is not traversable (0.5 = 26.6 deg).
    pub max_slope: f64,
    /// Speed lost uphill at `max_slope`, fraction: speed factor is
    /// `1 - slope_slowdown * (uphill slope / max_slope)`, at least 0.2.
    pub slope_slowdown: f64,
    /// End the episode at the first collision instead of stopping at contact.
    pub end_on_collision: bool,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            limits: RobotLimits::default(),
            max_slope: 0.5,
            slope_slowdown: 0.6,
            end_on_collision: false,
        }
    }
}

/// `[sim.robot]` as written in a file: [`RobotConfig`]'s fields with the
/// limits' keys at the same level (serde's `flatten` cannot be combined with
/// `deny_unknown_fields`).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RobotKeys {
    radius: f64,
    v_max: f64,
    v_reverse_max: f64,
    w_max: f64,
    acc_v: f64,
    acc_w: f64,
    dt: f64,
    max_slope: f64,
    slope_slowdown: f64,
    end_on_collision: bool,
}

impl Default for RobotKeys {
    fn default() -> Self {
        RobotConfig::default().into()
    }
}

impl From<RobotKeys> for RobotConfig {
    fn from(k: RobotKeys) -> Self {
        Self {
            limits: RobotLimits {
                radius: k.radius,
                v_max: k.v_max,
                v_reverse_max: k.v_reverse_max,
                w_max: k.w_max,
                acc_v: k.acc_v,
                acc_w: k.acc_w,
                dt: k.dt,
            },
            max_slope: k.max_slope,
            slope_slowdown: k.slope_slowdown,
            end_on_collision: k.end_on_collision,
        }
    }
}

impl From<RobotConfig> for RobotKeys {
    fn from(c: RobotConfig) -> Self {
        let l = c.limits;
        Self {
            radius: l.radius,
            v_max: l.v_max,
            v_reverse_max: l.v_reverse_max,
            w_max: l.w_max,
            acc_v: l.acc_v,
            acc_w: l.acc_w,
            dt: l.dt,
            max_slope: c.max_slope,
            slope_slowdown: c.slope_slowdown,
            end_on_collision: c.end_on_collision,
        }
    }
}

/// 2D LiDAR (REP-117 output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    /// Number of beams.
    pub beams: usize,
    /// Field of view, degrees, centred on the robot's heading.
    pub fov_deg: f64,
    /// Minimum range, metres (closer returns read `-inf`).
    pub range_min: f64,
    /// Maximum range, metres (no return reads `+inf`); at most 30 m per the issue.
    pub range_max: f64,
    /// Gaussian range noise standard deviation, metres.
    pub noise_sd: f64,
    /// Probability that a beam reads `NaN` (invalid).
    pub dropout: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            beams: 360,
            fov_deg: 360.0,
            range_min: 0.1,
            range_max: 30.0,
            noise_sd: 0.01,
            dropout: 0.0,
        }
    }
}

/// Odometry: integrated wheel velocities with noise and bias.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OdometryConfig {
    /// Give the agent ground truth instead of drifting odometry.
    pub ground_truth: bool,
    /// Standard deviation of the per-step relative error of linear speed (fraction).
    pub linear_noise: f64,
    /// Standard deviation of the angular speed error, rad/s.
    pub angular_noise: f64,
    /// Systematic scale error of linear speed (fraction, e.g. 0.02 = +2%).
    pub linear_bias: f64,
    /// Systematic angular speed bias, rad/s.
    pub angular_bias: f64,
}

impl Default for OdometryConfig {
    fn default() -> Self {
        Self {
            ground_truth: false,
            linear_noise: 0.02,
            angular_noise: 0.01,
            linear_bias: 0.0,
            angular_bias: 0.0,
        }
    }
}

/// Local elevation / traversability patch (stands in for the 3D LiDAR).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ElevationConfig {
    /// Cells per side.
    pub cells: usize,
    /// Cell edge, metres.
    pub resolution: f64,
    /// Update rate, Hz (at most the control rate).
    pub rate_hz: f64,
}

impl Default for ElevationConfig {
    fn default() -> Self {
        Self {
            cells: 32,
            resolution: 0.25,
            rate_hz: 2.0,
        }
    }
}

/// Exploration coverage (paper, "Exploration Coverage").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoverageConfig {
    /// Range within which the robot has "seen" free space, metres. Default:
    /// the detector's maximum range (10 m), not the LiDAR's 30 m.
    pub range: f64,
    /// Grid cell edge, metres (0.25 or finer).
    pub resolution: f64,
    /// Update rate, Hz.
    pub rate_hz: f64,
    /// Rays cast per update (line of sight).
    pub rays: usize,
}

impl Default for CoverageConfig {
    fn default() -> Self {
        Self {
            range: 10.0,
            resolution: 0.25,
            rate_hz: 2.0,
            rays: 360,
        }
    }
}

/// Episode rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Distance to the goal that counts as reached, metres.
    pub goal_radius: f64,
    /// Time limit as a multiple of (shortest path / v_max).
    pub time_limit_factor: f64,
    /// Lower bound of the time limit, seconds.
    pub min_time_limit_s: f64,
    /// The harness's rule for every method: when the newest LiDAR scan or
    /// odometry message is older than this (by its stamp, or its sequence
    /// number has not advanced for this long), the robot gets zero
    /// velocity instead of the agent's command until fresh data returns
    /// (`toponav_core::StaleGuard`), seconds. As the ROS 2 node's default.
    pub sensor_timeout_s: f64,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            goal_radius: 0.5,
            time_limit_factor: 6.0,
            min_time_limit_s: 60.0,
            sensor_timeout_s: 0.5,
        }
    }
}

/// Procedural scenario generation (paper, "Testing Scenario").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Arena edge, metres (paper: 20 m to 200 m).
    pub size: f64,
    /// Start/goal pairs per world (100 episodes = 10 worlds x 10 pairs).
    pub pairs_per_world: usize,
    /// Minimum straight-line start-goal distance, as a fraction of `size`.
    pub min_goal_distance_frac: f64,
    /// Maximum straight-line start-goal distance, as a fraction of `size`.
    pub max_goal_distance_frac: f64,
    /// Multiplier on every scenario's obstacle and landmark density.
    pub density: f64,
    /// Landmarks placed per 100 m^2 of free space in occupancy-grid maps.
    pub map_landmark_density: f64,
    /// Grid planner resolution, metres.
    pub planner_resolution: f64,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            size: 20.0,
            pairs_per_world: 10,
            min_goal_distance_frac: 0.45,
            max_goal_distance_frac: 0.8,
            density: 1.0,
            map_landmark_density: 1.0,
            planner_resolution: 0.1,
        }
    }
}

fn check(ok: bool, field: &str, message: &str) -> Result<(), SimError> {
    if ok {
        Ok(())
    } else {
        Err(SimError::Config {
            field: field.into(),
            message: message.into(),
        })
    }
}

fn pos(v: f64, field: &str) -> Result<(), SimError> {
    check(
        v.is_finite() && v > 0.0,
        field,
        &format!("must be a finite number > 0, got {v}"),
    )
}

fn nonneg(v: f64, field: &str) -> Result<(), SimError> {
    check(
        v.is_finite() && v >= 0.0,
        field,
        &format!("must be a finite number >= 0, got {v}"),
    )
}

fn unit(v: f64, field: &str) -> Result<(), SimError> {
    check(
        (0.0..=1.0).contains(&v),
        field,
        &format!("must be in [0, 1], got {v}"),
    )
}

impl SimConfig {
    /// Checks every field's range; the error names the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let r = &self.robot;
        pos(r.limits.radius, "sim.robot.radius")?;
        pos(r.limits.v_max, "sim.robot.v_max")?;
        nonneg(r.limits.v_reverse_max, "sim.robot.v_reverse_max")?;
        pos(r.limits.w_max, "sim.robot.w_max")?;
        pos(r.limits.acc_v, "sim.robot.acc_v")?;
        pos(r.limits.acc_w, "sim.robot.acc_w")?;
        pos(r.limits.dt, "sim.robot.dt")?;
        check(r.limits.dt <= 1.0, "sim.robot.dt", "must be at most 1 s")?;
        pos(r.max_slope, "sim.robot.max_slope")?;
        unit(r.slope_slowdown, "sim.robot.slope_slowdown")?;
        let l = &self.lidar;
        check(
            (1..=100_000).contains(&l.beams),
            "sim.lidar.beams",
            "must be in 1..=100000",
        )?;
        check(
            l.fov_deg > 0.0 && l.fov_deg <= 360.0,
            "sim.lidar.fov_deg",
            "must be in (0, 360]",
        )?;
        nonneg(l.range_min, "sim.lidar.range_min")?;
        pos(l.range_max, "sim.lidar.range_max")?;
        check(
            l.range_min < l.range_max,
            "sim.lidar.range_min",
            "must be below range_max",
        )?;
        check(
            l.range_max <= 100.0,
            "sim.lidar.range_max",
            "must be at most 100 m",
        )?;
        nonneg(l.noise_sd, "sim.lidar.noise_sd")?;
        unit(l.dropout, "sim.lidar.dropout")?;
        let o = &self.odometry;
        nonneg(o.linear_noise, "sim.odometry.linear_noise")?;
        nonneg(o.angular_noise, "sim.odometry.angular_noise")?;
        check(
            o.linear_bias.is_finite() && o.linear_bias.abs() < 1.0,
            "sim.odometry.linear_bias",
            "must be in (-1, 1)",
        )?;
        check(
            o.angular_bias.is_finite(),
            "sim.odometry.angular_bias",
            "must be finite",
        )?;
        let e = &self.elevation;
        check(
            (1..=512).contains(&e.cells),
            "sim.elevation.cells",
            "must be in 1..=512",
        )?;
        pos(e.resolution, "sim.elevation.resolution")?;
        pos(e.rate_hz, "sim.elevation.rate_hz")?;
        let c = &self.coverage;
        pos(c.range, "sim.coverage.range")?;
        pos(c.resolution, "sim.coverage.resolution")?;
        check(
            c.resolution <= 0.25,
            "sim.coverage.resolution",
            "must be 0.25 m or finer",
        )?;
        pos(c.rate_hz, "sim.coverage.rate_hz")?;
        check(
            (8..=100_000).contains(&c.rays),
            "sim.coverage.rays",
            "must be in 8..=100000",
        )?;
        let ep = &self.episode;
        pos(ep.goal_radius, "sim.episode.goal_radius")?;
        pos(ep.time_limit_factor, "sim.episode.time_limit_factor")?;
        nonneg(ep.min_time_limit_s, "sim.episode.min_time_limit_s")?;
        pos(ep.sensor_timeout_s, "sim.episode.sensor_timeout_s")?;
        self.faults.validate()?;
        let s = &self.scenario;
        check(
            s.size.is_finite() && (5.0..=1000.0).contains(&s.size),
            "sim.scenario.size",
            &format!("must be in [5, 1000] m, got {}", s.size),
        )?;
        check(
            (1..=1000).contains(&s.pairs_per_world),
            "sim.scenario.pairs_per_world",
            "must be in 1..=1000",
        )?;
        unit(
            s.min_goal_distance_frac,
            "sim.scenario.min_goal_distance_frac",
        )?;
        unit(
            s.max_goal_distance_frac,
            "sim.scenario.max_goal_distance_frac",
        )?;
        check(
            s.min_goal_distance_frac <= s.max_goal_distance_frac,
            "sim.scenario.min_goal_distance_frac",
            "must not exceed max_goal_distance_frac",
        )?;
        nonneg(s.density, "sim.scenario.density")?;
        check(
            s.density <= 10.0,
            "sim.scenario.density",
            "must be at most 10",
        )?;
        nonneg(s.map_landmark_density, "sim.scenario.map_landmark_density")?;
        pos(s.planner_resolution, "sim.scenario.planner_resolution")?;
        let d = &self.oracle;
        check(
            d.fov_deg > 0.0 && d.fov_deg <= 360.0,
            "sim.oracle.fov_deg",
            "must be in (0, 360]",
        )?;
        pos(d.max_range, "sim.oracle.max_range")?;
        pos(d.rate_hz, "sim.oracle.rate_hz")?;
        unit(d.false_negative, "sim.oracle.false_negative")?;
        check(
            d.false_positive_rate.is_finite() && (0.0..=100.0).contains(&d.false_positive_rate),
            "sim.oracle.false_positive_rate",
            "must be in [0, 100]",
        )?;
        nonneg(d.bearing_noise_sd, "sim.oracle.bearing_noise_sd")?;
        nonneg(d.range_noise_frac, "sim.oracle.range_noise_frac")?;
        nonneg(d.feature_noise_sd, "sim.oracle.feature_noise_sd")?;
        check(
            (1..=4096).contains(&d.feature_len),
            "sim.oracle.feature_len",
            "must be in 1..=4096",
        )?;
        check(
            s.planner_resolution <= 1.0,
            "sim.scenario.planner_resolution",
            "must be at most 1 m",
        )?;
        Ok(())
    }
}

/// Oracle detector settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OracleConfig {
    /// Horizontal field of view of the camera, degrees.
    pub fov_deg: f64,
    /// Maximum detection range, metres (also the coverage range by default).
    pub max_range: f64,
    /// Detection rate, Hz.
    pub rate_hz: f64,
    /// Probability that a visible landmark is missed.
    pub false_negative: f64,
    /// Expected spurious detections per frame.
    pub false_positive_rate: f64,
    /// Bearing noise standard deviation, radians.
    pub bearing_noise_sd: f64,
    /// Range noise standard deviation, as a fraction of the range.
    pub range_noise_frac: f64,
    /// Feature noise standard deviation (per component).
    pub feature_noise_sd: f64,
    /// Length of the feature vector `f` (contract: 64).
    pub feature_len: usize,
}

impl Default for OracleConfig {
    fn default() -> Self {
        Self {
            fov_deg: 90.0,
            max_range: 10.0,
            rate_hz: 2.0,
            false_negative: 0.1,
            false_positive_rate: 0.05,
            bearing_noise_sd: 0.02,
            range_noise_frac: 0.03,
            feature_noise_sd: 0.03,
            feature_len: 64,
        }
    }
}
