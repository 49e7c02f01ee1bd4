//! Extra training seeds: every shipped seed of a learned method evaluated
//! again on exactly the episodes of the main evaluation (the plan rerun
//! with `[learned] weights.<method>` pointing at the seed's folder). The
//! spread section ([`crate::report::seeds`]) tabulates what this returns.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::learned::is_learned;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::paths::resolve;
use crate::plan::EvalPlan;
use std::collections::BTreeSet;
use std::path::PathBuf;

/// The folder under `[learned] dir` that holds the extra training seeds.
pub const SEEDS_DIR: &str = "seeds";

/// The extra training seeds shipped for `method`: `(N, folder)` for every
/// `<[learned] dir>/seeds/<method>/seed<N>/` with N >= 1 that holds a
/// `meta.safetensors`, by N.
pub fn extra_seed_dirs(cfg: &TopoNavConfig, method: &str) -> Vec<(u64, PathBuf)> {
    let root = resolve(&cfg.learned.dir).join(SEEDS_DIR).join(method);
    let mut out: Vec<(u64, PathBuf)> = std::fs::read_dir(&root)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_str()?.to_string();
            let n: u64 = name.strip_prefix("seed")?.parse().ok()?;
            let dir = e.path();
            (n >= 1 && dir.join("meta.safetensors").is_file()).then_some((n, dir))
        })
        .collect();
    out.sort();
    out
}

/// The extra seeds to run: for each learned method of `methods` with
/// shipped extra seeds and no `[learned] weights.<method>` override, its
/// `(N, folder)` list. Empty when `[learned] seed_spread` is off.
pub fn seed_methods(methods: &[String], cfg: &TopoNavConfig) -> Vec<(String, Vec<(u64, PathBuf)>)> {
    if !cfg.learned.seed_spread {
        return Vec::new();
    }
    methods
        .iter()
        .filter(|m| is_learned(m) && !cfg.learned.weights.contains_key(*m))
        .filter(|m| {
            cfg.learned
                .seed_spread_methods
                .as_ref()
                .is_none_or(|only| only.contains(m))
        })
        .map(|m| (m.clone(), extra_seed_dirs(cfg, m)))
        .filter(|(_, s)| !s.is_empty())
        .collect()
}

/// One method's evaluation with one training seed's weights.
#[derive(Debug, Clone)]
pub struct SeedRecords {
    /// Method name (as in the records).
    pub method: String,
    /// Training seed (0: the shipped weights of the main evaluation).
    pub seed: u64,
    /// The weights folder.
    pub weights: PathBuf,
    /// Its episodes, sorted as `run_plan` sorts them.
    pub records: Vec<EpisodeRecord>,
}

/// Runs every extra seed of `seeds` (from [`seed_methods`]) on the plan's
/// episodes: one `run_plan` per seed number over the methods that have it,
/// with `[learned] weights.<method>` pointing at the seed's folder.
/// `progress(done, total)` counts over all of them. Errors if a seed's
/// episodes differ from the main evaluation's `main` records.
pub fn run_extra_seeds(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    seeds: &[(String, Vec<(u64, PathBuf)>)],
    main: &[EpisodeRecord],
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<Vec<SeedRecords>, EvalError> {
    let numbers: BTreeSet<u64> = seeds
        .iter()
        .flat_map(|(_, s)| s.iter().map(|x| x.0))
        .collect();
    let per_method = plan.episodes * plan.scenarios.len();
    let total = seeds.iter().map(|(_, s)| s.len()).sum::<usize>() * per_method;
    progress(0, total);
    let mut offset = 0;
    let mut out = Vec::new();
    for n in numbers {
        let mut c = cfg.clone();
        let mut methods = Vec::new();
        for (m, list) in seeds {
            if let Some((_, dir)) = list.iter().find(|x| x.0 == n) {
                c.learned
                    .weights
                    .insert(m.clone(), dir.display().to_string());
                methods.push((m.clone(), dir.clone()));
            }
        }
        let p = EvalPlan {
            methods: methods.iter().map(|x| x.0.clone()).collect(),
            ..plan.clone()
        };
        let recs = crate::evaluate::run_plan_sharing(
            &p,
            &c,
            jobs,
            &|d, _| progress(offset + d, total),
            models,
        )?;
        offset += p.methods.len() * per_method;
        for (m, dir) in methods {
            let mine: Vec<EpisodeRecord> = recs.iter().filter(|r| r.method == m).cloned().collect();
            // Both come sorted by (scenario, world, pair): compare in order.
            let key =
                |r: &EpisodeRecord| (r.scenario.clone(), r.world_seed, r.pair, r.episode_seed);
            if !mine
                .iter()
                .map(key)
                .eq(main.iter().filter(|r| r.method == m).map(key))
            {
                return Err(EvalError::Internal {
                    message: format!(
                        "seed spread: the episodes of `{m}` seed {n} differ from the main \
                         evaluation's"
                    ),
                });
            }
            out.push(SeedRecords {
                method: m,
                seed: n,
                weights: dir,
                records: mine,
            });
        }
    }
    Ok(out)
}
