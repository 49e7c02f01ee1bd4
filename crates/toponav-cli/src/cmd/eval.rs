//! `toponav eval`: every method on every scenario, in parallel; results.json,
//! episodes.csv, REPORT.md, pictures and run_info.json. Every finished
//! episode goes to the journal `episodes.jsonl` as it finishes, so
//! `--resume DIR` continues an interrupted run without rerunning them.

use super::common::check_benchmark;
use super::common::{
    load_config, out_dir, prepare_out_dir, sources, warn_seed, write_config, EVAL_DEFAULT_SEED,
};
use super::eval_shared::{open_journal, resolve_jobs, write_run_info, EvalProgress};
use crate::exit::bad;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toponav_eval::evaluate::{run_plan_with, EvalPlan, RunOptions, ScenarioSource};
use toponav_eval::journal::{fingerprint, Journal, JOURNAL_FILE};
use toponav_eval::methods::default_methods;
use toponav_eval::report::full::{write_report, ReportInput, ReportParts, REFERENCE};
use toponav_eval::{EvalError, TopoNavConfig};
use toponav_sim::faults::FaultConfig;

/// Most episodes per scenario and method one evaluation may ask for (a
/// sweep of 10 000 fits ten times over; each episode keeps a record).
pub const MAX_EPISODES: usize = 100_000;

/// Arguments of `toponav eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Comma-separated scenarios (open, features, terrain) [default:
    /// open,features,terrain].
    #[arg(long, value_delimiter = ',')]
    scenarios: Option<Vec<String>>,
    /// Comma-separated methods (default: every method this build implements
    /// but the opt-in ones, which run when named: frontier-nearest,
    /// toponav-alg2, toponav-grid, toponav-grid-heuristic, ving-ridge,
    /// ltvn-ridge). The default set reports the spread across training
    /// seeds of `toponav` only (`[learned] seed_spread_methods`); named
    /// methods get theirs when extra seeds ship.
    #[arg(long, value_delimiter = ',')]
    methods: Option<Vec<String>>,
    /// Episodes per scenario and method (10 worlds x 10 start/goal pairs = 100; at most 100000).
    #[arg(long)]
    episodes: Option<usize>,
    /// First world seed (evaluation seeds: 2000000..2999999) [default: 2000000].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// 10 episodes per scenario and method instead of 100.
    #[arg(long)]
    quick: bool,
    /// Arena edge, metres.
    #[arg(long)]
    size: Option<f64>,
    /// Evaluate on a ROS map_server map (YAML) instead of the built-in scenarios.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Evaluate on a TOML world description instead of the built-in scenarios.
    #[arg(long)]
    world: Option<PathBuf>,
    /// Configuration file (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output folder (default: runs/eval-<seed>[-quick]).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continues the interrupted evaluation in DIR (its journal
    /// `episodes.jsonl` and `config.toml`), running only the episodes it
    /// had not finished. Flags left out are taken from DIR; flags given
    /// must agree with it.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Sensor faults for a robustness table: after the fault-free run,
    /// every method runs the same episodes again with each fault on its
    /// own (and all together), e.g. `lidar-dropout=0.3,odom-drift=0.02`.
    /// Faults: lidar-dropout, lidar-spurious (fractions), lidar-bias,
    /// lidar-noise (m), lidar-blackout (deg), odom-drift (fraction),
    /// odom-slip (probability per step), detector-fp (per frame),
    /// detector-fn (fraction), lidar-freeze, odom-freeze (s, once per
    /// episode), lidar-stop, odom-stop (s: stops for good then). Writes
    /// robustness.json and a REPORT.md section; results.json keeps the
    /// fault-free rows.
    #[arg(long, value_name = "KIND=VALUE,...")]
    faults: Option<String>,
    /// An outside benchmark instead of our scenarios: `barn`, the 300 BARN
    /// worlds (Perille et al. 2020) under the BARN Challenge's protocol
    /// (start (-2, 3), goal 10 m ahead, success within 1 m, a collision
    /// ends the run, 100 s; a Jackal-sized robot and LiDAR). Writes the
    /// challenge's metric per method beside its published DWA run, with a
    /// REPORT.md "BARN" section.
    #[arg(long, value_name = "NAME")]
    benchmark: Option<String>,
    /// With --benchmark barn: `test` (the challenge's 50 test worlds, every
    /// sixth index) [default], `all`, or comma-separated indices 0-299.
    #[arg(long, value_name = "test|all|I,J,...")]
    worlds: Option<String>,
    /// With --benchmark barn: runs per world (they differ in sensor noise)
    /// [default: 10, as the challenge].
    #[arg(long)]
    runs: Option<usize>,
    /// With --benchmark barn: extra rows `METHOD-barn-ft`, the learned
    /// METHOD with the weights in DIR (from `toponav train --benchmark
    /// barn`), beside the shipped weights' zero-shot row.
    #[arg(long, value_delimiter = ',', value_name = "METHOD=DIR,...")]
    fine_tuned: Option<Vec<String>>,
    /// What each method is told (the config's `[teach] arm`): `reference`
    /// [default] (each method's published protocol: the experience
    /// baselines get a teach tour registered to the true pose and the true
    /// initial pose, topomap and TopoNav start with no map),
    /// `same-prior` (topomap and TopoNav also start from that tour) or
    /// `no-ground-truth` (the experience baselines get a dead-reckoned
    /// tour through independently drawn waypoints and no initial pose).
    #[arg(long, value_name = "NAME")]
    arm: Option<String>,
    /// After the run, the methods an arm changes anything for run the same
    /// episodes in the other two arms: REPORT.md "Information arms" and
    /// arms.json.
    #[arg(long)]
    compare_arms: bool,
}

/// How the plan was built, kept in the journal's header so that `--resume`
/// rebuilds it without the original flags.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Invocation {
    scenarios: Vec<String>,
    map: Option<PathBuf>,
    world: Option<PathBuf>,
    methods: Vec<String>,
    episodes: usize,
    seed: u64,
}

/// Runs the command.
pub fn run(a: EvalArgs) -> Result<()> {
    // `--resume DIR`: what the command leaves unset comes from DIR's
    // journal header, read once: a BARN run's or one of ours.
    let saved = match &a.resume {
        Some(dir) => {
            if a.out.as_ref().is_some_and(|o| o != dir) {
                return Err(bad("--resume DIR writes into DIR; drop --out"));
            }
            let path = dir.join(JOURNAL_FILE);
            Some((Journal::read_header(&path)?.invocation, path))
        }
        None => None,
    };
    let resumed_barn = saved
        .as_ref()
        .is_some_and(|(inv, _)| inv.get("benchmark").is_some());
    if (a.arm.is_some() || a.compare_arms) && (a.benchmark.is_some() || resumed_barn) {
        return Err(bad("--arm and --compare-arms go without --benchmark"));
    }
    if a.benchmark.is_some() || resumed_barn {
        return run_benchmark(
            a,
            saved
                .map(|(inv, path)| invocation_of(inv, &path))
                .transpose()?,
        );
    }
    if a.worlds.is_some() || a.runs.is_some() || a.fine_tuned.is_some() {
        return Err(bad(
            "--worlds, --runs and --fine-tuned go with --benchmark barn",
        ));
    }
    let saved: Option<Invocation> = saved
        .map(|(inv, path)| invocation_of(inv, &path))
        .transpose()?;
    let resolved = resolve(&a, saved)?;
    execute(&a, resolved)
}

/// What a run is, from the flags and a resumed run's invocation.
struct Resolved {
    cfg: TopoNavConfig,
    plan: EvalPlan,
    invocation: Invocation,
    fault_list: Vec<(String, f64)>,
    jobs: usize,
}

/// Seed and episodes: the flags, else the resumed run's, else the defaults.
fn seed_and_episodes(a: &EvalArgs, saved: Option<&Invocation>) -> Result<(u64, usize)> {
    let seed = a
        .seed
        .or(saved.map(|s| s.seed))
        .unwrap_or(EVAL_DEFAULT_SEED);
    warn_seed(seed, "eval");
    let episodes = match (a.episodes, a.quick, saved) {
        (Some(0), _, _) => return Err(bad("--episodes: must be at least 1")),
        (Some(n), _, _) => n,
        (None, true, _) => 10,
        (None, false, Some(s)) => s.episodes,
        (None, false, None) => 100,
    };
    if episodes > MAX_EPISODES {
        return Err(bad(format!(
            "--episodes: {episodes} is more than the cap of {MAX_EPISODES} per scenario and method"
        )));
    }
    // World seeds run from `seed` upwards, at most one per episode: they
    // must not wrap past the end of u64 (into the training seeds).
    if seed.checked_add(episodes as u64).is_none() {
        return Err(bad(format!(
            "--seed: {seed} with {episodes} episodes runs past the largest seed ({})",
            u64::MAX
        )));
    }
    Ok((seed, episodes))
}

/// The methods: the flag's, else the resumed run's, else the default plan.
fn method_names(a: &EvalArgs, saved: Option<&Invocation>) -> Result<Vec<String>> {
    let methods: Vec<String> = match (&a.methods, saved) {
        (Some(m), _) => m
            .iter()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect(),
        (None, Some(s)) => s.methods.clone(),
        (None, None) => default_methods().into_iter().map(String::from).collect(),
    };
    if methods.is_empty() {
        return Err(bad("--methods: give at least one method"));
    }
    Ok(methods)
}

/// The run's configuration, plan and invocation.
fn resolve(a: &EvalArgs, saved: Option<Invocation>) -> Result<Resolved> {
    let config_path = a
        .config
        .clone()
        .or_else(|| a.resume.as_ref().map(|d| d.join("config.toml")));
    let mut cfg = load_config(config_path.as_deref(), a.size)?;
    if let Some(arm) = &a.arm {
        cfg.teach.arm =
            toponav_eval::arm::Arm::parse(arm).map_err(|e| bad(format!("--arm: {e}")))?;
    }
    let fault_list = match &a.faults {
        Some(f) => FaultConfig::parse_list(f).map_err(|e| bad(e.to_string()))?,
        None => Vec::new(),
    };
    let (seed, episodes) = seed_and_episodes(a, saved.as_ref())?;
    // Where the worlds come from: the flags, else the resumed run's.
    let explicit = a.scenarios.is_some() || a.map.is_some() || a.world.is_some();
    let (scenario_names, map, world) = match saved.as_ref().filter(|_| !explicit) {
        Some(s) => (s.scenarios.clone(), s.map.clone(), s.world.clone()),
        None => (
            a.scenarios
                .clone()
                .unwrap_or_else(|| vec!["open".into(), "features".into(), "terrain".into()]),
            a.map.clone(),
            a.world.clone(),
        ),
    };
    if map.is_some() {
        // A map is one world: sample as many start/goal pairs as episodes.
        cfg.sim.scenario.pairs_per_world = episodes.min(1000);
    }
    let methods = method_names(a, saved.as_ref())?;
    // The default evaluation reports the spread across seeds of `toponav`
    // only (the 15-minute budget); naming methods reports theirs.
    let default_set: Vec<String> = default_methods().into_iter().map(String::from).collect();
    if methods == default_set && cfg.learned.seed_spread_methods.is_none() {
        cfg.learned.seed_spread_methods = Some(vec!["toponav".into()]);
    }
    // A name given twice would run (and report) the same rows twice.
    for (flag, names) in [("--methods", &methods), ("--scenarios", &scenario_names)] {
        if let Some(d) = first_repeated(names) {
            return Err(bad(format!(
                "{flag}: `{d}` is given more than once; list each name once"
            )));
        }
    }
    let jobs = resolve_jobs(a.jobs)?;
    let scenarios = sources(
        &scenario_names,
        map.as_deref(),
        world.as_deref(),
        None,
        None,
        &cfg,
        seed,
    )?;
    check_pairs(&scenarios, episodes)?;
    let invocation = Invocation {
        scenarios: scenario_names,
        // Absolute, so that a resume from another folder finds them.
        map: map.map(|p| std::fs::canonicalize(&p).unwrap_or(p)),
        world: world.map(|p| std::fs::canonicalize(&p).unwrap_or(p)),
        methods: methods.clone(),
        episodes,
        seed,
    };
    let plan = EvalPlan {
        scenarios,
        methods,
        episodes,
        seed,
    };
    Ok(Resolved {
        cfg,
        plan,
        invocation,
        fault_list,
        jobs,
    })
}

/// A fixed world (a world file, a map) has its own pairs: more episodes
/// than pairs would repeat episodes and count them as new.
fn check_pairs(scenarios: &[ScenarioSource], episodes: usize) -> Result<()> {
    for src in scenarios {
        if let ScenarioSource::Fixed { label, world, .. } = src {
            if world.pairs.len() < episodes {
                return Err(bad(format!(
                    "--episodes: {episodes} asked for, but {label} has {} start/goal pair(s); \
                     ask for at most {} (each pair is one episode)",
                    world.pairs.len(),
                    world.pairs.len()
                )));
            }
        }
    }
    Ok(())
}

/// Runs the plan into its folder (journal first, so that it can be
/// resumed), then writes the results, the report and the run's facts.
fn execute(a: &EvalArgs, r: Resolved) -> Result<()> {
    let Resolved {
        cfg,
        plan,
        invocation,
        fault_list,
        jobs,
    } = r;
    let seed = plan.seed;
    let dir = match &a.resume {
        Some(d) => d.clone(),
        None => out_dir(
            a.out.clone(),
            &format!("eval-{}{}", seed, if a.quick { "-quick" } else { "" }),
        ),
    };
    prepare_out_dir(&dir)?;
    // config.toml and the journal first, so that the run can be resumed
    // (a resumed run's config.toml is rewritten only once it matches).
    let journal = open_journal(
        &dir,
        fingerprint(&plan, &cfg)?,
        serde_json::to_value(&invocation)?,
        a.resume.is_some(),
        &cfg,
    )?;

    let started = Instant::now();
    // The first update reports the episodes taken from the journal (a
    // resumed run); run_info.json counts only those run now.
    let pbar = EvalProgress::new("episodes");
    let bar = &pbar.bar;
    let progress = |done: usize, total: usize| pbar.update(done, total);
    // Weights, models and teach traversals: loaded or recorded once for
    // the evaluation and the report's own runs.
    let models = toponav_eval::Models::new();
    let opts = RunOptions {
        journal: Some(&journal),
        models: Some(&models),
        ..RunOptions::default()
    };
    let records = run_plan_with(&plan, &cfg, jobs, &progress, opts)?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();

    let rows = toponav_eval::user_run::write_results(&dir, &plan, &cfg, &records)?;
    write_config(&dir, &cfg)?;
    let input = ReportInput {
        plan: &plan,
        cfg: &cfg,
        jobs,
        records: &records,
        rows: &rows,
        dir: &dir,
        reference: REFERENCE,
        models: &models,
    };
    report(input, a, &fault_list, &pbar)?;
    let run_now = pbar.run_now(records.len());
    write_run_info(&dir, jobs, wall, run_now, records.len())?;

    print_rows(&rows);
    println!(
        "{} episodes in {:.1} s on {} threads ({} taken from the journal)",
        run_now,
        wall,
        jobs,
        records.len() - run_now
    );
    println!("wrote {}", dir.display());
    Ok(())
}

/// REPORT.md and its side files, the report's own runs (seeds, arms,
/// faults) shown as further passes of the bar.
fn report(
    input: ReportInput,
    a: &EvalArgs,
    fault_list: &[(String, f64)],
    pbar: &EvalProgress,
) -> Result<()> {
    let bar = &pbar.bar;
    let pass = |done: usize, total: usize| {
        if done == 0 {
            bar.reset();
        }
        pbar.update(done, total);
    };
    let fault_pass = |case: usize, n: usize, label: &str, done: usize, total: usize| {
        if done == 0 {
            bar.reset();
            bar.set_message(format!("faults {}/{n}: {label}", case + 1));
        }
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let parts = ReportParts {
        pictures: true,
        compare_arms: a.compare_arms,
        faults: fault_list,
        progress: &pass,
        fault_progress: &fault_pass,
        pass_done: &|| bar.finish_and_clear(),
    };
    Ok(write_report(input, parts)?)
}

/// One line per row of `results.json` on stdout.
fn print_rows(rows: &[toponav_eval::ResultRow]) {
    for r in rows {
        println!(
            "{:<10} {:<20} success {:>5.1} % [{:.0}, {:.0}]  time {:>6}  length {:>6}  coverage {:>5.1} %  SPL {:.3}  collisions/ep {:.2}",
            r.scenario,
            r.method,
            r.success_rate * 100.0,
            r.success_rate_ci95[0] * 100.0,
            r.success_rate_ci95[1] * 100.0,
            r.nav_time_s.map_or("—".into(), |v| format!("{v:.1} s")),
            r.trajectory_length_m.map_or("—".into(), |v| format!("{v:.1} m")),
            r.coverage * 100.0,
            r.spl,
            r.collisions_per_episode
        );
    }
}

/// A journal header's `invocation` (of `path`) as the type the run needs.
fn invocation_of<T: serde::de::DeserializeOwned>(
    invocation: serde_json::Value,
    path: &Path,
) -> Result<T> {
    serde_json::from_value(invocation).map_err(|e| {
        EvalError::Input {
            path: path.to_path_buf(),
            message: format!("line 1: invocation: {e}"),
        }
        .into()
    })
}

/// `--benchmark NAME` (or the resume of one): the flags it takes, then
/// its own evaluation.
fn run_benchmark(a: EvalArgs, saved: Option<super::eval_barn::BarnInvocation>) -> Result<()> {
    if let Some(b) = a.benchmark.as_deref() {
        check_benchmark(b)?;
    }
    let other = [
        ("--scenarios", a.scenarios.is_some()),
        ("--map", a.map.is_some()),
        ("--world", a.world.is_some()),
        ("--episodes", a.episodes.is_some()),
        ("--quick", a.quick),
        ("--size", a.size.is_some()),
        ("--faults", a.faults.is_some()),
    ];
    if let Some((flag, _)) = other.iter().find(|f| f.1) {
        return Err(bad(format!(
            "{flag} does not go with --benchmark barn (BARN fixes its worlds and protocol; \
             use --worlds and --runs)"
        )));
    }
    if a.resume.is_some() && a.out.as_ref().is_some_and(|o| Some(o) != a.resume.as_ref()) {
        return Err(bad("--resume DIR writes into DIR; drop --out"));
    }
    let jobs = resolve_jobs(a.jobs)?;
    let args = super::eval_barn::BarnArgs {
        methods: a.methods,
        worlds: a.worlds,
        runs: a.runs,
        seed: a.seed,
        jobs,
        config: a.config,
        out: a.out,
        resume: a.resume,
        fine_tuned: a.fine_tuned,
    };
    super::eval_barn::run(args, saved)
}

/// The first name of `names` that appears again later (after trimming).
pub(super) fn first_repeated(names: &[String]) -> Option<&str> {
    let mut seen = std::collections::HashSet::new();
    names.iter().map(|n| n.trim()).find(|n| !seen.insert(*n))
}
