//! `toponav eval --benchmark barn`: every method on BARN worlds under the
//! BARN Challenge's protocol (`toponav_sim::scenario::barn_sim_config`);
//! results.json, episodes.csv, barn.json, REPORT.md with the "BARN"
//! section and its plot, run_info.json. Journalled like every eval, so
//! `--resume DIR` continues it.

use super::common::{load_config, out_dir, prepare_out_dir, warn_seed, EVAL_DEFAULT_SEED};
use super::eval_shared::{open_journal, write_run_info, EvalProgress};
use crate::exit::bad;
use anyhow::Result;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use toponav_eval::barn::BarnSummary;
use toponav_eval::evaluate::{run_plan_with, EvalPlan, RunOptions, ScenarioSource};
use toponav_eval::io::{write_atomic, write_json};
use toponav_eval::journal::fingerprint;
use toponav_eval::methods::{default_methods, MethodRegistry};
use toponav_eval::renamed::{register_with_limits, register_with_weights};
use toponav_eval::report::barn::{
    barn_section, summaries, BarnReportInput, DWA_AT_MOVE_BASE_LIMITS, FINE_TUNED_SUFFIX,
    MOVE_BASE_V_MAX, MOVE_BASE_W_MAX,
};
use toponav_eval::TopoNavConfig;
use toponav_sim::scenario::{barn_sim_config, BarnDataset, BARN_WORLDS};

/// The challenge's runs per world.
pub const BARN_DEFAULT_RUNS: usize = 10;
/// Most runs per world one evaluation may ask for.
pub const BARN_MAX_RUNS: usize = 1000;
/// Label of the BARN scenario in results.
pub const BARN_LABEL: &str = "barn";

/// What `--benchmark barn` takes from `toponav eval`'s flags.
#[derive(Debug, Default)]
pub struct BarnArgs {
    /// `--methods`.
    pub methods: Option<Vec<String>>,
    /// `--worlds`: `test` (default), `all`, or indices.
    pub worlds: Option<String>,
    /// `--runs`.
    pub runs: Option<usize>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--jobs`.
    pub jobs: usize,
    /// `--config`.
    pub config: Option<PathBuf>,
    /// `--out`.
    pub out: Option<PathBuf>,
    /// `--resume`.
    pub resume: Option<PathBuf>,
    /// `--fine-tuned METHOD=DIR,...`.
    pub fine_tuned: Option<Vec<String>>,
}

/// How the plan was built (the journal header's `invocation`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarnInvocation {
    /// Always `"barn"`.
    pub benchmark: String,
    /// BARN world indices, in plan order.
    pub worlds: Vec<usize>,
    /// Runs per world.
    pub runs: usize,
    /// Methods.
    pub methods: Vec<String>,
    /// First world seed.
    pub seed: u64,
    /// Extra rows: (row name, learned method, weights folder); the row is
    /// the method with those weights (`--fine-tuned`).
    #[serde(default)]
    pub fine_tuned: Vec<(String, String, String)>,
}

/// Parses `--fine-tuned METHOD=DIR` items into (row, method, folder).
fn parse_fine_tuned(items: &[String]) -> Result<Vec<(String, String, String)>> {
    let mut out: Vec<(String, String, String)> = Vec::new();
    for it in items.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        let (m, d) = it.split_once('=').ok_or_else(|| {
            bad(format!(
                "--fine-tuned: `{it}` is not METHOD=DIR (for example toponav=runs/train/x/weights)"
            ))
        })?;
        let (m, d) = (m.trim(), d.trim());
        if !toponav_eval::learned::is_learned(m) {
            return Err(bad(format!(
                "--fine-tuned: `{m}` is not a learned method, so it has no weights to replace"
            )));
        }
        if !std::path::Path::new(d).is_dir() {
            return Err(bad(format!(
                "--fine-tuned: {d}: no such folder (the weights of a `toponav train \
                 --benchmark barn` run: OUT/weights)"
            )));
        }
        let row = format!("{m}{FINE_TUNED_SUFFIX}");
        if out.iter().any(|x| x.0 == row) {
            return Err(bad(format!("--fine-tuned: `{m}` is given more than once")));
        }
        out.push((row, m.to_string(), d.to_string()));
    }
    Ok(out)
}

/// Parses `--worlds`: `test` (the challenge's 50: 0, 6, ..., 294), `all`,
/// or comma-separated indices 0-299, each once.
pub fn parse_worlds(s: &str) -> Result<Vec<usize>> {
    match s.trim() {
        "test" => return Ok(BarnDataset::test_worlds()),
        "all" => return Ok((0..BARN_WORLDS).collect()),
        _ => {}
    }
    let mut out = Vec::new();
    for t in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let i: usize = t.parse().map_err(|_| {
            bad(format!(
                "--worlds: `{t}` is not a world index; give `test`, `all` or indices 0-{}",
                BARN_WORLDS - 1
            ))
        })?;
        if i >= BARN_WORLDS {
            return Err(bad(format!(
                "--worlds: {i} is past the last BARN world ({})",
                BARN_WORLDS - 1
            )));
        }
        if out.contains(&i) {
            return Err(bad(format!("--worlds: {i} is given more than once")));
        }
        out.push(i);
    }
    if out.is_empty() {
        return Err(bad("--worlds: give `test`, `all` or at least one index"));
    }
    Ok(out)
}

/// The invocation from the flags, or on `--resume` from the journal (flags
/// given must agree with it).
fn invocation(a: &BarnArgs, saved: Option<BarnInvocation>) -> Result<BarnInvocation> {
    let methods = a.methods.as_ref().map(|m| {
        m.iter()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
    });
    let worlds = a.worlds.as_deref().map(parse_worlds).transpose()?;
    let fine_tuned = a.fine_tuned.as_deref().map(parse_fine_tuned).transpose()?;
    if let Some(s) = saved {
        let differs = methods.as_ref().is_some_and(|m| *m != s.methods)
            || fine_tuned.as_ref().is_some_and(|f| *f != s.fine_tuned)
            || worlds.as_ref().is_some_and(|w| *w != s.worlds)
            || a.runs.is_some_and(|r| r != s.runs)
            || a.seed.is_some_and(|x| x != s.seed);
        if differs {
            return Err(bad(
                "--resume: --methods, --worlds, --runs, --seed and --fine-tuned must agree with \
                 the resumed run's (leave them out to take its own)",
            ));
        }
        return Ok(s);
    }
    let runs = a.runs.unwrap_or(BARN_DEFAULT_RUNS);
    if !(1..=BARN_MAX_RUNS).contains(&runs) {
        return Err(bad(format!(
            "--runs: must be between 1 and {BARN_MAX_RUNS}, got {runs}"
        )));
    }
    let methods =
        methods.unwrap_or_else(|| default_methods().into_iter().map(String::from).collect());
    if methods.is_empty() {
        return Err(bad("--methods: give at least one method"));
    }
    if let Some(d) = super::eval::first_repeated(&methods) {
        return Err(bad(format!(
            "--methods: `{d}` is given more than once; list each name once"
        )));
    }
    let seed = a.seed.unwrap_or(EVAL_DEFAULT_SEED);
    if seed.checked_add(BARN_WORLDS as u64).is_none() {
        return Err(bad(format!(
            "--seed: {seed} + a BARN index runs past the largest seed"
        )));
    }
    Ok(BarnInvocation {
        benchmark: "barn".into(),
        worlds: worlds.unwrap_or_else(BarnDataset::test_worlds),
        runs,
        methods,
        seed,
        fine_tuned: fine_tuned.unwrap_or_default(),
    })
}

/// The plan: the worlds of `inv` with its runs as pairs, its methods, the
/// fine-tuned rows and, when `dwa` runs, `dwa` at move_base's limits.
fn plan_for(inv: &BarnInvocation, cfg: &TopoNavConfig) -> Result<EvalPlan> {
    let data = BarnDataset::embedded();
    let worlds = inv
        .worlds
        .iter()
        .map(|&i| {
            let w = data.world(i, &cfg.sim, inv.runs)?;
            Ok((inv.seed + i as u64, Arc::new(w)))
        })
        .collect::<Result<Vec<_>>>()?;
    let capped = inv.methods.iter().any(|m| m == "dwa");
    Ok(EvalPlan {
        scenarios: vec![ScenarioSource::Set {
            label: BARN_LABEL.into(),
            worlds,
        }],
        methods: inv
            .methods
            .iter()
            .cloned()
            .chain(inv.fine_tuned.iter().map(|f| f.0.clone()))
            .chain(capped.then(|| DWA_AT_MOVE_BASE_LIMITS.to_string()))
            .collect(),
        episodes: inv.worlds.len() * inv.runs,
        seed: inv.seed,
    })
}

/// The rows that are not built-in methods: the fine-tuned ones and `dwa`
/// at move_base's limits.
fn registry_for(inv: &BarnInvocation) -> Result<MethodRegistry> {
    let mut registry = MethodRegistry::new();
    for (row, method, dir) in &inv.fine_tuned {
        register_with_weights(&mut registry, row, method, dir)?;
    }
    register_with_limits(
        &mut registry,
        DWA_AT_MOVE_BASE_LIMITS,
        "dwa",
        MOVE_BASE_V_MAX,
        MOVE_BASE_W_MAX,
    )?;
    Ok(registry)
}

/// barn.json and REPORT.md (with its plots); returns the summary rows.
fn write_barn_files(
    dir: &Path,
    inv: &BarnInvocation,
    input: &BarnReportInput<'_>,
) -> Result<Vec<(String, BarnSummary)>> {
    let rows = summaries(input);
    write_json(
        &dir.join("barn.json"),
        &json!({"schema": 1, "invocation": inv, "rows": rows.iter()
            .map(|(m, s)| json!({"method": m, "summary": s})).collect::<Vec<_>>()}),
    )?;
    let mut report = String::from(
        "# TopoNav on BARN\n\nWritten by `toponav eval --benchmark barn`; see the README's \
         \"BARN\" section for the command.\n\n",
    );
    report.push_str(&barn_section(input, dir)?);
    write_atomic(&dir.join("REPORT.md"), report.as_bytes())?;
    Ok(rows)
}

/// Runs the BARN evaluation.
pub fn run(a: BarnArgs, saved: Option<BarnInvocation>) -> Result<()> {
    let inv = invocation(&a, saved)?;
    warn_seed(inv.seed, "eval --benchmark barn");
    let config_path = a
        .config
        .clone()
        .or_else(|| a.resume.as_ref().map(|d| d.join("config.toml")));
    let mut cfg = load_config(config_path.as_deref(), None)?;
    cfg.sim = barn_sim_config(&cfg.sim);
    cfg.validate()?;
    let plan = plan_for(&inv, &cfg)?;
    let dir = match &a.resume {
        Some(d) => d.clone(),
        None => out_dir(a.out.clone(), &format!("eval-barn-{}", inv.seed)),
    };
    prepare_out_dir(&dir)?;
    let journal = open_journal(
        &dir,
        fingerprint(&plan, &cfg)?,
        serde_json::to_value(&inv)?,
        a.resume.is_some(),
        &cfg,
    )?;
    let started = Instant::now();
    let pbar = EvalProgress::new("BARN runs");
    let registry = registry_for(&inv)?;
    let opts = RunOptions {
        journal: Some(&journal),
        methods: Some(&registry),
        models: None,
    };
    let progress = |done: usize, total: usize| pbar.update(done, total);
    let records = run_plan_with(&plan, &cfg, a.jobs, &progress, opts)?;
    pbar.bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    toponav_eval::user_run::write_results(&dir, &plan, &cfg, &records)?;
    let input = BarnReportInput {
        records: &records,
        methods: &plan.methods,
        seed: inv.seed,
        runs: inv.runs,
        fine_tuned: &inv.fine_tuned,
    };
    let rows = write_barn_files(&dir, &inv, &input)?;
    let run_now = pbar.run_now(records.len());
    write_run_info(&dir, a.jobs, wall, run_now, records.len())?;
    for (m, s) in &rows {
        println!(
            "{m:<28} success {:>5.1} %  collision {:>5.1} %  timeout {:>5.1} %  metric {:.3}",
            100.0 * s.success,
            100.0 * s.collision,
            100.0 * s.timeout,
            s.metric
        );
    }
    println!(
        "{run_now} runs in {wall:.1} s on {} threads; wrote {}",
        a.jobs,
        dir.display()
    );
    Ok(())
}
