//! The files of a training run folder besides the checkpoint:
//! `train_log.csv` (one row per episode), `validation.csv`, `probes.csv`,
//! `curve.png`, `commands.txt` (one line per sitting), and at the end
//! `weights/` (the best weights, swapped in whole) with `weights.json`
//! (how they were made). [`RunFiles`] keeps them in step with the loop's
//! events; on `--resume` it keeps only the rows up to the checkpoint.

use super::probes::ProbeRound;
use super::{BarnSplit, TrainState, Validation};
use crate::error::EvalError;
use crate::io::{find_dir, write_atomic, write_dir_atomic, write_json};
use crate::metrics::EpisodeRecord;
use crate::viz::plot::{LineChart, Series};
use serde_json::{json, Value};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Header of `train_log.csv`; `stats` is the learner's counters as JSON
/// (a quoted CSV field).
pub const LOG_HEADER: &str = "env_steps,episode,scenario,world_seed,pair,success,time_s,path_length_m,spl,collisions,wall_s,stats";

/// How the checkpoint rule picks the shipped weights, for `weights.json`.
pub const VALIDATION_RULE: &str = "greedy episodes on validation seeds 1000000-1499999 (two pairs per world); score = (success rate + SPL) / 2; shipped: the last round of the best 3-round moving average (once a run has 3 rounds, only full windows compete)";

/// What `weights.json` says about the run beyond its state.
#[derive(Debug, Clone)]
pub struct RunInfo<'a> {
    /// The method trained.
    pub method: &'a str,
    /// Its first training world seed and agent seed.
    pub seed: u64,
    /// The code's commit.
    pub commit: &'a str,
    /// Start/goal pairs per training world.
    pub train_pairs: u64,
    /// Validation episodes per scenario.
    pub validation_episodes: u64,
    /// Probe episodes per scenario.
    pub probe_episodes: u64,
    /// The BARN split fine-tuned on, if any.
    pub barn: Option<&'a BarnSplit>,
    /// The weights the networks started from, if any (`--init`).
    pub init: Option<&'a Path>,
    /// The learner's counters at the end.
    pub stats: Value,
}

/// The run folder's logs, in memory and on disk.
pub struct RunFiles {
    out: PathBuf,
    command: String,
    commands: String,
    log: String,
    val_csv: String,
    probes_csv: String,
    /// (steps, success) of each training episode, for the curve.
    eps: Vec<(f64, f64)>,
    /// (steps, success rate, SPL) of each validation round.
    vals: Vec<(f64, f64, f64)>,
    started: Instant,
}

impl RunFiles {
    /// Opens the files of `out` for a sitting started by `command`: afresh,
    /// or on `resume` with the rows of earlier sittings up to `keep` steps
    /// (the checkpoint's) and without what a killed sitting left behind.
    /// `labels` are the validation scenarios' (one pair of columns each).
    pub fn open(
        out: &Path,
        command: &str,
        labels: &[String],
        resume: bool,
        keep: u64,
    ) -> Result<RunFiles, EvalError> {
        if resume {
            remove_stale_temporaries(out);
        }
        let old = |name: &str| {
            resume
                .then(|| read_run_file(&out.join(name)).ok())
                .flatten()
        };
        let mut commands = old("commands.txt").unwrap_or_default();
        commands.push_str(command);
        commands.push('\n');
        write_atomic(&out.join("commands.txt"), commands.as_bytes())?;
        let log_old = old("train_log.csv").unwrap_or_else(|| format!("{LOG_HEADER}\n"));
        let log = format!(
            "{}\n{}",
            log_old.lines().next().unwrap_or(LOG_HEADER),
            rows_up_to(&log_old, keep)
        );
        let eps = log
            .lines()
            .skip(1)
            .filter_map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                Some((f.first()?.parse().ok()?, f.get(5)?.parse().ok()?))
            })
            .collect();
        let mut val_csv = String::from("env_steps,success_rate,spl,score");
        for s in labels {
            val_csv.push_str(&format!(",success_{s},spl_{s}"));
        }
        val_csv.push('\n');
        let mut vals = Vec::new();
        for l in old("validation.csv").unwrap_or_default().lines().skip(1) {
            let f: Vec<f64> = l.split(',').filter_map(|v| v.parse().ok()).collect();
            if f.len() >= 4 && f[0] <= keep as f64 {
                vals.push((f[0], f[1], f[2]));
                val_csv.push_str(l);
                val_csv.push('\n');
            }
        }
        let mut probes_csv = format!("{}\n", ProbeRound::CSV_HEADER);
        probes_csv.push_str(&rows_up_to(&old("probes.csv").unwrap_or_default(), keep));
        Ok(RunFiles {
            out: out.to_path_buf(),
            command: command.to_string(),
            commands,
            log,
            val_csv,
            probes_csv,
            eps,
            vals,
            started: Instant::now(),
        })
    }

    /// A training episode ended.
    pub fn episode(&mut self, r: &EpisodeRecord, st: &TrainState, stats: &Value) {
        self.eps.push((st.env_steps as f64, r.success as u8 as f64));
        self.log.push_str(&format!(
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
            self.started.elapsed().as_secs_f64(),
            stats.to_string().replace('"', "\"\"")
        ));
    }

    /// The probes after a validation round ended.
    pub fn probed(&mut self, p: &ProbeRound) {
        self.probes_csv.push_str(&p.csv_rows());
    }

    /// A validation round ended.
    pub fn validated(&mut self, v: &Validation) {
        self.vals.push((v.env_steps as f64, v.success_rate, v.spl));
        self.val_csv.push_str(&format!(
            "{},{:.4},{:.4},{:.4}",
            v.env_steps, v.success_rate, v.spl, v.score
        ));
        for (_, s, spl) in &v.per_scenario {
            self.val_csv.push_str(&format!(",{s:.4},{spl:.4}"));
        }
        self.val_csv.push('\n');
    }

    /// Writes the logs and the curve; called before each checkpoint, so
    /// that after a crash they may run ahead of it (a resume drops those
    /// rows), never behind.
    pub fn flush(&self) -> Result<(), EvalError> {
        write_atomic(&self.out.join("train_log.csv"), self.log.as_bytes())?;
        write_atomic(&self.out.join("validation.csv"), self.val_csv.as_bytes())?;
        write_atomic(&self.out.join("probes.csv"), self.probes_csv.as_bytes())?;
        self.write_curve()
    }

    /// Seconds since this sitting opened the files.
    pub fn sitting_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The end of the run: the best weights become `weights/` (swapped in
    /// whole), and `weights.json` says how they were made.
    pub fn finish(&self, state: &TrainState, info: RunInfo) -> Result<(), EvalError> {
        if let Some(best) = find_dir(&self.out, "best") {
            write_dir_atomic(&self.out, "weights", |to| copy_files(&best, to))?;
        }
        let mut sidecar = json!({
            "method": info.method,
            "command": self.command,
            "commands": self.commands.lines().collect::<Vec<_>>(),
            "commit": info.commit,
            "seed": info.seed,
            "steps": state.env_steps,
            "episodes": state.episodes,
            "wall_time_s_this_sitting": self.sitting_s(),
            "wall_time_s": total_wall_s(&self.log, self.sitting_s()),
            "best_validation_score": state.best_score,
            "best_at_steps": state.best_at_steps,
            "validation_rule": VALIDATION_RULE,
            "train_pairs_per_world": info.train_pairs,
            "validation_episodes_per_scenario": info.validation_episodes,
            "probe_episodes_per_scenario": info.probe_episodes,
            // validation.csv holds every sitting's rounds.
            "best_validation": validation_row(&self.val_csv, state.best_at_steps),
            "stats": info.stats,
        });
        if let Some(b) = info.barn {
            sidecar["benchmark"] = json!({
                "name": "barn",
                "train_worlds": b.train,
                "validation_worlds": b.validation,
                "validation_seeds": "1000000 + BARN index",
            });
        }
        if let Some(init) = info.init {
            sidecar["init_from"] = json!(init.display().to_string());
        }
        write_json(&self.out.join("weights.json"), &sidecar)
    }

    /// `curve.png`: training success over the last 50 episodes and the
    /// validation rounds' success and SPL.
    fn write_curve(&self) -> Result<(), EvalError> {
        let mut ma = Vec::new();
        let mut win: VecDeque<f64> = VecDeque::new();
        for &(steps, s) in &self.eps {
            win.push_back(s);
            if win.len() > 50 {
                win.pop_front();
            }
            ma.push((steps, win.iter().sum::<f64>() / win.len() as f64));
        }
        let vals = &self.vals;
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
        .to_png(&self.out.join("curve.png"))
    }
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
fn validation_row(csv: &str, steps: Option<u64>) -> Option<Value> {
    let steps = steps? as f64;
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next()?.split(',').collect();
    let row =
        lines.find(|l| l.split(',').next().and_then(|v| v.parse::<f64>().ok()) == Some(steps))?;
    let map: serde_json::Map<String, Value> = header
        .iter()
        .zip(row.split(','))
        .filter_map(|(k, v)| Some((k.to_string(), json!(v.parse::<f64>().ok()?))))
        .collect();
    Some(Value::Object(map))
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
fn copy_files(from: &Path, to: &Path) -> Result<(), EvalError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| EvalError::Io { path, source }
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
        write_atomic(&to.join(&n), &bytes)?;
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
