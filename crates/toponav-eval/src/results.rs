//! Aggregation of episode records into `results.json` rows (the project's
//! contract): rates in [0, 1], times and lengths over successful episodes.

use crate::metrics::EpisodeRecord;
use crate::stats::{bootstrap_mean_ci95, mean, stable_hash, wilson_ci95};
use serde::{Deserialize, Serialize};

/// Bootstrap resamples for mean intervals.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// One row of `results.json`: a method on a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Scenario label.
    pub scenario: String,
    /// Method contract name.
    pub method: String,
    /// Episodes run.
    pub episodes: usize,
    /// Fraction of episodes that reached the goal in time.
    pub success_rate: f64,
    /// Wilson 95 % interval of the success rate.
    pub success_rate_ci95: [f64; 2],
    /// Mean navigation time of successful episodes, seconds (null if none).
    pub nav_time_s: Option<f64>,
    /// Bootstrap 95 % interval of `nav_time_s`.
    pub nav_time_s_ci95: Option<[f64; 2]>,
    /// Mean trajectory length of successful episodes, metres.
    pub trajectory_length_m: Option<f64>,
    /// Bootstrap 95 % interval of `trajectory_length_m`.
    pub trajectory_length_m_ci95: Option<[f64; 2]>,
    /// Mean exploration coverage over all episodes, fraction.
    pub coverage: f64,
    /// Bootstrap 95 % interval of `coverage`.
    pub coverage_ci95: Option<[f64; 2]>,
    /// Success weighted by path length (Anderson et al. 2018).
    pub spl: f64,
    /// Bootstrap 95 % interval of `spl`.
    pub spl_ci95: Option<[f64; 2]>,
    /// SoftSPL (Datta et al. 2021).
    pub soft_spl: f64,
    /// Bootstrap 95 % interval of `soft_spl`.
    pub soft_spl_ci95: Option<[f64; 2]>,
    /// Mean collision events per episode.
    pub collisions_per_episode: f64,
    /// Bootstrap 95 % interval of `collisions_per_episode`.
    pub collisions_per_episode_ci95: Option<[f64; 2]>,
    /// Fraction of episodes that ended by the time limit.
    pub timeout_rate: f64,
    /// Mean nodes of the topological map at the end of an episode (methods
    /// with a map only).
    #[serde(default)]
    pub map_nodes: Option<f64>,
}

fn ci(v: &[f64], key: &str) -> Option<[f64; 2]> {
    bootstrap_mean_ci95(v, BOOTSTRAP_RESAMPLES, stable_hash(key))
}

/// Aggregates the records of one (scenario, method).
pub fn aggregate(scenario: &str, method: &str, recs: &[&EpisodeRecord]) -> ResultRow {
    let n = recs.len();
    let ok: Vec<&&EpisodeRecord> = recs.iter().filter(|r| r.success).collect();
    let times: Vec<f64> = ok.iter().map(|r| r.time_s).collect();
    let lengths: Vec<f64> = ok.iter().map(|r| r.path_length_m).collect();
    let cov: Vec<f64> = recs.iter().map(|r| r.coverage).collect();
    let spl: Vec<f64> = recs.iter().map(|r| r.spl()).collect();
    let soft: Vec<f64> = recs.iter().map(|r| r.soft_spl()).collect();
    let coll: Vec<f64> = recs.iter().map(|r| r.collisions as f64).collect();
    let nodes: Vec<f64> = recs
        .iter()
        .filter_map(|r| r.map_nodes.map(f64::from))
        .collect();
    let key = |m: &str| format!("{scenario}/{method}/{m}");
    let some_mean = |v: &[f64]| (!v.is_empty()).then(|| mean(v));
    ResultRow {
        scenario: scenario.into(),
        method: method.into(),
        episodes: n,
        success_rate: if n == 0 {
            0.0
        } else {
            ok.len() as f64 / n as f64
        },
        success_rate_ci95: wilson_ci95(ok.len(), n),
        nav_time_s: some_mean(&times),
        nav_time_s_ci95: ci(&times, &key("time")),
        trajectory_length_m: some_mean(&lengths),
        trajectory_length_m_ci95: ci(&lengths, &key("length")),
        coverage: some_mean(&cov).unwrap_or(0.0),
        coverage_ci95: ci(&cov, &key("coverage")),
        spl: some_mean(&spl).unwrap_or(0.0),
        spl_ci95: ci(&spl, &key("spl")),
        soft_spl: some_mean(&soft).unwrap_or(0.0),
        soft_spl_ci95: ci(&soft, &key("soft_spl")),
        collisions_per_episode: some_mean(&coll).unwrap_or(0.0),
        collisions_per_episode_ci95: ci(&coll, &key("collisions")),
        timeout_rate: if n == 0 {
            0.0
        } else {
            recs.iter().filter(|r| r.timed_out).count() as f64 / n as f64
        },
        map_nodes: some_mean(&nodes),
    }
}

/// Rows for every (scenario, method) in `records`, in the order given.
pub fn aggregate_all(
    records: &[EpisodeRecord],
    scenarios: &[String],
    methods: &[String],
) -> Vec<ResultRow> {
    let mut rows = Vec::new();
    for s in scenarios {
        for m in methods {
            let recs: Vec<&EpisodeRecord> = records
                .iter()
                .filter(|r| &r.scenario == s && &r.method == m)
                .collect();
            if !recs.is_empty() {
                rows.push(aggregate(s, m, &recs));
            }
        }
    }
    rows
}

/// The whole `results.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ResultsFile {
    /// Format version.
    pub schema: u32,
    /// One row per (scenario, method).
    pub rows: Vec<ResultRow>,
    /// The resolved configuration and plan (nothing machine- or time-dependent).
    pub config: serde_json::Value,
}
