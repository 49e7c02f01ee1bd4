//! Per-episode records and the paper's metrics plus SPL / SoftSPL.

use serde::{Deserialize, Serialize};

/// One evaluated episode (a row of `episodes.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Scenario label (`open`, `features`, `terrain`, `map:NAME`, `world:NAME`).
    pub scenario: String,
    /// Method contract name.
    pub method: String,
    /// World seed.
    pub world_seed: u64,
    /// Index of the start/goal pair within the world.
    pub pair: usize,
    /// Seed of sensor noise and the agent's randomness.
    pub episode_seed: u64,
    /// Reached the goal within the time limit.
    pub success: bool,
    /// Episode duration, seconds.
    pub time_s: f64,
    /// Distance driven, metres.
    pub path_length_m: f64,
    /// Exploration coverage, fraction in [0, 1].
    pub coverage: f64,
    /// Collision events.
    pub collisions: u32,
    /// Ended by the time limit.
    pub timed_out: bool,
    /// Grid-planner shortest path, metres.
    pub shortest_path_m: f64,
    /// Straight-line start-goal distance, metres.
    pub start_goal_distance_m: f64,
    /// Distance to the goal at the end, metres.
    pub final_goal_distance_m: f64,
    /// Time limit, seconds.
    pub time_limit_s: f64,
    /// Nodes of the method's topological map at the end (methods without
    /// a map: `None`).
    #[serde(default)]
    pub map_nodes: Option<u32>,
    /// Times the harness stopped the robot because the LiDAR or odometry
    /// data was stale or frozen (`toponav_core::StaleGuard`).
    #[serde(default)]
    pub stale_stops: u32,
}

impl EpisodeRecord {
    /// SPL term (Anderson et al., 2018): `S * l / max(l, p)`.
    pub fn spl(&self) -> f64 {
        if !self.success {
            return 0.0;
        }
        let l = self.shortest_path_m;
        l / l.max(self.path_length_m).max(1e-9)
    }

    /// SoftSPL term (Datta et al., 2021): `(1 - d_T / d_0) * l / max(l, p)`,
    /// with progress clamped to [0, 1]; successful episodes count progress 1.
    pub fn soft_spl(&self) -> f64 {
        let progress = if self.success {
            1.0
        } else {
            (1.0 - self.final_goal_distance_m / self.start_goal_distance_m.max(1e-9))
                .clamp(0.0, 1.0)
        };
        let l = self.shortest_path_m;
        progress * l / l.max(self.path_length_m).max(1e-9)
    }

    /// Header line of `episodes.csv`.
    pub const CSV_HEADER: &'static str = "scenario,method,world_seed,pair,episode_seed,success,time_s,path_length_m,coverage,collisions,timed_out,shortest_path_m,start_goal_distance_m,final_goal_distance_m,time_limit_s,spl,soft_spl,map_nodes,stale_stops";

    /// One CSV line (no newline), fixed precision so files are reproducible.
    pub fn csv_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{:.3},{:.4},{:.5},{},{},{:.4},{:.4},{:.4},{:.2},{:.5},{:.5},{},{}",
            self.scenario,
            self.method,
            self.world_seed,
            self.pair,
            self.episode_seed,
            self.success as u8,
            self.time_s,
            self.path_length_m,
            self.coverage,
            self.collisions,
            self.timed_out as u8,
            self.shortest_path_m,
            self.start_goal_distance_m,
            self.final_goal_distance_m,
            self.time_limit_s,
            self.spl(),
            self.soft_spl(),
            self.map_nodes.map(|n| n.to_string()).unwrap_or_default(),
            self.stale_stops
        )
    }
}

/// A finished episode for report tests: scenario `open`, shortest path
/// 10 m, 10 s, times out when it fails.
#[cfg(test)]
pub(crate) fn sample_record(
    method: &str,
    world_seed: u64,
    pair: usize,
    success: bool,
    path_length_m: f64,
) -> EpisodeRecord {
    EpisodeRecord {
        scenario: "open".into(),
        method: method.into(),
        world_seed,
        pair,
        episode_seed: 0,
        success,
        time_s: 10.0,
        path_length_m,
        coverage: 0.5,
        collisions: 0,
        timed_out: !success,
        shortest_path_m: 10.0,
        start_goal_distance_m: 10.0,
        final_goal_distance_m: 0.0,
        time_limit_s: 60.0,
        map_nodes: None,
        stale_stops: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(success: bool, path: f64, final_d: f64) -> EpisodeRecord {
        EpisodeRecord {
            map_nodes: None,
            stale_stops: 0,
            scenario: "open".into(),
            method: "dwa".into(),
            world_seed: 0,
            pair: 0,
            episode_seed: 0,
            success,
            time_s: 10.0,
            path_length_m: path,
            coverage: 0.5,
            collisions: 0,
            timed_out: !success,
            shortest_path_m: 10.0,
            start_goal_distance_m: 8.0,
            final_goal_distance_m: final_d,
            time_limit_s: 60.0,
        }
    }

    #[test]
    fn spl_and_soft_spl() {
        assert!((rec(true, 12.5, 0.3).spl() - 0.8).abs() < 1e-12);
        assert_eq!(rec(false, 12.5, 2.0).spl(), 0.0);
        assert!((rec(false, 12.5, 2.0).soft_spl() - 0.75 * 0.8).abs() < 1e-12);
        assert!(
            (rec(true, 9.0, 0.3).spl() - 1.0).abs() < 1e-12,
            "shorter than l caps at 1"
        );
    }
}
