//! `toponav train --rerun FILE.rrd`: the training curves as a Rerun
//! recording on the `env_steps` timeline (a sequence: environment steps
//! trained so far).
//!
//! - `train/success` (1 reached, 0 not, per training episode) and
//!   `train/success_last_50`;
//! - `train/stats/...`: every number the learner reports after each
//!   episode (the `train_log.csv` stats column): losses (`mean_meta_loss`,
//!   `mean_sub_loss`, ...), `meta_epsilon`, `sub_epsilon`, per-category
//!   option counts and exploration (`categories/<name>/...`), the
//!   episode's per-term task-reward sums (`last_task_reward/<term>`);
//! - `train/option_success/<category>`: options of that category that
//!   reached their subgoal in the episode, over those started;
//! - `validation/{success,spl,score}` and `validation/<scenario>/...` per
//!   round, `probes/success` (the sub-controller's probe targets).

use anyhow::{Context, Result};
use std::collections::{BTreeMap, VecDeque};
use std::path::Path;
use toponav_eval::metrics::EpisodeRecord;
use toponav_eval::probes::ProbeRound;
use toponav_eval::train::Validation;
use toponav_rerun::rerun::{self, RecordingStream};

/// Episodes in the moving success rate.
const WINDOW: usize = 50;

/// Logs a training run's curves.
pub struct TrainRecorder {
    rec: RecordingStream,
    recent: VecDeque<bool>,
    /// `(started, succeeded)` per category at the previous episode.
    options: BTreeMap<String, (f64, f64)>,
}

impl TrainRecorder {
    /// A recording written to `path`; an unwritable path is bad input.
    pub fn to_file(path: &Path) -> Result<Self> {
        std::fs::File::create(path).map_err(|e| {
            crate::exit::bad(format!(
                "--rerun {}: cannot write here: {e}",
                path.display()
            ))
        })?;
        let rec = toponav_rerun::save("toponav_train", path)
            .with_context(|| format!("--rerun {}", path.display()))?;
        Ok(Self {
            rec,
            recent: VecDeque::new(),
            options: BTreeMap::new(),
        })
    }

    fn at(&self, env_steps: u64) {
        self.rec.set_time_sequence("env_steps", env_steps as i64);
    }

    fn scalar(&self, path: &str, v: f64) -> Result<()> {
        if v.is_finite() {
            self.rec.log(path, &rerun::Scalars::single(v))?;
        }
        Ok(())
    }

    /// One training episode with the learner's stats after it.
    pub fn episode(
        &mut self,
        env_steps: u64,
        r: &EpisodeRecord,
        stats: &serde_json::Value,
    ) -> Result<()> {
        self.at(env_steps);
        self.recent.push_back(r.success);
        if self.recent.len() > WINDOW {
            self.recent.pop_front();
        }
        let rate = self.recent.iter().filter(|s| **s).count() as f64 / self.recent.len() as f64;
        self.scalar("train/success", r.success as u8 as f64)?;
        self.scalar("train/success_last_50", rate)?;
        let mut leaves = Vec::new();
        flatten("train/stats", stats, &mut leaves);
        for (path, v) in &leaves {
            self.scalar(path, *v)?;
        }
        for c in stats["categories"].as_array().into_iter().flatten() {
            let (Some(name), Some(s), Some(k)) = (
                c["name"].as_str(),
                c["started"].as_f64(),
                c["succeeded"].as_f64(),
            ) else {
                continue;
            };
            let (s0, k0) = self
                .options
                .insert(name.to_string(), (s, k))
                .unwrap_or((0.0, 0.0));
            if s > s0 {
                self.scalar(&format!("train/option_success/{name}"), (k - k0) / (s - s0))?;
            }
        }
        Ok(())
    }

    /// One validation round.
    pub fn validated(&self, v: &Validation) -> Result<()> {
        self.at(v.env_steps);
        self.scalar("validation/success", v.success_rate)?;
        self.scalar("validation/spl", v.spl)?;
        self.scalar("validation/score", v.score)?;
        for (name, s, spl) in &v.per_scenario {
            self.scalar(&format!("validation/{name}/success"), *s)?;
            self.scalar(&format!("validation/{name}/spl"), *spl)?;
        }
        Ok(())
    }

    /// One probe round.
    pub fn probed(&self, p: &ProbeRound) -> Result<()> {
        self.at(p.env_steps);
        self.scalar("probes/success", p.success_rate())
    }

    /// Flushes the recording.
    pub fn finish(self) -> Result<()> {
        self.rec
            .flush_blocking()
            .context("Rerun recording: flushing")?;
        Ok(())
    }
}

/// The numeric leaves of `v` under `prefix` (`a/b/c` paths); arrays of
/// objects with a `name` are keyed by it, other arrays by index.
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(n) => out.extend(n.as_f64().map(|x| (prefix.to_string(), x))),
        serde_json::Value::Bool(b) => out.push((prefix.to_string(), *b as u8 as f64)),
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                flatten(&format!("{prefix}/{k}"), x, out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let key = x["name"].as_str().map_or(i.to_string(), str::to_string);
                flatten(&format!("{prefix}/{key}"), x, out);
            }
        }
        _ => {}
    }
}
