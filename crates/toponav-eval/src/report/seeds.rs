//! The REPORT.md section "Spread across training seeds" and `seeds.json`.
//!
//! Seed 0 of a learned method is its shipped weights folder
//! (`<[learned] dir>/<method>/`, the rows of `results.json`); extra
//! training seeds (`toponav train --seed N`, same budget) are shipped in
//! `<[learned] dir>/seeds/<method>/seed<N>/`, N >= 1, each with its
//! `weights.json`. Each extra seed is evaluated on exactly the episodes of
//! the main evaluation (the plan is rerun with `[learned] weights.<method>`
//! pointing at the seed's folder: same worlds, start/goal pairs, episode
//! seeds and detector, checked), and the section tabulates per scenario the
//! success rate and SPL of every seed, their mean, sample SD and range
//! across seeds, beside seed 0's 95 % interval across episodes (Wilson for
//! success, bootstrap for SPL, as in `results.json`). The seed runs never
//! enter `results.json`; their numbers go to `seeds.json`. A method whose
//! seed 0 is replaced by `[learned] weights.<method>` is skipped (the
//! shipped seeds are not seeds of those weights); `[learned] seed_spread =
//! false` turns it all off.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::experiments::seeds::{run_extra_seeds, seed_methods, SeedRecords, SEEDS_DIR};
use crate::io::write_json;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::plan::EvalPlan;
use crate::results::aggregate;
use serde::Serialize;
use std::collections::BTreeSet;
use std::fmt::Write;
use std::path::Path;

/// One (method, scenario, seed) of `seeds.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedCell {
    /// Training seed (0: the shipped weights).
    pub seed: u64,
    /// Weights folder.
    pub weights: String,
    /// Episodes.
    pub n: usize,
    /// Success rate, fraction.
    pub success_rate: f64,
    /// Wilson 95 % interval across episodes.
    pub success_rate_ci95: [f64; 2],
    /// SPL.
    pub spl: f64,
    /// Bootstrap 95 % interval across episodes.
    pub spl_ci95: [f64; 2],
}

impl SeedCell {
    /// `(value, 95 % interval across episodes)` of the success rate or SPL.
    pub fn metric(&self, success: bool) -> (f64, [f64; 2]) {
        match success {
            true => (self.success_rate, self.success_rate_ci95),
            false => (self.spl, self.spl_ci95),
        }
    }
}

/// Mean, sample standard deviation (n - 1; 0 for one value) and range of
/// one metric across seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    /// Mean across seeds.
    pub mean: f64,
    /// Sample standard deviation across seeds.
    pub sd: f64,
    /// Smallest seed's value.
    pub min: f64,
    /// Largest seed's value.
    pub max: f64,
}

impl Spread {
    /// The spread of `v` (not empty).
    pub fn of(v: &[f64]) -> Spread {
        let mean = crate::stats::mean(v);
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64;
        Spread {
            mean,
            sd: var.sqrt(),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// A learned method on one scenario across its training seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedSpread {
    /// Method.
    pub method: String,
    /// Scenario label.
    pub scenario: String,
    /// Seed 0 first, then the extra seeds by number.
    pub seeds: Vec<SeedCell>,
    /// Success rate across seeds.
    pub success_rate: Spread,
    /// SPL across seeds.
    pub spl: Spread,
}

/// Per (method, scenario) spreads from the seed runs (`runs`, seed 0
/// included), in the order of `methods` and `scenarios`. Seed 0's cell
/// is aggregated exactly as its `results.json` row (same bootstrap key).
pub fn summarize(
    runs: &[SeedRecords],
    scenarios: &[String],
    methods: &[String],
) -> Vec<SeedSpread> {
    let mut out = Vec::new();
    for m in methods {
        for s in scenarios {
            let mut seeds: Vec<SeedCell> = Vec::new();
            for r in runs.iter().filter(|r| &r.method == m) {
                let recs: Vec<&EpisodeRecord> =
                    r.records.iter().filter(|e| &e.scenario == s).collect();
                if recs.is_empty() {
                    continue;
                }
                // Seed 0 keeps its results.json bootstrap key.
                let key = format!("{m}@seed{}", r.seed);
                let row = aggregate(s, if r.seed == 0 { m } else { &key }, &recs);
                seeds.push(SeedCell {
                    seed: r.seed,
                    weights: r.weights.display().to_string(),
                    n: row.episodes,
                    success_rate: row.success_rate,
                    success_rate_ci95: row.success_rate_ci95,
                    spl: row.spl,
                    spl_ci95: row.spl_ci95.unwrap_or([row.spl; 2]),
                });
            }
            seeds.sort_by_key(|c| c.seed);
            if seeds.len() < 2 || seeds[0].seed != 0 {
                continue;
            }
            let of = |f: fn(&SeedCell) -> f64| Spread::of(&seeds.iter().map(f).collect::<Vec<_>>());
            out.push(SeedSpread {
                method: m.clone(),
                scenario: s.clone(),
                success_rate: of(|c| c.success_rate),
                spl: of(|c| c.spl),
                seeds,
            });
        }
    }
    out
}

/// The success (or SPL) table: a column per seed, mean +- SD, range and
/// seed 0's interval across episodes, then a computed comparison.
fn table(s: &mut String, spreads: &[SeedSpread], success: bool) {
    let (title, k, d) = match success {
        true => ("Success rate (%)", 100.0, 1),
        false => ("SPL", 1.0, 3),
    };
    let f = |v: f64| format!("{:.d$}", v * k);
    let all: BTreeSet<u64> = spreads
        .iter()
        .flat_map(|x| x.seeds.iter().map(|c| c.seed))
        .collect();
    let cols: String = all.iter().map(|n| format!(" Seed {n} |")).collect();
    let _ = writeln!(
        s,
        "### {title}\n\n| Method | Scenario | Episodes |{cols} Mean ± SD across seeds | \
         Min–max across seeds | Seed 0: 95 % CI across episodes |\n|---|---|---|{}---|---|---|",
        "---|".repeat(all.len())
    );
    let (mut outside, mut sds, mut halves) = (0, Vec::new(), Vec::new());
    for x in spreads {
        let cell = |n: &u64| {
            x.seeds
                .iter()
                .find(|c| c.seed == *n)
                .map(|c| f(c.metric(success).0))
        };
        let by_seed: String = all
            .iter()
            .map(|n| format!(" {} |", cell(n).unwrap_or("—".into())))
            .collect();
        let sp = Spread::of(
            &x.seeds
                .iter()
                .map(|c| c.metric(success).0)
                .collect::<Vec<_>>(),
        );
        let ci = x.seeds[0].metric(success).1;
        let _ = writeln!(
            s,
            "| {} | {} | {} |{by_seed} {} ± {} | {}–{} | [{}, {}] |",
            x.method,
            x.scenario,
            x.seeds[0].n,
            f(sp.mean),
            f(sp.sd),
            f(sp.min),
            f(sp.max),
            f(ci[0]),
            f(ci[1])
        );
        let out = |c: &SeedCell| c.metric(success).0 < ci[0] || c.metric(success).0 > ci[1];
        outside += usize::from(x.seeds[1..].iter().any(out));
        sds.push(sp.sd);
        halves.push((ci[1] - ci[0]) / 2.0);
    }
    let _ = writeln!(
        s,
        "\nIn {outside} of {} rows another seed lies outside seed 0's 95 % interval across episodes. \
         Mean SD across seeds: {}; mean half-width of seed 0's interval across episodes: {}{}.\n",
        spreads.len(),
        f(crate::stats::mean(&sds)),
        f(crate::stats::mean(&halves)),
        if success { " (percentage points)" } else { "" }
    );
}

/// Markdown of the section for `spreads` (empty when there are none).
/// `dir` is the `[learned] dir` the folders were found in.
pub fn render_section(spreads: &[SeedSpread], episodes: usize, dir: &str) -> String {
    if spreads.is_empty() {
        return String::new();
    }
    let mut s = String::from("## Spread across training seeds\n\n");
    let _ = writeln!(
        s,
        "Seed 0 is the shipped weights (`{dir}/<method>/`, the rows above and in `results.json`); \
         seeds 1 and up are the same training run with `toponav train --seed N` (same budget; \
         `{dir}/{SEEDS_DIR}/<method>/seedN/`, each with its `weights.json`). Every seed is evaluated on \
         exactly the same {episodes} episodes per scenario as the tables above (same worlds, start/goal \
         pairs, episode seeds and detector). SD is the sample standard deviation across seeds (n − 1). \
         These runs are not in `results.json`; `seeds.json` holds every seed's numbers.\n"
    );
    table(&mut s, spreads, true);
    table(&mut s, spreads, false);
    s
}

/// The whole step of `toponav eval`: runs the extra seeds of the plan's
/// learned methods on the episodes of `records` (the main evaluation,
/// seed 0), writes `out_dir/seeds.json` and returns the REPORT.md section.
/// Nothing to run (or `[learned] seed_spread = false`): an empty string,
/// and a stale `seeds.json` is removed.
pub fn seed_spread_section(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    records: &[EpisodeRecord],
    out_dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<String, EvalError> {
    let seeds = seed_methods(&plan.methods, cfg);
    let json = out_dir.join("seeds.json");
    if seeds.is_empty() {
        let _ = std::fs::remove_file(&json);
        return Ok(String::new());
    }
    let what: Vec<String> = seeds
        .iter()
        .map(|(m, s)| format!("{m} {:?}", s.iter().map(|x| x.0).collect::<Vec<_>>()))
        .collect();
    eprintln!(
        "spread across training seeds ([learned] seed_spread): {} on the same {} episodes per scenario",
        what.join(", "), plan.episodes
    );
    let mut runs = run_extra_seeds(plan, cfg, &seeds, records, jobs, progress, models)?;
    for (m, _) in &seeds {
        runs.push(SeedRecords {
            method: m.clone(),
            seed: 0,
            weights: cfg.learned.weights_dir(m),
            records: records.iter().filter(|r| &r.method == m).cloned().collect(),
        });
    }
    let labels = plan.labels();
    let methods: Vec<String> = seeds.iter().map(|x| x.0.clone()).collect();
    let spreads = summarize(&runs, &labels, &methods);
    let file = serde_json::json!({"schema": 1, "plan": plan.record(), "spreads": spreads});
    write_json(&json, &file)?;
    Ok(render_section(&spreads, plan.episodes, &cfg.learned.dir))
}
