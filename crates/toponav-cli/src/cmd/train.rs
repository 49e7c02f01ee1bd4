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
use std::collections::VecDeque;
use std::path::PathBuf;
use toponav_eval::learners::{learnable_methods, make_learner};
use toponav_eval::train::files::{RunFiles, RunInfo};
use toponav_eval::train::{find_checkpoint, train, Learner, TrainEvent, TrainPlan, TrainState};
use toponav_eval::TopoNavConfig;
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

/// The plan and configuration of the run the flags ask for.
fn train_plan(a: &TrainArgs) -> Result<(TrainPlan, TopoNavConfig)> {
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
    Ok((plan, cfg))
}

/// The learner and the loop's state: from the checkpoint with `--resume`,
/// else fresh (or from `--init`'s networks) in a folder with no run yet.
fn start(a: &TrainArgs, cfg: &TopoNavConfig) -> Result<(Box<dyn Learner>, TrainState)> {
    let mut agent = make_learner(&a.method, cfg, a.seed)?;
    if a.resume {
        let (dir, st) = find_checkpoint(&a.out)?;
        agent
            .load(&dir)
            .map_err(|e| bad(format!("{}: {e}", dir.display())))?;
        eprintln!("resuming {} at {} steps", dir.display(), st.env_steps);
        return Ok((agent, st));
    }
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
    Ok((agent, TrainState::default()))
}

/// Where the loop's events go: the run files, the progress bar and the
/// console, and the Rerun recording (with `--rerun`).
struct Sinks<'a> {
    files: &'a mut RunFiles,
    bar: ProgressBar,
    /// Success of the last 50 training episodes, for the bar.
    recent: VecDeque<bool>,
    #[cfg(feature = "rerun")]
    rr: Option<&'a mut crate::record::rerun_train::TrainRecorder>,
    /// The first write that failed (the loop goes on; the run fails after).
    io_error: Option<anyhow::Error>,
}

impl Sinks<'_> {
    /// A line above the bar (on stderr when there is no terminal).
    fn line(&self, line: String) {
        if self.bar.is_hidden() {
            eprintln!("{line}");
        } else {
            self.bar.println(line);
        }
    }

    fn failed(&mut self, r: Result<()>) {
        if let Err(e) = r {
            self.io_error.get_or_insert(e);
        }
    }

    fn handle(&mut self, e: TrainEvent) {
        match e {
            TrainEvent::Episode(r, st, stats) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = self.rr.as_mut() {
                    let res = rr.episode(st.env_steps, r, &stats);
                    self.failed(res);
                }
                self.recent.push_back(r.success);
                if self.recent.len() > 50 {
                    self.recent.pop_front();
                }
                self.files.episode(r, st, &stats);
                let ok = self.recent.iter().filter(|s| **s).count() as f64;
                self.bar.set_position(st.env_steps);
                self.bar.set_message(format!(
                    "success {:.0} % (last {})",
                    100.0 * ok / self.recent.len() as f64,
                    self.recent.len()
                ));
            }
            TrainEvent::Probed(p) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = self.rr.as_ref() {
                    let res = rr.probed(p);
                    self.failed(res);
                }
                self.files.probed(p);
                self.line(format!(
                    "probes at {} steps: sub-controller reached {:.0} % of its targets",
                    p.env_steps,
                    100.0 * p.success_rate()
                ));
            }
            TrainEvent::Validated(v) => {
                #[cfg(feature = "rerun")]
                if let Some(rr) = self.rr.as_ref() {
                    let res = rr.validated(v);
                    self.failed(res);
                }
                self.files.validated(v);
                let per: String = v
                    .per_scenario
                    .iter()
                    .map(|(name, s, _)| format!(" {name} {:.0} %", 100.0 * s))
                    .collect();
                self.line(format!(
                    "validation at {} steps: success {:.0} %, SPL {:.3} ({})",
                    v.env_steps,
                    100.0 * v.success_rate,
                    v.spl,
                    per.trim()
                ));
            }
            // The logs go first: after a crash they may run ahead of the
            // checkpoint (a resume drops those rows), never behind it.
            TrainEvent::Checkpointing(_) => {
                let res = self.files.flush().map_err(anyhow::Error::from);
                self.failed(res);
            }
            TrainEvent::Checkpoint(_) => {}
        }
    }
}

/// Runs the command.
pub fn run(a: TrainArgs) -> Result<()> {
    let (plan, cfg) = train_plan(&a)?;
    let (mut agent, state) = start(&a, &cfg)?;
    prepare_out_dir(&a.out)?;
    let mut files = RunFiles::open(
        &a.out,
        &this_command(),
        &plan.labels(),
        a.resume,
        state.env_steps,
    )?;
    write_config(&a.out, &cfg)?;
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
    let mut sinks = Sinks {
        files: &mut files,
        bar,
        recent: VecDeque::new(),
        #[cfg(feature = "rerun")]
        rr: rr.as_mut(),
        io_error: None,
    };
    let final_state = train(agent.as_mut(), &cfg, &plan, &a.out, state, &mut |e| {
        sinks.handle(e)
    })?;
    sinks.bar.finish_and_clear();
    if let Some(e) = sinks.io_error.take() {
        return Err(e);
    }
    #[cfg(feature = "rerun")]
    if let Some(rr) = rr {
        rr.finish()?;
    }
    files.finish(
        &final_state,
        RunInfo {
            method: &a.method,
            seed: a.seed,
            commit: &commit(),
            train_pairs: a.train_pairs,
            validation_episodes: a.validation_episodes,
            probe_episodes: a.probe_episodes,
            barn: plan.barn.as_ref(),
            init: a.init.as_deref(),
            stats: agent.stats(),
        },
    )?;
    eprintln!(
        "trained {} steps ({} episodes) in {:.0} s; best validation score {:?} at {:?} steps; wrote {}",
        final_state.env_steps,
        final_state.episodes,
        files.sitting_s(),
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
