//! `toponav train`: trains a learned method on the training seeds, picks
//! its best weights on the validation seeds, and writes `weights/` (the
//! best), `weights.json` (how they were made), `train_log.csv` (one row per
//! episode), `validation.csv`, `probes.csv` (the sub-controller on fixed
//! probe targets after each validation round), `curve.png`, and `checkpoint/` (weights,
//! optimisers, replay and the loop's position, swapped in atomically every
//! `--checkpoint-every` steps; `--resume` continues from it exactly).

use super::common::{commit, load_config, prepare_out_dir, write_config};
use crate::exit::bad;
use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toponav_eval::learners::{learnable_methods, make_learner};
use toponav_eval::train::{find_checkpoint, train, TrainEvent, TrainPlan, TrainState};
use toponav_eval::viz::plot::{LineChart, Series};
use toponav_sim::Scenario;

/// Arguments of `toponav train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Learned method to train (see `toponav train --help` for the list).
    #[arg(long, default_value = "toponav")]
    method: String,
    /// Environment steps (control periods) to train for.
    #[arg(long, default_value_t = 200_000)]
    steps: u64,
    /// First training world seed (offset into 0..999999) and the agent's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    resume: bool,
    /// Also write the training curves as a Rerun recording (open it with
    /// `rerun FILE.rrd`): success, losses, epsilons, option success per
    /// subgoal category, per-term task-reward sums, validation rounds and
    /// probes, on an `env_steps` timeline. Needs a build with `--features
    /// rerun`. With --resume: the new file holds the resumed part.
    #[arg(long, value_name = "FILE.rrd")]
    rerun: Option<PathBuf>,
    /// Configuration file (TOML); unknown keys are rejected.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Comma-separated scenarios, cycled per world.
    #[arg(long, default_value = "open,features,terrain")]
    scenarios: String,
    /// Checkpoint period, environment steps.
    #[arg(long, default_value_t = 20_000)]
    checkpoint_every: u64,
    /// Validation period, environment steps.
    #[arg(long, default_value_t = 20_000)]
    validate_every: u64,
    /// Validation episodes per scenario (validation seeds 1000000-1499999,
    /// two start/goal pairs per world). The shipped weights are those of
    /// the last round of the best 3-round moving average of the score.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    validation_episodes: u64,
    /// Probe targets per scenario after each validation round (0: none):
    /// the sub-controller alone drives greedily to fixed targets 2, 4 and
    /// 6 m away in line of sight, within the option timeout, in worlds of
    /// its own (validation seeds 1400000 on). `probes.csv` gets one row per
    /// round, scenario and distance, so the sub-controller's quality shows
    /// apart from the meta-controller's. Probes leave no trace: a run
    /// trains to the same bytes with or without them.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(0..=1000))]
    probe_episodes: u64,
    /// Start/goal pairs per training world (fewer pairs, more worlds).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=1000))]
    train_pairs: u64,
    /// `barn`: fine-tune on BARN worlds under the BARN Challenge's protocol
    /// and robot (see `toponav eval --help`) instead of --scenarios: 225
    /// training worlds and 25 validation worlds, none of the challenge's
    /// 50 test worlds (`BarnSplit::default_split`). Validation rounds take
    /// --validation-episodes from the validation worlds (2 runs each).
    #[arg(long, value_name = "NAME")]
    benchmark: Option<String>,
    /// Start from the networks of these weights (a shipped folder such as
    /// assets/hdqn/toponav, or a run's weights/) instead of fresh ones:
    /// fine-tuning. Replay, counters and exploration start afresh. Ignored
    /// with --resume (the checkpoint has the networks).
    #[arg(long, value_name = "DIR")]
    init: Option<PathBuf>,
}

/// `stats` is the learner's counters as JSON (a quoted CSV field).
const LOG_HEADER: &str = "env_steps,episode,scenario,world_seed,pair,success,time_s,path_length_m,spl,collisions,wall_s,stats";

fn write_curve(out: &Path, eps: &[(f64, f64)], vals: &[(f64, f64, f64)]) -> Result<()> {
    // Success rate over the last 50 training episodes.
    let mut ma = Vec::new();
    let mut win: VecDeque<f64> = VecDeque::new();
    for &(steps, s) in eps {
        win.push_back(s);
        if win.len() > 50 {
            win.pop_front();
        }
        ma.push((steps, win.iter().sum::<f64>() / win.len() as f64));
    }
    LineChart {
        title: "training".into(),
        x_label: "environment steps".into(),
        y_label: "success rate / SPL".into(),
        series: vec![
            Series::new("training success (last 50 episodes)", ma),
            Series::new(
                "validation success",
                vals.iter().map(|v| (v.0, v.1)).collect(),
            ),
            Series::new("validation SPL", vals.iter().map(|v| (v.0, v.2)).collect()),
        ],
        log_x: false,
        width: 800,
        height: 480,
    }
    .to_png(&out.join("curve.png"))?;
    Ok(())
}

/// Runs the command.
pub fn run(a: TrainArgs) -> Result<()> {
    if !learnable_methods().contains(&a.method.as_str()) {
        return Err(bad(format!(
            "--method: `{}` is not a learned method; learned methods: {}",
            a.method,
            learnable_methods().join(", ")
        )));
    }
    if a.steps == 0 || a.checkpoint_every == 0 {
        return Err(bad("--steps and --checkpoint-every must be at least 1"));
    }
    let scenarios = a
        .scenarios
        .split(',')
        .map(|s| {
            Scenario::parse(s.trim())
                .ok_or_else(|| bad(format!("--scenarios: unknown scenario {s:?}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut cfg = load_config(a.config.as_deref(), None)?;
    let barn = match a.benchmark.as_deref() {
        None => None,
        Some(b) => {
            super::common::check_benchmark(b)?;
            cfg.sim = toponav_sim::scenario::barn_sim_config(&cfg.sim);
            cfg.validate()?;
            Some(toponav_eval::train::BarnSplit::default_split())
        }
    };
    let plan = TrainPlan {
        method: a.method.clone(),
        scenarios,
        seed: a.seed,
        steps: a.steps,
        checkpoint_every: a.checkpoint_every,
        validate_every: a.validate_every,
        validation_episodes: a.validation_episodes as usize,
        probe_episodes: a.probe_episodes as usize,
        train_pairs: a.train_pairs,
        barn,
    };
    let mut agent = make_learner(&a.method, &cfg, a.seed)?;
    let state = if a.resume {
        let (dir, st) = find_checkpoint(&a.out)?;
        agent
            .load(&dir)
            .map_err(|e| bad(format!("{}: {e}", dir.display())))?;
        eprintln!("resuming {} at {} steps", dir.display(), st.env_steps);
        st
    } else {
        if toponav_eval::io::find_dir(&a.out, "checkpoint").is_some() {
            return Err(bad(format!(
                "{}: holds a training run; use --resume or another --out",
                a.out.display()
            )));
        }
        if let Some(init) = &a.init {
            agent
                .init_weights(init)
                .map_err(|e| bad(format!("--init {}: {e}", init.display())))?;
        }
        TrainState::default()
    };
    prepare_out_dir(&a.out)?;
    if a.resume {
        remove_stale_temporaries(&a.out);
    }
    write_config(&a.out, &cfg)?;
    // One line per sitting, so the sidecar can say how the run was made.
    let commands_path = a.out.join("commands.txt");
    let mut commands = if a.resume {
        read_run_file(&commands_path).unwrap_or_default()
    } else {
        String::new()
    };
    commands.push_str(&this_command());
    commands.push('\n');
    toponav_eval::io::write_atomic(&commands_path, commands.as_bytes())?;
    let log_path = a.out.join("train_log.csv");
    let mut log = if a.resume {
        read_run_file(&log_path).unwrap_or_else(|_| format!("{LOG_HEADER}\n"))
    } else {
        format!("{LOG_HEADER}\n")
    };
    // Keep only rows up to the checkpoint's step count (rows after it are replayed).
    let keep = state.env_steps;
    log = format!(
        "{}\n{}",
        log.lines().next().unwrap_or(LOG_HEADER),
        rows_up_to(&log, keep)
    );
    let mut eps: Vec<(f64, f64)> = log
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((f.first()?.parse().ok()?, f.get(5)?.parse().ok()?))
        })
        .collect();
    // Validation rows up to the checkpoint survive a resume too.
    let mut vals: Vec<(f64, f64, f64)> = Vec::new();
    let mut val_csv = String::from("env_steps,success_rate,spl,score");
    for s in plan.labels() {
        val_csv.push_str(&format!(",success_{s},spl_{s}"));
    }
    val_csv.push('\n');
    if a.resume {
        let old = read_run_file(&a.out.join("validation.csv")).unwrap_or_default();
        for l in old.lines().skip(1) {
            let f: Vec<f64> = l.split(',').filter_map(|v| v.parse().ok()).collect();
            if f.len() >= 4 && f[0] <= keep as f64 {
                vals.push((f[0], f[1], f[2]));
                val_csv.push_str(l);
                val_csv.push('\n');
            }
        }
    }
    let probes_path = a.out.join("probes.csv");
    let mut probes_csv = format!("{}\n", toponav_eval::probes::ProbeRound::CSV_HEADER);
    if a.resume {
        let old = read_run_file(&probes_path).unwrap_or_default();
        probes_csv.push_str(&rows_up_to(&old, keep));
    }
    #[cfg(not(feature = "rerun"))]
    crate::record::refuse_rerun(a.rerun.is_some(), false)?;
    #[cfg(feature = "rerun")]
    let mut rr = a
        .rerun
        .as_deref()
        .map(crate::record::rerun_train::TrainRecorder::to_file)
        .transpose()?;
    let bar = ProgressBar::new(a.steps);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} steps {per_sec} ETA {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(state.env_steps);
    let t0 = Instant::now();
    let mut recent: VecDeque<bool> = VecDeque::new();
    let mut io_error: Option<anyhow::Error> = None;
    let final_state = {
        let agent_ref: &mut dyn toponav_eval::train::Learner = agent.as_mut();
        let mut on = |e: TrainEvent| match e {
            TrainEvent::Episode(r, st, stats) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = rr.as_mut() {
                    if let Err(e) = rr.episode(st.env_steps, r, &stats) {
                        io_error.get_or_insert(e);
                    }
                }
                recent.push_back(r.success);
                if recent.len() > 50 {
                    recent.pop_front();
                }
                eps.push((st.env_steps as f64, r.success as u8 as f64));
                log.push_str(&format!(
                    "{},{},{},{},{},{},{:.2},{:.3},{:.4},{},{:.1},\"{}\"\n",
                    st.env_steps,
                    st.episodes,
                    r.scenario,
                    r.world_seed,
                    r.pair,
                    r.success as u8,
                    r.time_s,
                    r.path_length_m,
                    r.spl(),
                    r.collisions,
                    t0.elapsed().as_secs_f64(),
                    stats.to_string().replace('"', "\"\"")
                ));
                bar.set_position(st.env_steps);
                bar.set_message(format!(
                    "success {:.0} % (last {})",
                    100.0 * recent.iter().filter(|s| **s).count() as f64 / recent.len() as f64,
                    recent.len()
                ));
            }
            TrainEvent::Probed(p) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = rr.as_ref() {
                    if let Err(e) = rr.probed(p) {
                        io_error.get_or_insert(e);
                    }
                }
                probes_csv.push_str(&p.csv_rows());
                let line = format!(
                    "probes at {} steps: sub-controller reached {:.0} % of its targets",
                    p.env_steps,
                    100.0 * p.success_rate()
                );
                if bar.is_hidden() {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
            }
            TrainEvent::Validated(v) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = rr.as_ref() {
                    if let Err(e) = rr.validated(v) {
                        io_error.get_or_insert(e);
                    }
                }
                vals.push((v.env_steps as f64, v.success_rate, v.spl));
                val_csv.push_str(&format!(
                    "{},{:.4},{:.4},{:.4}",
                    v.env_steps, v.success_rate, v.spl, v.score
                ));
                let mut per = String::new();
                for (name, s, spl) in &v.per_scenario {
                    val_csv.push_str(&format!(",{s:.4},{spl:.4}"));
                    per.push_str(&format!(" {name} {:.0} %", 100.0 * s));
                }
                val_csv.push('\n');
                let line = format!(
                    "validation at {} steps: success {:.0} %, SPL {:.3} ({})",
                    v.env_steps,
                    100.0 * v.success_rate,
                    v.spl,
                    per.trim()
                );
                // The bar is hidden without a terminal; logs still get the line.
                if bar.is_hidden() {
                    eprintln!("{line}");
                } else {
                    bar.println(line);
                }
            }
            // The logs go first: after a crash they may run ahead of the
            // checkpoint (a resume drops those rows), never behind it.
            TrainEvent::Checkpointing(_) => {
                let r = toponav_eval::io::write_atomic(&log_path, log.as_bytes())
                    .map_err(anyhow::Error::from)
                    .and_then(|_| {
                        toponav_eval::io::write_atomic(
                            &a.out.join("validation.csv"),
                            val_csv.as_bytes(),
                        )
                        .map_err(anyhow::Error::from)
                    })
                    .and_then(|_| {
                        toponav_eval::io::write_atomic(&probes_path, probes_csv.as_bytes())
                            .map_err(anyhow::Error::from)
                    })
                    .and_then(|_| write_curve(&a.out, &eps, &vals));
                if let Err(e) = r {
                    io_error.get_or_insert(e);
                }
            }
            TrainEvent::Checkpoint(_) => {}
        };
        train(agent_ref, &cfg, &plan, &a.out, state, &mut on)?
    };
    bar.finish_and_clear();
    if let Some(e) = io_error {
        return Err(e);
    }
    #[cfg(feature = "rerun")]
    if let Some(rr) = rr {
        rr.finish()?;
    }
    // The best weights become `weights/`, swapped in whole.
    if let Some(best) = toponav_eval::io::find_dir(&a.out, "best") {
        toponav_eval::io::write_dir_atomic(&a.out, "weights", |to| copy_files(&best, to))?;
    }
    let mut sidecar = json!({
        "method": a.method,
        "command": this_command(),
        "commands": commands.lines().collect::<Vec<_>>(),
        "commit": commit(),
        "seed": a.seed,
        "steps": final_state.env_steps,
        "episodes": final_state.episodes,
        "wall_time_s_this_sitting": t0.elapsed().as_secs_f64(),
        "wall_time_s": total_wall_s(&log, t0.elapsed().as_secs_f64()),
        "best_validation_score": final_state.best_score,
        "best_at_steps": final_state.best_at_steps,
        "validation_rule": "greedy episodes on validation seeds 1000000-1499999 (two pairs per world); score = (success rate + SPL) / 2; shipped: the last round of the best 3-round moving average (once a run has 3 rounds, only full windows compete)",
        "train_pairs_per_world": a.train_pairs,
        "validation_episodes_per_scenario": a.validation_episodes,
        "probe_episodes_per_scenario": a.probe_episodes,
        // validation.csv holds every sitting's rounds.
        "best_validation": validation_row(&val_csv, final_state.best_at_steps),
        "stats": agent.stats(),
    });
    if let Some(b) = &plan.barn {
        sidecar["benchmark"] = json!({
            "name": "barn",
            "train_worlds": b.train,
            "validation_worlds": b.validation,
            "validation_seeds": "1000000 + BARN index",
        });
    }
    if let Some(init) = &a.init {
        sidecar["init_from"] = json!(init.display().to_string());
    }
    toponav_eval::io::write_json(&a.out.join("weights.json"), &sidecar)?;
    eprintln!(
        "trained {} steps ({} episodes) in {:.0} s; best validation score {:?} at {:?} steps; wrote {}",
        final_state.env_steps,
        final_state.episodes,
        t0.elapsed().as_secs_f64(),
        final_state.best_score,
        final_state.best_at_steps,
        a.out.display()
    );
    Ok(())
}

/// The command line, with the program named `toponav`.
fn this_command() -> String {
    std::iter::once("toponav".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Training wall time over every sitting: the `wall_s` column of the log
/// restarts at each sitting, so the time is the sum of each sitting's
/// last value, plus `this_sitting_s` when this sitting logged nothing.
fn total_wall_s(log: &str, this_sitting_s: f64) -> f64 {
    let col = LOG_HEADER.split(',').position(|c| c == "wall_s");
    let (mut total, mut last) = (0.0, 0.0);
    for l in log.lines().skip(1) {
        let Some(w) = col
            .and_then(|c| l.split(',').nth(c))
            .and_then(|v| v.parse::<f64>().ok())
        else {
            continue;
        };
        if w < last {
            total += last;
        }
        last = w;
    }
    (total + last).max(this_sitting_s)
}

/// The validation.csv row at `steps` as JSON (columns by header name).
fn validation_row(csv: &str, steps: Option<u64>) -> Option<serde_json::Value> {
    let steps = steps? as f64;
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next()?.split(',').collect();
    let row =
        lines.find(|l| l.split(',').next().and_then(|v| v.parse::<f64>().ok()) == Some(steps))?;
    let map: serde_json::Map<String, serde_json::Value> = header
        .iter()
        .zip(row.split(','))
        .filter_map(|(k, v)| Some((k.to_string(), json!(v.parse::<f64>().ok()?))))
        .collect();
    Some(serde_json::Value::Object(map))
}

/// Removes what a killed sitting left in `out` (one training run owns its
/// folder): temporary files (`.NAME.PID.N.tmp`), half-written `X.new/`
/// folders, and `X.old/` folders whose `X/` is in place (without `X/`, the
/// `X.old/` is the complete copy and stays).
fn remove_stale_temporaries(out: &Path) {
    for x in ["checkpoint", "best", "weights"] {
        let _ = std::fs::remove_dir_all(out.join(format!("{x}.new")));
        if out.join(x).is_dir() {
            let _ = std::fs::remove_dir_all(out.join(format!("{x}.old")));
        }
    }
    let Ok(rd) = std::fs::read_dir(out) else {
        return;
    };
    for e in rd.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with('.') && n.ends_with(".tmp") && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Copies the files of folder `from` into `to` (each atomically), leaving
/// out hidden ones (a temporary file a crash left behind).
fn copy_files(from: &Path, to: &Path) -> Result<(), toponav_eval::EvalError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| toponav_eval::EvalError::Io { path, source }
    };
    let mut names = Vec::new();
    for e in std::fs::read_dir(from).map_err(io(from))? {
        let e = e.map_err(io(from))?;
        let hidden = e.file_name().to_string_lossy().starts_with('.');
        if !hidden && e.file_type().map_err(io(&e.path()))?.is_file() {
            names.push(e.file_name());
        }
    }
    names.sort();
    for n in names {
        let bytes = toponav_core::fsutil::read_regular(
            &from.join(&n),
            toponav_learn::nn::weights::MAX_WEIGHTS_BYTES,
        )
        .map_err(io(&from.join(&n)))?;
        toponav_eval::io::write_atomic(&to.join(&n), &bytes)?;
    }
    Ok(())
}

/// The data rows of a CSV text whose first field (a step count) is at
/// most `keep`, header dropped: what survives a resume from a checkpoint
/// at `keep` steps.
fn rows_up_to(csv: &str, keep: u64) -> String {
    csv.lines()
        .skip(1)
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|v| v.parse::<u64>().ok())
                .is_some_and(|s| s <= keep)
        })
        .map(|l| format!("{l}\n"))
        .collect()
}

/// A text file of a run folder (its log, commands, validation rounds) read
/// back on `--resume`: a regular file of at most 1 GiB.
fn read_run_file(path: &Path) -> std::io::Result<String> {
    toponav_core::fsutil::read_regular_string(path, 1 << 30)
}
