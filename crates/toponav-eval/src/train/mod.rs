//! The training loop of learned methods (`toponav train`): episodes on
//! generated worlds from the *training* seeds, cycling the scenarios, with
//! the agent learning inside its `act` calls; every `validate_every` steps a
//! greedy evaluation on *validation* seeds picks the best weights; every
//! `checkpoint_every` steps (at the next episode boundary) the agent
//! (weights, optimisers, replay, RNG) and the loop's position are written
//! atomically, so `--resume` continues exactly.

pub mod files;
pub mod probes;

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::runner::{run_episode, EpisodeId};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use toponav_core::{Agent, SeedRange};
use toponav_learn::LearnError;
use toponav_sim::world::World;
use toponav_sim::{Env, Scenario};

/// An agent that learns while it acts.
pub trait Learner: Agent {
    /// Training mode (explore, store transitions, update) or greedy.
    fn set_training(&mut self, on: bool);
    /// Learning counters for the log (epsilons, losses, updates).
    fn stats(&self) -> serde_json::Value;
    /// Writes weights, optimiser state and (if `with_replay`) the replay
    /// buffers into folder `dir`, atomically per file.
    fn save(&self, dir: &Path, with_replay: bool) -> Result<(), LearnError>;
    /// Reads what [`Learner::save`] wrote.
    fn load(&mut self, dir: &Path) -> Result<(), LearnError>;
    /// Starts from the networks of shipped weights in `dir` (fine-tuning):
    /// the online and target networks only; replay, counters and
    /// exploration start afresh.
    fn init_weights(&mut self, dir: &Path) -> Result<(), LearnError> {
        Err(LearnError::Io {
            path: dir.display().to_string(),
            message: "this learner cannot start from saved weights".into(),
        })
    }
    /// Enters or leaves probe mode ([`crate::probes`]): greedy, the
    /// low-level controller alone driving to each episode's goal, leaving
    /// no trace in training. Returns whether the learner has one (the
    /// default: no).
    fn set_probe(&mut self, on: bool) -> bool {
        let _ = on;
        false
    }
    /// The episode just ended: its final observation and whether the goal
    /// was reached (ground truth), so the last transition is exact.
    fn end_episode(&mut self, final_obs: Option<&toponav_core::Observation>, reached_goal: bool) {
        let _ = (final_obs, reached_goal);
    }
}

/// What to train on.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainPlan {
    /// Method name (decides the detector plugged into the env).
    pub method: String,
    /// Scenarios, cycled per world.
    pub scenarios: Vec<Scenario>,
    /// First training world seed, offset into the training range.
    pub seed: u64,
    /// Environment steps to train for.
    pub steps: u64,
    /// Checkpoint period, environment steps.
    pub checkpoint_every: u64,
    /// Validation period, environment steps.
    pub validate_every: u64,
    /// Validation episodes per scenario (validation seeds, pairs 0 and 1
    /// of each world: `validation_episodes / 2` worlds).
    pub validation_episodes: usize,
    /// Probe targets per scenario driven after each validation round
    /// ([`crate::probes`]; 0: none).
    pub probe_episodes: usize,
    /// Start/goal pairs driven per training world before the next world
    /// (at most `sim.scenario.pairs_per_world`): fewer pairs, more worlds.
    pub train_pairs: u64,
    /// Train and validate on BARN worlds instead of `scenarios` (`None`:
    /// our scenarios). `cfg.sim` should then be `barn_sim_config`'s.
    pub barn: Option<BarnSplit>,
}

/// BARN worlds for fine-tuning: training and validation indices, both
/// outside the challenge's test worlds.
#[derive(Debug, Clone, PartialEq)]
pub struct BarnSplit {
    /// Worlds cycled in training.
    pub train: Vec<usize>,
    /// Worlds of the validation rounds.
    pub validation: Vec<usize>,
}

impl BarnSplit {
    /// The split: the 250 worlds outside the test set (every sixth index),
    /// every tenth of them (25) for validation, the other 225 for training.
    pub fn default_split() -> Self {
        let test = toponav_sim::scenario::BarnDataset::test_worlds();
        let rest: Vec<usize> = (0..toponav_sim::scenario::BARN_WORLDS)
            .filter(|i| !test.contains(i))
            .collect();
        let pick = |val: bool| -> Vec<usize> {
            rest.iter()
                .enumerate()
                .filter(|(k, _)| (k % 10 == 0) == val)
                .map(|(_, &w)| w)
                .collect()
        };
        Self {
            train: pick(false),
            validation: pick(true),
        }
    }
}

impl TrainPlan {
    /// Labels of what it trains on, in validation order (`barn`, or the
    /// scenario names).
    pub fn labels(&self) -> Vec<String> {
        match self.barn {
            Some(_) => vec!["barn".into()],
            None => self
                .scenarios
                .iter()
                .map(|s| s.name().to_string())
                .collect(),
        }
    }
}

/// Validation pairs per world.
pub const VALIDATION_PAIRS: usize = 2;

/// Rounds in the moving average that picks the shipped weights (the
/// checkpoint rule, fixed before the runs): the weights of the last round
/// of the best window of this many consecutive validation rounds.
pub const SELECTION_WINDOW: usize = 3;

/// Where the loop stands (saved with every checkpoint).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainState {
    /// Environment steps so far.
    pub env_steps: u64,
    /// Episodes so far.
    pub episodes: u64,
    /// Next episode: world index * pairs + pair.
    pub cursor: u64,
    /// Steps at the last validation.
    pub last_validation: u64,
    /// Steps at the last checkpoint.
    pub last_checkpoint: u64,
    /// Best validation score so far: the best moving average of
    /// [`SELECTION_WINDOW`] consecutive rounds' scores (each the mean of
    /// success rate and SPL); while the run is too young for a full window,
    /// the best of its shorter windows (forgotten at the first full one).
    pub best_score: Option<f64>,
    /// Steps at which the best score was reached.
    pub best_at_steps: Option<u64>,
    /// Scores of the last [`SELECTION_WINDOW`] validation rounds.
    #[serde(default)]
    pub recent_scores: Vec<f64>,
}

impl TrainState {
    /// Records the score of a validation round at `env_steps` under the
    /// checkpoint rule; true when these are the weights to ship now (the
    /// best moving average so far).
    pub fn record_round(&mut self, score: f64) -> bool {
        self.recent_scores.push(score);
        if self.recent_scores.len() > SELECTION_WINDOW {
            self.recent_scores.remove(0);
        } else if self.recent_scores.len() == SELECTION_WINDOW {
            // The first full window: the shorter windows of a young run
            // (one or two rounds, far noisier) stop competing, or a lucky
            // first round would beat every full window after it.
            self.best_score = None;
        }
        let ma = self.recent_scores.iter().sum::<f64>() / self.recent_scores.len() as f64;
        if self.best_score.is_none_or(|b| ma > b) {
            self.best_score = Some(ma);
            self.best_at_steps = Some(self.env_steps);
            return true;
        }
        false
    }

    /// Consistency of a state read back: the step marks lie within the
    /// steps trained, the best score is a finite fraction in [0, 1] (mean of
    /// success rate and SPL), and comes with its step count.
    pub fn check(&self) -> Result<(), String> {
        for (f, v) in [
            ("last_validation", self.last_validation),
            ("last_checkpoint", self.last_checkpoint),
            ("best_at_steps", self.best_at_steps.unwrap_or(0)),
        ] {
            if v > self.env_steps {
                return Err(format!(
                    "field `{f}`: {v} is beyond env_steps {}",
                    self.env_steps
                ));
            }
        }
        if self.episodes > self.env_steps {
            return Err(format!(
                "field `episodes`: {} episodes cannot fit in {} steps",
                self.episodes, self.env_steps
            ));
        }
        match (self.best_score, self.best_at_steps) {
            (Some(s), Some(_)) if !(0.0..=1.0).contains(&s) => Err(format!(
                "field `best_score`: expected a score in [0, 1], got {s}"
            )),
            (Some(_), None) | (None, Some(_)) => {
                Err("field `best_score`: best_score and best_at_steps go together".into())
            }
            _ => Ok(()),
        }
    }
}

/// One validation round.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// Steps trained when it ran.
    pub env_steps: u64,
    /// Success rate over the validation episodes.
    pub success_rate: f64,
    /// Mean SPL.
    pub spl: f64,
    /// `(success_rate + spl) / 2`, what picks the best weights.
    pub score: f64,
    /// Per scenario, in plan order: `(name, success rate, mean SPL)`.
    #[serde(default)]
    pub per_scenario: Vec<(String, f64, f64)>,
}

/// What the loop reports to its caller.
pub enum TrainEvent<'a> {
    /// A training episode ended (with the learner's counters).
    Episode(&'a EpisodeRecord, &'a TrainState, serde_json::Value),
    /// A validation round ended.
    Validated(&'a Validation),
    /// The probes after a validation round ended.
    Probed(&'a probes::ProbeRound),
    /// A checkpoint is about to be written (with this state): files that
    /// must not fall behind the checkpoint (the logs up to it) are written
    /// now; a resume drops rows past its checkpoint, never misses one.
    Checkpointing(&'a TrainState),
    /// A checkpoint was written.
    Checkpoint(&'a TrainState),
}

/// Training world `w`: its label, seed and world. BARN worlds cycle
/// through the split's training worlds (each pass with new seeds, so new
/// sensor noise).
fn world_for(
    plan: &TrainPlan,
    cfg: &TopoNavConfig,
    w: u64,
    range: SeedRange,
) -> Result<(String, u64, World), EvalError> {
    let seed = range.start() + plan.seed + w;
    if seed >= range.end() {
        return Err(EvalError::Argument {
            message: format!("seed {seed} leaves the {} range", range.name()),
        });
    }
    if let Some(b) = &plan.barn {
        let index = b.train[(w as usize) % b.train.len().max(1)];
        let pairs = cfg.sim.scenario.pairs_per_world.max(1);
        let world = toponav_sim::scenario::BarnDataset::embedded().world(index, &cfg.sim, pairs)?;
        return Ok(("barn".into(), seed, world));
    }
    let sc = plan.scenarios[(w as usize) % plan.scenarios.len()];
    Ok((sc.name().to_string(), seed, sc.generate(seed, &cfg.sim)?))
}

/// Validation world `w` of label `si` (a scenario's index, or 0 for BARN):
/// its seed and world.
fn validation_world(
    plan: &TrainPlan,
    cfg: &TopoNavConfig,
    si: usize,
    w: usize,
) -> Result<(u64, World), EvalError> {
    if let Some(b) = &plan.barn {
        let index = b.validation[w % b.validation.len().max(1)];
        let seed = SeedRange::Validation.start() + index as u64;
        let world = toponav_sim::scenario::BarnDataset::embedded().world(
            index,
            &cfg.sim,
            VALIDATION_PAIRS,
        )?;
        return Ok((seed, world));
    }
    let seed = SeedRange::Validation.start() + (si * 1000 + w) as u64;
    Ok((seed, plan.scenarios[si].generate(seed, &cfg.sim)?))
}

/// Greedy episodes on validation seeds.
pub fn validate(
    agent: &mut dyn Learner,
    cfg: &TopoNavConfig,
    plan: &TrainPlan,
    env_steps: u64,
    models: &Models,
) -> Result<Validation, EvalError> {
    agent.set_training(false);
    let (mut ok, mut spl, mut n) = (0usize, 0.0, 0usize);
    let mut per_scenario = Vec::new();
    for (si, label) in plan.labels().iter().enumerate() {
        let (ok0, spl0, n0) = (ok, spl, n);
        for e in 0..plan.validation_episodes {
            let (w, pair) = (e / VALIDATION_PAIRS, e % VALIDATION_PAIRS);
            let (seed, world) = validation_world(plan, cfg, si, w)?;
            let world = Arc::new(world);
            let mut env = Env::new(world, cfg.sim.clone())?;
            env.set_coverage_enabled(false);
            cfg.perception.plug(&mut env, &plan.method, models)?;
            let id = EpisodeId::new(label.clone(), seed, pair);
            let r = run_episode(&mut env, agent, &id)?;
            agent.end_episode(env.observation(), r.success);
            ok += r.success as usize;
            spl += r.spl();
            n += 1;
        }
        let k = (n - n0).max(1) as f64;
        per_scenario.push((label.clone(), (ok - ok0) as f64 / k, (spl - spl0) / k));
    }
    agent.set_training(true);
    let n = n.max(1) as f64;
    let (success_rate, spl) = (ok as f64 / n, spl / n);
    Ok(Validation {
        env_steps,
        success_rate,
        spl,
        score: (success_rate + spl) / 2.0,
        per_scenario,
    })
}

/// Writes the agent and the loop state into `out/checkpoint/` as one unit
/// ([`crate::io::write_dir_atomic`]): both go into `checkpoint.new/`,
/// `train_state.json` last, which then replaces `checkpoint/` by two
/// renames (the old one is kept as `checkpoint.old/` until the swap is
/// done), so a crash at any point leaves a complete checkpoint and a
/// resumed run never mixes files of two checkpoints.
pub fn write_checkpoint(
    agent: &dyn Learner,
    out: &Path,
    state: &TrainState,
) -> Result<(), EvalError> {
    crate::io::write_dir_atomic(out, "checkpoint", |new| {
        agent.save(new, true).map_err(EvalError::from)?;
        crate::io::write_json(&new.join("train_state.json"), state)
    })
}

/// Writes the agent's weights (no replay) into `out/best/` as one unit
/// ([`crate::io::write_dir_atomic`]).
pub fn write_best(agent: &dyn Learner, out: &Path) -> Result<(), EvalError> {
    crate::io::write_dir_atomic(out, "best", |new| {
        agent.save(new, false).map_err(EvalError::from)
    })
}

/// The newest complete checkpoint folder in `out` (`checkpoint/`, or
/// `checkpoint.old/` when a crash interrupted the swap) and its state.
pub fn find_checkpoint(out: &Path) -> Result<(std::path::PathBuf, TrainState), EvalError> {
    for name in ["checkpoint", "checkpoint.old"] {
        let dir = out.join(name);
        let f = dir.join("train_state.json");
        if f.is_file() {
            let max = toponav_core::fsutil::MAX_TEXT_BYTES;
            let text = toponav_core::fsutil::read_regular_string(&f, max).map_err(|source| {
                EvalError::Io {
                    path: f.clone(),
                    source,
                }
            })?;
            let st: TrainState =
                toponav_core::parse::from_json(&text).map_err(|message| EvalError::Input {
                    path: f.clone(),
                    message,
                })?;
            st.check().map_err(|message| EvalError::Input {
                path: f.clone(),
                message,
            })?;
            return Ok((dir, st));
        }
    }
    Err(EvalError::Input {
        path: out.join("checkpoint"),
        message: "no checkpoint to resume from".into(),
    })
}

/// Runs training from `state` until `plan.steps`; checkpoints into
/// `out/checkpoint/` and the best weights (by validation) into `out/best/`.
pub fn train(
    agent: &mut dyn Learner,
    cfg: &TopoNavConfig,
    plan: &TrainPlan,
    out: &Path,
    mut state: TrainState,
    on: &mut dyn FnMut(TrainEvent),
) -> Result<TrainState, EvalError> {
    if plan.scenarios.is_empty() && plan.barn.is_none() {
        return Err(EvalError::Argument {
            message: "--scenarios: give at least one".into(),
        });
    }
    if plan
        .barn
        .as_ref()
        .is_some_and(|b| b.train.is_empty() || b.validation.is_empty())
    {
        return Err(EvalError::Argument {
            message: "BARN training needs training and validation worlds".into(),
        });
    }
    let ppw = plan
        .train_pairs
        .clamp(1, cfg.sim.scenario.pairs_per_world.max(1) as u64);
    agent.set_training(true);
    // The detector of this run, loaded once.
    let models = Models::new();
    let mut current: Option<(u64, String, u64, Arc<World>)> = None;
    let mut probe_set: Option<probes::ProbeSet> = None;
    while state.env_steps < plan.steps {
        let (w, pair) = (state.cursor / ppw, state.cursor % ppw);
        if current.as_ref().map(|c| c.0) != Some(w) {
            let (sc, seed, world) = world_for(plan, cfg, w, SeedRange::Training)?;
            current = Some((w, sc, seed, Arc::new(world)));
        }
        let (_, sc, seed, world) = current.clone().expect("world set above");
        if pair as usize >= world.pairs.len() {
            state.cursor = (w + 1) * ppw;
            continue;
        }
        let mut env = Env::new(world, cfg.sim.clone())?;
        env.set_coverage_enabled(false);
        cfg.perception.plug(&mut env, &plan.method, &models)?;
        let id = EpisodeId::new(sc, seed, pair as usize);
        let rec = run_episode(&mut env, agent, &id)?;
        agent.end_episode(env.observation(), rec.success);
        state.env_steps += env.stats().steps;
        state.episodes += 1;
        state.cursor += 1;
        on(TrainEvent::Episode(&rec, &state, agent.stats()));
        let last = state.env_steps >= plan.steps;
        if plan.validate_every > 0
            && (state.env_steps - state.last_validation >= plan.validate_every || last)
        {
            state.last_validation = state.env_steps;
            let v = validate(agent, cfg, plan, state.env_steps, &models)?;
            if state.record_round(v.score) {
                write_best(agent, out)?;
            }
            on(TrainEvent::Validated(&v));
            if plan.probe_episodes > 0 {
                // The probe set is fixed: built at the first round of the sitting.
                let set = match &probe_set {
                    Some(set) => set,
                    None => {
                        probe_set.insert(probes::ProbeSet::new(plan, cfg, plan.probe_episodes)?)
                    }
                };
                if let Some(p) = probes::run_probes(agent, cfg, set, state.env_steps)? {
                    on(TrainEvent::Probed(&p));
                }
            }
        }
        if state.env_steps - state.last_checkpoint >= plan.checkpoint_every || last {
            state.last_checkpoint = state.env_steps;
            on(TrainEvent::Checkpointing(&state));
            write_checkpoint(agent, out, &state)?;
            on(TrainEvent::Checkpoint(&state));
        }
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_barn_split_keeps_the_test_worlds_out() {
        let b = BarnSplit::default_split();
        let test = toponav_sim::scenario::BarnDataset::test_worlds();
        assert_eq!((b.train.len(), b.validation.len()), (225, 25));
        assert!(b
            .train
            .iter()
            .chain(&b.validation)
            .all(|w| !test.contains(w)));
        assert!(b.train.iter().all(|w| !b.validation.contains(w)));
    }

    #[test]
    fn a_train_state_read_back_is_checked() {
        let ok = TrainState {
            env_steps: 100,
            episodes: 2,
            cursor: 2,
            last_validation: 50,
            last_checkpoint: 100,
            best_score: Some(0.5),
            best_at_steps: Some(50),
            recent_scores: vec![0.5],
        };
        assert_eq!(ok.check(), Ok(()));
        let e = TrainState {
            last_checkpoint: 5000,
            ..ok.clone()
        };
        assert!(e.check().unwrap_err().contains("last_checkpoint"));
        let e = TrainState {
            best_score: Some(7.5),
            ..ok.clone()
        };
        assert!(e.check().unwrap_err().contains("best_score"));
        let e = serde_json::from_str::<TrainState>(r#"{"env_steps": 1, "colour": 2}"#);
        assert!(e.unwrap_err().to_string().contains("colour"));
    }

    #[test]
    fn a_lucky_first_round_does_not_beat_every_full_window() {
        // toponav-grid, training seed 2: a good first round, the dip, the
        // recovery. The first round alone (0.885) is above every 3-round
        // window; the rule ships the best full window (rounds 8-10).
        let scores = [
            0.8853, 0.6895, 0.3731, 0.4104, 0.4939, 0.4806, 0.7485, 0.8875, 0.8252, 0.9193,
        ];
        let mut st = TrainState::default();
        let mut picked = Vec::new();
        for (i, &sc) in scores.iter().enumerate() {
            st.env_steps = 100_000 * (i as u64 + 1);
            if st.record_round(sc) {
                picked.push(i + 1);
            }
        }
        // Round 1 is shipped while it is all there is; from round 3 on only
        // full windows compete.
        assert_eq!(picked, vec![1, 3, 8, 9, 10]);
        assert_eq!(st.best_at_steps, Some(1_000_000));
        assert!((st.best_score.unwrap() - (0.8875 + 0.8252 + 0.9193) / 3.0).abs() < 1e-12);
        // A short run with fewer rounds than the window still ships its best.
        let mut st = TrainState {
            env_steps: 10,
            ..TrainState::default()
        };
        assert!(st.record_round(0.4));
        st.env_steps = 20;
        assert!(!st.record_round(0.2));
        assert_eq!(st.best_at_steps, Some(10));
    }
}
